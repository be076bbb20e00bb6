//! Configuration of the virtual triaxial test; the default is Table 1 "Triaxial (DEM)" (re-exported
//! by [`crate::triaxial`]).
//!
//! Nested tables (`specimen`, `material`) are read on top of the *triaxial* defaults, so a partial
//! table such as `material.bond.radius_multiplier = 0.5` keeps the other Table 1 triaxial values
//! (the plain `Material`/`SpecimenConfig` defaults are the direct-shear ones). Unknown keys are
//! rejected at every level.

// Units are written in brackets, `[m]`, as in the rest of the workspace; rustdoc would read them as links.
#![allow(rustdoc::broken_intra_doc_links)]

use crate::error::LabError;
use crate::material::Material;
use crate::specimen::{Method, SpecimenConfig};
use glam::DVec3;
use serde::de::{DeserializeOwned, Deserializer, Error as _};
use serde::{Deserialize, Serialize};

/// When the parallel bonds are installed.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum BondTiming {
    /// On the generated pack, before the isotropic consolidation (Potyondy–Cundall genesis: bond at a
    /// low locked-in stress, then confine).
    BeforeConsolidation,
    /// After the isotropic consolidation, just before axial loading (bonds start unstressed at σ₃).
    AfterConsolidation,
    /// No bonds (a purely frictional pack).
    None,
}

/// Optional early stop once the peak has passed.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PostPeakStop {
    /// Stop when q has fallen to (1 − drop)·q_peak [-], 0 < drop < 1 ...
    pub drop: f64,
    /// ... and ε_a exceeds the peak strain by at least this much [-].
    pub extra_strain: f64,
}

/// Servo settings of the cell walls (physics.md §4.2, PFC5 `wall servo`).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct TriaxialServo {
    /// Gain factor α in G = α/(K^c Δt) (PFC5 `gain-factor`) [-].
    pub gain_factor: f64,
    /// Largest wall speed (PFC5 `velocity-max`) [m/s].
    pub max_velocity: f64,
    /// Steps between updates of the servo areas A_x = L_y H, A_y = L_x H, A_z = L_x L_y [steps].
    pub area_interval: u64,
}

impl Default for TriaxialServo {
    fn default() -> Self {
        Self {
            gain_factor: 0.5,
            max_velocity: 0.05,
            area_interval: 10,
        }
    }
}

/// Isotropic consolidation to σ₃.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct TriaxialConsolidation {
    /// Every wall stress within this relative error of σ₃ [-].
    pub tolerance: f64,
    /// Mean unbalanced-force ratio below this value [-].
    pub equilibrium_ratio: f64,
    /// Steps between checks (two consecutive checks must pass) [steps].
    pub check_interval: u64,
    /// Cap on the consolidation steps [steps]; a test that reaches it goes on, flagged `converged = false`.
    pub max_steps: u64,
}

impl Default for TriaxialConsolidation {
    fn default() -> Self {
        Self {
            tolerance: 0.005,
            equilibrium_ratio: 1e-2,
            check_interval: 100,
            max_steps: 20_000,
        }
    }
}

/// Triaxial test configuration; the default is Table 1 "Triaxial (DEM)".
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct TriaxialConfig {
    /// Specimen box L_x × L_y × H, H along z (axial) [m]. Default 0.5 × 0.5 × 1.0.
    #[serde(deserialize_with = "de_size")]
    pub size: DVec3,
    /// Specimen generation (missing keys take the triaxial defaults, not the direct-shear ones).
    #[serde(deserialize_with = "de_specimen")]
    pub specimen: SpecimenConfig,
    /// Material (missing keys take the triaxial column of Table 1).
    #[serde(deserialize_with = "de_material")]
    pub material: Material,
    /// Confining stresses σ₃ of the envelope [Pa].
    pub confining_stresses: Vec<f64>,
    /// Speed of each platen towards the other, v [m/s]; ε̇_a = 2v/H. The loading, ε_a H/(2v Δt)
    /// steps, may take at most [`crate::MAX_STEPS`].
    pub platen_velocity: f64,
    /// Axial strain ε_a at which loading stops [-].
    pub final_axial_strain: f64,
    /// Optional earlier stop after the peak.
    pub stop_after_peak: Option<PostPeakStop>,
    /// When the bonds are installed: `before_consolidation`, `after_consolidation` or `none`.
    pub bonding: BondTiming,
    /// Wall servo.
    pub servo: TriaxialServo,
    /// Isotropic consolidation.
    pub consolidation: TriaxialConsolidation,
    /// Density scaling with a fixed Δt = `timestep` (quasi-static phases; no gravity in the cell).
    /// Off: automatic Δt = 0.8 × critical.
    pub density_scaling: bool,
    /// Fixed timestep Δt used with density scaling [s].
    pub timestep: f64,
    /// Axial strain between two history records, Δε_a [-].
    pub output_interval: f64,
    /// Worker threads of the engine [-].
    pub threads: usize,
}

