//! Scene files: the TOML schema of `soildem run` and its validation.
//!
//! Every table uses `deny_unknown_fields`, so a misspelt key is an error that names the key and its
//! line. After parsing, [`Scene::validate`] checks the values that the TOML types cannot express
//! (signs, ranges, keys that belong together) and fills in the defaults that depend on other keys.
//! The checks live in [`crate::validate`], the conversion to engine types in [`crate::convert`].
//! The reference is `docs/scene-files.md`.

use crate::clumps::ClumpEntry;
use crate::generate::GenerateEntry;
use crate::groups::GroupEntry;
use crate::measurements::MeasureEntry;
use crate::stages::StageEntry;
use anyhow::{Context, Result};
use serde::{Deserialize, Deserializer, Serialize};
use std::path::Path;

pub use crate::scene_walls::{Freedom, ServoEntry, WallEntry, WallKind};

/// A whole scene file.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// `[simulation]`: timestep, length of the run, gravity, damping, threads.
    pub simulation: SimulationSection,
    /// `[contact]`: the linear contact model between balls.
    pub contact: ContactSection,
    /// `[bond]`: parallel bonds installed at the start (optional).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bond: Option<BondSection>,
    /// `[[ball]]` entries.
    #[serde(default, rename = "ball", skip_serializing_if = "Vec::is_empty")]
    pub balls: Vec<BallEntry>,
    /// `[[generate]]` entries: balls placed at random in a region (see [`crate::generate`]).
    #[serde(default, rename = "generate", skip_serializing_if = "Vec::is_empty")]
    pub generate: Vec<GenerateEntry>,
    /// `[[clump]]` entries: rigid bodies of balls (see [`crate::clumps`]).
    #[serde(default, rename = "clump", skip_serializing_if = "Vec::is_empty")]
    pub clumps: Vec<ClumpEntry>,
    /// `[[wall]]` entries.
    #[serde(default, rename = "wall", skip_serializing_if = "Vec::is_empty")]
    pub walls: Vec<WallEntry>,
    /// `[[group]]` entries: named sets of balls and what they set (see [`crate::groups`]).
    #[serde(default, rename = "group", skip_serializing_if = "Vec::is_empty")]
    pub groups: Vec<GroupEntry>,
    /// `[[measure]]` entries: measurement spheres (see [`crate::measurements`]).
    #[serde(default, rename = "measure", skip_serializing_if = "Vec::is_empty")]
    pub measures: Vec<MeasureEntry>,
    /// `[[stage]]` entries: the run in stages (see [`crate::stages`]).
    #[serde(default, rename = "stage", skip_serializing_if = "Vec::is_empty")]
    pub stages: Vec<StageEntry>,
    /// `[packing]`: balls loaded from a CSV file (optional).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub packing: Option<PackingSection>,
    /// `[output]`: what is written and how often.
    #[serde(default)]
    pub output: OutputSection,
}

/// `simulation.timestep`: a fixed Δt [s] or `"auto"`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum TimestepSpec {
    /// Δt = safety_factor × the critical timestep, recomputed at every neighbour rebuild.
    #[default]
    Auto,
    /// A fixed Δt [s].
    Fixed(f64),
}

impl Serialize for TimestepSpec {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        match self {
            TimestepSpec::Auto => s.serialize_str("auto"),
            TimestepSpec::Fixed(v) => s.serialize_f64(*v),
        }
    }
}

impl<'de> Deserialize<'de> for TimestepSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V;
        impl serde::de::Visitor<'_> for V {
            type Value = TimestepSpec;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a timestep in seconds or the string \"auto\"")
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> std::result::Result<Self::Value, E> {
                Ok(TimestepSpec::Fixed(v))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> std::result::Result<Self::Value, E> {
                Ok(TimestepSpec::Fixed(v as f64))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> std::result::Result<Self::Value, E> {
                Ok(TimestepSpec::Fixed(v as f64))
            }
            fn visit_str<E: serde::de::Error>(
                self,
                v: &str,
            ) -> std::result::Result<Self::Value, E> {
                if v == "auto" {
                    Ok(TimestepSpec::Auto)
                } else {
                    Err(E::invalid_value(serde::de::Unexpected::Str(v), &self))
                }
            }
        }
        d.deserialize_any(V)
    }
}

