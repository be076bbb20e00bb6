//! Validation of a parsed [`Scene`]: signs, ranges and keys that belong together. Every error names
//! the key (and the ball or wall), the value and the allowed range.

use crate::run_end::MAX_STEPS;
use crate::scene::{
    BondSection, ConventionName, HistoryBalls, Scene, ServoEntry, StrengthName, TimestepSpec,
    WallEntry, WallKind,
};
use anyhow::{bail, Context, Result};

fn finite_vec(v: [f64; 3]) -> bool {
    v.iter().all(|x| x.is_finite())
}

fn need(key: &str, v: Option<f64>, why: &str) -> Result<f64> {
    v.with_context(|| format!("missing key `{key}` ({why})"))
}

fn forbid(key: &str, present: bool, why: &str) -> Result<()> {
    if present {
        bail!("key `{key}` is not allowed here ({why})");
    }
    Ok(())
}

fn check(key: &str, v: f64, ok: bool, allowed: &str) -> Result<()> {
    if !(v.is_finite() && ok) {
        bail!("invalid value for `{key}`: {v:?} (allowed: {allowed})");
    }
    Ok(())
}

/// Checks the parameters of a `[bond]` table (all but its gap), its keys named `{key}.kn` and so
/// on.
fn check_bond_section(b: &BondSection, key: &str) -> Result<()> {
    let k = |name: &str| format!("{key}.{name}");
    check(
        &k("radius_multiplier"),
        b.radius_multiplier,
        b.radius_multiplier > 0.0,
        "> 0",
    )?;
    check(&k("kn"), b.kn, b.kn >= 0.0, ">= 0 Pa/m")?;
    check(&k("ks"), b.ks, b.ks >= 0.0, ">= 0 Pa/m")?;
    let m = b.moment_factor;
    check(
        &k("moment_factor"),
        m,
        (0.0..=1.0).contains(&m),
        "0 <= beta <= 1",
    )?;
    let (this, other) = match b.strength {
        StrengthName::Pfc4 => {
            let why = "required with strength = \"pfc4\"";
            let n = need(&k("normal_strength"), b.normal_strength, why)?;
            let s = need(&k("shear_strength"), b.shear_strength, why)?;
            check(&k("normal_strength"), n, n >= 0.0, ">= 0 Pa")?;
            check(&k("shear_strength"), s, s >= 0.0, ">= 0 Pa")?;
            (
                [
                    ("normal_strength_sd", b.normal_strength_sd),
                    ("shear_strength_sd", b.shear_strength_sd),
                ],
                (
                    "pfc5",
                    vec![
                        ("tensile_strength", b.tensile_strength),
                        ("cohesion", b.cohesion),
                        ("friction_angle", b.friction_angle),
                        ("tensile_strength_sd", b.tensile_strength_sd),
                        ("cohesion_sd", b.cohesion_sd),
                    ],
                ),
            )
        }
        StrengthName::Pfc5 => {
            let why = "required with strength = \"pfc5\"";
            let t = need(&k("tensile_strength"), b.tensile_strength, why)?;
            let c = need(&k("cohesion"), b.cohesion, why)?;
            let f = need(&k("friction_angle"), b.friction_angle, why)?;
            check(&k("tensile_strength"), t, t >= 0.0, ">= 0 Pa")?;
            check(&k("cohesion"), c, c >= 0.0, ">= 0 Pa")?;
            check(
                &k("friction_angle"),
                f,
                (0.0..90.0).contains(&f),
                "0 <= phi < 90 deg",
            )?;
            (
                [
                    ("tensile_strength_sd", b.tensile_strength_sd),
                    ("cohesion_sd", b.cohesion_sd),
                ],
                (
                    "pfc4",
                    vec![
                        ("normal_strength", b.normal_strength),
                        ("shear_strength", b.shear_strength),
                        ("normal_strength_sd", b.normal_strength_sd),
                        ("shear_strength_sd", b.shear_strength_sd),
                    ],
                ),
            )
        }
    };
    for (name, v) in this {
        if let Some(v) = v {
            check(&k(name), v, v >= 0.0, ">= 0 Pa")?;
        }
    }
    let (form, keys) = other;
    for (name, v) in keys {
        forbid(
            &k(name),
            v.is_some(),
            &format!("only with strength = \"{form}\""),
        )?;
    }
    Ok(())
}

