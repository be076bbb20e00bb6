//! `[[stage]]` entries of a scene: a run in stages, as a PFC script's sequence of `cycle`s with
//! commands between them. Each stage lasts a number of steps or a duration, and at its start it
//! changes what the scene set: gravity, local damping, walls (velocity, servo on or off), balls
//! (through group entries) and bonds (installed on the pairs within `bond.gap` at that moment).
//!
//! All stages of a scene give `steps`, or all give `duration`: stage k then ends at the sum of the
//! first k lengths (a step count, or a time reached within half a step, as `simulation.duration`).
//! A stage's changes are made right after the step that ends the stage before it (stage 1's before
//! the first step), before any checkpoint of that step is saved. So whether a checkpoint holds a
//! stage's changes follows from its step and time alone, and a resumed run applies exactly the
//! stages the checkpoint has not.

use crate::groups::{GroupEntry, Members};
use crate::run_end::End;
use crate::scene::{three_opt, ServoEntry};
use anyhow::{bail, Context, Result};
use serde::{Deserialize, Serialize};
use soildem_engine::{DVec3, Simulation};

/// One `[[stage]]`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StageEntry {
    /// Name, unique among the stages.
    pub name: String,
    /// Length in steps (all stages give `steps`, or all give `duration`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steps: Option<u64>,
    /// Length in simulated time [s].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration: Option<f64>,
    /// New gravity g [m/s²] from the stage's start (default: as before).
    #[serde(
        deserialize_with = "three_opt",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub gravity: Option<[f64; 3]>,
    /// New local damping α, 0 ≤ α < 1 [-] (default: as before).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub local_damping: Option<f64>,
    /// Install bonds at the stage's start on every pair within `bond.gap` that has none (default
    /// false). When any stage does, the scene installs none at the start.
    #[serde(default)]
    pub install_bonds: bool,
    /// Wall changes.
    #[serde(default, rename = "wall", skip_serializing_if = "Vec::is_empty")]
    pub walls: Vec<StageWall>,
    /// Ball changes: a `[[group]]`'s name alone (its balls as chosen at the start), or a new
    /// selection by `ids` and ranges made at the stage's start.
    #[serde(default, rename = "group", skip_serializing_if = "Vec::is_empty")]
    pub groups: Vec<GroupEntry>,
}

/// One `[[stage.wall]]`: a change of a wall at a stage's start.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StageWall {
    /// The wall's id.
    pub id: u64,
    /// New velocity [m/s] (default: as before).
    #[serde(
        deserialize_with = "three_opt",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub velocity: Option<[f64; 3]>,
    /// A servo from the stage's start (replacing any).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub servo: Option<ServoEntry>,
    /// Stop the wall's servo: the wall keeps the velocity it is given (default false).
    #[serde(default)]
    pub stop_servo: bool,
}

/// The stages of a run and how far it is through them.
pub struct Plan {
    stages: Vec<StageEntry>,
    /// Where each stage ends (cumulative).
    ends: Vec<End>,
    /// Stages whose changes are made.
    applied: usize,
    /// (name, step, time) of each stage started in this leg of the run.
    pub started: Vec<(String, u64, f64)>,
}

impl Plan {
    /// The plan of `stages` (validated, not empty), none applied yet.
    pub fn new(stages: &[StageEntry]) -> Self {
        let (mut steps, mut time) = (0u64, 0.0f64);
        let ends = stages
            .iter()
            .map(|s| match (s.steps, s.duration) {
                (Some(n), _) => {
                    steps += n;
                    End::Steps(steps)
                }
                (None, d) => {
                    time += d.unwrap_or(0.0);
                    End::Duration(time)
                }
            })
            .collect();
        Self {
            stages: stages.to_vec(),
            ends,
            applied: 0,
            started: Vec::new(),
        }
    }

    /// The end of the whole run: the last stage's.
    pub fn end(&self) -> End {
        *self.ends.last().expect("validated: at least one stage")
    }

    /// Marks as made the changes a checkpoint at the state of `sim` holds: stage 1's, and those
    /// of every stage whose predecessor had ended.
    pub fn resumed(&mut self, sim: &Simulation) {
        self.applied = 1 + self.ends[..self.ends.len() - 1]
            .iter()
            .take_while(|e| e.done(sim))
            .count();
    }

    /// The changes of the stages made so far, in order: gravity and local damping (a resumed
    /// run compares the scene's settings, so changed, with the checkpoint's).
    pub fn settings(&self, gravity: &mut DVec3, damping: &mut f64) {
        for s in &self.stages[..self.applied] {
            if let Some(g) = s.gravity {
                *gravity = DVec3::from(g);
            }
            if let Some(a) = s.local_damping {
                *damping = a;
            }
        }
    }

    /// The end of the stage in progress (where the next chunk of steps must stop).
    pub fn stage_end(&self) -> End {
        self.ends[self.applied.max(1) - 1]
    }

    /// Makes the changes of every stage that is due (the first at the start; each later one once
    /// the stage before it has ended); `groups` are the scene's groups as chosen at the start,
    /// `bond_gap` its `bond.gap`. Returns the names of the stages started.
    pub fn advance(
        &mut self,
        sim: &mut Simulation,
        groups: &[Members],
        bond_gap: Option<f64>,
    ) -> Result<Vec<String>> {
        let mut names = Vec::new();
        while self.applied < self.stages.len()
            && (self.applied == 0 || self.ends[self.applied - 1].done(sim))
        {
            let s = &self.stages[self.applied];
            apply(s, sim, groups, bond_gap)
                .with_context(|| format!("stage `{}` (from step {})", s.name, sim.step_count()))?;
            self.started
                .push((s.name.clone(), sim.step_count(), sim.time()));
            names.push(s.name.clone());
            self.applied += 1;
        }
        Ok(names)
    }
}

