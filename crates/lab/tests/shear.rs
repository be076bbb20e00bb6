//! Direct shear box: servo, envelope of unbonded material, effect of bond strength, configuration checks.
//!
//! Small boxes (L = 80 mm, h = 16 mm, Table 1 radii 2.55–3.45 mm, about 1,000 balls) sheared 4–6 mm so that
//! each test takes seconds. The porosity targets (0.42, 0.43) are a little above the paper's 0.40 because a
//! box this small reaches n = 0.40 only with a large locked-in genesis stress (walls take more room); at these
//! targets the genesis stress is ≈ 9 kPa and ≈ 1 kPa, below σ_n as in the full-size box (≈ 12 kPa).

use glam::DVec3;
use soildem_engine::Simulation;
use soildem_lab::observer::{Observer, Silent};
use soildem_lab::shear::*;
use soildem_lab::Specimen;
use std::sync::OnceLock;

/// The small test box with the Table 1 material.
fn small() -> ShearConfig {
    let mut c = ShearConfig {
        box_side: 0.08,
        half_height: 0.016,
        shear_displacement: 0.006,
        output_interval: 2e-4,
        measurement_radius: 0.012,
        normal_stresses: vec![48.7e3, 66.7e3, 79.4e3],
        ..ShearConfig::default()
    };
    c.specimen.porosity = 0.42;
    c.specimen.seed = 2;
    c
}

fn without_strength(mut c: ShearConfig) -> ShearConfig {
    c.material.bond.normal_strength = 0.0;
    c.material.bond.shear_strength = 0.0;
    c
}

/// Cohesionless and 10x stiffer contacts (κ = k_n/(σ_n d) ≈ 700 instead of ≈ 70), so that the friction angle
/// no longer depends on the stress level; Δt scaled down to keep the same density scaling.
fn stiff_cohesionless() -> ShearConfig {
    let mut c = without_strength(small());
    c.material.contact.kn *= 10.0;
    c.material.contact.ks *= 10.0;
    c.timestep = 3e-5;
    c.shear_displacement = 0.004;
    c.specimen.porosity = 0.43;
    c
}

fn specimen() -> &'static Specimen {
    static S: OnceLock<Specimen> = OnceLock::new();
    S.get_or_init(|| generate_shear_specimen(&small(), &mut |_| {}).expect("specimen"))
}

/// The cohesionless series.
fn stiff_series() -> &'static Vec<ShearResult> {
    static R: OnceLock<Vec<ShearResult>> = OnceLock::new();
    R.get_or_init(|| {
        let cfg = stiff_cohesionless();
        let spec = generate_shear_specimen(&cfg, &mut |_| {}).expect("specimen");
        run_shear_envelope(&spec, &cfg, 2, &|_, _| Box::new(Silent)).expect("series")
    })
}

/// Checks at every snapshot that every ball is inside the two half boxes.
struct Containment {
    l: f64,
    worst: f64,
    snapshots: usize,
}

impl Observer for Containment {
    fn snapshot(&mut self, sim: &Simulation, _phase: &str) {
        self.snapshots += 1;
        let delta = sim.walls()[0].displacement.x;
        let top = sim.walls()[11].shape.origin().z;
        for (p, r) in sim.balls().position.iter().zip(&sim.balls().radius) {
            // Outside the union of the two halves (upper [0, L], lower [δ, L + δ] in x), radius included.
            let out = [
                -p.x,
                p.x - (self.l + delta),
                -p.y,
                p.y - self.l,
                -p.z,
                p.z - top,
            ];
            let worst = out.iter().cloned().fold(f64::NEG_INFINITY, f64::max) + r;
            self.worst = self.worst.max(worst);
        }
    }
}

