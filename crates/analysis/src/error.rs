//! Error type of the analysis crate and the input checks shared by its modules.
//!
//! Every error names the quantity (with its paper symbol and unit where it has one), the offending value and
//! the allowed range, so that a message such as
//! `σ_n (normal stress) [Pa]: need at least 2 points, got 1` can be shown to a user as it is.

use serde::{Deserialize, Serialize};

/// Result alias used by every fallible function of this crate.
pub type Result<T> = std::result::Result<T, AnalysisError>;

/// What went wrong with the input of an analysis function.
#[derive(Debug, Clone, PartialEq, thiserror::Error, Serialize, Deserialize)]
pub enum AnalysisError {
    /// Fewer data points than the computation needs.
    #[error("{quantity}: need at least {need} points, got {got}")]
    TooFewPoints {
        /// The data series, e.g. `σ_n (normal stress) [Pa]`.
        quantity: String,
        /// Number of points given.
        got: usize,
        /// Minimum number of points needed.
        need: usize,
    },
    /// Two series that must be paired point by point have different lengths.
    #[error("{first} has {first_len} values but {second} has {second_len}; they must have the same length")]
    LengthMismatch {
        /// Name of the first series.
        first: String,
        /// Length of the first series.
        first_len: usize,
        /// Name of the second series.
        second: String,
        /// Length of the second series.
        second_len: usize,
    },
    /// A value is NaN or infinite.
    #[error("{quantity}[{index}] = {value} is not finite; allowed: any finite number")]
    NonFinite {
        /// The quantity, e.g. `τ (shear stress) [Pa]`.
        quantity: String,
        /// Index of the value in its series (0 for a scalar argument).
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// A value (an input or a fitted quantity) lies outside the range where the result is defined.
    #[error("{quantity} = {value} is out of range; allowed: {allowed}")]
    OutOfRange {
        /// The quantity, e.g. `tan α (slope of t against s) [-]`.
        quantity: String,
        /// The offending value.
        value: f64,
        /// The allowed range, in words, e.g. `(-1, 1)`.
        allowed: String,
    },
    /// The data cannot determine the result (e.g. all σ_n equal, so no slope can be fitted).
    #[error("{quantity}: {reason}")]
    Degenerate {
        /// The quantity or data series concerned.
        quantity: String,
        /// Why the data do not determine the result.
        reason: String,
    },
}

/// Fails with [`AnalysisError::LengthMismatch`] unless both series have the same length.
pub(crate) fn check_same_len(first: &str, a: &[f64], second: &str, b: &[f64]) -> Result<()> {
    if a.len() == b.len() {
        Ok(())
    } else {
        Err(AnalysisError::LengthMismatch {
            first: first.to_owned(),
            first_len: a.len(),
            second: second.to_owned(),
            second_len: b.len(),
        })
    }
}

/// Fails with [`AnalysisError::TooFewPoints`] unless `values` has at least `need` entries.
pub(crate) fn check_min_len(quantity: &str, values: &[f64], need: usize) -> Result<()> {
    if values.len() >= need {
        Ok(())
    } else {
        Err(AnalysisError::TooFewPoints {
            quantity: quantity.to_owned(),
            got: values.len(),
            need,
        })
    }
}

/// Fails with [`AnalysisError::NonFinite`] at the first NaN or infinite entry.
pub(crate) fn check_finite(quantity: &str, values: &[f64]) -> Result<()> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(index) => Err(AnalysisError::NonFinite {
            quantity: quantity.to_owned(),
            index,
            value: values[index],
        }),
    }
}

/// Fails unless the scalar is finite and strictly positive.
pub(crate) fn check_positive(quantity: &str, value: f64) -> Result<()> {
    if !value.is_finite() {
        return Err(AnalysisError::NonFinite {
            quantity: quantity.to_owned(),
            index: 0,
            value,
        });
    }
    if value > 0.0 {
        Ok(())
    } else {
        Err(AnalysisError::OutOfRange {
            quantity: quantity.to_owned(),
            value,
            allowed: "(0, +inf)".to_owned(),
        })
    }
}

/// Fails unless the scalar is finite and `lo < value ≤ hi`.
pub(crate) fn check_in_half_open(quantity: &str, value: f64, lo: f64, hi: f64) -> Result<()> {
    if !value.is_finite() {
        return Err(AnalysisError::NonFinite {
            quantity: quantity.to_owned(),
            index: 0,
            value,
        });
    }
    if value > lo && value <= hi {
        Ok(())
    } else {
        Err(AnalysisError::OutOfRange {
            quantity: quantity.to_owned(),
            value,
            allowed: format!("({lo}, {hi}]"),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_name_quantity_value_and_range() {
        let e = check_positive("E_c (contact modulus) [Pa]", -3.0).unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("E_c"), "{msg}");
        assert!(msg.contains("-3"), "{msg}");
        assert!(msg.contains("(0, +inf)"), "{msg}");

        let e = check_finite("τ [Pa]", &[1.0, f64::NAN]).unwrap_err();
        assert!(matches!(e, AnalysisError::NonFinite { index: 1, .. }));
        assert!(e.to_string().contains("τ [Pa][1] = NaN"), "{e}");

        let e = check_same_len("a", &[1.0], "b", &[1.0, 2.0]).unwrap_err();
        assert!(e.to_string().contains("a has 1 values but b has 2"), "{e}");

        let e = check_in_half_open("f", 1.5, 0.0, 1.0).unwrap_err();
        assert!(e.to_string().contains("(0, 1]"), "{e}");
        assert!(check_in_half_open("f", 1.0, 0.0, 1.0).is_ok());
        assert!(check_min_len("x", &[1.0], 2).is_err());
    }
}
