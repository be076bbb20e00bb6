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
    /// Adds what `o` has.
    #[inline]
    pub fn merge(&mut self, o: WallsHave) {
        self.rolling |= o.rolling;
        self.turning |= o.turning;
        self.curved |= o.curved;
        self.moving_tubes |= o.moving_tubes;
        self.mass |= o.mass;
        self.spinning |= o.spinning;
        self.triangles |= o.triangles;
    }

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

/// Takes this step's sums of the balls' forces on each wall (`seen.sums`) into the walls and,
/// with `energy`, adds the walls' work of this step to the energy budget, in one pass: the work
/// done on the balls at the walls' velocities; a wall with mass is part of the system, its
/// prescribed motion alone does boundary work, and its kinetic energy and its loads' work count
/// (once for a body of several walls, at its first wall). Only the walls that move and those
/// touched on this step or the last are visited (a wall at rest does no work, and the others'
/// sums stay zero), unless `seen` asks for all.
pub(crate) fn take_sums(s: &mut State, seen: &mut WallsSeen, energy: bool) {
    let n = s.walls.len().min(seen.sums.sums.len());
    if seen.sums.all || !seen.valid {
        let mut body_end = 0;
        for i in 0..n {
            take_sum(s, &seen.sums.sums, i, energy, &mut body_end);
        }
        seen.sums.all = false;
        return;
    }
    let mut visit = std::mem::take(&mut seen.visit);
    merge_ascending(
        &mut visit,
        [&seen.moving, &seen.sums.touched, &seen.sums.before],
    );
    // A body's walls all move: visited in order, from its first.
    let mut body_end = 0;
    for &i in &visit {
        take_sum(s, &seen.sums.sums, i as usize, energy, &mut body_end);
    }
    seen.visit = visit;
}

/// The lists `from` (each ascending, without repeats) merged into `out`: ascending, each index
/// once, in one pass.
fn merge_ascending(out: &mut Vec<u32>, from: [&[u32]; 3]) {
    out.clear();
    let mut at = [0usize; 3];
    while let Some(x) = (0..3).filter_map(|l| from[l].get(at[l])).min().copied() {
        out.push(x);
        for l in 0..3 {
            if from[l].get(at[l]) == Some(&x) {
                at[l] += 1;
            }
        }
    }
}

