//! Rigid clumps of balls (physics.md §1.5): mass properties, free flight, the torque-free
//! symmetric top, impacts and local damping against the analytic results, the energy balance,
//! determinism across threads and restart, and the inputs refused.

mod common;
use common::*;
use soildem_engine::*;
use std::f64::consts::PI;

const RC: f64 = 0.001;
const RHO_C: f64 = 2600.0;

fn ball_mass(r: f64) -> f64 {
    RHO_C * 4.0 / 3.0 * PI * r.powi(3)
}

/// A dumbbell along x: two balls of radius RC at x = c.x ± a.
fn dumbbell(cfg: EngineConfig, c: DVec3, a: f64, walls: Vec<Wall>) -> Simulation {
    let mut balls = Balls::new();
    balls.push(1, c - DVec3::X * a, RC, RHO_C);
    balls.push(2, c + DVec3::X * a, RC, RHO_C);
    Simulation::with_clumps(cfg, balls, walls, &[ClumpSpec::new(7, vec![0, 1])]).unwrap()
}

/// An L of three balls (radius RC, RC, 0.8 RC) in the x–y plane, corner at `c`.
fn ell(cfg: EngineConfig, c: DVec3, walls: Vec<Wall>) -> Simulation {
    let mut balls = Balls::new();
    balls.push(1, c, RC, RHO_C);
    balls.push(2, c + DVec3::new(1.5 * RC, 0.0, 0.0), RC, RHO_C);
    balls.push(3, c + DVec3::new(0.0, 1.4 * RC, 0.3 * RC), 0.8 * RC, RHO_C);
    Simulation::with_clumps(cfg, balls, walls, &[ClumpSpec::new(1, vec![0, 1, 2])]).unwrap()
}

fn distances(sim: &Simulation) -> Vec<f64> {
    let x = &sim.balls().position;
    let mut d = Vec::new();
    for i in 0..x.len() {
        for j in i + 1..x.len() {
            d.push(x[i].distance(x[j]));
        }
    }
    d
}

#[test]
fn mass_properties_of_a_dumbbell() {
    let a = 0.8 * RC;
    let sim = dumbbell(
        config(1e5, 5e4, 0.5, 1e-6),
        DVec3::new(0.1, 0.2, 0.3),
        a,
        vec![],
    );
    let c = &sim.clumps()[0];
    let m = ball_mass(RC);
    let (ia, ip) = (
        2.0 * 0.4 * m * RC * RC,
        2.0 * (0.4 * m * RC * RC + m * a * a),
    );
    assert!((c.mass - 2.0 * m).abs() < 1e-15 * m);
    assert!(c.position.distance(DVec3::new(0.1, 0.2, 0.3)) < 1e-15);
    let d = [c.inertia.x_axis.x, c.inertia.y_axis.y, c.inertia.z_axis.z];
    eprintln!("I = {d:?} against {ia:e}, {ip:e}, {ip:e}");
    assert!((d[0] - ia).abs() < 1e-13 * ia);
    assert!((d[1] - ip).abs() < 1e-13 * ip && (d[2] - ip).abs() < 1e-13 * ip);
    let off = [c.inertia.x_axis.y, c.inertia.x_axis.z, c.inertia.y_axis.z];
    assert!(off.iter().all(|v| v.abs() < 1e-15 * ip), "{off:?}");
    // No contact between the members, although they overlap.
    assert_eq!(sim.contacts().count(), 0);
    assert_eq!(sim.balls().fixity, vec![CLUMP_MEMBER; 2]);
}

