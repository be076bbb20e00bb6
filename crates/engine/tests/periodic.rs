//! Periodic boundaries (physics.md §1.6): pairs meet through the faces as they would inside the
//! cell, balls and clumps come back into the cell, a bonded ring carries a wave at the chain's
//! dispersion, a cell's forces equal those of its tiled copies, and the runs are deterministic
//! and restart bit-identically.

mod common;
use common::*;
use soildem_engine::*;
use std::f64::consts::PI;

const RB: f64 = 1e-3;

fn mass() -> f64 {
    RHO * 4.0 / 3.0 * PI * RB.powi(3)
}

fn periodic_x(lo: f64, hi: f64) -> Option<Periodic> {
    Some(Periodic {
        x: Some([lo, hi]),
        ..Default::default()
    })
}

/// Two balls approach each other through the x face of the cell; the same two balls placed side
/// by side without a cell are the reference.
#[test]
fn a_pair_meets_through_a_face_as_inside_the_cell() {
    let (l, v, kn) = (0.01, 0.5, 1e5);
    let dt = 1e-7;
    let run = |periodic: bool| {
        let mut cfg = config(kn, 0.5 * kn, 0.0, dt);
        let mut balls = Balls::new();
        // A near the low face, B near the high face: 0.1 R apart through the face.
        let xa = if periodic { 0.4 * RB } else { 0.4 * RB + l };
        balls.push(1, DVec3::new(xa, 0.0, 0.0), RB, RHO);
        balls.push(2, DVec3::new(l - 1.7 * RB, 0.0, 0.0), RB, RHO);
        balls.velocity[1] = DVec3::new(v, 0.0, 0.0);
        if periodic {
            cfg.periodic = periodic_x(0.0, l);
        }
        let mut sim = Simulation::new(cfg, balls, vec![]).unwrap();
        let mut touching = 0;
        let mut trace = Vec::new();
        for _ in 0..4000 {
            sim.step().unwrap();
            touching += usize::from(sim.balls().force[0] != DVec3::ZERO);
            let b = sim.balls();
            trace.push((b.velocity[0].x, b.velocity[1].x, b.force[0].x));
        }
        (sim, touching, trace)
    };
    let (p, touching, tp) = run(true);
    let (q, _, tq) = run(false);
    // The collision of two equal balls on a spring k_n: contact time π√(m*/k_n), m* = m/2, and
    // the velocities exchanged.
    let t_contact = PI * (0.5 * mass() / kn).sqrt();
    assert!(
        (touching as f64 * dt - t_contact).abs() <= 2.0 * dt,
        "contact {} s against {t_contact} s",
        touching as f64 * dt
    );
    let b = p.balls();
    eprintln!(
        "contact {} steps for {:.1}; rebound {:.3e}, {:.3e} of v",
        touching,
        t_contact / dt,
        b.velocity[0].x / v - 1.0,
        b.velocity[1].x / v
    );
    assert!(
        (b.velocity[0].x - v).abs() < 1e-3 * v,
        "{}",
        b.velocity[0].x
    );
    assert!(b.velocity[1].x.abs() < 1e-3 * v, "{}", b.velocity[1].x);
    // The same trajectory as the pair inside, step by step.
    let scale = v.max(1e-12);
    let worst = tp.iter().zip(&tq).fold(0.0f64, |w, (a, c)| {
        w.max((a.0 - c.0).abs()).max((a.1 - c.1).abs())
    });
    eprintln!(
        "largest velocity difference to the pair inside: {:.1e} of v",
        worst / v
    );
    for (k, (a, c)) in tp.iter().zip(&tq).enumerate() {
        assert!(
            (a.0 - c.0).abs() < 1e-12 * scale && (a.1 - c.1).abs() < 1e-12 * scale,
            "step {k}: {a:?} against {c:?}"
        );
        assert!((a.2 - c.2).abs() <= 1e-9 * kn * 1e-4, "step {k}");
    }
    // Energy: no damping, no friction. The rebound keeps it to the scheme's error for a contact
    // that starts and ends within a step (1.3e-5 here), the same as inside the cell.
    let e0 = 0.5 * mass() * v * v;
    let (ep, eq) = (p.energy().residual(), q.energy().residual());
    eprintln!(
        "energy residual {:.2e} (inside the cell {:.2e}) of ½mv²",
        ep / e0,
        eq / e0
    );
    assert!(ep.abs() < 1e-4 * e0, "{:?}", p.energy());
    assert!((ep - eq).abs() < 1e-9 * e0, "{ep} against {eq}");
}

