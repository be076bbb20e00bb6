//! `[[group]]` entries of a scene: named sets of balls chosen by id and by the ranges their centres
//! lie in (PFC's `range`, LIGGGHTS's `region` + `group`), whose velocities, fixity, applied force,
//! friction and (under `ball_series`) stiffnesses they set or which they delete, which `bond.group`
//! can bond alone, and whose rows `output.history` can ask for.
//!
//! A group selects the balls of the model (the `[[ball]]` entries and the packing) whose id is in
//! `ids` (when given) and whose centre lies in every range given (`x`, `y`, `z`: closed intervals
//! [m]; `cylinder`, `sphere`: within or beyond a distance of a line or a point), as the model
//! stands at the start. Groups are applied in the order of the file, each setting
//! only the keys it gives, so a later group overrides an earlier one on the balls they share.

use crate::bond_rules::BondOverride;
use crate::scene::{three_opt, ConventionName};
use anyhow::{bail, Result};
use serde::{Deserialize, Serialize};
use soildem_engine::{Balls, DVec3, FIX_ROTATION, FIX_TRANSLATION};
use std::collections::{HashMap, HashSet};

/// One `[[group]]`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct GroupEntry {
    /// Name, unique among the groups (not `all` or `none`, the other values of
    /// `output.history`).
    pub name: String,
    /// The balls of these ids (default: any id).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ids: Option<Vec<u64>>,
    /// Centres with x_min ≤ x ≤ x_max, `[x_min, x_max]` [m] (default: any x).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub x: Option<[f64; 2]>,
    /// Centres with y_min ≤ y ≤ y_max [m] (default: any y).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub y: Option<[f64; 2]>,
    /// Centres with z_min ≤ z ≤ z_max [m] (default: any z).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub z: Option<[f64; 2]>,
    /// Centres within (or, with `inside = false`, beyond) a distance of a line (default: any).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cylinder: Option<CylinderRange>,
    /// Centres within (or beyond) a distance of a point (default: any).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sphere: Option<SphereRange>,
    /// Sets the velocity [m/s] (default: left as it is).
    #[serde(
        deserialize_with = "three_opt",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub velocity: Option<[f64; 3]>,
    /// Sets the angular velocity [rad/s] (default: left as it is).
    #[serde(
        deserialize_with = "three_opt",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub angular_velocity: Option<[f64; 3]>,
    /// Holds (true) or frees (false) both the velocity and the angular velocity (default: left
    /// as they are).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fixed: Option<bool>,
    /// Holds or frees the velocity alone (default: the value of `fixed`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fix_translation: Option<bool>,
    /// Holds or frees the angular velocity alone (default: the value of `fixed`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fix_rotation: Option<bool>,
    /// Sets the constant external force on each ball [N] (default: left as it is).
    #[serde(
        deserialize_with = "three_opt",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub applied_force: Option<[f64; 3]>,
    /// Sets the balls' own friction coefficient μ_b ≥ 0 [-] (default: left as it is; a ball
    /// without one takes `contact.friction`). A ball–ball contact takes the smaller of its balls'
    /// (PFC4), a ball–wall contact under `ball_series` the smaller of the ball's and the wall's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction: Option<f64>,
    /// Sets the balls' own rolling friction coefficient μ_r ≥ 0 [-] (default: left as it is; a
    /// ball without one takes `contact.rolling_friction`, which must then be given). A ball–ball
    /// contact takes the smaller of its balls'; a ball–wall contact the wall's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rolling_friction: Option<f64>,
    /// Sets the balls' own normal stiffness k_n ≥ 0 [N/m] (PFC4's ball `kn`; only with
    /// `contact.convention = "ball_series"`; default: left as it is, a ball without one takes
    /// `contact.kn`). A contact puts its two balls' values, or the ball's and the wall's, in
    /// series.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kn: Option<f64>,
    /// Sets the balls' own shear stiffness k_s ≥ 0 [N/m] (PFC4's ball `ks`), as `kn`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ks: Option<f64>,
    /// Sets the balls' own modulus E > 0 [Pa] (only with `contact.convention = "deformability"`;
    /// default: left as it is, a ball without one takes `contact.emod`). A contact is its two
    /// balls' halves in series, k_n = π min(R)²/(R_A/E_A + R_B/E_B).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub emod: Option<f64>,
    /// Multiplies the balls' radii by f, 0 < f ≤ 10 [-], keeping their density (mass and moment
    /// of inertia follow; PFC's `ball attribute radius multiply`; default: left as they are). A
    /// loose pack (`[[generate]]`) grows towards a target porosity, a stage at a time, as the
    /// lab's radius expansion does; the contacts and the timestep are taken afresh. Not for
    /// clump members.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius_factor: Option<f64>,
    /// Deletes the balls, with their contacts and bonds (PFC's `ball delete range`: a pack
    /// trimmed to its specimen), instead of setting anything (default false). Their energy is
    /// booked in `energy.csv`'s `removed`.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub delete: bool,
    /// `[bond]`'s parameters to set for the bonds between two of the balls (default: none):
    /// every bond installed between them, for a scene group; the intact bonds at the stage's
    /// start, for a stage group (see [`crate::bond_rules`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bond: Option<BondOverride>,
}

