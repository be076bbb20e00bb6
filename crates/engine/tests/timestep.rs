//! Critical timestep (physics.md §1.4, §8.3) and the non-finite-state error.

mod common;
use common::*;
use soildem_engine::*;
use std::f64::consts::PI;

/// Two balls in contact, one fixed: K_tran = k_n + k_s, K_rot = k_s·R² for the free one.
#[test]
fn critical_timestep_of_a_pair() {
    let (kn, ks, r, rho) = (1e5, 4e4, 0.001, 2600.0);
    let mut balls = Balls::new();
    balls.push(1, DVec3::ZERO, r, rho);
    balls.push(2, DVec3::new(2.0 * r - 1e-7, 0.0, 0.0), r, rho);
    balls.fixity[0] = FIX_TRANSLATION | FIX_ROTATION;
    let mut sim = Simulation::new(config(kn, ks, 0.5, 1e-8), balls, vec![]).unwrap();
    sim.step().unwrap();
    let m = sim.balls().mass[1];
    let i = sim.balls().inertia[1];
    let expected = (m / (kn + ks)).sqrt().min((i / (ks * r * r)).sqrt());
    let (dt, ball) = sim.critical_timestep();
    assert!(
        (dt - expected).abs() < 1e-12 * expected,
        "{dt} vs {expected}"
    );
    assert_eq!(ball, Some(1));
}

/// The same pair bonded, with dashpots, on the automatic timestep (physics.md §1.4): the contact
/// adds K_tran = k_n + k_s + (k̄_n + k̄_s)Ā and K_rot = k̄_nĪ + k̄_sJ̄ + (k_s + k̄_sĀ)R² to the free
/// ball, and its dashpots C_tran = c_n + c_s and C_rot = c_s R² (c = 2β√(m_c k), m_c = m/2); each
/// of the two gives min(√(m/K), 2/(√(2K/m + (C/m)²) + C/m)) (the damped explicit scheme's limit,
/// `timestep::damped_timestep`), and Δt = 0.8 × the smaller.
#[test]
fn critical_timestep_of_a_bonded_damped_pair_and_the_safety_factor() {
    let (kn, ks, r, rho) = (1e5, 4e4, 0.001, 2600.0);
    let (kbn, kbs, lambda, beta) = (1e9, 4e8, 0.8, 0.3);
    let mut balls = Balls::new();
    balls.push(1, DVec3::ZERO, r, rho);
    balls.push(2, DVec3::new(2.0 * r - 1e-7, 0.0, 0.0), r, rho);
    balls.fixity[0] = FIX_TRANSLATION | FIX_ROTATION;
    let mut cfg = config(kn, ks, 0.5, 1e-8);
    cfg.timestep = Timestep::Auto { safety: 0.8 };
    cfg.bond = Some(bond_model(lambda, kbn, kbs, 1e12, 1e12, 1.0));
    cfg.dashpot = Some(Dashpot {
        normal_ratio: beta,
        shear_ratio: beta,
        mode: DashpotMode::Full,
    });
    let mut sim = Simulation::new(cfg, balls, vec![]).unwrap();
    assert_eq!(sim.install_bonds(1e-6).unwrap(), 1);
    sim.step().unwrap();
    let (m, i) = (sim.balls().mass[1], sim.balls().inertia[1]);
    let rb = lambda * r;
    let (a, ib, jb) = (PI * rb * rb, PI * rb.powi(4) / 4.0, PI * rb.powi(4) / 2.0);
    let k_tran = kn + ks + (kbn + kbs) * a;
    let k_rot = kbn * ib + kbs * jb + (ks + kbs * a) * r * r;
    let (cn, cs) = (
        2.0 * beta * (0.5 * m * kn).sqrt(),
        2.0 * beta * (0.5 * m * ks).sqrt(),
    );
    let limit = |m: f64, k: f64, c: f64| {
        (m / k)
            .sqrt()
            .min(2.0 / ((2.0 * k / m + (c / m).powi(2)).sqrt() + c / m))
    };
    let expected = limit(m, k_tran, cn + cs).min(limit(i, k_rot, cs * r * r));
    // The dashpots bring it below the undamped √(m/K).
    assert!(expected < 0.99 * (m / k_tran).sqrt().min((i / k_rot).sqrt()));
    let (dt, ball) = sim.critical_timestep();
    assert!(
        (dt - expected).abs() < 1e-9 * expected,
        "{dt} vs {expected}"
    );
    assert_eq!(ball, Some(1));
    assert!(
        (sim.dt() - 0.8 * expected).abs() < 1e-9 * expected,
        "timestep {} vs 0.8 × {expected}",
        sim.dt()
    );
}

