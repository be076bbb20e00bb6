//! A deforming periodic cell (physics.md §1.6, `soildem_engine::cell`): bonded pairs carried by
//! the homogeneous field inside the cell and through a face, a simple cubic lattice compressed in
//! a cell periodic on all three axes against its analytic stress and energy, determinism across
//! threads and restart, and the rates refused.

mod common;
use common::*;
use soildem_engine::*;
use std::f64::consts::PI;

const R: f64 = 0.001;
const RHO: f64 = 2600.0;
const KBN: f64 = 1e9;
const KBS: f64 = 5e8;

/// A cell periodic on x only, [0, 0.02] m, stretching at `rate` [1/s] on x; Δt = 1 µs.
fn stretch_config(rate: f64) -> EngineConfig {
    let mut cfg = config(1e5, 5e4, 0.5, 1e-6);
    cfg.bond = Some(bond_model(1.0, KBN, KBS, 1e12, 1e12, 1.0));
    cfg.periodic = Some(Periodic {
        x: Some([0.0, 0.02]),
        strain_rate: [rate, 0.0, 0.0],
        ..Default::default()
    });
    cfg
}

/// Held pairs of 1 mm balls, bonded where they touch ([`held_bonded_pairs`]).
fn held_pairs(cfg: EngineConfig, pairs: &[(DVec3, DVec3)]) -> Simulation {
    held_bonded_pairs(cfg, pairs, R, RHO)
}

#[test]
fn a_bonded_pair_stretched_by_the_cell_inside_and_through_a_face() {
    let (rate, steps) = (1.0, 1000u64);
    let pairs = [
        // Inside the cell, centred on its centre, and through the face x = 0 (the far ball's
        // image 2R away).
        (DVec3::new(0.009, 0.0, 0.0), DVec3::new(0.011, 0.0, 0.0)),
        (DVec3::new(0.019, 0.0, 0.005), DVec3::new(0.001, 0.0, 0.005)),
    ];
    let mut sim = held_pairs(stretch_config(rate), &pairs);
    sim.run(steps).unwrap();
    let f = (1.0 + rate * 1e-6f64).powi(steps as i32);
    let area = PI * R * R;
    // The gap has opened by 2R(f − 1): a tension of k̄_n A 2R(f − 1) (first order in ε̇Δt: the
    // laws take each step's increment at the mapped length).
    let want = -KBN * area * 2.0 * R * (f - 1.0);
    let cell = sim.state.config.periodic.unwrap().x.unwrap();
    assert!((cell[1] - cell[0] - 0.02 * f).abs() < 1e-15, "{cell:?}");
    let bonds = sim.bonds();
    for (_, _, b) in &bonds {
        eprintln!("F̄n = {:.9e} N against {want:.9e} N, F̄s = {}", b.fn_, b.fs);
        assert!((b.fn_ / want - 1.0).abs() < 2e-6, "{} vs {want}", b.fn_);
        assert!(b.fs.length() < 1e-12 * want.abs(), "{}", b.fs);
    }
    // Through the face as inside, to rounding.
    let (fa, fb) = (bonds[0].2.fn_, bonds[1].2.fn_);
    assert!((fa - fb).abs() < 1e-9 * fa.abs(), "{fa} vs {fb}");
    // A fixed cell leaves the pair as it was.
    let mut still = held_pairs(stretch_config(0.0), &pairs[..1]);
    still.run(100).unwrap();
    assert_eq!(still.bonds()[0].2.fn_, 0.0);
}

#[test]
fn a_pair_across_the_stretch_shears_as_the_field_turns_it() {
    // A pair at 45° in the x–z plane, the cell stretching on x only: the field moves B by
    // Δd = (2R cos 45° (f − 1), 0, 0), whose part along n opens the gap and whose part across it
    // shears the bond.
    let (rate, steps) = (1.0, 1000u64);
    let c = DVec3::new(0.01, 0.0, 0.0);
    let half = DVec3::new(1.0, 0.0, 1.0).normalize() * R;
    let mut sim = held_pairs(stretch_config(rate), &[(c - half, c + half)]);
    sim.run(steps).unwrap();
    let f = (1.0 + rate * 1e-6f64).powi(steps as i32);
    let area = PI * R * R;
    let dd = DVec3::new(2.0 * half.x * (f - 1.0), 0.0, 0.0);
    let n = half.normalize();
    let along = dd.dot(n);
    let across = dd - n * along;
    let b = sim.bonds()[0].2;
    let (fn_want, fs_want) = (-KBN * area * along, -across * (KBS * area));
    eprintln!(
        "F̄n = {:.6e} against {fn_want:.6e}; F̄s = {} against {fs_want}",
        b.fn_, b.fs
    );
    // To the second order of the strain (1e-3) that the small-angle reading leaves out.
    assert!(
        (b.fn_ / fn_want - 1.0).abs() < 2e-3,
        "{} vs {fn_want}",
        b.fn_
    );
    assert!(
        (b.fs - fs_want).length() < 2e-3 * fs_want.length(),
        "{}",
        b.fs
    );
}

