//! The model's clumps ([`crate::clump`]): making them, reading them, setting their motion, and
//! their part of the step.

use crate::balls::{CLUMP_MEMBER, FIX_ROTATION, FIX_TRANSLATION};
use crate::clump::{move_clumps, Clump, ClumpSpec, ClumpStep};
use crate::error::{invalid, EngineError};
use crate::motion::MotionReport;
use crate::sim::{Simulation, State};
use glam::DVec3;

impl Simulation {
    /// Makes the balls of indices `members` of a built model a rigid clump of identifier `id` and
    /// returns its index in [`Simulation::clumps`]. The clump takes the members' mass properties, momentum
    /// and angular momentum as they are (their velocities become the rigid body's); the contacts
    /// among them are deleted (their dissipated energy kept) and none forms again. Refused, by
    /// name: an id already used, a ball in another clump, a fixed ball (fix the clump instead,
    /// [`Simulation::set_clump_fixity`]) and an intact bond between two members. A domain that
    /// removes the balls leaving it takes a clump whole, with the first of its members that
    /// leaves. Members that overlap beyond the overlap limit
    /// cannot be in a model before they are a clump: make those with [`Simulation::with_clumps`].
    pub fn add_clump(&mut self, id: u64, members: &[usize]) -> Result<usize, EngineError> {
        let c = self.new_clump_checked(id, members)?;
        let s = &self.state;
        let b = &s.balls;
        let of = |i: u32| c.members.binary_search(&i).is_ok();
        let inside: Vec<bool> = s.contacts.iter().map(|k| of(k.a) && of(k.b)).collect();
        if let Some(k) = s
            .contacts
            .iter()
            .zip(&inside)
            .find(|(k, &inn)| inn && k.is_bonded())
            .map(|(k, _)| k)
        {
            return Err(invalid(
                &format!("clump {id}: balls"),
                format!(
                    "balls {} and {}, bonded",
                    b.id[k.a as usize], b.id[k.b as usize]
                ),
                "balls without intact bonds among them",
            ));
        }
        let ke0 = self.kinetic_energy();
        let strain0 = self.strain_energies().0;
        let s = &mut self.state;
        // The contacts among the members go, their dissipated energy kept as a deleted contact's.
        for (t, _) in s.tallies.iter().zip(&inside).filter(|(_, &inn)| inn) {
            s.retired_energy.0 += t.slip;
            s.retired_energy.1 += t.dashpot;
        }
        if !s.rolling.is_empty() {
            for (r, _) in s.rolling.iter().zip(&inside).filter(|(_, &inn)| inn) {
                s.retired_rolling += r.slip_energy;
            }
            keep(&mut s.rolling, &inside);
        }
        keep(&mut s.contacts, &inside);
        keep(&mut s.bonds, &inside);
        keep(&mut s.tallies, &inside);
        keep(&mut s.coefficients, &inside);
        for &i in &c.members {
            s.balls.fixity[i as usize] = CLUMP_MEMBER;
        }
        c.place_members(&mut s.balls, c.orientation);
        s.clumps.push(c);
        // (Under density scaling `refresh` scales the clump with its members.)
        self.refresh()?;
        // The strain of the deleted overlaps goes with them, as the joining's kinetic energy does.
        let lost = strain0 - self.strain_energies().0;
        self.state.energy.initial -= lost;
        self.book_kinetic_change(ke0);
        Ok(self.state.clumps.len() - 1)
    }

    /// The clump of `spec`, after the checks of [`Simulation::add_clump`] (all but the bonds),
    /// its members marked and put on it.
    pub(crate) fn new_clump(&mut self, spec: &ClumpSpec) -> Result<Clump, EngineError> {
        let mut c = self.new_clump_checked(spec.id, &spec.members)?;
        let (v, w, f) = (spec.velocity, spec.angular_velocity, spec.fixity);
        let key = |k: &str| format!("clump {}: {k}", spec.id);
        if let Some(v) = v.filter(|v| !v.is_finite()) {
            return Err(invalid(&key("velocity"), v, "finite numbers"));
        }
        if let Some(w) = w.filter(|w| !w.is_finite()) {
            return Err(invalid(&key("angular_velocity"), w, "finite numbers"));
        }
        if f & !(FIX_TRANSLATION | FIX_ROTATION) != 0 {
            return Err(invalid(&key("fixity"), f, "FIX_TRANSLATION | FIX_ROTATION"));
        }
        c.velocity = v.unwrap_or(c.velocity);
        if let Some(w) = w {
            c.angular_velocity = w;
            c.angular_momentum = c.world_inertia(c.orientation) * w;
        }
        c.fixity = f;
        let b = &mut self.state.balls;
        for &i in &c.members {
            b.fixity[i as usize] = CLUMP_MEMBER;
        }
        c.place_members(b, c.orientation);
        Ok(c)
    }

