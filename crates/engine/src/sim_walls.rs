//! The walls' part of a step's bookkeeping: what the walls ask of the step's loops, their work
//! on the model, and the law of motion of the walls with mass ([`crate::wall_body`]).

use crate::blocks::WallSum;
use crate::error::{invalid, EngineError};
use crate::sim::State;
use crate::wall_body::body_energy;
use crate::walls::{Wall, WallShape};
use glam::DVec3;
use std::ops::Range;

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
    /// A free spin (a wall with mass and a spin axis: the step sums its moment).
    pub spinning: bool,
    /// A triangle's shape.
    pub triangles: bool,
}

impl WallsHave {
    /// Adds what wall `w` has.
    #[inline]
    pub fn add(&mut self, w: &Wall) {
        self.rolling |= w.rolling_friction > 0.0;
        self.turning |= w.turns();
        self.curved |= !w.shape.is_flat();
        self.moving_tubes |= w.radial_velocity != 0.0;
        self.mass |= w.body.is_some();
        self.spinning |= w.body.as_ref().is_some_and(|b| b.spin_axis.is_some());
        self.triangles |= matches!(w.shape, WallShape::Triangle { .. });
    }
}

/// The rigid body wall `i` begins: the range of walls that move with it (itself alone, or the
/// consecutive walls of its [`crate::wall_body::WallBody::group`]); `None` without a mass.
pub(crate) fn body_at(walls: &[Wall], i: usize) -> Option<Range<usize>> {
    walls[i].body.as_ref()?;
    Some(run_of(walls, i, |w| w.body.as_ref().and_then(|b| b.group)))
}

/// The walls from `i` on that share wall `i`'s `group` (consecutive; itself alone without one).
fn run_of(walls: &[Wall], i: usize, group: impl Fn(&Wall) -> Option<u64>) -> Range<usize> {
    let mut end = i + 1;
    if let Some(g) = group(&walls[i]) {
        while end < walls.len() && group(&walls[end]) == Some(g) {
            end += 1;
        }
    }
    i..end
}

/// The walls that share the servo of several walls ([`crate::walls::Servo::group`]) wall `i`
/// begins; `None` when wall `i` has no such servo.
pub(crate) fn servo_group_at(walls: &[Wall], i: usize) -> Option<Range<usize>> {
    walls[i].servo?.group?;
    Some(run_of(walls, i, |w| w.servo.and_then(|s| s.group)))
}

/// The servo groups of `walls`, in order.
pub(crate) fn servo_groups(walls: &[Wall]) -> impl Iterator<Item = Range<usize>> + '_ {
    runs(walls, servo_group_at)
}

/// The ranges `at` finds in `walls`, in order, each searched from the end of the last.
fn runs(
    walls: &[Wall],
    at: fn(&[Wall], usize) -> Option<Range<usize>>,
) -> impl Iterator<Item = Range<usize>> + '_ {
    let mut i = 0;
    std::iter::from_fn(move || {
        while i < walls.len() {
            match at(walls, i) {
                Some(r) => {
                    i = r.end;
                    return Some(r);
                }
                None => i += 1,
            }
        }
        None
    })
}

/// Step (1) for the walls of one servo group (`group`, validated: one servo with a direction d,
/// one velocity): F^c = −(ΣF)·d and K^c = ΣK over them from last step's sums, in their order,
/// and the servo's velocity given to each.
pub(crate) fn drive_servo_group(group: &mut [Wall], dt: f64) {
    let Some(servo) = group[0].servo else { return };
    let d = servo.direction.unwrap_or_else(|| group[0].shape.normal());
    let f_c = -summed(group, |w| w.force).dot(d);
    let k_c = group.iter().fold(0.0, |k, w| k + w.contact_stiffness);
    let v = servo.velocity(group[0].velocity, d, f_c, k_c, dt);
    for w in group {
        w.velocity = v;
    }
}

/// The rigid bodies of `walls`, in order: each the range of walls that move as one.
pub(crate) fn bodies(walls: &[Wall]) -> impl Iterator<Item = Range<usize>> + '_ {
    runs(walls, body_at)
}

/// `part` of `items` summed in their order (one item: itself).
fn summed<T>(items: &[T], part: impl Fn(&T) -> DVec3) -> DVec3 {
    match items {
        [one] => part(one),
        all => all.iter().fold(DVec3::ZERO, |f, w| f + part(w)),
    }
}

