//! Triangle walls and meshes of them: a flat floor of two facets holds a pressed ball with one
//! contact wherever it stands (inside a facet, on the seam, at a shared corner, at the rim); a
//! mildly convex ridge pushes a ball beside it through its face only and one on top through the
//! ridge once; a concave groove pushes a ball in it through both faces; a closed cube mesh pushes
//! a ball at its corner and one beyond an edge once; a ball sliding over the seams of a coarse
//! and a fine mesh does what it does on a rectangle.

mod common;

use common::{config, RHO};
use soildem_engine::mesh::{parse_stl, triangle};
use soildem_engine::*;

const R: f64 = 0.01;
const KN: f64 = 1e4;

fn facet(id: u64, v: [DVec3; 3]) -> Wall {
    Wall::new(id, triangle(v).expect("a triangle"), KN, 0.5 * KN, 0.0)
}

/// The square [0, 0.1]² in the plane z = 0 as two facets split along its diagonal, facing up.
fn floor() -> Vec<Wall> {
    let p = |x: f64, y: f64| DVec3::new(x, y, 0.0);
    vec![
        facet(1, [p(0.0, 0.0), p(0.1, 0.0), p(0.1, 0.1)]),
        facet(1, [p(0.0, 0.0), p(0.1, 0.1), p(0.0, 0.1)]),
    ]
}

/// The wall contacts of each ball that push it (a normal force).
fn pushing(sim: &Simulation) -> Vec<usize> {
    let mut n = vec![0; sim.balls().len()];
    for c in sim.wall_contacts() {
        if c.fn_ > 0.0 {
            n[c.ball as usize] += 1;
        }
    }
    n
}

#[test]
fn a_ball_pressed_on_a_two_facet_floor_rests_on_one_contact_anywhere() {
    let f = 0.2;
    let mut cfg = config(KN, 0.5 * KN, 0.0, 5e-5);
    cfg.local_damping = 0.7;
    let mut balls = Balls::new();
    // Inside a facet, on the diagonal seam, at the seam's end (a corner of both facets), at the
    // rim (an edge of one facet only), and at the far corner of the seam.
    let spots = [
        (0.07, 0.02),
        (0.05, 0.05),
        (0.0, 0.0),
        (0.05, 0.0),
        (0.1, 0.1),
    ];
    for (i, (x, y)) in spots.iter().enumerate() {
        let b = balls.push(i as u64 + 1, DVec3::new(*x, *y, R), R, RHO);
        balls.applied_force[b] = DVec3::new(0.0, 0.0, -f);
    }
    // Far apart from one another: 0.05 m at least, more than two radii.
    let mut sim = Simulation::new(cfg, balls, floor()).unwrap();
    sim.run(20_000).unwrap();
    for (i, spot) in spots.iter().enumerate() {
        let p = sim.balls().position[i];
        let overlap = R - p.z;
        eprintln!(
            "ball at {spot:?}: overlap {overlap:.9e} m (F/k_n = {:.9e})",
            f / KN
        );
        assert!(
            (overlap - f / KN).abs() < 1e-9 * f / KN,
            "{spot:?}: {overlap}"
        );
        assert_eq!((p.x, p.y), *spot, "no sideways push");
    }
    assert_eq!(pushing(&sim), vec![1; spots.len()]);
    let total: f64 = sim.walls().iter().map(|w| w.force.z).sum();
    assert!((total + spots.len() as f64 * f).abs() < 1e-9);
}

/// Holds one ball at `x` against `walls` for one step; returns the contact force on it and how
/// many contacts push it.
fn held_force(x: DVec3, walls: Vec<Wall>) -> (DVec3, usize) {
    let mut balls = Balls::new();
    balls.push(1, x, R, RHO);
    balls.fixity[0] = FIX_TRANSLATION | FIX_ROTATION;
    let mut sim = Simulation::new(config(KN, 0.5 * KN, 0.0, 1e-5), balls, walls).unwrap();
    sim.step().unwrap();
    (sim.balls().force[0], pushing(&sim)[0])
}

