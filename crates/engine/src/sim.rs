//! The model and its calculation cycle (physics.md §1.1).

use crate::balls::Balls;
use crate::blocks::{Blocks, CrossForce, ForcePass};
use crate::config::{EngineConfig, Timestep};
use crate::contacts::{
    BallContact, BallView, BondModels, Coefficients, Column, StepParams, Tally, WallContact,
    ACTIVE, HAS_BOND,
};
use crate::detect::{candidate_pairs, merge_ball_contacts, wall_contacts, Dropped};
use crate::domain::RemovedBall;
use crate::energy::Energy;
use crate::error::{invalid, EngineError};
use crate::law::bond::{Bond, BondModel, BondSlot, Crack};
use crate::law::rolling::RollingSpring;
use crate::motion::MotionParams;
use crate::pass::step_pass;
use crate::sim_rolling::{fit_rolling, release_wall_rolling};
use crate::sim_walls::{accelerate_walls, take_sums, WallsHave};
use crate::team::Team;
use crate::walls::Wall;
use glam::DVec3;
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// The persistent state of a model: everything a checkpoint holds.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct State {
    /// Configuration.
    pub config: EngineConfig,
    /// Balls.
    pub balls: Balls,
    /// Walls: read through `Simulation::walls`, changed through `Simulation::walls_mut`, which
    /// tells the step to look at every wall again (the step visits only the moving ones and
    /// those the balls touch).
    pub(crate) walls: Vec<Wall>,
    /// Ball–ball contacts, sorted by (end1, end2).
    pub contacts: Vec<BallContact>,
    /// Bond loads of each ball–ball contact (same length as `contacts`; the bond's state is in the
    /// contact's flags, its radius follows from the balls: [`BallContact::bond`]).
    pub bonds: Vec<BondSlot>,
    /// Energy dissipated at each ball–ball contact (same length as `contacts`).
    pub tallies: Vec<Tally>,
    /// Constants of each ball–ball contact's laws (same length as `contacts`). After changing them
    /// by hand, call [`Simulation::refresh`]: the step keeps a note of whether all are the same.
    pub coefficients: Vec<Coefficients>,
    /// The rolling spring of each ball–ball contact (same length as `contacts` while the model has
    /// rolling resistance, [`EngineConfig::rolling`]; empty otherwise).
    #[serde(default)]
    pub rolling: Vec<RollingSpring>,
    /// The bonds' own parameters, for the bonds whose contact names one
    /// ([`BallContact::bond_model`]; the others have `config.bond`). Empty while every bond has the
    /// model's; set by [`Simulation::install_bonds_with`] and [`Simulation::set_bond_models`].
    pub bond_models: Vec<BondModel>,
    /// Ball–wall contacts, sorted by (ball, wall).
    pub wall_contacts: Vec<WallContact>,
    /// Broken bonds whose contact was deleted: (end1 index, end2 index, bond).
    pub retired_bonds: Vec<(u32, u32, Bond)>,
    /// Cracks not yet taken by [`Simulation::take_cracks`].
    pub cracks: Vec<Crack>,
    /// Total number of cracks so far.
    pub crack_count: u64,
    /// Balls removed on leaving the domain, not yet taken by [`Simulation::take_removed`].
    pub removed: Vec<RemovedBall>,
    /// Total number of balls removed on leaving the domain so far.
    pub removed_count: u64,
    /// Ball positions at the last neighbour rebuild [m].
    pub reference_positions: Vec<DVec3>,
    /// Wall reference points at the last rebuild [m].
    pub reference_walls: Vec<DVec3>,
    /// Largest ball displacement since the last rebuild [m].
    pub max_displacement: f64,
    /// How far a deforming periodic cell's image lattice moved since the last rebuild [m]: the
    /// changes of its lengths and of a sheared cell's offset, summed (a pair through a face
    /// moves with it).
    pub cell_move: f64,
    /// A deforming cell's contact dyad sum Σ f_B ⊗ d at the start of this step [N·m], for the
    /// trapezoidal booking of its work (energy bookkeeping on); not saved: each step takes it
    /// anew ([`crate::cell`]).
    #[serde(skip)]
    pub cell_dyads: Option<glam::DMat3>,
    /// Steps done.
    pub step: u64,
    /// Simulated time [s].
    pub time: f64,
    /// Current timestep Δt [s].
    pub dt: f64,
    /// Neighbour skin [m].
    pub skin: f64,
    /// Energy accumulators.
    pub energy: Energy,
    /// Dissipated energy of deleted contacts (slip, dashpot) [J].
    pub retired_energy: (f64, f64),
    /// Energy dissipated by rolling slip at deleted contacts [J].
    #[serde(default)]
    pub retired_rolling: f64,
    /// Number of neighbour rebuilds so far.
    pub rebuilds: u64,
    /// The model's random number generator (used by the lab for generation).
    pub rng: Pcg64,
    /// Rigid clumps of balls ([`crate::clump`]); their members' indices are into `balls`.
    #[serde(default)]
    pub clumps: Vec<crate::clump::Clump>,
    /// Data an application keeps with the model, saved in checkpoints and never read by the engine
    /// (`soildem run`: the stage a staged scene is in) [-].
    pub application_data: Vec<u8>,
}

