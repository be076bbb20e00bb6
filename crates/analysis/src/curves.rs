//! Shear curves: peak and residual strength, linear interpolation and smoothing (physics.md §4.3, §6.2).
//!
//! A direct shear curve is the shear displacement δ [m] of the lower half box against the shear stress τ [Pa].
//! The peak τ_B is the paper's Eq. 7 strength; the residual strength is the mean τ over the end of the test.

use serde::{Deserialize, Serialize};

use crate::error::{
    check_finite, check_in_half_open, check_min_len, check_same_len, AnalysisError, Result,
};

const DISP: &str = "δ (shear displacement) [m]";
const TAU: &str = "τ (shear stress) [Pa]";

/// Default fraction of the displacement range, at its end, over which the residual τ is averaged (20 %).
pub const DEFAULT_RESIDUAL_FRACTION: f64 = 0.2;

/// Peak and residual strength of a shear curve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PeakResidual {
    /// Peak shear stress τ_B [Pa] (paper Eq. 7): the largest τ sample (the first one if it repeats).
    pub peak_tau: f64,
    /// Shear displacement at the peak δ_B [m].
    pub peak_displacement: f64,
    /// Index of the peak sample.
    pub peak_index: usize,
    /// Residual shear stress τ_r [Pa]: the displacement-weighted mean of τ over [δ_r, δ_max]
    /// (trapezoidal rule on the linearly interpolated curve), i.e. (1/(δ_max − δ_r))∫τ dδ.
    pub residual_tau: f64,
    /// Start of the residual window δ_r = δ_max − fraction·(δ_max − δ_min) [m].
    pub residual_from: f64,
    /// Number of samples with δ ≥ δ_r (the interpolated start point not counted).
    pub residual_samples: usize,
    /// The fraction of the displacement range used for the residual [-].
    pub residual_fraction: f64,
}

/// Fails unless `x` never decreases.
fn check_non_decreasing(name: &str, x: &[f64]) -> Result<()> {
    match x.windows(2).position(|w| w[1] < w[0]) {
        None => Ok(()),
        Some(i) => Err(AnalysisError::OutOfRange {
            quantity: format!("{name} at index {}", i + 1),
            value: x[i + 1],
            allowed: format!(
                "≥ {} (the previous value): the series must not decrease",
                x[i]
            ),
        }),
    }
}

/// [`peak_and_residual_with`] with the residual averaged over the last 20 % ([`DEFAULT_RESIDUAL_FRACTION`]).
///
/// # Errors
/// See [`peak_and_residual_with`].
pub fn peak_and_residual(displacement: &[f64], tau: &[f64]) -> Result<PeakResidual> {
    peak_and_residual_with(displacement, tau, DEFAULT_RESIDUAL_FRACTION)
}

/// Peak τ_B and residual τ_r of a shear curve: `displacement` δ [m] (non-decreasing) against `tau` τ [Pa];
/// `residual_fraction` [-] in (0, 1] is the share of the displacement range, at its end, that is averaged.
///
/// # Errors
/// Different lengths, fewer than 2 samples, non-finite values, a displacement that decreases or has zero range,
/// or `residual_fraction` outside (0, 1].
pub fn peak_and_residual_with(
    displacement: &[f64],
    tau: &[f64],
    residual_fraction: f64,
) -> Result<PeakResidual> {
    check_same_len(DISP, displacement, TAU, tau)?;
    check_min_len(DISP, displacement, 2)?;
    check_finite(DISP, displacement)?;
    check_finite(TAU, tau)?;
    check_in_half_open(
        "residual_fraction (share of the displacement range) [-]",
        residual_fraction,
        0.0,
        1.0,
    )?;
    check_non_decreasing(DISP, displacement)?;
    let n = displacement.len();
    let (d_min, d_max) = (displacement[0], displacement[n - 1]);
    if d_max <= d_min {
        return Err(AnalysisError::Degenerate {
            quantity: DISP.to_owned(),
            reason: format!("the displacement does not advance (stays at {d_min} m)"),
        });
    }

    let mut peak_index = 0;
    for (i, &v) in tau.iter().enumerate() {
        if v > tau[peak_index] {
            peak_index = i;
        }
    }

    let d_r = d_max - residual_fraction * (d_max - d_min);
    // Integrate τ dδ over [d_r, d_max] on the piecewise-linear curve.
    let first = displacement.iter().position(|&d| d >= d_r).unwrap_or(n - 1);
    let mut integral = 0.0;
    let (mut d_prev, mut t_prev) = if first == 0 {
        (displacement[0], tau[0])
    } else {
        let (d0, d1) = (displacement[first - 1], displacement[first]);
        let w = if d1 > d0 { (d_r - d0) / (d1 - d0) } else { 1.0 };
        (d_r, tau[first - 1] + w * (tau[first] - tau[first - 1]))
    };
    for i in first..n {
        let (d, t) = (displacement[i], tau[i]);
        integral += 0.5 * (t + t_prev) * (d - d_prev);
        d_prev = d;
        t_prev = t;
    }
    Ok(PeakResidual {
        peak_tau: tau[peak_index],
        peak_displacement: displacement[peak_index],
        peak_index,
        residual_tau: integral / (d_max - d_r),
        residual_from: d_r,
        residual_samples: n - first,
        residual_fraction,
    })
}

