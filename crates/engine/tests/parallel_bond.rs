//! Parallel-bond failure thresholds of a two-ball pair (physics.md §8.1) and the bonded cantilever
//! against beam theory (§8.2).

mod common;
use common::*;
use soildem_engine::*;
use std::f64::consts::PI;

const R: f64 = 0.001;
const RHO: f64 = 2600.0;
const KBN: f64 = 1.0e9; // k̄n [Pa/m]
const KBS: f64 = 5.0e8; // k̄s [Pa/m]

/// Two touching balls, both driven (fixed) at the given velocities and spins, bonded with a
/// bond-only model (k_n = k_s = 0) so that the bond alone is measured.
fn pair(sn: f64, ss: f64, va: DVec3, wa: DVec3, vb: DVec3, wb: DVec3, dt: f64) -> Simulation {
    let mut cfg = config(0.0, 0.0, 0.5, dt);
    cfg.bond = Some(bond_model(1.0, KBN, KBS, sn, ss, 1.0));
    let mut balls = Balls::new();
    balls.push(1, DVec3::ZERO, R, RHO);
    balls.push(2, DVec3::new(2.0 * R, 0.0, 0.0), R, RHO);
    balls.velocity[0] = va;
    balls.angular_velocity[0] = wa;
    balls.velocity[1] = vb;
    balls.angular_velocity[1] = wb;
    balls.fixity = vec![FIX_TRANSLATION | FIX_ROTATION; 2];
    let mut sim = Simulation::new(cfg, balls, vec![]).unwrap();
    assert_eq!(sim.install_bonds(1e-9).unwrap(), 1);
    sim
}

/// Runs until the first crack; returns it.
fn run_to_break(sim: &mut Simulation, max_steps: u64) -> Crack {
    for _ in 0..max_steps {
        sim.step().unwrap();
        if let Some(c) = sim.take_cracks().pop() {
            return c;
        }
    }
    panic!("no break within {max_steps} steps");
}

fn bond(sim: &Simulation) -> Bond {
    sim.bonds()[0].2
}

const AREA: f64 = PI * R * R;

#[test]
fn axial_pull_force_and_tensile_break() {
    let (sn, v, dt) = (1.0e6, 0.01, 1e-6);
    let mut sim = pair(
        sn,
        1e12,
        DVec3::ZERO,
        DVec3::ZERO,
        DVec3::X * v,
        DVec3::ZERO,
        dt,
    );
    sim.run(1000).unwrap();
    // After 1000 steps the contact sees the opening of the first 1000 (the last move is not yet felt).
    let delta = v * dt * 1000.0;
    let f = bond(&sim).fn_;
    let expected = -KBN * AREA * delta;
    assert!(
        (f - expected).abs() < 1e-9 * expected.abs(),
        "F̄n {f} vs {expected}"
    );
    // Bond strain energy ½k̄_nĀδ² (physics.md §7).
    let e = sim.energy().bond_strain;
    let e_expected = 0.5 * KBN * AREA * delta * delta;
    assert!(
        (e - e_expected).abs() < 1e-9 * e_expected,
        "bond strain energy {e} vs {e_expected}"
    );
    let crack = run_to_break(&mut sim, 200_000);
    assert_eq!(crack.mode, CrackMode::Tension);
    let delta_star = sn / KBN; // 1 mm
                               // The energy released by the crack is the bond's at the breaking opening, δ* to δ* + v·Δt
                               // (the step that reaches δ*): ½k̄nĀδ² between ½k̄nĀδ*² and (1 + vΔt/δ*)² times it.
    let e_star = 0.5 * KBN * AREA * delta_star * delta_star;
    let most = e_star * (1.0 + v * dt / delta_star).powi(2);
    assert!(
        crack.energy >= e_star * (1.0 - 1e-12) && crack.energy <= most * (1.0 + 1e-12),
        "crack energy {} vs ½k̄nĀδ*² {e_star} .. {most}",
        crack.energy
    );
    let t_break = crack.time;
    assert!(
        (t_break - delta_star / v).abs() <= 1.01 * dt,
        "break at {t_break}, expected {}",
        delta_star / v
    );
    assert!(
        (crack.sigma - sn).abs() < 1e-3 * sn,
        "σ̄ at break {}",
        crack.sigma
    );
    assert_eq!((crack.id1, crack.id2), (1, 2));
    assert_eq!(bond(&sim).state, BondState::BrokenTension);
    assert_eq!(sim.intact_bond_count(), 0);
}