/// A DEM model: state plus the derived data (block partition, thread team) the cycle needs.
pub struct Simulation {
    /// The persistent state.
    pub state: State,
    blocks: Blocks,
    /// Forces of the cross contacts of the current step (derived: written by the engaged cross
    /// contacts every step, zeroed when one is found apart and at every rebuild).
    cross: Vec<CrossForce>,
    /// Measured time of each block's part of the pass [s], smoothed over the steps (derived; only
    /// decides which thread takes which block, never a result).
    block_costs: Vec<f64>,
    /// The constants every ball–ball contact shares, if all share one set (derived; recomputed
    /// whenever the contacts or their constants change).
    pub(crate) shared: Option<Coefficients>,
    /// Whether the step may read one shared set of constants (see
    /// [`Simulation::set_shared_coefficients`]).
    pub(crate) shared_allowed: bool,
    /// The masses the dashpots act on [kg] where some are not the balls' own (clump members:
    /// their clump's; derived with the dashpot coefficients, [`Simulation::update_dashpots`]).
    pub(crate) dashpot_masses: Option<Vec<f64>>,
    /// Whether the step sums every wall's moment (see [`Simulation::set_wall_moments`]).
    wall_moments: bool,
    /// Some wall had rolling friction on the last step (derived; true on a new model, so that
    /// the first step looks): the walls without it then drop their contacts' rolling springs.
    wall_rolling_seen: bool,
    /// Which walls move, and the walls' sums of the last step (derived: a model of many walls
    /// at rest, a mesh's facets, reads only the moving ones and those the balls touch).
    walls_seen: crate::sim_walls::WallsSeen,
    pub(crate) team: Arc<Team>,
}

/// The team of threads for the step's pass and the detection, `threads` members (0: one per
/// core).
fn threads_for(threads: usize) -> Result<Arc<Team>, EngineError> {
    let fail = |e: &dyn std::fmt::Display| invalid("simulation.threads", threads, &e.to_string());
    let members = match threads {
        0 => std::thread::available_parallelism().map_or(1, |n| n.get()),
        t => t,
    };
    Ok(Arc::new(Team::new(members).map_err(|e| fail(&e))?))
}

impl Simulation {
    /// Builds a model, checks every input and detects the initial contacts.
    pub fn new(config: EngineConfig, balls: Balls, walls: Vec<Wall>) -> Result<Self, EngineError> {
        Self::with_clumps(config, balls, walls, &[])
    }

