//! Input checks of a model: balls, walls and initial overlaps (bad input gives an error naming
//! the key, the value and the allowed range).

use crate::balls::Balls;
use crate::error::{invalid, EngineError};
use crate::law::linear::StiffnessConvention;
use crate::sim::State;
use crate::wall_body::Freedom;
use crate::walls::Wall;
use glam::DVec3;

/// Every ball–ball overlap within the allowed ratio of the smaller radius.
pub fn check_overlaps(s: &State) -> Result<(), EngineError> {
    let limit = s.config.max_overlap_ratio;
    let image = crate::periodic::image_of(&s.config);
    for c in &s.contacts {
        let (ia, ib) = (c.a as usize, c.b as usize);
        let (ra, rb) = (s.balls.radius[ia], s.balls.radius[ib]);
        let d = s.balls.position[ib] - s.balls.position[ia];
        let ov = ra + rb - crate::periodic::nearest_in(image.as_ref(), d).length();
        let ratio = ov / ra.min(rb);
        if ratio > limit {
            return Err(EngineError::Overlap {
                id1: s.balls.id[ia],
                id2: s.balls.id[ib],
                overlap: ov,
                ratio,
                limit,
            });
        }
    }
    Ok(())
}

/// The initial overlaps of balls and walls against `max_overlap_ratio` (the ball's radius as the
/// scale): the first ball, in contact order, that overlaps a wall more, as an error (a ball whose
/// centre is behind a wall does not touch it: walls are one-sided).
pub fn check_wall_overlaps(s: &State) -> Result<(), EngineError> {
    let limit = s.config.max_overlap_ratio;
    for c in &s.wall_contacts {
        let i = c.ball as usize;
        let (p, r) = (s.balls.position[i], s.balls.radius[i]);
        let wall = &s.walls[c.wall as usize];
        let Some((cp, _)) = wall.shape.closest_point(p) else {
            continue;
        };
        let ov = r - cp.distance(p);
        let ratio = ov / r;
        if ratio > limit {
            return Err(EngineError::WallOverlap {
                id: s.balls.id[i],
                wall: wall.id,
                overlap: ov,
                ratio,
                limit,
            });
        }
    }
    Ok(())
}

/// Refuses a detection margin (the bond gap, named `gap_key`: `bond.gap`) or a neighbour skin
/// (`simulation.skin`) wider than the largest ball's diameter 2 R_max of `radius` [m]: a wider
/// gap would bond balls with another ball between them, and either would make nearly every pair
/// of balls a candidate contact (a search and an arena that grow as the number of balls squared).
/// Nothing is refused without balls.
pub fn check_reach(
    radius: &[f64],
    (gap_key, margin): (&str, f64),
    skin: Option<f64>,
) -> Result<(), EngineError> {
    let d = 2.0 * radius.iter().cloned().fold(0.0, f64::max);
    if radius.is_empty() || !d.is_finite() {
        return Ok(());
    }
    let allowed =
        |what: &str| format!("{what}, at most the largest ball's diameter 2 R_max = {d:e} m");
    if margin > d {
        return Err(invalid(gap_key, margin, &allowed(">= 0 m")));
    }
    match skin {
        Some(s) if s > d => Err(invalid("simulation.skin", s, &allowed("> 0 m"))),
        _ => Ok(()),
    }
}

