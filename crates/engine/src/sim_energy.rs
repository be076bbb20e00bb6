//! The energy budget of a model (physics.md §7): stored terms evaluated on demand, dissipated
//! terms accumulated by the cycle.

use crate::contacts::{Tally, HAS_BOND};
use crate::energy::Energy;
use crate::error::EngineError;
use crate::law::rolling::{effective_radius, rolling_stiffness, rolling_strain_energy};
use crate::sim::Simulation;

impl Simulation {
    /// Restarts the energy bookkeeping from now: accumulated terms are zeroed and the initial energy
    /// becomes the present stored + kinetic energy.
    pub fn reset_energy(&mut self) {
        let s = &mut self.state;
        s.energy = Energy {
            kinetic: s.energy.kinetic,
            ..Energy::default()
        };
        s.retired_energy = (0.0, 0.0);
        s.retired_rolling = 0.0;
        s.tallies.fill(Tally::default());
        for r in &mut s.rolling {
            r.slip_energy = 0.0;
        }
        for c in &mut s.wall_contacts {
            c.slip_energy = 0.0;
            c.dashpot_energy = 0.0;
            c.rolling_slip = 0.0;
        }
        self.state.energy.initial = self.energy().mechanical();
    }

    /// Strain energy ½k_nU² (Hertz: (2/5)h_n U^{5/2}) of the overlaps present before the first
    /// step [J].
    pub(crate) fn overlap_energy(&self) -> f64 {
        let s = &self.state;
        let b = &s.balls;
        let hertz = s.config.contact.stiffness.is_hertz();
        let spring = |kn: f64, u: f64| {
            if hertz {
                crate::law::hertz::normal_energy(kn, u)
            } else {
                0.5 * kn * u * u
            }
        };
        let mut e = 0.0;
        // A pair through a periodic face by its nearest image.
        let image = crate::periodic::image_of(&s.config);
        for (c, q) in s.contacts.iter().zip(&s.coefficients) {
            let (ia, ib) = (c.a as usize, c.b as usize);
            let d = crate::periodic::nearest_in(image.as_ref(), b.position[ib] - b.position[ia]);
            let u = b.radius[ia] + b.radius[ib] - d.length();
            if u > 0.0 {
                e += spring(q.kn, u);
            }
        }
        for (k, c) in s.wall_contacts.iter().enumerate() {
            let i = c.ball as usize;
            let (x, r) = (b.position[i], b.radius[i]);
            if !crate::mesh::facet_acts(k, &s.wall_contacts, &s.walls, x, r) {
                continue;
            }
            if let Some((cp, _)) = s.walls[c.wall as usize].shape.closest_point(x) {
                let u = b.radius[i] - cp.distance(b.position[i]);
                if u > 0.0 {
                    e += spring(c.kn, u);
                }
            }
        }
        e
    }

    /// Strain energy now stored in contacts (their linear and rolling springs) and bonds [J].
    pub fn stored_energy(&self) -> f64 {
        let (c, b) = self.strain_energies();
        c + b + self.rolling_energy()
    }

    pub(crate) fn strain_energies(&self) -> (f64, f64) {
        let s = &self.state;
        let hertz = s.config.contact.stiffness.is_hertz();
        let mut ec = 0.0;
        let mut eb = 0.0;
        for ((c, b), q) in s.contacts.iter().zip(&s.bonds).zip(&s.coefficients) {
            ec += c.strain_energy(q, hertz);
            if let (true, Some(m)) = (c.flags & HAS_BOND != 0, s.bond_model_of(c)) {
                eb += c
                    .bond(b, &s.bond_params(), &s.balls.radius)
                    .strain_energy(m);
            }
        }
        for c in &s.wall_contacts {
            ec += c.strain_energy(hertz);
        }
        (ec, eb)
    }

    /// Kinetic energy Σ½m_i v² + ½I_i ω² with the current (half-step) velocities, and
    /// ½m_w v_w² of each wall with mass along its free directions, and ½I_wω² of its free spin
    /// (once for a body of several walls) [J].
    pub fn kinetic_energy(&self) -> f64 {
        let b = &self.state.balls;
        let all = &self.state.walls;
        let walls = crate::sim_walls::bodies(all).filter_map(|r| {
            let w = &all[r.start];
            let body = w.body.as_ref()?;
            let spin = body.free_spin(w.angular_velocity).length_squared();
            Some(
                0.5 * body.mass * body.free_part(&w.shape, w.velocity).length_squared()
                    + 0.5 * body.moment_of_inertia * spin,
            )
        });
        let member = |i: &usize| b.fixity[*i] & crate::balls::CLUMP_MEMBER != 0;
        let clumps = self.state.clumps.iter().map(|c| c.kinetic_energy());
        (0..b.len())
            .filter(|i| !member(i))
            .map(|i| b.kinetic_energy(i))
            .sum::<f64>()
            + clumps.sum::<f64>()
            + walls.sum::<f64>()
    }