#[test]
fn a_mild_ridge_pushes_a_ball_beside_it_through_its_face_and_one_on_top_once() {
    // A roof along y, its two faces falling 10° from the ridge at x = 0, z = 0.
    let t = 10f64.to_radians().tan();
    let (l, w) = (0.1, 0.1);
    let q = |x: f64, y: f64| DVec3::new(x, y, -t * x.abs());
    let roof = || {
        vec![
            facet(1, [q(0.0, -w), q(l, -w), q(l, w)]),
            facet(1, [q(0.0, -w), q(l, w), q(0.0, w)]),
            facet(1, [q(0.0, -w), q(0.0, w), q(-l, w)]),
            facet(1, [q(0.0, -w), q(-l, w), q(-l, -w)]),
        ]
    };
    let delta = 1e-4;
    // Over the right face, 2 mm from the ridge, overlapping it by δ: the left face's nearest
    // point is the ridge, within reach too, but the right face is nearer.
    let n1 = DVec3::new(t, 0.0, 1.0).normalize();
    let foot = q(0.002, 0.0);
    let (force, n) = held_force(foot + (R - delta) * n1, roof());
    eprintln!(
        "beside the ridge: {force:?} ({n} contact(s)), k_n δ n₁ = {:?}",
        KN * delta * n1
    );
    assert_eq!(n, 1);
    assert!((force - KN * delta * n1).length() < 1e-9 * KN * delta);
    // Straight above the ridge, overlapping it by δ: one contact, pushed straight up.
    let (force, n) = held_force(DVec3::new(0.0, 0.0, R - delta), roof());
    assert_eq!(n, 1);
    assert!((force - DVec3::new(0.0, 0.0, KN * delta)).length() < 1e-9 * KN * delta);
}

#[test]
fn a_concave_groove_pushes_a_ball_in_it_through_both_faces() {
    // A 90° groove along y: faces z = x (x ≥ 0) and z = −x (x ≤ 0), facing into the groove.
    let (l, w) = (0.05, 0.05);
    let q = |x: f64, y: f64| DVec3::new(x, y, x.abs());
    let groove = vec![
        facet(1, [q(0.0, -w), q(l, w), q(0.0, w)]),
        facet(1, [q(0.0, -w), q(l, -w), q(l, w)]),
        facet(1, [q(0.0, -w), q(-l, w), q(-l, -w)]),
        facet(1, [q(0.0, -w), q(0.0, w), q(-l, w)]),
    ];
    for f in &groove {
        assert!(f.shape.normal().z > 0.0, "facing into the groove");
    }
    let delta = 1e-4;
    // On the groove's axis, R − δ from each face.
    let (force, n) = held_force(DVec3::new(0.0, 0.0, (R - delta) * 2f64.sqrt()), groove);
    let expected = DVec3::new(0.0, 0.0, 2f64.sqrt() * KN * delta);
    eprintln!("in the groove: {force:?} ({n} contacts), expected {expected:?}");
    assert_eq!(n, 2);
    assert!((force - expected).length() < 1e-9 * KN * delta);
}

/// The unit cube [0, 0.1]³ as an ASCII STL of 12 facets, counter-clockwise seen from outside.
fn cube_stl() -> String {
    let mut s = String::from("solid cube\n");
    for tri in common::cube_facets() {
        s += "facet normal 0 0 0\nouter loop\n";
        for p in tri {
            s += &format!("vertex {} {} {}\n", p.x, p.y, p.z);
        }
        s += "endloop\nendfacet\n";
    }
    s + "endsolid cube\n"
}

#[test]
fn a_cube_mesh_pushes_a_ball_at_its_corner_and_one_beyond_an_edge_once() {
    let facets = parse_stl(cube_stl().as_bytes()).unwrap();
    assert_eq!(facets.len(), 12);
    let cube = || -> Vec<Wall> { facets.iter().map(|v| facet(3, *v)).collect() };
    for w in cube() {
        // Outward: the normal points away from the centre.
        assert!((w.shape.origin() - DVec3::splat(0.05)).dot(w.shape.normal()) > 0.0);
    }
    let delta = 1e-4;
    // Beyond the corner (0.1, 0.1, 0.1), along the diagonal.
    let d = DVec3::ONE.normalize();
    let (force, n) = held_force(DVec3::splat(0.1) + (R - delta) * d, cube());
    eprintln!("at the corner: {force:?} ({n} contact(s))");
    assert_eq!(n, 1);
    assert!((force - KN * delta * d).length() < 1e-9 * KN * delta);
    // Beyond the edge x = y = 0.1 (a seam of no two facets of one face), 3 cm along it.
    let e = DVec3::new(1.0, 1.0, 0.0).normalize();
    let (force, n) = held_force(DVec3::new(0.1, 0.1, 0.03) + (R - delta) * e, cube());
    assert_eq!(n, 1);
    assert!((force - KN * delta * e).length() < 1e-9 * KN * delta);
    // On a face's diagonal seam, and near a face's corner but over the face.
    let (force, n) = held_force(DVec3::new(0.05, 0.05, 0.1 + R - delta), cube());
    assert_eq!(n, 1);
    assert!((force - DVec3::new(0.0, 0.0, KN * delta)).length() < 1e-9 * KN * delta);
    let (force, n) = held_force(DVec3::new(0.099, 0.098, 0.1 + R - delta), cube());
    assert_eq!(n, 1);
    assert!((force - DVec3::new(0.0, 0.0, KN * delta)).length() < 1e-9 * KN * delta);
}