/// Unique ids, positive radii and masses, finite kinematics, sound own friction and stiffnesses
/// (the stiffnesses only under `ball_series`, the one convention that reads them).
pub fn validate_balls(b: &Balls, convention: &StiffnessConvention) -> Result<(), EngineError> {
    let series = matches!(convention, StiffnessConvention::BallSeries { .. });
    let mut ids: Vec<u64> = b.id.clone();
    ids.sort_unstable();
    if let Some(w) = ids.windows(2).find(|w| w[0] == w[1]) {
        return Err(EngineError::DuplicateBall(w[0]));
    }
    for i in 0..b.len() {
        let bad = |key: &'static str, value: String, allowed: &str| EngineError::InvalidBall {
            id: b.id[i],
            key,
            value,
            allowed: allowed.to_string(),
        };
        let r = b.radius[i];
        if !(r.is_finite() && r > 0.0) {
            return Err(bad("radius", r.to_string(), "> 0 m"));
        }
        if !(b.mass[i].is_finite() && b.mass[i] > 0.0) {
            // The mass m = ρ·(4/3)πR³: a bad density, or a radius whose cube overflows.
            let volume = 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
            if !volume.is_finite() {
                return Err(bad(
                    "radius",
                    format!("{r:e} m"),
                    "> 0 m with a finite volume (4/3)πR³",
                ));
            }
            return Err(bad(
                "density",
                format!("mass {:e} kg at radius {r:e} m", b.mass[i]),
                "a density > 0 kg/m3 giving a finite mass",
            ));
        }
        if !b.position[i].is_finite() {
            return Err(bad("position", format!("{}", b.position[i]), "finite"));
        }
        if !b.velocity[i].is_finite() {
            return Err(bad("velocity", format!("{}", b.velocity[i]), "finite"));
        }
        if !b.angular_velocity[i].is_finite() {
            return Err(bad(
                "angular_velocity",
                format!("{}", b.angular_velocity[i]),
                "finite",
            ));
        }
        for (key, mu) in [
            ("friction", b.friction[i]),
            ("rolling_friction", b.rolling_friction[i]),
        ] {
            if !(mu.is_nan() || (mu.is_finite() && mu >= 0.0)) {
                return Err(bad(
                    key,
                    format!("{mu:e}"),
                    ">= 0 and finite (or none: the model's)",
                ));
            }
        }
        let e = b.emod[i];
        if !e.is_nan() {
            if !matches!(convention, StiffnessConvention::Deformability { .. }) {
                return Err(bad(
                    "emod",
                    format!("{e:e} Pa"),
                    "none: a ball's own modulus needs contact.convention = \"deformability\"",
                ));
            }
            if !(e.is_finite() && e > 0.0) {
                return Err(bad(
                    "emod",
                    format!("{e:e} Pa"),
                    "> 0 Pa and finite (or none: the model's)",
                ));
            }
        }
        for (key, k) in [("kn", b.kn[i]), ("ks", b.ks[i])] {
            if k.is_nan() {
                continue;
            }
            if !series {
                return Err(bad(
                    key,
                    format!("{k:e} N/m"),
                    "none: a ball's own stiffness needs contact.convention = \"ball_series\"",
                ));
            }
            if !(k.is_finite() && k >= 0.0) {
                return Err(bad(
                    key,
                    format!("{k:e} N/m"),
                    ">= 0 N/m and finite (or none: the model's)",
                ));
            }
        }
    }
    Ok(())
}

/// Notes `group` in `done`, refusing it (as `key`) when met before: the walls of one `what` (a
/// body, a servo) split by another wall.
fn first_time(done: &mut Vec<u64>, group: u64, key: &str, what: &str) -> Result<(), EngineError> {
    if done.contains(&group) {
        return Err(invalid(
            key,
            group,
            &format!("the walls of one {what} listed one after the other"),
        ));
    }
    done.push(group);
    Ok(())
}

/// The walls that move as one: [`validate_bodies`] and [`validate_servo_groups`].
pub fn validate_groups(walls: &[Wall]) -> Result<(), EngineError> {
    validate_bodies(walls)?;
    validate_servo_groups(walls)
}

/// The servos of several walls ([`crate::walls::Servo::group`]): each group's walls consecutive,
/// with one servo and one motion. Run after [`validate_wall`] on each.
pub fn validate_servo_groups(walls: &[Wall]) -> Result<(), EngineError> {
    let mut done: Vec<u64> = Vec::new();
    for r in crate::sim_walls::servo_groups(walls) {
        let lead = &walls[r.start];
        let Some(group) = lead.servo.and_then(|s| s.group) else {
            continue;
        };
        let key = |w: &Wall, k: &str| format!("wall {}: {}", w.id, k);
        first_time(&mut done, group, &key(lead, "servo.group"), "servo")?;
        let allowed = |what: &str| {
            format!(
                "{what}, as at the first wall of its servo (group {group}): the walls of one \
                 servo share it and their motion"
            )
        };
        for w in &walls[r.start + 1..r.end] {
            if w.servo != lead.servo {
                return Err(invalid(
                    &key(w, "servo"),
                    format!("{:?}", w.servo),
                    &allowed(&format!("{:?}", lead.servo)),
                ));
            }
            for (k, v, l) in [
                ("velocity", w.velocity, lead.velocity),
                (
                    "angular_velocity",
                    w.angular_velocity,
                    lead.angular_velocity,
                ),
                ("pivot", w.pivot, lead.pivot),
            ] {
                if v != l {
                    return Err(invalid(&key(w, k), v, &allowed(&l.to_string())));
                }
            }
        }
    }
    Ok(())
}

