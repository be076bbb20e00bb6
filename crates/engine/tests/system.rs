//! Whole-model properties: servo convergence (physics.md §8.7), thread-count determinism,
//! checkpoint/restart, energy balance of a settling pack.

mod common;
use common::*;
use soildem_engine::*;

/// A wall servo pressing on fixed balls of known total stiffness K: with gain G = α/(KΔt) the force
/// error shrinks by (1 − α) every step.
/// The servo rig: three fixed balls in a row under a rectangle platen (half sizes 50 mm × `half_v`)
/// that touches each by 1 µm, of stiffness `kn`.
fn servo_rig(kn: f64, half_v: f64) -> (Balls, Wall) {
    let mut balls = Balls::new();
    for (k, x) in [-0.01, 0.0, 0.01].iter().enumerate() {
        balls.push(k as u64 + 1, DVec3::new(*x, 0.0, 0.0), R, RHO);
    }
    balls.fixity = vec![FIX_TRANSLATION | FIX_ROTATION; 3];
    let top = Wall::new(
        1,
        WallShape::Rectangle {
            center: DVec3::new(0.0, 0.0, R - 1e-6),
            normal: -DVec3::Z,
            axis_u: DVec3::X,
            half_u: 0.05,
            half_v,
        },
        kn,
        kn / 2.0,
        0.0,
    );
    (balls, top)
}

#[test]
fn servo_converges_geometrically() {
    let kn = 2e4;
    let dt = 1e-5;
    let (balls, mut top) = servo_rig(kn, 0.05);
    let target = 1.0; // N
    for alpha in [0.2, 0.5, 0.8] {
        top.servo = Some(Servo {
            target: ServoTarget::Force(target),
            gain_factor: alpha,
            max_velocity: 10.0,
            area: 0.0,
            direction: None,
            group: None,
        });
        let cfg = config(kn, kn / 2.0, 0.5, dt);
        let mut sim = Simulation::new(cfg, balls.clone(), vec![top.clone()]).unwrap();
        sim.step().unwrap();
        let mut errs = vec![target - sim.walls()[0].normal_force()];
        for _ in 0..12 {
            sim.step().unwrap();
            errs.push(target - sim.walls()[0].normal_force());
        }
        for w in errs.windows(2) {
            let ratio = w[1] / w[0];
            assert!(
                (ratio - (1.0 - alpha)).abs() < 1e-6,
                "alpha {alpha}: ratio {ratio}"
            );
        }
        assert_eq!(sim.walls()[0].contact_count, 3);
    }
}

/// The same rig with a stress target: the servo turns σ into a force through the rectangle's area
/// (taken from the wall when not given), converges by (1 − α) a step to σ·A; with a small speed
/// limit the wall advances at exactly that speed while the error is large.
#[test]
fn servo_stress_target_and_speed_limit() {
    let (kn, dt) = (2e4, 1e-5);
    let (balls, wall) = servo_rig(kn, 0.04);
    let top = |servo: Servo| {
        let mut w = wall.clone();
        w.servo = Some(servo);
        w
    };
    let area = 0.1 * 0.08;
    let (sigma, alpha) = (125.0, 0.5); // Pa: σ·A = 1 N
    let cfg = config(kn, kn / 2.0, 0.5, dt);
    let servo = Servo {
        target: ServoTarget::Stress(sigma),
        gain_factor: alpha,
        max_velocity: 10.0,
        area: 0.0,
        direction: None,
        group: None,
    };
    let mut sim = Simulation::new(cfg.clone(), balls.clone(), vec![top(servo)]).unwrap();
    let a = sim.walls()[0].servo.as_ref().unwrap().area;
    assert!((a - area).abs() < 1e-15, "servo area {a} vs {area}");
    sim.step().unwrap();
    let mut errs = vec![sigma * area - sim.walls()[0].normal_force()];
    for _ in 0..12 {
        sim.step().unwrap();
        errs.push(sigma * area - sim.walls()[0].normal_force());
    }
    for w in errs.windows(2) {
        let ratio = w[1] / w[0];
        assert!((ratio - (1.0 - alpha)).abs() < 1e-6, "ratio {ratio}");
    }
    // Speed limit: 1 µm/s, far below what the gain asks for.
    let vmax = 1e-6;
    let slow = Servo {
        max_velocity: vmax,
        ..servo
    };
    let mut sim = Simulation::new(cfg, balls, vec![top(slow)]).unwrap();
    sim.run(3).unwrap();
    let z0 = sim.walls()[0].displacement.z;
    sim.run(100).unwrap();
    let dz = sim.walls()[0].displacement.z - z0;
    // Pressing down (−z), 100 steps at the limit.
    assert!(
        (dz + 100.0 * vmax * dt).abs() < 1e-9 * 100.0 * vmax * dt,
        "moved {dz} m in 100 steps at the limit {vmax} m/s"
    );
    assert!(sim.walls()[0].normal_force() < 0.5 * sigma * area);
}

