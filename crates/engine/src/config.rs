//! Engine configuration and its validation.

use crate::error::{invalid, EngineError};
use crate::law::bond::{BondModel, BondStrength};
use crate::law::damping::Dashpot;
use crate::law::linear::{LinearModel, StiffnessConvention};
use crate::law::rolling::RollingModel;
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// How the timestep is chosen (physics.md §1.4).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub enum Timestep {
    /// A fixed Δt [s]; it must not exceed the critical timestep unless density scaling is on.
    Fixed(f64),
    /// Δt = f_s · min_i √(m_i/K_i), recomputed at every neighbour rebuild; `safety` is f_s [-].
    Auto {
        /// Safety factor f_s (PFC `safety_fac`), 0 < f_s ≤ 1.
        safety: f64,
    },
}

/// What happens to a ball whose centre leaves the model's [`Domain`] (PFC's domain condition).
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum DomainExit {
    /// The run stops with [`EngineError::OutsideDomain`] naming the ball and the step (PFC `stop`).
    #[default]
    Stop,
    /// The ball is removed from the model with its contacts and bonds, and logged
    /// ([`crate::sim::RemovedBall`]); the energy it takes is booked as `removed` (PFC `destroy`).
    Remove,
}

/// The box the balls live in (PFC's model domain): a ball whose centre leaves it stops the run or
/// is removed, as [`Domain::exit`] says. Checked at every neighbour rebuild (a ball that leaves
/// moves, and moving balls bring rebuilds: it is caught within about half a skin of the box), so
/// it costs nothing between rebuilds. When the model is built (or refreshed) every ball must lie
/// inside it, whatever `exit` says.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct Domain {
    /// Lowest corner [m].
    pub min: DVec3,
    /// Highest corner [m].
    pub max: DVec3,
    /// What happens to a ball that leaves the box during the run (default: stop).
    #[serde(default)]
    pub exit: DomainExit,
}

impl Domain {
    /// True when `p` [m] lies inside the box (faces included).
    pub fn contains(&self, p: DVec3) -> bool {
        p.cmpge(self.min).all() && p.cmple(self.max).all()
    }
}

/// Largest number of worker threads a model accepts [-] (each is an operating-system thread).
pub const MAX_THREADS: usize = 1024;

/// Everything the engine needs besides balls and walls.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct EngineConfig {
    /// Timestep rule.
    pub timestep: Timestep,
    /// Gravitational acceleration g [m/s²].
    pub gravity: DVec3,
    /// Local damping coefficient α (PFC `local_damp`), 0 ≤ α < 1 [-].
    pub local_damping: f64,
    /// Optional viscous contact dashpots.
    pub dashpot: Option<Dashpot>,
    /// Linear contact model between balls.
    pub contact: LinearModel,
    /// Parallel bond model (needed before bonds can be installed).
    pub bond: Option<BondModel>,
    /// Rolling resistance of the ball–ball contacts (`None`: none; walls have their own,
    /// [`crate::walls::Wall::rolling_friction`]).
    #[serde(default)]
    pub rolling: Option<RollingModel>,
    /// Detection margin [m]: contacts exist once the gap is below it (≥ the bond gap, physics.md §5.3).
    pub detection_margin: f64,
    /// Neighbour-list skin [m]; `None` takes 0.2 × the smallest radius.
    pub skin: Option<f64>,
    /// Density scaling for quasi-static runs (physics.md §1.4): inertial masses are raised so that the
    /// fixed timestep is stable with safety factor 0.8. Gravity keeps the true mass.
    pub density_scaling: bool,
    /// Accumulate the energy terms every step (off: the same trajectory, bit for bit, without the
    /// bookkeeping).
    pub track_energy: bool,
    /// Largest allowed initial overlap between two balls, as a fraction of the smaller radius [-].
    pub max_overlap_ratio: f64,
    /// Worker threads (1 = serial). Results are bit-identical for any value.
    pub threads: usize,
    /// Seed of the model's random number generator.
    pub seed: u64,
    /// The box the balls must stay in ([`Domain`]); `None`: anywhere.
    pub domain: Option<Domain>,
    /// Periodic boundaries ([`crate::periodic::Periodic`]); `None`: none.
    #[serde(default)]
    pub periodic: Option<crate::periodic::Periodic>,
}

impl Default for EngineConfig {
    fn default() -> Self {
        Self {
            timestep: Timestep::Auto { safety: 0.8 },
            gravity: DVec3::ZERO,
            local_damping: 0.7,
            dashpot: None,
            contact: LinearModel {
                stiffness: StiffnessConvention::Contact { kn: 1e5, ks: 5e4 },
                friction: 0.5,
            },
            bond: None,
            rolling: None,
            detection_margin: 0.0,
            skin: None,
            density_scaling: false,
            track_energy: true,
            max_overlap_ratio: 0.1,
            threads: 1,
            seed: 1,
            domain: None,
            periodic: None,
        }
    }
}

fn check(key: &str, v: f64, ok: bool, allowed: &str) -> Result<(), EngineError> {
    if v.is_finite() && ok {
        Ok(())
    } else {
        Err(invalid(key, v, allowed))
    }
}

