//! Bodies of several walls (`WallBody::group`: a mesh's facets moving as one rigid body with
//! mass): a platen of two facets oscillates on a held ball exactly as the rectangle of the same
//! mass does; a free cube of twelve facets struck at a corner by a ball takes the momentum of the
//! collision and stays whole; its critical timestep counts the contacts of all its facets; a
//! restart ends bit for bit as an uninterrupted run; and bad bodies are refused by name.

mod common;

use common::{config, RHO};
use soildem_engine::mesh::triangle;
use soildem_engine::*;

const R: f64 = 0.01;
const KN: f64 = 1e4;

/// A body of mass `mass` in group `group`, free along `freedom`.
fn body(mass: f64, group: u64, freedom: Freedom) -> WallBody {
    WallBody {
        freedom,
        group: Some(group),
        ..WallBody::new(mass)
    }
}

/// The square platen [−0.05, 0.05]² at height `z`, facing down, as two facets split along its
/// diagonal (a body of mass `mass`, free along z).
fn facet_platen(z: f64, mass: f64) -> Vec<Wall> {
    let p = |x: f64, y: f64| DVec3::new(x, y, z);
    let corners = [
        [p(-0.05, -0.05), p(0.05, 0.05), p(0.05, -0.05)],
        [p(-0.05, -0.05), p(-0.05, 0.05), p(0.05, 0.05)],
    ];
    corners
        .into_iter()
        .map(|v| {
            let mut w = Wall::new(1, triangle(v).unwrap(), KN, 0.5 * KN, 0.0);
            w.pivot = DVec3::new(0.0, 0.0, z);
            w.body = Some(body(mass, 1, Freedom::Axis(DVec3::Z)));
            w
        })
        .collect()
}

/// The same platen as one rectangle.
fn rectangle_platen(z: f64, mass: f64) -> Wall {
    let mut w = common::platen(z, mass, KN);
    w.body.as_mut().unwrap().freedom = Freedom::Axis(DVec3::Z);
    w
}

/// Held balls at the points `at` (z = 0).
fn held_balls(at: &[(f64, f64)]) -> Balls {
    let mut balls = Balls::new();
    for (i, (x, y)) in at.iter().enumerate() {
        let b = balls.push(i as u64 + 1, DVec3::new(*x, *y, 0.0), R, RHO);
        balls.fixity[b] = FIX_TRANSLATION | FIX_ROTATION;
    }
    balls
}

/// The platen of two facets let go under gravity on a held ball below one facet, and on one
/// below its seam: both oscillate as the rectangle of the same mass, bit for bit (the sum of
/// the facets' forces is the one facet's), and the two facets keep one velocity.
#[test]
fn a_platen_of_two_facets_moves_as_the_rectangle_of_its_mass() {
    let (m, g, dt) = (0.1, 9.81, 1e-5);
    let z0 = R - 1.5 * m * g / KN;
    let mut cfg = config(KN, 0.5 * KN, 0.0, dt);
    cfg.gravity = DVec3::new(0.0, 0.0, -g);
    for spot in [(0.02, -0.01), (0.01, 0.01)] {
        let mut facets =
            Simulation::new(cfg.clone(), held_balls(&[spot]), facet_platen(z0, m)).unwrap();
        let mut rect = Simulation::new(
            cfg.clone(),
            held_balls(&[spot]),
            vec![rectangle_platen(z0, m)],
        )
        .unwrap();
        let mut highest: f64 = f64::NEG_INFINITY;
        for _ in 0..20_000 {
            facets.step().unwrap();
            rect.step().unwrap();
            let (a, b) = (&facets.walls()[0], &facets.walls()[1]);
            assert_eq!(a.velocity, b.velocity);
            assert_eq!(a.velocity, rect.walls()[0].velocity);
            let z = a.shape.origin().z;
            assert_eq!(z, rect.walls()[0].shape.origin().z);
            highest = highest.max(z);
        }
        let pushing = facets
            .walls()
            .iter()
            .filter(|w| w.contact_count > 0)
            .count();
        eprintln!(
            "two-facet platen, ball at {spot:?}: highest at {:.6e} m (the rectangle's the same); {pushing} facet(s) pushing",
            highest
        );
        // Let go at rest at the overlap δ_eq + A (δ_eq = mg/k_n, A = δ_eq/2), it rose to δ_eq − A.
        let least = (R - highest) / (m * g / KN);
        assert!((least - 0.5).abs() < 0.01, "{least}");
        assert_eq!(pushing, 1);
        assert_eq!(facets.energy().kinetic, rect.energy().kinetic);
    }
}

