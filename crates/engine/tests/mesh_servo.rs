//! One servo for several walls (`Servo::group`: a mesh's facets, physics.md §4.2): a platen of
//! two facets under a servo moves bit for bit as the rectangle under the same servo; a roof of two
//! inclined facets pressed down onto two held balls converges geometrically at the rate the
//! summed stiffness predicts, 1 − α cos²θ; a restart ends bit for bit as an uninterrupted run;
//! and bad groups are refused by name.

mod common;

use common::{config, RHO};
use soildem_engine::mesh::triangle;
use soildem_engine::*;

const R: f64 = 0.01;
const KN: f64 = 1e4;

/// A servo holding the force `f` [N] with gain `alpha`, moving along `direction`, shared by
/// `group`.
fn servo(f: f64, alpha: f64, direction: Option<DVec3>, group: Option<u64>) -> Servo {
    Servo {
        target: ServoTarget::Force(f),
        gain_factor: alpha,
        max_velocity: 10.0,
        area: 0.0,
        direction,
        group,
    }
}

/// Held balls at the points `at`.
fn held_balls(at: &[DVec3]) -> Balls {
    let mut balls = Balls::new();
    for (i, x) in at.iter().enumerate() {
        let b = balls.push(i as u64 + 1, *x, R, RHO);
        balls.fixity[b] = FIX_TRANSLATION | FIX_ROTATION;
    }
    balls
}

/// Walls of id 1 on the triangles `corners`, each turned to face along `facing` and given `s`.
fn facets(corners: Vec<[DVec3; 3]>, facing: impl Fn(usize) -> DVec3, s: Servo) -> Vec<Wall> {
    corners
        .into_iter()
        .enumerate()
        .map(|(i, mut v)| {
            if triangle(v).unwrap().normal().dot(facing(i)) < 0.0 {
                v.swap(1, 2);
            }
            let mut w = Wall::new(1, triangle(v).unwrap(), KN, 0.5 * KN, 0.0);
            w.pivot = DVec3::ZERO;
            w.servo = Some(s);
            w
        })
        .collect()
}

/// The square platen [−0.05, 0.05]² at height `z`, facing down, as two facets split along its
/// diagonal, sharing the servo `s`.
fn facet_platen(z: f64, s: Servo) -> Vec<Wall> {
    let p = |x: f64, y: f64| DVec3::new(x, y, z);
    let corners = vec![
        [p(-0.05, -0.05), p(0.05, 0.05), p(0.05, -0.05)],
        [p(-0.05, -0.05), p(-0.05, 0.05), p(0.05, 0.05)],
    ];
    facets(corners, |_| -DVec3::Z, s)
}

/// A platen of two facets under one servo (direction −z, the platen's normal), pressing on a
/// held ball below one facet and on one below its seam, moves as the rectangle under the same
/// servo bit for bit: the facets' summed force and stiffness are the one facet's.
#[test]
fn a_platen_of_two_facets_under_one_servo_moves_as_the_rectangle() {
    let z0 = R + 1e-4;
    let cfg = config(KN, 0.5 * KN, 0.0, 1e-5);
    for spot in [DVec3::new(0.02, -0.01, 0.0), DVec3::new(0.01, 0.01, 0.0)] {
        let mut mesh = Simulation::new(
            cfg.clone(),
            held_balls(&[spot]),
            facet_platen(z0, servo(2.0, 0.5, Some(-DVec3::Z), Some(7))),
        )
        .unwrap();
        let mut rect = common::platen(z0, 0.0, KN);
        rect.body = None;
        rect.servo = Some(servo(2.0, 0.5, None, None));
        let mut rect = Simulation::new(cfg.clone(), held_balls(&[spot]), vec![rect]).unwrap();
        for _ in 0..2_000 {
            mesh.step().unwrap();
            rect.step().unwrap();
            let (a, b) = (&mesh.walls()[0], &mesh.walls()[1]);
            assert_eq!(a.velocity, b.velocity);
            assert_eq!(a.velocity, rect.walls()[0].velocity);
            assert_eq!(a.shape.origin().z, rect.walls()[0].shape.origin().z);
        }
        let f: f64 = mesh.walls().iter().map(|w| w.force.z).sum();
        eprintln!(
            "two-facet platen under a servo, ball at {spot:?}: holds {f:.12} N (target 2 N); \
             moved {:.6e} m",
            mesh.walls()[0].displacement.z
        );
        assert!((f - 2.0).abs() < 1e-9, "{f}");
        assert_eq!(mesh.energy().boundary_work, rect.energy().boundary_work);
    }
}

