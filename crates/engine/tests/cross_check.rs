//! soildem against an independent code: Yade 2023.02a ran the very same scene
//! (`validation/peers/yade_tilt.py`: the benchmark's settled 2,000-ball pack at rest in its box of
//! six walls when gravity turns by 20° towards −x; linear springs k_n = 2e4 N/m, k_s = 1e4 N/m,
//! Coulomb μ = 0.6, Δt = 1e-5 s) and its ball positions after 500 steps are kept in `tests/data/`.
//! soildem must reproduce them: the root-mean-square difference of the positions is measured
//! against the root-mean-square displacement of the balls over those 500 steps (5.6 µm, up to
//! 55 µm for single balls). Measured: 0.07 % without damping, 0.94 % with local damping 0.7 (Yade
//! takes the sign of the velocity half a step later, v + aΔt/2).
//!
//! The bonded scene (`validation/peers/make_spin.py`, `yade_spin.py`): the same pack without walls
//! or gravity, every pair within 0.1 mm bonded (k̄_n = 7e8 Pa/m, k̄_s = 3.5e8 Pa/m, λ̄ = 1, no linear
//! contacts; Yade's cohesive contacts with the same normal, shear, bending and twisting
//! stiffnesses), a shear wave v_x = A sin(2πz/H), A = 10 mm/s, and, in a second run, a rigid spin
//! of 20 rad/s about z. Measured after 500 steps: 0.09 % of the displacement (wave), 1.0 % of the
//! displacement from the rigid spin (spin: the incremental normal update of physics.md §3.2 gains
//! |d|(ωΔt)²/2 a step under a spin, Yade's cohesive law works on the total gap; halving Δt halves
//! it). The full comparison with LAMMPS and LIGGGHTS over 5,000 steps is
//! `validation/peers/run.sh`.
//!
//! The Hertz–Mindlin law against LIGGGHTS-PUBLIC 3.8.0 (`validation/peers/liggghts-tilt-hertz.in`,
//! `model hertz tangential history`): the tilted pack with G = 50 MPa, ν = 0.3, no damping, its
//! positions after 500 steps kept in `tests/data/`. Without friction (the normal law alone, which
//! both write alike) soildem is 0.20 % of the displacement off, as close as the linear law is to
//! LAMMPS; with μ = 0.6, 0.87 %: LIGGGHTS multiplies the accumulated shear displacement by the
//! current k_s = 8G*√(R*U), soildem (as PFC5 and Yade) adds k_s Δδ_s to the stored force, and the
//! two differ wherever an overlap changes under a shear load (as here, where the pack settled
//! under the linear law finds its Hertz overlaps). With `ShearHistory::Displacement`, LIGGGHTS's
//! and EDEM's form, 0.11 %.
//!
//! Rigid clumps against LAMMPS (29 Sep 2021, `fix rigid/small`; `validation/peers/make_clumps.py`,
//! `lammps-tilt-clumps.in`): the tilted pack with its touching balls joined two by two into 961
//! rigid dumbbells (78 left free), linear springs, no damping. After 500 steps soildem is 0.26 %
//! of the motion off with μ = 0.6 and 0.20 % without friction.
//!
//! Periodic boundaries against LAMMPS (`validation/peers/lammps-tilt-periodic.in`, `boundary p p
//! f`): the pack settled in a cell periodic on x and y (`bench/packs/periodic2000.csv`), on its
//! floor under its lid, tilted: it flows through the x faces. After 500 steps soildem is 0.17 % of
//! the motion (34 µm) off, the box pack's 0.19 %.
//!
//! Simple shear against LAMMPS (`validation/peers/lammps-shear-periodic.in`: a triclinic box
//! tilting at 2 /s, `remap v`): 216 balls at rest at 50 kPa in a cell periodic on x, y and z
//! (`validation/peers/sheared216.csv`), sheared through Lees–Edwards boundaries. LAMMPS's tilt and
//! virial stresses after 500 and 5,000 steps are kept below.

mod common;
use common::*;
use soildem_engine::*;
use std::collections::HashMap;
use std::path::PathBuf;

