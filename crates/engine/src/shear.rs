//! Simple shear of a periodic cell: Lees–Edwards boundaries (physics.md §1.6; LAMMPS's
//! `fix deform ... xz erate` with `remap x`, Yade's periodic cell with an off-diagonal velocity
//! gradient).
//!
//! A cell periodic on a flow axis i and a gradient axis j is sheared at the rate γ̇ = ∂v_i/∂x_j:
//! the homogeneous field carries a ball at x with the velocity γ̇ (x_j − c_j) along i. The cell
//! stays a box, but its images up the gradient axis slide: the image one length L_j up stands
//! the offset δ along i, so a ball leaving through the upper j face comes back through the lower
//! one shifted by −δ along i, and a pair through that face takes d = x_B − x_A ∓ (L_j e_j + δ e_i)
//! ([`crate::periodic::Image::nearest`]). Each step the offset grows by γ̇ L_j Δt (kept within
//! ±L_i/2, which gives the same images) and the balls move with the field, as the strain rates of
//! [`crate::cell`] move them; the field is continuous through the sliding faces, so a pair through
//! them sees the same relative velocity γ̇ d_j e_i as a pair inside.

use crate::error::{invalid, EngineError};
use serde::{Deserialize, Serialize};

/// A coordinate axis.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    /// x.
    X,
    /// y.
    Y,
    /// z.
    Z,
}

impl Axis {
    /// 0, 1 or 2.
    pub fn index(self) -> usize {
        self as usize
    }

    /// "x", "y" or "z".
    pub fn name(self) -> &'static str {
        ["x", "y", "z"][self.index()]
    }
}

/// Simple shear of the periodic cell (Lees–Edwards boundaries, [`crate::shear`]).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CellShear {
    /// The flow axis i: the velocity component the shear carries.
    pub flow: Axis,
    /// The gradient axis j: the axis along which that velocity grows.
    pub gradient: Axis,
    /// Shear rate γ̇ = ∂v_i/∂x_j [1/s] (the engineering shear strain rate); 0 (the default): the
    /// offset stays as it is.
    #[serde(default)]
    pub rate: f64,
    /// Offset δ [m]: the image of the cell one length L_j up the gradient axis stands δ along the
    /// flow axis (γ̇ L_j t accumulated, kept within ±L_i/2); the offset of the present step.
    #[serde(default)]
    pub offset: f64,
}

/// The sliding images of a sheared cell, as the contact loops use them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImageShear {
    /// Flow axis i (0, 1, 2).
    pub flow: usize,
    /// Gradient axis j (0, 1, 2).
    pub gradient: usize,
    /// Offset δ [m] of the image one length up j, along i.
    pub offset: f64,
}

/// What the contact laws of a sheared cell read: the field's share of a pair's relative velocity
/// is γ̇ d_j along i.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShearRate {
    /// Flow axis i (0, 1, 2).
    pub flow: usize,
    /// Gradient axis j (0, 1, 2).
    pub gradient: usize,
    /// γ̇ [1/s].
    pub rate: f64,
}

impl CellShear {
    /// Checks the shear against the cell's spans (`spans[k]`: the span of axis k, `None` when it
    /// is not periodic): two different axes, both periodic, a finite rate and an offset within
    /// ±L_i/2. The error names the key under `simulation.periodic.shear`.
    pub fn validate(&self, spans: [Option<[f64; 2]>; 3]) -> Result<(), EngineError> {
        let key = |k: &str| format!("simulation.periodic.shear.{k}");
        if self.flow == self.gradient {
            return Err(invalid(
                &key("gradient"),
                self.gradient.name(),
                &format!("an axis other than the flow axis ({})", self.flow.name()),
            ));
        }
        for (name, axis) in [("flow", self.flow), ("gradient", self.gradient)] {
            if spans[axis.index()].is_none() {
                return Err(invalid(
                    &key(name),
                    axis.name(),
                    "a periodic axis of the cell (give its span under [simulation.periodic])",
                ));
            }
        }
        if !self.rate.is_finite() {
            return Err(invalid(
                &key("rate"),
                self.rate,
                "a finite shear rate [1/s]",
            ));
        }
        let [lo, hi] = spans[self.flow.index()].expect("checked above");
        let half = 0.5 * (hi - lo);
        if self.offset.is_nan() || self.offset.abs() > half {
            return Err(invalid(
                &key("offset"),
                self.offset,
                &format!("|δ| ≤ L_{}/2 = {half} m", self.flow.name()),
            ));
        }
        Ok(())
    }

    /// The sliding images of this shear.
    pub fn image(&self) -> ImageShear {
        ImageShear {
            flow: self.flow.index(),
            gradient: self.gradient.index(),
            offset: self.offset,
        }
    }

    /// The field of this shear, `None` at rate 0.
    pub fn field(&self) -> Option<ShearRate> {
        (self.rate != 0.0).then_some(ShearRate {
            flow: self.flow.index(),
            gradient: self.gradient.index(),
            rate: self.rate,
        })
    }
}

/// The offset δ brought within [−L/2, L/2) of the flow axis' length `l` [m] (the same images).
pub fn wrap_offset(delta: f64, l: f64) -> f64 {
    if (-0.5 * l..0.5 * l).contains(&delta) {
        delta
    } else {
        let w = delta - (delta / l + 0.5).floor() * l;
        // Rounding may leave it on the upper bound.
        if w >= 0.5 * l {
            w - l
        } else {
            w
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offsets_wrap_into_half_a_length_and_bad_shears_are_named() {
        for (d, want) in [
            (0.3, 0.3),
            (0.6, -0.4),
            (-0.6, 0.4),
            (2.25, 0.25),
            (-0.5, -0.5),
        ] {
            assert!((wrap_offset(d, 1.0) - want).abs() < 1e-12, "{d}");
        }
        assert!((-0.5..0.5).contains(&wrap_offset(0.5, 1.0)));
        let spans = [Some([0.0, 1.0]), None, Some([0.0, 2.0])];
        let ok = CellShear {
            flow: Axis::X,
            gradient: Axis::Z,
            rate: 1.0,
            offset: 0.5,
        };
        assert!(ok.validate(spans).is_ok());
        for (bad, key) in [
            (
                CellShear {
                    gradient: Axis::X,
                    ..ok
                },
                "shear.gradient",
            ),
            (
                CellShear {
                    gradient: Axis::Y,
                    ..ok
                },
                "shear.gradient",
            ),
            (
                CellShear {
                    rate: f64::NAN,
                    ..ok
                },
                "shear.rate",
            ),
            (CellShear { offset: 0.6, ..ok }, "shear.offset"),
        ] {
            let e = bad.validate(spans).unwrap_err().to_string();
            assert!(e.contains(key), "{e}");
        }
    }
}