#[test]
fn free_flight_under_gravity_keeps_the_angular_momentum() {
    let mut cfg = config(1e5, 5e4, 0.5, 2e-6);
    cfg.gravity = DVec3::new(0.0, 0.0, -9.81);
    let mut sim = ell(cfg, DVec3::ZERO, vec![]);
    let (v0, w0) = (DVec3::new(0.3, -0.1, 0.5), DVec3::new(40.0, -25.0, 60.0));
    sim.set_clump_motion(0, v0, w0).unwrap();
    let (x0, l0) = (sim.clumps()[0].position, sim.clumps()[0].angular_momentum);
    let d0 = distances(&sim);
    let e0 = sim.clumps()[0].kinetic_energy() - 0.5 * sim.clumps()[0].mass * v0.length_squared();
    let (n, dt) = (20_000u64, 2e-6);
    sim.run(n).unwrap();
    let c = &sim.clumps()[0];
    // Central differences under a constant force: x_n = x_0 + nΔt V_{-1/2} + g Δt² n(n+1)/2.
    let nf = n as f64;
    let g = DVec3::new(0.0, 0.0, -9.81);
    let expect = x0 + v0 * (nf * dt) + g * (dt * dt * nf * (nf + 1.0) / 2.0);
    let dx = c.position.distance(expect);
    let dl = (c.angular_momentum - l0).length() / l0.length();
    let e1 = c.kinetic_energy() - 0.5 * c.mass * c.velocity.length_squared();
    eprintln!(
        "centre off by {dx:.2e} m, |ΔL|/|L| = {dl:.2e}, rotational energy drift {:.2e}",
        (e1 - e0) / e0
    );
    assert!(dx < 1e-12, "centre {dx}");
    assert!(dl < 1e-13, "angular momentum {dl}");
    // The leapfrog of L is not exactly energy-conserving for an asymmetric body; it stays bound.
    assert!(((e1 - e0) / e0).abs() < 1e-5);
    let worst = distances(&sim)
        .iter()
        .zip(&d0)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-15 * 1e3, "shape changed by {worst}");
}

#[test]
fn symmetric_top_precesses_at_l_over_i_perp() {
    // Torque-free dumbbell spun about a tilted axis: its symmetry axis turns about L at
    // Ω = |L|/I⊥ (the body cone on the space cone).
    let a = 1.2 * RC;
    let dt = 2e-7;
    let mut sim = dumbbell(config(1e5, 5e4, 0.5, dt), DVec3::ZERO, a, vec![]);
    sim.set_clump_motion(0, DVec3::ZERO, DVec3::new(300.0, 80.0, 0.0))
        .unwrap();
    let c0 = sim.clumps()[0].clone();
    let l = c0.angular_momentum;
    let ip = c0.inertia.y_axis.y;
    let omega = l.length() / ip;
    let steps = (2.0 * PI / omega / dt).round() as u64 / 3;
    sim.run(steps).unwrap();
    let c = &sim.clumps()[0];
    let axis = c.orientation * DVec3::X;
    let t = steps as f64 * dt;
    let expect = glam::DQuat::from_axis_angle(l.normalize(), omega * t) * DVec3::X;
    let err = axis.cross(expect).length();
    let members = sim.balls().position[1] - sim.balls().position[0];
    eprintln!(
        "Ω = {omega:.3} rad/s, after {steps} steps: axis off by {err:.2e} rad; member axis off by {:.2e}",
        members.normalize().cross(axis).length()
    );
    assert!(err < 1e-6, "precession off by {err} rad");
    assert!(members.normalize().cross(axis).length() < 1e-12);
    assert!((c.angular_momentum - l).length() < 1e-13 * l.length());
}