#[test]
fn servo_holds_normal_stress_while_shearing() {
    let cfg = small();
    let spec = specimen();
    let mut obs = Containment {
        l: cfg.box_side,
        worst: f64::NEG_INFINITY,
        snapshots: 0,
    };
    let r = run_shear_test(spec, &cfg, 54.1e3, &mut obs).unwrap();
    eprintln!(
        "balls {} consolidation {} steps ({}), err {:.2e}; shearing {} steps, max servo error {:.4}, mean {:.4}; \
         peak {:.0} Pa at {:.4} m, residual {:.0} Pa, dilation {:.2e} m, I = {:.2e}",
        r.specimen.balls, r.consolidation_steps, r.consolidation_converged, r.consolidation_error, r.shearing_steps,
        r.max_servo_error, r.mean_servo_error, r.peak_shear_stress, r.peak_displacement, r.residual_shear_stress,
        r.history.last().unwrap().platen_displacement, r.inertial_number
    );
    assert!(r.consolidation_converged && r.consolidation_error < cfg.consolidation_tolerance);
    assert!(
        r.max_servo_error < 0.01,
        "servo error {}",
        r.max_servo_error
    );
    for h in &r.history {
        assert!(
            (h.normal_stress / 54.1e3 - 1.0).abs() < 0.01,
            "σ = {} at δ = {}",
            h.normal_stress,
            h.shear_displacement
        );
    }
    // One record per 0.2 mm plus the start; δ reaches 6 mm; τ is positive when the lower half moves +x.
    assert_eq!(r.history.len(), 31);
    assert!((r.history.last().unwrap().shear_displacement - 0.006).abs() < 1e-9);
    assert!(r.peak_shear_stress > 0.3 * 54.1e3 && r.peak_shear_stress < 1.5 * 54.1e3);
    // The corrected area L(L − δ) (physics.md §4.3): at the nominal peak τ_c = τ·L/(L − δ), and the
    // corrected peak is at least that; every record obeys the same ratio.
    let l = cfg.box_side;
    for h in &r.history {
        let ratio = l / (l - h.shear_displacement);
        assert!(
            (h.shear_stress_corrected - h.shear_stress * ratio).abs()
                <= 1e-9 * h.shear_stress.abs().max(1.0),
            "τ_c {} vs τ·L/(L − δ) {} at δ = {}",
            h.shear_stress_corrected,
            h.shear_stress * ratio,
            h.shear_displacement
        );
    }
    let at_peak = r.peak_shear_stress * l / (l - r.peak_displacement);
    assert!(r.peak_shear_stress_corrected >= at_peak * (1.0 - 1e-12));
    assert!(r.inertial_number > 0.0 && r.inertial_number < 1e-3);
    // Every ball stays in the box, to within a small overlap with the walls: at σ = 54 kPa a wall ball
    // carries ≈ σ(2R)² ≈ 2 N on average, an overlap of ≈ 0.1 mm with k_n = 2·10⁴ N/m; force chains
    // carry several times the mean, so the bound is a quarter of the smallest radius (0.64 mm).
    assert_eq!(obs.snapshots, 32);
    assert!(
        obs.worst < 0.25 * 2.55e-3,
        "a ball surface is {} m outside the box",
        obs.worst
    );
    // Measurement spheres report values.
    let s = &r.history.last().unwrap().spheres;
    assert_eq!(s.len(), 3);
    assert!(s
        .iter()
        .all(|s| s.porosity > 0.2 && s.porosity < 0.6 && s.coordination_number.unwrap() > 3.0));
    // Their mean stress (physics.md §8 item 6's stress tensor; the formula itself is checked
    // exactly on a cubic array in `stress::tests`): the spheres on the shear plane carry the
    // boundary's σ_n and τ with the sign and size of the walls', a little more, since the denser
    // interior of a small box carries more than the sparser layers at its side walls (the slice
    // average is σ_n). Measured over the records, mean of the three spheres: σ_zz 1.19–1.31 σ_n,
    // σ_xz 1.07–1.27 τ (once τ > 0.2 σ_n).
    for h in &r.history {
        let mean = |k: usize| {
            h.spheres.iter().map(|s| s.stress.unwrap()[k]).sum::<f64>() / h.spheres.len() as f64
        };
        let (szz, sxz) = (mean(2) / h.normal_stress, mean(4) / h.shear_stress);
        assert!(
            szz > 1.0 && szz < 1.45,
            "σ_zz/σ_n {szz} at δ = {}",
            h.shear_displacement
        );
        if h.shear_stress > 0.2 * h.normal_stress {
            assert!(
                sxz > 0.9 && sxz < 1.45,
                "σ_xz/τ {sxz} at δ = {}",
                h.shear_displacement
            );
        }
    }
    assert!(!r.assumptions.is_empty());
    assert!(serde_json::to_string(&r)
        .unwrap()
        .contains("\"max_servo_error\""));
}