    /// [`Simulation::new`] with rigid clumps of balls ([`crate::clump`]), made before the
    /// contacts are detected: members may overlap (the overlap limit applies between balls of
    /// different clumps), and a fixed timestep is checked against the clumps as they are set
    /// moving and held. Refused as [`Simulation::add_clump`] refuses.
    pub fn with_clumps(
        config: EngineConfig,
        balls: Balls,
        walls: Vec<Wall>,
        clumps: &[crate::clump::ClumpSpec],
    ) -> Result<Self, EngineError> {
        config.validate()?;
        crate::validate::validate_balls(&balls, &config.contact.stiffness)?;
        let margin = ("bond.gap", config.detection_margin);
        crate::validate::check_reach(&balls.radius, margin, config.skin)?;
        let mut walls = walls;
        for w in &mut walls {
            crate::validate::validate_wall(w)?;
        }
        crate::validate::validate_groups(&walls)?;
        let rmin = balls.radius.iter().cloned().fold(f64::INFINITY, f64::min);
        let skin = config
            .skin
            .unwrap_or(if rmin.is_finite() { 0.2 * rmin } else { 1e-3 });
        let mut balls = balls;
        balls.rehome_large();
        let state = State {
            rng: <Pcg64 as rand_pcg::rand_core::SeedableRng>::seed_from_u64(config.seed),
            config,
            reference_positions: crate::huge::copy(&balls.position),
            reference_walls: walls.iter().map(|w| w.shape.origin()).collect(),
            balls,
            walls,
            contacts: Vec::new(),
            bonds: Vec::new(),
            tallies: Vec::new(),
            coefficients: Vec::new(),
            rolling: Vec::new(),
            bond_models: Vec::new(),
            wall_contacts: Vec::new(),
            retired_bonds: Vec::new(),
            cracks: Vec::new(),
            crack_count: 0,
            removed: Vec::new(),
            removed_count: 0,
            max_displacement: 0.0,
            cell_move: 0.0,
            cell_dyads: None,
            step: 0,
            time: 0.0,
            dt: 0.0,
            skin,
            energy: Energy::default(),
            retired_energy: (0.0, 0.0),
            retired_rolling: 0.0,
            rebuilds: 0,
            clumps: Vec::new(),
            application_data: Vec::new(),
        };
        let mut sim = Self::from_state(state)?;
        for spec in clumps {
            let c = sim.new_clump(spec)?;
            sim.state.clumps.push(c);
        }
        sim.check_periodic()?;
        sim.wrap_periodic();
        sim.check_domain()?;
        sim.rebuild();
        crate::validate::check_overlaps(&sim.state)?;
        sim.choose_timestep(true)?;
        sim.state.energy.kinetic = sim.kinetic_energy();
        sim.state.energy.initial = sim.overlap_energy() + sim.state.energy.kinetic;
        Ok(sim)
    }

    /// Wraps a state (e.g. from a checkpoint), building the derived data.
    pub fn from_state(state: State) -> Result<Self, EngineError> {
        crate::state_check::check_state(&state, false)
            .map_err(|r| invalid("state", r, "a consistent model state"))?;
        state.config.validate()?;
        crate::validate::validate_balls(&state.balls, &state.config.contact.stiffness)?;
        for w in &state.walls {
            crate::validate::validate_wall(&mut w.clone())?;
        }
        crate::validate::validate_groups(&state.walls)?;
        let team = threads_for(state.config.threads)?;
        let blocks = Blocks::build(state.balls.len(), &state.contacts, &state.wall_contacts);
        let cross = vec![CrossForce::default(); blocks.cross_len()];
        let mut sim = Self {
            state,
            blocks,
            cross,
            block_costs: Vec::new(),
            shared: None,
            shared_allowed: true,
            dashpot_masses: None,
            wall_moments: false,
            wall_rolling_seen: true,
            walls_seen: Default::default(),
            team,
        };
        sim.update_dashpots();
        Ok(sim)
    }

    /// Changes the number of worker threads (results do not depend on it).
    pub fn set_threads(&mut self, threads: usize) -> Result<(), EngineError> {
        crate::config::check_threads(threads)?;
        self.team = threads_for(threads)?;
        self.state.config.threads = threads;
        Ok(())
    }

