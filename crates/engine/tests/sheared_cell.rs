//! Simple shear of a periodic cell, Lees–Edwards boundaries (physics.md §1.6,
//! `soildem_engine::shear`): a bonded pair sheared inside the cell and through the sliding face,
//! a simple cubic lattice sheared against its analytic shear stress and strain energy, a pack
//! sheared past half a cell (the offset wraps) deterministic across threads and restart, and the
//! rates refused.

mod common;
use common::*;
use soildem_engine::*;
use std::f64::consts::PI;

const R: f64 = 0.001;
const RHO: f64 = 2600.0;
const KBN: f64 = 1e9;
const KBS: f64 = 5e8;

/// Simple shear on flow x, gradient z at `rate` [1/s].
fn shear_xz(rate: f64) -> Option<CellShear> {
    Some(CellShear {
        flow: Axis::X,
        gradient: Axis::Z,
        rate,
        offset: 0.0,
    })
}

#[test]
fn a_bonded_pair_sheared_inside_the_cell_and_through_the_sliding_face() {
    // Held balls (their fluctuations held at 0) in a cell periodic on x and z, [0, 0.02] m each,
    // sheared at γ̇ = 1 /s for 1,000 µs: each upright pair (2R along z) has B carried 2Rγ along x
    // past A, inside the cell and through the face z = 0.02 (B's image 2R above A).
    let (rate, steps) = (1.0, 1000u64);
    let mut cfg = config(1e5, 5e4, 0.5, 1e-6);
    cfg.bond = Some(bond_model(1.0, KBN, KBS, 1e12, 1e12, 1.0));
    cfg.periodic = Some(Periodic {
        x: Some([0.0, 0.02]),
        z: Some([0.0, 0.02]),
        shear: shear_xz(rate),
        ..Default::default()
    });
    let pairs = [
        (DVec3::new(0.01, 0.0, 0.009), DVec3::new(0.01, 0.0, 0.011)),
        (DVec3::new(0.005, 0.0, 0.019), DVec3::new(0.005, 0.0, 0.001)),
    ];
    let mut sim = held_bonded_pairs(cfg, &pairs, R, RHO);
    sim.run(steps).unwrap();
    let gamma = rate * 1e-6 * steps as f64;
    // The offset is γ L_z.
    let offset = sim.state.config.periodic.unwrap().shear.unwrap().offset;
    assert!((offset - gamma * 0.02).abs() < 1e-15, "{offset}");
    // B moved Δd = 2Rγ along x: its part across n (n turned by γ) shears the bond,
    // F̄s = −k̄s Ā Δd⊥; the gap opens by only 2R(√(1 + γ²) − 1) ≈ Rγ².
    let area = PI * R * R;
    let n = DVec3::new(gamma, 0.0, 1.0).normalize();
    let dd = DVec3::new(2.0 * R * gamma, 0.0, 0.0);
    let fs_want = -(dd - n * dd.dot(n)) * (KBS * area);
    let bonds = sim.bonds();
    for (_, _, b) in &bonds {
        eprintln!("F̄s = {} N against {fs_want} N, F̄n = {:.3e} N", b.fs, b.fn_);
        assert!(
            (b.fs - fs_want).length() < 1e-5 * fs_want.length(),
            "{}",
            b.fs
        );
        // The opening's tension, k̄n Ā 2R(√(1 + γ²) − 1), a thousandth of the shear force.
        let fn_want = -KBN * area * 2.0 * R * ((1.0 + gamma * gamma).sqrt() - 1.0);
        assert!(
            (b.fn_ / fn_want - 1.0).abs() < 1e-2,
            "{} vs {fn_want}",
            b.fn_
        );
    }
    // Through the sliding face as inside, to rounding.
    let (fa, fb) = (bonds[0].2.fs, bonds[1].2.fs);
    assert!((fa - fb).length() < 1e-9 * fa.length(), "{fa} vs {fb}");
}