/// A dumbbell lying along x falls at 0.2 m/s onto the plane z = 0 without gravity: both members
/// touch at once, so it behaves as the mass 2m on two springs.
fn flat_landing(alpha: f64) -> (f64, f64) {
    let k = 1e4;
    let m = ball_mass(RC);
    let tc = PI * (m / k).sqrt();
    let dt = tc / 4000.0;
    let mut cfg = config(k, 5e3, 0.0, dt);
    cfg.local_damping = alpha;
    let walls = vec![plane(1, DVec3::ZERO, DVec3::Z, k, 5e3, 0.0)];
    let mut sim = dumbbell(cfg, DVec3::new(0.0, 0.0, RC + 1e-5), RC, walls);
    let v = 0.2;
    sim.set_clump_motion(0, DVec3::new(0.0, 0.0, -v), DVec3::ZERO)
        .unwrap();
    let (mut t_in, mut t_out) = (None, None);
    for s in 0..20_000 {
        sim.step().unwrap();
        let touching = sim.walls()[0].contact_count > 0;
        if touching && t_in.is_none() {
            t_in = Some(s);
        }
        if !touching && t_in.is_some() {
            t_out = Some(s);
            break;
        }
    }
    let c = &sim.clumps()[0];
    assert!(c.angular_velocity.length() < 1e-9, "{}", c.angular_velocity);
    let duration = (t_out.unwrap() - t_in.unwrap()) as f64 * dt;
    (duration / tc, c.velocity.z / v)
}

#[test]
fn a_flat_landing_is_two_springs_and_local_damping_takes_its_share() {
    let (t, e) = flat_landing(0.0);
    eprintln!("α = 0: contact time / π√(m/k) = {t:.5}, rebound {e:.6}");
    // The contact time is counted in whole steps (Δt = t_c/4000).
    assert!((t - 1.0).abs() < 1e-3, "{t}");
    assert!((e - 1.0).abs() < 1e-4, "{e}");
    for alpha in [0.3, 0.7] {
        let (_, e) = flat_landing(alpha);
        let expect = ((1.0 - alpha) / (1.0 + alpha)).sqrt();
        eprintln!("α = {alpha}: rebound {e:.6} against √((1−α)/(1+α)) = {expect:.6}");
        assert!((e - expect).abs() < 1e-3, "{e} vs {expect}");
    }
}

/// The restitution e(ζ) = exp(−πζ/√(1 − ζ²)) of a linear spring–dashpot of damping ratio ζ
/// (the full dashpot: Kawaguchi et al.).
fn restitution(zeta: f64) -> f64 {
    (-PI * zeta / (1.0 - zeta * zeta).sqrt()).exp()
}

/// Frictionless contacts of k_n = `k`, k_s = k/2 with full normal dashpots for restitution `e`,
/// Δt a 5,000th of the contact time π√(m/k) of the contact mass `m`.
fn dashpot_config(k: f64, m: f64, e: f64) -> EngineConfig {
    let mut cfg = config(k, 0.5 * k, 0.0, PI * (m / k).sqrt() / 5000.0);
    cfg.dashpot = Some(Dashpot {
        normal_ratio: Dashpot::ratio_for_restitution(e),
        shear_ratio: 0.0,
        mode: DashpotMode::Full,
    });
    cfg
}

/// The rebound velocity ratio of a clump landing on a floor at 0.1 m/s (no gravity, no local
/// damping, dashpots for restitution `e`): members along z (one contact, through the centre of
/// mass) or along x (two at once).
fn dashpot_landing(e: f64, upright: bool) -> f64 {
    let (k, m) = (1e4, 2.0 * ball_mass(RC));
    let cfg = dashpot_config(k, m, e);
    let walls = vec![plane(1, DVec3::ZERO, DVec3::Z, k, 5e3, 0.0)];
    let mut balls = Balls::new();
    let (arm, c) = if upright {
        (DVec3::Z * RC, DVec3::new(0.0, 0.0, 2.0 * RC + 1e-6))
    } else {
        (DVec3::X * RC, DVec3::new(0.0, 0.0, RC + 1e-6))
    };
    balls.push(1, c - arm, RC, RHO_C);
    balls.push(2, c + arm, RC, RHO_C);
    let clumps = [ClumpSpec::new(7, vec![0, 1])];
    let mut sim = Simulation::with_clumps(cfg, balls, walls, &clumps).unwrap();
    let v = 0.1;
    sim.set_clump_motion(0, DVec3::new(0.0, 0.0, -v), DVec3::ZERO)
        .unwrap();
    sim.run(40_000).unwrap();
    assert!(sim.wall_contacts().iter().all(|c| !c.is_active()));
    sim.clumps()[0].velocity.z / v
}