/// `[simulation]`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationSection {
    /// Timestep Δt [s] or `"auto"` (default `"auto"`).
    #[serde(default)]
    pub timestep: TimestepSpec,
    /// Safety factor f_s of the automatic timestep, 0 < f_s ≤ 1 [-] (default 0.8; only with `"auto"`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub safety_factor: Option<f64>,
    /// Simulated duration [s]; exactly one of `duration` and `steps`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration: Option<f64>,
    /// Number of steps [-]; exactly one of `duration` and `steps`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steps: Option<u64>,
    /// Gravitational acceleration g [m/s²] (default [0, 0, 0]).
    #[serde(deserialize_with = "three", default)]
    pub gravity: [f64; 3],
    /// Local damping coefficient α, 0 ≤ α < 1 [-] (default 0.7).
    #[serde(default = "default_local_damping")]
    pub local_damping: f64,
    /// Worker threads ≥ 1 (default 1; `--threads` overrides). Results do not depend on it.
    #[serde(default = "default_threads")]
    pub threads: usize,
    /// Density scaling for quasi-static runs (needs a fixed timestep) (default false).
    #[serde(default)]
    pub density_scaling: bool,
    /// Neighbour-list skin [m] (default 0.2 × the smallest radius).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub skin: Option<f64>,
    /// Largest initial overlap of two balls as a fraction of the smaller radius [-] (default 0.1).
    #[serde(default = "default_overlap")]
    pub max_overlap_ratio: f64,
    /// Seed of the model's random number generator (default 1).
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// The box the balls must stay in (default none): a ball whose centre leaves it stops the run
    /// with an error naming the ball and the step.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub domain: Option<DomainEntry>,
    /// Periodic boundaries (default none): `{ x = [min, max], y = ..., z = ... }`, the cell's
    /// span on each periodic axis [m] (soildem_engine::periodic).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub periodic: Option<soildem_engine::Periodic>,
}

/// `[simulation] domain = { min = [...], max = [...] }`.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DomainEntry {
    /// Lowest corner [m].
    #[serde(deserialize_with = "three")]
    pub min: [f64; 3],
    /// Highest corner [m].
    #[serde(deserialize_with = "three")]
    pub max: [f64; 3],
    /// What happens to a ball that leaves it: `"stop"` (the run stops with an error naming the
    /// ball and the step) or `"remove"` (the ball is removed and logged in `removed.csv`).
    #[serde(default)]
    pub exit: soildem_engine::DomainExit,
}

fn default_local_damping() -> f64 {
    0.7
}
fn default_threads() -> usize {
    1
}
fn default_overlap() -> f64 {
    0.1
}
fn default_seed() -> u64 {
    1
}

/// `contact.convention`: how the linear stiffnesses are given.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ConventionName {
    /// Contact-level `kn`, `ks` [N/m] on every ball–ball contact.
    Contact,
    /// PFC4 ball-level `kn`, `ks` [N/m] combined in series (equal balls: k/2).
    BallSeries,
    /// PFC5 deformability: `emod` [Pa] and `kratio` [-].
    Deformability,
    /// The Hertz–Mindlin law (PFC5 `hertz`): `shear_modulus` G [Pa] and `poisson` ν [-];
    /// F_n = h_n U^{3/2}, k_s = h_s √U (docs/engine.md). Walls take no `kn`, `ks`: a wall is a
    /// flat of the balls' material.
    Hertz,
}

/// `contact.dashpot_mode` (PFC5 `dp_mode`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum DashpotModeName {
    /// Full normal and shear dashpots (dp_mode 0).
    #[default]
    Full,
    /// The normal dashpot cannot pull (dp_mode 1).
    NoTension,
    /// No shear dashpot while the contact slides (dp_mode 2).
    NoShearWhileSliding,
    /// Both restrictions (dp_mode 3).
    Both,
}

