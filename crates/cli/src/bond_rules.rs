//! The parameters of a scene's bonds: `[bond]`'s, a `[[group]]`'s `bond` table for the bonds
//! between two of its balls (PFC's `contact property ... range`: a layer of a soil bin bonded
//! more strongly than the rest), and strengths scattered from bond to bond (`*_sd` keys).
//!
//! A scene group's `bond` table holds for every bond installed between two of its balls, at the
//! start and in any stage; where two such groups hold both balls, the later in the file wins. A
//! stage group's `bond` table sets, at the stage's start, the parameters of the intact bonds
//! between two of its balls (those the stage installs included). Each table's keys replace
//! `[bond]`'s; the others keep `[bond]`'s values. A bond whose parameters are `[bond]`'s, without
//! scatter, keeps the model's (the engine then reads no bond's own).

use crate::groups::{scene_members, Members};
use crate::scene::{BondSection, Scene, StrengthName};
use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};
use soildem_engine::{BondModel, BondStrength, Simulation};
use soildem_lab::scatter::{scattered, strengths, StrengthScatter};
use std::collections::HashMap;

/// A group's `bond` table: `[bond]`'s keys (all but `gap`, `strength` and `group`) to set for the
/// bonds between two of its balls; each key as in `[bond]`.
#[derive(Debug, Clone, Default, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BondOverride {
    /// λ̄ [-].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius_multiplier: Option<f64>,
    /// k̄_n [Pa/m].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kn: Option<f64>,
    /// k̄_s [Pa/m].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ks: Option<f64>,
    /// β̄ [-].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub moment_factor: Option<f64>,
    /// σ̄_c [Pa] (`pfc4`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub normal_strength: Option<f64>,
    /// τ̄_c [Pa] (`pfc4`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shear_strength: Option<f64>,
    /// σ̄_c [Pa] (`pfc5`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tensile_strength: Option<f64>,
    /// c̄ [Pa] (`pfc5`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cohesion: Option<f64>,
    /// φ̄ [deg] (`pfc5`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction_angle: Option<f64>,
    /// Standard deviation of σ̄_c [Pa] (`pfc4`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub normal_strength_sd: Option<f64>,
    /// Standard deviation of τ̄_c [Pa] (`pfc4`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shear_strength_sd: Option<f64>,
    /// Standard deviation of the tensile σ̄_c [Pa] (`pfc5`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tensile_strength_sd: Option<f64>,
    /// Standard deviation of c̄ [Pa] (`pfc5`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cohesion_sd: Option<f64>,
}

impl BondSection {
    /// These parameters with the keys `o` gives replaced.
    pub fn with(&self, o: &BondOverride) -> BondSection {
        let mut b = self.clone();
        let set = |v: &mut f64, o: Option<f64>| *v = o.unwrap_or(*v);
        set(&mut b.radius_multiplier, o.radius_multiplier);
        set(&mut b.kn, o.kn);
        set(&mut b.ks, o.ks);
        set(&mut b.moment_factor, o.moment_factor);
        let opt = |v: &mut Option<f64>, o: Option<f64>| *v = o.or(*v);
        opt(&mut b.normal_strength, o.normal_strength);
        opt(&mut b.shear_strength, o.shear_strength);
        opt(&mut b.tensile_strength, o.tensile_strength);
        opt(&mut b.cohesion, o.cohesion);
        opt(&mut b.friction_angle, o.friction_angle);
        opt(&mut b.normal_strength_sd, o.normal_strength_sd);
        opt(&mut b.shear_strength_sd, o.shear_strength_sd);
        opt(&mut b.tensile_strength_sd, o.tensile_strength_sd);
        opt(&mut b.cohesion_sd, o.cohesion_sd);
        b
    }

    /// The engine's bond model of these (checked) parameters: the mean strengths.
    pub fn model(&self) -> BondModel {
        BondModel {
            radius_multiplier: self.radius_multiplier,
            kn: self.kn,
            ks: self.ks,
            moment_factor: self.moment_factor,
            strength: match self.strength {
                StrengthName::Pfc4 => BondStrength::Pfc4 {
                    normal_strength: self.normal_strength.unwrap_or(0.0),
                    shear_strength: self.shear_strength.unwrap_or(0.0),
                },
                StrengthName::Pfc5 => BondStrength::Pfc5 {
                    tensile_strength: self.tensile_strength.unwrap_or(0.0),
                    cohesion: self.cohesion.unwrap_or(0.0),
                    friction_angle_deg: self.friction_angle.unwrap_or(0.0),
                },
            },
        }
    }

    /// The standard deviations of the two strengths (0 where not given).
    pub fn scatter(&self) -> StrengthScatter {
        let sd = |v: Option<f64>| v.unwrap_or(0.0);
        match self.strength {
            StrengthName::Pfc4 => StrengthScatter {
                normal: sd(self.normal_strength_sd),
                shear: sd(self.shear_strength_sd),
            },
            StrengthName::Pfc5 => StrengthScatter {
                normal: sd(self.tensile_strength_sd),
                shear: sd(self.cohesion_sd),
            },
        }
    }
}

/// How a scene's bonds get their parameters.
pub struct BondRules {
    base: BondSection,
    seed: u64,
    /// The scene groups with a `bond` table, in the file's order: name and parameters.
    groups: Vec<(String, BondSection)>,
}