/// A group's `cylinder` range: the centres whose distance from the line through `center` along
/// `axis` is at most `radius` (`inside`, the default) or more than it (a specimen cut round by
/// deleting the balls outside it).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CylinderRange {
    /// A point of the axis [m].
    #[serde(deserialize_with = "crate::scene::three")]
    pub center: [f64; 3],
    /// Direction of the axis (non-zero; any length) [-].
    #[serde(deserialize_with = "crate::scene::three")]
    pub axis: [f64; 3],
    /// Radius [m].
    pub radius: f64,
    /// The centres inside (true, default) or outside.
    #[serde(default = "yes")]
    pub inside: bool,
}

/// A group's `sphere` range: the centres within `radius` of `center` (`inside`, the default) or
/// beyond it.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SphereRange {
    /// Centre [m].
    #[serde(deserialize_with = "crate::scene::three")]
    pub center: [f64; 3],
    /// Radius [m].
    pub radius: f64,
    /// The centres inside (true, default) or outside.
    #[serde(default = "yes")]
    pub inside: bool,
}

fn yes() -> bool {
    true
}

impl GroupEntry {
    fn key(&self, k: &str) -> String {
        format!("group `{}`: `{k}`", self.name)
    }

    /// Checks the entry's own values (the balls it selects are checked by [`apply`]); without
    /// `selection` (a stage's entry that names a group) it may select nothing of its own;
    /// `convention`: the scene's, which says which of the balls' own stiffnesses it reads.
    pub fn validate(&self, selection: bool, convention: ConventionName) -> Result<()> {
        if self.name.trim().is_empty() || self.name == "all" || self.name == "none" {
            bail!(
                "invalid value for `group.name`: {:?} (allowed: a non-empty name other than \
                 \"all\" and \"none\", which `output.history` reads as all balls and none)",
                self.name
            );
        }
        if selection && self.selects_nothing() {
            bail!(
                "group `{}` selects nothing: give `ids` and/or ranges `x`, `y`, `z` = [min, max] \
                 (m), `cylinder` or `sphere`",
                self.name
            );
        }
        let finite = |v: &[f64; 3]| v.iter().all(|x| x.is_finite());
        let radius = |k: &str, r: f64| -> Result<()> {
            if !(r.is_finite() && r > 0.0) {
                bail!("{} = {r:?} (allowed: > 0 m)", self.key(k));
            }
            Ok(())
        };
        if let Some(c) = &self.cylinder {
            if !finite(&c.center) {
                bail!(
                    "{} = {:?} (allowed: finite)",
                    self.key("cylinder.center"),
                    c.center
                );
            }
            if !finite(&c.axis) || c.axis.iter().all(|x| *x == 0.0) {
                bail!(
                    "{} = {:?} (allowed: finite non-zero vector)",
                    self.key("cylinder.axis"),
                    c.axis
                );
            }
            radius("cylinder.radius", c.radius)?;
        }
        if let Some(s) = &self.sphere {
            if !finite(&s.center) {
                bail!(
                    "{} = {:?} (allowed: finite)",
                    self.key("sphere.center"),
                    s.center
                );
            }
            radius("sphere.radius", s.radius)?;
        }
        for (k, r) in [("x", self.x), ("y", self.y), ("z", self.z)] {
            if let Some([lo, hi]) = r {
                if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                    bail!(
                        "{} = [{lo:?}, {hi:?}] (allowed: finite [min, max] with min <= max, m)",
                        self.key(k)
                    );
                }
            }
        }
        let own = [self.friction, self.kn, self.ks, self.emod];
        check_own(&|k| self.key(k), own, convention)?;
        check_rolling(&|k| self.key(k), self.rolling_friction)?;
        if let Some(f) = self.radius_factor.filter(|f| !(*f > 0.0 && *f <= 10.0)) {
            bail!(
                "{} = {f:?} (allowed: 0 < f <= 10)",
                self.key("radius_factor")
            );
        }
        if self.delete {
            let settings = [
                ("velocity", self.velocity.is_some()),
                ("angular_velocity", self.angular_velocity.is_some()),
                ("fixed", self.fixed.is_some()),
                ("fix_translation", self.fix_translation.is_some()),
                ("fix_rotation", self.fix_rotation.is_some()),
                ("applied_force", self.applied_force.is_some()),
                ("friction", self.friction.is_some()),
                ("rolling_friction", self.rolling_friction.is_some()),
                ("kn", self.kn.is_some()),
                ("ks", self.ks.is_some()),
                ("emod", self.emod.is_some()),
                ("radius_factor", self.radius_factor.is_some()),
                ("bond", self.bond.is_some()),
            ];
            if let Some((k, _)) = settings.iter().find(|(_, given)| *given) {
                bail!(
                    "{} is given with `delete = true`, which removes the balls: give no other setting",
                    self.key(k)
                );
            }
        }
        for (k, v) in [
            ("velocity", self.velocity),
            ("angular_velocity", self.angular_velocity),
            ("applied_force", self.applied_force),
        ] {
            if let Some(v) = v {
                if !v.iter().all(|x| x.is_finite()) {
                    bail!("{} = {v:?} (allowed: finite vector)", self.key(k));
                }
            }
        }
        Ok(())
    }

    /// True when the ball of id `id` centred at `x` belongs to the group (`ids`: the entry's
    /// `ids` as a set).
    fn selects(&self, ids: Option<&HashSet<u64>>, id: u64, x: DVec3) -> bool {
        let within = |r: Option<[f64; 2]>, v: f64| r.is_none_or(|[lo, hi]| lo <= v && v <= hi);
        let in_cylinder = |c: &CylinderRange| {
            let (a, r) = (DVec3::from(c.axis).normalize(), x - DVec3::from(c.center));
            ((r - r.dot(a) * a).length() <= c.radius) == c.inside
        };
        let in_sphere =
            |s: &SphereRange| (x.distance(DVec3::from(s.center)) <= s.radius) == s.inside;
        ids.is_none_or(|ids| ids.contains(&id))
            && within(self.x, x.x)
            && within(self.y, x.y)
            && within(self.z, x.z)
            && self.cylinder.as_ref().is_none_or(in_cylinder)
            && self.sphere.as_ref().is_none_or(in_sphere)
    }
}

