//! Walls that turn: the rigid motion of the wall itself, a ball rolling on a turntable, a ball
//! sliding off a tilting table at the friction angle, a paddle sweeping round onto a ball far
//! from it at the last neighbour rebuild, and the energy balance of the turning wall's work.

mod common;

use common::{config, plane, RHO};
use soildem_engine::*;
use std::f64::consts::PI;

/// A rectangle turning about a pivot while the pivot translates: after many steps its normal,
/// axis and centre are the rigid rotation of the start's (the per-step turns compose without
/// drift).
#[test]
fn a_turning_rectangle_follows_its_rigid_motion() {
    let (c0, n0, u0) = (
        DVec3::new(0.3, 0.1, 0.0),
        DVec3::new(0.0, 1.0, 1.0).normalize(),
        DVec3::X,
    );
    let shape = WallShape::Rectangle {
        center: c0,
        normal: n0,
        axis_u: u0,
        half_u: 0.05,
        half_v: 0.02,
    };
    let mut wall = Wall::new(1, shape, 1e4, 5e3, 0.3);
    let pivot0 = DVec3::new(0.2, 0.0, 0.0);
    wall.pivot = pivot0;
    wall.velocity = DVec3::new(0.01, 0.0, -0.02);
    let axis = DVec3::new(0.2, -0.5, 1.0).normalize();
    wall.angular_velocity = 3.0 * axis;
    let mut balls = Balls::new();
    balls.push(1, DVec3::new(5.0, 5.0, 5.0), 0.01, RHO);
    let dt = 1e-4;
    let mut sim = Simulation::new(config(1e4, 5e3, 0.3, dt), balls, vec![wall]).unwrap();
    let steps = 20_000;
    sim.run(steps).unwrap();
    let t = steps as f64 * dt;
    let q = glam::DQuat::from_axis_angle(axis, 3.0 * t);
    let w = &sim.walls()[0];
    let pivot = pivot0 + DVec3::new(0.01, 0.0, -0.02) * t;
    let WallShape::Rectangle {
        center,
        normal,
        axis_u,
        ..
    } = w.shape
    else {
        unreachable!()
    };
    let err = [
        (w.pivot - pivot).length(),
        (center - (pivot + q * (c0 - pivot0))).length(),
        (normal - q * n0).length(),
        (axis_u - q * u0).length(),
    ];
    eprintln!("after 6 rad: pivot, centre, normal, axis off by {err:?}");
    // Measured: 2e-14 m, 7e-14 m, 2e-13, 4e-14 (the rounding of 20,000 composed turns).
    assert!(err.iter().all(|e| *e < 1e-11), "{err:?}");
    assert!((normal.dot(axis_u)).abs() < 1e-14 && (normal.length() - 1.0).abs() < 1e-14);
    assert!((w.displacement - DVec3::new(0.01, 0.0, -0.02) * t).length() < 1e-14);
}

const R: f64 = 0.01;
const KN: f64 = 1e4;

fn mass() -> f64 {
    RHO * 4.0 / 3.0 * PI * R.powi(3)
}

/// A ball resting at `x` (its centre at the static overlap above the plane z = 0).
fn resting_ball(x: f64, y: f64, g: f64) -> Balls {
    let mut balls = Balls::new();
    balls.push(1, DVec3::new(x, y, R - mass() * g / KN), R, RHO);
    balls
}