#[test]
fn cohesionless_envelope_has_no_cohesion() {
    let rs = stiff_series();
    let f = shear_envelope_fit(rs).unwrap();
    for r in rs {
        eprintln!(
            "σ_n {:.0}: peak {:.0} Pa at {:.4} m, residual {:.0}, max servo error {:.4}, cracks {} of {}",
            r.normal_stress_target, r.peak_shear_stress, r.peak_displacement, r.residual_shear_stress,
            r.max_servo_error, r.cracks.len(), r.bonds_installed
        );
        assert_eq!(
            r.cracks.len(),
            r.bonds_installed,
            "zero-strength bonds all break at once"
        );
    }
    eprintln!(
        "peak: c = {:.0} Pa, φ = {:.1}° (R² {:.3}); residual c = {:.0} Pa, φ = {:.1}°",
        f.peak.cohesion,
        f.peak.friction_angle_deg,
        f.peak.r_squared,
        f.residual.cohesion,
        f.residual.friction_angle_deg
    );
    let s_min = 48.7e3;
    assert!(
        f.peak.cohesion.abs() < 0.1 * s_min,
        "c = {}",
        f.peak.cohesion
    );
    assert!(
        (20.0..=45.0).contains(&f.peak.friction_angle_deg),
        "φ = {}",
        f.peak.friction_angle_deg
    );
}

#[test]
fn strong_bonds_raise_the_peak() {
    let mut cfg = small();
    cfg.shear_displacement = 0.004;
    let sigma = 48.7e3;
    let weak = run_shear_test(
        specimen(),
        &without_strength(cfg.clone()),
        sigma,
        &mut Silent,
    )
    .unwrap();
    // 100x the Table 1 strengths and bond stiffnesses, so that the bonds carry load before they break.
    let b = &mut cfg.material.bond;
    b.normal_strength *= 100.0;
    b.shear_strength *= 100.0;
    b.kn *= 100.0;
    b.ks *= 100.0;
    let strong = run_shear_test(specimen(), &cfg, sigma, &mut Silent).unwrap();
    eprintln!(
        "σ_n {sigma:.0}: peak zero-strength {:.0} Pa, strong {:.0} Pa ({} cracks of {} bonds)",
        weak.peak_shear_stress,
        strong.peak_shear_stress,
        strong.cracks.len(),
        strong.bonds_installed
    );
    assert_eq!(weak.cracks.len(), weak.bonds_installed);
    assert!(strong.peak_shear_stress > 1.2 * weak.peak_shear_stress);
    assert!(strong.cracks.len() < strong.bonds_installed);
}

#[test]
fn bonds_after_the_load_form_under_sigma_n() {
    let mut cfg = small();
    cfg.shear_displacement = 0.001;
    let before = run_shear_test(specimen(), &cfg, 79.4e3, &mut Silent).unwrap();
    cfg.bond_timing = BondTiming::AfterLoad;
    let after = run_shear_test(specimen(), &cfg, 79.4e3, &mut Silent).unwrap();
    eprintln!(
        "bonds: before the load {}, after the load {}",
        before.bonds_installed, after.bonds_installed
    );
    assert!(after.bonds_installed > 0);
    assert_eq!(after.history[0].intact_bonds, after.bonds_installed);
    assert!(
        after
            .cracks
            .iter()
            .all(|c| c.step >= after.consolidation_steps),
        "no bond exists before the load"
    );
    assert!(after.assumptions.iter().any(|a| a.contains("after_load")));
}