/// A ball thrown across the two-facet floor over its seam, and across a floor of 3,200 facets
/// a quarter of its radius across, with friction and gravity, against the same ball on a
/// rectangle: it slides, starts rolling, and ends where the rectangle's ball does, its contact's
/// history carried from facet to facet.
#[test]
fn a_ball_sliding_over_the_seam_does_what_it_does_on_a_rectangle() {
    let run = |walls: Vec<Wall>| {
        let mut cfg = config(KN, 0.5 * KN, 0.3, 2e-5);
        cfg.gravity = DVec3::new(0.0, 0.0, -9.81);
        let mut balls = Balls::new();
        let z = R - balls_weight() / KN;
        balls.push(1, DVec3::new(0.02, 0.03, z), R, RHO);
        balls.velocity[0] = DVec3::new(0.3, 0.0, 0.0);
        let mut sim = Simulation::new(cfg, balls, walls).unwrap();
        sim.run(5_000).unwrap();
        let x = sim.balls().position[0];
        sim.run(5_000).unwrap();
        // The mean velocity over the last 0.1 s (the shear spring, undamped, rings about it).
        let p = sim.balls().position[0];
        (p, (p - x) / 0.1)
    };
    let mut facets = floor();
    for f in &mut facets {
        f.friction = 0.3;
    }
    // And a floor of 2 × 40² facets 2.5 mm across, a quarter of the ball's radius.
    let mut fine = Vec::new();
    let m = 40;
    for i in 0..m {
        for j in 0..m {
            let p = |a: usize, b: usize| {
                DVec3::new(0.1 * a as f64 / m as f64, 0.1 * b as f64 / m as f64, 0.0)
            };
            for v in [
                [p(i, j), p(i + 1, j), p(i + 1, j + 1)],
                [p(i, j), p(i + 1, j + 1), p(i, j + 1)],
            ] {
                let mut f = facet(1, v);
                f.friction = 0.3;
                fine.push(f);
            }
        }
    }
    let rect = WallShape::Rectangle {
        center: DVec3::new(0.05, 0.05, 0.0),
        normal: DVec3::Z,
        axis_u: DVec3::X,
        half_u: 0.05,
        half_v: 0.05,
    };
    let (pm, vm) = run(facets);
    let (pr, vr) = run(vec![Wall::new(1, rect, KN, 0.5 * KN, 0.3)]);
    let (pf, vf) = run(fine);
    eprintln!(
        "over the seam: at {pm:?}, {vm:?}; on a rectangle: at {pr:?}, {vr:?}; {:.3e} m apart; over 3,200 facets {:.3e} m apart, mean velocities {:.3e} m/s apart",
        (pm - pr).length(),
        (pf - pr).length(),
        (vf - vr).length()
    );
    // The history carried over each seam: the same motion (bit for bit here, flat facets
    // turning no frame).
    assert!((pf - pr).length() < 1e-12, "{pf} {pr}");
    assert!((vf - vr).length() < 1e-12, "{vf} {vr}");
    // Rolling at 5/7 v₀ once its slip has stopped (after 2v₀/(7μg) = 29 ms).
    assert!((vr.x / (0.3 * 5.0 / 7.0) - 1.0).abs() < 2e-3, "{vr}");
    assert!(pm.x > 0.05, "it crossed the seam");
    assert!((pm - pr).length() < 1e-12, "{pm} {pr}");
    assert!((vm - vr).length() < 1e-12, "{vm} {vr}");
}

fn balls_weight() -> f64 {
    RHO * 4.0 / 3.0 * std::f64::consts::PI * R.powi(3) * 9.81
}
