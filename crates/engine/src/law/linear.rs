//! Linear contact model with Coulomb friction (physics.md §2), and its stiffness conventions (§2.2).

use glam::DVec3;
use serde::{Deserialize, Serialize};

/// How the linear stiffnesses of a contact are obtained (physics.md §2.2).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub enum StiffnessConvention {
    /// Contact-level values, the same on every ball–ball contact: k_n [N/m], k_s [N/m].
    Contact {
        /// Normal stiffness k_n [N/m].
        kn: f64,
        /// Shear stiffness k_s [N/m].
        ks: f64,
    },
    /// PFC4 ball-level stiffnesses combined in series: K = k_A k_B/(k_A + k_B); equal balls give k/2.
    /// Ball–wall contacts put the wall's stiffness in series with the ball's.
    BallSeries {
        /// Ball normal stiffness k_n [N/m].
        kn: f64,
        /// Ball shear stiffness k_s [N/m].
        ks: f64,
    },
    /// PFC5 `deformability`: k_n = π·min(R_A,R_B)²·E*/(R_A + R_B), k_s = k_n/κ*.
    Deformability {
        /// Effective modulus E* (the paper's E_c) [Pa].
        emod: f64,
        /// Normal-to-shear stiffness ratio κ* = k_n/k_s [-].
        kratio: f64,
    },
}

impl StiffnessConvention {
    /// (k_n, k_s) [N/m] of a ball–ball contact between radii `ra`, `rb` [m].
    #[inline]
    pub fn ball_ball(&self, ra: f64, rb: f64) -> (f64, f64) {
        match *self {
            StiffnessConvention::Contact { kn, ks } => (kn, ks),
            StiffnessConvention::BallSeries { kn, ks } => (0.5 * kn, 0.5 * ks),
            StiffnessConvention::Deformability { emod, kratio } => {
                let r = ra.min(rb);
                let kn = std::f64::consts::PI * r * r * emod / (ra + rb);
                (kn, kn / kratio)
            }
        }
    }

    /// (k_n, k_s) [N/m] of a contact between a ball of radius `r` [m] and a wall whose own
    /// stiffnesses are `wall_kn`, `wall_ks` [N/m].
    ///
    /// `contact` and `deformability` use the wall's values directly; `ball_series` puts them in
    /// series with the ball's.
    #[inline]
    pub fn ball_wall(&self, _r: f64, wall_kn: f64, wall_ks: f64) -> (f64, f64) {
        fn series(a: f64, b: f64) -> f64 {
            if a + b > 0.0 {
                a * b / (a + b)
            } else {
                0.0
            }
        }
        match *self {
            StiffnessConvention::BallSeries { kn, ks } => {
                (series(kn, wall_kn), series(ks, wall_ks))
            }
            _ => (wall_kn, wall_ks),
        }
    }
}

/// Parameters of the linear contact model between balls.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct LinearModel {
    /// Stiffness convention and values.
    pub stiffness: StiffnessConvention,
    /// Ball–ball friction coefficient μ [-].
    pub friction: f64,
}

/// Result of one linear force update of a contact.
#[derive(Debug, Clone, Copy)]
pub struct LinearUpdate {
    /// Normal force F_n (compression +) [N].
    pub fn_: f64,
    /// Shear force on B, F_s [N].
    pub fs: DVec3,
    /// True when the Coulomb limit was reached (the contact slides).
    pub slip: bool,
    /// Energy dissipated by slip this step, ΔE_μ ≥ 0 [J].
    pub slip_energy: f64,
}

/// Linear force–displacement law, absolute normal force (lin_mode 0; physics.md §2.1).
///
/// `overlap` is U = −g [m]; `fs_rot` the previous shear force already rotated into the current contact
/// plane; `dds` the shear displacement increment Δδ_s [m]; `newly_active` scales the shear increment by
/// the fraction of the step spent in contact, with `ddn` the normal increment Δδ_n [m].
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn linear_update(
    kn: f64,
    ks: f64,
    mu: f64,
    overlap: f64,
    fs_rot: DVec3,
    mut dds: DVec3,
    ddn: f64,
    newly_active: bool,
) -> LinearUpdate {
    if overlap <= 0.0 {
        return LinearUpdate {
            fn_: 0.0,
            fs: DVec3::ZERO,
            slip: false,
            slip_energy: 0.0,
        };
    }
    if newly_active && ddn < 0.0 {
        let corr = (-overlap / ddn).clamp(0.0, 1.0);
        // −U/Δδ_n: fraction of the approach done in contact.
        dds *= corr;
    }
    let fn_ = kn * overlap;
    let trial = fs_rot - ks * dds;
    let limit = mu * fn_;
    let t2 = trial.length_squared();
    if t2 > limit * limit {
        let tl = t2.sqrt();
        let fs = trial * (limit / tl);
        // Slip displacement = total − elastic; dissipated work −½(F_old + F_new)·Δδ_slip.
        let elastic = if ks > 0.0 {
            (fs_rot - fs) / ks
        } else {
            DVec3::ZERO
        };
        let slip_d = dds - elastic;
        let e = -0.5 * (fs_rot + fs).dot(slip_d);
        LinearUpdate {
            fn_,
            fs,
            slip: true,
            slip_energy: e.max(0.0),
        }
    } else {
        LinearUpdate {
            fn_,
            fs: trial,
            slip: false,
            slip_energy: 0.0,
        }
    }
}