const L: f64 = 0.0693; // box side [m]
const H: f64 = 0.1134; // box height [m]

fn repo(path: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(path)
}

/// `id → (x, y, z)` from a CSV whose first four columns are id,x,y,z (comment lines start with #);
/// the radius as well when the file has a fifth column.
fn read_csv(path: &PathBuf) -> Vec<(u64, DVec3, f64)> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("id,"))
        .map(|l| {
            let v: Vec<&str> = l.split(',').collect();
            let f = |k: usize| v[k].trim().parse::<f64>().unwrap();
            let r = if v.len() > 4 { f(4) } else { 0.0 };
            (v[0].parse().unwrap(), DVec3::new(f(1), f(2), f(3)), r)
        })
        .collect()
}

/// Runs the benchmark's settled 2,000-ball pack in its box of six planes (stiffnesses `k` and
/// friction `mu`, as the model's linear ones) under `cfg` with gravity turned by 20° towards −x,
/// for 500 steps, and returns (RMS position difference to the other code's `reference`, RMS
/// displacement) [m].
fn tilt_run(cfg: EngineConfig, k_mu: ((f64, f64), f64), reference: &str) -> (f64, f64) {
    tilt_run_clumped(cfg, k_mu, &[], reference)
}

/// The balls of the pack `path` (2600 kg/m³) and where each id starts, with `cfg` given the
/// cross-check's gravity turned by 20° towards −x and its skin of 1.5 mm.
fn tilted(path: &str, cfg: &mut EngineConfig) -> (Balls, HashMap<u64, DVec3>) {
    let mut balls = Balls::new();
    for (id, x, r) in read_csv(&repo(path)) {
        balls.push(id, x, r, 2600.0);
    }
    let start = balls
        .id
        .iter()
        .copied()
        .zip(balls.position.clone())
        .collect();
    let tilt = 20f64.to_radians();
    cfg.gravity = DVec3::new(-9.81 * tilt.sin(), 0.0, -9.81 * tilt.cos());
    cfg.skin = Some(0.0015);
    (balls, start)
}

/// [`tilt_run`] with the balls of each pair of ids in `pairs` joined into a rigid dumbbell.
fn tilt_run_clumped(
    mut cfg: EngineConfig,
    (k, mu): ((f64, f64), f64),
    pairs: &[(u64, u64)],
    reference: &str,
) -> (f64, f64) {
    let (balls, start) = tilted("../../bench/packs/settled2000.csv", &mut cfg);
    let w = |id, p, n| plane(id, p, n, k.0, k.1, mu);
    let walls = vec![
        w(1, DVec3::ZERO, DVec3::X),
        w(2, DVec3::new(L, 0.0, 0.0), -DVec3::X),
        w(3, DVec3::ZERO, DVec3::Y),
        w(4, DVec3::new(0.0, L, 0.0), -DVec3::Y),
        w(5, DVec3::ZERO, DVec3::Z),
        w(6, DVec3::new(0.0, 0.0, H), -DVec3::Z),
    ];
    let index = balls.index_by_id();
    let clumps: Vec<ClumpSpec> = pairs
        .iter()
        .enumerate()
        .map(|(k, (a, b))| ClumpSpec::new(k as u64 + 1, vec![index[a], index[b]]))
        .collect();
    let mut sim = Simulation::with_clumps(cfg, balls, walls, &clumps).unwrap();
    sim.run(500).unwrap();
    against_reference(&sim, reference, |id| start[&id])
}

/// The tilted pack under the linear law with local damping `local_damping`, against Yade.
fn tilt_against_reference(local_damping: f64, reference: &str) -> (f64, f64) {
    let mut cfg = config(2e4, 1e4, 0.6, 1e-5);
    cfg.local_damping = local_damping;
    tilt_run(cfg, ((2e4, 1e4), 0.6), reference)
}