#[test]
fn bending_moment_and_break() {
    // Opposite spins about y: pure relative bending θ = 2ωt, no shear at the contact point.
    let (sn, w, dt) = (1.0e6, 1.0, 1e-6);
    let mut sim = pair(
        sn,
        1e12,
        DVec3::ZERO,
        -DVec3::Y * w,
        DVec3::ZERO,
        DVec3::Y * w,
        dt,
    );
    sim.run(1000).unwrap();
    let theta = 2.0 * w * dt * 1000.0;
    let b = bond(&sim);
    let i = PI * R.powi(4) / 4.0;
    let expected = KBN * i * theta;
    assert!(
        (b.mb.length() - expected).abs() < 1e-9 * expected,
        "M̄b {} vs {expected}",
        b.mb.length()
    );
    assert!(
        b.fs.length() < 1e-12 * KBS * AREA * R,
        "shear appeared: {}",
        b.fs.length()
    );
    let crack = run_to_break(&mut sim, 2_000_000);
    assert_eq!(crack.mode, CrackMode::Tension);
    let theta_star = sn / (KBN * R);
    let t_star = theta_star / (2.0 * w);
    assert!(
        (crack.time - t_star).abs() <= 1.01 * dt,
        "break at {} vs {t_star}",
        crack.time
    );
}

/// Bending of a bond with λ̄ = 0.7 and β̄ = 0.5 between balls of radii 1 and 1.5 mm:
/// R̄ = λ̄·min(R_A, R_B), M̄_b = −k̄_nĪθ on B (against B's spin), and the bond breaks in tension at
/// θ* = σ̄_c/(β̄k̄_nR̄) (physics.md §3.1, §3.4, §8.1), where β̄ = 1 would break it at half that.
#[test]
fn bending_break_with_moment_factor_radius_multiplier_and_unequal_radii() {
    let (ra, rb, lambda, beta) = (R, 1.5 * R, 0.7, 0.5);
    let (sn, w, dt) = (1.0e6, 1.0, 1e-6);
    let mut cfg = config(0.0, 0.0, 0.5, dt);
    cfg.bond = Some(bond_model(lambda, KBN, KBS, sn, 1e12, beta));
    let mut balls = Balls::new();
    balls.push(1, DVec3::ZERO, ra, RHO);
    balls.push(2, DVec3::new(ra + rb, 0.0, 0.0), rb, RHO);
    balls.angular_velocity[0] = -DVec3::Y * w;
    balls.angular_velocity[1] = DVec3::Y * w;
    balls.fixity = vec![FIX_TRANSLATION | FIX_ROTATION; 2];
    let mut sim = Simulation::new(cfg, balls, vec![]).unwrap();
    assert_eq!(sim.install_bonds(1e-9).unwrap(), 1);
    let rbar = lambda * ra;
    assert!(
        (bond(&sim).radius - rbar).abs() < 1e-15,
        "R̄ {}",
        bond(&sim).radius
    );
    sim.run(1000).unwrap();
    let theta = 2.0 * w * dt * 1000.0;
    let i = PI * rbar.powi(4) / 4.0;
    let expected = -DVec3::Y * (KBN * i * theta);
    let mb = bond(&sim).mb;
    assert!(
        (mb - expected).length() < 1e-9 * expected.length(),
        "M̄b {mb} vs {expected}"
    );
    let crack = run_to_break(&mut sim, 2_000_000);
    assert_eq!(crack.mode, CrackMode::Tension);
    let t_star = sn / (beta * KBN * rbar) / (2.0 * w);
    assert!(
        (crack.time - t_star).abs() <= 1.01 * dt,
        "break at {} vs {t_star}",
        crack.time
    );
}