/// The balls' force on the body of the walls `r`, summed in their order [N].
pub(crate) fn body_force(walls: &[Wall], r: Range<usize>) -> DVec3 {
    summed(&walls[r], |w| w.force)
}

/// The balls' moment about the pivot on the body of the walls `r`, summed in their order [N·m].
pub(crate) fn body_moment(walls: &[Wall], r: Range<usize>) -> DVec3 {
    summed(&walls[r], |w| w.moment)
}

/// Takes this step's sums of the balls' forces on each wall (`sums`, one a wall) into the walls
/// and, with `energy`, adds the walls' work of this step to the energy budget, in one pass: the
/// work done on the balls at the walls' velocities; a wall with mass is part of the system, its
/// prescribed motion alone does boundary work, and its kinetic energy and its loads' work count
/// (once for a body of several walls, at its first wall).
pub(crate) fn take_sums(s: &mut State, sums: &[WallSum], energy: bool) {
    let (dt, g) = (s.dt, s.config.gravity);
    let mut body_end = 0;
    for i in 0..s.walls.len().min(sums.len()) {
        let sum = &sums[i];
        let w = &mut s.walls[i];
        w.force = sum.force;
        w.moment = sum.moment;
        w.radial_force = sum.radial;
        w.contact_stiffness = sum.stiffness;
        w.contact_count = sum.count;
        if !energy {
            continue;
        }
        let w = &s.walls[i];
        if let Some(body) = &w.body {
            if i >= body_end {
                // The body's later walls are not taken yet: their sums are read from `sums`.
                let r = body_at(&s.walls, i).unwrap_or(i..i + 1);
                body_end = r.end;
                let f = summed(&sums[r.clone()], |x| x.force);
                let m = if body.spin_axis.is_some() {
                    summed(&sums[r], |x| x.moment)
                } else {
                    DVec3::ZERO
                };
                let e = body_energy(body, &w.shape, w.velocity, w.angular_velocity, f, m, g, dt);
                s.energy.kinetic += e.kinetic;
                s.energy.body_work += e.body_work;
                s.energy.boundary_work += e.boundary_work;
            }
        } else if w.force != DVec3::ZERO {
            s.energy.boundary_work += -w.force.dot(w.velocity) * dt;
        }
        if w.turns() {
            // A free spin is the body's own motion: only the prescribed rest does boundary work.
            let free = w
                .body
                .as_ref()
                .map_or(DVec3::ZERO, |b| b.free_spin(w.angular_velocity));
            s.energy.boundary_work += -w.moment.dot(w.angular_velocity - free) * dt;
        }
        if w.radial_velocity != 0.0 {
            s.energy.boundary_work += -w.radial_force * w.radial_velocity * dt;
        }
    }
}

/// Step (5) for the walls with mass: their velocities at t + Δt/2 from this step's forces (a body
/// of several walls from their summed force; each of its walls takes the first one's new
/// velocity). Errors, naming the wall, when one stops being finite.
pub(crate) fn accelerate_walls(s: &mut State) -> Result<(), EngineError> {
    let (dt, g) = (s.dt, s.config.gravity);
    let mut i = 0;
    while i < s.walls.len() {
        let Some(r) = body_at(&s.walls, i) else {
            i += 1;
            continue;
        };
        i = r.end;
        let f = body_force(&s.walls, r.clone());
        let spins = s.walls[r.start]
            .body
            .as_ref()
            .is_some_and(|b| b.spin_axis.is_some());
        let m = if spins {
            body_moment(&s.walls, r.clone())
        } else {
            DVec3::ZERO
        };
        let lead = &mut s.walls[r.start];
        lead.accelerate(f, m, dt, g);
        if !(lead.velocity.is_finite() && lead.angular_velocity.is_finite()) {
            return Err(invalid(
                &format!("wall {}: velocity", lead.id),
                lead.velocity,
                "finite (the wall with mass was flung: a timestep too large for its mass?)",
            ));
        }
        let (v, w) = (lead.velocity, lead.angular_velocity);
        for member in &mut s.walls[r.start + 1..r.end] {
            member.velocity = v;
            if spins {
                member.angular_velocity = w;
            }
        }
    }
    Ok(())
}
