//! The structural consistency of a [`State`] handed to [`Simulation::from_state`] (a checkpoint,
//! or a state built by hand): every per-ball array as long as the ball list, every arena parallel
//! to the contacts, every index in range, the contacts in their sorted order, and the bond flags
//! in agreement with the bond slots. The step relies on all of these; a state that breaks one is
//! refused with the reason instead of making the step index out of bounds.
//!
//! [`Simulation::from_state`]: crate::sim::Simulation::from_state

use crate::contacts::{HAS_BOND, INTACT, MODEL_BOND, SHEAR_BREAK};
use crate::sim::State;

/// Checks `s`; `started` asks in addition for what a model has once it was built (a timestep
/// Δt > 0, reference positions for every ball and wall), as a checkpoint always has. Returns the
/// first inconsistency found, in words.
pub fn check_state(s: &State, started: bool) -> Result<(), String> {
    let b = &s.balls;
    let n = b.len();
    let lengths = [
        ("position", b.position.len()),
        ("velocity", b.velocity.len()),
        ("angular_velocity", b.angular_velocity.len()),
        ("force", b.force.len()),
        ("moment", b.moment.len()),
        ("radius", b.radius.len()),
        ("mass", b.mass.len()),
        ("inertia", b.inertia.len()),
        ("inertial_mass", b.inertial_mass.len()),
        ("inertial_inertia", b.inertial_inertia.len()),
        ("fixity", b.fixity.len()),
        ("applied_force", b.applied_force.len()),
        ("friction", b.friction.len()),
        ("rolling_friction", b.rolling_friction.len()),
        ("kn", b.kn.len()),
        ("ks", b.ks.len()),
        ("emod", b.emod.len()),
    ];
    for (name, len) in lengths {
        if len != n {
            return Err(format!("{n} balls but {len} entries in `balls.{name}`"));
        }
    }
    crate::clump::check_clumps(&s.clumps, b)?;
    let m = s.contacts.len();
    for (name, len) in [
        ("bonds", s.bonds.len()),
        ("tallies", s.tallies.len()),
        ("coefficients", s.coefficients.len()),
    ] {
        if len != m {
            return Err(format!("{m} ball–ball contacts but {len} `{name}`"));
        }
    }
    // The step gives every contact a spring, or drops them, as the model's rolling resistance asks.
    if !(s.rolling.is_empty() || s.rolling.len() == m) {
        return Err(format!(
            "{m} ball–ball contacts but {} `rolling` springs (one per contact, or none)",
            s.rolling.len()
        ));
    }
    let mut last: Option<(u32, u32)> = None;
    for (k, c) in s.contacts.iter().enumerate() {
        if !(c.a < c.b && (c.b as usize) < n) {
            return Err(format!(
                "contact {k} joins balls {} and {} (of {n}; end1 < end2 required)",
                c.a, c.b
            ));
        }
        if last.is_some_and(|p| p >= (c.a, c.b)) {
            return Err(format!("contact {k} is out of (end1, end2) order"));
        }
        last = Some((c.a, c.b));
        let (has, intact, shear) = (
            c.flags & HAS_BOND != 0,
            c.flags & INTACT != 0,
            c.flags & SHEAR_BREAK != 0,
        );
        if (intact || shear) && !has || intact && shear {
            return Err(format!(
                "contact {k}: its bond flags {:#x} contradict each other",
                c.flags
            ));
        }
        if has && s.config.bond.is_none() {
            return Err(format!(
                "contact {k} carries a bond but there is no bond model"
            ));
        }
        if c.bond_model != MODEL_BOND && c.bond_model as usize >= s.bond_models.len() {
            return Err(format!(
                "contact {k} names bond parameters {} (of {})",
                c.bond_model,
                s.bond_models.len()
            ));
        }
    }
    for (i, m) in s.bond_models.iter().enumerate() {
        m.validate(&format!("bond parameters {i}"))
            .map_err(|e| e.to_string())?;
    }
    let walls = s.walls.len();
    let mut last: Option<(u32, u32)> = None;
    for (k, c) in s.wall_contacts.iter().enumerate() {
        if !((c.ball as usize) < n && (c.wall as usize) < walls) {
            return Err(format!(
                "wall contact {k} joins ball {} (of {n}) and wall {} (of {walls})",
                c.ball, c.wall
            ));
        }
        if last.is_some_and(|p| p >= (c.ball, c.wall)) {
            return Err(format!("wall contact {k} is out of (ball, wall) order"));
        }
        last = Some((c.ball, c.wall));
    }
    if let Some((a, b, _)) = s
        .retired_bonds
        .iter()
        .find(|(a, b, _)| *a as usize >= n || *b as usize >= n)
    {
        return Err(format!("a retired bond joins balls {a} and {b} (of {n})"));
    }
    for (name, v) in [
        ("time", s.time),
        ("max_displacement", s.max_displacement),
        ("skin", s.skin),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(format!("`{name}` = {v} (allowed: finite, >= 0)"));
        }
    }
    if started {
        if !(s.dt.is_finite() && s.dt > 0.0) {
            return Err(format!("timestep {} s (allowed: > 0 s)", s.dt));
        }
        if s.reference_positions.len() != n {
            return Err(format!(
                "{n} balls but {} reference positions",
                s.reference_positions.len()
            ));
        }
        if s.reference_walls.len() != walls {
            return Err(format!(
                "{walls} walls but {} wall reference points",
                s.reference_walls.len()
            ));
        }
    }
    Ok(())
}