#[test]
fn twisting_moment_and_shear_break() {
    let (ss, w, dt) = (1.0e6, 1.0, 1e-6);
    let mut sim = pair(
        1e12,
        ss,
        DVec3::ZERO,
        -DVec3::X * w,
        DVec3::ZERO,
        DVec3::X * w,
        dt,
    );
    sim.run(1000).unwrap();
    let theta = 2.0 * w * dt * 1000.0;
    let j = PI * R.powi(4) / 2.0;
    let expected = -KBS * j * theta;
    let b = bond(&sim);
    assert!(
        (b.mt - expected).abs() < 1e-9 * expected.abs(),
        "M̄t {} vs {expected}",
        b.mt
    );
    let crack = run_to_break(&mut sim, 4_000_000);
    assert_eq!(crack.mode, CrackMode::Shear);
    let t_star = ss / (KBS * R) / (2.0 * w);
    assert!(
        (crack.time - t_star).abs() <= 1.01 * dt,
        "break at {} vs {t_star}",
        crack.time
    );
    assert!((crack.tau - ss).abs() < 1e-3 * ss);
}

#[test]
fn pure_shear_break() {
    // B slides along y with spins held at zero: τ̄ = k̄s·u, break at u* = τ̄c/k̄s = 2 µm.
    let (ss, v, dt) = (1.0e3, 1e-3, 1e-6);
    let mut sim = pair(
        1e12,
        ss,
        DVec3::ZERO,
        DVec3::ZERO,
        DVec3::Y * v,
        DVec3::ZERO,
        dt,
    );
    let crack = run_to_break(&mut sim, 100_000);
    assert_eq!(crack.mode, CrackMode::Shear);
    // The broken bond keeps its mode (in the contact's flags), carries nothing, and both survive a
    // checkpoint.
    let b = bond(&sim);
    assert_eq!(b.state, BondState::BrokenShear);
    assert_eq!(
        (b.fn_, b.fs, b.mt, b.mb),
        (0.0, DVec3::ZERO, 0.0, DVec3::ZERO)
    );
    assert_eq!(b.radius, R);
    let bytes = sim.checkpoint_bytes().unwrap();
    let back = Simulation::from_checkpoint_bytes(&bytes, None, std::path::Path::new("t")).unwrap();
    assert_eq!(bond(&back), b);
    assert_eq!(sim.intact_bond_count(), 0);
    let t_star = ss / KBS / v;
    assert!(
        (crack.time - t_star).abs() <= 1.01 * dt,
        "break at {} vs {t_star}",
        crack.time
    );
}

#[test]
fn pfc5_shear_strength_rises_with_compression() {
    let model = BondModel {
        radius_multiplier: 1.0,
        kn: KBN,
        ks: KBS,
        strength: BondStrength::Pfc5 {
            tensile_strength: 1e6,
            cohesion: 1e6,
            friction_angle_deg: 30.0,
        },
        moment_factor: 1.0,
    };
    let mut b = Bond::new(&model, R, R);
    let a = b.area();
    b.fn_ = 2e5 * a; // 0.2 MPa compression
    let tau_c = 1e6 + 2e5 * 30f64.to_radians().tan();
    b.fs = DVec3::Y * (0.999 * tau_c * a);
    assert!(b.check_failure(&model).is_none());
    b.fs = DVec3::Y * (1.001 * tau_c * a);
    assert_eq!(b.check_failure(&model).unwrap().0, CrackMode::Shear);
}

/// A straight chain of N bonded balls, the first clamped, loaded at the tip, settled with local
/// damping (bond-only: k_n = k_s = 0). Beam: E = k̄n·2r, I = πR̄⁴/4, A = πR̄², L = (N−1)·2r.
fn cantilever(n: usize, tip_force: DVec3) -> Simulation {
    let r = 0.001;
    let mut cfg = config(0.0, 0.0, 0.0, 1.0);
    cfg.timestep = Timestep::Auto { safety: 0.8 };
    cfg.local_damping = 0.7;
    cfg.bond = Some(bond_model(1.0, 1e9, 1e9, 1e15, 1e15, 1.0));
    let mut balls = Balls::new();
    for i in 0..n {
        balls.push(
            i as u64 + 1,
            DVec3::new(2.0 * r * i as f64, 0.0, 0.0),
            r,
            RHO,
        );
    }
    balls.fixity[0] = FIX_TRANSLATION | FIX_ROTATION;
    balls.applied_force[n - 1] = tip_force;
    let mut sim = Simulation::new(cfg, balls, vec![]).unwrap();
    assert_eq!(sim.install_bonds(1e-9).unwrap(), n - 1);
    sim.run(300_000).unwrap();
    sim
}

