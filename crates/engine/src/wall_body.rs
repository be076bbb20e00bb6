//! Walls with mass: a wall that the balls' forces, gravity and a force of its own move (a
//! dead-weight platen, a plate-sinkage plate under a load, a lid free to rise), instead of a
//! prescribed velocity or a servo.
//!
//! A free wall translates by the same central-difference scheme as the balls (physics.md §1.1),
//! along all three axes, along one direction only (a guided platen) or not at all; along the
//! other directions it keeps its prescribed velocity. It turns as prescribed, or, given a spin
//! axis and a moment of inertia about it, freely about that axis through its pivot (a towed
//! wheel, a wheel under a drive torque, a hinged flap): the balls' moment about the pivot and a
//! moment of its own turn it by the same scheme, the other components of its angular velocity
//! staying as prescribed. No local damping acts on it: its motion is damped through its
//! contacts.
//!
//! Its velocity at t + Δt/2 comes from the forces at t, as a ball's does, right after the
//! contact laws of the step (the balls' law of motion, step (5)):
//! v_w(t + Δt/2) = v_w(t − Δt/2) + (F_balls(t) + F_a + m_w g)/m_w · Δt; the next cycle's step (1)
//! moves it by v_w Δt.
//!
//! Energy: the free wall is part of the system. Its kinetic energy (at the integer time, as the
//! balls', with ½I_wω² of a free spin) counts in `kinetic`, the work of gravity, of its applied
//! force and of its applied moment in `body_work`, and only the prescribed part of its velocity
//! and of its angular velocity does boundary work.
//!
//! Several walls can make one rigid body (a mesh's facets: a tool, a wheel, a box from CAD): the
//! consecutive walls whose bodies name the same [`WallBody::group`]. The body's mass, load and
//! free directions are written on each of them alike; the balls' forces on all of them, summed in
//! the walls' order, move the body, and every member takes the first one's velocity.

use crate::walls::WallShape;
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// The directions in which a wall with mass moves under its forces.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub enum Freedom {
    /// Free in all three directions.
    All,
    /// Free along the wall's normal only (a cylinder's axis), as a guided platen; the
    /// velocity's other components stay as prescribed.
    Normal,
    /// Free along this unit direction only [-]; the velocity's other components stay as
    /// prescribed.
    Axis(DVec3),
    /// Not free to translate: the velocity stays as prescribed (a wall that only spins freely).
    None,
}

/// The inertia and the loads of a wall with mass ([`crate::Wall::body`]).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct WallBody {
    /// Mass m_w [kg] (> 0).
    pub mass: f64,
    /// Force applied to the wall besides the balls' and gravity's, F_a [N] (a dead load).
    pub applied_force: DVec3,
    /// The directions in which the forces move the wall.
    pub freedom: Freedom,
    /// The rigid body this wall is part of: the consecutive walls whose bodies have the same
    /// group, and equal mass, load and freedom, move as one (see the module's documentation).
    /// `None` (the default): the wall alone.
    #[serde(default)]
    pub group: Option<u64>,
    /// Free to turn about this unit axis through the pivot [-]; `None` (the default): the wall
    /// turns only as prescribed.
    #[serde(default)]
    pub spin_axis: Option<DVec3>,
    /// Moment of inertia about the spin axis, I_w [kg·m²] (> 0 with a spin axis).
    #[serde(default)]
    pub moment_of_inertia: f64,
    /// Moment about the spin axis besides the balls', T_a [N·m] (a drive torque; positive
    /// turns the wall counter-clockwise about the axis).
    #[serde(default)]
    pub applied_moment: f64,
}

impl WallBody {
    /// A wall of mass `mass` [kg] free in all directions, without a load of its own.
    pub fn new(mass: f64) -> Self {
        Self {
            mass,
            applied_force: DVec3::ZERO,
            freedom: Freedom::All,
            group: None,
            spin_axis: None,
            moment_of_inertia: 0.0,
            applied_moment: 0.0,
        }
    }

    /// The unit direction of a one-direction freedom for a wall of shape `shape`; `None` when
    /// free in all directions.
    #[inline]
    pub fn axis(&self, shape: &WallShape) -> Option<DVec3> {
        match self.freedom {
            Freedom::All | Freedom::None => None,
            Freedom::Normal => Some(shape.normal()),
            Freedom::Axis(a) => Some(a),
        }
    }

    /// The loads other than the balls': gravity `gravity` [m/s²] on the mass and the applied
    /// force [N].
    #[inline]
    pub fn external_force(&self, gravity: DVec3) -> DVec3 {
        self.mass * gravity + self.applied_force
    }

    /// The part of `v` [m/s] along the free directions.
    #[inline]
    pub fn free_part(&self, shape: &WallShape, v: DVec3) -> DVec3 {
        match (self.freedom, self.axis(shape)) {
            (Freedom::None, _) => DVec3::ZERO,
            (_, None) => v,
            (_, Some(a)) => v.dot(a) * a,
        }
    }

    /// The part of the angular velocity `w` [rad/s] about the spin axis (0 without one).
    #[inline]
    pub fn free_spin(&self, w: DVec3) -> DVec3 {
        self.spin_axis.map_or(DVec3::ZERO, |a| w.dot(a) * a)
    }