/// A simple cubic lattice of 6³ touching balls (spacing 2R) in a cell periodic on x, y and z,
/// compressed at ε̇ = −`rate` on each axis; no damping, no friction.
fn cubic(rate: f64, threads: usize) -> Simulation {
    let n = 6;
    let l = 2.0 * R * n as f64;
    let mut cfg = config(1e5, 5e4, 0.0, 1e-6);
    cfg.threads = threads;
    cfg.periodic = Some(Periodic {
        x: Some([0.0, l]),
        y: Some([0.0, l]),
        z: Some([0.0, l]),
        strain_rate: [-rate; 3],
        servo: None,
        shear: None,
    });
    let mut balls = Balls::new();
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                let p = DVec3::new(i as f64, j as f64, k as f64) * (2.0 * R) + DVec3::splat(R);
                balls.push((100 * k + 10 * j + i) as u64, p, R, RHO);
            }
        }
    }
    Simulation::new(cfg, balls, vec![]).unwrap()
}

#[test]
fn a_cubic_lattice_compressed_by_the_cell_has_its_analytic_stress_and_energy() {
    let (rate, steps) = (1.0, 2000u64);
    let mut sim = cubic(rate, 1);
    sim.run(steps).unwrap();
    let f = (1.0 - rate * 1e-6f64).powi(steps as i32);
    let a = 2.0 * R * f;
    let u = 2.0 * R - a;
    // Every ball has its six contacts, each carrying k_n U: σ = k_n U / a² on each axis.
    let want = 1e5 * u / (a * a);
    let s = sim.cell_stress().unwrap();
    eprintln!(
        "σ = {:.9e}, {:.9e}, {:.9e} Pa against k_n U/a² = {want:.9e} Pa",
        s.x_axis.x, s.y_axis.y, s.z_axis.z
    );
    for k in 0..3 {
        assert!((s.col(k)[k] / want - 1.0).abs() < 1e-9, "{s}");
        for j in 0..3 {
            if j != k {
                assert!(s.col(k)[j].abs() < 1e-9 * want, "{s}");
            }
        }
    }
    // The lattice stays a lattice: no ball moves off its mapped site.
    let ke = sim.kinetic_energy();
    assert!(ke < 1e-20, "{ke}");
    // The cell's work is the contacts' strain, 3 × 216 × ½ k_n U², booked by the trapezoidal
    // rule (5e-4 off with the forces of the step's end alone).
    let e = sim.energy();
    let strain = 3.0 * 216.0 * 0.5 * 1e5 * u * u;
    eprintln!(
        "strain {:.9e} J against {strain:.9e} J, boundary work {:.9e} J, residual {:.3e}",
        e.contact_strain,
        e.boundary_work,
        e.residual()
    );
    assert!((e.contact_strain / strain - 1.0).abs() < 1e-9);
    assert!(e.residual().abs() < 1e-6 * strain, "{}", e.residual());
}

/// The jittered bonded pack pressed on x and y and let out on z.
fn pressed_pack(threads: usize) -> Simulation {
    pressed_bonded_cube(threads, [-20.0, -20.0, 5.0])
}