    /// Balls.
    pub fn balls(&self) -> &Balls {
        &self.state.balls
    }
    /// Balls, mutable (change velocities, fixity, radii between steps; call [`Self::refresh`] after
    /// moving or resizing balls).
    pub fn balls_mut(&mut self) -> &mut Balls {
        &mut self.state.balls
    }
    /// Walls.
    pub fn walls(&self) -> &[Wall] {
        &self.state.walls
    }
    /// Walls, mutable (velocities, servos, geometry). Change the walls through this (not
    /// `state.walls`): the next step then looks at every wall again.
    pub fn walls_mut(&mut self) -> &mut [Wall] {
        self.walls_seen.forget();
        &mut self.state.walls
    }
    /// Ball–ball contacts with their bonds ([`Bond::NONE`] where none was installed) and their
    /// constants.
    pub fn contacts(&self) -> impl Iterator<Item = (&BallContact, Bond, &Coefficients)> {
        let s = &self.state;
        let (models, radius) = (s.bond_params(), &s.balls.radius);
        s.contacts
            .iter()
            .zip(&s.bonds)
            .zip(&s.coefficients)
            .map(move |((c, b), k)| (c, c.bond(b, &models, radius), k))
    }
    /// Ball–wall contacts.
    pub fn wall_contacts(&self) -> &[WallContact] {
        &self.state.wall_contacts
    }
    /// Current timestep Δt [s].
    pub fn dt(&self) -> f64 {
        self.state.dt
    }
    /// Steps done.
    pub fn step_count(&self) -> u64 {
        self.state.step
    }
    /// Simulated time [s].
    pub fn time(&self) -> f64 {
        self.state.time
    }
    /// Total number of broken bonds (cracks) so far.
    pub fn crack_count(&self) -> u64 {
        self.state.crack_count
    }
    /// Takes the cracks recorded since the last call.
    pub fn take_cracks(&mut self) -> Vec<Crack> {
        std::mem::take(&mut self.state.cracks)
    }

    /// All bonds ever installed, intact or broken: (end1 index, end2 index, bond).
    pub fn bonds(&self) -> Vec<(u32, u32, Bond)> {
        let s = &self.state;
        let (models, radius) = (s.bond_params(), &s.balls.radius);
        let mut v: Vec<(u32, u32, Bond)> = s
            .contacts
            .iter()
            .zip(&s.bonds)
            .filter(|(c, _)| c.flags & HAS_BOND != 0)
            .map(|(c, b)| (c.a, c.b, c.bond(b, &models, radius)))
            .chain(self.state.retired_bonds.iter().copied())
            .collect();
        v.sort_by_key(|(a, b, _)| (*a, *b));
        v
    }

    /// Number of intact bonds.
    pub fn intact_bond_count(&self) -> usize {
        self.state.contacts.iter().filter(|c| c.is_bonded()).count()
    }

    /// Active contacts (overlapping, or carrying an intact bond) of each ball, walls included.
    pub fn contact_counts(&self) -> Vec<u32> {
        let mut n = vec![0u32; self.state.balls.len()];
        for c in &self.state.contacts {
            if c.flags & ACTIVE != 0 || c.is_bonded() {
                n[c.a as usize] += 1;
                n[c.b as usize] += 1;
            }
        }
        for c in &self.state.wall_contacts {
            if c.is_active() {
                n[c.ball as usize] += 1;
            }
        }
        n
    }

    /// Index of the ball with identifier `id`.
    pub fn ball_index(&self, id: u64) -> Option<usize> {
        self.state.balls.id.iter().position(|&x| x == id)
    }

    /// Recomputes the contacts and the timestep after balls were moved, added or resized by hand
    /// (a clump keeps the mass properties it was made with, and moves its members back onto
    /// itself at the next step).
    pub fn refresh(&mut self) -> Result<(), EngineError> {
        self.validate_balls()?;
        crate::clump::check_clumps(&self.state.clumps, &self.state.balls).map_err(|r| {
            let allowed = "every member a ball of the model, in one clump, marked CLUMP_MEMBER";
            invalid("clumps", r, allowed)
        })?;
        if self.state.reference_positions.len() != self.state.balls.len() {
            // Ball count changed: contacts refer to old indices, so start afresh (bonds are lost).
            self.state.contacts.clear();
            self.state.bonds.clear();
            self.state.tallies.clear();
            self.state.coefficients.clear();
            self.state.rolling.clear();
            self.state.bond_models.clear();
            self.state.wall_contacts.clear();
            self.state.retired_bonds.clear();
        }
        self.check_periodic()?;
        self.wrap_periodic();
        self.check_domain()?;
        self.rebuild();
        self.choose_timestep(false)
    }

    /// Advances `n` steps.
    pub fn run(&mut self, n: u64) -> Result<(), EngineError> {
        for _ in 0..n {
            self.cycle()?;
        }
        Ok(())
    }

    /// One calculation cycle (physics.md §1.1).
    pub fn step(&mut self) -> Result<(), EngineError> {
        self.run(1)
    }

