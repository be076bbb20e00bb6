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

use glam::DVec3;
use serde::{Deserialize, Serialize};

/// The rolling-resistance channel of the ball–ball contacts (PFC5 `rrlinear`).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct RollingModel {
    /// Rolling friction coefficient μ_r (PFC `rr_fric`): the rolling moment is capped at
    /// μ_r R̄ F_n [-].
    pub friction: f64,
}

/// The state of one contact's rolling spring.
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize, PartialEq)]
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
/// slip energy is computed only when `energy` is true.
#[inline]
pub fn rolling_law(
    m_rot: DVec3,
    dtheta: DVec3,
    n: DVec3,
    kr: f64,
    cap: f64,
    energy: bool,
) -> RollingUpdate {
    // The bending part of the relative rotation: its twist about n loads no rolling spring.
    let bend = dtheta - n * dtheta.dot(n);
    let trial = m_rot - bend * kr;
    let t2 = trial.length_squared();
    if t2 <= cap * cap {
        return RollingUpdate {
            moment: trial,
            slip: false,
            slip_energy: 0.0,
        };
    }
    let moment = if t2 > 0.0 {
        trial * (cap / t2.sqrt())
    } else {
        DVec3::ZERO
    };
    let mut slip_energy = 0.0;
    if energy && kr > 0.0 {
        // Slip rotation = total − elastic; dissipated work −½(M_old + M_new)·Δθ_slip.
        let elastic = (m_rot - moment) / kr;
        slip_energy = (-0.5 * (m_rot + moment).dot(bend - elastic)).max(0.0);
    }
    RollingUpdate {
        moment,
        slip: true,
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
