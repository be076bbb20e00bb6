//! Cylindrical walls: a ball rolling in a trough with the period of a rolling pendulum, a ball
//! riding in a turning drum at the friction angle (and the drum's torque), a ball pressed on a
//! post from outside, the tube's open ends, and the servo on the radius with its work.

mod common;

use common::{config, RHO};
use soildem_engine::*;
use std::f64::consts::PI;

const R: f64 = 0.01;
const KN: f64 = 1e4;
const G: f64 = 9.81;

fn mass() -> f64 {
    RHO * 4.0 / 3.0 * PI * R.powi(3)
}

/// A tube about the x axis through the origin, radius `rc`, the balls inside.
fn tube(rc: f64, mu: f64) -> Wall {
    common::x_tube(rc, KN, 0.5 * KN, mu)
}

/// A ball at angle `phi` from the bottom of the tube of radius `rc`, at the static overlap.
fn ball_in(rc: f64, phi: f64) -> Balls {
    let l = rc - R + mass() * G / KN;
    let mut balls = Balls::new();
    balls.push(1, DVec3::new(0.0, l * phi.sin(), -l * phi.cos()), R, RHO);
    balls
}

/// A solid sphere rolling without slip at the bottom of a horizontal tube of radius R_c swings
/// with T = 2π√(7(R_c − R)/(5g)) for small amplitudes.
#[test]
fn a_ball_rolls_in_a_trough_with_the_period_of_a_rolling_pendulum() {
    let (rc, dt) = (0.1, 5e-5);
    let mut cfg = config(KN, 0.5 * KN, 0.8, dt);
    cfg.gravity = DVec3::new(0.0, 0.0, -G);
    let mut sim = Simulation::new(cfg, ball_in(rc, 0.05), vec![tube(rc, 0.8)]).unwrap();
    // Times the ball crosses the bottom (y = 0) going the same way.
    let mut crossings = Vec::new();
    let mut y0 = sim.balls().position[0].y;
    while crossings.len() < 4 {
        sim.step().unwrap();
        let y = sim.balls().position[0].y;
        if y0 > 0.0 && y <= 0.0 {
            crossings.push(sim.time() - dt * y / (y - y0));
        }
        y0 = y;
        assert!(sim.time() < 5.0);
    }
    let period = (crossings[3] - crossings[0]) / 3.0;
    let expected = 2.0 * PI * (7.0 * (rc - R) / (5.0 * G)).sqrt();
    let slipping = sim.wall_contacts().iter().any(|c| c.is_sliding());
    eprintln!("rolling pendulum: T = {period:.6} s (2π√(7(Rc − R)/5g) = {expected:.6} s), sliding {slipping}");
    assert!(!slipping);
    // Measured: 5.3e-4 above (the overlap lengthens the path and shortens the arm).
    assert!((period / expected - 1.0).abs() < 2e-3, "T = {period}");
}

