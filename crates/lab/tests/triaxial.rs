//! Triaxial test: FCC array strength (physics.md §8.6), servo accuracy, bond-strength sign test
//! (§8 "qualitative trends"), envelope fit wiring and configuration validation.

use glam::DVec3;
use soildem_engine::{Balls, EngineConfig, Simulation, FIX_ROTATION};
use soildem_lab::measure::porosity;
use soildem_lab::observer::Silent;
use soildem_lab::rig::{box_walls, BoxWalls};
use soildem_lab::specimen::{Specimen, SpecimenReport};
use soildem_lab::stress::{ball_forces, specimen_stress, sphere_stress};
use soildem_lab::triaxial::{
    generate_triaxial_specimen, run_triaxial_test, triaxial_envelope_fit, BondTiming, PostPeakStop,
    TriaxialConfig, TriaxialResult,
};
use soildem_lab::triaxial_rig::{
    strains, CellState, ServoSettings, TriaxialRig, LATERAL_WALLS, WALL_Y_MINUS, WALL_Y_PLUS,
};
use std::sync::OnceLock;

/// A small version of the default test: 0.25 × 0.25 × 0.5 m (about 380 balls of 20–26 mm), the
/// Table 1 material, loaded to 4 % axial strain.
fn small_config() -> TriaxialConfig {
    TriaxialConfig {
        size: DVec3::new(0.25, 0.25, 0.5),
        final_axial_strain: 0.04,
        ..TriaxialConfig::default()
    }
}

fn small_specimen() -> &'static Specimen {
    static S: OnceLock<Specimen> = OnceLock::new();
    S.get_or_init(|| generate_triaxial_specimen(&small_config(), &mut |_| {}).expect("generation"))
}

/// The default bonded test of the small specimen at σ₃ = 54.1 kPa (shared by two tests).
fn small_bonded_result() -> &'static TriaxialResult {
    static R: OnceLock<TriaxialResult> = OnceLock::new();
    R.get_or_init(|| {
        run_triaxial_test(small_specimen(), &small_config(), 54.1e3, &mut Silent).expect("test")
    })
}

/// Face-centred cubic array of `cells`³ unit cells of balls of radius `r` [m], cube axes along x, y,
/// z, in the box [0, cells·a + 2r]³ (a = 2√2 r) so that the outer layers touch the walls.
fn fcc_specimen(cells: usize, r: f64, density: f64) -> Specimen {
    let a = 2.0 * 2f64.sqrt() * r;
    let mut positions = Vec::new();
    for i in 0..=2 * cells {
        for j in 0..=2 * cells {
            for k in 0..=2 * cells {
                if (i + j + k) % 2 == 0 {
                    positions.push(
                        DVec3::new(i as f64, j as f64, k as f64) * (0.5 * a) + DVec3::splat(r),
                    );
                }
            }
        }
    }
    crystal(
        positions,
        DVec3::splat(cells as f64 * a + 2.0 * r),
        r,
        density,
    )
}

/// A specimen of equal balls of radius `r` [m] at `positions` in the box [0, size].
fn crystal(positions: Vec<DVec3>, size: DVec3, r: f64, density: f64) -> Specimen {
    let n = positions.len();
    Specimen {
        size,
        density,
        ids: (1..=n as u64).collect(),
        radii: vec![r; n],
        positions,
        report: SpecimenReport {
            balls: n,
            method: "fcc".into(),
            ..SpecimenReport::default()
        },
    }
}

/// Material, walls and loading of the FCC array-strength tests: f = 0.3, rigid limit
/// k_n/(σ₃·2r) = 5e4 (contact overlaps ~1e-5 r), frictionless walls, no bonds, true masses.
fn fcc_config(f: f64) -> TriaxialConfig {
    let mut cfg = TriaxialConfig::default();
    let m = &mut cfg.material;
    m.density = 2650.0;
    m.contact.kn = 1.0e8;
    m.contact.ks = 1.0e8;
    m.contact.friction = f;
    m.wall.friction = 0.0;
    cfg.bonding = BondTiming::None;
    cfg.density_scaling = false; // automatic Δt ≈ 1.5e-6 s
    cfg.servo.max_velocity = 0.01;
    cfg.consolidation.max_steps = 5_000;
    cfg.consolidation.check_interval = 50;
    // ε̇_a ≈ 6e-3 1/s: about 1e-8 strain per step, I ≈ 2e-5.
    cfg.platen_velocity = 3.0e-4;
    cfg.final_axial_strain = 3.0e-4;
    cfg.output_interval = 5.0e-6;
    cfg
}

