//! Ordinary least-squares straight line y = a + b·x, the building block of every fit in this crate.
//!
//! The sums are taken about the means (two-pass), which keeps the fit accurate when x is large compared with its
//! spread (stresses of 50–80 kPa, for instance).

use serde::{Deserialize, Serialize};

use crate::error::{check_finite, check_min_len, check_same_len, AnalysisError, Result};

/// Relative spread of x below which the x values count as all equal (no slope can be fitted).
pub const DEGENERATE_SPREAD: f64 = 1e-12;

/// Result of an ordinary least-squares fit y = a + b·x.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LinearFit {
    /// Intercept a, in the unit of y.
    pub intercept: f64,
    /// Slope b, in the unit of y per unit of x.
    pub slope: f64,
    /// Coefficient of determination R² = 1 − SS_res/SS_tot [-]. It is 1 when every y is the same
    /// (SS_tot = 0), since the fitted horizontal line is then exact.
    pub r_squared: f64,
    /// Standard error of the intercept, in the unit of y: √(s²(1/n + x̄²/S_xx)) with s² = SS_res/(n − 2).
    /// `None` for n = 2, where the residual variance is undefined.
    pub se_intercept: Option<f64>,
    /// Standard error of the slope, in the unit of y per unit of x: √(s²/S_xx). `None` for n = 2.
    pub se_slope: Option<f64>,
    /// Number of points n used in the fit.
    pub n_points: usize,
}

impl LinearFit {
    /// The fitted value a + b·x.
    pub fn eval(&self, x: f64) -> f64 {
        self.intercept + self.slope * x
    }
}

/// Fits y = a + b·x by ordinary least squares.
///
/// `x_name` and `y_name` name the series in error messages (e.g. `"σ_n (normal stress) [Pa]"`).
///
/// # Errors
/// - [`AnalysisError::LengthMismatch`] if `x` and `y` differ in length;
/// - [`AnalysisError::TooFewPoints`] for fewer than 2 points;
/// - [`AnalysisError::NonFinite`] for a NaN or infinite value;
/// - [`AnalysisError::Degenerate`] if all x are equal (relative spread ≤ [`DEGENERATE_SPREAD`]).
pub fn linear_fit(x_name: &str, x: &[f64], y_name: &str, y: &[f64]) -> Result<LinearFit> {
    check_same_len(x_name, x, y_name, y)?;
    check_min_len(x_name, x, 2)?;
    check_finite(x_name, x)?;
    check_finite(y_name, y)?;

    let (x_min, x_max) = x
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    let scale = x_min.abs().max(x_max.abs());
    if x_max - x_min <= DEGENERATE_SPREAD * scale {
        return Err(AnalysisError::Degenerate {
            quantity: x_name.to_owned(),
            reason: format!(
                "all {} values are equal ({x_min}), so no slope can be fitted; vary it between points",
                x.len()
            ),
        });
    }

    let n = x.len() as f64;
    let x_mean = x.iter().sum::<f64>() / n;
    let y_mean = y.iter().sum::<f64>() / n;
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    for (&xi, &yi) in x.iter().zip(y) {
        let dx = xi - x_mean;
        let dy = yi - y_mean;
        sxx += dx * dx;
        sxy += dx * dy;
        syy += dy * dy;
    }
    let slope = sxy / sxx;
    let intercept = y_mean - slope * x_mean;
    let ss_res: f64 = x
        .iter()
        .zip(y)
        .map(|(&xi, &yi)| {
            let r = yi - (intercept + slope * xi);
            r * r
        })
        .sum();
    let r_squared = if syy > 0.0 {
        (1.0 - ss_res / syy).clamp(0.0, 1.0)
    } else {
        1.0
    };
    let (se_intercept, se_slope) = if x.len() > 2 {
        let s2 = ss_res / (n - 2.0);
        (
            Some((s2 * (1.0 / n + x_mean * x_mean / sxx)).sqrt()),
            Some((s2 / sxx).sqrt()),
        )
    } else {
        (None, None)
    };
    Ok(LinearFit {
        intercept,
        slope,
        r_squared,
        se_intercept,
        se_slope,
        n_points: x.len(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_line_is_recovered() {
        let x = [1.0, 2.0, 4.0, 7.0];
        let y: Vec<f64> = x.iter().map(|v| 3.0 - 0.5 * v).collect();
        let f = linear_fit("x", &x, "y", &y).unwrap();
        assert!((f.intercept - 3.0).abs() < 1e-14);
        assert!((f.slope + 0.5).abs() < 1e-14);
        assert!((f.r_squared - 1.0).abs() < 1e-14);
        assert!(f.se_slope.unwrap() < 1e-14);
        assert_eq!(f.n_points, 4);
        assert!((f.eval(2.0) - 2.0).abs() < 1e-14);
    }

    #[test]
    fn textbook_standard_errors() {
        // x = 1..5, y = (1, 3, 2, 5, 4): b = 0.8, a = 0.6, SS_res = 3.6, s² = 1.2, S_xx = 10.
        let x = [1.0, 2.0, 3.0, 4.0, 5.0];
        let y = [1.0, 3.0, 2.0, 5.0, 4.0];
        let f = linear_fit("x", &x, "y", &y).unwrap();
        assert!((f.slope - 0.8).abs() < 1e-14);
        assert!((f.intercept - 0.6).abs() < 1e-14);
        assert!((f.r_squared - (1.0 - 3.6 / 10.0)).abs() < 1e-14);
        assert!((f.se_slope.unwrap() - (1.2f64 / 10.0).sqrt()).abs() < 1e-14);
        assert!((f.se_intercept.unwrap() - (1.2f64 * (0.2 + 9.0 / 10.0)).sqrt()).abs() < 1e-14);
    }

    #[test]
    fn two_points_have_no_standard_errors() {
        let f = linear_fit("x", &[0.0, 1.0], "y", &[1.0, 3.0]).unwrap();
        assert_eq!(f.se_slope, None);
        assert_eq!(f.se_intercept, None);
        assert!((f.slope - 2.0).abs() < 1e-15);
    }

    #[test]
    fn bad_input_is_an_error() {
        assert!(matches!(
            linear_fit("x", &[1.0], "y", &[1.0]),
            Err(AnalysisError::TooFewPoints {
                got: 1,
                need: 2,
                ..
            })
        ));
        assert!(matches!(
            linear_fit("x", &[1.0, 1.0, 1.0], "y", &[1.0, 2.0, 3.0]),
            Err(AnalysisError::Degenerate { .. })
        ));
        assert!(matches!(
            linear_fit("x", &[1.0, 2.0], "y", &[1.0, f64::INFINITY]),
            Err(AnalysisError::NonFinite { index: 1, .. })
        ));
        assert!(matches!(
            linear_fit("x", &[1.0, 2.0], "y", &[1.0]),
            Err(AnalysisError::LengthMismatch { .. })
        ));
    }
}
