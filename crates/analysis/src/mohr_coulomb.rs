//! Mohr–Coulomb strength parameters from virtual direct shear and triaxial tests (physics.md §6.2, §6.3).
//!
//! Envelope: τ = c + σ·tan φ, with cohesion c [Pa] and friction angle φ [deg] (the paper's Eq. 7 writes μ for
//! tan φ). Stresses are compression-positive, in Pa.
//!
//! - Direct shear: least squares on the points (σ_n,i, τ_i) ([`fit_direct_shear`]). Use it for the peak τ_B and,
//!   separately, for the residual τ.
//! - Triaxial, from (σ₃, σ₁) at failure with σ₁ = σ₃ + q_peak: the MIT s–t fit ([`fit_triaxial_st`]), the
//!   equivalent σ₁ = N_φ σ₃ + b regression ([`fit_triaxial_principal`]), the Cambridge p–q fit
//!   ([`fit_triaxial_cambridge`]) and the tangents of consecutive circle pairs ([`pair_tangents`]). On data that
//!   lie exactly on a Mohr–Coulomb envelope all four give the same c and φ; on real data they differ because
//!   each minimises the error in a different space, so do not mix them.

use serde::{Deserialize, Serialize};

use crate::error::{check_finite, check_min_len, check_same_len, AnalysisError, Result};
use crate::regression::{linear_fit, LinearFit, DEGENERATE_SPREAD};

const SIGMA_N: &str = "σ_n (normal stress) [Pa]";
const TAU: &str = "τ (shear stress) [Pa]";
const SIGMA3: &str = "σ₃ (confining stress) [Pa]";
const SIGMA1: &str = "σ₁ (major principal stress at failure) [Pa]";

/// Least-squares Mohr–Coulomb envelope τ = c + σ_n·tan φ from a direct shear series (physics.md §6.2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MohrCoulombFit {
    /// Cohesion c [Pa], the intercept of the fit. It can come out negative on scattered data (an apparent
    /// cohesion); it is reported as fitted.
    pub cohesion: f64,
    /// Friction angle φ [deg] = atan(tan φ); negative if τ falls with σ_n (check the data).
    pub friction_angle_deg: f64,
    /// Friction coefficient tan φ [-], the slope of the fit (the paper's μ in Eq. 7).
    pub tan_phi: f64,
    /// Coefficient of determination R² of the fit [-].
    pub r_squared: f64,
    /// Standard error of c [Pa]; `None` with only 2 points.
    pub se_cohesion: Option<f64>,
    /// Standard error of tan φ [-]; `None` with only 2 points.
    pub se_tan_phi: Option<f64>,
    /// Number of (σ_n, τ) points in the fit.
    pub n_points: usize,
}

impl MohrCoulombFit {
    /// Shear strength τ = c + σ·tan φ [Pa] of the fitted envelope at normal stress `sigma` [Pa].
    pub fn shear_strength(&self, sigma: f64) -> f64 {
        self.cohesion + sigma * self.tan_phi
    }
}

/// Fits τ = c + σ_n·tan φ by least squares to direct shear points (σ_n,i [Pa], τ_i [Pa]).
///
/// # Errors
/// Fewer than 2 points, lengths that differ, a non-finite value, or all σ_n equal.
pub fn fit_direct_shear(sigma_n: &[f64], tau: &[f64]) -> Result<MohrCoulombFit> {
    let f = linear_fit(SIGMA_N, sigma_n, TAU, tau)?;
    Ok(MohrCoulombFit {
        cohesion: f.intercept,
        friction_angle_deg: f.slope.atan().to_degrees(),
        tan_phi: f.slope,
        r_squared: f.r_squared,
        se_cohesion: f.se_intercept,
        se_tan_phi: f.se_slope,
        n_points: f.n_points,
    })
}

/// The regression space of a triaxial Mohr–Coulomb fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum TriaxialMethod {
    /// MIT s–t: x = s = (σ₁ + σ₃)/2, y = t = (σ₁ − σ₃)/2; slope tan α, sin φ = tan α, c = a/cos φ.
    St,
    /// Principal stresses: x = σ₃, y = σ₁; slope N_φ, sin φ = (N_φ − 1)/(N_φ + 1), c = b/(2√N_φ).
    Principal,
    /// Cambridge: x = p = (σ₁ + 2σ₃)/3, y = q = σ₁ − σ₃; slope M, sin φ = 3M/(6 + M),
    /// c = d(3 − sin φ)/(6 cos φ).
    CambridgePq,
}