/// The indices in `index` (ball id → index) of the balls of the scene group `name`, as chosen at
/// the start (`groups`), less any removed since.
pub fn scene_members(
    name: &str,
    groups: &[Members],
    index: &HashMap<u64, usize>,
) -> Result<Vec<usize>> {
    let Some(m) = groups.iter().find(|m| m.name == name) else {
        bail!("`group` {name:?} is not a [[group]] of the scene");
    };
    Ok(m.ids
        .iter()
        .filter_map(|id| index.get(id).copied())
        .collect())
}

/// Checks that the group named `name` by the key `key` is one of the scene's `groups`.
pub fn check_group_name(key: &str, name: &str, groups: &[&str]) -> Result<()> {
    if groups.contains(&name) {
        return Ok(());
    }
    bail!(
        "{key} = {name:?} (allowed: the name of a [[group]]{})",
        if groups.is_empty() {
            String::new()
        } else {
            format!(": {}", groups.join(", "))
        }
    )
}

/// Checks a ball's own `friction`, `kn`, `ks` and `emod` as a scene entry gives them (`key` names
/// the entry's key) under the scene's `convention`: `kn` and `ks` only under `ball_series`, `emod`
/// only under `deformability`, the conventions that read them.
pub fn check_own(
    key: &dyn Fn(&str) -> String,
    own: [Option<f64>; 4],
    convention: ConventionName,
) -> Result<()> {
    let [friction, kn, ks, emod] = own;
    let series = convention == ConventionName::BallSeries;
    if let Some(e) = emod {
        if convention != ConventionName::Deformability {
            bail!(
                "{} = {e:?} (allowed: only with contact.convention = \"deformability\", where \
                 each ball may bring its own modulus)",
                key("emod")
            );
        }
        if !(e.is_finite() && e > 0.0) {
            bail!("{} = {e:?} (allowed: > 0 Pa)", key("emod"));
        }
    }
    if let Some(mu) = friction {
        if !(mu.is_finite() && mu >= 0.0) {
            bail!("{} = {mu:?} (allowed: >= 0)", key("friction"));
        }
    }
    for (k, v) in [("kn", kn), ("ks", ks)] {
        let Some(v) = v else { continue };
        if !series {
            bail!(
                "{} = {v:?} (allowed: only with contact.convention = \"ball_series\", where \
                 each ball brings its own stiffness; the other conventions set one for all)",
                key(k)
            );
        }
        if !(v.is_finite() && v >= 0.0) {
            bail!("{} = {v:?} (allowed: >= 0 N/m)", key(k));
        }
    }
    Ok(())
}