impl Scene {
    /// Checks values and key combinations and fills in the defaults that depend on other keys.
    pub fn validate(&mut self) -> Result<()> {
        if let (None, Some(entry)) = (self.contact.rolling_friction, self.own_rolling_entry()) {
            bail!(
                "{entry}: `rolling_friction` needs `contact.rolling_friction` (the model's \
                 rolling resistance, for the balls without their own; 0.0 for none)"
            );
        }
        let s = &mut self.simulation;
        match s.timestep {
            TimestepSpec::Fixed(dt) => {
                check("simulation.timestep", dt, dt > 0.0, "> 0 s or \"auto\"")?;
                forbid(
                    "simulation.safety_factor",
                    s.safety_factor.is_some(),
                    "it applies only with timestep = \"auto\"",
                )?;
            }
            TimestepSpec::Auto => {
                let f = *s.safety_factor.get_or_insert(0.8);
                check(
                    "simulation.safety_factor",
                    f,
                    f > 0.0 && f <= 1.0,
                    "0 < f_s <= 1",
                )?;
            }
        }
        match (s.duration, s.steps) {
            (Some(_), Some(_)) => {
                bail!("give either `simulation.duration` or `simulation.steps`, not both")
            }
            // The stages' lengths make the run's (checked with the stages).
            (None, None) if !self.stages.is_empty() => {}
            (None, None) => bail!(
                "missing key `simulation.steps` or `simulation.duration` (one of them is required)"
            ),
            (Some(d), None) => check("simulation.duration", d, d > 0.0, "> 0 s")?,
            (None, Some(n)) => {
                if n == 0 || n > MAX_STEPS {
                    bail!(
                        "invalid value for `simulation.steps`: {n} (allowed: 1 to {:e})",
                        MAX_STEPS as f64
                    );
                }
            }
        }
        if !finite_vec(s.gravity) {
            bail!(
                "invalid value for `simulation.gravity`: {:?} (allowed: finite vector)",
                s.gravity
            );
        }
        let a = s.local_damping;
        check(
            "simulation.local_damping",
            a,
            (0.0..1.0).contains(&a),
            "0 <= alpha < 1",
        )?;
        if s.threads == 0 {
            bail!("invalid value for `simulation.threads`: 0 (allowed: >= 1)");
        }
        if s.density_scaling && s.timestep == TimestepSpec::Auto {
            bail!("`simulation.density_scaling` = true needs a fixed `simulation.timestep`");
        }
        if let Some(k) = s.skin {
            check("simulation.skin", k, k > 0.0, "> 0 m")?;
        }
        let o = s.max_overlap_ratio;
        check("simulation.max_overlap_ratio", o, o >= 0.0, ">= 0")?;

        self.validate_contact()?;
        self.validate_bond()?;
        // The scatter's default, printed with the resolved scene: none.
        if let Some(b) = &mut self.bond {
            let sd = match b.strength {
                StrengthName::Pfc4 => [&mut b.normal_strength_sd, &mut b.shear_strength_sd],
                StrengthName::Pfc5 => [&mut b.tensile_strength_sd, &mut b.cohesion_sd],
            };
            for v in sd {
                v.get_or_insert(0.0);
            }
        }
        self.validate_balls()?;
        crate::generate::validate(&self.generate)?;
        // The seeds' default, printed with the resolved scene.
        for (k, g) in self.generate.iter_mut().enumerate() {
            g.seed
                .get_or_insert(self.simulation.seed.wrapping_add(k as u64));
        }
        crate::clumps::validate(self)?;
        self.validate_walls()?;
        self.validate_groups()?;
        self.validate_group_bonds()?;
        crate::measurements::validate(&self.measures)?;
        let walls: Vec<(u64, WallKind, bool, bool)> = self
            .walls
            .iter()
            .map(|w| (w.id, w.kind, w.mass.is_some(), w.spin_axis.is_some()))
            .collect();
        let groups: Vec<&str> = self.groups.iter().map(|g| g.name.as_str()).collect();
        crate::stages::validate(
            &self.stages,
            &walls,
            &groups,
            self.bond.is_some(),
            self.simulation.steps.is_some() || self.simulation.duration.is_some(),
            self.contact.convention(),
            self.simulation.periodic,
        )?;
        if let Some(p) = &self.packing {
            check("packing.density", p.density, p.density > 0.0, "> 0 kg/m3")?;
            if p.file.trim().is_empty() {
                bail!("invalid value for `packing.file`: empty path");
            }
        }
        if self.output.interval == 0 {
            bail!("invalid value for `output.interval`: 0 (allowed: >= 1 steps)");
        }
        if let Some(d) = &self.output.directory {
            if d.trim().is_empty() {
                bail!("invalid value for `output.directory`: empty path");
            }
        }
        Ok(())
    }