/// A simple cubic lattice of 6³ balls, spacing a = 2R − 10 µm (each contact pressed 10 µm), in a
/// cell periodic on x, y and z, sheared at γ̇ on flow x, gradient z; rotations held, no damping,
/// no friction limit (μ = 1).
fn cubic(rate: f64) -> (Simulation, f64) {
    let n = 6;
    let a = 2.0 * R - 1e-5;
    let l = a * n as f64;
    let mut cfg = config(1e5, 5e4, 1.0, 1e-6);
    cfg.periodic = Some(Periodic {
        x: Some([0.0, l]),
        y: Some([0.0, l]),
        z: Some([0.0, l]),
        shear: shear_xz(rate),
        ..Default::default()
    });
    let mut balls = Balls::new();
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                let p = DVec3::new(i as f64, j as f64, k as f64) * a + DVec3::splat(0.5 * a);
                let b = balls.push((100 * k + 10 * j + i) as u64, p, R, RHO);
                balls.fixity[b] = FIX_ROTATION;
            }
        }
    }
    (Simulation::new(cfg, balls, vec![]).unwrap(), a)
}

#[test]
fn a_cubic_lattice_sheared_by_the_cell_has_its_analytic_shear_stress_and_energy() {
    let (kn, ks, u0) = (1e5, 5e4, 1e-5);
    let (rate, steps) = (1.0, 2000u64);
    let (mut sim, a) = cubic(rate);
    let e0 = sim.energy().contact_strain;
    // The start's strain energy counts the overlaps through the faces (a sixth of them here).
    assert!(
        (e0 / (648.0 * 0.5 * kn * u0 * u0) - 1.0).abs() < 1e-12,
        "{e0}"
    );
    assert!(sim.energy().residual().abs() < 1e-15, "{:?}", sim.energy());
    sim.run(steps).unwrap();
    let gamma = rate * 1e-6 * steps as f64;
    // Each ball's contact above is carried γa along x: its shear spring pulls B back with
    // k_s γa (to first order), and its normal force k_n U, along the tilted n, pushes B forward
    // with k_n U γ. σ_xz = (1/V) Σ f_x d_z = γ (k_n U − k_s a)/a² (compression +), the lattice
    // staying a lattice (every ball alike).
    let want = gamma * (kn * u0 - ks * a) / (a * a);
    let s = sim.cell_stress().unwrap();
    eprintln!(
        "σ_xz = {:.9e} Pa against γ(k_n U − k_s a)/a² = {want:.9e} Pa; σ = {s}",
        s.z_axis.x
    );
    assert!((s.z_axis.x / want - 1.0).abs() < 1e-5, "{s}");
    // The normal stresses stay k_n U/a² (to the second order of γ).
    for k in 0..3 {
        let sn = kn * u0 / (a * a);
        assert!((s.col(k)[k] / sn - 1.0).abs() < 1e-2, "{s}");
    }
    let ke = sim.kinetic_energy();
    assert!(ke < 1e-20, "the lattice stays a lattice: {ke}");
    // The cell's work is the strain it adds: 216 shear springs' ½ k_s (γa)², less the normal
    // springs' share as the tilted contacts open by a(√(1 + γ²) − 1).
    let e = sim.energy();
    let open = a * ((1.0 + gamma * gamma).sqrt() - 1.0);
    let strain = 216.0 * 0.5 * (ks * (gamma * a).powi(2) + kn * ((u0 - open).powi(2) - u0 * u0));
    eprintln!(
        "strain {:.9e} J (added {:.9e} J) against {strain:.9e} J, boundary work {:.9e} J, residual {:.3e}",
        e.contact_strain,
        e.contact_strain - e0,
        e.boundary_work,
        e.residual()
    );
    assert!(((e.contact_strain - e0) / strain - 1.0).abs() < 1e-3);
    // The trapezoidal rule: exact for these linear springs (5e-4 off with the end's forces).
    assert!(e.residual().abs() < 1e-8 * strain, "{}", e.residual());
}

/// The jittered bonded pack pressed on every axis, then sheared at γ̇ = 200 /s on flow x,
/// gradient z with friction and damping.
fn sheared_pack(threads: usize) -> Simulation {
    let mut sim = pressed_bonded_cube(threads, [-20.0; 3]);
    let mut p = sim.state.config.periodic.unwrap();
    p.strain_rate = [0.0; 3];
    p.shear = shear_xz(200.0);
    sim.state.config.periodic = Some(p);
    sim
}