/// A solid sphere rolling without slip on a turntable turning at Ω: its velocity turns at 2Ω/7
/// (m dv/dt = F, I dω/dt = −R ẑ × F and the rolling condition give dv/dt = (2/7) Ω ẑ × v).
/// The ball starts at rest; friction sets it rolling within a few tens of milliseconds.
#[test]
fn a_ball_on_a_turntable_turns_its_velocity_at_two_sevenths_of_the_table() {
    let (g, omega, dt) = (9.81, 7.0, 5e-5);
    let mut cfg = config(KN, 0.5 * KN, 0.5, dt);
    cfg.gravity = DVec3::new(0.0, 0.0, -g);
    // Dashpots damp the shear spring's oscillation left by the start; they act only while the
    // contact point moves against the table, so not on the steady rolling.
    cfg.dashpot = Some(Dashpot {
        normal_ratio: 0.5,
        shear_ratio: 0.5,
        mode: DashpotMode::Full,
    });
    let mut table = plane(1, DVec3::ZERO, DVec3::Z, KN, 0.5 * KN, 0.5);
    table.angular_velocity = DVec3::new(0.0, 0.0, omega);
    let mut sim = Simulation::new(cfg, resting_ball(0.05, 0.0, g), vec![table]).unwrap();
    let angle = |sim: &Simulation| {
        let v = sim.balls().velocity[0];
        v.y.atan2(v.x)
    };
    sim.run(4_000).unwrap(); // 0.2 s: rolling by now
    let (a0, t0) = (angle(&sim), sim.time());
    let mut turned = 0.0;
    let mut last = a0;
    for _ in 0..10 {
        sim.run(1_000).unwrap();
        let a = angle(&sim);
        turned += (a - last + PI).rem_euclid(2.0 * PI) - PI;
        last = a;
    }
    let rate = turned / (sim.time() - t0);
    // The rolling condition holds at the contact point, d = R − δ below the centre (δ = mg/k_n,
    // the static overlap): dv/dt = Ω ẑ × v / (1 + m d²/I), 2Ω/7 at d = R.
    let d = R - mass() * g / KN;
    let expected = omega / (1.0 + 2.5 * (d / R).powi(2));
    let c = sim.wall_contacts().iter().find(|c| c.is_active()).unwrap();
    eprintln!(
        "velocity turns at {rate:.7} rad/s (Ω/(1 + m d²/I) = {expected:.7}, 2Ω/7 = {:.7}), sliding {}",
        2.0 * omega / 7.0,
        c.is_sliding()
    );
    assert!(!c.is_sliding());
    // Measured: 2e-6 relative (the shear spring's creep; 1.5e-3 above 2Ω/7 from the overlap).
    assert!((rate - expected).abs() < 1e-5 * expected, "rate {rate}");
}

/// The turntable's work, −M·ω_w summed over the steps (M the balls' moment on the table about
/// its pivot), balances the ball's kinetic and strain energy and the slip of its start: the
/// residual is the leapfrog's, first order in Δt (no dashpots here: their work is summed from
/// half-step velocities, physics.md §7).
#[test]
fn a_turning_wall_s_work_balances_the_energy() {
    let residual = |dt: f64| {
        let g = 9.81;
        let mut cfg = config(KN, 0.5 * KN, 0.5, dt);
        cfg.gravity = DVec3::new(0.0, 0.0, -g);
        let mut table = plane(1, DVec3::ZERO, DVec3::Z, KN, 0.5 * KN, 0.5);
        table.angular_velocity = DVec3::new(0.0, 0.0, 7.0);
        let mut sim = Simulation::new(cfg, resting_ball(0.05, 0.0, g), vec![table]).unwrap();
        sim.run((0.7 / dt).round() as u64).unwrap();
        let e = sim.energy();
        eprintln!(
            "dt {dt:e}: table's work {:.6e} J, kinetic {:.6e} J, slip {:.6e} J, residual {:.3e} J",
            e.boundary_work,
            e.kinetic,
            e.slip,
            e.residual()
        );
        assert!(e.boundary_work > 1e-4, "{e:?}");
        e.residual() / e.boundary_work
    };
    let (coarse, fine) = (residual(5e-5), residual(2.5e-5));
    // Measured: −7.5e-4 and −3.8e-4 of the work.
    assert!(coarse.abs() < 2e-3, "residual {coarse}");
    assert!((fine / coarse - 0.5).abs() < 0.1, "{coarse} → {fine}");
}

