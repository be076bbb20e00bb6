//! Micro-parameters of a bonded-particle material (the paper's Table 1) and their conversion to
//! the engine's models.

use crate::scatter::{scattered, StrengthScatter};
use serde::{Deserialize, Serialize};
use soildem_engine::{
    BondModel, BondStrength, EngineError, LinearModel, RollingModel, ShearHistory, Simulation,
    StiffnessConvention, Wall,
};

/// How the linear stiffness values are entered (physics.md §2.2, §7).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum StiffnessInput {
    /// `kn`, `ks` are contact values, the same on every contact (reproduces Table 1).
    #[default]
    Contact,
    /// `kn`, `ks` are PFC4 ball values; contacts combine them in series (equal balls: k/2).
    BallSeries,
    /// PFC5 deformability: k_n = π·min(R)²·E_c/(R_A + R_B), k_s = k_n/κ, from `emod` and `kratio`.
    Deformability,
    /// The Hertz–Mindlin law (PFC5 `hertz`, EDEM's default) from `shear_modulus` and `poisson`:
    /// F_n = h_n U^{3/2}, k_s = h_s √U; the walls are flats of the balls' material.
    Hertz,
}

/// Strength form of the parallel bond (physics.md §3.4).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum StrengthForm {
    /// PFC4 `pb` (the paper): constant σ̄_c and τ̄_c.
    #[default]
    Pfc4,
    /// PFC5 `linearpbond`: τ̄_c = c̄ − σ tan φ̄ with c̄ = `shear_strength`.
    Pfc5,
}

/// Linear contact micro-parameters.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct ContactParams {
    /// Stiffness input convention: `contact`, `ball_series`, `deformability` or `hertz`.
    pub stiffness_input: StiffnessInput,
    /// Normal stiffness k_n [N/m] (contact or ball value, see `stiffness_input`).
    pub kn: f64,
    /// Shear stiffness k_s [N/m].
    pub ks: f64,
    /// Contact modulus E_c [Pa] (used by `deformability`).
    pub emod: f64,
    /// Stiffness ratio κ = k_n/k_s [-] (used by `deformability`).
    pub kratio: f64,
    /// Shear modulus G of the grains [Pa] (used by `hertz`; PFC5 `hz_shear`).
    pub shear_modulus: f64,
    /// Poisson's ratio ν of the grains [-] (used by `hertz`; PFC5 `hz_poiss`).
    pub poisson: f64,
    /// What the Hertz shear springs keep: `force` (PFC5, Yade) or `displacement` (EDEM,
    /// LIGGGHTS) (used by `hertz`).
    pub shear_history: ShearHistory,
    /// Ball–ball friction coefficient μ [-].
    pub friction: f64,
    /// Ball–ball rolling friction coefficient μ_r [-] (PFC5 `rrlinear`'s `rr_fric`; 0, the
    /// paper's: no rolling resistance): during the tests, each touching contact carries a rolling
    /// spring k_s R̄², its moment capped at μ_r R̄ F_n (the specimen is made without it).
    pub rolling_friction: f64,
}

/// Parallel-bond micro-parameters (the paper's pb_* properties).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct BondParams {
    /// Radius multiplier λ̄ (`pb_rad`) [-].
    pub radius_multiplier: f64,
    /// Normal stiffness k̄_n (`pb_kn`) [Pa/m].
    pub kn: f64,
    /// Shear stiffness k̄_s (`pb_ks`) [Pa/m].
    pub ks: f64,
    /// Normal strength σ̄_c (`pb_nstren`) [Pa].
    pub normal_strength: f64,
    /// Shear strength τ̄_c (`pb_sstren`), or cohesion c̄ with `pfc5` [Pa].
    pub shear_strength: f64,
    /// Bond friction angle φ̄ (`pfc5` only) [deg].
    pub friction_angle: f64,
    /// Moment-contribution factor β̄ [-].
    pub moment_factor: f64,
    /// Strength form: `pfc4` (σ̄_c, τ̄_c) or `pfc5` (c̄, φ̄).
    pub strength: StrengthForm,
    /// Bond gap g_b [m]: ball pairs with gap ≤ g_b are bonded (physics.md §5.3).
    pub gap: f64,
    /// Standard deviation of σ̄_c from bond to bond [Pa] (0: every bond has `normal_strength`);
    /// each bond's strengths drawn from normal distributions truncated to positive values, by the
    /// seed and the two balls' ids.
    pub normal_strength_sd: f64,
    /// Standard deviation of τ̄_c (or c̄ with `pfc5`) from bond to bond [Pa] (0: none).
    pub shear_strength_sd: f64,
}

