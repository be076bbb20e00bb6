//! Stiffness from a triaxial stress–strain curve (physics.md §6.4).
//!
//! The curve is three equally long series sampled from the start of deviatoric loading: axial strain ε_a [-],
//! volumetric strain ε_v [-] (both compression-positive) and deviator q = σ₁ − σ₃ [Pa]. Every quantity is taken
//! relative to the first sample (ε_a,0, ε_v,0, q₀), so a curve that starts at a small isotropic offset is fine.
//!
//! - Peak: q_peak = max q (the first sample if the maximum repeats).
//! - Secant modulus E₅₀ = (Δq_peak/2)/Δε_a,50, where Δε_a,50 is the axial strain at the first crossing of
//!   q₀ + Δq_peak/2 before the peak, linearly interpolated between samples, and Δq_peak = q_peak − q₀.
//! - Poisson's ratio ν = (Δε_a − Δε_v)/(2Δε_a) = −Δε_r/Δε_a over the same range (start → half peak).
//! - Initial tangent E₀: least-squares slope of q against ε_a over 0–30 % of Δq_peak (the samples from the start
//!   up to the first crossing of q₀ + 0.3·Δq_peak, plus the interpolated crossing point itself, so that a coarse
//!   curve still gives at least two points).

use serde::{Deserialize, Serialize};

use crate::error::{
    check_finite, check_in_half_open, check_min_len, check_same_len, AnalysisError, Result,
};
use crate::regression::linear_fit;

const EPS_A: &str = "ε_a (axial strain, compression +) [-]";
const EPS_V: &str = "ε_v (volumetric strain, compression +) [-]";
const Q: &str = "q (deviator σ₁ − σ₃) [Pa]";

/// Default upper bound of the E₀ fitting range, as a fraction of Δq_peak (0–30 %).
pub const DEFAULT_E0_FRACTION: f64 = 0.3;

/// Peak and stiffness of a triaxial curve (physics.md §6.4).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TriaxialModuli {
    /// Peak deviator q_peak [Pa] (absolute value, not relative to q₀).
    pub q_peak: f64,
    /// Index of the peak sample in the input series.
    pub peak_index: usize,
    /// Axial strain at the peak, relative to the start, Δε_a,peak [-].
    pub eps_a_peak: f64,
    /// Secant modulus E₅₀ [Pa] = (Δq_peak/2)/Δε_a,50.
    pub e50: f64,
    /// Axial strain at half the peak deviator, relative to the start, Δε_a,50 [-].
    pub eps_a_50: f64,
    /// Volumetric strain at half the peak deviator, relative to the start, Δε_v,50 [-].
    pub eps_v_50: f64,
    /// Poisson's ratio ν [-] = (Δε_a,50 − Δε_v,50)/(2Δε_a,50).
    pub poisson_ratio: f64,
    /// Initial tangent modulus E₀ [Pa]: least-squares slope of q against ε_a over 0–`e0_fraction` of Δq_peak.
    pub e0: f64,
    /// Coefficient of determination R² of the E₀ fit [-].
    pub e0_r_squared: f64,
    /// Number of points in the E₀ fit (the interpolated crossing point included).
    pub e0_points: usize,
    /// Upper bound of the E₀ range as a fraction of Δq_peak [-].
    pub e0_fraction: f64,
}

/// [`triaxial_moduli_with`] with the E₀ range 0–30 % of Δq_peak ([`DEFAULT_E0_FRACTION`]).
///
/// # Errors
/// See [`triaxial_moduli_with`].
pub fn triaxial_moduli(eps_a: &[f64], eps_v: &[f64], q: &[f64]) -> Result<TriaxialModuli> {
    triaxial_moduli_with(eps_a, eps_v, q, DEFAULT_E0_FRACTION)
}

