//! `[[stage]]` entries of a scene: a run in stages, as a PFC script's sequence of `cycle`s and
//! `solve`s with commands between them. Each stage lasts a number of steps, a duration, or until
//! the model is in equilibrium (the mean unbalanced-force ratio below a target, PFC's `solve
//! ratio`), and at its start it changes what the scene set: gravity, local damping, walls
//! (velocity, servo on or off), balls (through group entries) and bonds (installed on the pairs
//! within `bond.gap` at that moment). The running of the stages is [`crate::stage_plan`].

use crate::bond_rules::{BondOverride, BondRules};
use crate::groups::{GroupEntry, Members};
use crate::run_end::MAX_STEPS;
use crate::scene::{three_opt, ConventionName, ServoEntry, WallKind};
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
    /// Length: until the model is in equilibrium (or a step limit).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub until: Option<Until>,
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
    /// New ball–ball rolling friction coefficient μ_r ≥ 0 [-] from the stage's start (0: no
    /// rolling resistance; default: as before). Contacts that gain it start with unloaded
    /// rolling springs; contacts that lose it drop theirs.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rolling_friction: Option<f64>,
    /// Install bonds at the stage's start on every pair within `bond.gap` that has none (default
    /// false). When any stage does, the scene installs none at the start.
    #[serde(default)]
    pub install_bonds: bool,
    /// With `install_bonds`: only pairs whose two balls are in this group (default: `bond.group`,
    /// or every ball): a `[[group]]` of the scene (its balls as chosen at the start), or one this
    /// stage selects with `ids` or ranges (chosen at the stage's start, in the order of its
    /// groups).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bond_group: Option<String>,
    /// Changes to the periodic cell: strain rates, its servo, simple shear.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub periodic: Option<crate::stage_cell::StagePeriodic>,
    /// Wall changes.
    #[serde(default, rename = "wall", skip_serializing_if = "Vec::is_empty")]
    pub walls: Vec<StageWall>,
    /// Ball changes: a `[[group]]`'s name alone (its balls as chosen at the start), or a new
    /// selection by `ids` and ranges made at the stage's start.
    #[serde(default, rename = "group", skip_serializing_if = "Vec::is_empty")]
    pub groups: Vec<GroupEntry>,
}

/// `stage.until`: a stage that runs until the mean unbalanced-force ratio
/// ([`Simulation::unbalanced_ratio`]) is below `ratio`, looked at every `check_every` steps of the
/// stage, or for `max_steps` steps at most (then the run goes on, with a warning).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Until {
    /// Target mean unbalanced-force ratio, > 0 [-] (PFC's default for `model solve`: 1e-5).
    pub ratio: f64,
    /// Steps between two looks at the ratio, ≥ 1 (default 100).
    #[serde(default = "default_check_every")]
    pub check_every: u64,
    /// The most steps the stage runs, ≥ 1.
    pub max_steps: u64,
}

fn default_check_every() -> u64 {
    100
}

/// How long a stage lasts (exactly one of `steps`, `duration`, `until`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Length {
    /// This many steps.
    Steps(u64),
    /// This much simulated time [s], reached within half a step.
    Duration(f64),
    /// Until equilibrium.
    Until(Until),
}

impl StageEntry {
    /// The stage's length (validated: exactly one is given).
    pub fn length(&self) -> Length {
        match (self.steps, self.duration, self.until) {
            (Some(n), _, _) => Length::Steps(n),
            (None, Some(d), _) => Length::Duration(d),
            (None, None, Some(u)) => Length::Until(u),
            (None, None, None) => unreachable!("stage length is validated"),
        }
    }
}

/// One `[[stage.wall]]`: a change of a wall at a stage's start.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StageWall {
    /// The wall's id.
    pub id: u64,
    /// New velocity [m/s] (default: as before); while a servo acts, only its components in the
    /// wall's plane are used.
    #[serde(
        deserialize_with = "three_opt",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub velocity: Option<[f64; 3]>,
    /// New angular velocity about the wall's pivot [rad/s] (default: as before).
    #[serde(
        deserialize_with = "three_opt",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub angular_velocity: Option<[f64; 3]>,
    /// A servo from the stage's start (replacing any).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub servo: Option<ServoEntry>,
    /// Stop the wall's servo (default false); `velocity` must then be given: the wall's velocity
    /// from then on.
    #[serde(default)]
    pub stop_servo: bool,
    /// New load on a wall with mass [N] (default: as before), e.g. a dead weight put on at the
    /// stage's start.
    #[serde(
        deserialize_with = "three_opt",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub applied_force: Option<[f64; 3]>,
    /// New moment about a free wall's spin axis [N·m] (default: as before), e.g. a drive torque
    /// put on at the stage's start.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub applied_moment: Option<f64>,
}