impl ContactSection {
    /// The stiffness convention of a validated scene ([`Scene::validate`] refuses a scene without
    /// one).
    pub fn convention(&self) -> ConventionName {
        self.convention
            .expect("contact.convention is checked by Scene::validate")
    }
}

/// `[contact]`: the linear model with Coulomb friction and optional viscous dashpots.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactSection {
    /// Stiffness convention, required: the three read the same keys in different units and
    /// give different stiffnesses for the same numbers (physics.md §2.2), so none is assumed.
    /// `None` only before validation.
    #[serde(default)]
    pub convention: Option<ConventionName>,
    /// Normal stiffness k_n [N/m] (`contact`, `ball_series`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kn: Option<f64>,
    /// Shear stiffness k_s [N/m] (`contact`, `ball_series`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ks: Option<f64>,
    /// Effective modulus E* [Pa] (`deformability`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub emod: Option<f64>,
    /// Stiffness ratio κ* = k_n/k_s [-] (`deformability`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kratio: Option<f64>,
    /// Shear modulus G > 0 [Pa] (`hertz`; PFC5 `hz_shear`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shear_modulus: Option<f64>,
    /// Poisson's ratio ν, 0 ≤ ν < 0.5 [-] (`hertz`; PFC5 `hz_poiss`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub poisson: Option<f64>,
    /// What the Hertz shear springs keep (`hertz`; default `"force"`, PFC5's and Yade's;
    /// `"displacement"`: EDEM's and LIGGGHTS's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shear_history: Option<soildem_engine::ShearHistory>,
    /// Ball–ball friction coefficient μ ≥ 0 [-] (default 0).
    #[serde(default)]
    pub friction: f64,
    /// Ball–ball rolling friction coefficient μ_r ≥ 0 [-] (PFC5 `rrlinear`'s `rr_fric`; default:
    /// no rolling resistance): a rolling spring k_r = k_s R̄² at each touching contact, its
    /// moment capped at μ_r R̄ F_n, R̄ = R_A R_B/(R_A + R_B).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rolling_friction: Option<f64>,
    /// Normal dashpot critical damping ratio β_n, 0 ≤ β_n < 1 [-] (default 0 = none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dashpot_normal_ratio: Option<f64>,
    /// Shear dashpot critical damping ratio β_s, 0 ≤ β_s < 1 [-] (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dashpot_shear_ratio: Option<f64>,
    /// Coefficient of restitution e, 0 < e ≤ 1 [-]: sets β_n = −ln e/√(π² + ln²e) (and β_s, unless
    /// given); under `hertz` the β_n of Tsuji's dashpot that gives e.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub restitution: Option<f64>,
    /// Dashpot mode (default `"full"`).
    #[serde(default)]
    pub dashpot_mode: DashpotModeName,
}

/// `bond.strength`: the bond's failure criterion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum StrengthName {
    /// PFC4 `pb`: `normal_strength`, `shear_strength` [Pa].
    #[default]
    Pfc4,
    /// PFC5 `linearpbond`: `tensile_strength`, `cohesion` [Pa], `friction_angle` [deg].
    Pfc5,
}