#[test]
fn bit_identical_for_one_and_two_threads() {
    let mut a = pack_sim(1);
    let mut b = pack_sim(2);
    // Three members cut the blocks differently again (an odd count: one member's run is shorter).
    let mut c = pack_sim(3);
    a.run(2000).unwrap();
    b.run(2000).unwrap();
    c.run(2000).unwrap();
    assert_eq!(fingerprint(&a), fingerprint(&c));
    assert!(
        a.state.rebuilds > 2,
        "the test should cross neighbour rebuilds"
    );
    assert!(
        a.balls().len() > soildem_engine::blocks::block_size(a.balls().len()),
        "the test should span several blocks (contacts whose force crosses a block)"
    );
    assert_eq!(fingerprint(&a), fingerprint(&b));
    assert_eq!(a.crack_count(), b.crack_count());
}

/// Energy bookkeeping only watches: a run that keeps no energy balance (its laws skip the slip
/// energy, its law of motion the damping work) follows the same trajectory bit for bit, through
/// sliding contacts and breaking bonds.
#[test]
fn energy_bookkeeping_changes_no_trajectory() {
    let run = |track: bool| {
        let mut sim = pack_sim(1);
        let slip_before = sim.energy().slip;
        sim.state.config.track_energy = track;
        let b = sim.balls_mut();
        for i in 0..b.len() {
            if b.position[i].z > 0.03 {
                b.velocity[i] += glam::DVec3::new(0.5, 0.0, 3.0);
            }
        }
        sim.run(2000).unwrap();
        let slip = sim.energy().slip - slip_before;
        (sim, slip)
    };
    let ((on, slip_on), (off, slip_off)) = (run(true), run(false));
    let states = |sim: &Simulation| {
        let mut v = fingerprint(sim);
        v.pop(); // the slip energy, kept only with the balance on
        v
    };
    assert!(on.crack_count() > 10, "bonds should break");
    assert!(slip_on > 0.0, "contacts should slide");
    // Nothing new is tallied without the balance (the old tallies are summed in another order
    // once contacts are retired: rounding only).
    assert!(slip_off.abs() < 1e-9 * slip_on, "{slip_off} vs {slip_on}");
    assert_eq!(states(&on), states(&off));
    assert_eq!(on.crack_count(), off.crack_count());
}