#[test]
fn a_deforming_cell_is_deterministic_and_restarts_bit_for_bit() {
    let mut one = pressed_pack(1);
    let mut two = pressed_pack(2);
    assert!(one.intact_bond_count() > 50, "{}", one.intact_bond_count());
    let bytes = one.checkpoint_bytes().unwrap();
    one.run(1500).unwrap();
    two.run(1500).unwrap();
    assert!(one.crack_count() > 0, "the pressing breaks bonds");
    let bits = |s: &Simulation| {
        let mut v = fingerprint(s);
        let p = s.state.config.periodic.unwrap();
        for span in [p.x, p.y, p.z].into_iter().flatten() {
            v.extend(span.map(f64::to_bits));
        }
        v
    };
    assert_eq!(bits(&one), bits(&two), "1 and 2 threads differ");
    let mut again =
        Simulation::from_checkpoint_bytes(&bytes, Some(2), std::path::Path::new("mem")).unwrap();
    again.run(1500).unwrap();
    assert_eq!(bits(&one), bits(&again), "the restart differs");
    eprintln!(
        "cracks {}, σ = {}",
        one.crack_count(),
        one.cell_stress().unwrap()
    );
}

#[test]
fn a_strain_rate_too_fast_for_the_step_is_refused_by_name() {
    let mut sim = cubic(2000.0, 1);
    let e = sim.step().unwrap_err().to_string();
    eprintln!("{e}");
    assert!(
        e.contains("simulation.periodic.strain_rate") && e.contains("1e-3"),
        "{e}"
    );
}

#[test]
fn a_ball_on_a_floor_is_carried_over_it_by_the_field() {
    // Two held balls pressed 10 µm into a floor (a plane along x, so it sees no images), 5 mm
    // either side of the centre of a cell stretching on x: the field carries each over the
    // floor by ±5 mm (f − 1), and the shear springs hold them back (μ = 0.5, sticking).
    let (rate, steps) = (1.0, 1000u64);
    let mut cfg = stretch_config(rate);
    cfg.bond = None;
    let floor = plane(1, DVec3::ZERO, DVec3::Z, 1e5, 5e4, 0.5);
    let mut balls = Balls::new();
    for (id, x) in [(1, 0.005), (2, 0.015)] {
        let i = balls.push(id, DVec3::new(x, 0.0, R - 1e-5), R, RHO);
        balls.fixity[i] = FIX_TRANSLATION | FIX_ROTATION;
    }
    let mut sim = Simulation::new(cfg, balls, vec![floor]).unwrap();
    sim.run(steps).unwrap();
    let f = (1.0 + rate * 1e-6f64).powi(steps as i32);
    for c in sim.wall_contacts() {
        let moved = sim.balls().position[c.ball as usize].x - 0.01;
        let want = 5e4 * 0.005f64.copysign(moved) * (f - 1.0);
        eprintln!(
            "ball {}: shear force {} N, k_s Δx = {want:.6e} N",
            c.ball, c.fs
        );
        assert!(
            (c.fs.x.abs() / want.abs() - 1.0).abs() < 2e-3,
            "{} vs {want}",
            c.fs
        );
        // `fs` is the force on the wall: the ball's, −fs, holds it back.
        assert!(
            c.fs.x * moved > 0.0,
            "the spring holds the ball back: {}",
            c.fs
        );
        assert!(c.fs.y.abs() + c.fs.z.abs() < 1e-12, "{}", c.fs);
    }
}

#[test]
fn the_cell_servo_brings_the_stress_to_its_target_geometrically() {
    // The touching cubic lattice, its three axes under one servo to σ^t = 50 kPa: the lattice
    // stays a lattice, so σ follows the map at once and the error shrinks by about 1 − α a step
    // (1 − α(1 + 2U/a), U/a ≈ 1e-3, as σ = k_n U/a² is not quite linear in the strain).
    let (target, alpha) = (5e4, 0.5);
    let mut sim = cubic(0.0, 1);
    let mut p = sim.state.config.periodic.unwrap();
    p.servo = Some(CellServo {
        x: Some(target),
        y: Some(target),
        z: Some(target),
        shear: None,
        gain_factor: alpha,
        max_rate: 500.0,
    });
    sim.state.config.periodic = Some(p);
    let mut errors = Vec::new();
    for _ in 0..40 {
        sim.step().unwrap();
        let s = sim.cell_stress().unwrap();
        errors.push((s.x_axis.x - target) / target);
        assert!((s.x_axis.x - s.z_axis.z).abs() < 1e-12 * target, "{s}");
    }
    eprintln!("relative errors: {:?}", &errors[..12]);
    for w in errors[2..20].windows(2) {
        let ratio = w[1] / w[0];
        assert!((ratio - (1.0 - alpha)).abs() < 5e-3, "{ratio} ({errors:?})");
    }
    assert!(errors.last().unwrap().abs() < 1e-9, "{errors:?}");
}