/// The changes of stage `s`, made on `sim`.
fn apply(
    s: &StageEntry,
    sim: &mut Simulation,
    groups: &[Members],
    bond_gap: Option<f64>,
) -> Result<()> {
    if let Some(g) = s.gravity {
        sim.state.config.gravity = DVec3::from(g);
    }
    if let Some(a) = s.local_damping {
        sim.state.config.local_damping = a;
    }
    for w in &s.walls {
        let Some(i) = sim.walls().iter().position(|x| x.id == w.id) else {
            bail!("`wall` id {} is not a wall of the model", w.id);
        };
        let wall = &mut sim.walls_mut()[i];
        if let Some(v) = w.velocity {
            wall.velocity = DVec3::from(v);
        }
        if w.stop_servo {
            wall.servo = None;
        }
        if let Some(servo) = &w.servo {
            wall.servo = Some(crate::convert::servo(servo));
            soildem_engine::validate::validate_wall(wall)?;
        }
    }
    let mut index = None;
    for g in &s.groups {
        let chosen = if g.selects_nothing() {
            // A scene group: its balls as chosen at the start, less any removed since.
            let Some(m) = groups.iter().find(|m| m.name == g.name) else {
                bail!("`group` {:?} is not a [[group]] of the scene", g.name);
            };
            let index = index.get_or_insert_with(|| crate::output::ball_index(sim));
            m.ids
                .iter()
                .filter_map(|id| index.get(id).copied())
                .collect()
        } else {
            g.select(sim.balls())?
        };
        g.set(sim.balls_mut(), &chosen);
    }
    if s.install_bonds {
        let gap = bond_gap.context("`install_bonds` needs a [bond] table")?;
        sim.install_bonds(gap)?;
    }
    Ok(())
}

/// Checks the stages of a scene that has `walls` (ids), `groups` (names) and a `[bond]` table or
/// not (`bonds`); `length_given`: `simulation.steps` or `duration` is given (not allowed with
/// stages, whose lengths make the run's).
pub fn validate(
    stages: &[StageEntry],
    walls: &[(u64, bool)],
    groups: &[&str],
    bonds: bool,
    length_given: bool,
) -> Result<()> {
    if stages.is_empty() {
        return Ok(());
    }
    if length_given {
        bail!(
            "`simulation.steps` and `simulation.duration` are not used with [[stage]] entries: \
             the stages' `steps` or `duration` make the run's length"
        );
    }
    let by_steps = stages[0].steps.is_some();
    let mut names = std::collections::HashSet::new();
    for s in stages {
        let key = |k: &str| format!("stage `{}`: `{k}`", s.name);
        if s.name.trim().is_empty() {
            bail!(
                "invalid value for `stage.name`: {:?} (allowed: a non-empty name)",
                s.name
            );
        }
        if !names.insert(s.name.as_str()) {
            bail!("stage name `{}` is used by two [[stage]] entries", s.name);
        }
        match (s.steps, s.duration) {
            (Some(_), Some(_)) => bail!("stage `{}`: give `steps` or `duration`, not both", s.name),
            (None, None) => bail!("stage `{}`: missing key `steps` or `duration`", s.name),
            (Some(0), None) => bail!("{} = 0 (allowed: >= 1)", key("steps")),
            (None, Some(d)) if !(d.is_finite() && d > 0.0) => {
                bail!("{} = {d:?} (allowed: > 0 s)", key("duration"))
            }
            _ => {}
        }
        if s.steps.is_some() != by_steps {
            bail!(
                "stage `{}`: every stage gives `steps` or every stage gives `duration` (stage `{}` \
                 gives `{}`)",
                s.name,
                stages[0].name,
                if by_steps { "steps" } else { "duration" }
            );
        }
        if let Some(g) = s.gravity {
            if !g.iter().all(|x| x.is_finite()) {
                bail!("{} = {g:?} (allowed: finite vector)", key("gravity"));
            }
        }
        if let Some(a) = s.local_damping {
            if !(a.is_finite() && (0.0..1.0).contains(&a)) {
                bail!("{} = {a:?} (allowed: 0 <= alpha < 1)", key("local_damping"));
            }
        }
        if s.install_bonds && !bonds {
            bail!(
                "{} needs a [bond] table (the bond model and its gap)",
                key("install_bonds")
            );
        }
        for w in &s.walls {
            let wkey = |k: &str| format!("stage `{}`, wall {}: `{k}`", s.name, w.id);
            let Some(&(_, plane)) = walls.iter().find(|(id, _)| *id == w.id) else {
                bail!(
                    "stage `{}`: wall id {} is not a [[wall]] of the scene",
                    s.name,
                    w.id
                );
            };
            if let Some(v) = w.velocity {
                if !v.iter().all(|x| x.is_finite()) {
                    bail!("{} = {v:?} (allowed: finite vector)", wkey("velocity"));
                }
            }
            if w.stop_servo && w.servo.is_some() {
                bail!("{}: give `servo` or `stop_servo`, not both", wkey("servo"));
            }
            if let Some(servo) = &w.servo {
                crate::validate::check_servo(&wkey, servo, plane)?;
            }
        }
        for g in &s.groups {
            g.validate(false)
                .with_context(|| format!("stage `{}`", s.name))?;
            if g.selects_nothing() && !groups.contains(&g.name.as_str()) {
                bail!(
                    "stage `{}`: group `{}` gives no `ids` or ranges, so it must name a [[group]] \
                     of the scene",
                    s.name,
                    g.name
                );
            }
        }
    }
    Ok(())
}