/// Linear interpolation of the table (`xs`, `ys`) at `x`; `xs` must be non-decreasing. At a repeated x (a
/// jump) the value after the jump is returned.
///
/// Units are the caller's: `ys` is returned in its own unit.
///
/// # Errors
/// Different lengths, an empty table, non-finite values, decreasing `xs`, or `x` outside [xs₀, xs_last]
/// (no extrapolation).
pub fn interpolate_linear(xs: &[f64], ys: &[f64], x: f64) -> Result<f64> {
    check_same_len(
        "xs (interpolation abscissae)",
        xs,
        "ys (interpolation values)",
        ys,
    )?;
    check_min_len("xs (interpolation abscissae)", xs, 1)?;
    check_finite("xs (interpolation abscissae)", xs)?;
    check_finite("ys (interpolation values)", ys)?;
    check_finite("x (interpolation point)", &[x])?;
    check_non_decreasing("xs (interpolation abscissae)", xs)?;
    let (lo, hi) = (xs[0], xs[xs.len() - 1]);
    if x < lo || x > hi {
        return Err(AnalysisError::OutOfRange {
            quantity: "x (interpolation point)".to_owned(),
            value: x,
            allowed: format!("[{lo}, {hi}] (the table's range; no extrapolation)"),
        });
    }
    // Last index with xs[i] <= x.
    let i = xs.partition_point(|&v| v <= x) - 1;
    if i + 1 == xs.len() {
        return Ok(ys[i]);
    }
    let (x0, x1) = (xs[i], xs[i + 1]);
    Ok(ys[i] + (x - x0) / (x1 - x0) * (ys[i + 1] - ys[i]))
}