fn default_specimen() -> SpecimenConfig {
    SpecimenConfig {
        method: Method::Expand,
        radius_min: 0.020,
        radius_max: 0.026,
        gradation: Vec::new(),
        sieve_curve: Vec::new(),
        porosity: 0.3736,
        seed: 1,
        genesis_friction: 0.0,
        min_coordination: 3,
        equilibrium_ratio: 1e-2,
        max_steps: 200_000,
    }
}

impl Default for TriaxialConfig {
    fn default() -> Self {
        Self {
            size: DVec3::new(0.5, 0.5, 1.0),
            specimen: default_specimen(),
            material: Material::triaxial(),
            confining_stresses: vec![48.7e3, 54.1e3, 66.7e3, 79.4e3],
            platen_velocity: 2.5e-3,
            final_axial_strain: 0.15,
            stop_after_peak: None,
            bonding: BondTiming::BeforeConsolidation,
            servo: TriaxialServo::default(),
            consolidation: TriaxialConsolidation::default(),
            density_scaling: true,
            timestep: 2e-3,
            output_interval: 1e-3,
            threads: 1,
        }
    }
}

/// A table a user gave, as read: TOML (whose `inf` and `nan` a JSON value could not hold) or JSON
/// (a `run.json`, whose nulls are the absent options).
#[derive(Deserialize)]
#[serde(untagged)]
enum UserTable {
    Toml(toml::Value),
    Json(serde_json::Value),
}

/// The JSON value as TOML; nulls (absent options) are left out.
fn json_to_toml(v: serde_json::Value) -> Option<toml::Value> {
    use serde_json::Value as J;
    Some(match v {
        J::Null => return None,
        J::Bool(b) => toml::Value::Boolean(b),
        J::Number(n) => match n.as_i64() {
            Some(i) => toml::Value::Integer(i),
            None => toml::Value::Float(n.as_f64()?),
        },
        J::String(s) => toml::Value::String(s),
        J::Array(a) => toml::Value::Array(a.into_iter().filter_map(json_to_toml).collect()),
        J::Object(m) => toml::Value::Table(
            m.into_iter()
                .filter_map(|(k, v)| Some((k, json_to_toml(v)?)))
                .collect(),
        ),
    })
}

/// Removes from `base` the keys that are null in `user` (an option set to none).
fn remove_nulls(base: &mut toml::Value, user: &serde_json::Value) {
    if let (toml::Value::Table(t), serde_json::Value::Object(m)) = (base, user) {
        for (k, u) in m {
            if u.is_null() {
                t.remove(k);
            } else if let Some(b) = t.get_mut(k) {
                remove_nulls(b, u);
            }
        }
    }
}

/// Overlays `b` on `a`, table by table.
fn merge(a: &mut toml::Value, b: toml::Value) {
    match (a, b) {
        (toml::Value::Table(a), toml::Value::Table(b)) => {
            for (k, v) in b {
                match a.get_mut(&k) {
                    Some(old) => merge(old, v),
                    None => {
                        a.insert(k, v);
                    }
                }
            }
        }
        (a, b) => *a = b,
    }
}

/// Deserialises `T` by overlaying the given keys on `base`, so that a partial table keeps the
/// test's defaults; unknown keys are still rejected by `T`'s own `deny_unknown_fields`. `key` is the
/// table's full name in error messages (e.g. `triaxial.specimen`).
pub(crate) fn overlay<'de, T: Serialize + DeserializeOwned, D: Deserializer<'de>>(
    base: T,
    d: D,
    key: &str,
) -> Result<T, D::Error> {
    let mut v = toml::Value::try_from(&base).map_err(D::Error::custom)?;
    let user = match UserTable::deserialize(d)? {
        UserTable::Toml(u) => u,
        UserTable::Json(u) => {
            remove_nulls(&mut v, &u);
            json_to_toml(u).unwrap_or(toml::Value::Table(Default::default()))
        }
    };
    merge(&mut v, user);
    // The path of the key at fault (`bond.kn`) goes into the message.
    serde_path_to_error::deserialize(v).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        if path == "." || path.is_empty() {
            D::Error::custom(format!("{key}: {inner}"))
        } else {
            D::Error::custom(format!("{key}.{path}: {inner}"))
        }
    })
}

fn de_specimen<'de, D: Deserializer<'de>>(d: D) -> Result<SpecimenConfig, D::Error> {
    overlay(default_specimen(), d, "triaxial.specimen")
}

fn de_material<'de, D: Deserializer<'de>>(d: D) -> Result<Material, D::Error> {
    overlay(Material::triaxial(), d, "triaxial.material")
}

impl TriaxialConfig {
    /// Refuses an axial loading to `final_axial_strain`, ε_a H/(2 v Δt) steps for a specimen of
    /// height `h` [m] at the timestep `dt` [s], above [`crate::MAX_STEPS`] (naming
    /// `platen_velocity`).
    pub fn check_loading_steps(&self, h: f64, dt: f64) -> Result<(), LabError> {
        let timestep = if self.density_scaling {
            "`triaxial.timestep`"
        } else {
            "automatic"
        };
        let steps = self.final_axial_strain * h / (2.0 * self.platen_velocity * dt);
        crate::check_phase_steps(
            ("triaxial.platen_velocity", self.platen_velocity),
            &format!("final_axial_strain × H / (2 platen_velocity Δt), H = {h:.4e} m:"),
            steps,
            (dt, timestep),
        )
    }

