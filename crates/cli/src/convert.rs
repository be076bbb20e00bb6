//! Conversion of a validated [`Scene`] into engine types, and the packing CSV reader.

use crate::groups::Members;
use crate::scene::{
    BallEntry, ConventionName, DashpotModeName, Freedom, Scene, ServoEntry, TimestepSpec,
    WallEntry, WallKind,
};
use anyhow::{bail, Context, Result};
use soildem_engine::{
    Balls, DVec3, Dashpot, DashpotMode, Domain, EngineConfig, LinearModel, RollingModel, Servo,
    ServoTarget, StiffnessConvention, Timestep, Wall, WallBody, WallShape, FIX_ROTATION,
    FIX_TRANSLATION,
};
use std::path::{Path, PathBuf};

/// Everything [`soildem_engine::Simulation::new`] needs, plus the bond installation gap.
#[derive(Debug, Clone)]
pub struct Model {
    /// Engine configuration.
    pub config: EngineConfig,
    /// Balls from `[[ball]]` entries followed by the packing's balls.
    pub balls: Balls,
    /// Walls in the order of the `[[wall]]` entries.
    pub walls: Vec<Wall>,
    /// The packing file actually read, if any.
    pub packing_file: Option<PathBuf>,
    /// The balls each `[[group]]` selected, in the order of the entries.
    pub groups: Vec<Members>,
}

fn v3(a: [f64; 3]) -> DVec3 {
    DVec3::from_array(a)
}

/// The engine configuration a scene describes (threads as given in the scene).
pub fn engine_config(scene: &Scene) -> EngineConfig {
    let s = &scene.simulation;
    let c = &scene.contact;
    let timestep = match s.timestep {
        TimestepSpec::Auto => Timestep::Auto {
            safety: s.safety_factor.unwrap_or(0.8),
        },
        TimestepSpec::Fixed(dt) => Timestep::Fixed(dt),
    };
    let stiffness = match c.convention() {
        ConventionName::Contact => StiffnessConvention::Contact {
            kn: c.kn.unwrap_or(0.0),
            ks: c.ks.unwrap_or(0.0),
        },
        ConventionName::BallSeries => StiffnessConvention::BallSeries {
            kn: c.kn.unwrap_or(0.0),
            ks: c.ks.unwrap_or(0.0),
        },
        ConventionName::Deformability => StiffnessConvention::Deformability {
            emod: c.emod.unwrap_or(0.0),
            kratio: c.kratio.unwrap_or(1.0),
        },
        ConventionName::Hertz => StiffnessConvention::Hertz {
            shear_modulus: c.shear_modulus.unwrap_or(0.0),
            poisson: c.poisson.unwrap_or(0.0),
            shear_history: c.shear_history.unwrap_or_default(),
        },
    };
    let (bn, bs) = (
        c.dashpot_normal_ratio.unwrap_or(0.0),
        c.dashpot_shear_ratio.unwrap_or(0.0),
    );
    let dashpot = (bn > 0.0 || bs > 0.0).then_some(Dashpot {
        normal_ratio: bn,
        shear_ratio: bs,
        mode: match c.dashpot_mode {
            DashpotModeName::Full => DashpotMode::Full,
            DashpotModeName::NoTension => DashpotMode::NoTension,
            DashpotModeName::NoShearWhileSliding => DashpotMode::NoShearWhileSliding,
            DashpotModeName::Both => DashpotMode::Both,
        },
    });
    let bond = scene.bond.as_ref().map(|b| b.model());
    EngineConfig {
        timestep,
        gravity: v3(s.gravity),
        local_damping: s.local_damping,
        dashpot,
        contact: LinearModel {
            stiffness,
            friction: c.friction,
        },
        bond,
        rolling: c
            .rolling_friction
            .and_then(|mu| rolling_model(mu, scene.own_rolling())),
        detection_margin: scene.bond.as_ref().map(|b| b.gap).unwrap_or(0.0),
        skin: s.skin,
        density_scaling: s.density_scaling,
        track_energy: true,
        max_overlap_ratio: s.max_overlap_ratio,
        threads: s.threads,
        seed: s.seed,
        domain: s.domain.map(|d| Domain {
            min: v3(d.min),
            max: v3(d.max),
            exit: d.exit,
        }),
        periodic: s.periodic,
    }
}

