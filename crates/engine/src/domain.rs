//! The model's domain (PFC's model domain and its condition, [`crate::config::Domain`]): a ball
//! whose centre leaves the box stops the run, or is removed with its contacts and bonds and logged
//! as a [`RemovedBall`]; and the removal of balls by hand ([`Simulation::retain_balls`]).

use crate::config::DomainExit;
use crate::contacts::HAS_BOND;
use crate::error::{invalid, EngineError};
use crate::law::rolling::{effective_radius, rolling_stiffness, rolling_strain_energy};
use crate::sim::Simulation;
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// A ball removed from the model because its centre left the domain ([`DomainExit::Remove`]).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct RemovedBall {
    /// Step at which it was removed (the steps done when the neighbour rebuild found it outside).
    pub step: u64,
    /// Time at which it was removed [s].
    pub time: f64,
    /// Ball identifier.
    pub id: u64,
    /// Centre when removed [m].
    pub position: DVec3,
    /// Velocity when removed [m/s].
    pub velocity: DVec3,
    /// Energy it took from the model [J]: its kinetic energy ½mv² + ½Iω² and the strain energy of
    /// its contacts and bonds (booked in [`crate::energy::Energy::removed`]).
    pub energy: f64,
}

impl Simulation {
    /// The first ball (lowest index) whose centre lies outside the model's domain, as an error;
    /// nothing without a domain. Whatever the domain's exit rule (a model is built inside it).
    pub(crate) fn check_domain(&self) -> Result<(), EngineError> {
        let s = &self.state;
        let Some(d) = s.config.domain else {
            return Ok(());
        };
        match s.balls.position.iter().position(|p| !d.contains(*p)) {
            None => Ok(()),
            Some(i) => Err(EngineError::OutsideDomain {
                id: s.balls.id[i],
                step: s.step,
                position: s.balls.position[i],
                min: d.min,
                max: d.max,
            }),
        }
    }

    /// The domain's exit rule at a neighbour rebuild (before the new contacts are detected): an
    /// error for a ball outside ([`DomainExit::Stop`]), or its removal ([`DomainExit::Remove`]).
    pub(crate) fn apply_domain(&mut self) -> Result<(), EngineError> {
        let Some(d) = self.state.config.domain else {
            return Ok(());
        };
        if d.exit == DomainExit::Stop {
            return self.check_domain();
        }
        let mut keep: Vec<bool> = self
            .state
            .balls
            .position
            .iter()
            .map(|p| d.contains(*p))
            .collect();
        if keep.iter().all(|&k| k) {
            return Ok(());
        }
        // A clump goes whole, with the first of its members that leaves.
        for c in &self.state.clumps {
            if c.members.iter().any(|&m| !keep[m as usize]) {
                for &m in &c.members {
                    keep[m as usize] = false;
                }
            }
        }
        let taken = self.energy_of(&keep);
        let s = &mut self.state;
        let b = &s.balls;
        for (i, _) in keep.iter().enumerate().filter(|(_, k)| !**k) {
            s.removed.push(RemovedBall {
                step: s.step,
                time: s.time,
                id: b.id[i],
                position: b.position[i],
                velocity: b.velocity[i],
                energy: taken[i],
            });
            s.removed_count += 1;
            s.energy.removed += taken[i];
        }
        self.drop_balls(&keep);
        Ok(())
    }

    /// The energy each ball with `keep[i]` false would take with it [J]: its kinetic energy (the
    /// inertial masses, as the kinetic term) and the strain energy of its contacts and bonds (a
    /// contact between two such balls is booked on its end1). 0 for the balls kept.
    fn energy_of(&self, keep: &[bool]) -> Vec<f64> {
        let s = &self.state;
        let b = &s.balls;
        let member = |i: usize| b.fixity[i] & crate::balls::CLUMP_MEMBER != 0;
        let mut e: Vec<f64> = (0..b.len())
            .map(|i| {
                if keep[i] || member(i) {
                    0.0
                } else {
                    b.kinetic_energy(i)
                }
            })
            .collect();
        // A clump's kinetic energy, as the model counts it, on its first member.
        for c in s.clumps.iter().filter(|c| !keep[c.members[0] as usize]) {
            e[c.members[0] as usize] += c.kinetic_energy();
        }
        let hertz = s.config.contact.stiffness.is_hertz();
        let arenas = s.contacts.iter().zip(&s.bonds).zip(&s.coefficients);
        for (k, ((c, bond), q)) in arenas.enumerate() {
            let (ia, ib) = (c.a as usize, c.b as usize);
            let Some(i) = [ia, ib].into_iter().find(|&i| !keep[i]) else {
                continue;
            };
            e[i] += c.strain_energy(q, hertz);
            if let Some(spring) = s.rolling.get(k) {
                let ks = q.shear_stiffness(c.gap, hertz);
                let kr = rolling_stiffness(ks, effective_radius(b.radius[ia], b.radius[ib]));
                e[i] += rolling_strain_energy(spring.moment, kr);
            }
            if let (true, Some(m)) = (c.flags & HAS_BOND != 0, s.bond_model_of(c)) {
                e[i] += c.bond(bond, &s.bond_params(), &b.radius).strain_energy(m);
            }
        }
        for c in s.wall_contacts.iter().filter(|c| !keep[c.ball as usize]) {
            e[c.ball as usize] +=
                c.strain_energy(hertz) + c.rolling_energy(b.radius[c.ball as usize], hertz);
        }
        e
    }