/// The cube [0, 0.1]³ as twelve facets facing out, one body of mass `mass` free in all
/// directions.
fn cube(mass: f64) -> Vec<Wall> {
    common::cube_facets()
        .into_iter()
        .map(|t| {
            let mut w = Wall::new(3, triangle(t).unwrap(), KN, 0.5 * KN, 0.0);
            w.pivot = DVec3::splat(0.05);
            w.body = Some(body(mass, 3, Freedom::All));
            w
        })
        .collect()
}

/// A ball at v₀ along the cube's diagonal strikes its corner; the cube of mass M is free, no
/// gravity, friction or damping. Momentum along each axis is kept to rounding, the collision
/// is elastic along the diagonal, v_ball = (m − M)/(m + M)·v₀ and v_cube = 2m/(m + M)·v₀ to the
/// leapfrog's accuracy, the twelve facets keep one velocity and the cube's shared corners stay
/// shared.
#[test]
fn a_free_cube_struck_at_its_corner_takes_the_momentum_of_an_elastic_collision() {
    let v0 = 0.2;
    let d = DVec3::ONE.normalize();
    let mut balls = Balls::new();
    balls.push(1, DVec3::splat(0.1) + (R + 1e-4) * d, R, RHO);
    balls.velocity[0] = -v0 * d;
    let mb = balls.mass[0];
    let mw = 3.0 * mb;
    let walls = cube(mw);
    let mut sim = Simulation::new(config(KN, 0.5 * KN, 0.0, 2e-6), balls, walls).unwrap();
    let p0 = -mb * v0 * d;
    let e0 = 0.5 * mb * v0 * v0;
    sim.run(20_000).unwrap();
    let (vb, vw) = (sim.balls().velocity[0], sim.walls()[0].velocity);
    assert!(sim.walls().iter().all(|w| w.contact_count == 0));
    assert!(sim.walls().iter().all(|w| w.velocity == vw));
    let momentum = mb * vb + mw * vw;
    let (vb_exact, vw_exact) = ((mb - mw) / (mb + mw) * v0, 2.0 * mb / (mb + mw) * v0);
    let energy = 0.5 * mb * vb.length_squared() + 0.5 * mw * vw.length_squared();
    eprintln!(
        "ball on a free cube's corner, along its path: ball {:.6e} (exact {:.6e}), cube {:.6e} (exact {:.6e}) m/s; momentum off by {:.2e}, energy by {:.2e}; residual {:.2e} J",
        vb.dot(-d),
        vb_exact,
        vw.dot(-d),
        vw_exact,
        (momentum - p0).length() / p0.length(),
        (energy - e0) / e0,
        sim.energy().residual()
    );
    assert!((momentum - p0).length() < 1e-12 * p0.length(), "{momentum}");
    assert!((vb + vb_exact * d).length() < 2e-3 * v0, "{vb}");
    assert!((vw + vw_exact * d).length() < 2e-3 * v0, "{vw}");
    assert!((energy - e0).abs() < 2e-3 * e0);
    assert!(sim.energy().residual().abs() < 2e-3 * e0);
    // Every facet's corners moved by the same steps: the corner (0.1, 0.1, 0.1) of each facet
    // that has it is at one point.
    let moved = sim.walls()[0].pivot - DVec3::splat(0.05);
    let corner = DVec3::splat(0.1) + moved;
    let at_corner: Vec<DVec3> = sim
        .walls()
        .iter()
        .flat_map(|w| match w.shape {
            WallShape::Triangle { vertices, .. } => vertices.to_vec(),
            _ => vec![],
        })
        .filter(|v| (*v - corner).length() < 1e-9)
        .collect();
    assert_eq!(at_corner.len(), 6, "the corner belongs to six facets");
    assert!(
        at_corner.iter().all(|v| *v == at_corner[0]),
        "{at_corner:?}"
    );
}