/// The rolling resistance of a `rolling_friction` μ_r: none for 0, unless some ball has its own
/// (`own`: the balls without one then have none).
pub fn rolling_model(friction: f64, own: bool) -> Option<RollingModel> {
    (friction > 0.0 || own).then_some(RollingModel { friction })
}

fn push_ball(balls: &mut Balls, b: &BallEntry) {
    let i = balls.push(b.id, v3(b.position), b.radius, b.density);
    balls.velocity[i] = v3(b.velocity);
    balls.angular_velocity[i] = v3(b.angular_velocity);
    balls.applied_force[i] = v3(b.applied_force);
    balls.friction[i] = b.friction.unwrap_or(f64::NAN);
    balls.rolling_friction[i] = b.rolling_friction.unwrap_or(f64::NAN);
    balls.kn[i] = b.kn.unwrap_or(f64::NAN);
    balls.ks[i] = b.ks.unwrap_or(f64::NAN);
    balls.emod[i] = b.emod.unwrap_or(f64::NAN);
    let ft = b.fix_translation.unwrap_or(b.fixed);
    let fr = b.fix_rotation.unwrap_or(b.fixed);
    balls.fixity[i] = if ft { FIX_TRANSLATION } else { 0 } | if fr { FIX_ROTATION } else { 0 };
}

/// The engine walls of a validated `[[wall]]` entry: one, or a mesh's facets (its STL file read
/// from `scene_dir` when relative), all with the entry's id, contact properties and motion; a
/// mesh with mass is one rigid body, its facets' group `entry` (the entry's place in the scene).
pub fn walls_of(w: &WallEntry, scene_dir: &Path, entry: usize) -> Result<Vec<Wall>> {
    if w.kind != WallKind::Mesh {
        return Ok(vec![wall(w)]);
    }
    let path = resolve(scene_dir, w.file.as_deref().unwrap_or_default());
    let ctx = || format!("wall {}: `file` = {}", w.id, path.display());
    let bytes = std::fs::read(&path).with_context(|| format!("{}: cannot read it", ctx()))?;
    let facets =
        soildem_engine::mesh::parse_stl(&bytes).map_err(|e| anyhow::anyhow!("{}: {e}", ctx()))?;
    let (scale, offset) = (w.scale.unwrap_or(1.0), v3(w.offset.unwrap_or_default()));
    let mut facets: Vec<[DVec3; 3]> = facets
        .into_iter()
        .map(|f| f.map(|p| p * scale + offset))
        .collect();
    // Vertices a millionth of the mesh's size apart are one vertex written twice: welded, so that
    // the facets meet.
    let (lo, hi) = bounds(facets.iter().flatten().copied());
    soildem_engine::mesh::weld(&mut facets, 1e-6 * (hi - lo).length());
    let mut shapes = Vec::with_capacity(facets.len());
    for f in facets {
        let mut v = f;
        if w.flip == Some(true) {
            v.swap(1, 2);
        }
        // Facets without area (slivers of a CAD export) push nothing: left out.
        shapes.extend(soildem_engine::mesh::triangle(v));
    }
    if shapes.is_empty() {
        bail!("{}: no facet with an area", ctx());
    }
    // The pivot: as given, or the middle of the mesh's bounding box.
    let corners = shapes.iter().flat_map(|s| match s {
        WallShape::Triangle { vertices, .. } => *vertices,
        _ => unreachable!("facets are triangles"),
    });
    let (lo, hi) = bounds(corners);
    let pivot = w.pivot.map_or(0.5 * (lo + hi), v3);
    let mut template = wall(w);
    if let Some(body) = &mut template.body {
        body.group = Some(entry as u64);
    }
    if let Some(servo) = &mut template.servo {
        servo.group = Some(mesh_servo_group(w.id));
    }
    Ok(shapes
        .into_iter()
        .map(|shape| {
            let mut facet = template.clone();
            facet.shape = shape;
            facet.pivot = pivot;
            facet
        })
        .collect())
}

/// The group of the one servo of the mesh entry with id `id` (its facets share the id, so a
/// stage's servo for that id finds the same group).
pub fn mesh_servo_group(id: u64) -> u64 {
    id
}

/// The corners (lowest, highest) of the box around `points` [m].
fn bounds(points: impl Iterator<Item = DVec3>) -> (DVec3, DVec3) {
    points.fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(lo, hi), p| {
        (lo.min(p), hi.max(p))
    })
}

