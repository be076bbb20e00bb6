//! Contact laws, one module per channel: the linear model with friction, the parallel bond, the
//! rolling resistance, and the damping laws (local and viscous). Each channel is an enum or a plain parameter struct, as in
//! LAMMPS's granular sub-models.

pub mod bond;
pub mod damping;
pub mod hertz;
pub mod linear;
pub mod rolling;

use crate::lanes::{Lanes, Real, V3};
use glam::DVec3;

/// The rotation of a contact frame over one step (physics.md §3.6): (1) the minimal rotation that
/// takes the old normal `n0` to the new one `n1`, (2) a spin about `n1` by ½(ω_A + ω_B)·n₁Δt,
/// (3) re-projection onto the plane ⊥ `n1`. Prepared once per contact, applied to every stored
/// vector (linear shear force, bond shear force, bond bending moment). Generic over [`Real`]: one
/// contact (`f64`) or eight lanes.
#[derive(Debug, Clone, Copy)]
pub struct FrameRotation<T = f64> {
    c: V3<T>,
    cos: T,
    k: T,
    n1: V3<T>,
    spin_sin: T,
    spin_cos: T,
}

impl<T: Real> FrameRotation<T> {
    /// Prepares the rotation from `n0` to `n1` followed by a spin `spin` [rad] about `n1`.
    #[inline(always)]
    pub fn of(n0: V3<T>, n1: V3<T>, spin: T) -> Self {
        // Rodrigues with the unnormalised axis c = n0 × n1 (|c| = sin θ): no division by a small
        // sine, since (1 − cos θ)/sin²θ = 1/(1 + cos θ).
        let c = n0.cross(n1);
        let cos = n0.dot(n1);
        let one = T::splat(1.0);
        // 1/(1 + cos θ) as a series in h = 1 − cos θ when h ≤ 0.01 (relative error < h³/16).
        let h = one - cos;
        let series = T::splat(0.5)
            * (one + T::splat(0.5) * h + T::splat(0.25) * h * h + T::splat(0.125) * h * h * h);
        let near = cos.gt(T::splat(0.99));
        let mut k = series;
        if T::any(!near) {
            let far = T::select(
                cos.gt(T::splat(-0.999_999)),
                one / (one + cos),
                T::splat(0.0),
            );
            k = T::select(near, series, far);
        }
        let (spin_sin, spin_cos) = spin.small_sin_cos();
        Self {
            c,
            cos: T::select(k.eq(T::splat(0.0)), one, cos),
            k,
            n1,
            spin_sin,
            spin_cos,
        }
    }

    /// Applies the rotation to `v` (a vector of the old contact plane).
    #[inline(always)]
    pub fn rotate(&self, v: V3<T>) -> V3<T> {
        let c = self.c;
        let r = v.scale(self.cos) + c.cross(v) + c.scale(c.dot(v) * self.k);
        let r = r.scale(self.spin_cos) + self.n1.cross(r).scale(self.spin_sin);
        r - self.n1.scale(r.dot(self.n1))
    }
}

impl FrameRotation<f64> {
    /// Prepares the rotation from `n0` to `n1` followed by a spin `spin` [rad] about `n1`.
    #[inline(always)]
    pub fn new(n0: DVec3, n1: DVec3, spin: f64) -> Self {
        Self::of(n0.into(), n1.into(), spin)
    }

    /// Applies the rotation to `v` (a vector of the old contact plane).
    #[inline(always)]
    pub fn apply(&self, v: DVec3) -> DVec3 {
        self.rotate(v.into()).into()
    }
}

impl<T: Lanes> FrameRotation<T> {
    /// The rotation of lane `l`.
    #[inline(always)]
    pub fn lane(&self, l: usize) -> FrameRotation<f64> {
        let v = |a: &V3<T>| V3::from(a.lane(l));
        FrameRotation {
            c: v(&self.c),
            cos: self.cos.get(l),
            k: self.k.get(l),
            n1: v(&self.n1),
            spin_sin: self.spin_sin.get(l),
            spin_cos: self.spin_cos.get(l),
        }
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
    fn tilt_of_plane_vectors_is_rodrigues_about_any_axis() {
        let n0 = DVec3::new(0.3, -0.5, 0.81).normalize();
        for (tilt, angle) in [
            (DVec3::new(1.0, 0.2, -0.4), 2e-4),
            (DVec3::new(-0.3, 1.0, 0.7), 0.07),
            (DVec3::new(0.5, 0.5, -1.0), 0.9),
        ] {
            // The axis ⊥ n0, n1 = n0 turned by `angle` about it.
            let axis = tilt.reject_from(n0).normalize();
            let n1 = rodrigues(n0, axis, angle);
            for w in [DVec3::X, DVec3::Y, DVec3::new(-2.0, 0.4, 1.1)] {
                let v = w.reject_from(n0);
                let r = rotate_into_plane(v, n0, n1, 0.0);
                let exact = rodrigues(v, axis, angle);
                assert!(
                    (r - exact).length() < 1e-12 * v.length(),
                    "angle {angle}: {r} vs {exact}"
                );
                assert!(r.dot(n1).abs() < 1e-14 * v.length());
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
