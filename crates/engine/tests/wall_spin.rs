//! Walls with mass free to spin about an axis (`WallBody::spin_axis`): a disc under a torque of
//! its own spins up as T t/I with its kinetic energy the torque's work; a ball sliding on a free
//! turntable spins it up, the angular momentum about the axis kept to rounding; the spin's
//! critical timestep √(I/Σk d²); and bad input refused by name.

mod common;

use common::{config, RHO};
use soildem_engine::*;

const R: f64 = 0.005;
const KN: f64 = 1e4;

/// A turntable: a disc of radius 0.1 m in the plane z = 0, facing up, free to turn about z
/// through its centre only.
fn turntable(inertia: f64, torque: f64) -> Wall {
    let shape = WallShape::Disk {
        center: DVec3::ZERO,
        normal: DVec3::Z,
        radius: 0.1,
    };
    let mut w = Wall::new(1, shape, KN, 0.5 * KN, 0.5);
    w.body = Some(WallBody {
        freedom: Freedom::None,
        spin_axis: Some(DVec3::Z),
        moment_of_inertia: inertia,
        applied_moment: torque,
        ..WallBody::new(1.0)
    });
    w
}

/// A ball far above the table (the model needs one), held.
fn far_ball() -> Balls {
    let mut balls = Balls::new();
    let b = balls.push(1, DVec3::new(0.0, 0.0, 1.0), R, RHO);
    balls.fixity[b] = FIX_TRANSLATION | FIX_ROTATION;
    balls
}

/// No contact: the table under a torque T of its own spins up as ω = T t/I (exactly, the
/// scheme is exact for a constant acceleration), it does not move, and its kinetic energy and the
/// torque's work are those of the scheme.
#[test]
fn a_disc_under_a_torque_of_its_own_spins_up_as_t_over_i() {
    let (inertia, torque, dt) = (2e-3, 1e-3, 1e-4);
    let mut sim = Simulation::new(
        config(KN, 0.5 * KN, 0.5, dt),
        far_ball(),
        vec![turntable(inertia, torque)],
    )
    .unwrap();
    let n = 5_000;
    sim.run(n).unwrap();
    let w = &sim.walls()[0];
    let exact = torque / inertia * n as f64 * dt;
    eprintln!(
        "turntable under a torque: ω {:.12e} rad/s (exact {exact:.12e})",
        w.angular_velocity.z
    );
    assert!((w.angular_velocity.z - exact).abs() < 1e-12 * exact);
    assert_eq!((w.angular_velocity.x, w.angular_velocity.y), (0.0, 0.0));
    assert_eq!(w.shape.origin(), DVec3::ZERO);
    // The energy terms as for a ball under gravity: the kinetic energy at the last integer time,
    // ½I(a(n − ½)Δt)², a = T/I, and the torque's work on the mean spins, ½I a²Δt² n² (it runs half
    // a step ahead: a first-order lag of the bookkeeping, 2e-4 of it here).
    let e = sim.energy();
    let a = torque / inertia;
    let (n, ddt) = (n as f64, a * dt);
    let (kinetic, work) = (
        0.5 * inertia * (ddt * (n - 0.5)).powi(2),
        0.5 * inertia * (ddt * n).powi(2),
    );
    assert!((e.kinetic - kinetic).abs() < 1e-12 * kinetic, "{e:?}");
    assert!((e.body_work - work).abs() < 1e-12 * work, "{e:?}");
}