    fn validate_contact(&mut self) -> Result<()> {
        let c = &mut self.contact;
        let convention = c.convention.context(
            "missing key `contact.convention` (required: \"contact\", \"ball_series\", \
             \"deformability\" or \"hertz\"; each reads its stiffness keys differently, \
             docs/scene-files.md)",
        )?;
        if convention != ConventionName::Hertz {
            let why = "only with convention = \"hertz\"";
            forbid("contact.shear_modulus", c.shear_modulus.is_some(), why)?;
            forbid("contact.poisson", c.poisson.is_some(), why)?;
            forbid("contact.shear_history", c.shear_history.is_some(), why)?;
        }
        match convention {
            ConventionName::Contact | ConventionName::BallSeries => {
                let why = "required with convention = \"contact\" or \"ball_series\"";
                let kn = need("contact.kn", c.kn, why)?;
                let ks = need("contact.ks", c.ks, why)?;
                check("contact.kn", kn, kn >= 0.0, ">= 0 N/m")?;
                check("contact.ks", ks, ks >= 0.0, ">= 0 N/m")?;
                let why = "only with convention = \"deformability\"";
                forbid("contact.emod", c.emod.is_some(), why)?;
                forbid("contact.kratio", c.kratio.is_some(), why)?;
            }
            ConventionName::Deformability => {
                let why = "required with convention = \"deformability\"";
                let e = need("contact.emod", c.emod, why)?;
                let k = need("contact.kratio", c.kratio, why)?;
                check("contact.emod", e, e >= 0.0, ">= 0 Pa")?;
                check("contact.kratio", k, k > 0.0, "> 0")?;
                let why = "not with convention = \"deformability\" (use emod and kratio)";
                forbid("contact.kn", c.kn.is_some(), why)?;
                forbid("contact.ks", c.ks.is_some(), why)?;
            }
            ConventionName::Hertz => {
                let why = "required with convention = \"hertz\"";
                let g = need("contact.shear_modulus", c.shear_modulus, why)?;
                let nu = need("contact.poisson", c.poisson, why)?;
                check("contact.shear_modulus", g, g > 0.0, "> 0 Pa")?;
                check(
                    "contact.poisson",
                    nu,
                    (0.0..0.5).contains(&nu),
                    "0 <= nu < 0.5",
                )?;
                let why = "not with convention = \"hertz\" (use shear_modulus and poisson)";
                for (key, given) in [
                    ("contact.kn", c.kn.is_some()),
                    ("contact.ks", c.ks.is_some()),
                    ("contact.emod", c.emod.is_some()),
                    ("contact.kratio", c.kratio.is_some()),
                ] {
                    forbid(key, given, why)?;
                }
            }
        }
        check("contact.friction", c.friction, c.friction >= 0.0, ">= 0")?;
        if let Some(mu) = c.rolling_friction {
            check("contact.rolling_friction", mu, mu >= 0.0, ">= 0")?;
        }

        if let Some(e) = c.restitution {
            check("contact.restitution", e, e > 0.0 && e <= 1.0, "0 < e <= 1")?;
            forbid(
                "contact.dashpot_normal_ratio",
                c.dashpot_normal_ratio.is_some(),
                "give either `restitution` or `dashpot_normal_ratio`",
            )?;
            let beta = if convention == ConventionName::Hertz {
                let low = soildem_engine::law::hertz::restitution(0.999);
                check(
                    "contact.restitution",
                    e,
                    e >= low,
                    &format!("{low:.4} <= e <= 1 under convention = \"hertz\""),
                )?;
                soildem_engine::law::hertz::ratio_for_restitution(e)
            } else {
                soildem_engine::Dashpot::ratio_for_restitution(e)
            };
            c.dashpot_normal_ratio = Some(beta);
            c.dashpot_shear_ratio.get_or_insert(beta);
        }
        for (k, v) in [
            ("contact.dashpot_normal_ratio", c.dashpot_normal_ratio),
            ("contact.dashpot_shear_ratio", c.dashpot_shear_ratio),
        ] {
            if let Some(v) = v {
                check(k, v, (0.0..1.0).contains(&v), "0 <= beta < 1")?;
            }
        }
        Ok(())
    }