#[test]
fn default_is_table_1() {
    let c = ShearConfig::default();
    c.validate().unwrap();
    assert_eq!((c.box_side, c.half_height), (0.2, 0.02));
    assert_eq!(c.normal_stresses, vec![48.7e3, 54.1e3, 66.7e3, 79.4e3]);
    assert_eq!((c.shear_velocity, c.shear_displacement), (5e-3, 0.03));
    assert_eq!(c.material, soildem_lab::Material::direct_shear());
    let centres = c.measurement_centers();
    let expect = [
        DVec3::new(0.05, 0.1, 0.02),
        DVec3::new(0.1, 0.1, 0.02),
        DVec3::new(0.15, 0.1, 0.02),
    ];
    assert_eq!(centres.len(), 3);
    assert!(
        centres
            .iter()
            .zip(expect)
            .all(|(a, b)| a.distance(b) < 1e-12),
        "{centres:?}"
    );
    // The paper's count reading: 1859 balls at n = 0.40 in a 40 mm high box need L ≈ 95 mm.
    let p = ShearConfig {
        reading: Reading::PaperCount,
        ..ShearConfig::default()
    };
    p.validate().unwrap();
    let l = p.box_side_effective();
    assert!((l - 0.0946).abs() < 5e-4, "L = {l}");
    let n = (1.0 - 0.4) * l * l * 0.04 / p.specimen.mean_ball_volume();
    assert!((n - 1859.0).abs() < 0.5);
}