#[test]
fn a_clump_members_dashpots_act_on_the_clumps_mass() {
    for e in [0.5, 0.8] {
        let beta = Dashpot::ratio_for_restitution(e);
        // One contact whose normal passes through the centre of mass: the body's restitution is
        // the dashpot's own (on a member's mass, M/2, it would be e(β/√2)).
        let up = dashpot_landing(e, true);
        eprintln!(
            "upright, e = {e}: rebound {up:.6} (on the member's mass: {:.6})",
            restitution(beta / 2f64.sqrt())
        );
        assert!((up - e).abs() < 5e-4, "{up} vs {e}");
        // Two contacts at once: M on 2k and 2c, damping ratio √2 β.
        let flat = dashpot_landing(e, false);
        let expect = restitution(2f64.sqrt() * beta);
        eprintln!("flat, e = {e}: rebound {flat:.6} against e(√2β) = {expect:.6}");
        assert!((flat - expect).abs() < 5e-4, "{flat} vs {expect}");
    }
    // A free ball (m) hitting the end of a dumbbell (M = 2m) along its axis: two bodies, m* =
    // mM/(m + M), and the relative velocity comes back times e.
    let e = 0.5;
    let (k, m) = (1e4, ball_mass(RC));
    let cfg = dashpot_config(k, m * 2.0 * m / (3.0 * m), e);
    let mut b = Balls::new();
    b.push(1, DVec3::new(-RC, 0.0, 0.0), RC, RHO_C);
    b.push(2, DVec3::new(RC, 0.0, 0.0), RC, RHO_C);
    let id = b.push(3, DVec3::new(-3.0 * RC - 1e-6, 0.0, 0.0), RC, RHO_C);
    b.velocity[id] = DVec3::new(0.1, 0.0, 0.0);
    let clumps = [ClumpSpec::new(7, vec![0, 1])];
    let mut sim = Simulation::with_clumps(cfg, b, vec![], &clumps).unwrap();
    sim.run(40_000).unwrap();
    let rel = sim.clumps()[0].velocity.x - sim.balls().velocity[2].x;
    eprintln!(
        "ball on a clump, e = {e}: relative rebound {:.6}",
        rel / 0.1
    );
    assert!((rel / 0.1 - e).abs() < 5e-4, "{}", rel / 0.1);
    assert!(sim.contacts().all(|(c, _, _)| !c.is_active()));
}

#[test]
fn a_tumbling_clump_keeps_the_energy_balance() {
    for dt in [2e-6, 1e-6, 5e-7] {
        tumbling(dt);
    }
}