    /// Keeps only the balls for which `keep[i]` is true (PFC's `ball delete`); contacts and bonds
    /// of removed balls vanish. The energy the removed balls take (kinetic, and their contacts'
    /// and bonds' strain energy) is booked in [`crate::energy::Energy::removed`]; the energy their
    /// contacts dissipated stays in the slip and dashpot terms. A clump is kept or removed whole:
    /// some of its members without the others is refused, naming the clump.
    pub fn retain_balls(&mut self, keep: &[bool]) -> Result<(), EngineError> {
        let n = self.state.balls.len();
        if keep.len() != n {
            return Err(invalid(
                "keep",
                keep.len(),
                &format!("one flag per ball ({n})"),
            ));
        }
        for c in &self.state.clumps {
            let kept = c.members.iter().filter(|&&m| keep[m as usize]).count();
            if kept != 0 && kept != c.members.len() {
                return Err(invalid(
                    "keep",
                    format!(
                        "{kept} of the {} members of clump {}",
                        c.members.len(),
                        c.id
                    ),
                    "all of a clump's members or none",
                ));
            }
        }
        let taken: f64 = self.energy_of(keep).iter().sum();
        self.state.energy.removed += taken;
        self.drop_balls(keep);
        self.rebuild();
        self.choose_timestep(false)
    }

    /// [`Simulation::retain_balls`] without the rebuild and the timestep.
    fn drop_balls(&mut self, keep: &[bool]) {
        let n = self.state.balls.len();
        let mut new_index = vec![u32::MAX; n];
        let mut k = 0u32;
        for i in 0..n {
            if keep[i] {
                new_index[i] = k;
                k += 1;
            }
        }
        self.state.balls.retain_indices(keep);
        let s = &mut self.state;
        let (mut contacts, mut bonds, mut tallies) = (Vec::new(), Vec::new(), Vec::new());
        let (mut coefficients, mut rolling) = (Vec::new(), Vec::new());
        let arenas = s.contacts.iter().zip(&s.bonds).zip(&s.tallies);
        for (k, (((c, b), t), q)) in arenas.zip(&s.coefficients).enumerate() {
            let (a, bb) = (new_index[c.a as usize], new_index[c.b as usize]);
            let r = s.rolling.get(k);
            if a != u32::MAX && bb != u32::MAX {
                let mut c = *c;
                c.a = a;
                c.b = bb;
                contacts.push(c);
                bonds.push(*b);
                tallies.push(*t);
                coefficients.push(*q);
                rolling.extend(r);
            } else {
                s.retired_energy.0 += t.slip;
                s.retired_energy.1 += t.dashpot;
                s.retired_rolling += r.map_or(0.0, |r| r.slip_energy);
            }
        }
        s.contacts = contacts;
        s.bonds = bonds;
        s.tallies = tallies;
        s.coefficients = coefficients;
        s.rolling = rolling;
        for c in s
            .wall_contacts
            .iter()
            .filter(|c| new_index[c.ball as usize] == u32::MAX)
        {
            s.retired_energy.0 += c.slip_energy;
            s.retired_energy.1 += c.dashpot_energy;
            s.retired_rolling += c.rolling_slip;
        }
        s.wall_contacts
            .retain(|c| new_index[c.ball as usize] != u32::MAX);
        for c in &mut s.wall_contacts {
            c.ball = new_index[c.ball as usize];
        }
        s.retired_bonds.retain(|(a, b, _)| {
            new_index[*a as usize] != u32::MAX && new_index[*b as usize] != u32::MAX
        });
        for (a, b, _) in &mut s.retired_bonds {
            *a = new_index[*a as usize];
            *b = new_index[*b as usize];
        }
        // The clumps: those removed whole go, the others take their members' new indices.
        s.clumps
            .retain(|c| new_index[c.members[0] as usize] != u32::MAX);
        for c in &mut s.clumps {
            for m in &mut c.members {
                *m = new_index[*m as usize];
            }
        }
        s.balls.rehome_large();
        s.reference_positions = crate::huge::copy(&s.balls.position);
    }

    /// Total number of balls removed on leaving the domain so far.
    pub fn removed_count(&self) -> u64 {
        self.state.removed_count
    }

    /// Takes the balls removed on leaving the domain since the last call.
    pub fn take_removed(&mut self) -> Vec<RemovedBall> {
        std::mem::take(&mut self.state.removed)
    }
}