/// Walls' contact properties. The paper gives none (physics.md §4.1): by default walls take the
/// balls' k_n, k_s (with `deformability`, the PFC5 ball–facet k_n = πRE_c of each ball's radius R)
/// and are frictionless.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct WallParams {
    /// Wall normal stiffness [N/m]; left out: the ball–ball k_n (with `deformability` and `ks` left
    /// out too, πRE_c of each ball's radius R).
    pub kn: Option<f64>,
    /// Wall shear stiffness [N/m]; left out: the ball–ball k_s (with `deformability` and `kn` left
    /// out too, k_n/κ).
    pub ks: Option<f64>,
    /// Wall friction μ_w [-].
    pub friction: f64,
}

/// A complete bonded-particle material.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct Material {
    /// Solid (grain) density ρ_s [kg/m³].
    pub density: f64,
    /// Local damping α [-] (PFC4 default 0.7).
    pub local_damping: f64,
    /// Linear contact.
    pub contact: ContactParams,
    /// Parallel bond.
    pub bond: BondParams,
    /// Walls.
    pub wall: WallParams,
}

impl Default for ContactParams {
    fn default() -> Self {
        Self {
            stiffness_input: StiffnessInput::Contact,
            kn: 2.0e4,
            ks: 1.0e4,
            emod: 2.2e6,
            kratio: 2.0,
            shear_modulus: 1.0e7,
            poisson: 0.3,
            shear_history: ShearHistory::Force,
            friction: 0.6,
            rolling_friction: 0.0,
        }
    }
}

impl Default for BondParams {
    fn default() -> Self {
        Self {
            radius_multiplier: 0.5,
            kn: 2.0e6,
            ks: 1.0e6,
            normal_strength: 8.0e3,
            shear_strength: 4.0e3,
            friction_angle: 0.0,
            moment_factor: 1.0,
            strength: StrengthForm::Pfc4,
            gap: 1.0e-4,
            normal_strength_sd: 0.0,
            shear_strength_sd: 0.0,
        }
    }
}

impl Default for WallParams {
    fn default() -> Self {
        Self {
            kn: None,
            ks: None,
            friction: 0.0,
        }
    }
}

impl Default for Material {
    /// The direct shear column of Table 1.
    fn default() -> Self {
        Self::direct_shear()
    }
}

impl Material {
    /// Table 1, "Shear box (DEM)": k_n = 2e4, k_s = 1e4 N/m, μ = 0.6, λ̄ = 0.5, k̄_n = 2e6,
    /// k̄_s = 1e6 Pa/m, σ̄_c = 8e3, τ̄_c = 4e3 Pa, ρ_s = 1560/(1 − 0.40) = 2600 kg/m³.
    pub fn direct_shear() -> Self {
        Self {
            density: 2600.0,
            local_damping: 0.7,
            contact: ContactParams::default(),
            bond: BondParams::default(),
            wall: WallParams::default(),
        }
    }

    /// Table 1, "Triaxial (DEM)": k_n = 3.14e4, k_s = 1.57e4 N/m, μ = 0.6, λ̄ = 1, k̄_n = 5e6,
    /// k̄_s = 2.5e6 Pa/m, σ̄_c = 2e4, τ̄_c = 1e4 Pa, ρ_s = 1850/(1 − 0.3736) = 2953 kg/m³.
    pub fn triaxial() -> Self {
        Self {
            density: 1850.0 / (1.0 - 0.3736),
            local_damping: 0.7,
            contact: ContactParams {
                kn: 3.14e4,
                ks: 1.57e4,
                emod: 1.0e6,
                ..ContactParams::default()
            },
            bond: BondParams {
                radius_multiplier: 1.0,
                kn: 5.0e6,
                ks: 2.5e6,
                normal_strength: 2.0e4,
                shear_strength: 1.0e4,
                gap: 1.0e-3,
                ..BondParams::default()
            },
            wall: WallParams::default(),
        }
    }

    /// The engine's linear model.
    pub fn linear_model(&self) -> LinearModel {
        let c = &self.contact;
        let stiffness = match c.stiffness_input {
            StiffnessInput::Contact => StiffnessConvention::Contact { kn: c.kn, ks: c.ks },
            StiffnessInput::BallSeries => StiffnessConvention::BallSeries { kn: c.kn, ks: c.ks },
            StiffnessInput::Deformability => StiffnessConvention::Deformability {
                emod: c.emod,
                kratio: c.kratio,
            },
            StiffnessInput::Hertz => StiffnessConvention::Hertz {
                shear_modulus: c.shear_modulus,
                poisson: c.poisson,
                shear_history: c.shear_history,
            },
        };
        LinearModel {
            stiffness,
            friction: c.friction,
        }
    }