/// The diagonal of the mean stress tensor of a model from its contacts (Love–Weber, compression
/// positive): σ_ii = (1/V)[Σ_ball–ball L_i F_i + Σ_ball–wall (x_p − x_C)_i f_i], with L = x_B − x_A
/// and F the force of A on B, f the force of the wall on the ball [Pa].
fn contact_stress(sim: &Simulation, volume: f64) -> (f64, f64, f64) {
    let b = sim.balls();
    let s = specimen_stress(volume, &b.position, &b.radius, &ball_forces(sim)).unwrap();
    (s.x_axis.x, s.y_axis.y, s.z_axis.z)
}

/// The mean stress in a measurement sphere of radius `rs` [m] at the centre of the cell, with the
/// porosity `n` (or the sphere's measured one): (σ_xx, σ_yy, σ_zz) [Pa].
fn sphere_stress_at_centre(sim: &Simulation, rs: f64, n: Option<f64>) -> (f64, f64, f64) {
    let b = sim.balls();
    let w = sim.walls();
    let centre = DVec3::new(
        0.5 * (w[0].shape.origin().x + w[1].shape.origin().x),
        0.5 * (w[2].shape.origin().y + w[3].shape.origin().y),
        0.5 * (w[4].shape.origin().z + w[5].shape.origin().z),
    );
    let n = n.unwrap_or_else(|| porosity(centre, rs, &b.position, &b.radius).unwrap());
    let s = sphere_stress(centre, rs, n, &b.position, &b.radius, &ball_forces(sim))
        .unwrap()
        .unwrap();
    (s.x_axis.x, s.y_axis.y, s.z_axis.z)
}

/// Thornton (1979) / ITC ArrayStrength: rigid equal balls in FCC order with friction f, loaded
/// axisymmetrically along a cube axis, fail at σ_zz/σ_xx = 2(1 + f)/(1 − f) = 3.714 for f = 0.3 (the
/// inclined contacts slide, the contacts in the xy planes open). The derivation assumes an infinite
/// array, where symmetry forbids rotations; here the array is built directly with its ball spins
/// fixed and driven with the rig's servo and loading functions.
/// The FCC array of 3 × 3 × 3 cells (r = 1 cm, spins fixed) in the cell, consolidated to σ₃ with
/// the rig's servo: the rig and the consolidated state.
fn consolidated_fcc(cfg: &TriaxialConfig, sigma3: f64) -> (TriaxialRig, CellState) {
    let spec = fcc_specimen(3, 0.01, 2650.0);
    assert_eq!(spec.radii.len(), 4 * 4 * 4 + 3 * 3 * 3 * 4); // (n+1)³ corners + 3n²(n+1) face centres
    consolidated_array(&spec, cfg, sigma3)
}

/// The array `spec` (equal balls, spins fixed) in the cell, consolidated to σ₃ with the rig's
/// servo: the rig and the consolidated state.
fn consolidated_array(
    spec: &Specimen,
    cfg: &TriaxialConfig,
    sigma3: f64,
) -> (TriaxialRig, CellState) {
    let r = spec.radii[0];
    let m = &cfg.material;
    let mut balls = Balls::new();
    for i in 0..spec.radii.len() {
        let k = balls.push(spec.ids[i], spec.positions[i], r, m.density);
        balls.fixity[k] = FIX_ROTATION;
    }
    let walls = box_walls(spec.size, m.contact.kn, m.contact.ks, 0.0, BoxWalls::Closed);
    let engine = EngineConfig {
        contact: m.linear_model(),
        track_energy: false,
        ..EngineConfig::default()
    };
    let mut sim = Simulation::new(engine, balls, walls).unwrap();
    sim.step().unwrap();
    sim.refresh().unwrap(); // the timestep with the contacts active
    let servo = ServoSettings {
        gain_factor: cfg.servo.gain_factor,
        max_velocity: cfg.servo.max_velocity,
        area_interval: cfg.servo.area_interval,
    };
    let mut rig = TriaxialRig::new(sim, servo).unwrap();
    let c = &cfg.consolidation;
    let out = rig
        .consolidate(
            sigma3,
            c.tolerance,
            c.equilibrium_ratio,
            c.check_interval,
            c.max_steps,
            &mut |_| {},
        )
        .unwrap();
    assert!(out.converged, "{out:?}");
    let start = rig.cell();
    (rig, start)
}