/// Mohr–Coulomb parameters from a triaxial series (physics.md §6.3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TriaxialFit {
    /// Which regression produced this fit.
    pub method: TriaxialMethod,
    /// Cohesion c [Pa]. Can be negative on scattered data; reported as fitted.
    pub cohesion: f64,
    /// Friction angle φ [deg]. A negative value means the strength falls with confinement: check the data.
    pub friction_angle_deg: f64,
    /// sin φ [-].
    pub sin_phi: f64,
    /// tan φ [-].
    pub tan_phi: f64,
    /// The straight-line fit in the space of [`TriaxialFit::method`] (x, y and units as listed there, stresses
    /// in Pa; the slope is tan α, N_φ or M, the intercept a, b or d in Pa), with its R² and standard errors.
    pub regression: LinearFit,
}

/// Checks a triaxial series: equal lengths, ≥ 2 circles, finite values, σ₁ ≥ σ₃, and not all σ₃ equal.
fn check_triaxial(sigma3: &[f64], sigma1: &[f64]) -> Result<()> {
    check_same_len(SIGMA3, sigma3, SIGMA1, sigma1)?;
    check_min_len(
        "σ₃ (confining stress) [Pa] (one Mohr circle, e.g. an unconfined test, cannot determine φ)",
        sigma3,
        2,
    )?;
    check_finite(SIGMA3, sigma3)?;
    check_finite(SIGMA1, sigma1)?;
    if let Some(i) = sigma1.iter().zip(sigma3).position(|(s1, s3)| s1 < s3) {
        return Err(AnalysisError::OutOfRange {
            quantity: format!("σ₁ − σ₃ (deviator at failure) of circle {i} [Pa]"),
            value: sigma1[i] - sigma3[i],
            allowed: "[0, +inf) (triaxial compression: σ₁ ≥ σ₃)".to_owned(),
        });
    }
    let (lo, hi) = sigma3
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    if hi - lo <= DEGENERATE_SPREAD * lo.abs().max(hi.abs()) {
        return Err(AnalysisError::Degenerate {
            quantity: SIGMA3.to_owned(),
            reason: format!(
                "all {} circles have the same confinement ({lo}); circles at one σ₃ cannot determine φ",
                sigma3.len()
            ),
        });
    }
    Ok(())
}

/// Builds the fit from sin φ and the cohesion formula, rejecting sin φ outside (−1, 1).
fn finish(
    method: TriaxialMethod,
    regression: LinearFit,
    sin_phi: f64,
    slope_name: &str,
    slope_allowed: &str,
    cohesion_of: impl Fn(f64, f64) -> f64,
) -> Result<TriaxialFit> {
    if !(sin_phi > -1.0 && sin_phi < 1.0) {
        return Err(AnalysisError::OutOfRange {
            quantity: slope_name.to_owned(),
            value: regression.slope,
            allowed: format!("{slope_allowed} (so that |sin φ| < 1); the envelope is steeper than any friction angle"),
        });
    }
    let cos_phi = (1.0 - sin_phi * sin_phi).sqrt();
    Ok(TriaxialFit {
        method,
        cohesion: cohesion_of(sin_phi, cos_phi),
        friction_angle_deg: sin_phi.asin().to_degrees(),
        sin_phi,
        tan_phi: sin_phi / cos_phi,
        regression,
    })
}