/// The walls with mass that make bodies of several walls ([`crate::wall_body::WallBody::group`]):
/// each group's walls consecutive, with equal bodies and motions, and free in all directions or
/// along an axis (their normals differ). Run after [`validate_wall`] on each.
pub fn validate_bodies(walls: &[Wall]) -> Result<(), EngineError> {
    let mut done: Vec<u64> = Vec::new();
    for r in crate::sim_walls::bodies(walls) {
        let lead = &walls[r.start];
        let Some(body) = &lead.body else { continue };
        let Some(group) = body.group else { continue };
        let key = |w: &Wall, k: &str| format!("wall {}: {}", w.id, k);
        first_time(&mut done, group, &key(lead, "group"), "body")?;
        if body.freedom == Freedom::Normal {
            return Err(invalid(
                &key(lead, "free"),
                "normal",
                "all or an axis for a body of several walls (their normals differ)",
            ));
        }
        for w in &walls[r.start + 1..r.end] {
            let b = w.body.as_ref().unwrap_or(body);
            // The first key in which the member differs from the body's first wall.
            macro_rules! same {
                ($k:expr, $v:expr, $l:expr, $f:literal) => {
                    if $v != $l {
                        return Err(invalid(
                            &key(w, $k),
                            format!($f, $v),
                            &format!(
                                concat!(
                                    $f,
                                    ", as at the first wall of its body (group {}): the walls of ",
                                    "one body share their mass, load, freedom and motion"
                                ),
                                $l, group
                            ),
                        ));
                    }
                };
            }
            same!("mass", b.mass, body.mass, "{}");
            same!("applied_force", b.applied_force, body.applied_force, "{}");
            same!("free", b.freedom, body.freedom, "{:?}");
            same!("spin_axis", b.spin_axis, body.spin_axis, "{:?}");
            same!(
                "moment_of_inertia",
                b.moment_of_inertia,
                body.moment_of_inertia,
                "{}"
            );
            same!(
                "applied_moment",
                b.applied_moment,
                body.applied_moment,
                "{}"
            );
            same!("velocity", w.velocity, lead.velocity, "{}");
            same!(
                "angular_velocity",
                w.angular_velocity,
                lead.angular_velocity,
                "{}"
            );
            same!("pivot", w.pivot, lead.pivot, "{}");
        }
    }
    Ok(())
}

