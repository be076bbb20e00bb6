//! The step visits only the walls that move and those the balls touch (a mesh's thousands of
//! facets at rest cost nothing a step). These tests change walls at rest between steps, through
//! `Simulation::walls_mut`, and check that the step sees each change: a wall put into a ball
//! beyond the skin, a wall set moving, a wall whose ball leaves it, and a floor of many facets
//! of which the balls touch a few.

mod common;

use common::{config, plane, RHO};
use soildem_engine::mesh::triangle;
use soildem_engine::*;

const R: f64 = 0.01;
const KN: f64 = 1e4;

/// One ball at the origin, at rest, no gravity.
fn ball() -> Balls {
    let mut balls = Balls::new();
    balls.push(1, DVec3::ZERO, R, RHO);
    balls
}

/// A plane at rest moved from far below the ball (beyond margin and skin) to overlap it by δ
/// between two steps: the next step finds the contact (the move counts in the rebuild test) and
/// pushes the ball by k_n δ.
#[test]
fn a_wall_at_rest_moved_between_steps_is_seen() {
    let cfg = config(KN, 0.5 * KN, 0.0, 1e-6);
    let floor = plane(1, DVec3::new(0.0, 0.0, -0.05), DVec3::Z, KN, 0.5 * KN, 0.0);
    let mut sim = Simulation::new(cfg, ball(), vec![floor]).unwrap();
    sim.run(10).unwrap();
    assert_eq!(sim.walls()[0].contact_count, 0);
    let delta = 1e-5;
    sim.walls_mut()[0]
        .shape
        .translate(DVec3::new(0.0, 0.0, 0.05 - R + delta));
    sim.step().unwrap();
    let w = &sim.walls()[0];
    assert_eq!(w.contact_count, 1);
    assert!(
        (w.force.z + KN * delta).abs() < 1e-9 * KN * delta,
        "{}",
        w.force
    );
}

/// A plane at rest under a ball, then given a velocity through `walls_mut`: it moves by v Δt a
/// step from then on, and its work counts; stopped again, it stays.
#[test]
fn a_wall_at_rest_set_moving_moves() {
    let dt = 1e-6;
    let cfg = config(KN, 0.5 * KN, 0.0, dt);
    let floor = plane(1, DVec3::new(0.0, 0.0, -0.02), DVec3::Z, KN, 0.5 * KN, 0.0);
    let mut sim = Simulation::new(cfg, ball(), vec![floor]).unwrap();
    sim.run(5).unwrap();
    let z0 = sim.walls()[0].shape.origin().z;
    sim.walls_mut()[0].velocity = DVec3::new(0.0, 0.0, 0.1);
    sim.run(100).unwrap();
    let z1 = sim.walls()[0].shape.origin().z;
    assert!((z1 - z0 - 100.0 * 0.1 * dt).abs() < 1e-15, "{z0} {z1}");
    sim.walls_mut()[0].velocity = DVec3::ZERO;
    sim.run(100).unwrap();
    assert_eq!(sim.walls()[0].shape.origin().z, z1);
}

/// A ball pressed onto a plane at rest, then flying off it: the wall's force is k_n δ while the
/// ball touches and exactly zero once it has left (its sums cleared although it does not move).
#[test]
fn a_wall_at_rest_left_by_its_ball_carries_nothing() {
    let cfg = config(KN, 0.5 * KN, 0.0, 1e-6);
    let floor = plane(
        1,
        DVec3::new(0.0, 0.0, -R + 1e-5),
        DVec3::Z,
        KN,
        0.5 * KN,
        0.0,
    );
    let mut balls = ball();
    balls.velocity[0] = DVec3::new(0.0, 0.0, 0.5);
    let mut sim = Simulation::new(cfg, balls, vec![floor]).unwrap();
    sim.step().unwrap();
    assert_eq!(sim.walls()[0].contact_count, 1);
    assert!(sim.walls()[0].force.z < 0.0);
    sim.run(2_000).unwrap();
    let w = &sim.walls()[0];
    assert_eq!(
        (w.contact_count, w.force, w.contact_stiffness),
        (0, DVec3::ZERO, 0.0)
    );
    assert!(sim.balls().velocity[0].z > 0.0);
}

/// A floor of 2 × 20 × 20 facets at rest; four balls dropped onto it under gravity: the facets
/// touched carry the balls' weight (summed over the floor: 4 m g once they rest, to 1e-6), those
/// untouched nothing; and the same model run with every wall visited (a `walls_mut` call before
/// each step) ends bit for bit the same.
#[test]
fn a_floor_of_many_facets_at_rest_matches_visiting_every_wall() {
    let n = 20;
    let l = 0.2 / n as f64;
    let mut walls = Vec::new();
    for i in 0..n {
        for j in 0..n {
            let p = |a: usize, b: usize| DVec3::new(a as f64 * l, b as f64 * l, 0.0);
            for t in [
                [p(i, j), p(i + 1, j), p(i + 1, j + 1)],
                [p(i, j), p(i + 1, j + 1), p(i, j + 1)],
            ] {
                walls.push(Wall::new(2, triangle(t).unwrap(), KN, 0.5 * KN, 0.3));
            }
        }
    }
    let mut cfg = config(KN, 0.5 * KN, 0.3, 1e-5);
    cfg.gravity = DVec3::new(0.0, 0.0, -9.81);
    cfg.local_damping = 0.7;
    let mut balls = Balls::new();
    for (k, (x, y)) in [(0.031, 0.047), (0.12, 0.05), (0.155, 0.171), (0.07, 0.13)]
        .into_iter()
        .enumerate()
    {
        balls.push(k as u64 + 1, DVec3::new(x, y, R + 1e-3 * k as f64), R, RHO);
    }
    let mut lazy = Simulation::new(cfg.clone(), balls.clone(), walls.clone()).unwrap();
    let mut eager = Simulation::new(cfg, balls, walls).unwrap();
    for _ in 0..20_000 {
        lazy.step().unwrap();
        eager.walls_mut();
        eager.step().unwrap();
    }
    let weight = 4.0 * lazy.balls().mass[0] * 9.81;
    let fz: f64 = lazy.walls().iter().map(|w| w.force.z).sum();
    let touched = lazy.walls().iter().filter(|w| w.contact_count > 0).count();
    eprintln!(
        "floor of {} facets: {touched} touched, carrying {fz:.9} N of the weight {weight:.9} N",
        lazy.walls().len()
    );
    assert!((fz + weight).abs() < 1e-6 * weight, "{fz} {weight}");
    assert!((4..=8).contains(&touched), "{touched}");
    for (a, b) in lazy.walls().iter().zip(eager.walls()) {
        assert_eq!(
            (a.force, a.moment, a.contact_count),
            (b.force, b.moment, b.contact_count)
        );
    }
    assert_eq!(lazy.balls().position, eager.balls().position);
    assert_eq!(lazy.energy().boundary_work, eager.energy().boundary_work);
}