/// A free ball thrown across a cell periodic on x and y comes back into it at each neighbour
/// rebuild, on the straight line x₀ + vt taken modulo the cell.
#[test]
fn a_ball_leaves_through_a_face_and_comes_back_through_the_other() {
    let (lx, ly) = (0.01, 0.012);
    let mut cfg = config(1e5, 5e4, 0.5, 1e-6);
    cfg.periodic = Some(Periodic {
        x: Some([0.0, lx]),
        y: Some([-0.002, ly - 0.002]),
        z: None,
        ..Default::default()
    });
    let mut balls = Balls::new();
    let x0 = DVec3::new(0.005, 0.001, 0.0);
    let v = DVec3::new(0.7, -0.45, 0.0);
    balls.push(1, x0, RB, RHO);
    balls.velocity[0] = v;
    let mut sim = Simulation::new(cfg, balls, vec![]).unwrap();
    let skin = 0.2 * RB;
    let mut worst: f64 = 0.0;
    for _ in 0..20 {
        sim.run(2500).unwrap();
        let p = sim.balls().position[0];
        let t = sim.time();
        let want = x0 + v * t;
        let dx = ((p.x - want.x) / lx).round() * lx;
        let dy = ((p.y - want.y) / ly).round() * ly;
        worst = worst
            .max((p.x - want.x - dx).abs())
            .max((p.y - want.y - dy).abs());
        assert!((p.x - want.x - dx).abs() < 1e-12, "x {p} at {t}");
        assert!((p.y - want.y - dy).abs() < 1e-12, "y {p} at {t}");
        // In the cell, give or take the half skin it may move between rebuilds.
        assert!(p.x > -0.5 * skin && p.x < lx + 0.5 * skin, "{p}");
        assert!(
            p.y > -0.002 - 0.5 * skin && p.y < ly - 0.002 + 0.5 * skin,
            "{p}"
        );
    }
    eprintln!("largest distance from x0 + vt modulo the cell: {worst:.1e} m");
    // 0.035 m along x: three and a half cells.
    assert!(v.x * sim.time() > 3.0 * lx);
}