/// A ball that cannot roll in a drum turning about its axis is carried up the side until it
/// slides as fast as the drum turns under it: at rest where tan θ = μ, θ from the bottom. The
/// ball's force on the drum is then its weight, at the contact point: a moment mgR_c sin θ about
/// the axis, the torque that turns the drum.
#[test]
fn a_ball_in_a_turning_drum_rides_at_the_friction_angle() {
    let (rc, mu, dt) = (0.1, 0.3, 5e-5);
    let mut cfg = config(KN, 0.5 * KN, mu, dt);
    cfg.gravity = DVec3::new(0.0, 0.0, -G);
    cfg.local_damping = 0.7;
    let mut balls = ball_in(rc, 0.0);
    balls.fixity[0] = FIX_ROTATION;
    let mut drum = tube(rc, mu);
    drum.angular_velocity = DVec3::new(1.0, 0.0, 0.0);
    let mut sim = Simulation::new(cfg, balls, vec![drum]).unwrap();
    sim.run(160_000).unwrap(); // 8 s
    let x = sim.balls().position[0];
    let theta = x.y.atan2(-x.z);
    let w = &sim.walls()[0];
    let m = mass();
    eprintln!(
        "rides at θ = {theta:.7} rad ({:.2e} off atan μ); force {} N (weight {:.6e} N); moment {} N·m",
        theta - mu.atan(),
        w.force,
        m * G,
        w.moment
    );
    assert!(sim.wall_contacts().iter().any(|c| c.is_sliding()));
    // Measured after 8 s: θ to 1.4e-9 rad, the force to 1.4e-9 of the weight (settling on the
    // springs under local damping; 1.6e-5 rad and 1e-4 after 3 s).
    assert!((theta - mu.atan()).abs() < 1e-7, "θ = {theta}");
    assert!((w.force - DVec3::new(0.0, 0.0, -m * G)).length() < 1e-7 * m * G);
    let torque = -m * G * rc * mu.atan().sin();
    assert!(
        (w.moment.x - torque).abs() < 1e-6 * torque.abs(),
        "{}",
        w.moment
    );
}

/// A post (the balls outside) and a ball pushed onto it by a constant force: it rests at the
/// overlap F/k_n, the post carrying F. Past the tube's open end, nothing touches.
#[test]
fn a_ball_pressed_on_a_post_and_one_past_its_end() {
    let shape = WallShape::Cylinder {
        center: DVec3::ZERO,
        axis: DVec3::Z,
        radius: 0.02,
        half_length: 0.05,
        inside: false,
    };
    let post = Wall::new(1, shape, KN, 0.5 * KN, 0.0);
    let mut cfg = config(KN, 0.5 * KN, 0.0, 5e-5);
    cfg.local_damping = 0.7;
    let mut balls = Balls::new();
    balls.push(1, DVec3::new(0.0, 0.02 + R, 0.01), R, RHO);
    balls.push(2, DVec3::new(0.0, 0.02 + 0.5 * R, 0.05 + 1.01 * R), R, RHO);
    let f = 0.3;
    balls.applied_force[0] = DVec3::new(0.0, -f, 0.0);
    let mut sim = Simulation::new(cfg, balls, vec![post]).unwrap();
    sim.run(20_000).unwrap();
    let y = sim.balls().position[0].y;
    let overlap = 0.02 + R - y;
    eprintln!(
        "on the post: overlap {overlap:.6e} m (F/k_n = {:.6e} m)",
        f / KN
    );
    assert!((overlap - f / KN).abs() < 1e-9 * f / KN, "{overlap}");
    assert!((sim.walls()[0].force - DVec3::new(0.0, -f, 0.0)).length() < 1e-9 * f);
    // Ball 2 lies beyond the end (its nearest point of the tube is the rim, 1.01 R away).
    assert_eq!(sim.balls().velocity[1], DVec3::ZERO);
    assert!(sim
        .wall_contacts()
        .iter()
        .all(|c| c.ball != 1 || !c.is_active()));
}