/// A two-facet platen resting on two held balls, one under each facet: its critical timestep is
/// √(m/K) with K the k_n + k_s of both contacts; a fixed timestep above it is refused naming the
/// body's first wall.
#[test]
fn a_body_s_critical_timestep_counts_the_contacts_of_all_its_walls() {
    let m = 0.02;
    let z = R - 1e-5;
    let sim = Simulation::new(
        config(KN, 0.5 * KN, 0.0, 1e-6),
        held_balls(&[(0.02, -0.01), (-0.02, 0.01)]),
        facet_platen(z, m),
    )
    .unwrap();
    assert_eq!(sim.walls().iter().map(|w| w.contact_count).sum::<u32>(), 0);
    let (t, wall) = sim.wall_critical_timestep();
    let exact = (m / (2.0 * 1.5 * KN)).sqrt();
    eprintln!("two-facet platen on two balls: critical {t:.6e} s (exact {exact:.6e})");
    assert!((t - exact).abs() < 1e-12 * exact, "{t}");
    assert_eq!(wall, Some(0));
    let too_large = config(KN, 0.5 * KN, 0.0, 1.01 * exact);
    let err = Simulation::new(
        too_large,
        held_balls(&[(0.02, -0.01), (-0.02, 0.01)]),
        facet_platen(z, m),
    )
    .err()
    .expect("refused");
    assert!(err.to_string().contains("wall 1"), "{err}");
}

/// The cube struck at its corner, stopped halfway through the collision and restarted from a
/// checkpoint: it ends bit for bit as the uninterrupted run.
#[test]
fn a_body_of_several_walls_restarts_bit_for_bit() {
    let setup = || {
        let d = DVec3::ONE.normalize();
        let mut balls = Balls::new();
        balls.push(1, DVec3::splat(0.1) + (R + 1e-4) * d, R, RHO);
        balls.velocity[0] = DVec3::new(-0.15, -0.1, -0.12);
        let mut cfg = config(KN, 0.5 * KN, 0.3, 2e-6);
        cfg.gravity = DVec3::new(0.0, 0.0, -1.0);
        let mw = 2.0 * balls.mass[0];
        Simulation::new(cfg, balls, cube(mw)).unwrap()
    };
    let mut whole = setup();
    whole.run(3_000).unwrap();
    let mut first = setup();
    first.run(1_400).unwrap();
    assert!(first.walls().iter().any(|w| w.contact_count > 0));
    let dir = std::env::temp_dir().join(format!("soildem-mesh-body-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("cube.ckpt");
    first.save_checkpoint(&path).unwrap();
    let mut second = Simulation::load_checkpoint(&path, None).unwrap();
    second.run(1_600).unwrap();
    std::fs::remove_dir_all(&dir).ok();
    assert_eq!(whole.balls().position, second.balls().position);
    assert_eq!(whole.balls().velocity, second.balls().velocity);
    for (a, b) in whole.walls().iter().zip(second.walls()) {
        assert_eq!(a.shape, b.shape);
        assert_eq!(a.velocity, b.velocity);
    }
    assert!(whole.walls()[0].velocity != DVec3::ZERO);
}

/// Bad bodies: a group split by another wall, members of unequal mass, load or velocity, and a
/// group free along its normal (its facets' normals differ) are refused naming the wall and the
/// key.
#[test]
fn bad_bodies_are_refused_by_name() {
    let cfg = config(KN, 0.5 * KN, 0.0, 1e-6);
    let refuse = |walls: Vec<Wall>, key: &str| {
        let err = Simulation::new(cfg.clone(), held_balls(&[(0.0, 0.0)]), walls)
            .err()
            .expect("refused")
            .to_string();
        eprintln!("{err}");
        assert!(err.contains(key), "{err} (wanted {key})");
    };
    let z = 0.05;
    let mut split = facet_platen(z, 1.0);
    split.insert(1, rectangle_platen(0.2, 1.0));
    split[1].id = 9;
    refuse(split, "group");
    let mut unequal = facet_platen(z, 1.0);
    unequal[1].body.as_mut().unwrap().mass = 2.0;
    refuse(unequal, "wall 1: mass");
    let mut loaded = facet_platen(z, 1.0);
    loaded[1].body.as_mut().unwrap().applied_force = DVec3::Z;
    refuse(loaded, "applied_force");
    let mut moving = facet_platen(z, 1.0);
    moving[1].velocity = DVec3::X;
    refuse(moving, "velocity");
    let mut normal = facet_platen(z, 1.0);
    for w in &mut normal {
        w.body.as_mut().unwrap().freedom = Freedom::Normal;
    }
    refuse(normal, "free");
}