    /// The engine's rolling resistance: none for μ_r = 0.
    pub fn rolling_model(&self) -> Option<RollingModel> {
        let friction = self.contact.rolling_friction;
        (friction > 0.0).then_some(RollingModel { friction })
    }

    /// The engine's bond model.
    pub fn bond_model(&self) -> BondModel {
        let b = &self.bond;
        BondModel {
            radius_multiplier: b.radius_multiplier,
            kn: b.kn,
            ks: b.ks,
            strength: match b.strength {
                StrengthForm::Pfc4 => BondStrength::Pfc4 {
                    normal_strength: b.normal_strength,
                    shear_strength: b.shear_strength,
                },
                StrengthForm::Pfc5 => BondStrength::Pfc5 {
                    tensile_strength: b.normal_strength,
                    cohesion: b.shear_strength,
                    friction_angle_deg: b.friction_angle,
                },
            },
            moment_factor: b.moment_factor,
        }
    }

    /// Installs the material's bonds on the pairs of `sim` within the bond gap that have none,
    /// each with strengths of its own when the material scatters them (keyed by the model's seed
    /// and the two balls' ids, [`crate::scatter::scattered`]); returns the number of new bonds.
    pub fn install_bonds(&self, sim: &mut Simulation) -> Result<usize, EngineError> {
        let sd = StrengthScatter {
            normal: self.bond.normal_strength_sd,
            shear: self.bond.shear_strength_sd,
        };
        if sd.is_none() {
            return sim.install_bonds(self.bond.gap);
        }
        let (model, seed) = (self.bond_model(), sim.state.config.seed);
        let ids = sim.balls().id.clone();
        let mut own = |a: usize, b: usize| Some(scattered(&model, &sd, seed, ids[a], ids[b]));
        sim.install_bonds_with(self.bond.gap, None, &mut own)
    }

    /// How the bonds' strengths are set, in words (for the assumptions of a run).
    pub fn strength_text(&self) -> String {
        let b = &self.bond;
        if b.normal_strength_sd == 0.0 && b.shear_strength_sd == 0.0 {
            "bond strengths: the same for every bond, as in the paper".into()
        } else {
            format!(
                "bond strengths: scattered from bond to bond, standard deviations {} Pa (normal) and {} Pa \
                 (shear or cohesion) about the means above, normal distributions truncated to positive \
                 values, drawn by the seed and the two balls' ids",
                b.normal_strength_sd, b.shear_strength_sd
            )
        }
    }

    /// True when the walls take the PFC5 ball–facet stiffness k_n = πRE_c (L = R), k_s = k_n/κ,
    /// from the radius R of each ball they touch: `deformability` with neither `wall.kn` nor
    /// `wall.ks` given (the engine's [`Wall::modulus_stiffness`]).
    pub fn walls_from_modulus(&self) -> bool {
        self.contact.stiffness_input == StiffnessInput::Deformability
            && self.wall.kn.is_none()
            && self.wall.ks.is_none()
    }

    /// Marks `walls` to take their stiffness from the modulus where [`Material::walls_from_modulus`]
    /// says so (their own k_n, k_s then only describe the walls for balls of the mean radius).
    pub fn finish_walls(&self, walls: &mut [Wall]) {
        let from_modulus = self.walls_from_modulus();
        for w in walls {
            w.modulus_stiffness = from_modulus;
        }
    }

    /// Wall (k_n, k_s) [N/m] for balls of mean radius `r_mean` [m]. Unless set explicitly, walls take
    /// the ball–ball values; with `deformability` the PFC5 ball–facet value k_n = πR̄E_c (L = R),
    /// which the engine then computes for each ball's own radius (see [`Material::finish_walls`]).
    pub fn wall_stiffness(&self, r_mean: f64) -> (f64, f64) {
        let (kn, ks) = match self.contact.stiffness_input {
            StiffnessInput::Deformability => {
                let kn = std::f64::consts::PI * r_mean * self.contact.emod;
                (kn, kn / self.contact.kratio)
            }
            _ => (self.contact.kn, self.contact.ks),
        };
        (self.wall.kn.unwrap_or(kn), self.wall.ks.unwrap_or(ks))
    }

    /// The contact law and its stiffness in words, for the assumptions of a run.
    pub fn contact_text(&self) -> String {
        let c = &self.contact;
        match c.stiffness_input {
            StiffnessInput::Hertz => format!(
                "Hertz-Mindlin law (PFC5 hertz) instead of Table 1's linear springs: G = {} Pa, nu = \
                 {}, F_n = h_n U^1.5, k_s = h_s U^0.5, the shear springs keeping their {:?}, mu = {}",
                c.shear_modulus, c.poisson, c.shear_history, c.friction
            ),
            input => format!(
                "Table 1 values entered as {input:?} (kn = {} N/m, ks = {} N/m), mu = {}",
                c.kn, c.ks, c.friction
            ),
        }
    }