    fn validate_bond(&self) -> Result<()> {
        let Some(b) = &self.bond else { return Ok(()) };
        check("bond.gap", b.gap, b.gap >= 0.0, ">= 0 m")?;
        check_bond_section(b, "bond")
    }

    /// The `bond` tables of the groups, the stages' included: each with `[bond]`'s other keys
    /// makes a valid `[bond]`.
    fn validate_group_bonds(&self) -> Result<()> {
        let stage_groups = self
            .stages
            .iter()
            .flat_map(|s| s.groups.iter().map(move |g| (Some(s.name.as_str()), g)));
        let scene_groups = self.groups.iter().map(|g| (None, g));
        for (stage, g) in scene_groups.chain(stage_groups) {
            let Some(o) = &g.bond else { continue };
            let at = match stage {
                None => format!("group `{}`", g.name),
                Some(s) => format!("stage `{s}`: group `{}`", g.name),
            };
            let Some(b) = &self.bond else {
                bail!("{at}: `bond` needs a [bond] table, whose keys it changes");
            };
            check_bond_section(&b.with(o), "bond").with_context(|| at.clone())?;
        }
        Ok(())
    }

    fn validate_balls(&self) -> Result<()> {
        let mut ids = std::collections::HashSet::new();
        let convention = self.contact.convention();
        for b in &self.balls {
            let key = |k: &str| format!("ball {}: `{k}`", b.id);
            if !ids.insert(b.id) {
                bail!("ball id {} is used by two [[ball]] entries", b.id);
            }
            if !(b.radius.is_finite() && b.radius > 0.0) {
                bail!("{} = {} (allowed: > 0 m)", key("radius"), b.radius);
            }
            if !(b.density.is_finite() && b.density > 0.0) {
                bail!("{} = {} (allowed: > 0 kg/m3)", key("density"), b.density);
            }
            for (k, v) in [
                ("position", b.position),
                ("velocity", b.velocity),
                ("angular_velocity", b.angular_velocity),
                ("applied_force", b.applied_force),
            ] {
                if !finite_vec(v) {
                    bail!("{} = {:?} (allowed: finite vector)", key(k), v);
                }
            }
            crate::groups::check_own(&key, [b.friction, b.kn, b.ks, b.emod], convention)?;
            crate::groups::check_rolling(&key, b.rolling_friction)?;
        }
        Ok(())
    }

    fn validate_groups(&self) -> Result<()> {
        let mut names = std::collections::HashSet::new();
        for g in &self.groups {
            g.validate(true, self.contact.convention())?;
            if !names.insert(g.name.as_str()) {
                bail!("group name `{}` is used by two [[group]] entries", g.name);
            }
        }
        if let Some(g) = self.bond.as_ref().and_then(|b| b.group.as_ref()) {
            let in_order: Vec<&str> = self.groups.iter().map(|g| g.name.as_str()).collect();
            crate::groups::check_group_name("`bond.group`", g, &in_order)?;
        }
        if let HistoryBalls::Group(name) = &self.output.history {
            if !names.contains(name.as_str()) {
                bail!(
                    "invalid value for `output.history`: {name:?} (allowed: \"all\", \"none\", a list \
                     of ball ids, or the name of a [[group]]{})",
                    if names.is_empty() {
                        String::new()
                    } else {
                        let mut v: Vec<_> = names.into_iter().collect();
                        v.sort_unstable();
                        format!(": {}", v.join(", "))
                    }
                );
            }
        }
        Ok(())
    }