fn tumbling(dt: f64) {
    // An L spun and thrown at a frictionless floor under gravity, no damping: every bounce
    // trades kinetic, rotational and strain energy, and the balance must close.
    let mut cfg = config(2e4, 1e4, 0.0, dt);
    cfg.gravity = DVec3::new(0.0, 0.0, -9.81);
    let walls = vec![
        plane(1, DVec3::ZERO, DVec3::Z, 2e4, 1e4, 0.0),
        plane(2, DVec3::new(0.0, 0.0, 0.02), -DVec3::Z, 2e4, 1e4, 0.0),
    ];
    let mut sim = ell(cfg, DVec3::new(0.0, 0.0, 0.004), walls);
    sim.set_clump_motion(0, DVec3::new(0.1, 0.0, -0.3), DVec3::new(30.0, 50.0, -20.0))
        .unwrap();
    let d0 = distances(&sim);
    let e0 = sim.energy();
    let mut bounces = 0;
    let mut was = false;
    for _ in 0..(0.2 / dt) as usize {
        sim.step().unwrap();
        let now = sim.walls().iter().any(|w| w.contact_count > 0);
        bounces += usize::from(now && !was);
        was = now;
    }
    let e = sim.energy();
    let scale = e0.kinetic + e.body_work.abs();
    eprintln!(
        "{bounces} bounces, residual {:.2e} of the kinetic energy and gravity's work (dt {:.2e} s)",
        e.residual() / scale,
        sim.dt()
    );
    assert!(bounces >= 3);
    // The error is the impacts' discretisation, which falls as the contacts are resolved (a
    // single ball in the same throw, at the automatic step of safety 0.8, 0.5 and 0.25: 19 %,
    // 7 % and 0.5 %); measured 4.3e-4, −7.5e-5 and −1.2e-4 at Δt = 2, 1 and 0.5 µs (about 50
    // to 200 steps a contact).
    assert!(
        e.residual().abs() < 1e-3 * scale,
        "residual {}",
        e.residual()
    );
    let worst = distances(&sim)
        .iter()
        .zip(&d0)
        .map(|(a, b)| (a - b).abs() / b)
        .fold(0.0, f64::max);
    assert!(worst < 1e-13, "shape changed by {worst}");
}

#[test]
fn a_clump_at_rest_on_a_wall_carries_its_weight() {
    let mut cfg = config(1e4, 5e3, 0.5, 1e-6);
    cfg.timestep = Timestep::Auto { safety: 0.8 };
    cfg.gravity = DVec3::new(0.0, 0.0, -9.81);
    cfg.local_damping = 0.7;
    let walls = vec![plane(1, DVec3::ZERO, DVec3::Z, 1e4, 5e3, 0.5)];
    let mut sim = ell(cfg, DVec3::new(0.0, 0.0, 2.0 * RC), walls);
    sim.run(60_000).unwrap();
    let c = &sim.clumps()[0];
    let weight = c.mass * 9.81;
    let fz = sim.walls()[0].force.z;
    eprintln!(
        "wall carries {:.6e} N of {weight:.6e} N; clump speed {:.1e} m/s, {} contacts",
        -fz,
        c.velocity.length(),
        sim.walls()[0].contact_count
    );
    assert!(((-fz) - weight).abs() < 1e-6 * weight, "{fz} vs {weight}");
    assert!(
        sim.walls()[0].contact_count == 3,
        "the L lies on its three balls"
    );
}

/// 320 dumbbells (pairs of the jittered lattice's balls along x) dropped into a box with
/// dashpots (on the clumps' masses), bonded to one another after settling and pressed by
/// gravity.
fn clump_pack(threads: usize) -> Simulation {
    let mut sim = pack_sim_unbonded(threads);
    for k in 0..sim.balls().len() / 2 {
        sim.add_clump(k as u64 + 1, &[2 * k, 2 * k + 1]).unwrap();
    }
    sim.run(1500).unwrap();
    sim.install_bonds(2e-4).unwrap();
    sim
}

fn pack_sim_unbonded(threads: usize) -> Simulation {
    // A lattice like the shared test pack's (five layers, unjittered heights), not settled.
    let mut cfg = pack_config(threads);
    cfg.dashpot = Some(Dashpot {
        normal_ratio: 0.2,
        shear_ratio: 0.1,
        mode: DashpotMode::Full,
    });
    let mut balls = Balls::new();
    for k in 0..5 {
        for j in 0..8 {
            for i in 0..8 {
                let p = DVec3::new(
                    0.004 + 0.0062 * i as f64 + 1e-4 * (((i * 7 + j * 3 + k) % 5) as f64 - 2.0),
                    0.004 + 0.0062 * j as f64,
                    0.004 + 0.0062 * k as f64,
                );
                balls.push((100 * k + 10 * j + i) as u64, p, R, RHO);
            }
        }
    }
    Simulation::new(cfg, balls, pack_box()).unwrap()
}