    fn cycle(&mut self) -> Result<(), EngineError> {
        {
            crate::cell::deform(&mut self.state)?;
            let (any, wall_move) = self.move_walls()?;
            if self.needs_rebuild(wall_move) {
                self.check_periodic()?;
                self.wrap_periodic();
                self.apply_domain()?;
                self.rebuild();
                if matches!(self.state.config.timestep, Timestep::Auto { .. })
                    || self.state.config.density_scaling
                {
                    self.choose_timestep(false)?;
                }
            }
            self.forces_and_motion(any)?;
            self.book_cell_work();
            self.state.step += 1;
            self.state.time += self.state.dt;
            Ok(())
        }
    }

    /// (1) Walls: servo velocities from last step's forces, then translation and turn
    /// ([`crate::sim_walls::move_walls`]).
    fn move_walls(&mut self) -> Result<(WallsHave, f64), EngineError> {
        crate::sim_walls::move_walls(&mut self.state, &mut self.walls_seen)
    }

    /// Whether the balls' largest displacement since the last rebuild, with the walls'
    /// `wall_move` [m] and a deforming cell's [`State::cell_move`], may have used up the skin.
    fn needs_rebuild(&self, wall_move: f64) -> bool {
        let d = self.state.max_displacement;
        d + d.max(wall_move) + self.state.cell_move > self.state.skin
    }

    /// (2) Detection: candidate pairs within the margin plus the skin, merged with the old arena.
    pub(crate) fn rebuild(&mut self) {
        let s = &mut self.state;
        let extra = s.config.detection_margin + s.skin;
        let team = Some(&*self.team);
        let image = crate::periodic::image_of(&s.config);
        let mut pairs = match &image {
            Some(im) => {
                crate::periodic::wrap_balls(s, im);
                crate::periodic::candidate_pairs(
                    &s.balls.position,
                    &s.balls.radius,
                    extra,
                    im,
                    team,
                )
            }
            None => candidate_pairs(&s.balls.position, &s.balls.radius, extra, team),
        };
        if !s.clumps.is_empty() {
            // A clump's members make no contacts among themselves.
            let of = crate::clump::clump_of(&s.clumps, s.balls.len());
            let apart = |a: u32, b: u32| {
                let (ca, cb) = (of[a as usize], of[b as usize]);
                ca == crate::clump::NO_CLUMP || ca != cb
            };
            pairs.retain(|&(a, b)| apart(a, b));
        }
        let mut retired = Dropped::default();
        fit_rolling(s);
        let (contacts, bonds, tallies, coefficients, rolling) = merge_ball_contacts(
            (
                &s.contacts,
                &s.bonds,
                &s.tallies,
                &s.coefficients,
                &s.rolling,
            ),
            &pairs,
            &s.balls,
            image.as_ref(),
            &s.config.contact.stiffness,
            s.config.contact.friction,
            &BondModels {
                model: s.config.bond.as_ref(),
                own: &s.bond_models,
            },
            &mut s.retired_bonds,
            &mut retired,
        );
        s.contacts = contacts;
        s.bonds = bonds;
        s.tallies = tallies;
        s.coefficients = coefficients;
        s.rolling = rolling;
        s.wall_contacts = wall_contacts(
            &s.wall_contacts,
            &s.balls,
            &s.walls,
            &s.config.contact,
            extra,
            &mut retired,
            team,
        );
        s.retired_energy.0 += retired.slip;
        s.retired_energy.1 += retired.dashpot;
        s.retired_rolling += retired.rolling;
        s.reference_positions.clone_from(&s.balls.position);
        s.reference_walls = s.walls.iter().map(|w| w.shape.origin()).collect();
        crate::walls::set_reach(&mut s.walls, &s.balls, extra + s.skin);
        self.walls_seen.rebuilt();
        s.max_displacement = 0.0;
        s.cell_move = 0.0;
        s.rebuilds += 1;
        self.blocks = Blocks::build(s.balls.len(), &s.contacts, &s.wall_contacts);
        self.cross.clear();
        self.cross
            .resize(self.blocks.cross_len(), CrossForce::default());
        self.update_dashpots();
    }