/// The engine wall of a validated `[[wall]]` entry other than a mesh (a mesh's facets are
/// [`walls_of`]; here a placeholder plane).
pub fn wall(w: &WallEntry) -> Wall {
    let shape = match w.kind {
        WallKind::Triangle => {
            let v = w.vertices.unwrap_or_default().map(v3);
            soildem_engine::mesh::triangle(v).unwrap_or(WallShape::Plane {
                point: DVec3::ZERO,
                normal: DVec3::Z,
            })
        }
        WallKind::Mesh => WallShape::Plane {
            point: DVec3::ZERO,
            normal: DVec3::Z,
        },
        WallKind::Plane => WallShape::Plane {
            point: v3(w.point.unwrap_or_default()),
            normal: v3(w.normal.unwrap_or_default()),
        },
        WallKind::Rectangle => WallShape::Rectangle {
            center: v3(w.center.unwrap_or_default()),
            normal: v3(w.normal.unwrap_or_default()),
            axis_u: v3(w.axis_u.unwrap_or_default()),
            half_u: w.half_u.unwrap_or(0.0),
            half_v: w.half_v.unwrap_or(0.0),
        },
        WallKind::Disk => WallShape::Disk {
            center: v3(w.center.unwrap_or_default()),
            normal: v3(w.normal.unwrap_or_default()),
            radius: w.radius.unwrap_or(0.0),
        },
        WallKind::Cylinder => WallShape::Cylinder {
            center: v3(w.center.unwrap_or_default()),
            axis: v3(w.axis.unwrap_or_default()),
            radius: w.radius.unwrap_or(0.0),
            half_length: w.half_length.unwrap_or(0.0),
            inside: w.inside.unwrap_or(true),
        },
    };
    let (kn, ks) = (w.kn.unwrap_or(0.0), w.ks.unwrap_or(0.0));
    let mut wall = Wall::new(w.id, shape, kn, ks, w.friction);
    wall.rolling_friction = w.rolling_friction;
    // Validated: both missing only with the deformability convention.
    wall.modulus_stiffness = w.kn.is_none();
    wall.velocity = v3(w.velocity);
    wall.angular_velocity = v3(w.angular_velocity);
    if let Some(p) = w.pivot {
        wall.pivot = v3(p);
    }
    wall.servo = w.servo.as_ref().map(servo);
    wall.body = w.mass.map(|mass| WallBody {
        mass,
        applied_force: v3(w.applied_force.unwrap_or_default()),
        freedom: match (w.free_axis, w.free) {
            (Some(a), _) => soildem_engine::Freedom::Axis(v3(a)),
            (None, Some(Freedom::Normal)) => soildem_engine::Freedom::Normal,
            (None, Some(Freedom::None)) => soildem_engine::Freedom::None,
            (None, _) => soildem_engine::Freedom::All,
        },
        group: None,
        spin_axis: w.spin_axis.map(v3),
        moment_of_inertia: w.moment_of_inertia.unwrap_or(0.0),
        applied_moment: w.applied_moment.unwrap_or(0.0),
    });
    wall
}

/// The engine servo of a validated `servo` table.
pub fn servo(s: &ServoEntry) -> Servo {
    Servo {
        target: match (s.target_stress, s.target_force) {
            (Some(t), _) => ServoTarget::Stress(t),
            (None, f) => ServoTarget::Force(f.unwrap_or(0.0)),
        },
        gain_factor: s.gain_factor,
        max_velocity: s.max_velocity,
        area: s.area.unwrap_or(0.0),
        direction: s.direction.map(v3),
        group: None,
    }
}

/// Builds the engine model; `scene_dir` is the directory relative packing paths are taken from.
pub fn build(scene: &Scene, scene_dir: &Path) -> Result<Model> {
    let mut balls = Balls::new();
    for b in &scene.balls {
        push_ball(&mut balls, b);
    }
    let mut packing_file = None;
    if let Some(p) = &scene.packing {
        let path = resolve(scene_dir, &p.file);
        load_packing(&path, p.density, &mut balls)?;
        packing_file = Some(path);
    }
    let cell = scene.simulation.periodic.as_ref();
    crate::generate::apply(&scene.generate, scene.simulation.seed, cell, &mut balls)?;
    let mut ids: Vec<u64> = balls.id.clone();
    ids.sort_unstable();
    if let Some(w) = ids.windows(2).find(|w| w[0] == w[1]) {
        bail!(
            "ball id {} is used twice (in [[ball]] entries, the packing file and/or [[generate]] \
             entries' first_id)",
            w[0]
        );
    }
    let groups = crate::groups::apply(&scene.groups, &mut balls)?;
    let mut walls = Vec::new();
    for (entry, w) in scene.walls.iter().enumerate() {
        walls.extend(walls_of(w, scene_dir, entry)?);
    }
    Ok(Model {
        config: engine_config(scene),
        balls,
        walls,
        packing_file,
        groups,
    })
}