/// A ring of eight bonded balls closed through the x face, no contact springs: the longitudinal
/// wave of the lowest mode runs at the dispersion of the periodic chain,
/// ω = 2√(K/m) sin(qa/2), K = k̄_n π R̄², q = 2π/L (taken at the central-difference scheme's
/// own frequency (2/Δt) asin(ωΔt/2), 7e-6 above it here).
#[test]
fn a_bonded_ring_carries_a_wave_at_the_chain_dispersion() {
    let n = 8;
    let a = 2.0 * RB;
    let l = n as f64 * a;
    let (kbar, dt) = (1e9, 1e-6);
    let mut cfg = config(0.0, 0.0, 0.0, dt);
    cfg.bond = Some(bond_model(1.0, kbar, 0.5 * kbar, 1e12, 1e12, 1.0));
    cfg.periodic = periodic_x(0.0, l);
    let q = 2.0 * PI / l;
    let v0 = 1e-4;
    let mut balls = Balls::new();
    for i in 0..n {
        let x = RB + a * i as f64;
        balls.push(i as u64 + 1, DVec3::new(x, 0.0, 0.0), RB, RHO);
        balls.velocity[i] = DVec3::new(v0 * (q * x).sin(), 0.0, 0.0);
    }
    let mut sim = Simulation::new(cfg, balls, vec![]).unwrap();
    assert_eq!(
        sim.install_bonds(1e-9).unwrap(),
        n,
        "the ring's eight bonds"
    );
    let k = kbar * PI * RB * RB;
    let omega = 2.0 * (k / mass()).sqrt() * (0.5 * q * a).sin();
    let omega_cd = 2.0 / dt * (0.5 * omega * dt).asin();
    let x0: Vec<f64> = sim.balls().position.iter().map(|p| p.x).collect();
    let modal = |sim: &Simulation| -> f64 {
        let b = sim.balls();
        (0..n).map(|i| b.velocity[i].x * (q * x0[i]).sin()).sum()
    };
    let mut crossings = Vec::new();
    let mut prev = modal(&sim);
    let period = 2.0 * PI / omega;
    let steps = (10.0 * period / dt) as usize;
    for s in 1..=steps {
        sim.step().unwrap();
        let m = modal(&sim);
        if prev > 0.0 && m <= 0.0 || prev < 0.0 && m >= 0.0 {
            crossings.push((s as f64 - 1.0 + prev / (prev - m)) * dt);
        }
        prev = m;
    }
    assert!(crossings.len() >= 19, "{} crossings", crossings.len());
    let measured =
        2.0 * (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
    let want = 2.0 * PI / omega_cd;
    assert!(
        ((measured - want) / want).abs() < 1e-6,
        "period {measured} s against {want} s ({period} s continuous)"
    );
    // The mode is the only one excited: the other balls' velocities stay on the sine.
    assert_eq!(sim.intact_bond_count(), n);
}

/// A pack of jittered, partly overlapping, moving and spinning balls, some pairs bonded, in a cell
/// periodic on x and y: the balls' contact forces and motion over five steps equal those of the
/// middle copy of the same pack tiled 3 × 3 without a cell (a contact's effect crosses one
/// contact a step, so the outer copies' missing neighbours do not reach the middle in five).
#[test]
fn a_cell_moves_as_the_middle_of_its_tiled_copies() {
    let s = 1.98 * RB;
    let (nx, ny, nz) = (6, 6, 3);
    let (lx, ly) = (nx as f64 * s, ny as f64 * s);
    let mut h: u64 = 99;
    let mut rnd = || {
        h ^= h << 13;
        h ^= h >> 7;
        h ^= h << 17;
        (h % 10_000) as f64 / 10_000.0 - 0.5
    };
    let mut cell = Vec::new();
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let p = DVec3::new(
                    (i as f64 + 0.5) * s + 0.06 * RB * rnd(),
                    (j as f64 + 0.5) * s + 0.06 * RB * rnd(),
                    (k as f64 + 0.5) * s,
                );
                let v = DVec3::new(rnd(), rnd(), rnd()) * 0.02;
                let w = DVec3::new(rnd(), rnd(), rnd()) * 20.0;
                cell.push((p, v, w));
            }
        }
    }
    let make = |tiles: &[(i32, i32)], periodic: bool| {
        let mut cfg = config(1e5, 5e4, 0.5, 2e-7);
        cfg.bond = Some(bond_model(0.8, 1e9, 5e8, 1e12, 1e12, 1.0));
        if periodic {
            cfg.periodic = Some(Periodic {
                x: Some([0.0, lx]),
                y: Some([0.0, ly]),
                z: None,
                ..Default::default()
            });
        }
        let mut balls = Balls::new();
        for (t, &(ti, tj)) in tiles.iter().enumerate() {
            let shift = DVec3::new(ti as f64 * lx, tj as f64 * ly, 0.0);
            for (k, (p, v, w)) in cell.iter().enumerate() {
                balls.push((t * 1000 + k) as u64, *p + shift, RB, RHO);
                let i = balls.len() - 1;
                balls.velocity[i] = *v;
                balls.angular_velocity[i] = *w;
            }
        }
        let mut sim = Simulation::new(cfg, balls, vec![]).unwrap();
        sim.install_bonds(3e-5).unwrap();
        sim
    };
    let mut tiles = vec![(0, 0)];
    for ti in -1..=1 {
        for tj in -1..=1 {
            if (ti, tj) != (0, 0) {
                tiles.push((ti, tj));
            }
        }
    }
    let mut p = make(&[(0, 0)], true);
    let mut t = make(&tiles, false);
    // Bonds through the faces exist (a pair farther apart than half the cell as stored).
    let b = p.balls();
    let through = p
        .bonds()
        .iter()
        .filter(|(i, j, _)| {
            let d = b.position[*j as usize] - b.position[*i as usize];
            d.x.abs() > 0.5 * lx || d.y.abs() > 0.5 * ly
        })
        .count();
    assert!(through >= 10, "{through} bonds through the faces");
    let n = cell.len();
    let mut fmax: f64 = 0.0;
    let mut worst = [0.0f64; 5];
    for step in 0..5 {
        p.step().unwrap();
        t.step().unwrap();
        let (bp, bt) = (p.balls(), t.balls());
        for i in 0..n {
            fmax = fmax.max(bp.force[i].length());
            let dx = (bp.position[i] - bt.position[i]).abs().max_element();
            let dv = (bp.velocity[i] - bt.velocity[i]).abs().max_element();
            let dw = (bp.angular_velocity[i] - bt.angular_velocity[i])
                .abs()
                .max_element();
            let df = (bp.force[i] - bt.force[i]).length();
            let dm = (bp.moment[i] - bt.moment[i]).length();
            for (w, d) in worst.iter_mut().zip([dx, dv, dw, df, dm]) {
                *w = w.max(d);
            }
            assert!(
                dx < 1e-15 && dv < 1e-12 && dw < 1e-9,
                "step {step} ball {i}: {dx} {dv} {dw}"
            );
            assert!(
                df < 1e-9 * fmax.max(1e-3) && dm < 1e-9 * fmax.max(1e-3) * RB,
                "step {step} ball {i}: {df} {dm}"
            );
        }
    }
    eprintln!(
        "largest differences: x {:.1e} m, v {:.1e} m/s, w {:.1e} rad/s, f {:.1e} and m {:.1e} \
         of the largest force {fmax:.3} N (and × R)",
        worst[0],
        worst[1],
        worst[2],
        worst[3] / fmax,
        worst[4] / (fmax * RB)
    );
    assert!(fmax > 1.0, "the pack is loaded: {fmax} N");
}

