//! The three stiffness conventions of physics.md §2.2 through the whole engine: a ball pressed by
//! a constant force against a fixed ball (unequal radii) or a wall settles at the overlap
//! U = F/k_n of the convention's k_n, and a free ball under gravity with local damping falls at
//! (1 − α)g (physics.md §1.2).

mod common;
use common::*;
use soildem_engine::*;
use std::f64::consts::PI;

const RHO: f64 = 2600.0;
const F: f64 = 1.0e-2; // N

/// Settles ball B (radius `rb`) pressed with F towards a fixed ball A (radius `ra`, at the origin)
/// or, when `ra` is `None`, towards a plane wall of stiffness `wall_kn`; returns the overlap [m].
fn settled_overlap(
    stiffness: StiffnessConvention,
    ra: Option<f64>,
    rb: f64,
    wall_kn: f64,
    from_modulus: bool,
) -> f64 {
    settled_overlap_of(stiffness, ra, rb, wall_kn, from_modulus, |_| {})
}

/// As [`settled_overlap`], with the balls changed by `prepare` before the model is built (A is
/// index 0 and B index 1 with a ball, B index 0 with a wall).
fn settled_overlap_of(
    stiffness: StiffnessConvention,
    ra: Option<f64>,
    rb: f64,
    wall_kn: f64,
    from_modulus: bool,
    prepare: impl Fn(&mut Balls),
) -> f64 {
    let mut cfg = config(0.0, 0.0, 0.5, 1e-6);
    cfg.contact.stiffness = stiffness;
    cfg.local_damping = 0.7;
    let mut balls = Balls::new();
    let mut walls = Vec::new();
    match ra {
        Some(ra) => {
            balls.push(1, DVec3::ZERO, ra, RHO);
            balls.fixity[0] = FIX_TRANSLATION | FIX_ROTATION;
            balls.push(2, DVec3::new(ra + rb, 0.0, 0.0), rb, RHO);
        }
        None => {
            let mut w = plane(1, DVec3::ZERO, DVec3::X, wall_kn, 0.5 * wall_kn, 0.5);
            w.modulus_stiffness = from_modulus;
            walls.push(w);
            balls.push(2, DVec3::new(rb, 0.0, 0.0), rb, RHO);
        }
    }
    let b = balls.len() - 1;
    balls.applied_force[b] = DVec3::new(-F, 0.0, 0.0);
    balls.fixity[b] = FIX_ROTATION;
    prepare(&mut balls);
    let mut sim = Simulation::new(cfg, balls, walls).unwrap();
    sim.run(60_000).unwrap();
    let x = sim.balls().position[b].x;
    match ra {
        Some(ra) => ra + rb - x,
        None => rb - x,
    }
}

#[test]
fn each_convention_gives_its_contact_stiffness() {
    let (ra, rb) = (1.0e-3, 1.5e-3);
    let (kn, ks, emod, kratio) = (1.0e5, 5.0e4, 5.0e7, 2.0);
    let cases = [
        ("contact", StiffnessConvention::Contact { kn, ks }, kn),
        // PFC4 ball values in series: k·k/(k + k) = k/2 whatever the radii.
        (
            "ball_series",
            StiffnessConvention::BallSeries { kn, ks },
            0.5 * kn,
        ),
        // PFC5: π·min(R)²·E*/(R_A + R_B).
        (
            "deformability",
            StiffnessConvention::Deformability { emod, kratio },
            PI * ra * ra * emod / (ra + rb),
        ),
    ];
    for (name, conv, k) in cases {
        let u = settled_overlap(conv, Some(ra), rb, 0.0, false);
        let rel = (u - F / k) / (F / k);
        eprintln!(
            "{name}: overlap {u:e} m, F/k_n {:e} m (rel {rel:.1e})",
            F / k
        );
        assert!(rel.abs() < 1e-9, "{name}: overlap {u} vs F/k_n {}", F / k);
    }
    // Ball on a wall: `ball_series` puts the ball's k_n in series with the wall's, the others take
    // the wall's; `deformability` with a wall that takes its stiffness from the modulus (PFC5's
    // ball–facet contact, L = R): πR·E*, twice the ball–ball value of equal balls.
    let wall_kn = 3.0e4;
    for (name, conv, k, from_modulus) in [
        (
            "contact",
            StiffnessConvention::Contact { kn, ks },
            wall_kn,
            false,
        ),
        (
            "ball_series",
            StiffnessConvention::BallSeries { kn, ks },
            kn * wall_kn / (kn + wall_kn),
            false,
        ),
        (
            "deformability",
            StiffnessConvention::Deformability { emod, kratio },
            wall_kn,
            false,
        ),
        (
            "deformability, from the modulus",
            StiffnessConvention::Deformability { emod, kratio },
            PI * rb * emod,
            true,
        ),
    ] {
        let u = settled_overlap(conv, None, rb, wall_kn, from_modulus);
        let rel = (u - F / k) / (F / k);
        eprintln!(
            "{name} on a wall: overlap {u:e} m, F/k {:e} m (rel {rel:.1e})",
            F / k
        );
        assert!(
            rel.abs() < 1e-9,
            "{name} on a wall: overlap {u} vs {}",
            F / k
        );
    }
}