/// `file` taken relative to `dir` unless it is absolute.
pub fn resolve(dir: &Path, file: &str) -> PathBuf {
    let p = Path::new(file);
    if p.is_absolute() {
        p.to_path_buf()
    } else {
        dir.join(p)
    }
}

/// Appends the balls of a packing CSV (header `id,x,y,z,radius`, SI units) of solid density
/// `density` [kg/m³] to `balls`, at rest and free; returns the number read.
pub fn load_packing(path: &Path, density: f64, balls: &mut Balls) -> Result<usize> {
    let ctx = || format!("packing file {}", path.display());
    let meta = std::fs::metadata(path).with_context(|| format!("cannot open {}", ctx()))?;
    if !meta.is_file() {
        bail!("{}: not a regular file", ctx());
    }
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", ctx()))?;
    let rows = soildem_engine::packing::parse_packing(&text)
        .map_err(|e| anyhow::anyhow!("{}: {e}", ctx()))?;
    let mut n = 0;
    for r in rows {
        let (line, p) = (r.line, r.position);
        if !(r.radius.is_finite() && r.radius > 0.0) {
            bail!(
                "{}: line {line}: ball {}: `radius` = {} (allowed: > 0 m)",
                ctx(),
                r.id,
                r.radius
            );
        }
        if !p.is_finite() {
            bail!(
                "{}: line {line}: ball {}: position [{}, {}, {}] is not finite",
                ctx(),
                r.id,
                p.x,
                p.y,
                p.z
            );
        }
        balls.push(r.id, p, r.radius, density);
        n += 1;
    }
    if n == 0 {
        bail!("{}: no balls", ctx());
    }
    Ok(n)
}

/// Fills in the scene every default the run resolved, for run.json: the timestep's safety factor,
/// the skin, the dashpot ratios (0 without a dashpot; from `restitution` when given so), each
/// ball's fixities and each servo's area (the rectangle's, when not given).
pub fn fill_resolved(scene: &mut Scene, cfg: &EngineConfig, skin: f64, walls: &[Wall]) {
    let sim = &mut scene.simulation;
    if let Timestep::Auto { safety } = cfg.timestep {
        sim.safety_factor = Some(safety);
    }
    sim.skin = Some(skin);
    let (bn, bs) = cfg
        .dashpot
        .map_or((0.0, 0.0), |d| (d.normal_ratio, d.shear_ratio));
    scene.contact.dashpot_normal_ratio = Some(bn);
    scene.contact.dashpot_shear_ratio = Some(bs);
    for b in &mut scene.balls {
        b.fix_translation.get_or_insert(b.fixed);
        b.fix_rotation.get_or_insert(b.fixed);
    }
    for entry in scene.walls.iter_mut() {
        // The entry's first engine wall (a mesh's first facet).
        let Some(wall) = walls.iter().find(|w| w.id == entry.id) else {
            continue;
        };
        // The pivot's default, the wall's reference point as given (a triangle's centroid; a
        // mesh's, the middle of its bounding box, is left to be found again from its file).
        let centroid = entry.vertices.map(|v| {
            let [a, b, c] = v.map(v3);
            ((a + b + c) / 3.0).to_array()
        });
        let origin = entry.point.or(entry.center).or(centroid);
        if entry.pivot.is_none() {
            entry.pivot = origin;
        }
        if entry.kind == WallKind::Cylinder {
            entry.inside.get_or_insert(true);
        }
        if entry.mass.is_some() {
            entry.applied_force.get_or_insert([0.0; 3]);
            if entry.free_axis.is_none() {
                entry.free.get_or_insert(Freedom::All);
            }
            if entry.spin_axis.is_some() {
                entry.applied_moment.get_or_insert(0.0);
            }
        }
        if let (Some(s), Some(servo)) = (&mut entry.servo, &wall.servo) {
            // (A cylinder's stress acts on its side area, taken anew each step.)
            if s.target_stress.is_some() && entry.kind != WallKind::Cylinder {
                s.area.get_or_insert(servo.area);
            }
        }
    }
}
