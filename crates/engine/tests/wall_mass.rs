//! Walls with mass (`Wall::body`): a dead-weight platen oscillating on a held ball, a free wall
//! struck by a ball (an elastic collision), a guided platen that keeps its prescribed sideways
//! motion, a loaded wall coming to rest at its load over the contact stiffness, the wall's
//! critical timestep, bad input, and a restart.

mod common;

use common::{config, RHO};
use soildem_engine::*;

const R: f64 = 0.01;
const KN: f64 = 1e4;

/// The common platen with this file's stiffness.
fn platen(z: f64, mass: f64) -> Wall {
    common::platen(z, mass, KN)
}

fn held_ball() -> Balls {
    let mut balls = Balls::new();
    balls.push(1, DVec3::ZERO, R, RHO);
    balls.fixity[0] = FIX_TRANSLATION | FIX_ROTATION;
    balls
}

/// A platen of mass m let go on a held ball under gravity, at rest with the overlap
/// δ_eq + A: it oscillates about δ_eq = mg/k_n as δ_eq + A cos ωt, ω = √(k_n/m), and the
/// energy is conserved (no damping acts on a wall).
#[test]
fn a_dead_weight_platen_oscillates_on_a_held_ball() {
    let (m, g, dt) = (0.1, 9.81, 1e-5);
    let (eq, amp) = (m * g / KN, 0.5 * m * g / KN);
    let mut cfg = config(KN, 0.5 * KN, 0.0, dt);
    cfg.gravity = DVec3::new(0.0, 0.0, -g);
    let mut w = platen(R - eq - amp, m);
    w.body.as_mut().unwrap().freedom = Freedom::Normal;
    let mut sim = Simulation::new(cfg, held_ball(), vec![w]).unwrap();
    let omega = (KN / m).sqrt();
    let mut worst: f64 = 0.0;
    let steps = (3.0 * std::f64::consts::TAU / omega / dt) as u64;
    for _ in 0..steps {
        // The wall's position after a cycle is the one its forces were taken at, at the cycle's
        // start time (walls move first, physics.md §1.1).
        let t = sim.state.time;
        sim.step().unwrap();
        let overlap = R - sim.walls()[0].shape.origin().z;
        worst = worst.max((overlap - (eq + amp * (omega * t).cos())).abs());
    }
    let e = sim.energy();
    eprintln!(
        "platen on a ball, three periods: worst overlap error {worst:.3e} m of an amplitude {amp:.3e} m; energy residual {:.3e} J of {:.3e} J",
        e.residual(),
        e.mechanical()
    );
    // Started at rest at t = −Δt/2 rather than at 0: an error of about ½ωΔt of the amplitude
    // (1.6e-3); the leapfrog's phase error, (ωΔt)²/24 a radian, is far smaller.
    assert!(worst < 2e-3 * amp, "{worst}");
    assert!(e.residual().abs() < 1e-4 * e.mechanical(), "{e:?}");
    // The wall's motion stays along its normal.
    let p = sim.walls()[0].shape.origin();
    assert_eq!((p.x, p.y), (0.0, 0.0));
}