/// A cylinder's servo moves its radius: the tube closes on a held ball inside it (or a post
/// widens to one outside) at the largest speed, then holds the target force, its error falling
/// by 1 − α a step (physics.md §8.7), at the radius where the overlap is F/k_n. A target stress
/// acts on the side area 2πR·2L.
#[test]
fn a_cylinder_s_servo_holds_its_target_on_the_radius() {
    for inside in [true, false] {
        let (f, alpha, dt) = (0.5, 0.4, 5e-5);
        let shape = WallShape::Cylinder {
            center: DVec3::ZERO,
            axis: DVec3::X,
            radius: if inside { 0.1 } else { 0.05 },
            half_length: 0.05,
            inside,
        };
        let mut tube = Wall::new(1, shape, KN, 0.5 * KN, 0.0);
        tube.servo = Some(Servo {
            target: ServoTarget::Force(f),
            gain_factor: alpha,
            max_velocity: 1.0,
            area: 0.0,
            direction: None,
            group: None,
        });
        let mut balls = Balls::new();
        balls.push(1, DVec3::new(0.0, 0.07, 0.0), R, RHO);
        balls.fixity[0] = FIX_TRANSLATION | FIX_ROTATION;
        let mut sim = Simulation::new(config(KN, 0.5 * KN, 0.0, dt), balls, vec![tube]).unwrap();
        let mut errors = Vec::new();
        for _ in 0..2_000 {
            sim.step().unwrap();
            errors.push((sim.walls()[0].normal_force() - f).abs());
        }
        let w = &sim.walls()[0];
        let WallShape::Cylinder { radius, .. } = w.shape else {
            unreachable!()
        };
        let expected = if inside {
            0.07 + R - f / KN
        } else {
            0.07 - R + f / KN
        };
        // Once in the linear regime the error falls by 1 − α a step.
        let k = errors.iter().position(|e| *e < 1e-3 * f).unwrap();
        let ratio = errors[k + 5] / errors[k + 4];
        eprintln!(
            "inside {inside}: radius {radius:.9} m (expected {expected:.9}), force {:.9} N, error ratio {ratio:.6} (1 − α = {})",
            w.normal_force(),
            1.0 - alpha
        );
        // Measured: the force to 1e-9, the radius to 1e-15 m, the ratio 0.6005 and 0.6000.
        assert!((w.normal_force() - f).abs() < 1e-9 * f);
        assert!((radius - expected).abs() < 1e-12, "radius {radius}");
        assert!((ratio - (1.0 - alpha)).abs() < 1e-3, "ratio {ratio}");
        assert!(w.radial_velocity.abs() < 1e-9);
    }
    // A target stress: the force σ·2πR·2L at the radius it reaches.
    let sigma = 20.0;
    let shape = WallShape::Cylinder {
        center: DVec3::ZERO,
        axis: DVec3::X,
        radius: 0.1,
        half_length: 0.05,
        inside: true,
    };
    let mut tube = Wall::new(1, shape, KN, 0.5 * KN, 0.0);
    tube.servo = Some(Servo {
        target: ServoTarget::Stress(sigma),
        gain_factor: 0.4,
        max_velocity: 1.0,
        area: 0.0,
        direction: None,
        group: None,
    });
    let mut balls = Balls::new();
    balls.push(1, DVec3::new(0.0, 0.07, 0.0), R, RHO);
    balls.fixity[0] = FIX_TRANSLATION | FIX_ROTATION;
    let mut sim = Simulation::new(config(KN, 0.5 * KN, 0.0, 5e-5), balls, vec![tube]).unwrap();
    sim.run(2_000).unwrap();
    let w = &sim.walls()[0];
    let WallShape::Cylinder { radius, .. } = w.shape else {
        unreachable!()
    };
    let target = sigma * 4.0 * PI * radius * 0.05;
    eprintln!(
        "stress target: force {:.9} N = σ·2πR·2L = {target:.9} N",
        w.normal_force()
    );
    assert!((w.normal_force() - target).abs() < 1e-6 * target);
}