    fn new_clump_checked(&self, id: u64, members: &[usize]) -> Result<Clump, EngineError> {
        let s = &self.state;
        if s.clumps.iter().any(|c| c.id == id) {
            return Err(invalid("clump.id", id, "an id no other clump has"));
        }
        let c = Clump::from_balls(id, members, &s.balls)
            .map_err(|r| invalid(&format!("clump {id}: balls"), r, "distinct ball indices"))?;
        let b = &s.balls;
        for &i in &c.members {
            let (f, ball) = (b.fixity[i as usize], b.id[i as usize]);
            if f & CLUMP_MEMBER != 0 {
                return Err(invalid(
                    &format!("clump {id}: balls"),
                    format!("ball {ball}"),
                    "balls in no other clump",
                ));
            }
            if f & (FIX_TRANSLATION | FIX_ROTATION) != 0 {
                return Err(invalid(
                    &format!("clump {id}: balls"),
                    format!("ball {ball}, fixed"),
                    "free balls (fix the clump, not its members)",
                ));
            }
        }
        Ok(c)
    }

    /// The clumps.
    pub fn clumps(&self) -> &[Clump] {
        &self.state.clumps
    }

    /// Index of the clump with identifier `id`.
    pub fn clump_index(&self, id: u64) -> Option<usize> {
        self.state.clumps.iter().position(|c| c.id == id)
    }

    /// Sets clump `k`'s velocity `v` [m/s] and angular velocity `w` [rad/s] (world frame), and its
    /// members' accordingly.
    pub fn set_clump_motion(&mut self, k: usize, v: DVec3, w: DVec3) -> Result<(), EngineError> {
        let n = self.state.clumps.len();
        let c = self
            .state
            .clumps
            .get(k)
            .ok_or_else(|| invalid("clump index", k, &format!("0..{n}")))?;
        if !(v.is_finite() && w.is_finite()) {
            return Err(invalid(
                &format!("clump {}: velocity", c.id),
                format!("{v}, {w}"),
                "finite numbers",
            ));
        }
        let ke0 = self.kinetic_energy();
        let s = &mut self.state;
        s.clumps[k].set_motion(v, w, &mut s.balls);
        self.book_kinetic_change(ke0);
        Ok(())
    }

    /// Books a change of the kinetic energy made by hand (from `before` [J] to now) in the
    /// energy balance's initial energy, so that the residual stays as it was: joining balls into
    /// a clump, or setting its motion, is no work of the model's.
    fn book_kinetic_change(&mut self, before: f64) {
        let d = self.kinetic_energy() - before;
        self.state.energy.initial += d;
        self.state.energy.kinetic += d;
    }

    /// Sets clump `k`'s fixity ([`FIX_TRANSLATION`], [`FIX_ROTATION`]): its fixed components keep
    /// their velocity (set it first with [`Simulation::set_clump_motion`]).
    pub fn set_clump_fixity(&mut self, k: usize, fixity: u8) -> Result<(), EngineError> {
        let n = self.state.clumps.len();
        if fixity & !(FIX_TRANSLATION | FIX_ROTATION) != 0 {
            return Err(invalid(
                "clump fixity",
                fixity,
                "FIX_TRANSLATION | FIX_ROTATION",
            ));
        }
        let c = self
            .state
            .clumps
            .get_mut(k)
            .ok_or_else(|| invalid("clump index", k, &format!("0..{n}")))?;
        c.fixity = fixity;
        self.choose_timestep(false)
    }

    /// (4)–(5) for the clumps, after the balls' pass reported `free`: returns the two reports
    /// combined.
    pub(crate) fn move_clumps(&mut self, free: MotionReport) -> Result<MotionReport, EngineError> {
        let s = &mut self.state;
        let p = ClumpStep {
            dt: s.dt,
            gravity: s.config.gravity,
            alpha: s.config.local_damping,
            energy: s.config.track_energy,
        };
        let team = Some(&*self.team);
        let rep = move_clumps(
            &mut s.clumps,
            &mut s.balls,
            &p,
            &s.reference_positions,
            team,
        );
        let rep = free.combine(rep);
        if let Some(i) = rep.bad_ball {
            return Err(EngineError::NonFinite {
                quantity: "velocity or position",
                id: s.balls.id[i],
                step: s.step,
            });
        }
        Ok(rep)
    }
}

impl State {
    /// The masses the dashpots are judged on [kg], m_A of physics.md §1.3, from the balls' masses
    /// `mass` (inertial or gravitational): a free ball's own, a clump member's the sum of `mass`
    /// over its clump's members (the body's, as PFC takes a pebble's piece); `None` in a model
    /// without clumps (each ball's own).
    pub(crate) fn dashpot_masses(&self, mass: &[f64]) -> Option<Vec<f64>> {
        if self.clumps.is_empty() {
            return None;
        }
        let mut out = mass.to_vec();
        for c in &self.clumps {
            let body: f64 = c.members.iter().map(|&i| mass[i as usize]).sum();
            for &i in &c.members {
                out[i as usize] = body;
            }
        }
        Some(out)
    }
}

/// Keeps the entries of `v` whose `drop` is false, in order.
fn keep<T: Copy>(v: &mut Vec<T>, drop: &[bool]) {
    let mut k = 0;
    for i in 0..v.len() {
        if !drop[i] {
            v[k] = v[i];
            k += 1;
        }
    }
    v.truncate(k);
}