    fn validate_walls(&self) -> Result<()> {
        let mut ids = std::collections::HashSet::new();
        for w in &self.walls {
            let key = |k: &str| format!("wall {}: `{k}`", w.id);
            if !ids.insert(w.id) {
                bail!("wall id {} is used by two [[wall]] entries", w.id);
            }
            let nonzero = |k: &str, v: [f64; 3]| -> Result<()> {
                if !finite_vec(v) || v.iter().all(|x| *x == 0.0) {
                    bail!("{} = {:?} (allowed: finite non-zero vector)", key(k), v);
                }
                Ok(())
            };
            let missing = |k: &str, kind: &str| {
                format!("{} is missing (required for kind = \"{kind}\")", key(k))
            };
            let extra =
                |k: &str, kind: &str| format!("{} is not allowed for kind = \"{kind}\"", key(k));
            // The keys of the other kinds, given or not.
            let given = [
                ("point", w.point.is_some()),
                ("normal", w.normal.is_some()),
                ("center", w.center.is_some()),
                ("axis_u", w.axis_u.is_some()),
                ("half_u", w.half_u.is_some()),
                ("half_v", w.half_v.is_some()),
                ("axis", w.axis.is_some()),
                ("radius", w.radius.is_some()),
                ("half_length", w.half_length.is_some()),
                ("inside", w.inside.is_some()),
                ("vertices", w.vertices.is_some()),
                ("file", w.file.is_some()),
                ("scale", w.scale.is_some()),
                ("offset", w.offset.is_some()),
                ("flip", w.flip.is_some()),
            ];
            let only = |kind: &str, keys: &[&str]| -> Result<()> {
                match given.iter().find(|(k, g)| *g && !keys.contains(k)) {
                    Some((k, _)) => bail!(extra(k, kind)),
                    None => Ok(()),
                }
            };
            let center = |kind: &str| -> Result<()> {
                let c = w.center.with_context(|| missing("center", kind))?;
                if !finite_vec(c) {
                    bail!("{} = {:?} (allowed: finite)", key("center"), c);
                }
                Ok(())
            };
            let positive = |k: &str, v: Option<f64>, kind: &str| -> Result<()> {
                let v = v.with_context(|| missing(k, kind))?;
                if !(v.is_finite() && v > 0.0) {
                    bail!("{} = {v:?} (allowed: > 0 m)", key(k));
                }
                Ok(())
            };
            match w.kind {
                WallKind::Plane => {
                    only("plane", &["point", "normal"])?;
                    nonzero(
                        "normal",
                        w.normal.with_context(|| missing("normal", "plane"))?,
                    )?;
                    let p = w.point.with_context(|| missing("point", "plane"))?;
                    if !finite_vec(p) {
                        bail!("{} = {:?} (allowed: finite)", key("point"), p);
                    }
                }
                WallKind::Rectangle => {
                    only(
                        "rectangle",
                        &["center", "normal", "axis_u", "half_u", "half_v"],
                    )?;
                    let n = w.normal.with_context(|| missing("normal", "rectangle"))?;
                    nonzero("normal", n)?;
                    center("rectangle")?;
                    let u = w.axis_u.with_context(|| missing("axis_u", "rectangle"))?;
                    nonzero("axis_u", u)?;
                    positive("half_u", w.half_u, "rectangle")?;
                    positive("half_v", w.half_v, "rectangle")?;
                }
                WallKind::Disk => {
                    only("disk", &["center", "normal", "radius"])?;
                    nonzero(
                        "normal",
                        w.normal.with_context(|| missing("normal", "disk"))?,
                    )?;
                    center("disk")?;
                    positive("radius", w.radius, "disk")?;
                }
                WallKind::Cylinder => {
                    only(
                        "cylinder",
                        &["center", "axis", "radius", "half_length", "inside"],
                    )?;
                    center("cylinder")?;
                    nonzero("axis", w.axis.with_context(|| missing("axis", "cylinder"))?)?;
                    positive("radius", w.radius, "cylinder")?;
                    positive("half_length", w.half_length, "cylinder")?;
                }
                WallKind::Triangle => {
                    only("triangle", &["vertices"])?;
                    let v = w
                        .vertices
                        .with_context(|| missing("vertices", "triangle"))?;
                    let p = v.map(soildem_engine::DVec3::from);
                    if soildem_engine::mesh::triangle(p).is_none() {
                        bail!(
                            "{} = {v:?} (allowed: three finite points not on one line)",
                            key("vertices")
                        );
                    }
                }
                WallKind::Mesh => {
                    only("mesh", &["file", "scale", "offset", "flip"])?;
                    w.file.as_ref().with_context(|| missing("file", "mesh"))?;
                    if let Some(v) = w.scale.filter(|v| !(v.is_finite() && *v > 0.0)) {
                        bail!("{} = {v:?} (allowed: > 0)", key("scale"));
                    }
                    if let Some(v) = w.offset.filter(|v| !finite_vec(*v)) {
                        bail!("{} = {v:?} (allowed: finite vector)", key("offset"));
                    }
                    if w.free == Some(crate::scene_walls::Freedom::Normal) {
                        bail!(
                            "{} = \"normal\" is not allowed for kind = \"mesh\" (its facets' \
                             normals differ; allowed: \"all\", or a direction in `free_axis`)",
                            key("free")
                        );
                    }
                }
            }
            let modulus = self.contact.convention() == ConventionName::Deformability;
            let hertz = self.contact.convention() == ConventionName::Hertz;
            match (w.kn, w.ks) {
                (None, None) if hertz => {}
                (kn, _) if hertz => bail!(
                    "{} is not allowed with `contact.convention` = \"hertz\" (a wall is a flat \
                     of the balls' material, G and ν of `[contact]`)",
                    key(if kn.is_some() { "kn" } else { "ks" })
                ),
                (Some(_), Some(_)) => {}
                (None, None) if modulus => {}
                (None, None) => bail!(
                    "{} and `ks` are missing (required unless `contact.convention` = \
                     \"deformability\", where a wall without them takes k_n = πR·E*)",
                    key("kn")
                ),
                (Some(_), None) => bail!("{} is missing (required with `kn`)", key("ks")),
                (None, Some(_)) => bail!("{} is missing (required with `ks`)", key("kn")),
            }
            for (k, v) in [
                ("kn", w.kn.unwrap_or(0.0)),
                ("ks", w.ks.unwrap_or(0.0)),
                ("friction", w.friction),
                ("rolling_friction", w.rolling_friction),
            ] {
                if !(v.is_finite() && v >= 0.0) {
                    bail!("{} = {v:?} (allowed: >= 0)", key(k));
                }
            }
            for (k, v) in [
                ("velocity", Some(w.velocity)),
                ("angular_velocity", Some(w.angular_velocity)),
                ("pivot", w.pivot),
            ] {
                if let Some(v) = v.filter(|v| !finite_vec(*v)) {
                    bail!("{} = {v:?} (allowed: finite vector)", key(k));
                }
            }
            if let Some(s) = &w.servo {
                check_servo(&key, s, w.kind)?;
            }
            check_mass(&key, w)?;
        }
        Ok(())
    }
}