#[test]
fn a_sheared_cell_is_deterministic_and_restarts_bit_for_bit() {
    let mut one = sheared_pack(1);
    let mut two = sheared_pack(2);
    assert!(one.intact_bond_count() > 50, "{}", one.intact_bond_count());
    let bytes = one.checkpoint_bytes().unwrap();
    // γ = 0.6: the offset passes half the cell's length and wraps.
    one.run(3000).unwrap();
    two.run(3000).unwrap();
    let p = one.state.config.periodic.unwrap();
    let (lx, lz) = (p.x.unwrap(), p.z.unwrap());
    let (lx, lz) = (lx[1] - lx[0], lz[1] - lz[0]);
    let offset = p.shear.unwrap().offset;
    let wrapped = 0.6 * lz - lx;
    eprintln!(
        "cracks {}, offset {offset:.6e} m (γ L_z − L_x = {wrapped:.6e} m), σ = {}",
        one.crack_count(),
        one.cell_stress().unwrap()
    );
    assert!((offset - wrapped).abs() < 1e-12, "{offset} vs {wrapped}");
    assert!(one.crack_count() > 0, "the shearing breaks bonds");
    let bits = |s: &Simulation| {
        let mut v = fingerprint(s);
        let p = s.state.config.periodic.unwrap();
        v.push(p.shear.unwrap().offset.to_bits());
        v
    };
    assert_eq!(bits(&one), bits(&two), "1 and 2 threads differ");
    let mut again =
        Simulation::from_checkpoint_bytes(&bytes, Some(2), std::path::Path::new("mem")).unwrap();
    again.run(3000).unwrap();
    assert_eq!(bits(&one), bits(&again), "the restart differs");
    // Every ball is in the cell after a rebuild, and no pair through the sliding face was lost:
    // each intact bond's balls are within reach of each other's nearest image.
    let im = one.state.config.periodic.unwrap().image();
    let x = &one.balls().position;
    for (a, b, _) in one
        .bonds()
        .into_iter()
        .filter(|b| b.2.state == BondState::Bonded)
    {
        let d = im.nearest(x[b as usize] - x[a as usize]).length();
        assert!(d < 2.2 * R, "bond {a}–{b} {d}");
    }
}

#[test]
fn a_shear_rate_too_fast_for_the_step_is_refused_by_name() {
    let (mut sim, _) = cubic(2000.0);
    let e = sim.step().unwrap_err().to_string();
    eprintln!("{e}");
    assert!(
        e.contains("simulation.periodic.shear.rate") && e.contains("1e-3"),
        "{e}"
    );
    // A shear whose gradient axis is not periodic is refused before the run.
    let mut cfg = config(1e5, 5e4, 0.5, 1e-6);
    cfg.periodic = Some(Periodic {
        x: Some([0.0, 0.02]),
        shear: shear_xz(1.0),
        ..Default::default()
    });
    let mut balls = Balls::new();
    balls.push(1, DVec3::splat(0.01), R, RHO);
    let e = Simulation::new(cfg, balls, vec![])
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("simulation.periodic.shear.gradient"), "{e}");
}

/// The cubic lattice of [`cubic`] with the cell's servo on its shear alone: target τ^t [Pa],
/// gain α, largest rate `max_rate` [1/s].
fn servo_cubic(target: f64, alpha: f64, max_rate: f64) -> (Simulation, f64) {
    let (mut sim, a) = cubic(0.0);
    let mut p = sim.state.config.periodic.unwrap();
    p.servo = Some(CellServo {
        x: None,
        y: None,
        z: None,
        shear: Some(target),
        gain_factor: alpha,
        max_rate,
    });
    sim.state.config.periodic = Some(p);
    (sim, a)
}