/// A ball set sliding round the free turntable at 5 cm from its axis, under gravity, with
/// friction and no damping: friction slows the ball and spins up the table. No moment about the
/// axis acts from outside, so the angular momentum about it, I_w ω_w + m(x v_y − y v_x) + I_b ω_bz,
/// is kept to rounding by the scheme (the forces of a contact are equal and opposite at one
/// point); the energy the friction takes closes the balance.
#[test]
fn a_ball_sliding_on_a_free_turntable_spins_it_up_and_keeps_the_angular_momentum() {
    let inertia = 5e-6;
    let mut cfg = config(KN, 0.5 * KN, 0.5, 2e-6);
    cfg.gravity = DVec3::new(0.0, 0.0, -9.81);
    let mut balls = Balls::new();
    let b = balls.push(1, DVec3::new(0.05, 0.0, R - 1e-6), R, RHO);
    balls.velocity[b] = DVec3::new(0.0, 0.3, 0.0);
    let mut sim = Simulation::new(cfg, balls, vec![turntable(inertia, 0.0)]).unwrap();
    let momentum = |sim: &Simulation| {
        let (b, w) = (sim.balls(), &sim.walls()[0]);
        let (x, v) = (b.position[0], b.velocity[0]);
        inertia * w.angular_velocity.z
            + b.mass[0] * (x.x * v.y - x.y * v.x)
            + b.inertia[0] * b.angular_velocity[0].z
    };
    let l0 = momentum(&sim);
    let mut worst: f64 = 0.0;
    for _ in 0..100 {
        sim.run(500).unwrap();
        worst = worst.max((momentum(&sim) - l0).abs());
    }
    let w = sim.walls()[0].angular_velocity.z;
    let e = sim.energy();
    eprintln!(
        "ball on a free turntable: ω_w {w:.6e} rad/s after 0.1 s; angular momentum {l0:.6e}, worst change {worst:.2e}; slip {:.3e} J, residual {:.2e} J",
        e.slip,
        e.residual()
    );
    assert!(w > 0.01, "the table spins up: {w}");
    assert!(worst < 1e-12 * l0.abs(), "{worst}");
    assert!(e.slip > 0.0);
    assert!(e.residual().abs() < 1e-3 * e.slip, "{e:?}");
}

/// The spin's critical timestep: a light table touched by a ball at distance d from its axis
/// has √(I/((k_n + k_s)d²)), d = |x − pivot| + R; a fixed timestep above it is refused, naming
/// the wall.
#[test]
fn a_spinning_wall_s_critical_timestep_is_its_inertia_over_its_contacts() {
    let inertia = 1e-9;
    let mut balls = Balls::new();
    let x = DVec3::new(0.03, 0.04, R - 1e-7);
    let b = balls.push(1, x, R, RHO);
    balls.fixity[b] = FIX_TRANSLATION | FIX_ROTATION;
    let sim = Simulation::new(
        config(KN, 0.5 * KN, 0.5, 1e-7),
        balls.clone(),
        vec![turntable(inertia, 0.0)],
    )
    .unwrap();
    let d = x.length() + R;
    let exact = (inertia / (1.5 * KN * d * d)).sqrt();
    let (t, wall) = sim.wall_critical_timestep();
    eprintln!("spinning table: critical {t:.6e} s (exact {exact:.6e})");
    assert!((t - exact).abs() < 1e-12 * exact, "{t}");
    assert_eq!(wall, Some(0));
    let err = Simulation::new(
        config(KN, 0.5 * KN, 0.5, 1.01 * exact),
        balls,
        vec![turntable(inertia, 0.0)],
    )
    .err()
    .expect("refused")
    .to_string();
    assert!(err.contains("wall 1"), "{err}");
}

#[test]
fn bad_spins_are_refused_by_name() {
    let cfg = config(KN, 0.5 * KN, 0.5, 1e-6);
    let refuse = |w: Wall, key: &str| {
        let err = Simulation::new(cfg.clone(), far_ball(), vec![w])
            .err()
            .expect("refused")
            .to_string();
        eprintln!("{err}");
        assert!(err.contains(key), "{err} (wanted {key})");
    };
    let mut w = turntable(0.0, 0.0);
    refuse(w.clone(), "wall 1: moment_of_inertia");
    w.body.as_mut().unwrap().moment_of_inertia = 1.0;
    w.body.as_mut().unwrap().spin_axis = Some(DVec3::ZERO);
    refuse(w.clone(), "wall 1: spin_axis");
    w.body.as_mut().unwrap().spin_axis = None;
    w.body.as_mut().unwrap().applied_moment = 1.0;
    refuse(w.clone(), "wall 1: applied_moment");
    w.body.as_mut().unwrap().spin_axis = Some(DVec3::Z);
    w.body.as_mut().unwrap().applied_moment = f64::NAN;
    refuse(w, "wall 1: applied_moment");
}
