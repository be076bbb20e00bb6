//! The direct shear box under the Hertz–Mindlin law instead of Table 1's linear springs: the
//! specimen is made and consolidated, the servo holds σ_n while the box shears, the assumptions
//! name the law, and bad Hertz keys are refused by name.

use soildem_lab::material::StiffnessInput;
use soildem_lab::observer::Silent;
use soildem_lab::shear::*;

/// The small box of `tests/shear.rs` (L = 80 mm, about 1,000 balls), its grains Hertzian with
/// G = 30 MPa, ν = 0.3, sheared 3 mm.
fn small_hertz() -> ShearConfig {
    let mut c = ShearConfig {
        box_side: 0.08,
        half_height: 0.016,
        shear_displacement: 0.003,
        output_interval: 2e-4,
        measurement_radius: 0.012,
        normal_stresses: vec![54.1e3],
        ..ShearConfig::default()
    };
    c.specimen.porosity = 0.42;
    c.specimen.seed = 2;
    let m = &mut c.material.contact;
    m.stiffness_input = StiffnessInput::Hertz;
    m.shear_modulus = 3.0e7;
    m.poisson = 0.3;
    c
}

#[test]
fn a_hertz_shear_box_consolidates_holds_its_servo_and_shears() {
    let cfg = small_hertz();
    let spec = generate_shear_specimen(&cfg, &mut |_| {}).expect("specimen");
    let r = run_shear_test(&spec, &cfg, 54.1e3, &mut Silent).unwrap();
    eprintln!(
        "Hertz box: {} balls, porosity {:.3}, consolidation {} steps, servo error max {:.4}; peak {:.0} Pa \
         at {:.4} m",
        r.specimen.balls,
        r.specimen.porosity,
        r.consolidation_steps,
        r.max_servo_error,
        r.peak_shear_stress,
        r.peak_displacement
    );
    assert!(
        (r.specimen.porosity - 0.42).abs() < 0.01,
        "{}",
        r.specimen.porosity
    );
    assert!(r.consolidation_converged && r.consolidation_error < cfg.consolidation_tolerance);
    assert!(
        r.max_servo_error < 0.01,
        "servo error {}",
        r.max_servo_error
    );
    assert!(r.peak_shear_stress > 0.3 * 54.1e3 && r.peak_shear_stress < 1.5 * 54.1e3);
    let law = r
        .assumptions
        .iter()
        .find(|a| a.starts_with("contact stiffness"));
    assert!(
        law.is_some_and(|a| a.contains("Hertz-Mindlin law") && a.contains("G = 30000000 Pa")),
        "{:?}",
        r.assumptions
    );
}

#[test]
fn bad_hertz_keys_are_refused_by_name() {
    let mut cfg = small_hertz();
    cfg.material.contact.poisson = 0.5;
    let err = format!("{}", cfg.validate().unwrap_err());
    assert!(
        err.contains("material.contact.poisson") && err.contains("0.5"),
        "{err}"
    );
    let mut cfg = small_hertz();
    cfg.material.contact.shear_modulus = 0.0;
    let err = format!("{}", cfg.validate().unwrap_err());
    assert!(err.contains("material.contact.shear_modulus"), "{err}");
    let mut cfg = small_hertz();
    cfg.material.wall.kn = Some(1e5);
    let err = format!("{}", cfg.validate().unwrap_err());
    assert!(
        err.contains("material.wall.kn") && err.contains("hertz"),
        "{err}"
    );
}