/// A well-formed wall (unit normal, positive sizes and stiffnesses, a sound servo); normalises
/// its vectors in place.
pub fn validate_wall(w: &mut Wall) -> Result<(), EngineError> {
    use crate::walls::{ServoTarget, WallShape};
    let key = |k: &str| format!("wall {}: {}", w.id, k);
    let unit = |v: DVec3, k: &str| -> Result<DVec3, EngineError> {
        // Scaled by its largest component first, so that no finite non-zero vector overflows or
        // underflows on the way (a normal of [0, 0, 1e308] or [0, 0, 1e-320] is a direction).
        let l = v.length();
        if l.is_finite() && l >= f64::MIN_POSITIVE {
            return Ok(v / l);
        }
        let m = v.abs().max_element();
        if !(v.is_finite() && m > 0.0) {
            return Err(invalid(&key(k), v, "non-zero finite vector"));
        }
        let u = v / m;
        Ok(u / u.length())
    };
    match &mut w.shape {
        WallShape::Plane { point, normal } => {
            if !point.is_finite() {
                return Err(invalid(&key("point"), *point, "finite"));
            }
            *normal = unit(*normal, "normal")?;
        }
        WallShape::Rectangle {
            center,
            normal,
            axis_u,
            half_u,
            half_v,
        } => {
            if !center.is_finite() {
                return Err(invalid(&key("center"), *center, "finite"));
            }
            *normal = unit(*normal, "normal")?;
            let u = *axis_u - axis_u.dot(*normal) * *normal;
            let l = u.length();
            if !(l.is_finite() && l > 1e-12 * axis_u.length()) {
                return Err(invalid(
                    &key("axis_u"),
                    *axis_u,
                    "a finite vector not parallel to the normal",
                ));
            }
            *axis_u = u / l;
            for (k, v) in [("half_u", *half_u), ("half_v", *half_v)] {
                if !(v.is_finite() && v > 0.0) {
                    return Err(invalid(&key(k), v, "> 0 m"));
                }
            }
        }
        WallShape::Disk {
            center,
            normal,
            radius,
        } => {
            if !center.is_finite() {
                return Err(invalid(&key("center"), *center, "finite"));
            }
            *normal = unit(*normal, "normal")?;
            if !(radius.is_finite() && *radius > 0.0) {
                return Err(invalid(&key("radius"), *radius, "> 0 m"));
            }
        }
        WallShape::Cylinder {
            center,
            axis,
            radius,
            half_length,
            ..
        } => {
            if !center.is_finite() {
                return Err(invalid(&key("center"), *center, "finite"));
            }
            *axis = unit(*axis, "axis")?;
            for (k, v) in [("radius", *radius), ("half_length", *half_length)] {
                if !(v.is_finite() && v > 0.0) {
                    return Err(invalid(&key(k), v, "> 0 m"));
                }
            }
        }
        WallShape::Triangle { vertices, normal } => {
            let Some(WallShape::Triangle { normal: n, .. }) = crate::mesh::triangle(*vertices)
            else {
                return Err(invalid(
                    &key("vertices"),
                    format!("{vertices:?}"),
                    "three finite points not on one line",
                ));
            };
            *normal = n;
        }
    }
    for (k, v) in [
        ("kn", w.kn),
        ("ks", w.ks),
        ("friction", w.friction),
        ("rolling_friction", w.rolling_friction),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(invalid(&key(k), v, ">= 0"));
        }
    }
    if !w.velocity.is_finite() {
        return Err(invalid(&key("velocity"), w.velocity, "finite"));
    }
    if !w.angular_velocity.is_finite() {
        return Err(invalid(
            &key("angular_velocity"),
            w.angular_velocity,
            "finite",
        ));
    }
    if !w.pivot.is_finite() {
        return Err(invalid(&key("pivot"), w.pivot, "finite"));
    }
    if let Some(b) = &mut w.body {
        if !(b.mass.is_finite() && b.mass > 0.0) {
            return Err(invalid(&key("mass"), b.mass, "> 0 kg"));
        }
        if !b.applied_force.is_finite() {
            return Err(invalid(&key("applied_force"), b.applied_force, "finite"));
        }
        if let Freedom::Axis(a) = &mut b.freedom {
            *a = unit(*a, "free_axis")?;
        }
        if let Some(a) = &mut b.spin_axis {
            *a = unit(*a, "spin_axis")?;
            let i = b.moment_of_inertia;
            if !(i.is_finite() && i > 0.0) {
                return Err(invalid(
                    &key("moment_of_inertia"),
                    i,
                    "> 0 kg·m² with a spin axis",
                ));
            }
            if !b.applied_moment.is_finite() {
                return Err(invalid(&key("applied_moment"), b.applied_moment, "finite"));
            }
        } else if b.applied_moment != 0.0 {
            return Err(invalid(
                &key("applied_moment"),
                b.applied_moment,
                "0 without a spin axis (the wall turns only as prescribed)",
            ));
        }
        if w.servo.is_some() {
            return Err(invalid(
                &key("mass"),
                b.mass,
                "none with a servo (a wall is moved either by its servo or by its forces)",
            ));
        }
    }
    if let Some(s) = &mut w.servo {
        if !(s.gain_factor > 0.0 && s.gain_factor <= 1.0) {
            return Err(invalid(
                &key("servo.gain_factor"),
                s.gain_factor,
                "0 < alpha <= 1",
            ));
        }
        if !(s.max_velocity.is_finite() && s.max_velocity > 0.0) {
            return Err(invalid(
                &key("servo.max_velocity"),
                s.max_velocity,
                "> 0 m/s",
            ));
        }
        let t = match s.target {
            ServoTarget::Force(f) | ServoTarget::Stress(f) => f,
        };
        if !t.is_finite() {
            return Err(invalid(&key("servo target"), t, "finite"));
        }
        if let Some(d) = s.direction {
            if !w.shape.is_flat() {
                return Err(invalid(
                    &key("servo.direction"),
                    d,
                    "none for a cylinder (its servo moves its radius)",
                ));
            }
            if !(d.is_finite() && d != DVec3::ZERO) {
                return Err(invalid(
                    &key("servo.direction"),
                    d,
                    "a finite non-zero vector",
                ));
            }
            s.direction = Some(d.normalize());
        } else if s.group.is_some() {
            return Err(invalid(
                &key("servo.direction"),
                "none",
                "a direction for a servo of several walls (their normals differ)",
            ));
        }
        let stress = matches!(s.target, ServoTarget::Stress(_));
        if stress && s.group.is_some() && !(s.area.is_finite() && s.area > 0.0) {
            return Err(invalid(
                &key("servo.area"),
                s.area,
                "> 0 m2 (required for a servo of several walls with a target stress)",
            ));
        }
        // A cylinder's target stress acts on its side area, 2πR·2L as R changes.
        if stress && w.shape.is_flat() {
            if s.area <= 0.0 {
                if let Some(a) = w.shape.area() {
                    s.area = a;
                }
            }
            if !(s.area.is_finite() && s.area > 0.0) {
                return Err(invalid(
                    &key("servo.area"),
                    s.area,
                    "> 0 m2 (required for a plane with a target stress)",
                ));
            }
        }
    }
    Ok(())
}