/// A ball at v₀ strikes a free wall three times its mass, at rest, frictionless, without gravity
/// or damping: afterwards v_ball = (m − M)/(m + M)·v₀ and v_wall = 2m/(m + M)·v₀ (momentum
/// exactly, energy as the leapfrog keeps it).
#[test]
fn a_free_wall_struck_by_a_ball_takes_the_momentum_of_an_elastic_collision() {
    let v0 = 0.2;
    let mut balls = Balls::new();
    balls.push(1, DVec3::new(0.0, 0.0, R + 1e-4), R, RHO);
    balls.velocity[0] = DVec3::new(0.0, 0.0, v0);
    let mb = balls.mass[0];
    let mw = 3.0 * mb;
    // The wall above the ball, 0.1 mm away, facing down.
    let mut sim = Simulation::new(
        config(KN, 0.5 * KN, 0.0, 2e-6),
        balls,
        vec![platen(2.0 * R + 2e-4, mw)],
    )
    .unwrap();
    let p0 = mb * v0;
    let e0 = 0.5 * mb * v0 * v0;
    sim.run(20_000).unwrap();
    let (vb, vw) = (sim.balls().velocity[0], sim.walls()[0].velocity);
    assert_eq!(sim.walls()[0].contact_count, 0, "the collision is over");
    let (vb_exact, vw_exact) = ((mb - mw) / (mb + mw) * v0, 2.0 * mb / (mb + mw) * v0);
    let momentum = mb * vb.z + mw * vw.z;
    let energy = 0.5 * mb * vb.length_squared() + 0.5 * mw * vw.length_squared();
    eprintln!(
        "ball on a free wall: ball {:.6e} (exact {vb_exact:.6e}), wall {:.6e} (exact {vw_exact:.6e}) m/s; momentum off by {:.2e}, energy by {:.2e}; residual {:.2e} J",
        vb.z,
        vw.z,
        (momentum - p0) / p0,
        (energy - e0) / e0,
        sim.energy().residual()
    );
    assert!((momentum - p0).abs() < 1e-12 * p0);
    assert!((vb.z - vb_exact).abs() < 2e-3 * v0, "{vb}");
    assert!((vw.z - vw_exact).abs() < 2e-3 * v0, "{vw}");
    assert!((energy - e0).abs() < 2e-3 * e0);
    assert!(sim.energy().residual().abs() < 2e-3 * e0);
    assert_eq!((vb.x, vb.y, vw.x, vw.y), (0.0, 0.0, 0.0, 0.0));
}

/// A platen free along its normal only, sliding sideways at a prescribed 5 mm/s over a held ball
/// with friction: its sideways velocity stays exactly as given, it settles (the dashpots
/// damp it) at the overlap mg/k_n, and the friction's work is boundary work: the balance closes.
#[test]
fn a_guided_platen_keeps_its_prescribed_sideways_velocity() {
    let (m, g) = (0.05, 9.81);
    let mut cfg = config(KN, 0.5 * KN, 0.3, 1e-5);
    cfg.gravity = DVec3::new(0.0, 0.0, -g);
    cfg.dashpot = Some(Dashpot {
        normal_ratio: 0.5,
        shear_ratio: 0.0,
        mode: DashpotMode::Full,
    });
    let mut w = platen(R + 1e-4, m);
    w.friction = 0.3;
    w.velocity = DVec3::new(0.005, 0.0, 0.0);
    w.body.as_mut().unwrap().freedom = Freedom::Normal;
    let mut sim = Simulation::new(cfg, held_ball(), vec![w]).unwrap();
    sim.run(60_000).unwrap();
    let w = &sim.walls()[0];
    let overlap = R - w.shape.origin().z;
    let e = sim.energy();
    eprintln!(
        "guided platen: overlap {overlap:.6e} m (mg/k_n {:.6e}), sideways {:?} m/s, boundary work {:.3e} J, slip {:.3e} J, residual {:.2e} J",
        m * g / KN,
        w.velocity,
        e.boundary_work,
        e.slip,
        e.residual()
    );
    assert_eq!((w.velocity.x, w.velocity.y), (0.005, 0.0));
    assert!(
        (overlap - m * g / KN).abs() < 1e-6 * m * g / KN,
        "{overlap}"
    );
    // Sliding at the Coulomb limit μmg against the wall's motion: the wall does that work.
    let work = 0.3 * m * g * 0.005 * sim.state.time;
    assert!(e.boundary_work > 0.9 * work, "{} {work}", e.boundary_work);
    assert!(e.residual().abs() < 1e-3 * e.boundary_work, "{e:?}");
}

