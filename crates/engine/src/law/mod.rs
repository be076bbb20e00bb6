//! Contact laws, one module per channel: the linear model with friction, the parallel bond, and the
//! damping laws (local and viscous). Each channel is an enum or a plain parameter struct, as in
//! LAMMPS's granular sub-models.

pub mod bond;
pub mod damping;
pub mod linear;

use glam::DVec3;

/// Rotates a vector stored in the old contact plane into the new one (physics.md §3.6):
/// (1) the minimal rotation that takes `n0` to `n1`, (2) a spin `spin` [rad] about `n1`
/// (½(ω_A + ω_B)·n₁Δt), (3) re-projection onto the plane ⊥ `n1`.
#[inline(always)]
pub fn rotate_into_plane(v: DVec3, n0: DVec3, n1: DVec3, spin: f64) -> DVec3 {
    // Rodrigues with the unnormalised axis c = n0 × n1 (|c| = sin θ): no division by a small sine,
    // since (1 − cos θ)/sin²θ = 1/(1 + cos θ).
    let c = n0.cross(n1);
    let cos = n0.dot(n1);
    let mut r = if cos > 0.99 {
        // 1/(1 + cos θ) = ½(1 + (1 − cos θ)/2 + …): exact to O(θ⁶), no division.
        let h = 1.0 - cos;
        v * cos + c.cross(v) + c * (c.dot(v) * 0.5 * (1.0 + 0.5 * h + 0.25 * h * h))
    } else if cos > -0.999_999 {
        v * cos + c.cross(v) + c * (c.dot(v) / (1.0 + cos))
    } else {
        v
    };
    if spin != 0.0 {
        let s2 = spin * spin;
        let (sin, cos) = if spin.abs() < 1e-2 {
            (spin * (1.0 - s2 / 6.0), 1.0 - 0.5 * s2 + s2 * s2 / 24.0)
        } else {
            spin.sin_cos()
        };
        r = r * cos + n1.cross(r) * sin;
    }
    r - r.dot(n1) * n1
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
                assert!((r - exact).length() < 1e-12 * v.length().max(1.0), "angle {angle}: {r} vs {exact}");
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