/// `[bond]`: parallel bond parameters and the installation gap.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BondSection {
    /// Installation gap [m] ≥ 0: ball pairs whose gap is at most this are bonded at the start.
    pub gap: f64,
    /// Radius multiplier λ̄ > 0 [-] (default 1).
    #[serde(default = "one")]
    pub radius_multiplier: f64,
    /// Normal stiffness per unit area k̄_n ≥ 0 [Pa/m].
    pub kn: f64,
    /// Shear stiffness per unit area k̄_s ≥ 0 [Pa/m].
    pub ks: f64,
    /// Moment-contribution factor β̄, 0 ≤ β̄ ≤ 1 [-] (default 1).
    #[serde(default = "one")]
    pub moment_factor: f64,
    /// Strength model (default `"pfc4"`).
    #[serde(default)]
    pub strength: StrengthName,
    /// σ̄_c [Pa] (`pfc4`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub normal_strength: Option<f64>,
    /// τ̄_c [Pa] (`pfc4`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shear_strength: Option<f64>,
    /// Tensile strength σ̄_c [Pa] (`pfc5`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tensile_strength: Option<f64>,
    /// Cohesion c̄ [Pa] (`pfc5`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cohesion: Option<f64>,
    /// Friction angle φ̄, 0 ≤ φ̄ < 90 [deg] (`pfc5`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction_angle: Option<f64>,
    /// Standard deviation ≥ 0 of σ̄_c from bond to bond [Pa] (`pfc4`; default 0: every bond has
    /// `normal_strength`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub normal_strength_sd: Option<f64>,
    /// Standard deviation ≥ 0 of τ̄_c [Pa] (`pfc4`; default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shear_strength_sd: Option<f64>,
    /// Standard deviation ≥ 0 of the tensile strength [Pa] (`pfc5`; default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tensile_strength_sd: Option<f64>,
    /// Standard deviation ≥ 0 of the cohesion [Pa] (`pfc5`; default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cohesion_sd: Option<f64>,
    /// The `[[group]]` whose balls alone are bonded, pairs with both balls in it (default: every
    /// ball), as PFC's `bond` with a `range`: at the start, and in each stage that installs bonds
    /// without a `bond_group` of its own.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub group: Option<String>,
}

fn one() -> f64 {
    1.0
}

/// One `[[ball]]`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BallEntry {
    /// Identifier, unique among all balls [-].
    pub id: u64,
    /// Centre [m].
    #[serde(deserialize_with = "three")]
    pub position: [f64; 3],
    /// Radius R > 0 [m].
    pub radius: f64,
    /// Solid density ρ > 0 [kg/m³].
    pub density: f64,
    /// Initial velocity [m/s] (default 0).
    #[serde(deserialize_with = "three", default)]
    pub velocity: [f64; 3],
    /// Initial angular velocity [rad/s] (default 0).
    #[serde(deserialize_with = "three", default)]
    pub angular_velocity: [f64; 3],
    /// Hold velocity and angular velocity at their given values (default false).
    #[serde(default)]
    pub fixed: bool,
    /// Hold the velocity only (default: the value of `fixed`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fix_translation: Option<bool>,
    /// Hold the angular velocity only (default: the value of `fixed`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fix_rotation: Option<bool>,
    /// Constant external force on the ball [N] (default 0).
    #[serde(deserialize_with = "three", default)]
    pub applied_force: [f64; 3],
    /// The ball's own friction coefficient μ_b ≥ 0 [-] (default: none, `contact.friction`); a
    /// contact takes the smaller of its balls' (PFC4).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction: Option<f64>,
    /// The ball's own rolling friction coefficient μ_r ≥ 0 [-] (default: none,
    /// `contact.rolling_friction`, which must then be given); a ball–ball contact takes the
    /// smaller of its balls'.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rolling_friction: Option<f64>,
    /// The ball's own normal stiffness k_n ≥ 0 [N/m] (only with `ball_series`; default: none,
    /// `contact.kn`), in series with the other ball's or the wall's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kn: Option<f64>,
    /// The ball's own shear stiffness k_s ≥ 0 [N/m], as `kn`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ks: Option<f64>,
    /// The ball's own modulus E > 0 [Pa] (only with `deformability`; default: none,
    /// `contact.emod`): a contact is its two balls' halves in series.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub emod: Option<f64>,
}

/// `[packing]`: balls from a CSV file with the header `id,x,y,z,radius` (SI units).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PackingSection {
    /// CSV file; a relative path is taken from the scene file's directory.
    pub file: String,
    /// Solid density of every packed ball ρ > 0 [kg/m³].
    pub density: f64,
}

/// `[output]`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSection {
    /// Output interval ≥ 1 [steps] (default 1000). Rows are written at step 0, every interval and at the end.
    #[serde(default = "default_interval")]
    pub interval: u64,
    /// Output directory, relative to the working directory (default `out/<scene file stem>`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub directory: Option<String>,
    /// Also write VTK files for ParaView (default false).
    #[serde(default)]
    pub vtk: bool,
    /// The balls whose rows `history.csv` gets: `"all"` (default), `"none"` or a list of ids.
    #[serde(default)]
    pub history: HistoryBalls,
    /// Write the bonds' rows into `bonds.csv` (default true; false: the header alone).
    #[serde(default = "default_true")]
    pub bonds: bool,
}