/// The work of a cylinder's radial motion, −F_r·v_r Δt a step, balances the energy of a free
/// ball it squeezes against a fixed flat wall.
#[test]
fn a_cylinder_s_radial_work_balances_the_energy() {
    let residual = |dt: f64| {
        let shape = WallShape::Cylinder {
            center: DVec3::ZERO,
            axis: DVec3::X,
            radius: 0.1,
            half_length: 0.05,
            inside: true,
        };
        let mut tube = Wall::new(1, shape, KN, 0.5 * KN, 0.3);
        tube.servo = Some(Servo {
            target: ServoTarget::Force(0.5),
            gain_factor: 0.3,
            max_velocity: 0.5,
            area: 0.0,
            direction: None,
            group: None,
        });
        // A floor through the axis: the ball is pressed between it and the closing tube.
        let floor = common::plane(2, DVec3::ZERO, DVec3::Z, KN, 0.5 * KN, 0.3);
        let mut balls = Balls::new();
        balls.push(1, DVec3::new(0.0, 0.02, R), R, RHO);
        let cfg = config(KN, 0.5 * KN, 0.3, dt);
        let mut sim = Simulation::new(cfg, balls, vec![tube, floor]).unwrap();
        sim.run((0.4 / dt).round() as u64).unwrap();
        let e = sim.energy();
        eprintln!(
            "dt {dt:e}: walls' work {:.6e} J, kinetic {:.3e} J, strain {:.3e} J, slip {:.3e} J, residual {:.3e} J",
            e.boundary_work,
            e.kinetic,
            e.contact_strain,
            e.slip,
            e.residual()
        );
        assert!(e.boundary_work > 1e-6, "{e:?}");
        e.residual() / e.boundary_work
    };
    let (coarse, fine) = (residual(5e-5), residual(2.5e-5));
    // Measured: −1.6e-3 and −5.5e-4 of the work (the slip work's trapezoidal estimate; the
    // ball slides along the floor as it is squeezed). Without the radial work: −1.
    assert!(coarse.abs() < 1e-2, "residual {coarse}");
    assert!(fine.abs() < coarse.abs(), "{coarse} → {fine}");
}

/// The contacts see a cylinder's surface move along its radius: a tube closing at its servo's
/// speed limit v on a held ball presses it with k_n·δ + c_n·v, the normal dashpot's part coming
/// from that motion alone (the ball is still).
#[test]
fn a_closing_tube_s_surface_motion_reaches_the_dashpot() {
    let (v, dt) = (0.01, 5e-5);
    let mut cfg = config(KN, 0.5 * KN, 0.0, dt);
    let dashpot = Dashpot {
        normal_ratio: 0.5,
        shear_ratio: 0.0,
        mode: DashpotMode::Full,
    };
    cfg.dashpot = Some(dashpot);
    let shape = WallShape::Cylinder {
        center: DVec3::ZERO,
        axis: DVec3::X,
        radius: 0.081,
        half_length: 0.05,
        inside: true,
    };
    let mut tube = Wall::new(1, shape, KN, 0.5 * KN, 0.0);
    tube.servo = Some(Servo {
        target: ServoTarget::Force(1e3),
        gain_factor: 0.5,
        max_velocity: v,
        area: 0.0,
        direction: None,
        group: None,
    });
    let mut balls = Balls::new();
    balls.push(1, DVec3::new(0.0, 0.07, 0.0), R, RHO);
    balls.fixity[0] = FIX_TRANSLATION | FIX_ROTATION;
    let mut sim = Simulation::new(cfg, balls, vec![tube]).unwrap();
    sim.run(3_000).unwrap(); // 1 mm closed at 10 mm/s: 0.5 mm into the ball
    let w = &sim.walls()[0];
    let WallShape::Cylinder { radius, .. } = w.shape else {
        unreachable!()
    };
    let overlap = 0.07 + R - radius;
    let (cn, _) = dashpot.coefficients(mass(), KN, 0.5 * KN);
    let expected = KN * overlap + cn * v;
    eprintln!(
        "closing at {v} m/s, overlap {overlap:.6e} m: force {:.9} N, k_n·δ + c_n·v = {expected:.9} N (c_n·v = {:.3e} N)",
        w.normal_force(),
        cn * v
    );
    assert!((w.radial_velocity + v).abs() < 1e-15);
    // Measured: 5e-14 N off (of 5.1 N). Without the surface's motion it would lack c_n·v = 0.104 N.
    assert!(
        (w.normal_force() - expected).abs() < 1e-9 * expected,
        "{}",
        w.normal_force()
    );
}