#[test]
fn bonded_cantilever_matches_beam_theory() {
    let (n, r, kb) = (21usize, 0.001f64, 1.0e9f64);
    let links = (n - 1) as f64;
    let e = kb * 2.0 * r;
    let i = PI * r.powi(4) / 4.0;
    let a = PI * r * r;
    let l = 2.0 * r * links;

    // Transverse tip force F: Δy = FL³/(3EI), θz = FL²/(2EI).
    let f = 1e-5;
    let sim = cantilever(n, DVec3::Y * f);
    let dy = sim.balls().position[n - 1].y;
    let th = sim.balls().position[n - 1].y - sim.balls().position[n - 2].y;
    let dy_beam = f * l.powi(3) / (3.0 * e * i);
    // The chain is a row of Timoshenko links with the joint at each contact point: bending gives
    // (ℓ²F/k̄nĪ)(n³/3 − n/12), shear n·F/(k̄sĀ).
    let kt = kb * i;
    let ell = 2.0 * r;
    let dy_chain = ell * ell * f / kt * (links.powi(3) / 3.0 - links / 12.0) + links * f / (kb * a);
    let rel_beam = (dy - dy_beam) / dy_beam;
    let rel_chain = (dy - dy_chain) / dy_chain;
    eprintln!("cantilever Δy {dy:.6e}: beam {dy_beam:.6e} ({rel_beam:+.2e}), chain {dy_chain:.6e} ({rel_chain:+.2e})");
    assert!(
        rel_beam.abs() < 2e-3,
        "tip deflection vs beam theory: {rel_beam:e}"
    );
    assert!(
        rel_chain.abs() < 1e-4,
        "tip deflection vs discrete chain: {rel_chain:e}"
    );
    // Slope of the last link against θ = FL²/(2EI) at x = L − ℓ/2.
    let x = l - ell / 2.0;
    let slope_beam = f * x * (l - x / 2.0) / (e * i);
    let slope = th / ell;
    assert!(
        ((slope - slope_beam) / slope_beam).abs() < 5e-3,
        "slope {slope:e} vs {slope_beam:e}"
    );

    // Axial tip force P: Δx = PL/(EA), exact for the chain.
    let p = 1e-3;
    let sim = cantilever(n, DVec3::X * p);
    let dx = sim.balls().position[n - 1].x - l;
    let dx_beam = p * l / (e * a);
    assert!(
        ((dx - dx_beam) / dx_beam).abs() < 1e-6,
        "axial {dx:e} vs {dx_beam:e}"
    );
}

/// Torsion of the same chain: θ_x = T·L/(GJ), with a twisting rate imposed at the tip.
#[test]
fn bonded_chain_torsion() {
    let n = 11usize;
    let r = 0.001;
    let kbs = 1.0e9;
    let mut cfg = config(0.0, 0.0, 0.0, 1e-6);
    cfg.bond = Some(bond_model(1.0, 1e9, kbs, 1e15, 1e15, 1.0));
    cfg.local_damping = 0.0;
    let mut balls = Balls::new();
    for i in 0..n {
        balls.push(
            i as u64 + 1,
            DVec3::new(2.0 * r * i as f64, 0.0, 0.0),
            r,
            RHO,
        );
    }
    // Clamp both ends; twist the tip slowly and measure the reaction torque in every bond.
    balls.fixity[0] = FIX_TRANSLATION | FIX_ROTATION;
    balls.fixity[n - 1] = FIX_TRANSLATION | FIX_ROTATION;
    for i in 1..n - 1 {
        balls.fixity[i] = FIX_TRANSLATION; // only spins are free
    }
    let w = 0.01;
    balls.angular_velocity[n - 1] = DVec3::X * w;
    let mut cfg2 = cfg.clone();
    cfg2.local_damping = 0.7;
    let mut sim = Simulation::new(cfg2, balls, vec![]).unwrap();
    sim.install_bonds(1e-9).unwrap();
    sim.run(200_000).unwrap();
    // Stop the twist and let the chain settle.
    sim.balls_mut().angular_velocity[n - 1] = DVec3::ZERO;
    sim.run(200_000).unwrap();
    let theta = w * 200_000.0 * 1e-6; // 200,000 steps of ωΔt at the tip
    let g = kbs * 2.0 * r;
    let j = PI * r.powi(4) / 2.0;
    let l = 2.0 * r * (n - 1) as f64;
    let t_beam = g * j * theta / l;
    let worst = sim
        .bonds()
        .iter()
        .map(|(_, _, b)| ((b.mt.abs() - t_beam) / t_beam).abs())
        .fold(0.0, f64::max);
    eprintln!("torsion: worst bond torque error {worst:e} (of GJθ/L = {t_beam:e} N·m)");
    for (_, _, b) in sim.bonds() {
        let rel = (b.mt.abs() - t_beam) / t_beam;
        // Springs in series, settled: exact up to rounding (measured 8e-15).
        assert!(
            rel.abs() < 1e-9,
            "bond torque {} vs GJθ/L {t_beam} (rel {rel:e})",
            b.mt
        );
    }
}