/// Local damping on a ball in free fall: F_d = F − α|F|sign(v) gives a = (1 − α)g once the ball
/// moves; on the first step v = 0, sign(0) = 0 and the full weight acts (physics.md §1.2).
#[test]
fn local_damping_of_a_falling_ball() {
    let (g, alpha, dt) = (9.81, 0.7, 1e-6);
    let mut cfg = config(1e5, 5e4, 0.5, dt);
    cfg.gravity = DVec3::new(0.0, 0.0, -g);
    cfg.local_damping = alpha;
    let mut balls = Balls::new();
    balls.push(1, DVec3::new(0.0, 0.0, 1.0), 1e-3, RHO);
    let mut sim = Simulation::new(cfg, balls, vec![]).unwrap();
    let n = 1000;
    sim.run(n).unwrap();
    let v = sim.balls().velocity[0].z;
    let expected = -g * dt - (n - 1) as f64 * (1.0 - alpha) * g * dt;
    assert!(
        (v - expected).abs() < 1e-12 * expected.abs(),
        "v {v} vs {expected}"
    );
}

/// A ball–wall contact's friction: PFC4 ball properties (`ball_series`) take the smaller of the
/// ball's and the wall's (physics.md §2.2); the other conventions the wall's own.
#[test]
fn ball_series_takes_the_smaller_friction_on_a_wall() {
    for conv in [
        StiffnessConvention::BallSeries { kn: 1e5, ks: 5e4 },
        StiffnessConvention::Contact { kn: 1e5, ks: 5e4 },
    ] {
        for (ball_mu, wall_mu) in [(0.3, 0.8), (0.8, 0.3)] {
            let mut cfg = config(1e5, 5e4, ball_mu, 1e-6);
            cfg.contact.stiffness = conv;
            let mut balls = Balls::new();
            balls.push(1, DVec3::new(0.0, 0.0, 0.999e-3), 1e-3, RHO);
            let floor = plane(1, DVec3::ZERO, DVec3::Z, 1e5, 5e4, wall_mu);
            let sim = Simulation::new(cfg, balls, vec![floor]).unwrap();
            let want = match conv {
                StiffnessConvention::BallSeries { .. } => 0.3,
                _ => wall_mu,
            };
            assert_eq!(
                sim.wall_contacts()[0].mu,
                want,
                "{conv:?}, ball {ball_mu}, wall {wall_mu}"
            );
        }
    }
}

/// PFC4 ball properties: under `ball_series` each ball may carry its own k_n, k_s, and a contact
/// puts its two balls' (or the ball's and the wall's) in series; a ball without its own takes
/// the model's. Checked through the settled overlap U = F/K of a pressed ball.
#[test]
fn ball_series_puts_each_balls_own_stiffness_in_series() {
    let (ra, rb, kn, ks, wall_kn) = (1.0e-3, 1.5e-3, 1.0e5, 5.0e4, 3.0e4);
    let conv = StiffnessConvention::BallSeries { kn, ks };
    let series = |a: f64, b: f64| a * b / (a + b);
    let own = |i: usize, k: f64| move |b: &mut Balls| b.kn[i] = k;
    for (name, u, k) in [
        // A with 4·10⁵ of its own, B the model's 10⁵.
        (
            "A its own",
            settled_overlap_of(conv, Some(ra), rb, 0.0, false, own(0, 4.0e5)),
            series(4.0e5, kn),
        ),
        (
            "B its own",
            settled_overlap_of(conv, Some(ra), rb, 0.0, false, own(1, 2.5e5)),
            series(kn, 2.5e5),
        ),
        // B's own 2·10⁵ against the wall's 3·10⁴.
        (
            "on a wall",
            settled_overlap_of(conv, None, rb, wall_kn, false, own(0, 2.0e5)),
            series(2.0e5, wall_kn),
        ),
    ] {
        let rel = (u - F / k) / (F / k);
        eprintln!("{name}: overlap {u:e} m, F/K {:e} m (rel {rel:.1e})", F / k);
        assert!(rel.abs() < 1e-9, "{name}: overlap {u} vs F/K {}", F / k);
    }
}