/// Checks the keys of a wall with mass (`mass`, `applied_force`, `free`, `free_axis`).
fn check_mass(key: &dyn Fn(&str) -> String, w: &WallEntry) -> Result<()> {
    let Some(m) = w.mass else {
        for (k, given) in [
            ("applied_force", w.applied_force.is_some()),
            ("free", w.free.is_some()),
            ("free_axis", w.free_axis.is_some()),
            ("spin_axis", w.spin_axis.is_some()),
            ("moment_of_inertia", w.moment_of_inertia.is_some()),
            ("applied_moment", w.applied_moment.is_some()),
        ] {
            if given {
                bail!("{} is only for a wall with `mass`", key(k));
            }
        }
        return Ok(());
    };
    if !(m.is_finite() && m > 0.0) {
        bail!("{} = {m:?} (allowed: > 0 kg)", key("mass"));
    }
    if w.servo.is_some() {
        bail!(
            "{}: a wall with `mass` is moved by its forces, not by a servo; give one or the other",
            key("servo")
        );
    }
    if let Some(f) = w.applied_force.filter(|f| !finite_vec(*f)) {
        bail!("{} = {f:?} (allowed: finite vector)", key("applied_force"));
    }
    match w.spin_axis {
        Some(a) => {
            if !finite_vec(a) || a.iter().all(|x| *x == 0.0) {
                bail!(
                    "{} = {a:?} (allowed: finite non-zero vector)",
                    key("spin_axis")
                );
            }
            let i = w.moment_of_inertia.with_context(|| {
                format!(
                    "{} is missing (required with `spin_axis`)",
                    key("moment_of_inertia")
                )
            })?;
            if !(i.is_finite() && i > 0.0) {
                bail!("{} = {i:?} (allowed: > 0 kg·m²)", key("moment_of_inertia"));
            }
            if let Some(t) = w.applied_moment.filter(|t| !t.is_finite()) {
                bail!("{} = {t:?} (allowed: finite)", key("applied_moment"));
            }
        }
        None => {
            for (what, given) in [
                (key("moment_of_inertia"), w.moment_of_inertia.is_some()),
                (key("applied_moment"), w.applied_moment.is_some()),
                (
                    format!("{} = \"none\"", key("free")),
                    w.free == Some(crate::scene_walls::Freedom::None),
                ),
            ] {
                if given {
                    bail!("{what} is only for a wall with `spin_axis` (free to turn)");
                }
            }
        }
    }
    if let Some(a) = w.free_axis {
        if w.free.is_some() {
            bail!("{}: give `free` or `free_axis`, not both", key("free_axis"));
        }
        if !finite_vec(a) || a.iter().all(|x| *x == 0.0) {
            bail!(
                "{} = {a:?} (allowed: finite non-zero vector)",
                key("free_axis")
            );
        }
    }
    Ok(())
}