/// 324 balls (R = 2 mm) settling from a loose lattice into a box under gravity, with dashpots for
/// restitution 0.2 on every contact and local damping 0.7 (the combination that PFC's rule for
/// the timestep does not bound): on the automatic timestep the energy balance closes; on a fixed
/// timestep of 1.5e-5 s, below what PFC's rule gave (2.5e-5 s at the start; that run threw a ball
/// out of the box) but above the damped scheme's limit, the pack gains energy from nothing.
#[test]
fn a_strongly_damped_settling_pack_is_stable_on_the_automatic_timestep() {
    let build = |timestep: Timestep| {
        let (r, s) = (0.002, 0.0044);
        let mut balls = Balls::new();
        let mut id = 0;
        for k in 0..9 {
            for j in 0..6 {
                for l in 0..6 {
                    id += 1;
                    // A fixed jitter of up to 0.1 mm a coordinate, so that the lattice falls apart.
                    let jit = |q: u64| 1e-4 * ((id * 7919 + q * 104_729) as f64).sin();
                    let c = |n: usize, q: u64| (n as f64 + 0.5) * s + jit(q);
                    balls.push(id, DVec3::new(c(l, 1), c(j, 2), c(k, 3)), r, RHO);
                }
            }
        }
        let mut cfg = config(1e4, 5e3, 0.5, 1e-6);
        cfg.timestep = timestep;
        cfg.gravity = DVec3::new(0.0, 0.0, -9.81);
        cfg.local_damping = 0.7;
        let beta = Dashpot::ratio_for_restitution(0.2);
        cfg.dashpot = Some(Dashpot {
            normal_ratio: beta,
            shear_ratio: beta,
            mode: DashpotMode::Full,
        });
        let side = 0.0264;
        let walls = vec![
            plane(1, DVec3::ZERO, DVec3::Z, 1e4, 5e3, 0.0),
            plane(2, DVec3::ZERO, DVec3::X, 1e4, 5e3, 0.0),
            plane(3, DVec3::new(side, 0.0, 0.0), -DVec3::X, 1e4, 5e3, 0.0),
            plane(4, DVec3::ZERO, DVec3::Y, 1e4, 5e3, 0.0),
            plane(5, DVec3::new(0.0, side, 0.0), -DVec3::Y, 1e4, 5e3, 0.0),
        ];
        Simulation::new(cfg, balls, walls).unwrap()
    };
    let mut auto = build(Timestep::Auto { safety: 0.8 });
    while auto.state.time < 0.25 {
        auto.step().unwrap();
    }
    let e = auto.energy();
    eprintln!(
        "damped settling, automatic Δt (now {:.3e} s): {} steps to t = {:.3} s; residual {:.3e} J of a body work {:.3e} J",
        auto.dt(),
        auto.state.step,
        auto.state.time,
        e.residual(),
        e.body_work
    );
    assert!(e.residual().abs() < 0.02 * e.body_work, "{e:?}");
    // A fixed 1.5e-5 s is refused as above the critical timestep: set by hand.
    let mut fixed = build(Timestep::Fixed(1e-6));
    fixed.state.dt = 1.5e-5;
    let mut gained = None;
    for _ in 0..(0.25 / 1.5e-5) as u64 {
        if fixed.step().is_err() {
            break;
        }
        let e = fixed.energy();
        if e.residual().abs() > 10.0 * e.body_work.abs().max(1e-6) {
            gained = Some((fixed.state.step, e.residual()));
            break;
        }
    }
    eprintln!("damped settling, Δt = 1.5e-5 s: residual beyond 10 × the body work at {gained:?}");
    assert!(gained.is_some());
}