    /// Checks every value; errors name the key (`triaxial.<key>`), the value and the allowed range.
    pub fn validate(&self) -> Result<(), LabError> {
        let bad = |k: &str, v: &dyn std::fmt::Debug, a: &str| {
            Err(LabError::config(&format!("triaxial.{k}"), v, a))
        };
        let pos = |v: f64| v.is_finite() && v > 0.0;
        if !(self.size.is_finite() && self.size.min_element() > 0.0) {
            return bad("size", &self.size.to_array(), "three lengths > 0 m");
        }
        self.specimen.validate()?;
        self.material.validate()?;
        self.material.check_gap(self.specimen.radius_max)?;
        if self.confining_stresses.is_empty() {
            return bad(
                "confining_stresses",
                &self.confining_stresses,
                "at least one σ₃ > 0 Pa",
            );
        }
        if let Some(s) = self.confining_stresses.iter().find(|s| !pos(**s)) {
            return bad("confining_stresses", s, "every σ₃ > 0 Pa");
        }
        if let Some(s) = crate::repeated_stress(&self.confining_stresses) {
            return bad(
                "confining_stresses",
                &self.confining_stresses,
                &format!("stresses that differ to the whole pascal ({s:.0} Pa comes twice; each test is named by it)"),
            );
        }
        if !pos(self.platen_velocity) {
            return bad("platen_velocity", &self.platen_velocity, "> 0 m/s");
        }
        if !(self.final_axial_strain > 0.0 && self.final_axial_strain < 0.5) {
            return bad(
                "final_axial_strain",
                &self.final_axial_strain,
                "0 < ε_a < 0.5",
            );
        }
        if let Some(p) = &self.stop_after_peak {
            if !(p.drop > 0.0 && p.drop < 1.0) {
                return bad("stop_after_peak.drop", &p.drop, "0 < drop < 1");
            }
            if !(p.extra_strain.is_finite() && p.extra_strain >= 0.0) {
                return bad("stop_after_peak.extra_strain", &p.extra_strain, ">= 0");
            }
        }
        let s = &self.servo;
        if !(s.gain_factor > 0.0 && s.gain_factor <= 1.0) {
            return bad("servo.gain_factor", &s.gain_factor, "0 < alpha <= 1");
        }
        if !pos(s.max_velocity) {
            return bad("servo.max_velocity", &s.max_velocity, "> 0 m/s");
        }
        if s.area_interval == 0 {
            return bad("servo.area_interval", &0, ">= 1 step");
        }
        let c = &self.consolidation;
        if !(c.tolerance > 0.0 && c.tolerance < 1.0) {
            return bad("consolidation.tolerance", &c.tolerance, "0 < tol < 1");
        }
        if !(c.equilibrium_ratio > 0.0 && c.equilibrium_ratio < 1.0) {
            return bad(
                "consolidation.equilibrium_ratio",
                &c.equilibrium_ratio,
                "0 < r < 1",
            );
        }
        if c.check_interval == 0 {
            return bad("consolidation.check_interval", &0, ">= 1 step");
        }
        if c.max_steps == 0 || c.max_steps > crate::MAX_STEPS {
            let range = format!("1 to {:e} steps", crate::MAX_STEPS as f64);
            return bad("consolidation.max_steps", &c.max_steps, &range);
        }
        if !pos(self.timestep) {
            return bad("timestep", &self.timestep, "> 0 s");
        }
        // Quasi-static: a step moves the loading platen by at most 1 % of the smallest radius.
        let most = 0.01 * self.specimen.radius_min / self.platen_velocity;
        if self.density_scaling && self.timestep > most {
            return bad(
                "timestep",
                &self.timestep,
                &format!(
                    "<= {most:.3e} s: a step may move the platen (platen_velocity) by at most 1 % \
                     of specimen.radius_min"
                ),
            );
        }
        if self.density_scaling {
            self.check_loading_steps(self.size.z, self.timestep)?;
        }
        if !(self.output_interval > 0.0 && self.output_interval <= self.final_axial_strain) {
            return bad(
                "output_interval",
                &self.output_interval,
                "0 < Δε_a <= final_axial_strain",
            );
        }
        if !(1..=soildem_engine::MAX_THREADS).contains(&self.threads) {
            let range = format!(">= 1 and <= {}", soildem_engine::MAX_THREADS);
            return bad("threads", &self.threads, &range);
        }
        Ok(())
    }
}

/// `size`: exactly three numbers (a longer array is an error, not cut short).
fn de_size<'de, D: Deserializer<'de>>(d: D) -> Result<DVec3, D::Error> {
    let v = Vec::<f64>::deserialize(d)?;
    <[f64; 3]>::try_from(v.as_slice())
        .map(DVec3::from_array)
        .map_err(|_| D::Error::invalid_length(v.len(), &"three numbers [L_x, L_y, H]"))
}