    /// Makes the step sum every wall's moment about its pivot, [`Wall::moment`] (`true`), or only
    /// those of turning walls, whose work needs them (`false`, the default: the sums cost 0.5–1 %
    /// of a step at N = 2,000 in a box of six walls, BENCHMARKS.md). A cylinder's radial force is
    /// summed whenever the model has a cylinder. Results are bit-identical either way.
    pub fn set_wall_moments(&mut self, on: bool) {
        self.wall_moments = on;
    }

    /// (3) Force–displacement law on every contact (bonds that break become cracks), then (4)+(5)
    /// the force sums, damping and the law of motion, in one pass; see [`crate::pass`].
    fn forces_and_motion(&mut self, any: WallsHave) -> Result<(), EngineError> {
        let s = &mut self.state;
        fit_rolling(s);
        let wall_rolling = any.rolling;
        if self.wall_rolling_seen {
            release_wall_rolling(s);
        }
        self.wall_rolling_seen = wall_rolling;
        // The ball–wall dashpots' masses (a clump member's is its clump's), as the ball–ball
        // coefficients were set from them.
        let masses = self
            .dashpot_masses
            .as_deref()
            .filter(|m| m.len() == s.balls.len());
        let cell = crate::cell::cell_rate(s);
        let b = &mut s.balls;
        let view = BallView {
            x: Column::new(&mut b.position),
            v: Column::new(&mut b.velocity),
            w: Column::new(&mut b.angular_velocity),
            r: &b.radius,
            m: masses.unwrap_or(&b.inertial_mass),
            id: &b.id,
            rolling_friction: (s.config.rolling.is_some()
                && b.rolling_friction.iter().any(|mu| !mu.is_nan()))
            .then_some(&b.rolling_friction),
        };
        let turning_walls = any.turning;
        let params = StepParams {
            dt: s.dt,
            step: s.step,
            time: s.time,
            bonds: BondModels {
                model: s.config.bond.as_ref(),
                own: &s.bond_models,
            },
            dashpot: s.config.dashpot.as_ref(),
            track_energy: s.config.track_energy,
            shared: self.shared,
            turning_walls,
            wall_moments: self.wall_moments || turning_walls || any.spinning,
            radial_sums: any.curved,
            moving_tubes: any.moving_tubes,
            massive_walls: any.mass,
            triangles: any.triangles,
            rolling: s.config.rolling,
            wall_rolling,
            hertz: s.config.contact.stiffness.is_hertz(),
            hertz_displacement: s.config.contact.stiffness.keeps_shear_displacement(),
            prefetch: crate::blocks::large_model(std::mem::size_of_val(s.contacts.as_slice())),
            periodic: crate::periodic::image_of(&s.config),
            cell,
        };
        let motion = MotionParams {
            cfg: &s.config,
            dt: s.dt,
            reference: &s.reference_positions,
            mass: &b.mass,
            inertial_mass: &b.inertial_mass,
            inertial_inertia: &b.inertial_inertia,
            fixity: &b.fixity,
            applied: &b.applied_force,
            prefetch: params.prefetch,
        };
        let out = ForcePass {
            contacts: &mut s.contacts,
            bonds: &mut s.bonds,
            tallies: &mut s.tallies,
            coefficients: &s.coefficients,
            rolling: &mut s.rolling,
            wall_contacts: &mut s.wall_contacts,
            cross: &mut self.cross,
            force: &mut b.force,
            moment: &mut b.moment,
        };
        let (cracks, report) = step_pass(
            &self.team,
            out,
            &self.blocks,
            &s.walls,
            &view,
            &params,
            &motion,
            &mut self.block_costs,
            &mut self.walls_seen.sums,
        );
        if let Some(c) = cracks
            .iter()
            .find(|c| !(c.sigma.is_finite() && c.tau.is_finite()))
        {
            return Err(EngineError::NonFiniteBond {
                id1: c.id1,
                id2: c.id2,
                sigma: c.sigma,
                tau: c.tau,
                step: s.step,
            });
        }
        s.crack_count += cracks.len() as u64;
        s.energy.bond_break += cracks.iter().map(|c| c.energy).sum::<f64>();
        s.cracks.extend(cracks);
        if let Some(i) = report.bad_ball {
            return Err(EngineError::NonFinite {
                quantity: "velocity or position",
                id: s.balls.id[i],
                step: s.step,
            });
        }
        let report = if s.clumps.is_empty() {
            report
        } else {
            self.move_clumps(report)?
        };
        let s = &mut self.state;
        s.max_displacement = report.max_displacement;
        let energy = s.config.track_energy;
        if energy {
            s.energy.kinetic = report.kinetic;
            s.energy.local_damping += report.damping;
            s.energy.body_work += report.body_work;
            s.energy.boundary_work += report.boundary_work;
        }
        take_sums(s, &mut self.walls_seen, energy);
        if energy {
            self.check_energy_finite()?;
        }
        // (5) for the walls with mass, after their energy terms (taken at this step's velocity).
        if any.mass {
            accelerate_walls(&mut self.state, &self.walls_seen)?;
        }
        Ok(())
    }

