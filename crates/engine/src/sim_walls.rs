//! The walls' part of a step's bookkeeping: what the walls ask of the step's loops, their work
//! on the model, and the law of motion of the walls with mass ([`crate::wall_body`]).

use crate::error::{invalid, EngineError};
use crate::sim::State;
use crate::wall_body::body_energy;
use crate::walls::{Wall, WallShape};

/// What some wall of the model has, for the step's choice of loops (found in one pass: a mesh
/// has thousands of walls).
#[derive(Debug, Default, Clone, Copy)]
pub(crate) struct WallsHave {
    /// Rolling friction.
    pub rolling: bool,
    /// An angular velocity.
    pub turning: bool,
    /// A curved surface (a cylinder).
    pub curved: bool,
    /// A radius that changes.
    pub moving_tubes: bool,
    /// A mass of its own.
    pub mass: bool,
    /// A triangle's shape.
    pub triangles: bool,
}

impl WallsHave {
    /// What `walls` have.
    pub fn of(walls: &[Wall]) -> Self {
        let mut any = Self::default();
        for w in walls {
            any.rolling |= w.rolling_friction > 0.0;
            any.turning |= w.turns();
            any.curved |= !w.shape.is_flat();
            any.moving_tubes |= w.radial_velocity != 0.0;
            any.mass |= w.body.is_some();
            any.triangles |= matches!(w.shape, WallShape::Triangle { .. });
        }
        any
    }
}

/// Adds the walls' work of this step to the energy budget: the work done on the balls at the
/// walls' velocities; a wall with mass is part of the system, its prescribed motion alone does
/// boundary work, and its kinetic energy and its loads' work count.
pub(crate) fn wall_work(s: &mut State) {
    let (dt, g) = (s.dt, s.config.gravity);
    for w in &s.walls {
        if let Some(body) = &w.body {
            let e = body_energy(body, &w.shape, w.velocity, w.force, g, dt);
            s.energy.kinetic += e.kinetic;
            s.energy.body_work += e.body_work;
            s.energy.boundary_work += e.boundary_work;
        } else if w.force != glam::DVec3::ZERO {
            s.energy.boundary_work += -w.force.dot(w.velocity) * dt;
        }
        if w.turns() {
            s.energy.boundary_work += -w.moment.dot(w.angular_velocity) * dt;
        }
        if w.radial_velocity != 0.0 {
            s.energy.boundary_work += -w.radial_force * w.radial_velocity * dt;
        }
    }
}

/// Step (5) for the walls with mass: their velocities at t + Δt/2 from this step's forces.
/// Errors, naming the wall, when one stops being finite.
pub(crate) fn accelerate_walls(s: &mut State) -> Result<(), EngineError> {
    let (dt, g) = (s.dt, s.config.gravity);
    for w in s.walls.iter_mut().filter(|w| w.body.is_some()) {
        w.accelerate(dt, g);
        if !w.velocity.is_finite() {
            return Err(invalid(
                &format!("wall {}: velocity", w.id),
                w.velocity,
                "finite (the wall with mass was flung: a timestep too large for its mass?)",
            ));
        }
    }
    Ok(())
}