fn default_true() -> bool {
    true
}

/// `output.history`: which balls `history.csv` records.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum HistoryBalls {
    /// Every ball (`"all"`).
    #[default]
    All,
    /// None (`"none"`): the header alone.
    None,
    /// The balls of these ids, in the model's order.
    Ids(Vec<u64>),
    /// The balls of the `[[group]]` of this name, in the model's order.
    Group(String),
}

impl Serialize for HistoryBalls {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        match self {
            HistoryBalls::All => s.serialize_str("all"),
            HistoryBalls::None => s.serialize_str("none"),
            HistoryBalls::Ids(ids) => ids.serialize(s),
            HistoryBalls::Group(name) => s.serialize_str(name),
        }
    }
}

impl<'de> Deserialize<'de> for HistoryBalls {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = HistoryBalls;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("\"all\", \"none\", a group's name or a list of ball ids")
            }
            fn visit_str<E: serde::de::Error>(
                self,
                v: &str,
            ) -> std::result::Result<Self::Value, E> {
                match v {
                    "all" => Ok(HistoryBalls::All),
                    "none" => Ok(HistoryBalls::None),
                    _ => Ok(HistoryBalls::Group(v.to_string())),
                }
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> std::result::Result<Self::Value, A::Error> {
                let mut ids = Vec::new();
                while let Some(id) = seq.next_element::<u64>()? {
                    ids.push(id);
                }
                Ok(HistoryBalls::Ids(ids))
            }
        }
        d.deserialize_any(V)
    }
}

fn default_interval() -> u64 {
    1000
}

impl Default for OutputSection {
    fn default() -> Self {
        Self {
            interval: default_interval(),
            directory: None,
            vtk: false,
            history: HistoryBalls::All,
            bonds: true,
        }
    }
}

impl Scene {
    /// Reads, parses and validates a scene file; errors carry the file name.
    pub fn load(path: &Path) -> Result<Scene> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read scene file {}", path.display()))?;
        Self::parse(&text).with_context(|| format!("scene file {}", path.display()))
    }

    /// The first entry that gives a ball its own rolling friction: a `[[ball]]`'s id or a
    /// group's name (of the scene or of a stage).
    pub fn own_rolling_entry(&self) -> Option<String> {
        if let Some(b) = self.balls.iter().find(|b| b.rolling_friction.is_some()) {
            return Some(format!("ball {}", b.id));
        }
        let stage_groups = self.stages.iter().flat_map(|s| &s.groups);
        self.groups
            .iter()
            .chain(stage_groups)
            .find(|g| g.rolling_friction.is_some())
            .map(|g| format!("group `{}`", g.name))
    }

    /// Whether some ball of the scene has its own rolling friction (then the model's rolling
    /// resistance stays on at μ_r = 0, for them).
    pub fn own_rolling(&self) -> bool {
        self.own_rolling_entry().is_some()
    }

    /// Parses and validates scene text.
    pub fn parse(text: &str) -> Result<Scene> {
        check_periodic_arrays(text)?;
        let mut scene: Scene = toml::from_str(text).map_err(|e| anyhow::anyhow!("{e}"))?;
        scene.validate()?;
        Ok(scene)
    }
}

/// The array lengths of `[simulation.periodic]`: the engine's type reads fixed-size arrays, which
/// would cut a longer one short, so a span must be two numbers and `strain_rate` three.
fn check_periodic_arrays(text: &str) -> Result<()> {
    let Ok(v) = toml::from_str::<toml::Value>(text) else {
        return Ok(());
    };
    let Some(p) = v.get("simulation").and_then(|s| s.get("periodic")) else {
        return Ok(());
    };
    for (key, n, what) in [
        ("x", 2, "[min, max]"),
        ("y", 2, "[min, max]"),
        ("z", 2, "[min, max]"),
        ("strain_rate", 3, "[ε̇x, ε̇y, ε̇z]"),
    ] {
        if let Some(a) = p.get(key).and_then(|a| a.as_array()) {
            if a.len() != n {
                anyhow::bail!(
                    "invalid value for `simulation.periodic.{key}`: {} numbers (allowed: exactly {n}, {what})",
                    a.len()
                );
            }
        }
    }
    Ok(())
}

