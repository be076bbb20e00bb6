//! Damping laws: local (non-viscous) damping of the unbalanced force (physics.md §1.2) and optional
//! viscous contact dashpots (§1.3).

use crate::lanes::{Real, V3};
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// Local damping, component by component: F_i ← F_i − α|F_i| sign(v_i) (P&C04 eq. 3), sign(0) = 0.
/// Returns the damped force; `alpha` is α [-], `v` the velocity at t − Δt/2. Written without branches
/// (the sign of a velocity component is unpredictable).
#[inline]
pub fn local_damping(f: DVec3, v: DVec3, alpha: f64) -> DVec3 {
    #[inline(always)]
    fn c(f: f64, v: f64, a: f64) -> f64 {
        let sign = f64::from(u8::from(v > 0.0)) - f64::from(u8::from(v < 0.0));
        f - a * f.abs() * sign
    }
    DVec3::new(c(f.x, v.x, alpha), c(f.y, v.y, alpha), c(f.z, v.z, alpha))
}

/// Which parts of the dashpot act (PFC5 `dp_mode`).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum DashpotMode {
    /// Full normal and shear dashpots (dp_mode 0).
    #[default]
    Full,
    /// The normal dashpot cannot pull: F_n + F^d_n ≥ 0 (dp_mode 1).
    NoTension,
    /// The shear dashpot is off while the contact slides (dp_mode 2).
    NoShearWhileSliding,
    /// Both restrictions (dp_mode 3).
    Both,
}

/// Viscous dashpots c_n = 2β_n√(m_c k_n), c_s = 2β_s√(m_c k_s) (physics.md §1.3).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct Dashpot {
    /// Normal critical damping ratio β_n (`dp_nratio`) [-].
    pub normal_ratio: f64,
    /// Shear critical damping ratio β_s (`dp_sratio`) [-].
    pub shear_ratio: f64,
    /// Mode.
    pub mode: DashpotMode,
}

impl Dashpot {
    /// The damping ratio β that gives restitution coefficient `e` (Kawaguchi 1992):
    /// β = −ln e / √(π² + ln² e).
    pub fn ratio_for_restitution(e: f64) -> f64 {
        let l = e.ln();
        -l / (std::f64::consts::PI.powi(2) + l * l).sqrt()
    }

    /// Coefficients (c_n, c_s) [N·s/m] for contact mass `mc` [kg] and stiffnesses [N/m].
    #[inline]
    pub fn coefficients(&self, mc: f64, kn: f64, ks: f64) -> (f64, f64) {
        self.coefficients_lanes(mc, kn, ks)
    }

    /// [`Dashpot::coefficients`] for one contact or eight lanes.
    #[inline(always)]
    pub fn coefficients_lanes<T: Real>(&self, mc: T, kn: T, ks: T) -> (T, T) {
        let two = T::splat(2.0);
        (
            two * T::splat(self.normal_ratio) * (mc * kn).sqrt(),
            two * T::splat(self.shear_ratio) * (mc * ks).sqrt(),
        )
    }

    /// Dashpot force on B [N] (one contact or eight lanes) from the unit normal `n`, the normal
    /// relative speed `vn` (opening +) [m/s], the tangential relative velocity `vs` [m/s], the
    /// coefficients `cn`, `cs` [N·s/m] (see [`Dashpot::coefficients`]), the linear normal force
    /// `fn_lin` [N] (compression +) and the slip flag.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn force_lanes<T: Real>(
        &self,
        n: V3<T>,
        vn: T,
        vs: V3<T>,
        cn: T,
        cs: T,
        fn_lin: T,
        slip: T::Mask,
    ) -> V3<T> {
        // Normal dashpot force, compression + (like F_n): −c_n·v_n.
        let mut fdn = -cn * vn;
        if matches!(self.mode, DashpotMode::NoTension | DashpotMode::Both) {
            fdn = T::select((fn_lin + fdn).lt(T::splat(0.0)), -fn_lin, fdn);
        }
        let mut fds = vs.scale(-cs);
        if matches!(
            self.mode,
            DashpotMode::NoShearWhileSliding | DashpotMode::Both
        ) {
            fds = V3::select(slip, V3::splat(0.0), fds);
        }
        n.scale(fdn) + fds
    }
}