#[test]
fn fcc_array_strength_ratio() {
    let (f, sigma3) = (0.3, 1.0e5);
    let theory = 2.0 * (1.0 + f) / (1.0 - f);
    let cfg = fcc_config(f);
    let (mut rig, start) = consolidated_fcc(&cfg, sigma3);
    // The wall stresses (force over the face area of the current separations, physics.md §4.4)
    // against the specimen's own mean stress from its contacts, Love–Weber (1/V)Σ L ⊗ F: in
    // equilibrium the two are the same tensor, whatever area formula the rig might get wrong.
    let (sxx, syy, szz) = contact_stress(&rig.sim, start.lx * start.ly * start.h);
    eprintln!(
        "consolidated: walls σ = ({:.1}, {:.1}, {:.1}) Pa, contacts ({sxx:.1}, {syy:.1}, {szz:.1}) Pa",
        start.sigma_xx, start.sigma_yy, start.sigma_zz
    );
    for (w, c) in [
        (start.sigma_xx, sxx),
        (start.sigma_yy, syy),
        (start.sigma_zz, szz),
    ] {
        // Measured 4e-5 of σ₃ (the consolidation stops at an unbalanced-force ratio, not at rest).
        assert!(
            (w - c).abs() < 1e-4 * sigma3,
            "walls {w} Pa, contacts {c} Pa"
        );
    }
    rig.start_axial_loading(cfg.platen_velocity, sigma3)
        .unwrap();
    let steps =
        (cfg.final_axial_strain * start.h / (2.0 * cfg.platen_velocity * rig.sim.dt())) as u64;
    let (mut peak, mut last, mut worst_servo) = (0.0f64, 0.0, 0.0f64);
    for _ in 0..60 {
        rig.run(steps / 60).unwrap();
        let now = rig.cell();
        last = now.sigma_zz / now.sigma_lateral();
        peak = peak.max(last);
        worst_servo = worst_servo.max(now.max_error(&LATERAL_WALLS, sigma3));
    }
    let end = rig.cell();
    let (sxx, _, szz) = contact_stress(&rig.sim, end.lx * end.ly * end.h);
    eprintln!(
        "loaded: walls σ_xx {:.1}, σ_zz {:.1} Pa; contacts {sxx:.1}, {szz:.1} Pa",
        end.sigma_xx, end.sigma_zz
    );
    assert!(
        (end.sigma_xx - sxx).abs() < 1e-5 * end.sigma_xx,
        "σ_xx walls {} contacts {sxx}",
        end.sigma_xx
    );
    assert!(
        (end.sigma_zz - szz).abs() < 1e-5 * end.sigma_zz,
        "σ_zz walls {} contacts {szz}",
        end.sigma_zz
    );
    // A measurement sphere at the centre (R_S = 3r, 14 balls) with the crystal's porosity: the
    // interior of a finite array carries more stress than the walls' average (the layers at the
    // walls are sparser: measured 1.30 ×), but the same ratio σ_zz/σ_xx, σ_xx = σ_yy, and the
    // same tensor on every sphere that holds whole shells of neighbours.
    let n = 1.0 - std::f64::consts::PI / (3.0 * 2f64.sqrt());
    let (mx, my, mz) = sphere_stress_at_centre(&rig.sim, 0.03, Some(n));
    eprintln!(
        "measurement sphere: σ = ({mx:.1}, {my:.1}, {mz:.1}) Pa, σ_zz/σ_xx {:.5} (walls {:.5})",
        mz / mx,
        end.sigma_zz / end.sigma_xx
    );
    // Measured 1.1e-4 (the walls' ratio includes the sparser layers at the walls).
    assert!((mz / mx / (end.sigma_zz / end.sigma_xx) - 1.0).abs() < 3e-4);
    assert!((mx / my - 1.0).abs() < 1e-7, "{mx} {my}"); // measured 7e-9
    assert!(mx > end.sigma_xx && mx < 1.4 * end.sigma_xx);
    let eps = strains(&start, &rig.cell()).axial;
    let err = peak / theory - 1.0;
    eprintln!(
        "FCC 3x3x3 cells, spins fixed: peak sigma_zz/sigma_xx = {peak:.4} (end {last:.4}, eps_a {eps:.1e}); theory \
         {theory:.4}; error {:+.2} %; lateral servo error {:.2} %",
        100.0 * err,
        100.0 * worst_servo
    );
    assert!(err.abs() < 0.005, "peak ratio {peak} vs {theory}");
    assert!((last / theory - 1.0).abs() < 0.005, "plateau {last}");
    assert!(worst_servo < 0.01);
}