/// A free ball bonded between two fixed ones on a line: a mass on springs of total stiffness 2k
/// (bond springs k = k̄nĀ pull both ways, unlike the no-tension contact). Leapfrog
/// is stable for Δt < 2/ω = 2√(m/2k); beyond it the state blows up and the engine reports the ball
/// and the step instead of writing NaN.
#[test]
fn leapfrog_stability_limit_and_nan_error() {
    let (r, rho) = (0.001f64, 2600.0);
    let kbn = 1e9;
    let kn = kbn * std::f64::consts::PI * r * r;
    let build = |dt: f64| {
        let mut balls = Balls::new();
        balls.push(1, DVec3::new(-2.0 * r + 1e-6, 0.0, 0.0), r, rho);
        balls.push(2, DVec3::new(1e-7, 0.0, 0.0), r, rho);
        balls.push(3, DVec3::new(2.0 * r - 1e-6, 0.0, 0.0), r, rho);
        balls.fixity[0] = FIX_TRANSLATION | FIX_ROTATION;
        balls.fixity[2] = FIX_TRANSLATION | FIX_ROTATION;
        balls.fixity[1] = FIX_ROTATION;
        let mut cfg = config(0.0, 0.0, 0.0, dt);
        cfg.bond = Some(bond_model(1.0, kbn, 0.0, f64::MAX, f64::MAX, 1.0));
        // Bypass the critical-timestep check: build with a safe dt, then set the one under test.
        cfg.timestep = Timestep::Fixed(1e-9);
        let mut sim = Simulation::new(cfg, balls, vec![]).unwrap();
        assert_eq!(sim.install_bonds(1e-5).unwrap(), 2);
        sim.state.dt = dt;
        sim.balls_mut().velocity[1] = DVec3::new(1e-3, 0.0, 0.0);
        sim
    };
    let m = rho * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    let limit = 2.0 * (m / (2.0 * kn)).sqrt();
    let mut stable = build(0.99 * limit);
    stable.run(20_000).unwrap();
    assert!(
        stable.balls().position[1].x.abs() < 1e-5,
        "bounded below the limit"
    );
    let mut unstable = build(1.01 * limit);
    let err = unstable
        .run(1_000_000)
        .expect_err("must blow up above the limit");
    let msg = err.to_string();
    assert!(msg.contains("ball 2") && msg.contains("step"), "{msg}");
}

/// A state can stay finite while what it implies overflows: a bond turned by a spin of 1e300 rad/s
/// about each axis breaks under an infinite stress (|M̄_b|² overflows), and a ball flung at 1e200 m/s has an infinite kinetic energy.
/// Both stop the run with an error naming the balls and the step instead of writing `inf`.
#[test]
fn overflowing_bond_stress_and_energy_are_errors() {
    let r = 0.001;
    let pair = |track_energy: bool| {
        let mut balls = Balls::new();
        balls.push(1, DVec3::ZERO, r, 2600.0);
        balls.push(2, DVec3::new(2.0 * r, 0.0, 0.0), r, 2600.0);
        balls.fixity[0] = FIX_TRANSLATION | FIX_ROTATION;
        let mut cfg = config(1e5, 5e4, 0.5, 1e-7);
        cfg.bond = Some(bond_model(1.0, 1e9, 5e8, 1e6, 1e6, 1.0));
        cfg.track_energy = track_energy;
        Simulation::new(cfg, balls, vec![]).unwrap()
    };
    let mut sim = pair(false);
    assert_eq!(sim.install_bonds(1e-6).unwrap(), 1);
    sim.balls_mut().angular_velocity[1] = DVec3::splat(1e300);
    let err = sim
        .step()
        .expect_err("an infinite bond stress must stop the run");
    let msg = err.to_string();
    assert!(
        matches!(
            err,
            EngineError::NonFiniteBond {
                id1: 1,
                id2: 2,
                step: 0,
                ..
            }
        ),
        "{msg}"
    );
    assert!(
        msg.contains("balls 1 and 2") && msg.contains("step 0"),
        "{msg}"
    );
    assert_eq!(sim.crack_count(), 0, "the overflowing crack is not logged");

    let mut sim = pair(true);
    sim.balls_mut().velocity[1] = DVec3::new(1e200, 0.0, 0.0);
    let err = sim
        .step()
        .expect_err("an infinite kinetic energy must stop the run");
    let msg = err.to_string();
    assert!(
        matches!(
            err,
            EngineError::NonFiniteEnergy {
                term: "kinetic",
                ball: Some(2),
                step: 0
            }
        ),
        "{msg}"
    );
    assert!(msg.contains("ball 2") && msg.contains("kinetic"), "{msg}");
}