#[test]
fn partial_tables_keep_the_shear_defaults() {
    let d = ShearConfig::default();
    let c: ShearConfig = toml::from_str("[specimen]\nseed = 7\n").unwrap();
    assert_eq!(c.specimen.seed, 7);
    assert_eq!(c.specimen.method, d.specimen.method);
    assert_eq!(c.specimen.genesis_friction, 0.05);
    let again = soildem_lab::SpecimenConfig {
        seed: 7,
        ..d.specimen.clone()
    };
    assert_eq!(c.specimen, again);
    let c: ShearConfig = toml::from_str("[material.bond]\nradius_multiplier = 0.75\n").unwrap();
    assert_eq!(c.material.bond.radius_multiplier, 0.75);
    let mut expect = d.material.clone();
    expect.bond.radius_multiplier = 0.75;
    assert_eq!(c.material, expect);
    let e = toml::from_str::<ShearConfig>("[specimen]\nsed = 7\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("shear.specimen") && e.contains("sed"), "{e}");
}

fn message(r: Result<impl std::fmt::Debug, soildem_lab::LabError>) -> String {
    r.expect_err("must be rejected").to_string()
}

#[test]
fn bad_configs_are_rejected_with_the_key() {
    let e = toml::from_str::<ShearConfig>("box_side = 0.1\nshear_speed = 1.0\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("shear_speed"), "{e}");
    let e = toml::from_str::<ShearConfig>("[specimen]\nradius = 1.0\n")
        .unwrap_err()
        .to_string();
    assert!(e.contains("radius"), "{e}");
    let ok: ShearConfig =
        toml::from_str("normal_stresses = [50e3, 100e3]\nbond_timing = \"after_load\"\n").unwrap();
    assert_eq!(ok.bond_timing, BondTiming::AfterLoad);
    assert!(toml::from_str::<ShearConfig>("bond_timing = \"during\"\n").is_err());
    let cases: Vec<(ShearConfig, &str)> = vec![
        (
            ShearConfig {
                normal_stresses: vec![48.7e3, -1.0],
                ..Default::default()
            },
            "shear.normal_stresses",
        ),
        (
            ShearConfig {
                normal_stresses: vec![],
                ..Default::default()
            },
            "shear.normal_stresses",
        ),
        (
            ShearConfig {
                shear_velocity: 0.0,
                ..Default::default()
            },
            "shear.shear_velocity",
        ),
        (
            ShearConfig {
                shear_displacement: 0.2,
                ..Default::default()
            },
            "shear.shear_displacement",
        ),
        (
            ShearConfig {
                box_side: f64::NAN,
                ..Default::default()
            },
            "shear.box_side",
        ),
        (
            ShearConfig {
                half_height: 0.001,
                ..Default::default()
            },
            "shear.half_height",
        ),
        (
            ShearConfig {
                servo_gain: 1.5,
                ..Default::default()
            },
            "shear.servo_gain",
        ),
        (
            ShearConfig {
                timestep: 0.0,
                ..Default::default()
            },
            "shear.timestep",
        ),
        (
            // A step would move the box by 5 mm: not quasi-static.
            ShearConfig {
                timestep: 1.0,
                ..Default::default()
            },
            "shear.timestep",
        ),
        (
            ShearConfig {
                normal_stresses: vec![50e3, 60e3, 50e3 + 0.2],
                ..Default::default()
            },
            "shear.normal_stresses",
        ),
        (
            ShearConfig {
                output_interval: 0.5,
                ..Default::default()
            },
            "shear.output_interval",
        ),
        (
            ShearConfig {
                measurement_radius: 0.03,
                ..Default::default()
            },
            "shear.measurement_radius",
        ),
        (
            ShearConfig {
                consolidation_tolerance: 0.0,
                ..Default::default()
            },
            "shear.consolidation_tolerance",
        ),
        (
            ShearConfig {
                threads: 0,
                ..Default::default()
            },
            "shear.threads",
        ),
        (
            // 0.03 m at 1e-10 m/s with Δt = 1.5e-4 s: 2e12 steps, past the 1e12 a run may take.
            ShearConfig {
                shear_velocity: 1e-10,
                ..Default::default()
            },
            "shear.shear_velocity`: 1e-10 (allowed: shear_displacement / (shear_velocity Δt): at most 1e12 steps; with Δt = 1.5000e-4 s (`shear.timestep`) it makes 2.000e12)",
        ),
        (
            ShearConfig {
                timestep: 1e-300,
                ..Default::default()
            },
            "it makes 6.000e300",
        ),
        (
            ShearConfig {
                consolidation_max_steps: 2_000_000_000_000,
                ..Default::default()
            },
            "shear.consolidation_max_steps`: 2000000000000 (allowed: 1 to 1e12)",
        ),
    ];
    for (c, key) in cases {
        let m = message(c.validate());
        assert!(m.contains(key), "{key}: {m}");
        assert!(m.contains("allowed"), "{m}");
    }
    let mut c = ShearConfig::default();
    c.material.contact.friction = -0.1;
    assert!(message(c.validate()).contains("material.contact.friction"));
    let mut c = ShearConfig::default();
    c.material.bond.gap = 1e300;
    let m = message(c.validate());
    assert!(
        m.contains("`material.bond.gap`: 1e300") && m.contains("2 R_max = 6.9e-3 m"),
        "{m}"
    );
    // Bad input to the test itself: a specimen of another box, a negative σ_n.
    let spec = specimen();
    assert!(message(run_shear_test(
        spec,
        &ShearConfig::default(),
        50e3,
        &mut Silent
    ))
    .contains("specimen.size"));
    assert!(
        message(run_shear_test(spec, &small(), -5.0, &mut Silent)).contains("shear.normal_stress")
    );
    assert!(message(shear_envelope_fit(&stiff_series()[..1])).contains("shear.normal_stresses"));
}

/// `bond_timing = "none"`: the unbonded material, no bond installed and none broken.
#[test]
fn unbonded_box_has_no_bonds() {
    let mut cfg = small();
    cfg.bond_timing = BondTiming::None;
    cfg.shear_displacement = 0.001;
    let r = run_shear_test(specimen(), &cfg, 54.1e3, &mut Silent).unwrap();
    assert_eq!(r.bonds_installed, 0);
    assert!(r.cracks.is_empty());
    assert!(r
        .history
        .iter()
        .all(|h| h.intact_bonds == 0 && h.cracks == 0));
    assert!(
        r.peak_shear_stress > 0.1 * 54.1e3,
        "{}",
        r.peak_shear_stress
    );
    assert!(r
        .assumptions
        .iter()
        .any(|a| a.starts_with("bond timing: none")));
}
