//! Engine errors: each names the quantity, the value and what was allowed.

use glam::DVec3;
use thiserror::Error;

/// Everything that can go wrong inside the engine.
#[derive(Debug, Error)]
pub enum EngineError {
    /// A parameter is outside its allowed range.
    #[error("invalid value for `{key}`: {value} (allowed: {allowed})")]
    InvalidParameter {
        /// Name of the parameter.
        key: String,
        /// Offending value, formatted.
        value: String,
        /// Allowed range, in words.
        allowed: String,
    },
    /// A ball has a bad property.
    #[error("ball {id}: `{key}` = {value} (allowed: {allowed})")]
    InvalidBall {
        /// Ball identifier.
        id: u64,
        /// Name of the property.
        key: &'static str,
        /// Offending value.
        value: String,
        /// Allowed range.
        allowed: String,
    },
    /// A ball overlaps a wall more than the allowed limit at the start.
    #[error("ball {id} overlaps wall {wall} by {overlap:.3e} m = {ratio:.6} of its radius (limit `max_overlap_ratio` = {limit})")]
    WallOverlap {
        /// The ball.
        id: u64,
        /// The wall.
        wall: u64,
        /// Overlap [m].
        overlap: f64,
        /// Overlap / radius.
        ratio: f64,
        /// Limit.
        limit: f64,
    },
    /// Two balls have the same identifier.
    #[error("ball id {0} is used twice")]
    DuplicateBall(u64),
    /// Two balls overlap more than the allowed limit at the start.
    #[error("balls {id1} and {id2} overlap by {overlap:.3e} m = {ratio:.6} of the smaller radius (limit `max_overlap_ratio` = {limit})")]
    Overlap {
        /// First ball.
        id1: u64,
        /// Second ball.
        id2: u64,
        /// Overlap [m].
        overlap: f64,
        /// Overlap / min radius.
        ratio: f64,
        /// Limit.
        limit: f64,
    },
    /// The prescribed timestep exceeds the critical one.
    #[error("`timestep` = {dt:.4e} s exceeds the critical timestep {critical:.4e} s (limited by ball {ball}); use a smaller value or \"auto\"")]
    TimestepTooLarge {
        /// Prescribed Δt [s].
        dt: f64,
        /// Critical Δt [s].
        critical: f64,
        /// Ball that limits it.
        ball: u64,
    },
    /// The prescribed timestep exceeds the critical one of a wall with mass.
    #[error("`timestep` = {dt:.4e} s exceeds the critical timestep {critical:.4e} s of wall {wall}, whose mass its contacts' stiffness would make unstable; use a smaller value, \"auto\", or a heavier wall")]
    WallTimestepTooLarge {
        /// Prescribed Δt [s].
        dt: f64,
        /// Critical Δt √(m_w/K_w) [s].
        critical: f64,
        /// The wall's id.
        wall: u64,
    },
    /// The critical timestep is zero (or too small to be a 64-bit number): a stiffness so large
    /// that the stiffness sum of a ball's contacts overflows, or dwarfs its mass.
    #[error("the critical timestep is {critical:e} s (limited by ball {ball}): the stiffness sum of its contacts overflows or dwarfs its mass; check the stiffnesses (`contact.kn`, `contact.ks`, `contact.emod` / `contact.kratio`, the walls' `kn`, `ks`, `bond.kn`, `bond.ks`, `bond.radius_multiplier`) and the ball's radius and density")]
    VanishingTimestep {
        /// Critical Δt [s].
        critical: f64,
        /// Ball that limits it.
        ball: u64,
    },
    /// A ball's state stopped being finite.
    #[error("non-finite {quantity} on ball {id} at step {step}: the run is unstable (timestep too large or bad input)")]
    NonFinite {
        /// Which quantity.
        quantity: &'static str,
        /// Ball identifier.
        id: u64,
        /// Step.
        step: u64,
    },
    /// A ball's centre left the model's domain.
    #[error("ball {id} left the model's domain at step {step}: its centre is at {position}, the domain runs from {min} to {max} (a ball that escapes through a wall means a timestep too large or walls too soft)")]
    OutsideDomain {
        /// Ball identifier.
        id: u64,
        /// Step.
        step: u64,
        /// Its centre [m].
        position: DVec3,
        /// The domain's lowest corner [m].
        min: DVec3,
        /// The domain's highest corner [m].
        max: DVec3,
    },
    /// A bond broke under a stress that is not finite.
    #[error("non-finite bond stress (σ̄ = {sigma}, τ̄ = {tau}) between balls {id1} and {id2} at step {step}: the run is unstable (timestep too large or bad input)")]
    NonFiniteBond {
        /// First ball.
        id1: u64,
        /// Second ball.
        id2: u64,
        /// Normal stress at break σ̄ [Pa].
        sigma: f64,
        /// Shear stress at break τ̄ [Pa].
        tau: f64,
        /// Step.
        step: u64,
    },
    /// An energy term stopped being finite although every ball's state is.
    #[error("non-finite {term} energy at step {step}{}: the run is unstable (timestep too large or bad input)", ball.map(|b| format!(" (ball {b})")).unwrap_or_default())]
    NonFiniteEnergy {
        /// Which term of the budget.
        term: &'static str,
        /// The first ball whose own share is not finite, when one is.
        ball: Option<u64>,
        /// Step.
        step: u64,
    },
    /// A checkpoint could not be read or written.
    #[error("checkpoint {path}: {reason}")]
    Checkpoint {
        /// File.
        path: String,
        /// Why.
        reason: String,
    },
}

/// Shorthand for an [`EngineError::InvalidParameter`]. A number written out in more than 24
/// digits (an f64 such as 1e300 shown by `Display`) is shown in exponent form.
pub fn invalid(key: &str, value: impl std::fmt::Display, allowed: &str) -> EngineError {
    let mut value = value.to_string();
    if value.len() > 24 {
        if let Ok(x) = value.parse::<f64>() {
            value = format!("{x:?}");
        }
    }
    EngineError::InvalidParameter {
        key: key.to_string(),
        value,
        allowed: allowed.to_string(),
    }
}