/// Density scaling (physics.md §1.4): a fixed Δt twenty times the critical one of the true masses
/// is accepted; the inertial mass and inertia become K·(Δt/0.8)², so that the critical timestep of
/// the scaled model is Δt/0.8; the weight keeps the true mass, so a ball resting on a wall settles
/// at the overlap mg/k_n.
#[test]
fn density_scaling_raises_the_inertia_and_keeps_the_weight() {
    let (kn, ks, r, rho, g) = (1e5, 4e4, 0.001f64, 2600.0, 9.81);
    let m = rho * 4.0 / 3.0 * PI * r.powi(3);
    let true_critical = (m / (kn + ks)).sqrt();
    let dt = 20.0 * true_critical;
    let mut cfg = config(kn, ks, 0.5, dt);
    cfg.density_scaling = true;
    cfg.gravity = DVec3::new(0.0, 0.0, -g);
    cfg.local_damping = 0.7;
    let mut balls = Balls::new();
    balls.push(1, DVec3::new(0.0, 0.0, r - 1e-7), r, rho);
    balls.fixity[0] = FIX_ROTATION;
    let walls = vec![Wall::new(
        1,
        WallShape::Plane {
            point: DVec3::ZERO,
            normal: DVec3::Z,
        },
        kn,
        ks,
        0.5,
    )];
    let mut sim = Simulation::new(cfg, balls, walls).expect("a scaled model accepts the timestep");
    let b = sim.balls();
    assert_eq!(b.mass[0], m);
    let scaled = (kn + ks) * (dt / 0.8).powi(2);
    assert!(
        (b.inertial_mass[0] - scaled).abs() < 1e-12 * scaled,
        "inertial mass {} vs {scaled}",
        b.inertial_mass[0]
    );
    let (critical, _) = sim.critical_timestep();
    assert!(
        (critical - dt / 0.8).abs() < 1e-9 * dt,
        "{critical} vs {}",
        dt / 0.8
    );
    sim.run(5000).unwrap();
    let overlap = r - sim.balls().position[0].z;
    let expected = m * g / kn;
    assert!(
        (overlap - expected).abs() < 1e-9 * expected,
        "overlap {overlap} vs mg/k_n {expected}"
    );
}

/// The bonded chain's dispersion (physics.md §8.3): a chain of 20 free balls between two fixed ones,
/// bonds only (k = k̄_nĀ), started in its p-th standing mode (velocities v_j ∝ sin(jpπ/21)), moves
/// in that mode alone at ω_p = 2√(k/m)·sin(pπ/42), the leapfrog's ω̃ = (2/Δt)·asin(ω_pΔt/2).
#[test]
fn bonded_chain_modes_follow_the_dispersion_relation() {
    let (r, rho, kbn) = (0.001f64, 2600.0, 1e9);
    let (free, dt) = (20usize, 1e-7);
    let m = rho * 4.0 / 3.0 * PI * r.powi(3);
    let k = kbn * PI * r * r;
    for p in [1usize, 3, 10] {
        let mut cfg = config(0.0, 0.0, 0.0, dt);
        cfg.bond = Some(bond_model(1.0, kbn, kbn, 1e15, 1e15, 1.0));
        let mut balls = Balls::new();
        for j in 0..free + 2 {
            balls.push(j as u64, DVec3::new(2.0 * r * j as f64, 0.0, 0.0), r, rho);
            balls.fixity[j] = FIX_ROTATION;
        }
        balls.fixity[0] = FIX_TRANSLATION | FIX_ROTATION;
        balls.fixity[free + 1] = FIX_TRANSLATION | FIX_ROTATION;
        let q = p as f64 * PI / (free + 1) as f64; // q·L
        for j in 1..=free {
            balls.velocity[j] = DVec3::X * (1e-4 * (j as f64 * q).sin());
        }
        let mut sim = Simulation::new(cfg, balls, vec![]).unwrap();
        assert_eq!(sim.install_bonds(1e-9).unwrap(), free + 1);
        let omega = 2.0 * (k / m).sqrt() * (0.5 * q).sin();
        let discrete = 2.0 / dt * (0.5 * omega * dt).asin();
        // Period from the velocity's sign changes of one ball over four periods.
        let j = 2; // no mode has a node there (2p/21 is never whole)
        let steps = (4.0 * 2.0 * PI / discrete / dt) as usize + 10;
        let (mut prev, mut crossings) = (sim.balls().velocity[j].x, Vec::new());
        for _ in 0..steps {
            sim.step().unwrap();
            let v = sim.balls().velocity[j].x;
            if prev > 0.0 && v <= 0.0 {
                crossings.push(sim.time() - dt * v / (v - prev));
            }
            prev = v;
        }
        assert!(
            crossings.len() >= 4,
            "mode {p}: {} crossings",
            crossings.len()
        );
        let period = (crossings.last().unwrap() - crossings[0]) / (crossings.len() - 1) as f64;
        let measured = 2.0 * PI / period;
        let rel = (measured - discrete) / discrete;
        eprintln!("mode {p}: ω {measured:.6e} rad/s, dispersion {discrete:.6e} (rel {rel:.1e})");
        assert!(rel.abs() < 1e-9, "mode {p}: ω {measured} vs {discrete}");
    }
}