fn clump_bits(sim: &Simulation) -> Vec<u64> {
    let mut v = fingerprint(sim);
    for c in sim.clumps() {
        let q = c.orientation;
        for x in [q.x, q.y, q.z, q.w] {
            v.push(x.to_bits());
        }
        for p in [c.position, c.velocity, c.angular_momentum] {
            v.extend([p.x.to_bits(), p.y.to_bits(), p.z.to_bits()]);
        }
    }
    v
}

#[test]
fn a_clump_pack_is_deterministic_and_restarts_bit_for_bit() {
    let mut one = clump_pack(1);
    let mut two = clump_pack(2);
    assert!(one.intact_bond_count() > 50, "{}", one.intact_bond_count());
    let bytes = one.checkpoint_bytes().unwrap();
    one.run(800).unwrap();
    two.run(800).unwrap();
    assert_eq!(clump_bits(&one), clump_bits(&two), "1 and 2 threads differ");
    let mut again =
        Simulation::from_checkpoint_bytes(&bytes, Some(2), std::path::Path::new("mem")).unwrap();
    again.run(800).unwrap();
    assert_eq!(clump_bits(&one), clump_bits(&again), "the restart differs");
    // No bond and no contact joins two balls of one clump.
    for (c, _, _) in one.contacts() {
        assert!(c.a / 2 != c.b / 2, "contact inside clump: {} {}", c.a, c.b);
    }
}

#[test]
fn bad_clumps_are_refused_by_name() {
    let cfg = config(1e5, 5e4, 0.5, 1e-6);
    let mut balls = Balls::new();
    for i in 0..4 {
        balls.push(i + 1, DVec3::new(0.003 * i as f64, 0.0, 0.0), RC, RHO_C);
    }
    balls.fixity[3] = FIX_TRANSLATION;
    let mut sim = Simulation::new(cfg.clone(), balls.clone(), vec![]).unwrap();
    sim.add_clump(1, &[0, 1]).unwrap();
    let msg = |r: Result<usize, EngineError>| r.unwrap_err().to_string();
    let e = msg(sim.add_clump(1, &[2]));
    assert!(e.contains("clump.id") && e.contains('1'), "{e}");
    let e = msg(sim.add_clump(2, &[1, 2]));
    assert!(e.contains("ball 2") && e.contains("no other clump"), "{e}");
    let e = msg(sim.add_clump(2, &[3]));
    assert!(e.contains("ball 4, fixed"), "{e}");
    let e = msg(sim.add_clump(2, &[2, 2]));
    assert!(e.contains("listed twice"), "{e}");
    let e = msg(sim.add_clump(2, &[9]));
    assert!(e.contains("ball index 9"), "{e}");
    let e = msg(sim.add_clump(2, &[]));
    assert!(e.contains("no members"), "{e}");
    // Bonded members.
    let mut bonded_cfg = cfg.clone();
    bonded_cfg.bond = Some(bond_model(1.0, 1e9, 5e8, 1e6, 1e6, 1.0));
    let mut b2 = balls.clone();
    b2.fixity[3] = 0;
    b2.position[1].x = 2.0 * RC;
    let mut sim = Simulation::new(bonded_cfg, b2, vec![]).unwrap();
    sim.install_bonds(1e-6).unwrap();
    let e = msg(sim.add_clump(1, &[0, 1]));
    assert!(e.contains("balls 1 and 2, bonded"), "{e}");
    // A domain that removes balls is no reason (it takes a clump whole: tests/domain.rs).
    let mut dom = cfg;
    dom.domain = Some(Domain {
        min: DVec3::splat(-1.0),
        max: DVec3::splat(1.0),
        exit: DomainExit::Remove,
    });
    let mut sim = Simulation::new(dom, balls, vec![]).unwrap();
    assert_eq!(sim.add_clump(1, &[0, 1]).unwrap(), 0);
}