    /// Approximate memory held by the model [bytes]: state vectors, contacts, bonds and the derived
    /// per-step buffers.
    pub fn memory_bytes(&self) -> usize {
        use std::mem::size_of;
        let s = &self.state;
        let b = &s.balls;
        let v3 = size_of::<DVec3>();
        let balls = b.id.capacity() * 8
            + (b.position.capacity() + b.velocity.capacity() + b.angular_velocity.capacity()) * v3
            + (b.force.capacity() + b.moment.capacity() + b.applied_force.capacity()) * v3
            + (b.radius.capacity() + b.mass.capacity() + b.inertia.capacity()) * 8
            + (b.inertial_mass.capacity() + b.inertial_inertia.capacity()) * 8
            + (b.friction.capacity() + b.kn.capacity() + b.ks.capacity()) * 8
            + (b.emod.capacity() + b.rolling_friction.capacity()) * 8
            + b.fixity.capacity()
            + s.reference_positions.capacity() * v3;
        let contacts = s.contacts.capacity() * size_of::<BallContact>()
            + s.bonds.capacity() * size_of::<BondSlot>()
            + s.tallies.capacity() * size_of::<Tally>()
            + s.coefficients.capacity() * size_of::<Coefficients>()
            + s.rolling.capacity() * size_of::<RollingSpring>()
            + s.wall_contacts.capacity() * size_of::<WallContact>()
            + self.cross.capacity() * size_of::<CrossForce>();
        let derived = self.blocks.memory_bytes();
        balls + contacts + derived
    }

    /// Critical timestep and the ball that limits it (see [`crate::timestep`]).
    pub fn critical_timestep(&self) -> (f64, Option<usize>) {
        crate::timestep::critical(&self.state)
    }

    /// Critical timestep of the walls with mass and the wall that limits it (see
    /// [`crate::timestep::wall_critical`]); infinite without them.
    pub fn wall_critical_timestep(&self) -> (f64, Option<usize>) {
        crate::timestep::wall_critical(&self.state)
    }

    pub(crate) fn choose_timestep(&mut self, first: bool) -> Result<(), EngineError> {
        let (crit, ball) = self.critical_timestep();
        let (wall_crit, wall) = self.wall_critical_timestep();
        if crit.is_nan() || crit < f64::MIN_POSITIVE {
            return Err(EngineError::VanishingTimestep {
                critical: crit,
                ball: ball.map(|i| self.state.balls.id[i]).unwrap_or(0),
            });
        }
        let cfg = self.state.config.clone();
        match cfg.timestep {
            Timestep::Auto { safety } => {
                self.state.dt = if crit.is_finite() || wall_crit.is_finite() {
                    safety * crit.min(wall_crit)
                } else {
                    1e-4
                };
            }
            Timestep::Fixed(dt) => {
                self.state.dt = dt;
                if cfg.density_scaling {
                    crate::timestep::scale_density(&mut self.state, dt / 0.8);
                    self.update_dashpots();
                } else if first && dt > crit {
                    return Err(EngineError::TimestepTooLarge {
                        dt,
                        critical: crit,
                        ball: ball.map(|i| self.state.balls.id[i]).unwrap_or(0),
                    });
                }
                if first && dt > wall_crit {
                    return Err(EngineError::WallTimestepTooLarge {
                        dt,
                        critical: wall_crit,
                        wall: wall.map(|j| self.state.walls[j].id).unwrap_or(0),
                    });
                }
            }
        }
        Ok(())
    }
}