/// The tilted pack under the Hertz law (G = 50 MPa, ν = 0.3, friction `mu` on balls and walls,
/// no damping, the shear springs keeping `shear`), against LIGGGHTS.
fn hertz_tilt_against_liggghts(mu: f64, shear: ShearHistory, reference: &str) -> (f64, f64) {
    let mut cfg = config(0.0, 0.0, mu, 1e-5);
    cfg.contact.stiffness = StiffnessConvention::Hertz {
        shear_modulus: 5e7,
        poisson: 0.3,
        shear_history: shear,
    };
    // The walls' own stiffnesses are not used by the Hertz law.
    tilt_run(cfg, ((0.0, 0.0), mu), reference)
}

#[test]
fn tilted_hertz_pack_follows_liggghts_without_friction() {
    let reference = "tests/data/liggghts-tilt-hertz-frictionless-500.csv";
    let r = hertz_tilt_against_liggghts(0.0, ShearHistory::Force, reference);
    check(r, 7e-5..1.2e-4, 5e-3); // moves ≈ 92 µm; measured 0.20 %
}

#[test]
fn tilted_hertz_pack_follows_liggghts_with_friction() {
    let reference = "tests/data/liggghts-tilt-hertz-500.csv";
    let r = hertz_tilt_against_liggghts(0.6, ShearHistory::Force, reference);
    check(r, 3e-5..5.5e-5, 2e-2); // moves ≈ 42 µm; measured 0.87 % (their shear springs differ)
                                  // With LIGGGHTS's (and EDEM's) shear spring, which keeps the displacement: measured 0.11 %.
    let r = hertz_tilt_against_liggghts(0.6, ShearHistory::Displacement, reference);
    check(r, 3e-5..5.5e-5, 3e-3);
}

/// The dumbbells of the clump cross-check (`validation/peers/make_clumps.py`).
fn clump_pairs() -> Vec<(u64, u64)> {
    let path = repo("tests/data/tilt-clump-pairs.csv");
    let text = std::fs::read_to_string(&path).unwrap();
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("id1"))
        .map(|l| {
            let (a, b) = l.split_once(',').unwrap();
            (a.parse().unwrap(), b.parse().unwrap())
        })
        .collect()
}

#[test]
fn tilted_pack_of_dumbbells_follows_lammps_rigid_bodies() {
    // 961 rigid dumbbells of touching balls and 78 free balls; LAMMPS's fix rigid/small.
    let pairs = clump_pairs();
    assert_eq!(pairs.len(), 961);
    for (mu, reference, moved, tol) in [
        (
            0.6,
            "tests/data/lammps-tilt-clumps-500.csv",
            2e-6..3.5e-6,
            6e-3,
        ),
        (
            0.0,
            "tests/data/lammps-tilt-clumps-frictionless-500.csv",
            7e-5..1.1e-4,
            5e-3,
        ),
    ] {
        let cfg = config(2e4, 1e4, mu, 1e-5);
        let r = tilt_run_clumped(cfg, ((2e4, 1e4), mu), &pairs, reference);
        // Measured: 0.26 % of the motion with friction (the linear law's own 0.2 %: LAMMPS
        // projects the shear spring), 0.20 % without.
        check(r, moved, tol);
    }
}