/// A pair held at a 1 µm overlap under `ball_series` (10⁵ / 5·10⁴ N/m balls): B's own k_n and
/// k_s set after the contact formed take effect through `refresh_stiffness`, in the force and in
/// the automatic timestep; a fixed timestep above the new critical one is refused, and a ball's
/// own stiffness under another convention is refused when the model is built.
#[test]
fn refresh_stiffness_applies_a_balls_new_stiffness() {
    let (r, kn, ks, u) = (1.0e-3, 1.0e5, 5.0e4, 1.0e-6);
    let build = |timestep: Timestep, conv: StiffnessConvention| {
        let mut cfg = config(kn, ks, 0.5, 1e-6);
        cfg.contact.stiffness = conv;
        cfg.timestep = timestep;
        let mut balls = Balls::new();
        balls.push(1, DVec3::ZERO, r, RHO);
        balls.push(2, DVec3::new(2.0 * r - u, 0.0, 0.0), r, RHO);
        balls.fixity[0] = FIX_TRANSLATION | FIX_ROTATION;
        balls.fixity[1] = FIX_ROTATION;
        Simulation::new(cfg, balls, vec![])
    };
    let series = StiffnessConvention::BallSeries { kn, ks };
    let mut sim = build(Timestep::Auto { safety: 0.8 }, series).unwrap();
    let m = sim.balls().mass[1];
    // B's only contact: K_tran = k_n + k_s of the contact, dt = 0.8 √(m/K_tran).
    let dt_of = |kn_c: f64, ks_c: f64| 0.8 * (m / (kn_c + ks_c)).sqrt();
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
    assert!(
        close(sim.dt(), dt_of(0.5 * kn, 0.5 * ks)),
        "dt {}",
        sim.dt()
    );
    sim.balls_mut().kn[1] = 3.0e5;
    sim.balls_mut().ks[1] = 1.5e5;
    sim.refresh_stiffness().unwrap();
    let (kn_c, ks_c) = (kn * 3.0e5 / (kn + 3.0e5), ks * 1.5e5 / (ks + 1.5e5));
    let (_, _, q) = sim.contacts().next().unwrap();
    assert_eq!((q.kn, q.ks), (kn_c, ks_c));
    assert!(close(sim.dt(), dt_of(kn_c, ks_c)), "dt {}", sim.dt());
    // B held where it is for one step: the force at the overlap U is the new K U.
    sim.balls_mut().fixity[1] = FIX_TRANSLATION | FIX_ROTATION;
    sim.step().unwrap();
    let f = sim.balls().force[1].x;
    assert!(close(f, kn_c * u), "F {f} vs K U {}", kn_c * u);

    // A fixed timestep between the old and the new critical one: accepted, then refused.
    let dt = 0.5 * (dt_of(0.5 * kn, 0.5 * ks) + dt_of(kn_c, ks_c)) / 0.8;
    let mut fixed = build(Timestep::Fixed(dt), series).unwrap();
    fixed.balls_mut().kn[1] = 3.0e5;
    fixed.balls_mut().ks[1] = 1.5e5;
    let e = fixed.refresh_stiffness().unwrap_err().to_string();
    assert!(e.contains("critical"), "{e}");

    // Under `contact` a ball's own stiffness means nothing: refused, naming the key.
    let mut contact = build(
        Timestep::Fixed(1e-6),
        StiffnessConvention::Contact { kn, ks },
    )
    .unwrap();
    contact.balls_mut().kn[0] = 2.0e5;
    let e = contact.refresh_stiffness().unwrap_err().to_string();
    assert!(e.contains("kn") && e.contains("ball_series"), "{e}");
}

/// Under `deformability` a ball may carry its own modulus: a contact is the two balls' halves in
/// series, k_n = π min(R)²/(R_A/E_A + R_B/E_B) (the connector form of physics.md §2.2; equal
/// moduli give PFC5's), and a wall that takes its stiffness from the modulus gives πR·E_ball.
/// Checked through the settled overlap U = F/k_n; a ball's own modulus under `ball_series` is
/// refused.
#[test]
fn deformability_takes_each_balls_own_modulus() {
    let (ra, rb, emod, kratio) = (1.0e-3, 1.5e-3, 5.0e7, 2.0);
    let conv = StiffnessConvention::Deformability { emod, kratio };
    let own = |i: usize, e: f64| move |b: &mut Balls| b.emod[i] = e;
    for (name, u, k) in [
        (
            "A its own",
            settled_overlap_of(conv, Some(ra), rb, 0.0, false, own(0, 2.0e7)),
            PI * ra * ra / (ra / 2.0e7 + rb / emod),
        ),
        (
            "both their own, equal",
            settled_overlap_of(conv, Some(ra), rb, 0.0, false, |b: &mut Balls| {
                b.emod.fill(8.0e7)
            }),
            PI * ra * ra * 8.0e7 / (ra + rb),
        ),
        (
            "on a wall from the modulus",
            settled_overlap_of(conv, None, rb, 3.0e4, true, own(0, 2.0e7)),
            PI * rb * 2.0e7,
        ),
    ] {
        let rel = (u - F / k) / (F / k);
        eprintln!(
            "{name}: overlap {u:e} m, F/k_n {:e} m (rel {rel:.1e})",
            F / k
        );
        assert!(rel.abs() < 1e-9, "{name}: overlap {u} vs F/k_n {}", F / k);
    }
    let mut cfg = config(1e5, 5e4, 0.5, 1e-6);
    cfg.contact.stiffness = StiffnessConvention::BallSeries { kn: 1e5, ks: 5e4 };
    let mut balls = Balls::new();
    balls.push(1, DVec3::ZERO, ra, RHO);
    balls.emod[0] = 2.0e7;
    let Err(e) = Simulation::new(cfg, balls, vec![]) else {
        panic!("a ball's own modulus under ball_series was accepted");
    };
    let e = e.to_string();
    assert!(e.contains("emod") && e.contains("deformability"), "{e}");
}