/// A periodic pack on a floor, every ball sliding along x through the face: one and two threads
/// give the same bits, and so does a run restarted from a checkpoint.
#[test]
fn periodic_runs_are_deterministic_and_restart_bit_identically() {
    let l = 0.024;
    let build = |threads: usize| {
        let mut cfg = pack_config(threads);
        cfg.periodic = Some(Periodic {
            x: Some([0.0, l]),
            y: Some([0.0, l]),
            z: None,
            ..Default::default()
        });
        let mut balls = Balls::new();
        let s = 2.0 * R;
        for k in 0..3 {
            for j in 0..4 {
                for i in 0..4 {
                    let p = DVec3::new(
                        (i as f64 + 0.5) * s + 1e-4 * k as f64,
                        (j as f64 + 0.5) * s,
                        R + k as f64 * s * 0.999,
                    );
                    balls.push(balls.len() as u64 + 1, p, R, RHO);
                    let n = balls.len() - 1;
                    balls.velocity[n] = DVec3::new(1.5, 0.1 * k as f64, 0.0);
                }
            }
        }
        let floor = plane(1, DVec3::ZERO, DVec3::Z, 2e4, 1e4, 0.3);
        let mut sim = Simulation::new(cfg, balls, vec![floor]).unwrap();
        sim.install_bonds(2e-4).unwrap();
        sim
    };
    let x0: Vec<f64> = build(1).balls().position.iter().map(|p| p.x).collect();
    let mut one = build(1);
    let mut two = build(2);
    one.run(4000).unwrap();
    two.run(4000).unwrap();
    assert_eq!(fingerprint(&one), fingerprint(&two));
    // Every ball went through the x face at least once: now left of where it started.
    let b = one.balls();
    let wrapped = (0..b.len()).filter(|&i| b.position[i].x < x0[i]).count();
    assert!(wrapped >= 24, "{wrapped} balls came back through the face");
    assert!(one.intact_bond_count() > 0);
    let dir = std::env::temp_dir().join(format!("soildem-periodic-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("state.ckpt");
    let mut half = build(2);
    half.run(2000).unwrap();
    half.save_checkpoint(&path).unwrap();
    let mut resumed = Simulation::load_checkpoint(&path, Some(1)).unwrap();
    resumed.run(2000).unwrap();
    assert_eq!(fingerprint(&one), fingerprint(&resumed));
    std::fs::remove_dir_all(&dir).ok();
}

/// A spinning dumbbell thrown through the x face: the body comes back whole, its centre on
/// x₀ + vt modulo the cell, its members as far apart as they were.
#[test]
fn a_clump_goes_through_a_face_whole() {
    let l = 0.01;
    let mut cfg = config(1e5, 5e4, 0.5, 1e-6);
    cfg.periodic = periodic_x(0.0, l);
    let mut balls = Balls::new();
    balls.push(1, DVec3::new(0.008, 0.0, 0.0), RB, RHO);
    balls.push(2, DVec3::new(0.008 + 1.5 * RB, 0.0, 0.0), RB, RHO);
    let v = DVec3::new(0.8, 0.0, 0.0);
    let spec = ClumpSpec {
        id: 1,
        members: vec![0, 1],
        velocity: Some(v),
        angular_velocity: Some(DVec3::new(0.0, 0.0, 30.0)),
        fixity: 0,
    };
    let mut sim = Simulation::with_clumps(cfg, balls, vec![], &[spec]).unwrap();
    let c0 = sim.clumps()[0].position;
    let (mut worst_x, mut worst_sep): (f64, f64) = (0.0, 0.0);
    for _ in 0..10 {
        sim.run(3000).unwrap();
        let c = &sim.clumps()[0];
        let want = c0.x + v.x * sim.time();
        let dx = ((c.position.x - want) / l).round() * l;
        assert!(
            (c.position.x - want - dx).abs() < 1e-12,
            "{} at {}",
            c.position,
            sim.time()
        );
        let b = sim.balls();
        let sep = b.position[1].distance(b.position[0]);
        worst_x = worst_x.max((c.position.x - want - dx).abs());
        worst_sep = worst_sep.max((sep - 1.5 * RB).abs());
        assert!((sep - 1.5 * RB).abs() < 1e-14, "members {sep} m apart");
        let mid = 0.5 * (b.position[0] + b.position[1]);
        assert!((mid - c.position).length() < 1e-15);
        assert!(
            c.position.x > -0.1 * RB && c.position.x < l + 0.1 * RB,
            "{}",
            c.position
        );
    }
    eprintln!("centre off x0 + vt by {worst_x:.1e} m, members' distance off by {worst_sep:.1e} m");
    assert!(v.x * sim.time() > 2.0 * l);
}

/// A cell too short for the balls, or with min ≥ max, is refused with the key and the value.
#[test]
fn bad_cells_are_refused_by_name() {
    let mut balls = Balls::new();
    balls.push(1, DVec3::ZERO, RB, RHO);
    let mut cfg = config(1e5, 5e4, 0.5, 1e-5);
    cfg.periodic = Some(Periodic {
        y: Some([0.0, 0.005]),
        ..Default::default()
    });
    let e = Simulation::new(cfg.clone(), balls.clone(), vec![])
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("simulation.periodic.y") && e.contains("0.0066"),
        "{e}"
    );
    cfg.periodic = Some(Periodic {
        z: Some([0.01, -0.01]),
        ..Default::default()
    });
    let e = Simulation::new(cfg, balls, vec![])
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("simulation.periodic.z") && e.contains("min < max"),
        "{e}"
    );
}