#[test]
fn tilted_periodic_pack_follows_lammps() {
    let mut cfg = config(2e4, 1e4, 0.6, 1e-5);
    let (balls, start) = tilted("../../bench/packs/periodic2000.csv", &mut cfg);
    cfg.periodic = Some(Periodic {
        x: Some([0.0, L]),
        y: Some([0.0, L]),
        z: None,
        ..Default::default()
    });
    let walls = vec![
        plane(5, DVec3::ZERO, DVec3::Z, 2e4, 1e4, 0.6),
        plane(6, DVec3::new(0.0, 0.0, H), -DVec3::Z, 2e4, 1e4, 0.6),
    ];
    let mut sim = Simulation::new(cfg, balls, walls).unwrap();
    sim.run(500).unwrap();
    let lammps: HashMap<u64, DVec3> = read_csv(&repo("tests/data/lammps-tilt-periodic-500.csv"))
        .into_iter()
        .map(|(id, x, _)| (id, x))
        .collect();
    // Differences to the nearest image: either code may have brought a ball back already.
    let near = |d: DVec3| {
        DVec3::new(
            d.x - L * (d.x / L).round(),
            d.y - L * (d.y / L).round(),
            d.z,
        )
    };
    let b = sim.balls();
    assert_eq!(lammps.len(), b.len());
    let (mut diff, mut disp) = (0.0, 0.0);
    for (id, x) in b.id.iter().zip(&b.position) {
        diff += near(*x - lammps[id]).length_squared();
        disp += near(*x - start[id]).length_squared();
    }
    let n = b.len() as f64;
    // Measured: 0.17 % of the motion.
    check(((diff / n).sqrt(), (disp / n).sqrt()), 2.5e-5..4.5e-5, 3e-3);
    // The pack leans on itself through the faces: 301 active contacts pass through them.
    let through = sim
        .contacts()
        .filter(|(c, _, _)| {
            let d = b.position[c.b as usize] - b.position[c.a as usize];
            c.is_active() && (d.x.abs() > 0.5 * L || d.y.abs() > 0.5 * L)
        })
        .count();
    eprintln!("{through} active contacts through the faces");
    assert!(through > 200, "{through} contacts through the faces");
}

/// (RMS difference of the ball positions to the other code's in `reference`, RMS distance of the
/// balls from where `unmoved` puts them) [m].
fn against_reference(
    sim: &Simulation,
    reference: &str,
    unmoved: impl Fn(u64) -> DVec3,
) -> (f64, f64) {
    let yade: HashMap<u64, DVec3> = read_csv(&repo(reference))
        .into_iter()
        .map(|(id, x, _)| (id, x))
        .collect();
    let b = sim.balls();
    assert_eq!(yade.len(), b.len());
    let (mut diff, mut disp) = (0.0, 0.0);
    for (id, x) in b.id.iter().zip(&b.position) {
        diff += (*x - yade[id]).length_squared();
        disp += (*x - unmoved(*id)).length_squared();
    }
    let n = b.len() as f64;
    ((diff / n).sqrt(), (disp / n).sqrt())
}

/// Asserts that the balls moved by `disp` within `moved` [m] and that their RMS difference to Yade
/// stays below `tol` of it.
fn check((diff, disp): (f64, f64), moved: std::ops::Range<f64>, tol: f64) {
    eprintln!(
        "RMS difference {diff:.3e} m, RMS displacement {disp:.3e} m, ratio {:.2e}",
        diff / disp
    );
    assert!(
        moved.contains(&disp),
        "the balls should move by {moved:?} m, moved {disp:e} m"
    );
    assert!(
        diff < tol * disp,
        "RMS difference {diff:e} m against a displacement of {disp:e} m (allowed: {tol:e} of it)"
    );
}

#[test]
fn tilted_pack_follows_yade_without_damping() {
    let r = tilt_against_reference(0.0, "tests/data/yade-tilt-elastic-500.csv");
    check(r, 4e-6..7e-6, 1.5e-3); // moves ≈ 5.6 µm
}

#[test]
fn tilted_pack_follows_yade_with_local_damping() {
    let r = tilt_against_reference(0.7, "tests/data/yade-tilt-local_damping-500.csv");
    check(r, 1.5e-6..3.5e-6, 1.5e-2); // moves ≈ 2.4 µm
}