/// Centred moving average of `ys` over `window` samples (odd, ≥ 1). Near the ends the window shrinks
/// symmetrically, so the output has the input's length and the first and last samples are kept as they are.
///
/// Units are the caller's.
///
/// # Errors
/// A non-finite value, or an even or zero `window`.
pub fn moving_average(ys: &[f64], window: usize) -> Result<Vec<f64>> {
    check_finite("ys (series to smooth)", ys)?;
    if window == 0 || window.is_multiple_of(2) {
        return Err(AnalysisError::OutOfRange {
            quantity: "window (moving-average length) [samples]".to_owned(),
            value: window as f64,
            allowed: "odd integers ≥ 1".to_owned(),
        });
    }
    let half = window / 2;
    let n = ys.len();
    let mut prefix = Vec::with_capacity(n + 1);
    prefix.push(0.0);
    for &y in ys {
        prefix.push(prefix[prefix.len() - 1] + y);
    }
    Ok((0..n)
        .map(|i| {
            let h = half.min(i).min(n - 1 - i);
            let (a, b) = (i - h, i + h + 1);
            (prefix[b] - prefix[a]) / (b - a) as f64
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    /// Peak 40 kPa at 5 mm, then a fall to 30 kPa at 15 mm and a flat residual to 30 mm.
    fn softening_curve(n: usize) -> (Vec<f64>, Vec<f64>) {
        let d: Vec<f64> = (0..n).map(|i| 0.03 * i as f64 / (n - 1) as f64).collect();
        let t = d
            .iter()
            .map(|&x| {
                if x <= 0.005 {
                    40e3 * x / 0.005
                } else if x <= 0.015 {
                    40e3 - 10e3 * (x - 0.005) / 0.01
                } else {
                    30e3
                }
            })
            .collect();
        (d, t)
    }

    #[test]
    fn peak_and_flat_residual() {
        let (d, t) = softening_curve(301);
        let r = peak_and_residual(&d, &t).unwrap();
        assert_eq!(r.peak_index, 50);
        assert!(rel(r.peak_tau, 40e3) < 1e-12);
        assert!(rel(r.peak_displacement, 0.005) < 1e-12);
        assert!(rel(r.residual_tau, 30e3) < 1e-12);
        assert!(rel(r.residual_from, 0.024) < 1e-12);
        // Samples at 24.0, 24.1, ..., 30.0 mm (the first may round either side of 24 mm).
        assert!(
            (60..=61).contains(&r.residual_samples),
            "{}",
            r.residual_samples
        );
    }

    #[test]
    fn residual_is_displacement_weighted_mean() {
        // τ = 1000 + 1e6·δ on δ ∈ [0, 0.01]: mean over the last half [0.005, 0.01] is 1000 + 1e6·0.0075.
        // Non-uniform sampling and a window start between samples must not matter for a linear curve.
        let d = [0.0, 0.001, 0.004, 0.0061, 0.009, 0.01];
        let t: Vec<f64> = d.iter().map(|x| 1000.0 + 1e6 * x).collect();
        let r = peak_and_residual_with(&d, &t, 0.5).unwrap();
        assert!(rel(r.residual_tau, 8500.0) < 1e-12, "{}", r.residual_tau);
        assert_eq!(r.residual_samples, 3);
        let whole = peak_and_residual_with(&d, &t, 1.0).unwrap();
        assert!(rel(whole.residual_tau, 6000.0) < 1e-12);
        assert_eq!(whole.peak_index, 5);
    }

    #[test]
    fn bad_shear_curves() {
        assert!(peak_and_residual(&[0.0, 0.0], &[1.0, 2.0]).is_err());
        let e = peak_and_residual(&[0.0, 0.002, 0.001], &[1.0, 2.0, 3.0]).unwrap_err();
        assert!(e.to_string().contains("must not decrease"), "{e}");
        assert!(peak_and_residual_with(&[0.0, 1.0], &[1.0, 2.0], 0.0).is_err());
        assert!(peak_and_residual(&[0.0], &[1.0]).is_err());
        assert!(peak_and_residual(&[0.0, 1.0], &[1.0, f64::NAN]).is_err());
    }

    #[test]
    fn interpolation() {
        let xs = [0.0, 1.0, 1.0, 3.0];
        let ys = [0.0, 10.0, 20.0, 40.0];
        assert!((interpolate_linear(&xs, &ys, 0.25).unwrap() - 2.5).abs() < 1e-12);
        assert!((interpolate_linear(&xs, &ys, 1.0).unwrap() - 20.0).abs() < 1e-12);
        assert!((interpolate_linear(&xs, &ys, 2.0).unwrap() - 30.0).abs() < 1e-12);
        assert!((interpolate_linear(&xs, &ys, 3.0).unwrap() - 40.0).abs() < 1e-12);
        assert!((interpolate_linear(&xs, &ys, 0.0).unwrap()).abs() < 1e-12);
        let e = interpolate_linear(&xs, &ys, 3.5).unwrap_err();
        assert!(e.to_string().contains("[0, 3]"), "{e}");
        assert!(interpolate_linear(&[], &[], 0.0).is_err());
        assert!((interpolate_linear(&[2.0], &[7.0], 2.0).unwrap() - 7.0).abs() < 1e-12);
    }

    #[test]
    fn smoothing() {
        let y = [0.0, 3.0, 0.0, 3.0, 0.0, 3.0, 0.0];
        let s = moving_average(&y, 3).unwrap();
        assert_eq!(s.len(), 7);
        assert_eq!(s[0], 0.0);
        assert_eq!(s[6], 0.0);
        assert!((s[1] - 1.0).abs() < 1e-12 && (s[2] - 2.0).abs() < 1e-12);
        // A linear series is unchanged by a centred average.
        let lin: Vec<f64> = (0..20).map(|i| 2.0 * i as f64 + 1.0).collect();
        let sl = moving_average(&lin, 5).unwrap();
        assert!(lin.iter().zip(&sl).all(|(a, b)| (a - b).abs() < 1e-12));
        assert_eq!(moving_average(&y, 1).unwrap(), y.to_vec());
        assert!(moving_average(&y, 4).is_err());
        assert!(moving_average(&y, 0).is_err());
        assert!(moving_average(&[], 3).unwrap().is_empty());
    }
}
