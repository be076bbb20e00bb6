//! A domain that removes the balls leaving it (PFC's domain condition `destroy`): the ball is
//! removed and logged, the energy it takes is booked so the balance still closes, the balls that
//! stay go on bit for bit as in a model without a domain, and the neighbour rebuilds stop.

mod common;
use common::*;
use soildem_engine::*;

const RB: f64 = 0.001;

/// Ball 8 (index 0) thrown up at `v` m/s; balls 5 and 6 side by side on a floor, pressed 1 nm
/// into it and into each other, oscillating by nanometres (no damping); gravity.
fn model(domain: Option<Domain>, v: f64) -> Simulation {
    let mut cfg = config(1e5, 5e4, 0.5, 1e-6);
    cfg.gravity = DVec3::new(0.0, 0.0, -9.81);
    cfg.domain = domain;
    let mut b = Balls::new();
    b.push(8, DVec3::new(-0.004, 0.0, RB * 1.01), RB, 2600.0);
    b.velocity[0] = DVec3::new(0.1, 0.0, v);
    b.push(5, DVec3::new(0.0, 0.0, RB * (1.0 - 1e-6)), RB, 2600.0);
    b.push(
        6,
        DVec3::new(2.0 * RB * (1.0 - 1e-6), 0.0, RB * (1.0 - 1e-6)),
        RB,
        2600.0,
    );
    let floor = plane(1, DVec3::ZERO, DVec3::Z, 1e5, 5e4, 0.5);
    Simulation::new(cfg, b, vec![floor]).unwrap()
}

fn removing() -> Domain {
    Domain {
        min: DVec3::new(-0.01, -0.01, -0.001),
        max: DVec3::new(0.01, 0.01, 0.01),
        exit: DomainExit::Remove,
    }
}

#[test]
fn a_ball_leaving_a_removing_domain_is_removed_logged_and_booked() {
    let mut sim = model(Some(removing()), 2.0);
    let skin = sim.state.skin;
    // Ball 8 rises 9 mm at about 2 m/s: out after about 4,500 steps.
    sim.run(4000).unwrap();
    assert_eq!(sim.balls().len(), 3);
    let before = sim.energy();
    let (m, v_top) = {
        let b = sim.balls();
        (b.inertial_mass[0], b.velocity[0])
    };
    sim.run(2000).unwrap();
    assert_eq!(sim.balls().len(), 2);
    assert_eq!(sim.balls().id, vec![5, 6]);
    assert_eq!(sim.removed_count(), 1);
    let removed = sim.take_removed();
    assert_eq!(removed.len(), 1);
    let r = removed[0];
    assert_eq!(r.id, 8);
    assert!((4000..4600).contains(&r.step), "removed at step {}", r.step);
    let past = r.position.z - 0.01;
    assert!(
        past > 0.0 && past <= 0.5 * skin + 1e-5,
        "{past} m past the face"
    );
    // It took its kinetic energy (it touched nothing): ½m|v|², v as it left (within the 600 steps
    // of gravity between the sample and the exit: 9.81 × 6e-4 = 6 mm/s of 1.95 m/s).
    let ek = 0.5 * m * v_top.length_squared();
    assert!(
        (r.energy / ek - 1.0).abs() < 0.01,
        "{} J vs {ek} J",
        r.energy
    );
    let e = sim.energy();
    assert_eq!(e.removed, r.energy);
    // The balance closes as before the removal: the residual moved by far less than the energy
    // taken (without the booking it would have moved by all of it).
    // The kinetic term takes the mean of a ball's two half-step velocities, the booking the last
    // one: they differ by gΔt/2, so the residual moves by about m|v|gΔt/2 (measured: 1.07e-10 J);
    // twice that is allowed.
    let drift = (e.residual() - before.residual()).abs();
    let bound = m * v_top.length() * 9.81 * 1e-6;
    assert!(
        drift < bound,
        "residual moved by {drift} J ({bound} J allowed; {} J taken)",
        r.energy
    );
    assert!(sim.take_removed().is_empty());
}

#[test]
fn the_balls_that_stay_go_on_bit_for_bit_and_the_rebuilds_stop() {
    let mut kept = model(Some(removing()), 2.0);
    let mut free = model(None, 2.0);
    kept.run(6000).unwrap();
    free.run(6000).unwrap();
    assert_eq!(kept.balls().len(), 2);
    let (r0, f0) = (kept.state.rebuilds, free.state.rebuilds);
    kept.run(20000).unwrap();
    free.run(20000).unwrap();
    // Balls 5 and 6 (indices 0, 1 here, 1, 2 there), with their contact's history, are the same.
    let (k, f) = (kept.balls(), free.balls());
    for (i, j) in [(0, 1), (1, 2)] {
        assert_eq!(k.id[i], f.id[j]);
        for (a, b) in [
            (k.position[i], f.position[j]),
            (k.velocity[i], f.velocity[j]),
            (k.angular_velocity[i], f.angular_velocity[j]),
        ] {
            assert_eq!(
                a.to_array().map(f64::to_bits),
                b.to_array().map(f64::to_bits)
            );
        }
    }
    // Without a domain ball 8 flies on, up and back down past the floor's plane (a wall acts only
    // on a ball near it), and every half skin it moves brings a rebuild; with it, none after it
    // was removed.
    assert_eq!(kept.state.rebuilds, r0, "rebuilds after the removal");
    assert!(
        free.state.rebuilds > f0 + 50,
        "{} → {}",
        f0,
        free.state.rebuilds
    );
}