    /// The walls' stiffness in words, for the assumptions of a run with balls of mean radius
    /// `r_mean` [m].
    pub fn wall_stiffness_text(&self, r_mean: f64) -> String {
        let (kn, ks) = self.wall_stiffness(r_mean);
        if self.contact.stiffness_input == StiffnessInput::Hertz {
            "flats of the balls' material under the Hertz-Mindlin law (R* = R, the contact's G and nu)"
                .to_string()
        } else if self.walls_from_modulus() {
            format!(
                "kn = pi R E_c from the radius R of each ball (PFC5 ball-facet deformability, {kn} N/m at \
                 the mean radius), ks = kn/{}",
                self.contact.kratio
            )
        } else if self.wall.kn.is_none() && self.wall.ks.is_none() {
            format!("kn = {kn} N/m, ks = {ks} N/m (the ball values)")
        } else {
            format!("kn = {kn} N/m, ks = {ks} N/m")
        }
    }

    /// Refuses a bond gap wider than the largest ball's diameter 2 `radius_max` [m] (key
    /// `material.bond.gap`; see [`soildem_engine::validate::check_reach`]).
    pub fn check_gap(&self, radius_max: f64) -> Result<(), EngineError> {
        let gap = ("material.bond.gap", self.bond.gap);
        soildem_engine::validate::check_reach(&[radius_max], gap, None)
    }

    /// Checks the values; errors name the key (`material.<key>`), the value and the allowed range.
    pub fn validate(&self) -> Result<(), EngineError> {
        let bad = |k: &str, v: f64, allowed: &str| {
            Err(soildem_engine::error::invalid(
                &format!("material.{k}"),
                v,
                allowed,
            ))
        };
        let pos = |k: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                bad(k, v, "> 0")
            }
        };
        let nonneg = |k: &str, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                bad(k, v, ">= 0")
            }
        };
        pos("density", self.density)?;
        if !(0.0..1.0).contains(&self.local_damping) {
            return bad("local_damping", self.local_damping, "0 <= alpha < 1");
        }
        nonneg("contact.kn", self.contact.kn)?;
        nonneg("contact.ks", self.contact.ks)?;
        nonneg("contact.emod", self.contact.emod)?;
        // The stiffness the convention reads must hold the balls apart.
        match self.contact.stiffness_input {
            StiffnessInput::Deformability => pos("contact.emod", self.contact.emod)?,
            _ => pos("contact.kn", self.contact.kn)?,
        }
        pos("contact.kratio", self.contact.kratio)?;
        pos("contact.shear_modulus", self.contact.shear_modulus)?;
        if !(0.0..0.5).contains(&self.contact.poisson) {
            return bad("contact.poisson", self.contact.poisson, "0 <= nu < 0.5");
        }
        if self.contact.stiffness_input == StiffnessInput::Hertz {
            for (k, v) in [("wall.kn", self.wall.kn), ("wall.ks", self.wall.ks)] {
                if let Some(v) = v {
                    return bad(
                        k,
                        v,
                        "none with contact.stiffness_input = \"hertz\" (the walls are flats of \
                         the balls' material)",
                    );
                }
            }
        }
        nonneg("contact.friction", self.contact.friction)?;
        nonneg("contact.rolling_friction", self.contact.rolling_friction)?;
        pos("bond.radius_multiplier", self.bond.radius_multiplier)?;
        nonneg("bond.kn", self.bond.kn)?;
        nonneg("bond.ks", self.bond.ks)?;
        nonneg("bond.normal_strength", self.bond.normal_strength)?;
        nonneg("bond.shear_strength", self.bond.shear_strength)?;
        nonneg("bond.normal_strength_sd", self.bond.normal_strength_sd)?;
        nonneg("bond.shear_strength_sd", self.bond.shear_strength_sd)?;
        if !(0.0..90.0).contains(&self.bond.friction_angle) {
            return bad(
                "bond.friction_angle",
                self.bond.friction_angle,
                "0 <= phi < 90 deg",
            );
        }
        if !(0.0..=1.0).contains(&self.bond.moment_factor) {
            return bad(
                "bond.moment_factor",
                self.bond.moment_factor,
                "0 <= beta <= 1",
            );
        }
        nonneg("bond.gap", self.bond.gap)?;
        nonneg("wall.friction", self.wall.friction)?;
        if let Some(k) = self.wall.kn {
            nonneg("wall.kn", k)?;
        }
        if let Some(k) = self.wall.ks {
            nonneg("wall.ks", k)?;
        }
        Ok(())
    }
}