    /// The change of angular velocity over one step `dt` [s] under the balls' moment about the
    /// pivot `moment` [N·m] and the applied moment, about the spin axis [rad/s] (0 without one).
    #[inline]
    pub fn spin_change(&self, moment: DVec3, dt: f64) -> DVec3 {
        self.spin_axis.map_or(DVec3::ZERO, |a| {
            (moment.dot(a) + self.applied_moment) * (dt / self.moment_of_inertia) * a
        })
    }

    /// The change of velocity over one step `dt` [s] under the balls' force `balls` [N] and
    /// gravity `gravity` [m/s²], along the free directions [m/s].
    #[inline]
    pub fn velocity_change(
        &self,
        shape: &WallShape,
        balls: DVec3,
        gravity: DVec3,
        dt: f64,
    ) -> DVec3 {
        let f = balls + self.external_force(gravity);
        self.free_part(shape, f) * (dt / self.mass)
    }
}

/// One step's energy terms of a wall with mass (see the module's documentation) [J].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct BodyEnergy {
    /// Kinetic energy ½m_w|v_free|² at the integer time [J].
    pub kinetic: f64,
    /// Work of gravity and of the applied force over the step [J].
    pub body_work: f64,
    /// Work done on the balls through the prescribed part of the velocity over the step [J].
    pub boundary_work: f64,
}

/// The energy terms of a wall of shape `shape` with mass `body`, moving at `v` [m/s] and turning
/// at `w` [rad/s] this step, pushed by the balls with `balls` [N] and turned by their moment
/// about the pivot `moment` [N·m], under gravity `gravity`, over `dt` [s]: the velocities at the
/// integer time are the means of this step's and the next one's, as for the balls. The boundary
/// work of the prescribed rotation is the caller's (wall by wall, with [`WallBody::free_spin`]).
#[allow(clippy::too_many_arguments)]
pub fn body_energy(
    body: &WallBody,
    shape: &WallShape,
    v: DVec3,
    w: DVec3,
    balls: DVec3,
    moment: DVec3,
    gravity: DVec3,
    dt: f64,
) -> BodyEnergy {
    let free = body.free_part(shape, v);
    let mean = free + 0.5 * body.velocity_change(shape, balls, gravity, dt);
    let mut e = BodyEnergy {
        kinetic: 0.5 * body.mass * mean.length_squared(),
        body_work: body
            .free_part(shape, body.external_force(gravity))
            .dot(mean)
            * dt,
        boundary_work: -balls.dot(v - free) * dt,
    };
    if let Some(a) = body.spin_axis {
        let spin = (body.free_spin(w) + 0.5 * body.spin_change(moment, dt)).dot(a);
        e.kinetic += 0.5 * body.moment_of_inertia * spin * spin;
        e.body_work += body.applied_moment * spin * dt;
    }
    e
}

#[cfg(test)]
mod tests {
    use super::*;

    fn floor() -> WallShape {
        WallShape::Plane {
            point: DVec3::ZERO,
            normal: DVec3::Z,
        }
    }

    #[test]
    fn a_guided_wall_moves_only_along_its_direction() {
        let g = DVec3::new(0.0, 0.0, -10.0);
        let mut body = WallBody::new(2.0);
        body.applied_force = DVec3::new(4.0, 0.0, 0.0);
        let balls = DVec3::new(0.0, 6.0, 30.0);
        // Free: a = (F_balls + F_a + m g)/m = (2, 3, 5).
        let close = |a: DVec3, b: DVec3| assert!((a - b).length() < 1e-15, "{a} {b}");
        close(
            body.velocity_change(&floor(), balls, g, 0.1),
            DVec3::new(0.2, 0.3, 0.5),
        );
        body.freedom = Freedom::Normal;
        let dv = body.velocity_change(&floor(), balls, g, 0.1);
        close(dv, DVec3::new(0.0, 0.0, 0.5));
        assert_eq!((dv.x, dv.y), (0.0, 0.0));
        body.freedom = Freedom::Axis(DVec3::Y);
        let dv = body.velocity_change(&floor(), balls, g, 0.1);
        close(dv, DVec3::new(0.0, 0.3, 0.0));
        assert_eq!((dv.x, dv.z), (0.0, 0.0));
    }

    #[test]
    fn a_guided_wall_s_prescribed_part_does_boundary_work() {
        let mut body = WallBody::new(1.0);
        body.freedom = Freedom::Normal;
        let v = DVec3::new(0.5, 0.0, 2.0);
        let e = body_energy(
            &body,
            &floor(),
            v,
            DVec3::ZERO,
            DVec3::new(-3.0, 0.0, 0.0),
            DVec3::ZERO,
            DVec3::ZERO,
            0.01,
        );
        // The balls push against the prescribed x motion: work done on them 3·0.5·0.01.
        assert!((e.boundary_work - 0.015).abs() < 1e-15);
        // No force along z: the free part's kinetic energy ½·1·2².
        assert_eq!(e.kinetic, 2.0);
        assert_eq!(e.body_work, 0.0);
    }
}