/// MIT s–t fit (physics.md §6.3): s = (σ₁ + σ₃)/2, t = (σ₁ − σ₃)/2 [Pa]; fit t = a + s·tan α;
/// sin φ = tan α, c = a/cos φ.
///
/// `sigma3` is the confinement σ₃ [Pa] and `sigma1` the major principal stress at failure
/// σ₁ = σ₃ + q_peak [Pa], one entry per test.
///
/// # Errors
/// Fewer than 2 circles (a single, e.g. unconfined, circle cannot give φ), lengths that differ, non-finite values,
/// σ₁ < σ₃, all σ₃ equal, or a fitted tan α outside (−1, 1).
pub fn fit_triaxial_st(sigma3: &[f64], sigma1: &[f64]) -> Result<TriaxialFit> {
    check_triaxial(sigma3, sigma1)?;
    let s: Vec<f64> = sigma1
        .iter()
        .zip(sigma3)
        .map(|(a, b)| 0.5 * (a + b))
        .collect();
    let t: Vec<f64> = sigma1
        .iter()
        .zip(sigma3)
        .map(|(a, b)| 0.5 * (a - b))
        .collect();
    let f = linear_fit("s = (σ₁ + σ₃)/2 [Pa]", &s, "t = (σ₁ − σ₃)/2 [Pa]", &t)?;
    finish(
        TriaxialMethod::St,
        f,
        f.slope,
        "tan α (slope of t against s) [-]",
        "(-1, 1)",
        |_, cos| f.intercept / cos,
    )
}

/// Principal-stress fit (physics.md §6.3): σ₁ = N_φ·σ₃ + b; sin φ = (N_φ − 1)/(N_φ + 1), c = b/(2√N_φ).
///
/// Same arguments as [`fit_triaxial_st`] (σ₃, σ₁ in Pa).
///
/// # Errors
/// As [`fit_triaxial_st`], with N_φ ≤ 0 rejected instead of |tan α| ≥ 1.
pub fn fit_triaxial_principal(sigma3: &[f64], sigma1: &[f64]) -> Result<TriaxialFit> {
    check_triaxial(sigma3, sigma1)?;
    let f = linear_fit(SIGMA3, sigma3, SIGMA1, sigma1)?;
    let n_phi = f.slope;
    let sin_phi = if n_phi > 0.0 {
        (n_phi - 1.0) / (n_phi + 1.0)
    } else {
        f64::NAN
    };
    finish(
        TriaxialMethod::Principal,
        f,
        sin_phi,
        "N_φ (slope of σ₁ against σ₃) [-]",
        "(0, +inf)",
        |_, _| f.intercept / (2.0 * n_phi.sqrt()),
    )
}

/// Cambridge p–q fit (physics.md §6.3): p = (σ₁ + 2σ₃)/3, q = σ₁ − σ₃ [Pa]; q = d + M·p;
/// M = 6 sin φ/(3 − sin φ), so sin φ = 3M/(6 + M), and c = d(3 − sin φ)/(6 cos φ).
///
/// Same arguments as [`fit_triaxial_st`] (σ₃, σ₁ in Pa).
///
/// # Errors
/// As [`fit_triaxial_st`], with M outside (−1.5, 3) rejected instead of |tan α| ≥ 1.
pub fn fit_triaxial_cambridge(sigma3: &[f64], sigma1: &[f64]) -> Result<TriaxialFit> {
    check_triaxial(sigma3, sigma1)?;
    let p: Vec<f64> = sigma1
        .iter()
        .zip(sigma3)
        .map(|(a, b)| (a + 2.0 * b) / 3.0)
        .collect();
    let q: Vec<f64> = sigma1.iter().zip(sigma3).map(|(a, b)| a - b).collect();
    let f = linear_fit("p = (σ₁ + 2σ₃)/3 [Pa]", &p, "q = σ₁ − σ₃ [Pa]", &q)?;
    let m = f.slope;
    let sin_phi = if m > -1.5 && m < 3.0 {
        3.0 * m / (6.0 + m)
    } else {
        f64::NAN
    };
    finish(
        TriaxialMethod::CambridgePq,
        f,
        sin_phi,
        "M (slope of q against p) [-]",
        "(-1.5, 3)",
        |sin, cos| f.intercept * (3.0 - sin) / (6.0 * cos),
    )
}

/// The common tangent of two Mohr circles, one element of [`pair_tangents`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PairTangent {
    /// Index (in the caller's arrays) of the circle with the lower σ₃.
    pub index_low: usize,
    /// Index (in the caller's arrays) of the circle with the higher σ₃.
    pub index_high: usize,
    /// σ₃ of the lower circle [Pa].
    pub sigma3_low: f64,
    /// σ₃ of the higher circle [Pa].
    pub sigma3_high: f64,
    /// Cohesion c [Pa] of the tangent line.
    pub cohesion: f64,
    /// Friction angle φ [deg] of the tangent line.
    pub friction_angle_deg: f64,
    /// sin φ [-] = (t₂ − t₁)/(s₂ − s₁).
    pub sin_phi: f64,
}