#[test]
fn joining_balls_leaves_the_energy_balance_closed() {
    // Two balls pressed 5 % of a radius into each other and moving apart and about, joined
    // into a clump: the joining's kinetic energy and the deleted overlap's strain leave the
    // initial energy, and the free flight that follows keeps the balance.
    let mut balls = Balls::new();
    balls.push(1, DVec3::ZERO, RC, RHO_C);
    balls.push(2, DVec3::new(1.95 * RC, 0.0, 0.0), RC, RHO_C);
    balls.velocity[0] = DVec3::new(0.0, 0.1, 0.0);
    balls.velocity[1] = DVec3::new(0.05, -0.1, 0.02);
    balls.angular_velocity[1] = DVec3::new(0.0, 0.0, 30.0);
    let mut sim = Simulation::new(config(1e5, 5e4, 0.5, 1e-6), balls, vec![]).unwrap();
    let before = sim.energy();
    assert!(before.contact_strain > 0.0);
    sim.add_clump(1, &[0, 1]).unwrap();
    let after = sim.energy();
    sim.run(5000).unwrap();
    let end = sim.energy();
    let scale = before.kinetic + before.contact_strain;
    eprintln!(
        "kinetic {:.4e} → {:.4e} J, strain {:.3e} → {:.1e} J; residual {:.1e}, {:.1e} of {scale:.3e} J",
        before.kinetic,
        after.kinetic,
        before.contact_strain,
        after.contact_strain,
        after.residual() / scale,
        end.residual() / scale
    );
    assert!(after.kinetic < before.kinetic && after.contact_strain == 0.0);
    assert!(
        after.residual().abs() < 1e-12 * scale,
        "{}",
        after.residual()
    );
    assert!(end.residual().abs() < 1e-9 * scale, "{}", end.residual());
}

/// The L resting on a plane under gravity, no damping, run for `steps` at `factor` times the
/// automatic (critical) step: the largest kinetic energy over the run against M g R.
fn resting_ell(factor: f64, steps: usize) -> f64 {
    let mut cfg = config(1e4, 5e3, 0.5, 1e-6);
    cfg.timestep = Timestep::Auto { safety: 1.0 };
    cfg.gravity = DVec3::new(0.0, 0.0, -9.81);
    let walls = vec![plane(1, DVec3::ZERO, DVec3::Z, 1e4, 5e3, 0.5)];
    let mut sim = ell(cfg, DVec3::new(0.0, 0.0, RC), walls);
    sim.step().unwrap();
    let scale = sim.clumps()[0].mass * 9.81 * RC;
    sim.state.config.timestep = Timestep::Fixed(factor * sim.dt());
    sim.state.dt *= factor;
    let mut worst: f64 = 0.0;
    for _ in 0..steps {
        if sim.step().is_err() {
            return f64::INFINITY;
        }
        worst = worst.max(sim.clumps()[0].kinetic_energy());
    }
    worst / scale
}

#[test]
fn the_clump_timestep_is_stable_and_within_reach_of_the_limit() {
    // Measured (largest kinetic energy / MgR over 100,000 steps): 0.102 at 1, 1.5, 2, 2.5 and
    // 3.5 times the automatic step (the L rocks on its balls within the energy it settles
    // with), 1.1 at 4, 7.5e2 at 5, 3.5e4 at 6. The leapfrog's own limit on a spring is twice
    // the √(M/K) rule (physics.md §1.4), which counts k_n + k_s: about 2.4 times the step here.
    let at_one = resting_ell(1.0, 100_000);
    let at_five = resting_ell(5.0, 100_000);
    eprintln!(
        "largest kinetic energy / MgR: {at_one:.3e} at the step, {at_five:.2e} at 5 times it"
    );
    assert!(at_one < 0.2, "{at_one}");
    assert!(at_five > 1e2, "{at_five}");
}