/// A vector [x, y, z]: exactly three numbers (a longer array is an error, not cut short).
pub(crate) fn three<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 3], D::Error> {
    let v = Vec::<f64>::deserialize(d)?;
    <[f64; 3]>::try_from(v.as_slice())
        .map_err(|_| serde::de::Error::invalid_length(v.len(), &"three numbers [x, y, z]"))
}

/// An optional vector [x, y, z] (see [`three`]).
pub(crate) fn three_opt<'de, D: Deserializer<'de>>(d: D) -> Result<Option<[f64; 3]>, D::Error> {
    three(d).map(Some)
}

#[cfg(test)]
mod tests {
    use super::*;

    const MIN: &str =
        "[simulation]\nsteps = 10\n[contact]\nconvention = \"contact\"\nkn = 1.0\nks = 1.0\n";

    #[test]
    fn minimal_scene_parses_with_defaults() {
        let s = Scene::parse(MIN).unwrap();
        assert_eq!(s.simulation.timestep, TimestepSpec::Auto);
        assert_eq!(s.simulation.safety_factor, Some(0.8));
        assert_eq!(s.output.interval, 1000);
    }

    #[test]
    fn timestep_number_or_auto() {
        let s = Scene::parse(&MIN.replace("steps = 10", "steps = 10\ntimestep = 1e-6")).unwrap();
        assert_eq!(s.simulation.timestep, TimestepSpec::Fixed(1e-6));
        let e = Scene::parse(&MIN.replace("steps = 10", "steps = 10\ntimestep = \"fast\""))
            .unwrap_err();
        assert!(format!("{e:#}").contains("auto"), "{e:#}");
    }

    #[test]
    fn periodic_arrays_of_the_wrong_length_are_refused_by_key() {
        let with = |p: &str| MIN.replace("steps = 10", &format!("steps = 10\nperiodic = {p}"));
        for (p, key) in [
            ("{ x = [0.0, 0.02, 0.04] }", "simulation.periodic.x"),
            ("{ z = [0.0] }", "simulation.periodic.z"),
            (
                "{ x = [0.0, 0.02], strain_rate = [1.0, 0.0, 0.0, 4.0] }",
                "simulation.periodic.strain_rate",
            ),
        ] {
            let e = Scene::parse(&with(p)).unwrap_err().to_string();
            assert!(e.contains(key) && e.contains("exactly"), "{p}: {e}");
        }
        let s = Scene::parse(&with("{ x = [0.0, 0.02], strain_rate = [1.0, 0.0, 0.0] }")).unwrap();
        assert_eq!(s.simulation.periodic.unwrap().strain_rate, [1.0, 0.0, 0.0]);
    }

    #[test]
    fn steps_and_duration_are_exclusive() {
        let e = Scene::parse(&MIN.replace("steps = 10", "steps = 10\nduration = 1.0")).unwrap_err();
        assert!(e.to_string().contains("not both"));
        let e = Scene::parse(&MIN.replace("steps = 10", "")).unwrap_err();
        assert!(e.to_string().contains("simulation.steps"));
    }

    #[test]
    fn convention_keys_are_checked() {
        let e = Scene::parse(&MIN.replace("kn = 1.0", "kn = 1.0\nemod = 1e8")).unwrap_err();
        assert!(e.to_string().contains("contact.emod"), "{e}");
        let e = Scene::parse(&MIN.replace("ks = 1.0\n", "")).unwrap_err();
        assert!(e.to_string().contains("contact.ks"), "{e}");
        // No convention is assumed: the same numbers mean different stiffnesses in each.
        let e = Scene::parse(&MIN.replace("convention = \"contact\"\n", "")).unwrap_err();
        let e = e.to_string();
        assert!(
            e.contains("contact.convention") && e.contains("ball_series"),
            "{e}"
        );
        let s = Scene::parse(&MIN.replace("\"contact\"", "\"ball_series\"")).unwrap();
        assert_eq!(s.contact.convention(), ConventionName::BallSeries);
    }