#[test]
fn restart_from_checkpoint_is_bit_identical() {
    let dir = std::env::temp_dir().join(format!("soildem-ckpt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("state.ckpt");
    let mut full = pack_sim(1);
    let mut half = pack_sim(2);
    half.run(1000).unwrap();
    half.save_checkpoint(&path).unwrap();
    drop(half);
    let mut resumed = Simulation::load_checkpoint(&path, Some(1)).unwrap();
    resumed.run(1000).unwrap();
    full.run(2000).unwrap();
    assert_eq!(fingerprint(&full), fingerprint(&resumed));
    assert_eq!(full.step_count(), resumed.step_count());
    // A corrupt file is an error, not a panic.
    std::fs::write(&path, b"SOILDEMC\x01\x00\x00\x00garbage").unwrap();
    assert!(Simulation::load_checkpoint(&path, None).is_err());
    std::fs::write(&path, b"nonsense").unwrap();
    let msg = Simulation::load_checkpoint(&path, None)
        .err()
        .unwrap()
        .to_string();
    assert!(msg.contains("magic"), "{msg}");
    std::fs::remove_dir_all(&dir).ok();
}

/// A damaged checkpoint is refused whichever byte is damaged (the body's checksum, the header's
/// own checks), and a state whose arrays disagree is refused by `from_state`, naming what is wrong:
/// never a panic, never a silently different model.
#[test]
fn damaged_checkpoints_and_inconsistent_states_are_refused() {
    let dir = std::env::temp_dir().join(format!("soildem-damage-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (good, bad) = (dir.join("good.ckpt"), dir.join("bad.ckpt"));
    let mut sim = pack_sim(1);
    sim.run(200).unwrap();
    sim.save_checkpoint(&good).unwrap();
    let bytes = std::fs::read(&good).unwrap();
    // Every byte of a short file, and a spread of bytes of a long one.
    let step = (bytes.len() / 3000).max(1);
    for i in (0..bytes.len()).step_by(step) {
        let mut d = bytes.clone();
        d[i] ^= 0x5a;
        std::fs::write(&bad, &d).unwrap();
        let r = std::panic::catch_unwind(|| Simulation::load_checkpoint(&bad, None));
        let r = r.unwrap_or_else(|_| panic!("byte {i} damaged: panic"));
        assert!(r.is_err(), "byte {i} damaged: accepted");
    }
    for cut in [0, 11, 19, bytes.len() / 2, bytes.len() - 1] {
        std::fs::write(&bad, &bytes[..cut]).unwrap();
        assert!(
            Simulation::load_checkpoint(&bad, None).is_err(),
            "cut at {cut}"
        );
    }
    let mut long = bytes.clone();
    long.push(0);
    std::fs::write(&bad, &long).unwrap();
    let msg = Simulation::load_checkpoint(&bad, None)
        .err()
        .unwrap()
        .to_string();
    assert!(msg.contains("after the checksum"), "{msg}");
    let mut d = bytes.clone();
    let mid = d.len() / 2;
    d[mid] ^= 1;
    std::fs::write(&bad, &d).unwrap();
    let msg = Simulation::load_checkpoint(&bad, None)
        .err()
        .unwrap()
        .to_string();
    assert!(msg.contains("checksum"), "{msg}");
    assert!(Simulation::load_checkpoint(&good, None).is_ok());
    std::fs::remove_dir_all(&dir).ok();

    let state = || sim.state.clone();
    let refused = |s: State, what: &str| {
        let msg = Simulation::from_state(s).err().expect(what).to_string();
        assert!(msg.contains(what), "{msg}");
    };
    let mut s = state();
    s.balls.velocity.pop();
    refused(s, "balls.velocity");
    let mut s = state();
    s.bonds.pop();
    refused(s, "bonds");
    let mut s = state();
    let last = s.contacts.len() - 1;
    s.contacts[last].b = s.balls.len() as u32;
    refused(s, &format!("contact {last}"));
    let mut s = state();
    s.contacts.swap(0, 1);
    refused(s, "order");
    let mut s = state();
    s.wall_contacts[0].wall = 99;
    refused(s, "wall 99");
    let mut s = state();
    s.config.threads = 1 << 20;
    refused(s, "simulation.threads");
    assert!(Simulation::from_state(state()).is_ok());
}

/// Undamped bonded pack falling and settling in a box: the energy balance closes. Frictionless
/// (balls and walls, no shear spring left charged), nothing is dissipated and the residual is
/// the integrator's: 4.3e-4 of the work done (2.6e-4 at Δt/2, 2.0e-4 at Δt/4: part of it comes
/// from restarting the bookkeeping on a moving pack, not from Δt); with friction, the trapezoidal
/// slip-energy estimate and the contact-impulse timing of impacts leave a few percent of the
/// dissipated energy.
#[test]
fn energy_balance_of_a_settling_pack() {
    for (mu, tol) in [(0.0, 1e-3), (0.6, 6e-2)] {
        let mut sim = pack_sim(1);
        sim.state.config.local_damping = 0.0;
        sim.state.config.contact.friction = mu;
        for k in &mut sim.state.coefficients {
            k.mu = mu;
        }
        for c in &mut sim.state.wall_contacts {
            c.mu = mu;
        }
        // The walls too, for the contacts that form during the run.
        for w in sim.walls_mut() {
            w.friction = mu;
        }
        if mu == 0.0 {
            // No shear springs left charged from the settling with friction: without friction
            // they would slip off in the first step, dissipating their energy as slip.
            for c in &mut sim.state.contacts {
                c.fs = DVec3::ZERO;
            }
            for c in &mut sim.state.wall_contacts {
                c.fs = DVec3::ZERO;
            }
        }
        sim.refresh().unwrap();
        sim.reset_energy();
        sim.run(6000).unwrap();
        let e = sim.energy();
        let dissipated = e.slip + e.dashpot + e.bond_break + e.local_damping;
        // Frictionless, the residual is the leapfrog's error: measured against the work done; with
        // friction, against the dissipated energy whose estimate leaves it.
        let scale = if mu == 0.0 {
            e.body_work.abs().max(e.mechanical())
        } else {
            dissipated
        };
        let rel = e.residual().abs() / scale;
        eprintln!(
            "mu {mu}: residual {:.3e} J = {rel:.2e} of the {} (slip {:.3e} J, dissipated {dissipated:.3e} J, body work {:.3e} J, bond strain {:.3e} J)",
            e.residual(),
            if mu == 0.0 { "work" } else { "dissipated energy" },
            e.slip,
            e.body_work,
            e.bond_strain
        );
        assert!(e.body_work > 0.0 && e.bond_strain > 0.0);
        assert_eq!(dissipated > 0.0, mu > 0.0, "dissipated {dissipated} J");
        if mu == 0.0 {
            // Frictionless, walls and released shear springs included: no slip at all.
            assert_eq!(e.slip, 0.0);
        }
        assert!(rel < tol, "mu {mu}: energy residual {rel:e}");
    }
}

/// Before the first step the stored energy is that of the initial overlaps, ball–ball and
/// ball–wall alike, ½k_nU² each, and the balance residual is zero.
#[test]
fn initial_overlaps_count_in_the_energy_before_the_first_step() {
    let (kn, u_wall, u_pair) = (2e4, 2e-5, 3e-5);
    // Ball 2 sits 0.1 mm above the floor, overlapping ball 1 by u_pair.
    let (z1, z2) = (R - u_wall, R + 1e-4);
    let x2 = ((2.0 * R - u_pair).powi(2) - (z2 - z1).powi(2)).sqrt();
    let mut balls = Balls::new();
    balls.push(1, DVec3::new(0.0, 0.0, z1), R, RHO);
    balls.push(2, DVec3::new(x2, 0.0, z2), R, RHO);
    let floor = plane(1, DVec3::ZERO, DVec3::Z, kn, kn / 2.0, 0.5);
    let sim = Simulation::new(config(kn, kn / 2.0, 0.5, 1e-6), balls, vec![floor]).unwrap();
    let e = sim.energy();
    let u_ball = 2.0 * R - DVec3::new(x2, 0.0, z2 - z1).length();
    let expected = 0.5 * kn * (u_wall * u_wall + u_ball * u_ball);
    assert!(u_ball > 0.0);
    assert!(
        (e.contact_strain - expected).abs() < 1e-12 * expected,
        "strain {} J, expected {expected} J",
        e.contact_strain
    );
    assert!(
        e.residual().abs() < 1e-12 * expected,
        "residual {}",
        e.residual()
    );
}

/// The model's domain: a ball thrown through a face stops the run, named with the step, within
/// half a skin of the face; a ball that starts outside, or a domain without volume, is refused;
/// a domain nobody leaves changes nothing, bit for bit.
#[test]
fn a_ball_leaving_the_domain_stops_the_run_naming_it() {
    let domain = Domain {
        min: DVec3::new(-0.01, -0.01, -0.01),
        max: DVec3::new(0.01, 0.01, 0.01),
        exit: DomainExit::Stop,
    };
    let mut cfg = config(1e5, 5e4, 0.5, 1e-6);
    cfg.domain = Some(domain);
    let ball = |x: f64, v: f64| {
        let mut b = Balls::new();
        b.push(7, DVec3::new(0.0, 0.0, 0.0), 0.001, 2600.0);
        b.push(8, DVec3::new(x, 0.0, 0.0), 0.001, 2600.0);
        b.velocity[1] = DVec3::new(v, 0.0, 0.0);
        b
    };
    // Ball 8 at 5 mm, thrown along +x at 10 m/s: it crosses x = 10 mm after 500 steps.
    let mut sim = Simulation::new(cfg.clone(), ball(0.005, 10.0), vec![]).unwrap();
    let skin = sim.state.skin;
    match sim.run(2000) {
        Err(EngineError::OutsideDomain {
            id,
            step,
            position,
            min,
            max,
        }) => {
            assert_eq!((id, min, max), (8, domain.min, domain.max));
            let past = position.x - domain.max.x;
            assert!(
                past > 0.0 && past <= 0.5 * skin + 1e-5,
                "caught {past} m past the face"
            );
            assert_eq!(step, sim.step_count());
            assert!((500..=520).contains(&step), "step {step}");
        }
        other => panic!("not stopped: {other:?}"),
    }
    let message = sim.run(1).unwrap_err().to_string();
    assert!(
        message.contains("ball 8 left the model's domain at step"),
        "{message}"
    );
    // Outside from the start.
    match Simulation::new(cfg.clone(), ball(0.02, 0.0), vec![]) {
        Err(EngineError::OutsideDomain { id: 8, step: 0, .. }) => {}
        other => panic!("not refused: {:?}", other.err()),
    }
    // No volume.
    let mut flat = cfg.clone();
    flat.domain = Some(Domain {
        min: DVec3::ZERO,
        max: DVec3::new(1.0, 1.0, 0.0),
        exit: DomainExit::Stop,
    });
    let e = Simulation::new(flat, ball(0.005, 0.0), vec![])
        .err()
        .expect("refused");
    assert!(e.to_string().contains("simulation.domain"), "{e}");
    // A domain nobody leaves: the same bits as none.
    let run = |domain: Option<Domain>| {
        let mut c = cfg.clone();
        c.domain = domain;
        let mut sim = Simulation::new(c, ball(0.00195, -0.1), vec![]).unwrap();
        sim.run(300).unwrap();
        fingerprint(&sim)
    };
    assert_eq!(run(Some(domain)), run(None));
}