    /// The energy budget now (stored terms evaluated now, dissipation accumulated).
    pub fn energy(&self) -> Energy {
        let s = &self.state;
        let mut e = s.energy;
        let (ec, eb) = self.strain_energies();
        e.contact_strain = ec;
        e.bond_strain = eb;
        let mut slip = s.retired_energy.0;
        let mut dash = s.retired_energy.1;
        for t in &s.tallies {
            slip += t.slip;
            dash += t.dashpot;
        }
        for c in &s.wall_contacts {
            slip += c.slip_energy;
            dash += c.dashpot_energy;
        }
        e.slip = slip;
        e.dashpot = dash;
        e.rolling_strain = self.rolling_energy();
        e.rolling_slip = s.retired_rolling
            + s.rolling.iter().map(|r| r.slip_energy).sum::<f64>()
            + s.wall_contacts.iter().map(|c| c.rolling_slip).sum::<f64>();
        e
    }

    /// Strain energy now stored in the rolling springs, ball–ball and ball–wall [J].
    pub fn rolling_energy(&self) -> f64 {
        let s = &self.state;
        let r = &s.balls.radius;
        let hertz = s.config.contact.stiffness.is_hertz();
        let mut e = 0.0;
        for ((c, q), spring) in s.contacts.iter().zip(&s.coefficients).zip(&s.rolling) {
            let r_eff = effective_radius(r[c.a as usize], r[c.b as usize]);
            let ks = q.shear_stiffness(c.gap, hertz);
            e += rolling_strain_energy(spring.moment, rolling_stiffness(ks, r_eff));
        }
        for c in &s.wall_contacts {
            e += c.rolling_energy(r[c.ball as usize], hertz);
        }
        e
    }

    /// Errors when a tracked energy term of this step is not finite (a ball flung at a finite but
    /// huge speed, or a huge gravity, overflows ½mv² or the body work before its state does),
    /// naming the term and the first ball whose own share overflows.
    pub(crate) fn check_energy_finite(&self) -> Result<(), EngineError> {
        let s = &self.state;
        let e = &s.energy;
        let terms = [
            ("kinetic", e.kinetic),
            ("local damping", e.local_damping),
            ("body work", e.body_work),
            ("boundary work", e.boundary_work),
        ];
        let Some(&(term, _)) = terms.iter().find(|(_, v)| !v.is_finite()) else {
            return Ok(());
        };
        let b = &s.balls;
        let ball = (0..b.len())
            .find(|&i| {
                let k = b.kinetic_energy(i);
                let body = b.mass[i] * s.config.gravity.length() * b.velocity[i].length();
                !(k.is_finite() && body.is_finite())
            })
            .map(|i| b.id[i]);
        Err(EngineError::NonFiniteEnergy {
            term,
            ball,
            step: s.step,
        })
    }
}

impl Simulation {
    /// Mean unbalanced-force ratio Σ|F_c + F_applied + m g| / Σ|F_n| over the free balls (a ball
    /// with any fixity is left out) and the normal forces of all contacts, ball–wall included
    /// (PFC's `model solve ratio` convention) [-]; +∞ without contact forces.
    pub fn unbalanced_ratio(&self) -> f64 {
        let b = &self.state.balls;
        let g = self.state.config.gravity;
        let mut unbalanced = 0.0;
        for i in 0..b.len() {
            if b.fixity[i] == 0 {
                unbalanced += (b.force[i] + b.applied_force[i] + b.mass[i] * g).length();
            }
        }
        let mut contact = 0.0;
        let hertz = self.state.config.contact.stiffness.is_hertz();
        for (c, _, k) in self.contacts() {
            contact += c.normal_force(k, hertz).abs();
        }
        for c in self.wall_contacts() {
            contact += c.fn_.abs();
        }
        if contact > 0.0 {
            unbalanced / contact
        } else {
            f64::INFINITY
        }
    }
}