impl EngineConfig {
    /// Checks every value; the error names the key, the value and the allowed range.
    pub fn validate(&self) -> Result<(), EngineError> {
        match self.timestep {
            Timestep::Fixed(dt) => check("simulation.timestep", dt, dt > 0.0, "> 0 s or \"auto\"")?,
            Timestep::Auto { safety } => check(
                "simulation.safety_factor",
                safety,
                safety > 0.0 && safety <= 1.0,
                "0 < f_s <= 1",
            )?,
        }
        if self.density_scaling && !matches!(self.timestep, Timestep::Fixed(_)) {
            return Err(invalid(
                "simulation.density_scaling",
                true,
                "density scaling needs a fixed timestep",
            ));
        }
        if !self.gravity.is_finite() {
            return Err(invalid("simulation.gravity", self.gravity, "finite vector"));
        }
        let a = self.local_damping;
        check(
            "simulation.local_damping",
            a,
            (0.0..1.0).contains(&a),
            "0 <= alpha < 1",
        )?;
        if let Some(dp) = &self.dashpot {
            for (k, v) in [
                ("contact.dashpot_normal_ratio", dp.normal_ratio),
                ("contact.dashpot_shear_ratio", dp.shear_ratio),
            ] {
                check(k, v, (0.0..1.0).contains(&v), "0 <= beta < 1")?;
            }
        }
        match self.contact.stiffness {
            StiffnessConvention::Contact { kn, ks }
            | StiffnessConvention::BallSeries { kn, ks } => {
                check("contact.kn", kn, kn >= 0.0, ">= 0 N/m")?;
                check("contact.ks", ks, ks >= 0.0, ">= 0 N/m")?;
            }
            StiffnessConvention::Deformability { emod, kratio } => {
                check("contact.emod", emod, emod >= 0.0, ">= 0 Pa")?;
                check("contact.kratio", kratio, kratio > 0.0, "> 0")?;
            }
            StiffnessConvention::Hertz {
                shear_modulus,
                poisson,
                ..
            } => {
                let g = shear_modulus;
                check(
                    "contact.shear_modulus",
                    g,
                    g > 0.0 && g.is_finite(),
                    "> 0 Pa",
                )?;
                let nu = poisson;
                check(
                    "contact.poisson",
                    nu,
                    (0.0..0.5).contains(&nu),
                    "0 <= nu < 0.5",
                )?;
            }
        }
        let mu = self.contact.friction;
        check("contact.friction", mu, mu >= 0.0, ">= 0")?;
        if let Some(b) = &self.bond {
            b.validate("bond")?;
        }
        if let Some(r) = &self.rolling {
            let mu = r.friction;
            check("contact.rolling_friction", mu, mu >= 0.0, ">= 0")?;
        }
        let m = self.detection_margin;
        check("bond.gap", m, m >= 0.0, ">= 0 m")?;
        if let Some(s) = self.skin {
            check("simulation.skin", s, s > 0.0, "> 0 m")?;
        }
        let o = self.max_overlap_ratio;
        check("simulation.max_overlap_ratio", o, o >= 0.0, ">= 0")?;
        check_threads(self.threads)?;
        if let Some(d) = &self.domain {
            if !(d.min.is_finite() && d.max.is_finite() && d.min.cmplt(d.max).all()) {
                return Err(invalid(
                    "simulation.domain",
                    format!("min {} max {}", d.min, d.max),
                    "finite corners, min < max on every axis",
                ));
            }
        }
        if let Some(p) = &self.periodic {
            p.validate()?;
        }
        Ok(())
    }
}

impl BondModel {
    /// Checks every parameter; the error names the key (`key`.radius_multiplier, ...), the value
    /// and the allowed range.
    pub fn validate(&self, key: &str) -> Result<(), EngineError> {
        check(
            &format!("{key}.radius_multiplier"),
            self.radius_multiplier,
            self.radius_multiplier > 0.0,
            "> 0",
        )?;
        check(&format!("{key}.kn"), self.kn, self.kn >= 0.0, ">= 0 Pa/m")?;
        check(&format!("{key}.ks"), self.ks, self.ks >= 0.0, ">= 0 Pa/m")?;
        check(
            &format!("{key}.moment_factor"),
            self.moment_factor,
            (0.0..=1.0).contains(&self.moment_factor),
            "0 <= beta <= 1",
        )?;
        match self.strength {
            BondStrength::Pfc4 {
                normal_strength,
                shear_strength,
            } => {
                check(
                    &format!("{key}.normal_strength"),
                    normal_strength,
                    normal_strength >= 0.0,
                    ">= 0 Pa",
                )?;
                check(
                    &format!("{key}.shear_strength"),
                    shear_strength,
                    shear_strength >= 0.0,
                    ">= 0 Pa",
                )?;
            }
            BondStrength::Pfc5 {
                tensile_strength,
                cohesion,
                friction_angle_deg,
            } => {
                check(
                    &format!("{key}.tensile_strength"),
                    tensile_strength,
                    tensile_strength >= 0.0,
                    ">= 0 Pa",
                )?;
                check(
                    &format!("{key}.cohesion"),
                    cohesion,
                    cohesion >= 0.0,
                    ">= 0 Pa",
                )?;
                check(
                    &format!("{key}.friction_angle"),
                    friction_angle_deg,
                    (0.0..90.0).contains(&friction_angle_deg),
                    "0 <= phi < 90 deg",
                )?;
            }
        }
        Ok(())
    }
}

/// Checks a worker-thread count against 1 ..= [`MAX_THREADS`].
pub fn check_threads(threads: usize) -> Result<(), EngineError> {
    if (1..=MAX_THREADS).contains(&threads) {
        Ok(())
    } else {
        Err(invalid(
            "simulation.threads",
            threads,
            &format!(">= 1 and <= {MAX_THREADS}"),
        ))
    }
}