#[test]
fn the_shear_servo_brings_the_shear_stress_to_its_target_geometrically() {
    // τ = −σ_xz = γ(k_s a − k_n U)/a² in the lattice (the test above), while the servo's affine
    // estimate of the stiffness is G = k_s/a (the contacts along z, rotations held): each step
    // the error shrinks by 1 − α(1 − k_n U/(k_s a)).
    let (kn, ks, u0) = (1e5, 5e4, 1e-5);
    let (target, alpha) = (1e4, 0.5);
    let (mut sim, a) = servo_cubic(target, alpha, 500.0);
    let ratio = 1.0 - alpha * (1.0 - kn * u0 / (ks * a));
    let (mut errors, mut booked) = (Vec::new(), 0.0);
    let cell = |sim: &Simulation| {
        let p = sim.state.config.periodic.unwrap();
        let (x, z) = (p.x.unwrap(), p.z.unwrap());
        (
            p.shear.unwrap().offset,
            (x[1] - x[0]).powi(2) * (z[1] - z[0]),
            z[1] - z[0],
        )
    };
    for _ in 0..60 {
        let (before, _, _) = cell(&sim);
        let tau0 = -sim.cell_stress().unwrap().z_axis.x;
        sim.step().unwrap();
        let (after, volume, lz) = cell(&sim);
        let tau = -sim.cell_stress().unwrap().z_axis.x;
        errors.push((tau - target) / target);
        // The cell's work is booked from the stresses at the start and the end of each step
        // (the trapezoidal rule).
        booked += 0.5 * (tau0 + tau) * volume * (after - before) / lz;
    }
    eprintln!("relative errors: {:?}", &errors[..12]);
    for w in errors[1..20].windows(2) {
        assert!(
            (w[1] / w[0] - ratio).abs() < 1e-5,
            "{} against {ratio} ({errors:?})",
            w[1] / w[0]
        );
    }
    assert!(errors.last().unwrap().abs() < 1e-12, "{errors:?}");
    // At the target the rate has died away, the strain is τ^t a²/(k_s a − k_n U) and the offset
    // γ L_z; the cell's work is the strain energy it added.
    let p = sim.state.config.periodic.unwrap();
    let sh = p.shear.unwrap();
    let gamma = target * a * a / (ks * a - kn * u0);
    let lz = p.z.unwrap()[1] - p.z.unwrap()[0];
    eprintln!(
        "γ̇ = {:e} /s, δ = {:e} m (γ L_z = {:e} m)",
        sh.rate,
        sh.offset,
        gamma * lz
    );
    assert!(sh.rate.abs() < 1e-9, "{}", sh.rate);
    assert!(
        (sh.offset / (gamma * lz) - 1.0).abs() < 1e-6,
        "{}",
        sh.offset
    );
    // The strain energy added is the shear springs' ½ k_s (γa)², less the normal springs'
    // share as the tilted contacts open (the test above); the booked work is the trapezoidal
    // sum, which for these linear springs is the strain energy itself however fast the servo
    // moves (an end-point rule would run ahead by τ^t γ (1/(1 + r) − ½) V, a third of it here).
    let e = sim.energy();
    let open = a * ((1.0 + gamma * gamma).sqrt() - 1.0);
    let added = 216.0 * 0.5 * (ks * (gamma * a).powi(2) + kn * ((u0 - open).powi(2) - u0 * u0));
    eprintln!(
        "strain added {:.6e} J (analytic {added:.6e} J), boundary work {:.6e} J \
         (trapezoidal sum {booked:.6e} J), residual {:.3e} J",
        e.contact_strain - e.initial,
        e.boundary_work,
        e.residual()
    );
    assert!(
        ((e.contact_strain - e.initial) / added - 1.0).abs() < 1e-5,
        "{e:?}"
    );
    assert!((e.boundary_work / booked - 1.0).abs() < 1e-9, "{e:?}");
    assert!(e.residual().abs() < 1e-6 * added, "{e:?}");
}

#[test]
fn the_shear_servo_is_refused_without_a_shear_and_its_rates_by_its_largest_rate() {
    // A target with no sheared axes: refused before the run, naming the key.
    let (sim, _) = servo_cubic(1e4, 0.5, 500.0);
    let mut cfg = sim.state.config.clone();
    cfg.periodic.as_mut().unwrap().shear = None;
    let e = Simulation::new(cfg, sim.balls().clone(), vec![])
        .err()
        .unwrap()
        .to_string();
    eprintln!("{e}");
    assert!(e.contains("simulation.periodic.servo.shear"), "{e}");
    // A largest rate the step cannot take: the servo's rate is named, not the shear's.
    let (mut sim, _) = servo_cubic(1e6, 0.5, 5000.0);
    let e = sim.step().unwrap_err().to_string();
    eprintln!("{e}");
    assert!(
        e.contains("simulation.periodic.servo.max_rate") && e.contains("1e-3"),
        "{e}"
    );
}