    #[test]
    fn restitution_sets_ratios() {
        let s = Scene::parse(&format!("{MIN}restitution = 0.5\n")).unwrap();
        let b = s.contact.dashpot_normal_ratio.unwrap();
        assert!((b - 0.2155).abs() < 1e-3, "{b}");
        assert_eq!(s.contact.dashpot_shear_ratio, Some(b));
    }

    #[test]
    fn plane_servo_with_stress_needs_area() {
        let w = "[[wall]]\nid = 1\nkind = \"plane\"\npoint = [0,0,0]\nnormal = [0,0,1]\nkn = 1.0\nks = 1.0\n[wall.servo]\ntarget_stress = 1e3\nmax_velocity = 0.1\n";
        let e = Scene::parse(&format!("{MIN}{w}")).unwrap_err();
        assert!(e.to_string().contains("servo.area"), "{e}");
    }

    #[test]
    fn a_turning_wall_needs_finite_values() {
        let w = "[[wall]]\nid = 3\nkind = \"plane\"\npoint = [0,0,0]\nnormal = [0,0,1]\nkn = 1.0\nks = 1.0\n";
        let s = Scene::parse(&format!("{MIN}{w}angular_velocity = [0.0, 0.0, 2.0]\n")).unwrap();
        assert_eq!(s.walls[0].angular_velocity, [0.0, 0.0, 2.0]);
        assert_eq!(s.walls[0].pivot, None);
        for (k, v) in [
            ("angular_velocity", "[0.0, nan, 0.0]"),
            ("pivot", "[inf, 0.0, 0.0]"),
        ] {
            let e = Scene::parse(&format!("{MIN}{w}{k} = {v}\n")).unwrap_err();
            let e = e.to_string();
            assert!(
                e.contains("wall 3") && e.contains(k) && e.contains("finite"),
                "{e}"
            );
        }
        let e = Scene::parse(&format!("{MIN}{w}angular_velocity = [1.0, 2.0]\n")).unwrap_err();
        assert!(e.to_string().contains("angular_velocity"), "{e}");
    }

    #[test]
    fn a_cylinder_takes_its_own_keys() {
        let c = "[[wall]]\nid = 2\nkind = \"cylinder\"\ncenter = [0,0,0]\naxis = [0,0,2]\nradius = 0.1\nhalf_length = 0.2\nkn = 1.0\nks = 1.0\n";
        let s = Scene::parse(&format!("{MIN}{c}")).unwrap();
        assert_eq!(
            (s.walls[0].kind, s.walls[0].inside),
            (WallKind::Cylinder, None)
        );
        let bad = [
            (c.replace("radius = 0.1\n", ""), "`radius` is missing"),
            (
                c.replace("radius = 0.1", "radius = -0.1"),
                "`radius` = -0.1",
            ),
            (c.replace("axis = [0,0,2]", "axis = [0,0,0]"), "`axis`"),
            (format!("{c}normal = [0,0,1]\n"), "`normal` is not allowed"),
            (
                format!("{c}[wall.servo]\ntarget_stress = 1.0\nmax_velocity = 0.1\narea = 1.0\n"),
                "`servo.area` is not used on a cylinder",
            ),
        ];
        for (text, want) in bad {
            let e = Scene::parse(&format!("{MIN}{text}"))
                .unwrap_err()
                .to_string();
            assert!(e.contains("wall 2") && e.contains(want), "{want}: {e}");
        }
        let plane = "[[wall]]\nid = 4\nkind = \"plane\"\npoint = [0,0,0]\nkn = 1.0\nks = 1.0\n";
        let e = Scene::parse(&format!("{MIN}{plane}"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("wall 4: `normal` is missing"), "{e}");
        let e = Scene::parse(&format!("{MIN}{plane}normal = [0,0,1]\nradius = 1.0\n"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("`radius` is not allowed"), "{e}");
    }
}