impl BondRules {
    /// The rules of `scene` (checked), `None` without `[bond]`.
    pub fn new(scene: &Scene) -> Option<Self> {
        let base = scene.bond.clone()?;
        let groups = scene
            .groups
            .iter()
            .filter_map(|g| Some((g.name.clone(), base.with(g.bond.as_ref()?))))
            .collect();
        Some(Self {
            base,
            seed: scene.simulation.seed,
            groups,
        })
    }

    /// The `[bond]` table.
    pub fn section(&self) -> &BondSection {
        &self.base
    }

    /// The own parameters of a bond between the balls of ids `ids` under `section`: `None`
    /// where they are the model's (the mean values of `[bond]`, without scatter).
    fn own(&self, section: &BondSection, ids: (u64, u64)) -> Option<BondModel> {
        let (sd, model) = (section.scatter(), section.model());
        if sd.is_none() && model == self.base.model() {
            return None;
        }
        Some(scattered(&model, &sd, self.seed, ids.0, ids.1))
    }

    /// Installs bonds within `bond.gap` on the pairs of `sim` that have none, among the balls of
    /// the group `group` of `members` alone when given (a stage's own selections before the
    /// scene's groups), each with its parameters by the scene's groups `scene`; returns the number
    /// of new bonds.
    pub fn install(
        &self,
        sim: &mut Simulation,
        group: Option<&str>,
        members: &[Members],
        scene: &[Members],
    ) -> Result<usize> {
        let index = crate::output::ball_index(sim);
        let n = sim.balls().len();
        let flags = |name: &str, members: &[Members]| -> Result<Vec<bool>> {
            let mut f = vec![false; n];
            for i in scene_members(name, members, &index)? {
                f[i] = true;
            }
            Ok(f)
        };
        let within = group.map(|g| flags(g, members)).transpose()?;
        // Each group's balls, the later groups first: the first that holds both balls decides.
        let mut rules = Vec::with_capacity(self.groups.len());
        for (name, section) in self.groups.iter().rev() {
            rules.push((flags(name, scene)?, section));
        }
        let ids = sim.balls().id.clone();
        let mut params = |a: usize, b: usize| {
            let section = rules
                .iter()
                .find(|(f, _)| f[a] && f[b])
                .map_or(&self.base, |r| r.1);
            self.own(section, (ids[a], ids[b]))
        };
        Ok(sim.install_bonds_with(self.base.gap, within.as_deref(), &mut params)?)
    }

    /// Gives the intact bonds between two of the balls of ids `group` the parameters of
    /// `[bond]` with `o`'s keys (a stage group's `bond` table); returns the number of bonds set.
    pub fn set(&self, sim: &mut Simulation, group: &[u64], o: &BondOverride) -> Result<usize> {
        let section = self.base.with(o);
        let index: HashMap<u64, usize> = crate::output::ball_index(sim);
        let mut flags = vec![false; sim.balls().len()];
        for i in group.iter().filter_map(|id| index.get(id)) {
            flags[*i] = true;
        }
        let ids = sim.balls().id.clone();
        let mut params = |a: usize, b: usize| self.own(&section, (ids[a], ids[b]));
        sim.set_bond_models(Some(&flags), &mut params)
            .context("setting the bonds' parameters")
    }
}

/// The strengths of the intact bonds of `sim` (`run.json`'s `intact_bond_strengths`): their
/// number, how many have parameters of their own, and for each of the two strengths (σ̄_c and
/// τ̄_c, or the tensile strength and c̄ under `pfc5`) the mean, the standard deviation, the least
/// and the greatest [Pa]; `null` without a bond model.
pub fn strength_summary(sim: &Simulation) -> serde_json::Value {
    let s = &sim.state;
    let Some(model) = &s.config.bond else {
        return serde_json::Value::Null;
    };
    let (mut normal, mut shear, mut own) = (Vec::new(), Vec::new(), 0);
    for c in s.contacts.iter().filter(|c| c.is_bonded()) {
        let m = s.bond_model_of(c).unwrap_or(model);
        own += usize::from(c.bond_model != soildem_engine::contacts::MODEL_BOND);
        let (n, t) = strengths(m);
        normal.push(n);
        shear.push(t);
    }
    let stats = |v: &[f64]| {
        let n = v.len() as f64;
        let mean = v.iter().sum::<f64>() / n;
        let var = v.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1.0).max(1.0);
        serde_json::json!({
            "mean": mean,
            "sd": var.sqrt(),
            "min": v.iter().copied().fold(f64::INFINITY, f64::min),
            "max": v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        })
    };
    let names = strength_names(sim);
    let mut out = serde_json::json!({ "bonds": normal.len(), "own_parameters": own });
    if !normal.is_empty() {
        out[names.0] = stats(&normal);
        out[names.1] = stats(&shear);
    }
    out
}

/// The names of a bond's two strengths in the outputs: `normal_strength` and `shear_strength`,
/// or `tensile_strength` and `cohesion` when `sim`'s bonds have the PFC5 form.
pub fn strength_names(sim: &Simulation) -> (&'static str, &'static str) {
    match sim.state.config.bond.map(|m| m.strength) {
        Some(BondStrength::Pfc5 { .. }) => ("tensile_strength", "cohesion"),
        _ => ("normal_strength", "shear_strength"),
    }
}
