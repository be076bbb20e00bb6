//! Rolling resistance: an elastic–plastic rolling spring at each touching contact (the PFC5
//! `rrlinear` model; Ai et al. 2011, type C without the dashpot; Iwashita & Oda 1998).
//!
//! While the linear part overlaps, the relative rotation of the two ends about the axes of the
//! contact plane loads a spring of stiffness k_r = k_s R̄², R̄ = R_A R_B/(R_A + R_B) (R̄ = R for a
//! ball on a wall). Its moment M_r is incremental: carried into the new contact frame like the shear
//! force (physics.md §3.6), then M_r ← M_r − k_r Δθ_b, with Δθ_b = (ω_B − ω_A)Δt less its twist
//! component along n. It is capped at M* = μ_r R̄ F_n (F_n the linear normal force): beyond it the
//! spring slips and dissipates. M_r acts on B and −M_r on A (on a wall contact, M_r on the ball and
//! −M_r on the wall). A contact that opens loses its rolling moment.

use crate::lanes::{Real, V3};
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// The rolling-resistance channel of the ball–ball contacts (PFC5 `rrlinear`).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct RollingModel {
    /// Rolling friction coefficient μ_r (PFC `rr_fric`): the rolling moment is capped at
    /// μ_r R̄ F_n [-].
    pub friction: f64,
}

/// The state of one contact's rolling spring (four f64 in a row: the lanes load it as one row).
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize, PartialEq)]
#[repr(C)]
pub struct RollingSpring {
    /// Rolling moment M_r on end2 (on the ball, for a wall contact), ⊥ n [N·m].
    pub moment: DVec3,
    /// Energy dissipated by rolling slip at this contact so far [J] (kept only with energy
    /// tracking).
    pub slip_energy: f64,
}

/// Effective radius R̄ = R_A R_B/(R_A + R_B) of a ball–ball contact [m].
#[inline]
pub fn effective_radius(ra: f64, rb: f64) -> f64 {
    ra * rb / (ra + rb)
}

/// Rolling stiffness k_r = k_s R̄² [N·m/rad].
#[inline]
pub fn rolling_stiffness(ks: f64, r_eff: f64) -> f64 {
    ks * r_eff * r_eff
}

/// One step of the rolling spring.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RollingUpdate {
    /// The new rolling moment M_r on end2 [N·m].
    pub moment: DVec3,
    /// The cap M* was reached (the spring slips).
    pub slip: bool,
    /// Energy dissipated by the slip this step [J] (0 unless asked for).
    pub slip_energy: f64,
}

/// The rolling law of one touching contact: `m_rot` is the last rolling moment already carried
/// into the new contact frame, `dtheta` the relative rotation (ω_B − ω_A)Δt of this step [rad], `n`
/// the unit normal, `kr` the rolling stiffness k_r [N·m/rad] and `cap` M* = μ_r R̄ F_n [N·m]. The
/// slip energy is computed only when `energy` is true. One contact of [`rolling_lanes`].
#[inline]
pub fn rolling_law(
    m_rot: DVec3,
    dtheta: DVec3,
    n: DVec3,
    kr: f64,
    cap: f64,
    energy: bool,
) -> RollingUpdate {
    let u = rolling_lanes::<f64>(m_rot.into(), dtheta.into(), n.into(), kr, cap, true, energy);
    RollingUpdate {
        moment: u.moment.into(),
        slip: u.slip,
        slip_energy: u.slip_energy,
    }
}

/// [`rolling_law`] for one contact or eight lanes; the lanes not `touching` carry no moment.
#[derive(Debug, Clone, Copy)]
pub struct RollingLanes<T: Real> {
    /// The new rolling moment M_r on end2 [N·m].
    pub moment: V3<T>,
    /// The cap was reached.
    pub slip: T::Mask,
    /// Energy dissipated by the slip this step [J] (0 unless asked for).
    pub slip_energy: T,
}

/// The rolling law over [`Real`] (one contact or lanes; the same IEEE operations either way).
#[inline(always)]
pub fn rolling_lanes<T: Real>(
    m_rot: V3<T>,
    dtheta: V3<T>,
    n: V3<T>,
    kr: T,
    cap: T,
    touching: T::Mask,
    energy: bool,
) -> RollingLanes<T> {
    let zero = T::splat(0.0);
    // The bending part of the relative rotation: its twist about n loads no rolling spring.
    let bend = dtheta - n.scale(dtheta.dot(n));
    let trial = m_rot - bend.scale(kr);
    let t2 = trial.dot(trial);
    let slips = touching & t2.gt(cap * cap);
    let mut moment = V3::select(touching, trial, V3::splat(0.0));
    let mut slip_energy = zero;
    if T::any(slips) {
        // t2 > cap² ≥ 0 where it slips.
        let capped = trial.scale(cap / t2.sqrt());
        moment = V3::select(slips, capped, moment);
        if energy {
            // Slip rotation = total − elastic; dissipated work −½(M_old + M_new)·Δθ_slip.
            let elastic = V3::select(kr.gt(zero), (m_rot - capped).div_by(kr), V3::splat(0.0));
            let e = T::splat(-0.5) * (m_rot + capped).dot(bend - elastic);
            slip_energy = T::select(slips & e.gt(zero), e, zero);
        }
    }
    RollingLanes {
        moment,
        slip: slips,
        slip_energy,
    }
}

/// Strain energy ½|M_r|²/k_r of a rolling spring [J] (0 for k_r = 0).
#[inline]
pub fn rolling_strain_energy(moment: DVec3, kr: f64) -> f64 {
    if kr > 0.0 {
        0.5 * moment.length_squared() / kr
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_spring_loads_by_the_bending_rotation_only() {
        let n = DVec3::Z;
        let u = rolling_law(DVec3::ZERO, DVec3::new(1e-3, 0.0, 5e-3), n, 2.0, 1.0, true);
        assert_eq!(u.moment, DVec3::new(-2e-3, 0.0, 0.0));
        assert!(!u.slip);
        assert_eq!(u.slip_energy, 0.0);
    }

    #[test]
    fn the_moment_is_capped_and_the_slip_dissipates() {
        let n = DVec3::Z;
        let m0 = DVec3::new(-0.9, 0.0, 0.0);
        let u = rolling_law(m0, DVec3::new(0.1, 0.0, 0.0), n, 2.0, 1.0, true);
        assert!(u.slip);
        assert!((u.moment - DVec3::new(-1.0, 0.0, 0.0)).length() < 1e-15);
        // Elastic rotation 0.05 rad of the 0.1: the slip of 0.05 rad under ½(0.9 + 1.0) N·m.
        assert!((u.slip_energy - 0.5 * 1.9 * 0.05).abs() < 1e-15);
        assert_eq!(
            rolling_law(m0, DVec3::ZERO, n, 2.0, 0.0, true).moment,
            DVec3::ZERO
        );
    }

    #[test]
    fn stiffness_and_energy() {
        assert_eq!(effective_radius(2.0, 2.0), 1.0);
        assert_eq!(rolling_stiffness(3.0, 0.5), 0.75);
        assert_eq!(rolling_strain_energy(DVec3::new(3.0, 4.0, 0.0), 5.0), 2.5);
        assert_eq!(rolling_strain_energy(DVec3::X, 0.0), 0.0);
    }
}