/// A wall free along a given direction, pushed onto a held ball by its own load (no gravity),
/// comes to rest at the overlap F/k_n; the automatic timestep respects √(m_w/K_w), and a fixed
/// one above it is refused, naming the wall.
#[test]
fn a_loaded_wall_rests_at_its_load_over_the_contact_stiffness() {
    let (m, f) = (0.02, 0.5);
    let mut cfg = config(KN, 0.5 * KN, 0.0, 1e-5);
    cfg.dashpot = Some(Dashpot {
        normal_ratio: 0.7,
        shear_ratio: 0.0,
        mode: DashpotMode::Full,
    });
    let mut w = platen(R + 1e-5, m);
    let body = w.body.as_mut().unwrap();
    body.applied_force = DVec3::new(0.0, 0.0, -f);
    body.freedom = Freedom::Axis(DVec3::new(0.0, 0.0, -2.0));
    let mut sim = Simulation::new(cfg.clone(), held_ball(), vec![w.clone()]).unwrap();
    sim.run(40_000).unwrap();
    let overlap = R - sim.walls()[0].shape.origin().z;
    assert!((overlap - f / KN).abs() < 1e-9 * f / KN, "{overlap}");
    assert!((sim.walls()[0].force.z - f).abs() < 1e-9 * f);

    // The wall's critical timestep: √(m/(k_n + k_s)) with one contact.
    let crit = (m / (1.5 * KN)).sqrt();
    cfg.timestep = Timestep::Fixed(1.01 * crit);
    let Err(err) = Simulation::new(cfg.clone(), held_ball(), vec![w.clone()]) else {
        panic!("a timestep above the wall's critical one was accepted")
    };
    let text = err.to_string();
    assert!(
        text.contains("wall 1") && text.contains("timestep"),
        "{text}"
    );
    cfg.timestep = Timestep::Auto { safety: 0.8 };
    let sim = Simulation::new(cfg, held_ball(), vec![w]).unwrap();
    assert!(
        sim.state.dt <= 0.8 * crit * (1.0 + 1e-12),
        "{}",
        sim.state.dt
    );
}

#[test]
fn bad_walls_with_mass_are_refused_by_name() {
    for (mass, servo, want) in [
        (0.0, false, "wall 1: mass"),
        (f64::NAN, false, "wall 1: mass"),
        (1.0, true, "servo"),
    ] {
        let mut w = platen(0.05, 1.0);
        w.body.as_mut().unwrap().mass = mass;
        if servo {
            w.servo = Some(Servo {
                target: ServoTarget::Force(1.0),
                gain_factor: 0.5,
                max_velocity: 1.0,
                area: 0.0,
                direction: None,
                group: None,
            });
        }
        let Err(err) = Simulation::new(config(KN, KN, 0.0, 1e-5), held_ball(), vec![w]) else {
            panic!("mass {mass} accepted");
        };
        assert!(err.to_string().contains(want), "{err}");
    }
    let mut w = platen(0.05, 1.0);
    w.body.as_mut().unwrap().freedom = Freedom::Axis(DVec3::ZERO);
    let Err(err) = Simulation::new(config(KN, KN, 0.0, 1e-5), held_ball(), vec![w]) else {
        panic!("a zero free axis accepted");
    };
    assert!(err.to_string().contains("wall 1: free_axis"), "{err}");
}

/// A run with a free platen on a small pack, restarted from a checkpoint halfway, ends bit for
/// bit as the uninterrupted run.
#[test]
fn a_run_with_a_free_platen_restarts_bit_identically() {
    let build = || {
        let sim = common::pack_sim(1);
        let top = sim.balls().position.iter().map(|p| p.z).fold(0.0, f64::max);
        let shape = WallShape::Plane {
            point: DVec3::new(0.0, 0.0, top + common::R + 2e-4),
            normal: -DVec3::Z,
        };
        let mut w = Wall::new(9, shape, 2e4, 1e4, 0.3);
        let mut body = WallBody::new(0.05);
        body.freedom = Freedom::Normal;
        w.body = Some(body);
        let mut walls = sim.walls().to_vec();
        walls.push(w);
        let balls = sim.balls().clone();
        let cfg = sim.state.config.clone();
        Simulation::new(cfg, balls, walls).unwrap()
    };
    let mut a = build();
    a.run(1500).unwrap();
    let mut b = build();
    b.run(700).unwrap();
    let bytes = b.checkpoint_bytes().unwrap();
    let mut b = Simulation::from_checkpoint_bytes(&bytes, None, std::path::Path::new("t")).unwrap();
    b.run(800).unwrap();
    assert_eq!(common::fingerprint(&a), common::fingerprint(&b));
    let (wa, wb) = (&a.walls()[5], &b.walls()[5]);
    assert_eq!(wa.shape.origin(), wb.shape.origin());
    assert_eq!(wa.velocity, wb.velocity);
    // The platen came down onto the pack and carries part of its weight.
    assert!(wa.contact_count > 0 && wa.displacement.z < 0.0);
}