/// Objectivity of the bond's shear force (physics.md §3.6): a bond sheared by u = 10 µm, then
/// turned rigidly by a quarter turn — about an axis normal to the bond, then about the bond's own
/// axis — keeps |F̄_s| and turns it with the pair: the relative motion of a rigid rotation is zero,
/// so what is left is the frame rotation alone.
#[test]
fn sheared_bond_turns_with_a_rigid_rotation() {
    let dt = 1e-6;
    let mut cfg = config(0.0, 0.0, 0.5, dt);
    cfg.bond = Some(bond_model(1.0, KBN, KBS, 1e12, 1e12, 1.0));
    let mut balls = Balls::new();
    balls.push(1, DVec3::ZERO, R, RHO);
    balls.push(2, DVec3::new(2.0 * R, 0.0, 0.0), R, RHO);
    balls.fixity = vec![FIX_TRANSLATION | FIX_ROTATION; 2];
    let mut sim = Simulation::new(cfg, balls, vec![]).unwrap();
    assert_eq!(sim.install_bonds(1e-9).unwrap(), 1);
    // Shear: B moves 10 µm along y.
    sim.balls_mut().velocity[1] = DVec3::Y * 0.01;
    sim.run(1000).unwrap();
    sim.balls_mut().velocity[1] = DVec3::ZERO;
    sim.step().unwrap();
    let normal = |sim: &Simulation| {
        let p = &sim.balls().position;
        (p[1] - p[0]).normalize()
    };
    let fs0 = bond(&sim).fs;
    let s0 = fs0.length();
    assert!((s0 / (KBS * AREA * 1e-5) - 1.0).abs() < 1e-3, "|F̄s| {s0}");
    let n0 = normal(&sim);
    // F̄s lies in the plane ⊥ n; record it in the pair's frame (n, e = ẑ × n, ẑ).
    let e0 = DVec3::Z.cross(n0).normalize();
    assert!(fs0.dot(n0).abs() < 1e-12 * s0 && fs0.dot(DVec3::Z).abs() < 1e-12 * s0);
    let along = fs0.dot(e0);
    // Rigid rotation at Ω about `axis` through the pair's centre, a quarter turn.
    let turn = |sim: &mut Simulation, axis: DVec3| {
        let omega = 10.0;
        let steps = (0.5 * std::f64::consts::PI / (omega * dt)).round() as u64;
        for _ in 0..steps {
            let p = sim.balls().position.clone();
            let c = 0.5 * (p[0] + p[1]);
            for (i, x) in p.iter().enumerate() {
                sim.balls_mut().velocity[i] = (axis * omega).cross(*x - c);
                sim.balls_mut().angular_velocity[i] = axis * omega;
            }
            sim.step().unwrap();
        }
        steps as f64 * omega * dt
    };
    // About z (⊥ n): the pair's frame turns with it, F̄s keeps its component along e = ẑ × n.
    let phi = turn(&mut sim, DVec3::Z);
    let (n1, fs1) = (normal(&sim), bond(&sim).fs);
    assert!(
        (n1.dot(n0) - phi.cos()).abs() < 1e-6,
        "the pair turned by {phi}"
    );
    let e1 = DVec3::Z.cross(n1).normalize();
    eprintln!(
        "about z: |F̄s| {:.12e} → {:.12e}, along e {along:.12e} → {:.12e}",
        s0,
        fs1.length(),
        fs1.dot(e1)
    );
    assert!(
        (fs1.length() - s0).abs() < 1e-9 * s0,
        "|F̄s| {} vs {s0}",
        fs1.length()
    );
    assert!(
        (fs1.dot(e1) - along).abs() < 1e-9 * s0,
        "F̄s did not turn with the pair"
    );
    // About n itself: F̄s turns about n by the same angle, from e towards n × e = ẑ.
    let n = normal(&sim);
    let phi = turn(&mut sim, n);
    let fs2 = bond(&sim).fs;
    let expected = along * (e1 * phi.cos() + n.cross(e1) * phi.sin());
    eprintln!("about n: F̄s {fs2} vs {expected}");
    assert!(
        (fs2 - expected).length() < 1e-9 * s0,
        "F̄s {fs2} vs {expected}"
    );
    assert!(
        bond(&sim).mt.abs() < 1e-12 * s0 * R,
        "no relative twist: M̄t {}",
        bond(&sim).mt
    );
}