/// Checks a servo entry; `key` names its keys (`wall 3: `servo.gain_factor``), `plane`: the wall
/// is an infinite plane (a target stress then needs an area).
pub fn check_servo(key: &dyn Fn(&str) -> String, s: &ServoEntry, kind: WallKind) -> Result<()> {
    match (s.target_stress, s.target_force) {
        (Some(_), Some(_)) => bail!(
            "{}: give either `target_stress` or `target_force`, not both",
            key("servo")
        ),
        (None, None) => bail!(
            "{}: missing key `target_stress` or `target_force`",
            key("servo")
        ),
        (Some(t), None) | (None, Some(t)) => {
            if !t.is_finite() {
                bail!("{} target = {t} (allowed: finite)", key("servo"));
            }
        }
    }
    if !(s.gain_factor > 0.0 && s.gain_factor <= 1.0) {
        bail!(
            "{} = {} (allowed: 0 < alpha <= 1)",
            key("servo.gain_factor"),
            s.gain_factor
        );
    }
    if !(s.max_velocity.is_finite() && s.max_velocity > 0.0) {
        bail!(
            "{} = {} (allowed: > 0 m/s)",
            key("servo.max_velocity"),
            s.max_velocity
        );
    }
    if let Some(a) = s.area {
        if !(a.is_finite() && a > 0.0) {
            bail!("{} = {a:?} (allowed: > 0 m2)", key("servo.area"));
        }
    }
    if s.target_force.is_some() && s.area.is_some() {
        bail!(
            "{} is not used with `target_force` (only with `target_stress`, to turn \
             the stress into a force)",
            key("servo.area")
        );
    }
    if s.target_stress.is_some() && s.area.is_none() && kind == WallKind::Plane {
        bail!(
            "{} is missing (required for a plane wall with a target stress)",
            key("servo.area")
        );
    }
    if s.target_stress.is_some() && s.area.is_none() && kind == WallKind::Mesh {
        bail!(
            "{} is missing (required for a mesh with a target stress: the area its facets \
             press on is the user's to say)",
            key("servo.area")
        );
    }
    match (s.direction, kind) {
        (None, WallKind::Mesh) => bail!(
            "{} is missing (required for a mesh: its facets' normals differ, so the servo \
             needs the direction in which it moves the mesh towards the balls)",
            key("servo.direction")
        ),
        (Some(_), WallKind::Cylinder) => bail!(
            "{} is not used on a cylinder (its servo moves its radius)",
            key("servo.direction")
        ),
        (Some(d), _) if !finite_vec(d) || d.iter().all(|x| *x == 0.0) => bail!(
            "{} = {d:?} (allowed: finite non-zero vector)",
            key("servo.direction")
        ),
        _ => {}
    }
    if s.area.is_some() && kind == WallKind::Cylinder {
        bail!(
            "{} is not used on a cylinder (its target stress acts on its side area 2πR·2L, \
             which changes with the radius)",
            key("servo.area")
        );
    }
    Ok(())
}