/// Linear interpolation of the first upward crossing of `target` by `q` in `q[..=end]`:
/// returns (index i of the first sample with q[i] ≥ target, fraction w in (0, 1] between i − 1 and i).
fn first_crossing(q: &[f64], end: usize, target: f64) -> Option<(usize, f64)> {
    let i = (1..=end).find(|&i| q[i] >= target)?;
    let dq = q[i] - q[i - 1];
    let w = if dq > 0.0 {
        ((target - q[i - 1]) / dq).clamp(0.0, 1.0)
    } else {
        1.0
    };
    Some((i, w))
}

fn lerp(v: &[f64], i: usize, w: f64) -> f64 {
    v[i - 1] + w * (v[i] - v[i - 1])
}

/// Peak deviator, E₅₀, ν and E₀ of a triaxial curve (physics.md §6.4); see the module docs for the definitions.
///
/// `eps_a` and `eps_v` are the axial and volumetric strains [-] (compression +), `q` the deviator [Pa], all from
/// the start of deviatoric loading; `e0_fraction` [-] in (0, 1] bounds the E₀ range (0.3 in the paper's usage).
///
/// # Errors
/// Series of different lengths or with fewer than 2 samples, non-finite values, `e0_fraction` outside (0, 1],
/// a curve whose deviator never rises above its start (Δq_peak ≤ 0), or a non-positive axial strain at half
/// peak (the strain must grow with loading).
pub fn triaxial_moduli_with(
    eps_a: &[f64],
    eps_v: &[f64],
    q: &[f64],
    e0_fraction: f64,
) -> Result<TriaxialModuli> {
    check_same_len(EPS_A, eps_a, Q, q)?;
    check_same_len(EPS_V, eps_v, Q, q)?;
    check_min_len(Q, q, 2)?;
    check_finite(EPS_A, eps_a)?;
    check_finite(EPS_V, eps_v)?;
    check_finite(Q, q)?;
    check_in_half_open(
        "e0_fraction (E₀ range as a fraction of q_peak) [-]",
        e0_fraction,
        0.0,
        1.0,
    )?;

    let mut peak_index = 0;
    for (i, &v) in q.iter().enumerate() {
        if v > q[peak_index] {
            peak_index = i;
        }
    }
    let (q0, ea0, ev0) = (q[0], eps_a[0], eps_v[0]);
    let dq_peak = q[peak_index] - q0;
    if peak_index == 0 || dq_peak <= 0.0 {
        return Err(AnalysisError::Degenerate {
            quantity: Q.to_owned(),
            reason: format!(
                "the deviator never rises above its starting value q₀ = {q0} Pa, so there is no peak to \
                 measure a modulus against"
            ),
        });
    }

    // E50 and ν at the first crossing of half the peak (exists: q[peak] - q0 > dq_peak/2).
    let half = q0 + 0.5 * dq_peak;
    let (i50, w50) =
        first_crossing(q, peak_index, half).ok_or_else(|| AnalysisError::Degenerate {
            quantity: Q.to_owned(),
            reason: "no crossing of q_peak/2 before the peak".to_owned(),
        })?;
    let eps_a_50 = lerp(eps_a, i50, w50) - ea0;
    let eps_v_50 = lerp(eps_v, i50, w50) - ev0;
    if eps_a_50 <= 0.0 {
        return Err(AnalysisError::OutOfRange {
            quantity: "Δε_a,50 (axial strain at q_peak/2 from the start) [-]".to_owned(),
            value: eps_a_50,
            allowed: "(0, +inf): the axial strain must grow with the deviator (compression +)"
                .to_owned(),
        });
    }
    let e50 = 0.5 * dq_peak / eps_a_50;
    let poisson_ratio = (eps_a_50 - eps_v_50) / (2.0 * eps_a_50);

    // E0: samples from the start to the first crossing of the E0 bound, ending at the interpolated crossing.
    let bound = q0 + e0_fraction * dq_peak;
    let (mut xs, mut ys) = (Vec::new(), Vec::new());
    let (i30, w30) =
        first_crossing(q, peak_index, bound).ok_or_else(|| AnalysisError::Degenerate {
            quantity: Q.to_owned(),
            reason: "no crossing of e0_fraction·q_peak before the peak".to_owned(),
        })?;
    xs.extend_from_slice(&eps_a[..i30]);
    ys.extend_from_slice(&q[..i30]);
    xs.push(lerp(eps_a, i30, w30));
    ys.push(bound);
    let fit = linear_fit(
        "ε_a over the E₀ range (0 to e0_fraction·q_peak) [-]",
        &xs,
        "q over the E₀ range [Pa]",
        &ys,
    )?;

    Ok(TriaxialModuli {
        q_peak: q[peak_index],
        peak_index,
        eps_a_peak: eps_a[peak_index] - ea0,
        e50,
        eps_a_50,
        eps_v_50,
        poisson_ratio,
        e0: fit.slope,
        e0_r_squared: fit.r_squared,
        e0_points: fit.n_points,
        e0_fraction,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    /// Linear elastic to ε = 1 %, then softening; ε_v = (1 − 2ν)ε_a throughout.
    #[test]
    fn linear_elastic_curve() {
        let (e, nu) = (20e6, 0.281);
        let n = 201;
        let eps: Vec<f64> = (0..n).map(|i| 0.02 * i as f64 / (n - 1) as f64).collect();
        let q: Vec<f64> = eps
            .iter()
            .map(|&x| {
                if x <= 0.01 {
                    e * x
                } else {
                    e * 0.01 - 0.5 * e * (x - 0.01)
                }
            })
            .collect();
        let ev: Vec<f64> = eps.iter().map(|&x| (1.0 - 2.0 * nu) * x).collect();
        let m = triaxial_moduli(&eps, &ev, &q).unwrap();
        assert_eq!(m.peak_index, 100);
        assert!(rel(m.q_peak, e * 0.01) < 1e-12);
        assert!(rel(m.eps_a_peak, 0.01) < 1e-12);
        assert!(rel(m.e50, e) < 1e-9, "E50 = {}", m.e50);
        assert!(rel(m.eps_a_50, 0.005) < 1e-9);
        assert!(rel(m.poisson_ratio, nu) < 1e-9, "ν = {}", m.poisson_ratio);
        assert!(rel(m.e0, e) < 1e-9, "E0 = {}", m.e0);
        // 0.3·q_peak at ε = 0.003: samples 0..=30 (ε = 0.0001 i), the last one exactly on the bound.
        assert_eq!(m.e0_points, 31);
    }

    /// Offsets at the start (isotropic stage) are subtracted.
    #[test]
    fn start_offsets_are_subtracted() {
        let (e, nu) = (5e6, 0.25);
        let eps: Vec<f64> = (0..=50).map(|i| 0.001 + 1e-4 * i as f64).collect();
        let q: Vec<f64> = eps.iter().map(|&x| 2e3 + e * (x - 0.001)).collect();
        let ev: Vec<f64> = eps
            .iter()
            .map(|&x| 0.002 + (1.0 - 2.0 * nu) * (x - 0.001))
            .collect();
        let m = triaxial_moduli(&eps, &ev, &q).unwrap();
        assert!(rel(m.e50, e) < 1e-9 && rel(m.e0, e) < 1e-9);
        assert!(rel(m.poisson_ratio, nu) < 1e-9);
        assert_eq!(m.peak_index, 50);
    }

    /// Hyperbolic (Kondner) curve q = ε/(a + bε): E_i = 1/a, and at q₅₀ = q_peak/2, ε₅₀ = a q₅₀/(1 − b q₅₀),
    /// so E₅₀ = (1 − b q₅₀)/a exactly.
    #[test]
    fn hyperbolic_curve() {
        let (a, b) = (1.0 / 10e6, 1.0 / 200e3); // E_i = 10 MPa, q_ult = 200 kPa
        let n = 10_001;
        let eps_max = 0.15;
        let eps: Vec<f64> = (0..n)
            .map(|i| eps_max * i as f64 / (n - 1) as f64)
            .collect();
        let q: Vec<f64> = eps.iter().map(|&x| x / (a + b * x)).collect();
        let nu = 0.3;
        let ev: Vec<f64> = eps.iter().map(|&x| (1.0 - 2.0 * nu) * x).collect();
        let m = triaxial_moduli(&eps, &ev, &q).unwrap();
        let q_peak = eps_max / (a + b * eps_max);
        assert_eq!(m.peak_index, n - 1);
        assert!(rel(m.q_peak, q_peak) < 1e-12);
        let q50 = 0.5 * q_peak;
        let e50_exact = (1.0 - b * q50) / a;
        // Linear interpolation on a 1.5e-5 strain grid: error O(h²); measured 9.3e-8 relative.
        assert!(
            rel(m.e50, e50_exact) < 5e-7,
            "E50 = {} vs {e50_exact}",
            m.e50
        );
        assert!(rel(m.eps_a_50, a * q50 / (1.0 - b * q50)) < 5e-7);
        assert!(rel(m.poisson_ratio, nu) < 1e-9);
        // E0 against the continuous least-squares slope of q over [0, X], X = ε at 0.3·q_peak:
        // 12a/(b²X³)·[(a/b + X/2)·ln(1 + bX/a) − X]. The samples are a 1.5e-5 grid plus the interpolated end
        // point; measured difference 5.9e-5 relative (discretisation O(h/X)).
        let q30 = 0.3 * q_peak;
        let x = a * q30 / (1.0 - b * q30);
        let e0_cont =
            12.0 * a / (b * b * x.powi(3)) * ((a / b + x / 2.0) * (1.0 + b * x / a).ln() - x);
        assert!(rel(m.e0, e0_cont) < 2e-4, "E0 = {} vs {e0_cont}", m.e0);
        assert!(m.e0 < 1.0 / a && m.e0 > m.e50);
        assert!(m.e0_r_squared < 1.0 && m.e0_r_squared > 0.99);
    }

    /// The half-peak crossing is the first one before the peak, even when the curve dips and recovers.
    #[test]
    fn first_crossing_before_peak() {
        let eps = [0.0, 0.001, 0.002, 0.003, 0.004, 0.005];
        let q = [0.0, 60.0, 40.0, 80.0, 100.0, 90.0];
        let ev = [0.0; 6];
        let m = triaxial_moduli(&eps, &ev, &q).unwrap();
        assert_eq!(m.peak_index, 4);
        // q = 50 first reached between samples 0 and 1: ε = 0.001·50/60.
        assert!(rel(m.eps_a_50, 0.001 * 50.0 / 60.0) < 1e-12);
        assert!(rel(m.e50, 50.0 / (0.001 * 50.0 / 60.0)) < 1e-12);
        assert!(rel(m.poisson_ratio, 0.5) < 1e-12);
        // Coarse curve: E0 from the start and the interpolated 30 % point only.
        assert_eq!(m.e0_points, 2);
        assert!(rel(m.e0, 60.0 / 0.001) < 1e-12);
    }

    #[test]
    fn bad_curves_are_errors() {
        let e = triaxial_moduli(&[0.0, 0.1], &[0.0, 0.0], &[5.0, 5.0]).unwrap_err();
        assert!(matches!(e, AnalysisError::Degenerate { .. }), "{e}");
        let e = triaxial_moduli(&[0.0, -0.1, -0.2], &[0.0; 3], &[0.0, 5.0, 10.0]).unwrap_err();
        assert!(e.to_string().contains("ε_a,50"), "{e}");
        assert!(matches!(
            triaxial_moduli(&[0.0, 0.1], &[0.0], &[0.0, 1.0]),
            Err(AnalysisError::LengthMismatch { .. })
        ));
        assert!(matches!(
            triaxial_moduli(&[0.0], &[0.0], &[0.0]),
            Err(AnalysisError::TooFewPoints { .. })
        ));
        assert!(matches!(
            triaxial_moduli(&[0.0, f64::NAN], &[0.0, 0.0], &[0.0, 1.0]),
            Err(AnalysisError::NonFinite { index: 1, .. })
        ));
        let e = triaxial_moduli_with(&[0.0, 0.1], &[0.0, 0.0], &[0.0, 1.0], 1.5).unwrap_err();
        assert!(e.to_string().contains("e0_fraction"), "{e}");
    }
}