/// Runs the bonded pack (a shear wave, and a rigid spin `omega` about z through the centre of
/// mass) for 500 steps and returns (RMS position difference to Yade, RMS displacement from the
/// rigid spin of the initial positions) [m].
fn bonded_against_reference(omega: f64, reference: &str) -> (f64, f64) {
    let pack = read_csv(&repo("../../bench/packs/settled2000.csv"));
    let n = pack.len() as f64;
    let c = pack.iter().fold(DVec3::ZERO, |s, (_, x, _)| s + *x) / n;
    let mut balls = Balls::new();
    for (id, x, r) in &pack {
        balls.push(*id, *x, *r, 2600.0);
        let wave = 0.01 * (2.0 * std::f64::consts::PI * x.z / H).sin();
        *balls.velocity.last_mut().unwrap() =
            DVec3::new(-omega * (x.y - c.y) + wave, omega * (x.x - c.x), 0.0);
        *balls.angular_velocity.last_mut().unwrap() = DVec3::new(0.0, 0.0, omega);
    }
    let mut cfg = config(0.0, 0.0, 0.0, 1e-5);
    cfg.skin = Some(0.0015);
    cfg.detection_margin = 1e-4;
    cfg.bond = Some(bond_model(1.0, 7e8, 3.5e8, 1e12, 1e12, 1.0));
    let mut sim = Simulation::new(cfg, balls, vec![]).unwrap();
    assert_eq!(sim.install_bonds(1e-4).unwrap(), 5370);
    sim.run(500).unwrap();
    let start: HashMap<u64, DVec3> = pack.iter().map(|(id, x, _)| (*id, *x)).collect();
    let (cos, sin) = ((omega * 500.0 * 1e-5).cos(), (omega * 500.0 * 1e-5).sin());
    against_reference(&sim, reference, |id| {
        let r = start[&id] - c;
        c + DVec3::new(cos * r.x - sin * r.y, sin * r.x + cos * r.y, r.z)
    })
}

#[test]
fn bonded_pack_follows_yade() {
    let r = bonded_against_reference(0.0, "tests/data/yade-bonded-wave-500.csv");
    check(r, 2e-5..3e-5, 3e-3); // the wave moves the balls ≈ 23 µm
}

#[test]
fn spinning_bonded_pack_follows_yade() {
    let r = bonded_against_reference(20.0, "tests/data/yade-bonded-spin-500.csv");
    check(r, 2e-5..3e-5, 1.5e-2); // ≈ 24 µm off the rigid spin
}

#[test]
fn sheared_periodic_cell_follows_lammps_stresses() {
    let (lx, ly, lz) = (
        0.011299119199144805,
        0.011627167944465975,
        0.010985786196533155,
    );
    let mut cfg = config(1e5, 5e4, 0.5, 1e-6);
    cfg.periodic = Some(Periodic {
        x: Some([0.0, lx]),
        y: Some([0.0, ly]),
        z: Some([0.0, lz]),
        shear: Some(CellShear {
            flow: Axis::X,
            gradient: Axis::Z,
            rate: 2.0,
            offset: 0.0,
        }),
        ..Default::default()
    });
    let mut balls = Balls::new();
    for (id, x, r) in read_csv(&repo("../../validation/peers/sheared216.csv")) {
        balls.push(id, x, r, 2600.0);
    }
    let mut sim = Simulation::new(cfg, balls, vec![]).unwrap();
    // LAMMPS (29 Sep 2021): step, tilt xz [m], p_zz, p_xz [Pa] (virial, compression +).
    for (steps, tilt, pzz, pxz) in [
        (500, 1.0985786e-05, 49879.173, -10574.996),
        (4500, 1.0985786e-04, 71795.1, -32309.534),
    ] {
        sim.run(steps).unwrap();
        let s = sim.cell_stress().unwrap();
        let offset = sim.state.config.periodic.unwrap().shear.unwrap().offset;
        eprintln!(
            "step {}: offset {offset:.8e} m against {tilt:e}; σ_zz {:.1} against {pzz}, σ_xz {:.1} against {pxz} Pa",
            sim.step_count(),
            s.z_axis.z,
            s.z_axis.x
        );
        // (LAMMPS prints the tilt to 8 digits.)
        assert!((offset / tilt - 1.0).abs() < 1e-7, "{offset} vs {tilt}");
        // Measured: σ_xz 0.25 % and 0.11 % off, σ_zz 0.01 % and 0.12 %.
        assert!(
            (s.z_axis.x / pxz - 1.0).abs() < 5e-3,
            "σ_xz {} vs {pxz}",
            s.z_axis.x
        );
        assert!(
            (s.z_axis.z / pzz - 1.0).abs() < 5e-3,
            "σ_zz {} vs {pzz}",
            s.z_axis.z
        );
    }
}