/// The roof of two facets meeting at the ridge x = 0, z = `z`, each inclined at θ to the
/// horizontal, facing down and out, sharing the servo `s`.
fn roof(z: f64, theta: f64, s: Servo) -> Vec<Wall> {
    let (l, w) = (0.05, 0.05);
    let p = |x: f64, y: f64| DVec3::new(x, y, z - x.abs() * theta.tan());
    let corners = vec![
        [p(-l, -w), p(-l, w), p(0.0, 0.0)],
        [p(l, -w), p(l, w), p(0.0, 0.0)],
    ];
    let facing = move |i: usize| {
        let side = if i == 0 { 1.0 } else { -1.0 };
        DVec3::new(side * theta.sin(), 0.0, -theta.cos())
    };
    facets(corners, facing, s)
}

/// The roof pressed down (d = −z) onto two held balls at x = ±a, one under each facet, each
/// overlapping it by δ₀, no friction. A move Δ along d presses each contact by Δcosθ along its
/// normal and adds k_n cos²θ·Δ to the force along d, while the servo's K^c is the summed normal
/// stiffness 2k_n: the error F^t − F^c shrinks by 1 − α cos²θ each step (physics.md §8.7 with
/// the stiffness along d).
fn roof_on_two_balls(theta: f64, alpha: f64, target: f64) -> Simulation {
    let (z, a, d0) = (0.05, 0.02, 1e-5);
    let n = |side: f64| DVec3::new(side * theta.sin(), 0.0, -theta.cos());
    // The surface point above x = ∓a, and the ball's centre R − δ₀ from it along the normal.
    let surface = |x: f64| DVec3::new(x, 0.0, z - x.abs() * theta.tan());
    let balls = held_balls(&[
        surface(-a) + (R - d0) * n(1.0),
        surface(a) + (R - d0) * n(-1.0),
    ]);
    let s = servo(target, alpha, Some(-DVec3::Z), Some(1));
    Simulation::new(config(KN, 0.5 * KN, 0.0, 1e-5), balls, roof(z, theta, s)).unwrap()
}

/// The compressive force of the balls on the roof along d = −z [N].
fn roof_push(sim: &Simulation) -> f64 {
    sim.walls().iter().map(|w| w.force.z).sum()
}

#[test]
fn a_roof_under_one_servo_converges_at_the_rate_of_its_stiffness_along_the_direction() {
    let (alpha, target) = (0.5, 1.0);
    for theta in [0.0_f64, 30f64.to_radians(), 50f64.to_radians()] {
        let mut sim = roof_on_two_balls(theta, alpha, target);
        sim.step().unwrap();
        let mut errs = vec![target - roof_push(&sim)];
        for _ in 0..14 {
            sim.step().unwrap();
            errs.push(target - roof_push(&sim));
        }
        let expected = 1.0 - alpha * theta.cos().powi(2);
        let worst = errs
            .windows(2)
            .map(|e| (e[1] / e[0] - expected).abs())
            .fold(0.0, f64::max);
        eprintln!(
            "roof at θ = {:.0}°: error {:.3e} → {:.3e} N in 14 steps; ratio {expected:.6} \
             expected, worst deviation {worst:.2e}",
            theta.to_degrees(),
            errs[0],
            errs[14]
        );
        assert!(worst < 1e-6, "θ = {theta}: {worst}");
        // One velocity, along d only; the sideways forces cancel.
        let (a, b) = (&sim.walls()[0], &sim.walls()[1]);
        assert_eq!(a.velocity, b.velocity);
        assert_eq!((a.velocity.x, a.velocity.y), (0.0, 0.0));
        assert_eq!(a.contact_count + b.contact_count, 2);
        sim.run(500).unwrap();
        assert!((roof_push(&sim) - target).abs() < 1e-9 * target);
    }
}