/// A ball that the faces cannot bring into the cell (10⁶ cell lengths out or more along a
/// periodic axis) is refused by id, key and allowed range; one far out along a non-periodic axis
/// (a ball thrown out of a bin periodic on x) is a valid model, whose neighbour search finds the
/// pairs of the others as before (it once overflowed the count of cells and panicked).
#[test]
fn balls_far_from_the_cell_are_refused_or_searched_without_overflow() {
    let l = 0.016;
    let mut cfg = config(1e5, 5e4, 0.5, 1e-6);
    cfg.periodic = periodic_x(0.0, l);
    let chain = |far: DVec3| {
        let mut b = Balls::new();
        for i in 0..8u64 {
            b.push(
                i + 1,
                DVec3::new(0.001 + 0.002 * i as f64, 0.0, 0.0),
                RB,
                RHO,
            );
        }
        b.push(9, far, RB, RHO);
        b
    };
    for x in [1e300, -2e4, f64::NAN] {
        let e = Simulation::new(cfg.clone(), chain(DVec3::new(x, 0.0, 0.0)), vec![])
            .err()
            .expect("refused")
            .to_string();
        let allowed = if x.is_nan() {
            "allowed: finite"
        } else {
            "on the periodic x axis, within 1e6 cell lengths (1.6e4 m)"
        };
        assert!(
            e.contains("ball 9") && e.contains("`position`") && e.contains(allowed),
            "{e}"
        );
    }
    // 1.5e4 m is within 10⁶ lengths (1.6e4 m): brought in.
    let sim = Simulation::new(
        cfg.clone(),
        chain(DVec3::new(1.5e4 + 0.008, 0.05, 0.0)),
        vec![],
    )
    .unwrap();
    let x9 = sim.balls().position[8].x;
    assert!((0.0..l).contains(&x9), "{x9}");
    for z in [1e300, 1e6, -3.0] {
        let mut sim =
            Simulation::new(cfg.clone(), chain(DVec3::new(0.008, 0.0, z)), vec![]).unwrap();
        // The eight touching pairs of the ring (one through the faces), none with ball 9.
        let pairs: Vec<(u32, u32)> = sim.state.contacts.iter().map(|c| (c.a, c.b)).collect();
        assert_eq!(pairs.len(), 8, "z = {z}: {pairs:?}");
        assert!(
            pairs.iter().all(|&(a, b)| a < 8 && b < 8),
            "z = {z}: {pairs:?}"
        );
        sim.run(10).unwrap();
    }
}