/// A ball that cannot roll, on a table tilting slowly about an axis through its contact: it
/// sticks while tan θ < μ and slides once tan θ > μ.
#[test]
fn a_ball_slides_off_a_tilting_table_at_the_friction_angle() {
    let (g, mu, tilt_rate, dt) = (9.81, 0.3, 0.05, 1e-4);
    let mut cfg = config(KN, 0.5 * KN, mu, dt);
    cfg.gravity = DVec3::new(0.0, 0.0, -g);
    cfg.local_damping = 0.7;
    let mut balls = resting_ball(0.0, 0.0, g);
    balls.fixity[0] = FIX_ROTATION;
    let shape = WallShape::Rectangle {
        center: DVec3::ZERO,
        normal: DVec3::Z,
        axis_u: DVec3::X,
        half_u: 0.1,
        half_v: 0.1,
    };
    let mut table = Wall::new(1, shape, KN, 0.5 * KN, mu);
    table.angular_velocity = DVec3::new(tilt_rate, 0.0, 0.0);
    let mut sim = Simulation::new(cfg, balls, vec![table]).unwrap();
    let sliding = |sim: &Simulation| sim.wall_contacts().iter().any(|c| c.is_sliding());
    while !sliding(&sim) {
        assert!(sim.time() < 10.0, "no slide by 10 s");
        sim.step().unwrap();
    }
    let theta = tilt_rate * sim.time();
    let n = sim.walls()[0].shape.normal();
    eprintln!(
        "slides at θ = {:.6} rad (atan μ = {:.6}), normal {n}",
        theta,
        mu.atan()
    );
    assert!((n.z - theta.cos()).abs() < 1e-12);
    // Measured: 3.2e-5 rad before atan μ (the ball's small oscillation on the shear spring).
    assert!((theta - mu.atan()).abs() < 2e-4, "θ = {theta}");
    // And it does slide: 0.6 s later it has moved down the slope (−y side).
    sim.run(6_000).unwrap();
    let y = sim.balls().position[0].y;
    assert!(y < -0.005, "y = {y}");
}

/// A paddle spinning about its centre onto a ball far beyond the detection margin and skin when
/// the neighbour list was last built. Neither the ball nor the paddle's centre moves, so only the
/// rebuild test's count of the paddle's turn brings the contact in: the ball is struck, not
/// passed through.
#[test]
fn a_spinning_paddle_strikes_a_ball_it_was_far_from() {
    let dt = 1e-5;
    let (arm, r, omega) = (0.05, 0.005, 14.0);
    let mut balls = Balls::new();
    let at = 60f64.to_radians();
    balls.push(1, DVec3::new(arm * at.cos(), arm * at.sin(), 0.0), r, RHO);
    let shape = WallShape::Rectangle {
        center: DVec3::ZERO,
        normal: DVec3::Y,
        axis_u: DVec3::X,
        half_u: 0.07,
        half_v: 0.01,
    };
    let mut paddle = Wall::new(1, shape, 1e4, 5e3, 0.0);
    paddle.angular_velocity = DVec3::new(0.0, 0.0, omega);
    let mut sim = Simulation::new(config(1e4, 5e3, 0.0, dt), balls, vec![paddle]).unwrap();
    let mut deepest: f64 = 0.0;
    for _ in 0..10_000 {
        sim.step().unwrap();
        for c in sim.wall_contacts() {
            deepest = deepest.min(c.gap);
        }
    }
    let v = sim.balls().velocity[0];
    eprintln!(
        "struck: speed {:.4} m/s (the paddle {:.2} m/s at the ball), deepest overlap {:.3e} m, {} rebuilds",
        v.length(),
        omega * arm,
        -deepest,
        sim.state.rebuilds
    );
    // Measured: 1.40 m/s (an elastic blow from a paddle moving at ωr = 0.7 m/s), overlap 2.6e-4 m.
    assert!(v.length() > 1.0, "v = {v}");
    assert!(-deepest < 0.1 * r, "overlap {}", -deepest);
}

/// The same turntable on one and two threads, and resumed from a checkpoint halfway: the same bits.
#[test]
fn turning_walls_are_deterministic_and_restart_exactly() {
    let run = |threads: usize, split: bool| {
        let (g, dt) = (9.81, 5e-5);
        let mut cfg = config(KN, 0.5 * KN, 0.5, dt);
        cfg.gravity = DVec3::new(0.0, 0.0, -g);
        cfg.threads = threads;
        let mut table = plane(1, DVec3::ZERO, DVec3::Z, KN, 0.5 * KN, 0.5);
        table.angular_velocity = DVec3::new(0.3, 0.0, 5.0);
        table.pivot = DVec3::new(0.0, 0.0, -0.01);
        let mut sim = Simulation::new(cfg, resting_ball(0.03, 0.01, g), vec![table]).unwrap();
        if split {
            sim.run(500).unwrap();
            let bytes = sim.checkpoint_bytes().unwrap();
            sim = Simulation::from_checkpoint_bytes(
                &bytes,
                Some(threads),
                std::path::Path::new("mem"),
            )
            .unwrap();
            sim.run(500).unwrap();
        } else {
            sim.run(1_000).unwrap();
        }
        (
            sim.balls().position[0],
            sim.balls().velocity[0],
            sim.walls()[0].clone(),
        )
    };
    let a = run(1, false);
    assert_eq!(a, run(2, false));
    assert_eq!(a, run(1, true));
}
