//! Contact laws, one module per channel: the linear model with friction, the parallel bond, and the
//! damping laws (local and viscous). Each channel is an enum or a plain parameter struct, as in
//! LAMMPS's granular sub-models.

pub mod bond;
pub mod damping;
pub mod linear;

use glam::DVec3;

/// The rotation of a contact frame over one step (physics.md §3.6): (1) the minimal rotation that
/// takes the old normal `n0` to the new one `n1`, (2) a spin about `n1` by ½(ω_A + ω_B)·n₁Δt,
/// (3) re-projection onto the plane ⊥ `n1`. Prepared once per contact, applied to every stored
/// vector (linear shear force, bond shear force, bond bending moment).
#[derive(Debug, Clone, Copy)]
pub struct FrameRotation {
    c: DVec3,
    cos: f64,
    k: f64,
    n1: DVec3,
    spin_sin: f64,
    spin_cos: f64,
}

impl FrameRotation {
    /// Prepares the rotation from `n0` to `n1` followed by a spin `spin` [rad] about `n1`.
    #[inline(always)]
    pub fn new(n0: DVec3, n1: DVec3, spin: f64) -> Self {
        // Rodrigues with the unnormalised axis c = n0 × n1 (|c| = sin θ): no division by a small
        // sine, since (1 − cos θ)/sin²θ = 1/(1 + cos θ).
        let c = n0.cross(n1);
        let cos = n0.dot(n1);
        let k = if cos > 0.99 {
            // 1/(1 + cos θ) as a series in h = 1 − cos θ (h ≤ 0.01): relative error < h³/16.
            let h = 1.0 - cos;
            0.5 * (1.0 + 0.5 * h + 0.25 * h * h + 0.125 * h * h * h)
        } else if cos > -0.999_999 {
            1.0 / (1.0 + cos)
        } else {
            0.0
        };
        let (spin_sin, spin_cos) = if spin.abs() < 1e-2 {
            let s2 = spin * spin;
            (spin * (1.0 - s2 / 6.0), 1.0 - 0.5 * s2 + s2 * s2 / 24.0)
        } else {
            spin.sin_cos()
        };
        Self {
            c,
            cos: if k == 0.0 { 1.0 } else { cos },
            k,
            n1,
            spin_sin,
            spin_cos,
        }
    }

    /// Applies the rotation to `v` (a vector of the old contact plane).
    #[inline(always)]
    pub fn apply(&self, v: DVec3) -> DVec3 {
        let c = self.c;
        let r = v * self.cos + c.cross(v) + c * (c.dot(v) * self.k);
        let r = r * self.spin_cos + self.n1.cross(r) * self.spin_sin;
        r - r.dot(self.n1) * self.n1
    }
}

/// Rotates one vector into the new contact plane; see [`FrameRotation`].
#[inline(always)]
pub fn rotate_into_plane(v: DVec3, n0: DVec3, n1: DVec3, spin: f64) -> DVec3 {
    FrameRotation::new(n0, n1, spin).apply(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rodrigues(v: DVec3, axis: DVec3, angle: f64) -> DVec3 {
        let k = axis.normalize();
        v * angle.cos() + k.cross(v) * angle.sin() + k * k.dot(v) * (1.0 - angle.cos())
    }

    #[test]
    fn tilt_follows_the_minimal_rotation() {
        let n0 = DVec3::X;
        for angle in [1e-6f64, 1e-3, 0.05, 0.3, 1.0] {
            let n1 = DVec3::new(angle.cos(), angle.sin(), 0.0);
            for v in [DVec3::Y, DVec3::Z, DVec3::new(0.0, 0.3, -0.7)] {
                let r = rotate_into_plane(v, n0, n1, 0.0);
                let exact = rodrigues(v, DVec3::Z, angle);
                assert!(
                    (r - exact).length() < 1e-12 * v.length().max(1.0),
                    "angle {angle}: {r} vs {exact}"
                );
                assert!(r.dot(n1).abs() < 1e-14);
            }
        }
    }

    #[test]
    fn spin_rotates_about_the_normal() {
        let n = DVec3::new(1.0, 2.0, 2.0) / 3.0;
        let v = n.cross(DVec3::Z).normalize() * 2.5;
        for spin in [1e-5, 5e-3, 0.02, 0.5] {
            let r = rotate_into_plane(v, n, n, spin);
            let exact = rodrigues(v, n, spin);
            assert!((r - exact).length() < 1e-12, "spin {spin}: {r} vs {exact}");
        }
    }
}