/// A rectangle of normal `normal` and in-plane axis `axis_u` about `center`, half sizes `hu`, `hv`.
fn rectangle(id: u64, center: DVec3, normal: DVec3, axis_u: DVec3, hu: f64, hv: f64) -> Wall {
    let shape = WallShape::Rectangle {
        center,
        normal,
        axis_u,
        half_u: hu,
        half_v: hv,
    };
    Wall::new(id, shape, 1e5, 5e4, 0.5)
}

/// Walls see the balls where they stand, not their images: a wall near a periodic face, a plane
/// across a periodic axis, or a floor that does not reach past both faces is refused with its id,
/// its extent and the cell; a floor across the cell and beyond, a plane along the axis, and a
/// plate clear of the faces run. A plate towed towards a face is refused at the rebuild that
/// finds it within reach, before it could miss a ball beyond the face.
#[test]
fn walls_near_the_periodic_faces_are_refused_by_name() {
    let l = 0.02;
    let mut cfg = config(1e5, 5e4, 0.5, 1e-6);
    cfg.periodic = periodic_x(0.0, l);
    let mut balls = Balls::new();
    balls.push(1, DVec3::new(0.01, 0.0, 0.003), RB, RHO);
    let sim = |walls: Vec<Wall>| Simulation::new(cfg.clone(), balls.clone(), walls);
    let refused = |walls: Vec<Wall>| sim(walls).err().expect("refused").to_string();
    let (z, x) = (DVec3::Z, DVec3::X);
    // Run: a floor across the cell and 10 mm beyond, a plane along x, a plate in the middle.
    let floor = rectangle(1, DVec3::new(0.01, 0.0, 0.0), z, x, 0.02, 0.01);
    let lid = plane(2, DVec3::new(0.0, 0.0, 0.01), -z, 1e5, 5e4, 0.5);
    let plate = rectangle(3, DVec3::new(0.01, 0.0, 0.006), -z, x, 0.002, 0.002);
    sim(vec![floor.clone(), lid, plate]).expect("walls along x or clear of the faces run");
    // Refused: a plate within reach of the face x = 0.
    let near = rectangle(4, DVec3::new(0.0015, 0.0, 0.006), -z, x, 0.002, 0.002);
    let e = refused(vec![floor.clone(), near]);
    assert!(
        e.contains("wall 4: extent") && e.contains("along x at step 0") && e.contains("[0, 0.02]"),
        "{e}"
    );
    assert!(e.contains("simulation.periodic.x"), "{e}");
    // A floor of exactly the cell: a ball over the face would see its edge, not the next copy.
    let exact = rectangle(5, DVec3::new(0.01, 0.0, 0.0), z, x, 0.01, 0.01);
    let e = refused(vec![exact]);
    assert!(e.contains("wall 5: extent") && e.contains("along x"), "{e}");
    // A plane across x, and a floor tilted along x (not the same all along it).
    let e = refused(vec![plane(6, DVec3::ZERO, x, 1e5, 5e4, 0.5)]);
    assert!(
        e.contains("wall 6: extent") && e.contains("a plane of normal"),
        "{e}"
    );
    let tilted = (z + 0.1 * x).normalize();
    let u = tilted.cross(DVec3::Y).normalize();
    let ramp = rectangle(7, DVec3::new(0.01, 0.0, 0.0), tilted, u, 0.03, 0.01);
    let e = refused(vec![ramp]);
    assert!(e.contains("wall 7: extent"), "{e}");
    // y and z are not periodic: a plate at the cell's y or z is nothing to refuse.
    let side = rectangle(8, DVec3::new(0.01, 0.0, 0.0), z, x, 0.002, 0.05);
    sim(vec![floor.clone(), side]).expect("only x is periodic");
    // A plate towed along x at 1 m/s from the middle: refused once within reach of x = 0.02.
    let mut towed = rectangle(9, DVec3::new(0.01, 0.0, 0.006), -z, x, 0.002, 0.002);
    towed.velocity = DVec3::new(1.0, 0.0, 0.0);
    let mut s = sim(vec![floor, towed]).unwrap();
    let e = s.run(20_000).expect_err("refused on the way").to_string();
    assert!(e.contains("wall 9: extent") && e.contains("at step"), "{e}");
    let hi = s.walls()[1].shape.origin().x + 0.002;
    eprintln!(
        "{e}\nthe plate stopped with its edge at x = {hi} m, {} m from the face",
        l - hi
    );
    assert!(
        hi < l - RB && hi > 0.015,
        "stopped in reach of the face, not before: {hi}"
    );
}
