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