/// Tangent lines (c, φ) common to each consecutive pair of Mohr circles, ordered by σ₃ (physics.md §6.3).
///
/// A line τ = c + σ tan φ touches the circle of centre s and radius t when c·cos φ + s·sin φ = t, so for two
/// circles sin φ = (t₂ − t₁)/(s₂ − s₁) and c = (t₁ − s₁ sin φ)/cos φ. A φ that falls with σ₃ shows a curved
/// (concave) envelope. With n circles the result has n − 1 entries.
///
/// # Errors
/// As [`fit_triaxial_st`]; also two consecutive circles with the same σ₃ or s, or a pair with no common
/// tangent (one circle inside the other, |sin φ| ≥ 1). The error names the pair.
pub fn pair_tangents(sigma3: &[f64], sigma1: &[f64]) -> Result<Vec<PairTangent>> {
    check_triaxial(sigma3, sigma1)?;
    let mut order: Vec<usize> = (0..sigma3.len()).collect();
    order.sort_by(|&i, &j| sigma3[i].total_cmp(&sigma3[j]));
    let st = |i: usize| (0.5 * (sigma1[i] + sigma3[i]), 0.5 * (sigma1[i] - sigma3[i]));
    order
        .windows(2)
        .map(|w| {
            let (lo, hi) = (w[0], w[1]);
            let (s1, t1) = st(lo);
            let (s2, t2) = st(hi);
            let pair = format!("circles {lo} and {hi} (σ₃ = {} and {} Pa)", sigma3[lo], sigma3[hi]);
            if sigma3[hi] - sigma3[lo] <= DEGENERATE_SPREAD * sigma3[hi].abs() || s2 == s1 {
                return Err(AnalysisError::Degenerate {
                    quantity: pair,
                    reason: "the two circles have the same σ₃ or the same centre s; no tangent is defined".to_owned(),
                });
            }
            let sin_phi = (t2 - t1) / (s2 - s1);
            if !(sin_phi > -1.0 && sin_phi < 1.0) {
                return Err(AnalysisError::OutOfRange {
                    quantity: format!("sin φ of the common tangent of {pair} [-]"),
                    value: sin_phi,
                    allowed: "(-1, 1); one circle lies inside the other".to_owned(),
                });
            }
            let cos_phi = (1.0 - sin_phi * sin_phi).sqrt();
            Ok(PairTangent {
                index_low: lo,
                index_high: hi,
                sigma3_low: sigma3[lo],
                sigma3_high: sigma3[hi],
                cohesion: (t1 - s1 * sin_phi) / cos_phi,
                friction_angle_deg: sin_phi.asin().to_degrees(),
                sin_phi,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    const C: f64 = 5.0e3;
    const PHI_DEG: f64 = 30.0;
    /// The paper's four direct shear normal stresses [Pa].
    const SIGMA_DS: [f64; 4] = [48.7e3, 54.1e3, 66.7e3, 79.4e3];
    /// Four confinements [Pa] for the triaxial tests.
    const SIGMA3_TX: [f64; 4] = [25e3, 50e3, 100e3, 200e3];

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    /// σ₁ at failure on the exact envelope: σ₁ = N_φ σ₃ + 2c√N_φ.
    fn exact_sigma1(c: f64, phi_deg: f64, s3: &[f64]) -> Vec<f64> {
        let s = phi_deg.to_radians().sin();
        let n = (1.0 + s) / (1.0 - s);
        s3.iter().map(|v| n * v + 2.0 * c * n.sqrt()).collect()
    }

    #[test]
    fn direct_shear_exact_recovery() {
        let tan = PHI_DEG.to_radians().tan();
        let tau: Vec<f64> = SIGMA_DS.iter().map(|s| C + s * tan).collect();
        let f = fit_direct_shear(&SIGMA_DS, &tau).unwrap();
        assert!(rel(f.cohesion, C) < 1e-9, "c = {}", f.cohesion);
        assert!(rel(f.tan_phi, tan) < 1e-9);
        assert!(rel(f.friction_angle_deg, PHI_DEG) < 1e-9);
        assert!((f.r_squared - 1.0).abs() < 1e-12);
        assert!(f.se_cohesion.unwrap() < 1e-6 * C);
        assert_eq!(f.n_points, 4);
        assert!(rel(f.shear_strength(60e3), C + 60e3 * tan) < 1e-12);
    }

    #[test]
    fn direct_shear_with_noise() {
        let tan = PHI_DEG.to_radians().tan();
        let noise = [300.0, -450.0, 200.0, -100.0];
        let tau: Vec<f64> = SIGMA_DS
            .iter()
            .zip(noise)
            .map(|(s, e)| C + s * tan + e)
            .collect();
        let f = fit_direct_shear(&SIGMA_DS, &tau).unwrap();
        assert!(
            f.r_squared < 1.0 && f.r_squared > 0.9,
            "R² = {}",
            f.r_squared
        );
        let (se_c, se_t) = (f.se_cohesion.unwrap(), f.se_tan_phi.unwrap());
        assert!(se_c > 0.0 && se_t > 0.0);
        // The truth lies within 3 standard errors of the estimate.
        assert!(
            (f.cohesion - C).abs() < 3.0 * se_c,
            "c = {} ± {se_c}",
            f.cohesion
        );
        assert!(
            (f.tan_phi - tan).abs() < 3.0 * se_t,
            "tanφ = {} ± {se_t}",
            f.tan_phi
        );
    }

    #[test]
    fn direct_shear_two_points_and_errors() {
        let f = fit_direct_shear(&[50e3, 80e3], &[30e3, 45e3]).unwrap();
        assert_eq!((f.se_cohesion, f.se_tan_phi), (None, None));
        assert!(rel(f.tan_phi, 0.5) < 1e-12 && rel(f.cohesion, 5e3) < 1e-12);
        assert!(matches!(
            fit_direct_shear(&[50e3], &[30e3]),
            Err(AnalysisError::TooFewPoints { .. })
        ));
        assert!(matches!(
            fit_direct_shear(&[50e3, 50e3, 50e3], &[1.0, 2.0, 3.0]),
            Err(AnalysisError::Degenerate { .. })
        ));
        let e = fit_direct_shear(&[50e3, f64::NAN], &[1.0, 2.0]).unwrap_err();
        assert!(e.to_string().contains("σ_n"), "{e}");
    }

    #[test]
    fn triaxial_methods_agree_on_exact_data() {
        let s1 = exact_sigma1(C, PHI_DEG, &SIGMA3_TX);
        let st = fit_triaxial_st(&SIGMA3_TX, &s1).unwrap();
        let pr = fit_triaxial_principal(&SIGMA3_TX, &s1).unwrap();
        let cam = fit_triaxial_cambridge(&SIGMA3_TX, &s1).unwrap();
        for f in [st, pr, cam] {
            assert!(
                rel(f.cohesion, C) < 1e-9,
                "{:?}: c = {}",
                f.method,
                f.cohesion
            );
            assert!(rel(f.friction_angle_deg, PHI_DEG) < 1e-9, "{:?}", f.method);
            assert!(rel(f.sin_phi, 0.5) < 1e-9);
            assert!(rel(f.tan_phi, PHI_DEG.to_radians().tan()) < 1e-9);
            assert!((f.regression.r_squared - 1.0).abs() < 1e-12);
        }
        // The regressions' own slopes: tan α = sin φ = 0.5, N_φ = 3, M = 6·0.5/2.5 = 1.2.
        assert!(rel(st.regression.slope, 0.5) < 1e-9);
        assert!(rel(pr.regression.slope, 3.0) < 1e-9);
        assert!(rel(cam.regression.slope, 1.2) < 1e-9);
        assert!(rel(st.cohesion, pr.cohesion) < 1e-9);
        assert!(rel(st.friction_angle_deg, pr.friction_angle_deg) < 1e-9);
    }

    #[test]
    fn pair_tangents_equal_global_fit_on_exact_data() {
        // Given out of order on purpose: the pairs follow σ₃.
        let s3 = [100e3, 25e3, 200e3, 50e3];
        let s1 = exact_sigma1(C, PHI_DEG, &s3);
        let pairs = pair_tangents(&s3, &s1).unwrap();
        assert_eq!(pairs.len(), 3);
        let order: Vec<(usize, usize)> =
            pairs.iter().map(|p| (p.index_low, p.index_high)).collect();
        assert_eq!(order, vec![(1, 3), (3, 0), (0, 2)]);
        let global = fit_triaxial_st(&s3, &s1).unwrap();
        for p in &pairs {
            assert!(rel(p.cohesion, global.cohesion) < 1e-9, "{p:?}");
            assert!(
                rel(p.friction_angle_deg, global.friction_angle_deg) < 1e-9,
                "{p:?}"
            );
            assert!(p.sigma3_low < p.sigma3_high);
        }
    }

    #[test]
    fn pair_tangents_show_curvature() {
        // φ falls with confinement (35°, 33°, 30°, 26° secant-style): consecutive tangents must fall too.
        let phis = [35.0, 33.0, 30.0, 26.0];
        let s1: Vec<f64> = SIGMA3_TX
            .iter()
            .zip(phis)
            .map(|(&s3, phi)| exact_sigma1(C, phi, &[s3])[0])
            .collect();
        let pairs = pair_tangents(&SIGMA3_TX, &s1).unwrap();
        assert!(pairs
            .windows(2)
            .all(|w| w[1].friction_angle_deg < w[0].friction_angle_deg));
        let global = fit_triaxial_st(&SIGMA3_TX, &s1).unwrap();
        assert!(global.regression.r_squared < 1.0);
        assert!(global.regression.se_slope.unwrap() > 0.0);
    }

    #[test]
    fn triaxial_bad_input() {
        // One circle (unconfined): no φ.
        let e = fit_triaxial_st(&[0.0], &[40e3]).unwrap_err();
        assert!(matches!(
            e,
            AnalysisError::TooFewPoints {
                got: 1,
                need: 2,
                ..
            }
        ));
        assert!(e.to_string().contains("unconfined"), "{e}");
        // Same σ₃ everywhere.
        assert!(matches!(
            fit_triaxial_principal(&[50e3, 50e3], &[150e3, 160e3]),
            Err(AnalysisError::Degenerate { .. })
        ));
        // σ₁ < σ₃.
        let e = fit_triaxial_cambridge(&[50e3, 100e3], &[40e3, 300e3]).unwrap_err();
        assert!(matches!(e, AnalysisError::OutOfRange { .. }), "{e}");
        // An envelope steeper than any friction angle: σ₃ falls while σ₁ rises.
        let (s3, s1) = ([100e3, 50e3], [200e3, 400e3]);
        let e = fit_triaxial_st(&s3, &s1).unwrap_err();
        assert!(e.to_string().contains("tan α"), "{e}");
        assert!(fit_triaxial_principal(&s3, &s1)
            .unwrap_err()
            .to_string()
            .contains("N_φ"));
        assert!(fit_triaxial_cambridge(&s3, &s1)
            .unwrap_err()
            .to_string()
            .contains("M ("));
        assert!(pair_tangents(&s3, &s1).is_err());
        assert!(matches!(
            fit_triaxial_st(&[1.0, 2.0], &[3.0]),
            Err(AnalysisError::LengthMismatch { .. })
        ));
    }

    #[test]
    fn serializes_to_json() {
        let s1 = exact_sigma1(C, PHI_DEG, &SIGMA3_TX);
        let f = fit_triaxial_st(&SIGMA3_TX, &s1).unwrap();
        let json = serde_json::to_string(&f).unwrap();
        let back: TriaxialFit = serde_json::from_str(&json).unwrap();
        assert_eq!(back.method, TriaxialMethod::St);
        assert!(rel(back.cohesion, f.cohesion) < 1e-15);
        let two = fit_direct_shear(&[50e3, 80e3], &[30e3, 45e3]).unwrap();
        assert!(serde_json::to_string(&two)
            .unwrap()
            .contains("\"se_cohesion\":null"));
    }
}
