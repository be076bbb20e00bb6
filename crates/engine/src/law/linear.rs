//! Linear contact model with Coulomb friction (physics.md §2), and its stiffness conventions (§2.2).

use crate::balls::own_or_model;
use crate::lanes::{Real, V3};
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
    /// The Hertz–Mindlin law (PFC5 `hertz`, [`super::hertz`]): F_n = h_n U^{3/2} and k_s = h_s √U,
    /// with h_n, h_s from G, ν and R̃ = 2R_A R_B/(R_A + R_B) (R̃ = 2R on a wall: a flat of the
    /// balls' material, whose own stiffnesses are then not used). The contacts keep h_n, h_s [N/m^{3/2}] where the other
    /// conventions keep k_n, k_s.
    Hertz {
        /// Shear modulus G (PFC5 `hz_shear`) [Pa].
        shear_modulus: f64,
        /// Poisson's ratio ν (PFC5 `hz_poiss`) [-].
        poisson: f64,
        /// What the shear spring keeps from step to step ([`super::hertz::ShearHistory`]).
        shear_history: super::hertz::ShearHistory,
    },
}

/// A ball as the stiffness conventions see it: its radius and its own stiffnesses and modulus.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BallStiffness {
    /// Radius R [m].
    pub radius: f64,
    /// The ball's own normal stiffness k_n [N/m] (`ball_series` only); NaN: the model's.
    pub kn: f64,
    /// The ball's own shear stiffness k_s [N/m] (`ball_series` only); NaN: the model's.
    pub ks: f64,
    /// The ball's own modulus E [Pa] (`deformability` only); NaN: the model's.
    pub emod: f64,
}

/// Two springs of stiffness `a` and `b` [N/m] in series, ab/(a + b) [N/m] (0 when both are 0).
/// Equal springs give exactly a/2.
#[inline]
fn series(a: f64, b: f64) -> f64 {
    if a == b {
        0.5 * a
    } else if a + b > 0.0 {
        a * b / (a + b)
    } else {
        0.0
    }
}

impl StiffnessConvention {
    /// (k_n, k_s) [N/m] of a ball–ball contact between balls `a` and `b` ((h_n, h_s)
    /// [N/m^{3/2}] under `hertz`). Under `ball_series`
    /// each ball brings its own stiffnesses (or the model's where it has none), in series
    /// (PFC4); under `deformability` its own modulus (or E*), the two halves in series;
    /// `contact` reads nothing of the balls.
    #[inline]
    pub fn ball_ball(&self, a: BallStiffness, b: BallStiffness) -> (f64, f64) {
        match *self {
            StiffnessConvention::Contact { kn, ks } => (kn, ks),
            StiffnessConvention::BallSeries { kn, ks } => (
                series(own_or_model(kn, a.kn), own_or_model(kn, b.kn)),
                series(own_or_model(ks, a.ks), own_or_model(ks, b.ks)),
            ),
            StiffnessConvention::Deformability { emod, kratio } => {
                let (ra, rb) = (a.radius, b.radius);
                let r = ra.min(rb);
                let (ea, eb) = (own_or_model(emod, a.emod), own_or_model(emod, b.emod));
                let kn = if ea == eb {
                    std::f64::consts::PI * r * r * ea / (ra + rb)
                } else {
                    // The two balls' halves in series: A/(R_A/E_A + R_B/E_B).
                    std::f64::consts::PI * r * r / (ra / ea + rb / eb)
                };
                (kn, kn / kratio)
            }
            StiffnessConvention::Hertz {
                shear_modulus,
                poisson,
                ..
            } => super::hertz::coefficients(
                shear_modulus,
                poisson,
                super::hertz::effective_radius(a.radius, b.radius),
            ),
        }
    }

    /// True for the Hertz–Mindlin law, whose contacts keep the coefficients h_n, h_s
    /// [N/m^{3/2}] of √U in the place of k_n, k_s.
    pub fn is_hertz(&self) -> bool {
        matches!(self, StiffnessConvention::Hertz { .. })
    }

    /// True for the Hertz–Mindlin law with [`super::hertz::ShearHistory::Displacement`].
    pub fn keeps_shear_displacement(&self) -> bool {
        matches!(
            self,
            StiffnessConvention::Hertz {
                shear_history: super::hertz::ShearHistory::Displacement,
                ..
            }
        )
    }