/// Checks the stages of a scene that has `walls` (ids and kinds), `groups` (names) and a `[bond]` table or
/// not (`bonds`); `length_given`: `simulation.steps` or `duration` is given (not allowed with
/// stages, whose lengths make the run's); `convention`: the scene's (which of the balls' own
/// stiffnesses its groups may set).
pub fn validate(
    stages: &[StageEntry],
    walls: &[(u64, WallKind, bool, bool)],
    groups: &[&str],
    bonds: bool,
    length_given: bool,
    convention: ConventionName,
    periodic: Option<soildem_engine::Periodic>,
) -> Result<()> {
    if stages.is_empty() {
        return Ok(());
    }
    // The cell as the stages change it, in turn.
    let mut cell = periodic;
    for s in stages {
        if let Some(sp) = &s.periodic {
            sp.apply_to(&mut cell, &s.name)?;
        }
    }
    if length_given {
        bail!(
            "`simulation.steps` and `simulation.duration` are not used with [[stage]] entries: \
             the stages' `steps` or `duration` make the run's length"
        );
    }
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
        match (s.steps, s.duration, s.until) {
            (Some(n), None, None) if n == 0 || n > MAX_STEPS => bail!(
                "{} = {n} (allowed: 1 to {:e})",
                key("steps"),
                MAX_STEPS as f64
            ),
            (None, Some(d), None) if !(d.is_finite() && d > 0.0) => {
                bail!("{} = {d:?} (allowed: > 0 s)", key("duration"))
            }
            (None, None, Some(u)) => {
                if !(u.ratio.is_finite() && u.ratio > 0.0) {
                    bail!("{} = {:?} (allowed: > 0)", key("until.ratio"), u.ratio);
                }
                if u.check_every == 0 {
                    bail!("{} = 0 (allowed: >= 1 steps)", key("until.check_every"));
                }
                if u.max_steps == 0 || u.max_steps > MAX_STEPS {
                    bail!(
                        "{} = {} (allowed: 1 to {:e} steps)",
                        key("until.max_steps"),
                        u.max_steps,
                        MAX_STEPS as f64
                    );
                }
            }
            (Some(_), None, None) | (None, Some(_), None) => {}
            (None, None, None) => bail!(
                "stage `{}`: missing key `steps`, `duration` or `until` (its length)",
                s.name
            ),
            _ => bail!(
                "stage `{}`: give one of `steps`, `duration` and `until`, not more",
                s.name
            ),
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
        if let Some(mu) = s.rolling_friction {
            if !(mu.is_finite() && mu >= 0.0) {
                bail!("{} = {mu:?} (allowed: >= 0)", key("rolling_friction"));
            }
        }
        if s.install_bonds && !bonds {
            bail!(
                "{} needs a [bond] table (the bond model and its gap)",
                key("install_bonds")
            );
        }
        if let Some(g) = &s.bond_group {
            if !s.install_bonds {
                bail!("{} needs `install_bonds = true`", key("bond_group"));
            }
            // A scene group, or a selection of this stage's own.
            let mut names = groups.to_vec();
            names.extend(s.groups.iter().map(|g| g.name.as_str()));
            crate::groups::check_group_name(&key("bond_group"), g, &names)?;
        }
        for w in &s.walls {
            let wkey = |k: &str| format!("stage `{}`, wall {}: `{k}`", s.name, w.id);
            let Some(&(_, kind, mass, spin)) = walls.iter().find(|(id, ..)| *id == w.id) else {
                bail!(
                    "stage `{}`: wall id {} is not a [[wall]] of the scene",
                    s.name,
                    w.id
                );
            };
            for (k, v) in [
                ("velocity", w.velocity),
                ("angular_velocity", w.angular_velocity),
                ("applied_force", w.applied_force),
            ] {
                if let Some(v) = v.filter(|v| !v.iter().all(|x| x.is_finite())) {
                    bail!("{} = {v:?} (allowed: finite vector)", wkey(k));
                }
            }
            if w.applied_force.is_some() && !mass {
                bail!("{} is only for a wall with `mass`", wkey("applied_force"));
            }
            if let Some(t) = w.applied_moment {
                if !spin {
                    bail!(
                        "{} is only for a wall with `spin_axis` (free to turn)",
                        wkey("applied_moment")
                    );
                }
                if !t.is_finite() {
                    bail!("{} = {t:?} (allowed: finite)", wkey("applied_moment"));
                }
            }
            if w.servo.is_some() && mass {
                bail!(
                    "{}: a wall with `mass` is moved by its forces, not by a servo",
                    wkey("servo")
                );
            }
            if w.stop_servo && w.servo.is_some() {
                bail!("{}: give `servo` or `stop_servo`, not both", wkey("servo"));
            }
            if w.stop_servo && w.velocity.is_none() {
                bail!(
                    "{} is missing: with `stop_servo` the wall's velocity from then on must be \
                     given ([0.0, 0.0, 0.0] holds it where the servo left it)",
                    wkey("velocity")
                );
            }
            if let Some(servo) = &w.servo {
                crate::validate::check_servo(&wkey, servo, kind)?;
            }
        }
        for g in &s.groups {
            g.validate(false, convention)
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

/// The changes of stage `s`, made on `sim`.
pub fn apply(
    s: &StageEntry,
    sim: &mut Simulation,
    groups: &[Members],
    bond: Option<&BondRules>,
    own_rolling: bool,
) -> Result<()> {
    if let Some(g) = s.gravity {
        sim.state.config.gravity = DVec3::from(g);
    }
    if let Some(a) = s.local_damping {
        sim.state.config.local_damping = a;
    }
    if let Some(sp) = &s.periodic {
        sp.apply_to(&mut sim.state.config.periodic, &s.name)?;
    }
    if let Some(mu) = s.rolling_friction {
        sim.state.config.rolling = crate::convert::rolling_model(mu, own_rolling);
        // The rolling springs stiffen the balls' rotation: the timestep again.
        sim.refresh()?;
    }
    for w in &s.walls {
        // Every engine wall of the entry (a mesh's facets share its id).
        let mine: Vec<usize> = (0..sim.walls().len())
            .filter(|&i| sim.walls()[i].id == w.id)
            .collect();
        if mine.is_empty() {
            bail!("`wall` id {} is not a wall of the model", w.id);
        }
        // A mesh's facets share one servo.
        let group = (mine.len() > 1).then(|| crate::convert::mesh_servo_group(w.id));
        for i in mine {
            apply_wall(s, w, &mut sim.walls_mut()[i], group)?;
        }
    }
    if s.walls.iter().any(|w| w.servo.is_some()) {
        soildem_engine::validate::validate_servo_groups(sim.walls())?;
    }
    let mut index = None;
    // This stage's own selections, as they were made (a `bond_group` may name one).
    let mut selected = Vec::new();
    // The groups' `bond` tables: their balls' ids and the keys to set.
    let mut set_bonds: Vec<(Vec<u64>, BondOverride)> = Vec::new();
    for g in &s.groups {
        let chosen = if g.selects_nothing() {
            let index = index.get_or_insert_with(|| crate::output::ball_index(sim));
            crate::groups::scene_members(&g.name, groups, index)?
        } else {
            g.select(sim.balls())?
        };
        if !g.selects_nothing() && !g.delete {
            let ids = chosen.iter().map(|&i| sim.balls().id[i]).collect();
            selected.push(Members {
                name: g.name.clone(),
                ids,
            });
        }
        if g.delete {
            let keep = g.keep_all_but(sim.balls().len(), &chosen)?;
            sim.retain_balls(&keep)
                .with_context(|| format!("stage `{}`: group `{}`: delete", s.name, g.name))?;
            // The balls after them have moved down.
            index = None;
            continue;
        }
        crate::clumps::check_stage_group(sim, g, &chosen)?;
        g.set(sim.balls_mut(), &chosen);
        if let Some(o) = &g.bond {
            set_bonds.push((
                chosen.iter().map(|&i| sim.balls().id[i]).collect(),
                o.clone(),
            ));
        }
        // The contacts already formed take the new coefficients and stiffnesses too.
        if g.friction.is_some() {
            sim.refresh_friction()?;
        }
        if g.kn.is_some() || g.ks.is_some() || g.emod.is_some() {
            sim.refresh_stiffness()?;
        }
        if g.radius_factor.is_some() {
            // New sizes: the contacts (their overlaps checked) and the timestep afresh.
            sim.refresh().with_context(|| {
                format!("stage `{}`: group `{}`: radius_factor", s.name, g.name)
            })?;
        }
    }
    if s.install_bonds {
        let bond = bond.context("`install_bonds` needs a [bond] table")?;
        let group = s.bond_group.as_ref().or(bond.section().group.as_ref());
        selected.extend_from_slice(groups);
        bond.install(sim, group.map(|g| g.as_str()), &selected, groups)?;
    }
    // The groups' bond parameters, on the bonds among their balls as the stage's start left them.
    for (ids, o) in &set_bonds {
        let bond = bond.context("a group's `bond` needs a [bond] table")?;
        bond.set(sim, ids, o)?;
    }
    Ok(())
}

/// A `[[stage.wall]]` entry `w` of stage `s` applied to one engine wall, `wall`; a new servo
/// shares `group` (a mesh's).
fn apply_wall(
    s: &StageEntry,
    w: &StageWall,
    wall: &mut soildem_engine::Wall,
    group: Option<u64>,
) -> Result<()> {
    if let Some(v) = w.velocity {
        wall.velocity = DVec3::from(v);
    }
    if let Some(v) = w.angular_velocity {
        wall.angular_velocity = DVec3::from(v);
    }
    if w.stop_servo {
        wall.servo = None;
    }
    if let Some(servo) = &w.servo {
        wall.servo = Some(soildem_engine::Servo {
            group,
            ..crate::convert::servo(servo)
        });
        soildem_engine::validate::validate_wall(wall)?;
    }
    if let Some(f) = w.applied_force {
        let Some(body) = &mut wall.body else {
            bail!(
                "stage `{}`, wall {}: `applied_force` is only for a wall with `mass`",
                s.name,
                w.id
            );
        };
        body.applied_force = DVec3::from(f);
    }
    if let Some(t) = w.applied_moment {
        match &mut wall.body {
            Some(body) if body.spin_axis.is_some() => body.applied_moment = t,
            _ => bail!(
                "stage `{}`, wall {}: `applied_moment` is only for a wall with `spin_axis`",
                s.name,
                w.id
            ),
        }
    }
    Ok(())
}
