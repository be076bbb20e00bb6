//! # soildem-analysis
//!
//! Post-processing of soildem's virtual soil tests, independent of the DEM engine (physics.md §6, §7):
//!
//! - [`mohr_coulomb`]: cohesion c [Pa] and friction angle φ [deg] from direct shear points (σ_n, τ) and from
//!   triaxial circles (σ₃, σ₁): s–t, σ₁–σ₃, Cambridge p–q and consecutive-pair tangents;
//! - [`moduli`]: peak deviator, E₅₀, Poisson's ratio ν and initial tangent E₀ from a triaxial curve;
//! - [`curves`]: peak τ_B and residual τ of a shear curve, interpolation and smoothing;
//! - [`conversions`]: contact and bond stiffness from moduli under the PFC4, PFC5 and paper conventions, their
//!   inverses, and the Table 1 consistency checks;
//! - [`regression`]: the least-squares line underneath the fits.
//!
//! Units are SI (m, N, Pa); stresses and strains are compression-positive. Bad input is reported as an
//! [`AnalysisError`] naming the quantity, its value and the allowed range; no function panics on input. Result
//! types derive `serde` so they can be written to JSON.

// Units are written in brackets, `[Pa]`, `[m]`, as in the rest of the workspace; rustdoc would read them as links.
#![allow(rustdoc::broken_intra_doc_links)]
#![warn(missing_docs)]

pub mod conversions;
pub mod curves;
pub mod error;
pub mod moduli;
pub mod mohr_coulomb;
pub mod regression;

pub use error::{AnalysisError, Result};