/// Checks a ball's own `rolling_friction` as a scene entry gives it (`key` names the entry's key).
pub fn check_rolling(key: &dyn Fn(&str) -> String, mu: Option<f64>) -> Result<()> {
    match mu {
        Some(mu) if !(mu.is_finite() && mu >= 0.0) => {
            bail!("{} = {mu:?} (allowed: >= 0)", key("rolling_friction"))
        }
        _ => Ok(()),
    }
}

/// The balls one group selected: its name and their ids, in the model's order.
#[derive(Debug, Clone, PartialEq)]
pub struct Members {
    /// The group's name.
    pub name: String,
    /// The ids of its balls.
    pub ids: Vec<u64>,
}

/// Selects each group's balls in `balls` and applies its settings, in order; a group that selects
/// no ball, or lists an id the model does not hold, is an error (a range that misses the pack is
/// far more often a mistake than an intent).
pub fn apply(groups: &[GroupEntry], balls: &mut Balls) -> Result<Vec<Members>> {
    let mut out = Vec::with_capacity(groups.len());
    for g in groups {
        let chosen = g.select(balls)?;
        out.push(Members {
            name: g.name.clone(),
            ids: chosen.iter().map(|&i| balls.id[i]).collect(),
        });
        if g.delete {
            balls.retain_indices(&g.keep_all_but(balls.len(), &chosen)?);
        } else {
            g.set(balls, &chosen);
        }
    }
    Ok(out)
}

impl GroupEntry {
    /// True when the entry gives no selection of its own (`ids`, `x`, `y`, `z`, `cylinder`,
    /// `sphere`): in a stage, it then names a `[[group]]` of the scene, whose balls were chosen
    /// at the start.
    pub fn selects_nothing(&self) -> bool {
        self.ids.is_none()
            && self.x.is_none()
            && self.y.is_none()
            && self.z.is_none()
            && self.cylinder.is_none()
            && self.sphere.is_none()
    }

    /// The indices of the balls of `balls` the entry selects (see [`apply`] for the errors).
    pub fn select(&self, balls: &Balls) -> Result<Vec<usize>> {
        let ids: Option<HashSet<u64>> = self.ids.as_ref().map(|v| v.iter().copied().collect());
        if let Some(listed) = &self.ids {
            let model: HashSet<u64> = balls.id.iter().copied().collect();
            if let Some(id) = listed.iter().find(|id| !model.contains(id)) {
                bail!(
                    "{} lists ball id {id}, which is not in the model",
                    self.key("ids")
                );
            }
        }
        let chosen: Vec<usize> = (0..balls.len())
            .filter(|&i| self.selects(ids.as_ref(), balls.id[i], balls.position[i]))
            .collect();
        if chosen.is_empty() {
            bail!(
                "group `{}` selects no ball: no centre lies in its ranges{}",
                self.name,
                extent(balls)
            );
        }
        Ok(chosen)
    }

    /// One flag a ball of a model of `n` balls: false for the `chosen` ones (deleted), true for
    /// the rest; an error when none would be left.
    pub fn keep_all_but(&self, n: usize, chosen: &[usize]) -> Result<Vec<bool>> {
        let mut keep = vec![true; n];
        for &i in chosen {
            keep[i] = false;
        }
        if !keep.contains(&true) {
            bail!(
                "group `{}`: `delete = true` would remove every ball of the model",
                self.name
            );
        }
        Ok(keep)
    }

    /// Applies the entry's settings to the balls of indices `chosen`.
    pub fn set(&self, balls: &mut Balls, chosen: &[usize]) {
        let set = |fixity: &mut u8, bit: u8, on: Option<bool>| match on {
            Some(true) => *fixity |= bit,
            Some(false) => *fixity &= !bit,
            None => {}
        };
        for &i in chosen {
            if let Some(v) = self.velocity {
                balls.velocity[i] = DVec3::from(v);
            }
            if let Some(w) = self.angular_velocity {
                balls.angular_velocity[i] = DVec3::from(w);
            }
            if let Some(f) = self.applied_force {
                balls.applied_force[i] = DVec3::from(f);
            }
            if let Some(mu) = self.friction {
                balls.friction[i] = mu;
            }
            if let Some(mu) = self.rolling_friction {
                balls.rolling_friction[i] = mu;
            }
            if let Some(k) = self.kn {
                balls.kn[i] = k;
            }
            if let Some(k) = self.ks {
                balls.ks[i] = k;
            }
            if let Some(e) = self.emod {
                balls.emod[i] = e;
            }
            if let Some(f) = self.radius_factor {
                balls.set_radius(i, balls.radius[i] * f);
            }
            let fixity = &mut balls.fixity[i];
            set(fixity, FIX_TRANSLATION, self.fix_translation.or(self.fixed));
            set(fixity, FIX_ROTATION, self.fix_rotation.or(self.fixed));
        }
    }
}