/// The same array through the whole test (`run_triaxial_test`), spins free. The outer layers have
/// neighbours on one side only, so their contact friction leaves a net moment and they roll; the
/// ratio falls short of the infinite-array value by the boundary layer's share (measured −4.8 % for
/// 3 cells; −7.8 %, −3.2 %, −1.8 % at the peak for 2, 4, 6 cells).
#[test]
fn fcc_array_strength_full_rig() {
    let (f, sigma3) = (0.3, 1.0e5);
    let theory = 2.0 * (1.0 + f) / (1.0 - f);
    let mut cfg = fcc_config(f);
    // Also exercises the post-peak stop: q falls by ~1 % after the peak (the outer layers roll).
    cfg.stop_after_peak = Some(PostPeakStop {
        drop: 0.003,
        extra_strain: 2e-5,
    });
    let spec = fcc_specimen(3, 0.01, 2650.0);
    cfg.size = spec.size;
    let res = run_triaxial_test(&spec, &cfg, sigma3, &mut Silent).unwrap();
    assert!(res.consolidation.converged, "{:?}", res.consolidation);
    let (i, peak) = res
        .history
        .iter()
        .enumerate()
        .map(|(i, h)| (i, h.sigma1 / h.sigma3))
        .fold((0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
    let err = peak / theory - 1.0;
    eprintln!(
        "FCC 3x3x3 cells, spins free, full rig: peak sigma_zz/sigma_xx = {peak:.4} at eps_a = {:.1e}; theory \
         {theory:.4}; error {:+.2} %; servo error {:.2} %; I = {:.1e}",
        res.history[i].axial_strain,
        100.0 * err,
        100.0 * res.max_servo_error,
        res.inertial_number
    );
    assert!(err < 0.0 && err > -0.07, "peak ratio {peak} vs {theory}");
    assert!(res.max_servo_error < 0.01);
    let end = res.history.last().unwrap().axial_strain;
    assert!(
        end > res.peak_axial_strain + 2e-5 && end < 0.5 * cfg.final_axial_strain,
        "stopped at {end}"
    );
}

/// Bonding after the isotropic consolidation: no cracks before loading, and more bonds than on the
/// looser generated pack (the consolidation closes gaps).
#[test]
fn bonds_after_consolidation() {
    let mut cfg = small_config();
    cfg.bonding = BondTiming::AfterConsolidation;
    cfg.final_axial_strain = 0.01;
    let res = run_triaxial_test(small_specimen(), &cfg, 54.1e3, &mut Silent).unwrap();
    let before = small_bonded_result();
    eprintln!(
        "bond timing: {} bonds after consolidation vs {} before; q at 1 % {:.0} vs {:.0} Pa",
        res.bonds_installed,
        before.bonds_installed,
        res.history.last().unwrap().deviator,
        before.history[10].deviator
    );
    assert_eq!(res.consolidation.cracks, 0);
    assert_eq!(res.history[0].intact_bonds, res.bonds_installed);
    assert!(res.bonds_installed > before.bonds_installed);
    assert!(res
        .assumptions
        .iter()
        .any(|a| a.contains("after the isotropic consolidation")));
}

/// The four lateral walls hold σ₃ during axial loading.
#[test]
fn servo_holds_confinement() {
    let res = small_bonded_result();
    let sigma3 = 54.1e3;
    assert!(res.consolidation.converged, "{:?}", res.consolidation);
    assert!(res.consolidation.stress_error < 0.005);
    let worst_mean = res
        .history
        .iter()
        .map(|h| (h.sigma3 / sigma3 - 1.0).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "servo: {} balls, {} records; worst wall error {:.3} %, worst mean-lateral error {:.3} %; q_peak {:.0} Pa \
         at eps_a {:.4}; E50 {:?}; nu {:?}; cracks {}; consolidation {} steps; I = {:.2e}",
        res.specimen.balls,
        res.history.len(),
        100.0 * res.max_servo_error,
        100.0 * worst_mean,
        res.peak_deviator,
        res.peak_axial_strain,
        res.e50,
        res.poisson_ratio,
        res.cracks,
        res.consolidation.steps,
        res.inertial_number
    );
    assert!(res.max_servo_error < 0.01, "{}", res.max_servo_error);
    assert!(worst_mean < 0.01);
    // The curve: ε_a reaches the end in steps of about 0.1 %, q rises, the moduli exist.
    let last = res.history.last().unwrap();
    assert!(
        (last.axial_strain - 0.04).abs() < 2e-3,
        "{}",
        last.axial_strain
    );
    assert!(res.history.len() >= 40);
    assert!(res.peak_deviator > 0.0 && res.e50.unwrap() > 0.0 && res.e0.unwrap() > 0.0);
    assert!(res.inertial_number < 1e-3);
    assert!(res.assumptions.iter().any(|a| a.starts_with("geometry")));
    assert!(res
        .assumptions
        .iter()
        .any(|a| a.starts_with("platen velocity")));
    let json = serde_json::to_string(res).unwrap();
    assert!(json.contains("\"peak_deviator\""));
}

/// Bonds of Table 1 strength make the specimen stronger than bonds of zero strength (which all
/// break on the first step and leave a frictional pack).
#[test]
fn stronger_bonds_raise_peak_deviator() {
    let bonded = small_bonded_result();
    let mut cfg = small_config();
    cfg.material.bond.normal_strength = 0.0;
    cfg.material.bond.shear_strength = 0.0;
    let weak = run_triaxial_test(small_specimen(), &cfg, 54.1e3, &mut Silent).unwrap();
    eprintln!(
        "bonds: q_peak {:.0} Pa (Table 1 strength, {} bonds, {} cracks) vs {:.0} Pa (zero strength, {} cracks)",
        bonded.peak_deviator, bonded.bonds_installed, bonded.cracks, weak.peak_deviator, weak.cracks
    );
    assert!(weak.bonds_installed > 0);
    assert_eq!(weak.cracks, weak.bonds_installed as u64);
    assert_eq!(weak.history.last().unwrap().intact_bonds, 0);
    assert!(bonded.cracks < bonded.bonds_installed as u64);
    assert!(bonded.peak_deviator > 1.2 * weak.peak_deviator);
}

/// Rolling resistance (`material.contact.rolling_friction`) stiffens a frictional pack against
/// the rolling of its grains: the same specimen, its bonds of zero strength, carries a higher
/// deviator at 4 % strain with μ_r = 0.3 than without (measured: 26.8 against 25.6 kPa, the
/// same to 1e-4 with μ_r = 1: to this strain the rolling springs stiffen the pack without
/// reaching their cap).
#[test]
fn rolling_resistance_raises_the_peak_deviator() {
    let mut cfg = small_config();
    cfg.material.bond.normal_strength = 0.0;
    cfg.material.bond.shear_strength = 0.0;
    let free = run_triaxial_test(small_specimen(), &cfg, 54.1e3, &mut Silent).unwrap();
    cfg.material.contact.rolling_friction = 0.3;
    let held = run_triaxial_test(small_specimen(), &cfg, 54.1e3, &mut Silent).unwrap();
    eprintln!(
        "rolling friction: q_peak {:.0} Pa with mu_r = 0.3 against {:.0} Pa without",
        held.peak_deviator, free.peak_deviator
    );
    assert!(held.peak_deviator > 1.02 * free.peak_deviator);
}

/// The s–t envelope through synthetic circles with known c and φ recovers them.
#[test]
fn envelope_fit_recovers_c_phi() {
    let (c, phi) = (8.0e3_f64, 30f64.to_radians());
    let base = small_bonded_result().clone();
    let results: Vec<TriaxialResult> = [48.7e3, 54.1e3, 66.7e3, 79.4e3]
        .iter()
        .map(|&s3| {
            // σ₁ = N σ₃ + 2c√N with N = (1 + sin φ)/(1 − sin φ).
            let n = (1.0 + phi.sin()) / (1.0 - phi.sin());
            let mut r = base.clone();
            r.confining_stress = s3;
            r.peak_deviator = n * s3 + 2.0 * c * n.sqrt() - s3;
            r
        })
        .collect();
    let env = triaxial_envelope_fit(&results).unwrap();
    assert!(
        (env.fit.cohesion - c).abs() < 1e-6 * c,
        "{}",
        env.fit.cohesion
    );
    assert!((env.fit.friction_angle_deg - 30.0).abs() < 1e-9);
    assert_eq!(env.pair_tangents.len(), 3);
    let err = triaxial_envelope_fit(&results[..1])
        .unwrap_err()
        .to_string();
    assert!(err.contains("triaxial envelope"), "{err}");
}

#[test]
fn config_defaults_are_table_1() {
    let cfg = TriaxialConfig::default();
    cfg.validate().unwrap();
    assert_eq!(cfg.size, DVec3::new(0.5, 0.5, 1.0));
    assert_eq!(cfg.confining_stresses, vec![48.7e3, 54.1e3, 66.7e3, 79.4e3]);
    assert_eq!(
        (cfg.specimen.radius_min, cfg.specimen.radius_max),
        (0.020, 0.026)
    );
    assert_eq!(cfg.specimen.porosity, 0.3736);
    assert_eq!(cfg.specimen.min_coordination, 3);
    let m = &cfg.material;
    assert_eq!(
        (m.contact.kn, m.contact.ks, m.contact.friction),
        (3.14e4, 1.57e4, 0.6)
    );
    assert_eq!(
        (m.bond.radius_multiplier, m.bond.kn, m.bond.ks),
        (1.0, 5e6, 2.5e6)
    );
    assert_eq!((m.bond.normal_strength, m.bond.shear_strength), (2e4, 1e4));
    assert!((m.density * (1.0 - 0.3736) - 1850.0).abs() < 1e-9);
    assert!((2.0 * cfg.platen_velocity / cfg.size.z - 5e-3).abs() < 1e-15);
    // Round trip.
    let json = serde_json::to_string(&cfg).unwrap();
    let back: TriaxialConfig = serde_json::from_str(&json).unwrap();
    assert_eq!(back, cfg);
}

#[test]
fn config_validation_names_the_key() {
    // Unknown keys, at the top and inside the nested tables.
    let e = serde_json::from_str::<TriaxialConfig>(r#"{"platen_speed": 1e-3}"#)
        .unwrap_err()
        .to_string();
    assert!(e.contains("platen_speed"), "{e}");
    let e = serde_json::from_str::<TriaxialConfig>(r#"{"specimen": {"radius": 0.02}}"#)
        .unwrap_err()
        .to_string();
    assert!(e.contains("radius") && e.contains("specimen"), "{e}");
    let e = serde_json::from_str::<TriaxialConfig>(r#"{"servo": {"gain": 0.5}}"#)
        .unwrap_err()
        .to_string();
    assert!(e.contains("gain"), "{e}");
    // A partial nested table keeps the triaxial defaults, not the direct-shear ones.
    let cfg: TriaxialConfig = serde_json::from_str(
        r#"{"material": {"bond": {"radius_multiplier": 0.5}}, "specimen": {"seed": 7}}"#,
    )
    .unwrap();
    assert_eq!(cfg.material.bond.radius_multiplier, 0.5);
    assert_eq!(cfg.material.bond.kn, 5e6);
    assert_eq!(cfg.material.contact.kn, 3.14e4);
    assert_eq!((cfg.specimen.seed, cfg.specimen.radius_min), (7, 0.020));
    // Out-of-range values.
    let check = |json: &str, key: &str| {
        let cfg: TriaxialConfig = serde_json::from_str(json).unwrap();
        let e = cfg.validate().unwrap_err().to_string();
        assert!(e.contains(key), "{json}: {e}");
    };
    check(r#"{"timestep": 1.0}"#, "triaxial.timestep");
    check(
        r#"{"confining_stresses": [50000.0, 50000.4]}"#,
        "triaxial.confining_stresses",
    );
    check(
        r#"{"final_axial_strain": 1.5}"#,
        "triaxial.final_axial_strain",
    );
    check(
        r#"{"confining_stresses": [48.7e3, -1.0]}"#,
        "triaxial.confining_stresses",
    );
    check(
        r#"{"servo": {"gain_factor": 2.0}}"#,
        "triaxial.servo.gain_factor",
    );
    check(r#"{"output_interval": 0.0}"#, "triaxial.output_interval");
    check(r#"{"timestep": -1e-3}"#, "triaxial.timestep");
    check(
        r#"{"stop_after_peak": {"drop": 1.5, "extra_strain": 0.01}}"#,
        "triaxial.stop_after_peak.drop",
    );
    check(r#"{"specimen": {"porosity": 0.95}}"#, "specimen.porosity");
    // Runs past the 1e12 steps a run may take.
    check(
        r#"{"platen_velocity": 1e-300}"#,
        "triaxial.platen_velocity`: 1e-300",
    );
    check(
        r#"{"timestep": 1e-300}"#,
        "with Δt = 1.0000e-300 s (`triaxial.timestep`)",
    );
    check(
        r#"{"consolidation": {"max_steps": 2000000000000}}"#,
        "triaxial.consolidation.max_steps`: 2000000000000 (allowed: 1 to 1e12 steps)",
    );
    check(
        r#"{"specimen": {"max_steps": 2000000000000}}"#,
        "specimen.max_steps`: 2000000000000.0 (allowed: 1 to 1e12)",
    );
    check(
        r#"{"material": {"contact": {"friction": -0.1}}}"#,
        "material.contact.friction",
    );
    // A TOML `inf` or `nan` in a nested table reaches the range check, which names it (a JSON
    // value could not hold it: the overlay once turned it into a null, "invalid type: null").
    for (toml_text, key, value) in [
        (
            "[material.contact]\nfriction = inf",
            "material.contact.friction",
            "inf",
        ),
        ("[specimen]\nporosity = nan", "specimen.porosity", "NaN"),
    ] {
        let cfg: TriaxialConfig = toml::from_str(toml_text).unwrap();
        let e = cfg.validate().unwrap_err().to_string();
        assert!(e.contains(key) && e.contains(value), "{toml_text}: {e}");
    }
    // A JSON null (an option set to none, as run.json writes it) still reads as none.
    let cfg: TriaxialConfig =
        serde_json::from_str(r#"{"material": {"wall": {"kn": null, "friction": 0.1}}}"#).unwrap();
    assert_eq!(
        (cfg.material.wall.kn, cfg.material.wall.friction),
        (None, 0.1)
    );
    // A box too large for any machine is refused before memory is taken, naming the box and the
    // ball count it would need (it used to abort in the allocator).
    let huge = TriaxialConfig {
        size: DVec3::new(0.5, 1e8, 0.5),
        ..TriaxialConfig::default()
    };
    let e = generate_triaxial_specimen(&huge, &mut |_| {})
        .unwrap_err()
        .to_string();
    assert!(e.contains("specimen box") && e.contains("at most"), "{e}");
    // Bad arguments of the run itself are errors, not panics.
    let spec = fcc_specimen(1, 0.01, 2650.0);
    let e = run_triaxial_test(&spec, &TriaxialConfig::default(), -5.0, &mut Silent)
        .unwrap_err()
        .to_string();
    assert!(e.contains("confining_stress"), "{e}");
    let empty = Specimen {
        ids: vec![],
        positions: vec![],
        radii: vec![],
        ..spec
    };
    let e = run_triaxial_test(&empty, &TriaxialConfig::default(), 5e4, &mut Silent)
        .unwrap_err()
        .to_string();
    assert!(e.contains("specimen"), "{e}");
}

/// The FCC array seen along a face diagonal: square layers of spacing 2r along x and y, stacked
/// √2·r apart with every other layer offset by (r, r) (the cube axes are z and the diagonals
/// (x ± y)/√2). `nx` × `ny` balls in the even layers, `nz` layers, in the box that the even layers
/// touch.
fn fcc_diagonal_specimen(nx: usize, ny: usize, nz: usize, r: f64, density: f64) -> Specimen {
    let mut positions = Vec::new();
    for k in 0..nz {
        let odd = k % 2 == 1;
        let (mx, my) = if odd { (nx - 1, ny - 1) } else { (nx, ny) };
        for i in 0..mx {
            for j in 0..my {
                let off = if odd { 2.0 * r } else { r };
                positions.push(DVec3::new(
                    off + 2.0 * r * i as f64,
                    off + 2.0 * r * j as f64,
                    r + 2f64.sqrt() * r * k as f64,
                ));
            }
        }
    }
    let size = DVec3::new(
        2.0 * r * nx as f64,
        2.0 * r * ny as f64,
        2.0 * r + 2f64.sqrt() * r * (nz - 1) as f64,
    );
    crystal(positions, size, r, density)
}

/// Thornton (1979) / ITC ArrayStrength, plane strain (physics.md §8 item 6): with ε_yy = 0 the
/// failure mechanism of the strain-increment tensor diag(2, 0, −1) opens the contacts along x and
/// slides the inclined ones only if the array's cube axes are z and (x ± y)/√2 (with cube axes
/// along x and y the (0, ±1, ±1) contacts would have to shorten and the array locks), and the mean
/// stress of a typical interior ball is then σ_zz/σ_xx = 2(√3 + √2f)/(√3 − 2√2f) = 4.881 and
/// σ_yy/σ_xx = √3/(√3 − 2√2f) = 1.960 for f = 0.3. The y walls stand still, the x walls hold σ₃,
/// the platens approach; spins fixed, as in the axisymmetric test.
#[test]
fn fcc_array_plane_strain_strength() {
    let (f, sigma3) = (0.3, 1.0e5);
    let zz = 2.0 * (3f64.sqrt() + 2f64.sqrt() * f) / (3f64.sqrt() - 2.0 * 2f64.sqrt() * f);
    let yy = 3f64.sqrt() / (3f64.sqrt() - 2.0 * 2f64.sqrt() * f);
    let cfg = fcc_config(f);
    let spec = fcc_diagonal_specimen(8, 8, 12, 0.01, 2650.0);
    let (mut rig, start) = consolidated_array(&spec, &cfg, sigma3);
    rig.start_axial_loading(cfg.platen_velocity, sigma3)
        .unwrap();
    for k in [WALL_Y_MINUS, WALL_Y_PLUS] {
        let w = &mut rig.sim.walls_mut()[k];
        w.servo = None;
        w.velocity = DVec3::ZERO;
    }
    let steps =
        (cfg.final_axial_strain * start.h / (2.0 * cfg.platen_velocity * rig.sim.dt())) as u64;
    let (mut peak, mut last) = (0.0f64, 0.0);
    for _ in 0..60 {
        rig.run(steps / 60).unwrap();
        let now = rig.cell();
        last = now.sigma_zz / now.sigma_xx;
        peak = peak.max(last);
    }
    // A typical interior ball: the measurement sphere of R_S = 3.5r at the centre, with the
    // crystal's porosity (the theory is the stress of one ball of an infinite array).
    let n = 1.0 - std::f64::consts::PI / (3.0 * 2f64.sqrt());
    let (mx, my, mz) = sphere_stress_at_centre(&rig.sim, 0.035, Some(n));
    eprintln!(
        "FCC plane strain, 8 x 8 x 12: interior σ_zz/σ_xx {:.4} (theory {zz:.4}), σ_yy/σ_xx {:.4} \
         (theory {yy:.4}); walls' peak σ_zz/σ_xx {peak:.4}, end {last:.4}",
        mz / mx,
        my / mx
    );
    // Measured −0.27 % and +0.3 % (+0.0 to +1.2 % for R_S from 2.5r to 4.5r).
    assert!((mz / mx / zz - 1.0).abs() < 5e-3, "σ_zz/σ_xx {}", mz / mx);
    assert!((my / mx / yy - 1.0).abs() < 2e-2, "σ_yy/σ_xx {}", my / mx);
    // The walls see the interior through sparser layers at the walls: measured −1.4 % (−2.1 % for
    // 6 × 6 × 9 balls, −1.1 % for 10 × 10 × 15). The array fails: the ratio stays at its peak.
    assert!(peak / zz > 0.975 && peak / zz < 1.0, "walls {peak}");
    assert!((last / peak - 1.0).abs() < 1e-3, "end {last} peak {peak}");
}