/// The roof stopped half way to its target and restarted from a checkpoint ends bit for bit as
/// the uninterrupted run.
#[test]
fn a_servo_of_several_walls_restarts_bit_for_bit() {
    let setup = || roof_on_two_balls(0.5, 0.3, 1.0);
    let mut whole = setup();
    whole.run(40).unwrap();
    let mut first = setup();
    first.run(15).unwrap();
    let dir = std::env::temp_dir().join(format!("soildem-mesh-servo-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("roof.ckpt");
    first.save_checkpoint(&path).unwrap();
    let mut second = Simulation::load_checkpoint(&path, None).unwrap();
    std::fs::remove_dir_all(&dir).ok();
    second.run(25).unwrap();
    for (a, b) in whole.walls().iter().zip(second.walls()) {
        assert_eq!(a.shape, b.shape);
        assert_eq!(a.velocity, b.velocity);
        assert_eq!(a.force, b.force);
    }
    assert_eq!(whole.energy().boundary_work, second.energy().boundary_work);
}

/// A servo of several walls without a direction, with a target stress but no area, split by
/// another wall, or with members that differ is refused, naming the key.
#[test]
fn bad_servo_groups_are_refused_by_name() {
    let cfg = config(KN, 0.5 * KN, 0.0, 1e-5);
    let balls = || held_balls(&[DVec3::ZERO]);
    let refused = |walls: Vec<Wall>, key: &str| {
        let e = Simulation::new(cfg.clone(), balls(), walls)
            .err()
            .expect("refused")
            .to_string();
        assert!(e.contains(key), "{e}");
        eprintln!("refused: {e}");
    };
    let platen = |s: Servo| facet_platen(0.05, s);
    refused(platen(servo(1.0, 0.5, None, Some(1))), "servo.direction");
    let stress = Servo {
        target: ServoTarget::Stress(1e3),
        ..servo(1.0, 0.5, Some(-DVec3::Z), Some(1))
    };
    refused(platen(stress), "servo.area");
    refused(
        platen(servo(1.0, 0.5, Some(DVec3::ZERO), Some(1))),
        "servo.direction",
    );
    let mut split = platen(servo(1.0, 0.5, Some(-DVec3::Z), Some(1)));
    split.insert(1, common::plane(2, DVec3::ZERO, DVec3::Z, KN, KN, 0.0));
    split.push(split[0].clone());
    refused(split, "servo.group");
    let mut unequal = platen(servo(1.0, 0.5, Some(-DVec3::Z), Some(1)));
    unequal[1].servo.as_mut().unwrap().gain_factor = 0.4;
    refused(unequal, "wall 1: servo");
    let mut moving = platen(servo(1.0, 0.5, Some(-DVec3::Z), Some(1)));
    moving[1].velocity = DVec3::X;
    refused(moving, "wall 1: velocity");
    let mut tube = common::x_tube(0.1, KN, KN, 0.0);
    tube.servo = Some(servo(1.0, 0.5, Some(DVec3::Z), None));
    refused(vec![tube], "servo.direction");
    // A direction is normalised; one wall may take one across its normal.
    let mut w = platen(servo(1.0, 0.5, Some(DVec3::new(0.0, 0.0, -2.0)), Some(1)));
    w.truncate(1);
    let sim = Simulation::new(cfg.clone(), balls(), w).unwrap();
    assert_eq!(sim.walls()[0].servo.unwrap().direction, Some(-DVec3::Z));
}