/// [`take_sums`] for wall `i`; `body_end`: the end of the last body counted (the walls are
/// visited in order, a body's from its first).
fn take_sum(s: &mut State, sums: &[WallSum], i: usize, energy: bool, body_end: &mut usize) {
    let (dt, g) = (s.dt, s.config.gravity);
    let sum = &sums[i];
    let w = &mut s.walls[i];
    w.force = sum.force;
    w.moment = sum.moment;
    w.radial_force = sum.radial;
    w.contact_stiffness = sum.stiffness;
    w.contact_count = sum.count;
    if !energy {
        return;
    }
    let w = &s.walls[i];
    if let Some(body) = &w.body {
        if i >= *body_end {
            // The body's later walls are not taken yet: their sums are read from `sums`.
            let r = body_at(&s.walls, i).unwrap_or(i..i + 1);
            *body_end = r.end;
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

/// Step (5) for the walls with mass: their velocities at t + Δt/2 from this step's forces (a body
/// of several walls from their summed force; each of its walls takes the first one's new
/// velocity). Errors, naming the wall, when one stops being finite.
pub(crate) fn accelerate_walls(s: &mut State, seen: &WallsSeen) -> Result<(), EngineError> {
    let (dt, g) = (s.dt, s.config.gravity);
    // The walls with mass move: among `seen.moving` (in order), unless it is not made yet.
    let all: Vec<u32>;
    let candidates = if seen.valid {
        &seen.moving
    } else {
        all = (0..s.walls.len() as u32).collect();
        &all
    };
    let mut end = 0;
    for &i in candidates {
        let i = i as usize;
        if i < end {
            continue;
        }
        let Some(r) = body_at(&s.walls, i) else {
            continue;
        };
        end = r.end;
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

/// A wall that cannot move unless changed from outside the step: no servo, no mass, no velocity,
/// no turn, no change of radius.
fn at_rest(w: &Wall) -> bool {
    w.servo.is_none()
        && w.body.is_none()
        && w.velocity == DVec3::ZERO
        && w.angular_velocity == DVec3::ZERO
        && w.radial_velocity == 0.0
}

/// What the step keeps of the walls from step to step (derived, never saved): which of them
/// move, what those at rest have, and the walls' sums. A model of many walls at rest (a mesh's
/// thousands of facets) then visits only the moving ones and those the balls touch. Made again
/// from every wall on the step after [`WallsSeen::forget`] (any change through
/// `Simulation::walls_mut`).
#[derive(Debug, Default)]
pub(crate) struct WallsSeen {
    /// Whether `moving`, `rest_have` and `rest_move` describe the walls.
    valid: bool,
    /// The walls that may move, in order.
    moving: Vec<u32>,
    /// What the walls at rest have.
    rest_have: WallsHave,
    /// How far a point of a wall at rest has moved since the last rebuild [m] (moved from
    /// outside the step before it came to rest; 0 after a rebuild).
    rest_move: f64,
    /// The walls' sums of the step.
    pub sums: WallSums,
    /// The walls [`take_sums`] visits (a buffer).
    visit: Vec<u32>,
}

impl WallsSeen {
    /// The walls may have changed: look at all of them on the next step.
    pub fn forget(&mut self) {
        self.valid = false;
    }

    /// A neighbour rebuild took the walls' places as the new reference.
    pub fn rebuilt(&mut self) {
        self.rest_move = 0.0;
    }
}

/// The walls' sums of a step, one a wall (only the touched ones non-zero), kept between steps so
/// that only the walls touched on the last step are cleared.
#[derive(Debug, Default)]
pub(crate) struct WallSums {
    /// One a wall.
    pub sums: Vec<WallSum>,
    /// The walls touched on this step, in order.
    pub touched: Vec<u32>,
    /// The walls touched on the step before, in order (their sums cleared on this one).
    pub before: Vec<u32>,
    /// Whether every wall's sums must be taken (the first step, or a new number of walls).
    pub all: bool,
    /// Each member's buffer of one block's sums, one a wall (zero between blocks).
    scratch: Vec<std::sync::Mutex<Vec<WallSum>>>,
}

impl WallSums {
    /// `members` buffers of `walls` zero sums for the blocks' contact laws.
    pub fn scratch(&mut self, members: usize, walls: usize) -> &[std::sync::Mutex<Vec<WallSum>>] {
        self.scratch
            .resize_with(members.max(self.scratch.len()), Default::default);
        for b in &mut self.scratch {
            let b = b.get_mut().unwrap_or_else(|e| e.into_inner());
            if b.len() != walls {
                b.clear();
                b.resize(walls, WallSum::default());
            }
        }
        &self.scratch
    }

    /// Clears the last step's sums, for `walls` walls.
    pub fn start(&mut self, walls: usize) {
        if self.sums.len() != walls {
            self.sums.clear();
            self.sums.resize(walls, WallSum::default());
            self.touched.clear();
            self.before.clear();
            self.all = true;
        }
        for &i in &self.touched {
            self.sums[i as usize] = WallSum::default();
        }
        std::mem::swap(&mut self.before, &mut self.touched);
        self.touched.clear();
    }

    /// Adds a block's sums `b` of wall `i`.
    pub fn add(&mut self, i: u32, b: &WallSum) {
        self.sums[i as usize].add(b);
        self.touched.push(i);
    }

    /// The step's sums are complete.
    pub fn finish(&mut self) {
        self.touched.sort_unstable();
        self.touched.dedup();
    }
}

/// (1) of the cycle for the walls: servo velocities from last step's forces (a group's over its
/// walls), then translation and turn (and a cylinder's change of radius, which must leave it a
/// radius). In the same pass (a mesh has thousands of walls): what the walls have, for the
/// step's choice of loops, and how far a point of a wall may have moved since the last
/// neighbour rebuild [m]: its reference point's displacement, plus, for a turning wall, the
/// angle turned times the reach (|(R − I)r| ≤ θ|r| for a turn R by θ), and a cylinder's change
/// of radius. Visits the moving walls of `seen` only, or every wall (and notes which move) when
/// it is not made yet.
pub(crate) fn move_walls(
    s: &mut State,
    seen: &mut WallsSeen,
) -> Result<(WallsHave, f64), EngineError> {
    let dt = s.dt;
    let mut any = WallsHave::default();
    let mut wall_move: f64 = 0.0;
    // A mesh's facets turn by one rotation, made once.
    let mut turn = None;
    // The end of the last servo group driven.
    let mut servo_end = 0;
    let mut visit = |s: &mut State, i: usize| -> Result<(WallsHave, f64), EngineError> {
        if i >= servo_end {
            if let Some(r) = servo_group_at(&s.walls, i) {
                servo_end = r.end;
                drive_servo_group(&mut s.walls[r], dt);
            }
        }
        let w = &mut s.walls[i];
        w.advance_turning(dt, &mut turn);
        if let WallShape::Cylinder { radius, .. } = w.shape {
            if radius <= 0.0 || radius.is_nan() {
                return Err(invalid(
                    &format!("wall {}: radius", w.id),
                    radius,
                    "> 0 m (its servo closed the cylinder: a target it cannot reach)",
                ));
            }
        }
        let mut have = WallsHave::default();
        have.add(w);
        let mut d = 0.0;
        if let Some(r) = s.reference_walls.get(i) {
            d = (w.shape.origin() - *r).length();
            if w.turned > 0.0 {
                d += w.turned * w.reach;
            }
            if w.radial_travel > 0.0 {
                d += w.radial_travel;
            }
        }
        Ok((have, d))
    };
    if seen.valid {
        for k in 0..seen.moving.len() {
            let (have, d) = visit(s, seen.moving[k] as usize)?;
            any.merge(have);
            wall_move = wall_move.max(d);
        }
        any.merge(seen.rest_have);
        return Ok((any, wall_move.max(seen.rest_move)));
    }
    let (mut moving, mut rest_have, mut rest_move) = (Vec::new(), WallsHave::default(), 0.0f64);
    for i in 0..s.walls.len() {
        let still = at_rest(&s.walls[i]);
        let (have, d) = visit(s, i)?;
        if still {
            rest_have.merge(have);
            rest_move = rest_move.max(d);
        } else {
            moving.push(i as u32);
        }
        any.merge(have);
        wall_move = wall_move.max(d);
    }
    (seen.moving, seen.rest_have, seen.rest_move) = (moving, rest_have, rest_move);
    seen.valid = true;
    Ok((any, wall_move))
}