/// Bonds installed among members only: a row of five touching balls, the first three members,
/// gets the two bonds between them (1–2, 2–3) and none to the others; a second installation on
/// every ball adds the other two; a member list of the wrong length is refused.
#[test]
fn bonds_go_only_between_members() {
    let r = 0.001;
    let mut cfg = config(1e5, 5e4, 0.5, 1e-6);
    cfg.bond = Some(bond_model(1.0, 1e9, 1e9, 1e15, 1e15, 1.0));
    let mut balls = Balls::new();
    for i in 0..5 {
        balls.push(i + 1, DVec3::new(2.0 * r * i as f64, 0.0, 0.0), r, RHO);
    }
    let mut sim = Simulation::new(cfg, balls, vec![]).unwrap();
    let members = [true, true, true, false, false];
    assert_eq!(sim.install_bonds_among(1e-9, Some(&members)).unwrap(), 2);
    let pairs = |sim: &Simulation| -> Vec<(u64, u64)> {
        let id = &sim.balls().id;
        let mut v: Vec<_> = sim
            .bonds()
            .iter()
            .filter(|(_, _, b)| b.state == BondState::Bonded)
            .map(|&(a, b, _)| (id[a as usize], id[b as usize]))
            .collect();
        v.sort();
        v
    };
    assert_eq!(pairs(&sim), vec![(1, 2), (2, 3)]);
    assert_eq!(sim.install_bonds(1e-9).unwrap(), 2);
    assert_eq!(pairs(&sim), vec![(1, 2), (2, 3), (3, 4), (4, 5)]);
    let e = sim
        .install_bonds_among(1e-9, Some(&[true; 4]))
        .unwrap_err()
        .to_string();
    assert!(e.contains("bond members") && e.contains("5 balls"), "{e}");
}

/// A bond gap (the detection margin) or a skin wider than the largest ball's diameter is refused
/// by key: such a gap would bond balls with another between them, and either would make nearly
/// every pair a candidate contact (a search that grows as the number of balls squared; a gap of
/// 1e300 m once ran without end). A gap of one diameter is accepted and bonds the pair 2R apart.
#[test]
fn bond_gaps_and_skins_wider_than_a_ball_are_refused_by_key() {
    let r = 0.001;
    let two_apart = || {
        let mut balls = Balls::new();
        balls.push(1, DVec3::ZERO, r, 2600.0);
        balls.push(2, DVec3::new(4.0 * r, 0.0, 0.0), r, 2600.0);
        balls
    };
    let mut cfg = config(1e5, 5e4, 0.5, 1e-6);
    cfg.bond = Some(bond_model(1.0, 1e9, 5e8, 1e6, 1e6, 1.0));
    let mut sim = Simulation::new(cfg.clone(), two_apart(), vec![]).unwrap();
    let e = sim.install_bonds(1e300).unwrap_err().to_string();
    assert!(
        e.contains("`bond.gap`: 1e300")
            && e.contains("at most the largest ball's diameter 2 R_max = 2e-3 m"),
        "{e}"
    );
    assert_eq!(sim.install_bonds(2.0 * r).unwrap(), 1);
    for (margin, skin, key) in [
        (2.5 * r, None, "`bond.gap`: 0.0025"),
        (0.0, Some(1e300), "`simulation.skin`: 1e300"),
    ] {
        let mut c = cfg.clone();
        c.detection_margin = margin;
        c.skin = skin;
        let e = Simulation::new(c, two_apart(), vec![])
            .err()
            .expect("refused")
            .to_string();
        assert!(e.contains(key) && e.contains("2 R_max = 2e-3 m"), "{e}");
    }
}