/// A spinning dumbbell thrown up out of a removing domain goes whole, with the first of its
/// members that leaves: both members logged, the clump gone, its kinetic energy (the rigid
/// body's) and its strain booked, so the balance still closes; an L clump resting on the floor
/// stays, renumbered, and goes on at rest.
#[test]
fn a_clump_leaving_a_removing_domain_goes_whole() {
    let mut cfg = config(1e5, 5e4, 0.5, 1e-6);
    cfg.gravity = DVec3::new(0.0, 0.0, -9.81);
    cfg.local_damping = 0.0;
    cfg.domain = Some(removing());
    let mut b = Balls::new();
    // The dumbbell: balls 1 and 2, 1.5 R apart.
    b.push(1, DVec3::new(-0.004, 0.0, 0.003), RB, 2600.0);
    b.push(2, DVec3::new(-0.004 + 1.5 * RB, 0.0, 0.003), RB, 2600.0);
    // A free ball between them and the L, and the L of balls 4, 5, 6 on the floor.
    b.push(3, DVec3::new(0.0, 0.004, RB * (1.0 - 1e-6)), RB, 2600.0);
    let z = RB * (1.0 - 1e-6);
    b.push(4, DVec3::new(0.004, 0.0, z), RB, 2600.0);
    b.push(5, DVec3::new(0.004 + 1.6 * RB, 0.0, z), RB, 2600.0);
    b.push(6, DVec3::new(0.004, 1.6 * RB, z), RB, 2600.0);
    let specs = [
        ClumpSpec {
            id: 10,
            members: vec![0, 1],
            velocity: Some(DVec3::new(0.0, 0.0, 2.0)),
            angular_velocity: Some(DVec3::new(0.0, 40.0, 0.0)),
            fixity: 0,
        },
        ClumpSpec::new(20, vec![3, 4, 5]),
    ];
    let floor = plane(1, DVec3::ZERO, DVec3::Z, 1e5, 5e4, 0.5);
    let mut sim = Simulation::with_clumps(cfg, b, vec![floor], &specs).unwrap();
    let scale = sim.energy().initial;
    sim.run(8000).unwrap();
    let removed = sim.take_removed();
    let ids: Vec<u64> = removed.iter().map(|r| r.id).collect();
    assert_eq!(ids, vec![1, 2], "{removed:?}");
    assert_eq!(removed[0].step, removed[1].step);
    assert_eq!(sim.balls().id, vec![3, 4, 5, 6]);
    assert_eq!(sim.clumps().len(), 1);
    let c = &sim.clumps()[0];
    assert_eq!((c.id, c.members.clone()), (20, vec![1, 2, 3]));
    // The L rests on the floor: its members 1.6 R apart, the clump barely moving.
    let bl = sim.balls();
    assert!((bl.position[2].distance(bl.position[1]) - 1.6 * RB).abs() < 1e-15);
    assert!(c.velocity.length() < 1e-4, "{}", c.velocity);
    // The balance closes: the dumbbell took its kinetic energy (translation and spin).
    let e = sim.energy();
    eprintln!(
        "removed at step {}: {:.4e} J of {:.4e} J; residual {:.1e} of it",
        removed[0].step,
        e.removed,
        scale,
        e.residual() / scale
    );
    assert!(e.removed > 0.9 * scale, "{e:?}");
    assert!(e.residual().abs() < 1e-9 * scale, "{e:?}");
    sim.run(2000).unwrap();
    assert!(sim.energy().residual().abs() < 1e-9 * scale);
}

/// Deleting some members of a clump without the others is refused, naming the clump; deleting
/// a whole clump renumbers the others' members.
#[test]
fn a_clump_is_deleted_whole_or_not_at_all() {
    let cfg = config(1e5, 5e4, 0.5, 1e-6);
    let mut b = Balls::new();
    for (k, x) in [0.0, 1.5, 5.0, 6.5].iter().enumerate() {
        b.push(k as u64 + 1, DVec3::new(x * RB, 0.0, 0.0), RB, 2600.0);
    }
    let specs = [ClumpSpec::new(1, vec![0, 1]), ClumpSpec::new(2, vec![2, 3])];
    let mut sim = Simulation::with_clumps(cfg, b, vec![], &specs).unwrap();
    sim.set_clump_motion(0, DVec3::new(0.0, 0.1, 0.0), DVec3::ZERO)
        .unwrap();
    let e = sim
        .retain_balls(&[true, false, true, true])
        .unwrap_err()
        .to_string();
    assert!(e.contains("1 of the 2 members of clump 1"), "{e}");
    sim.retain_balls(&[false, false, true, true]).unwrap();
    assert_eq!(sim.clumps().len(), 1);
    assert_eq!(sim.clumps()[0].members, vec![0, 1]);
    let x0 = sim.clumps()[0].position;
    sim.run(100).unwrap();
    assert_eq!(sim.clumps()[0].position, x0);
    sim.set_clump_motion(0, DVec3::new(0.2, 0.0, 0.0), DVec3::ZERO)
        .unwrap();
    sim.run(1000).unwrap();
    let want = x0.x + 0.2 * 1000.0 * 1e-6;
    assert!((sim.clumps()[0].position.x - want).abs() < 1e-15);
    assert!((sim.balls().position[0].x - (want - 0.75 * RB)).abs() < 1e-15);
}