/// " (the balls' centres span x [a, b], y [..], z [..] m)", for the message of an empty group.
fn extent(balls: &Balls) -> String {
    if balls.is_empty() {
        return " (the model has no balls)".into();
    }
    let (lo, hi) = balls.position.iter().fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(lo, hi), &p| (lo.min(p), hi.max(p)),
    );
    format!(
        " (the balls' centres span x [{:e}, {:e}], y [{:e}, {:e}], z [{:e}, {:e}] m)",
        lo.x, hi.x, lo.y, hi.y, lo.z, hi.z
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn balls() -> Balls {
        let mut b = Balls::new();
        for (id, z) in [(1, 0.0), (2, 0.01), (3, 0.02), (4, 0.03)] {
            b.push(id, DVec3::new(0.0, 0.0, z), 0.005, 2600.0);
        }
        b
    }

    fn group(text: &str) -> GroupEntry {
        toml::from_str(&format!("name = \"g\"\n{text}")).unwrap()
    }

    #[test]
    fn ranges_and_ids_intersect_and_later_groups_override() {
        let mut b = balls();
        let base = group("z = [-1.0, 0.015]\nfixed = true\nvelocity = [0.0, 0.0, 0.0]");
        let mut top = group("z = [0.015, 1.0]\nids = [3]\nvelocity = [0.0, 0.0, -0.01]");
        top.name = "top".into();
        let mut free = group("ids = [2]\nfix_rotation = false");
        free.name = "free".into();
        let m = apply(&[base, top, free], &mut b).unwrap();
        assert_eq!(m[0].ids, [1, 2]);
        assert_eq!(m[1].ids, [3]);
        assert_eq!(b.fixity[0], FIX_TRANSLATION | FIX_ROTATION);
        assert_eq!(b.fixity[1], FIX_TRANSLATION);
        assert_eq!(b.velocity[2], DVec3::new(0.0, 0.0, -0.01));
        assert_eq!((b.fixity[2], b.fixity[3]), (0, 0));
    }

    #[test]
    fn a_radius_factor_grows_the_balls_at_their_density() {
        let mut b = balls();
        let (m0, i0) = (b.mass[1], b.inertia[1]);
        apply(&[group("ids = [2, 3]\nradius_factor = 1.1")], &mut b).unwrap();
        assert_eq!(b.radius[..], [0.005, 0.005 * 1.1, 0.005 * 1.1, 0.005]);
        assert!((b.mass[1] / m0 - 1.1f64.powi(3)).abs() < 1e-12);
        assert!((b.inertia[1] / i0 - 1.1f64.powi(5)).abs() < 1e-12);
        assert_eq!(b.mass[0], m0);
        for bad in ["0.0", "-1.0", "11.0", "nan"] {
            let g = group(&format!("ids = [2]\nradius_factor = {bad}"));
            let e = g
                .validate(true, ConventionName::Contact)
                .unwrap_err()
                .to_string();
            assert!(e.contains("group `g`: `radius_factor`"), "{e}");
        }
    }

    #[test]
    fn bad_groups_are_named() {
        let err = |g: GroupEntry| {
            g.validate(true, ConventionName::BallSeries)
                .and_then(|_| apply(&[g], &mut balls()).map(|_| ()))
                .unwrap_err()
                .to_string()
        };
        let e = err(group("z = [0.5, 1.0]"));
        assert!(
            e.contains("selects no ball") && e.contains("z [0e0, 3e-2]"),
            "{e}"
        );
        let e = err(group("ids = [9]"));
        assert!(e.contains("ball id 9"), "{e}");
        let e = err(group("x = [1.0, 0.0]"));
        assert!(
            e.contains("group `g`: `x`") && e.contains("min <= max"),
            "{e}"
        );
        let e = err(group("fixed = true"));
        assert!(e.contains("selects nothing"), "{e}");
        let mut g = group("ids = [1]");
        g.name = "all".into();
        assert!(err(g).contains("group.name"));
    }
}