    /// (k_n, k_s) [N/m] of a contact between ball `ball` and a wall whose own stiffnesses are
    /// `wall_kn`, `wall_ks` [N/m]; `from_modulus`: the wall takes its stiffness from the
    /// convention ([`crate::Wall::modulus_stiffness`]).
    ///
    /// `contact` uses the wall's values directly; `ball_series` puts them in series with the
    /// ball's (its own, or the model's); `deformability` uses the wall's values, or with
    /// `from_modulus` k_n = πR·E* (A = πR², L = R: a wall adds nothing to L, physics.md §2.2),
    /// k_s = k_n/κ*.
    #[inline]
    pub fn ball_wall(
        &self,
        ball: BallStiffness,
        wall_kn: f64,
        wall_ks: f64,
        from_modulus: bool,
    ) -> (f64, f64) {
        match *self {
            StiffnessConvention::BallSeries { kn, ks } => (
                series(own_or_model(kn, ball.kn), wall_kn),
                series(own_or_model(ks, ball.ks), wall_ks),
            ),
            StiffnessConvention::Deformability { emod, kratio } if from_modulus => {
                let kn = std::f64::consts::PI * ball.radius * own_or_model(emod, ball.emod);
                (kn, kn / kratio)
            }
            StiffnessConvention::Hertz {
                shear_modulus,
                poisson,
                ..
            } => super::hertz::coefficients(shear_modulus, poisson, 2.0 * ball.radius),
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

/// Result of one linear force update of a contact (or of eight lanes of contacts).
#[derive(Debug, Clone, Copy)]
pub struct LinearUpdate<T: Real = f64> {
    /// Normal force F_n (compression +) [N].
    pub fn_: T,
    /// Shear force on B, F_s [N].
    pub fs: V3<T>,
    /// True when the Coulomb limit was reached (the contact slides).
    pub slip: T::Mask,
    /// Energy dissipated by slip this step, ΔE_μ ≥ 0 [J]; 0 unless asked for (`energy`).
    pub slip_energy: T,
}

/// Linear force–displacement law, absolute normal force (lin_mode 0; physics.md §2.1).
///
/// `overlap` is U = −g [m]; `fs_rot` the previous shear force already rotated into the current contact
/// plane; `dds` the shear displacement increment Δδ_s [m]; `newly_active` scales the shear increment by
/// the fraction of the step spent in contact, with `ddn` the normal increment Δδ_n [m]. Without
/// overlap nothing acts. The slip energy is computed only when `energy` is true (a run that keeps
/// no energy balance skips its three divisions).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn linear_law<T: Real>(
    kn: T,
    ks: T,
    mu: T,
    overlap: T,
    fs_rot: V3<T>,
    dds: V3<T>,
    ddn: T,
    newly_active: T::Mask,
    energy: bool,
) -> LinearUpdate<T> {
    let (zero, one) = (T::splat(0.0), T::splat(1.0));
    let touching = overlap.gt(zero);
    let scaled = newly_active & ddn.lt(zero);
    let mut dds = dds;
    if T::any(scaled) {
        // −U/Δδ_n, clamped to [0, 1]: fraction of the approach done in contact.
        let corr = -overlap / ddn;
        let corr = T::select(corr.lt(zero), zero, corr);
        let corr = T::select(corr.gt(one), one, corr);
        dds = V3::select(scaled, dds.scale(corr), dds);
    }
    let fn_ = kn * overlap;
    let trial = fs_rot - dds.scale(ks);
    let limit = mu * fn_;
    let t2 = trial.dot(trial);
    let slides = touching & t2.gt(limit * limit);
    let mut fs = V3::select(touching, trial, V3::splat(0.0));
    let mut slip_energy = zero;
    if T::any(slides) {
        let fs_slip = trial.scale(limit / t2.sqrt());
        fs = V3::select(slides, fs_slip, fs);
        if energy {
            // Slip displacement = total − elastic; dissipated work −½(F_old + F_new)·Δδ_slip.
            let elastic = V3::select(ks.gt(zero), (fs_rot - fs_slip).div_by(ks), V3::splat(0.0));
            let e = T::splat(-0.5) * (fs_rot + fs_slip).dot(dds - elastic);
            slip_energy = T::select(slides & e.gt(zero), e, zero);
        }
    }
    LinearUpdate {
        fn_: T::select(touching, fn_, zero),
        fs,
        slip: slides,
        slip_energy,
    }
}
