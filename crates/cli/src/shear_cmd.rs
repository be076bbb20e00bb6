//! `soildem shear`: the direct shear envelope (paper §2.3, Table 1 "Shear box (DEM)").

use crate::labout::{ensure_dir, write_cracks, write_json, Table};
use crate::labrun::{
    envelope_specimen, given_specimen, load_config, prepare_out, run_envelope, test_name,
    EnvelopeOptions,
};
use anyhow::Result;
use serde_json::json;
use soildem_lab::resume::TestIdentity;
use soildem_lab::shear::{
    generate_shear_specimen_from, run_shear_test_from, shear_envelope_fit, ShearConfig, ShearResult,
};
use std::path::Path;
use std::time::Instant;

/// Loads the configuration (defaults overridden by the file and the options) and validates it.
pub fn resolve_config(config: Option<&Path>, stresses: &[f64]) -> Result<ShearConfig> {
    let mut cfg: ShearConfig = match config {
        Some(p) => load_config(p)?,
        None => ShearConfig::default(),
    };
    if !stresses.is_empty() {
        cfg.normal_stresses = stresses.to_vec();
    }
    cfg.validate().map_err(|e| {
        crate::labrun::named_option(
            e,
            !stresses.is_empty(),
            "normal_stresses",
            "--normal-stress",
        )
    })?;
    Ok(cfg)
}

fn write_test(dir: &Path, r: &ShearResult) -> Result<()> {
    ensure_dir(dir)?;
    let mut cols: Vec<String> = [
        "step",
        "shear_displacement",
        "shear_stress",
        "shear_stress_corrected",
        "normal_stress",
        "normal_stress_corrected",
        "platen_displacement",
        "intact_bonds",
        "cracks",
        "cracks_tension",
        "cracks_shear",
        "unbalanced_ratio",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for k in 0..r.measurement_centers.len() {
        for q in [
            "porosity",
            "coordination_number",
            "sliding_fraction",
            "stress_xx",
            "stress_yy",
            "stress_zz",
            "stress_xy",
            "stress_xz",
            "stress_yz",
        ] {
            cols.push(format!("sphere{}_{q}", k + 1));
        }
    }
    let refs: Vec<&str> = cols.iter().map(String::as_str).collect();
    let mut t = Table::new(&refs);
    for h in &r.history {
        let mut row = vec![
            h.step as f64,
            h.shear_displacement,
            h.shear_stress,
            h.shear_stress_corrected,
            h.normal_stress,
            h.normal_stress_corrected,
            h.platen_displacement,
            h.intact_bonds as f64,
            h.cracks as f64,
            h.cracks_tension as f64,
            h.cracks_shear as f64,
            h.unbalanced_ratio,
        ];
        for s in &h.spheres {
            row.push(s.porosity);
            row.push(s.coordination_number.unwrap_or(f64::NAN));
            row.push(s.sliding_fraction.unwrap_or(f64::NAN));
            row.extend(s.stress.unwrap_or([f64::NAN; 6]));
        }
        t.row(&row);
    }
    t.write(dir, "history.csv")?;
    write_json(&dir.join("result.json"), r)
}

/// Runs the envelope and writes `DIR/<test>/…`, `DIR/summary.json` and `DIR/run.json`.
pub fn shear(o: &EnvelopeOptions) -> Result<()> {
    let t0 = Instant::now();
    let cfg = resolve_config(o.config.as_deref(), &o.stresses)?;
    // Before anything is written: a given specimen of another box is refused, naming the file.
    let given = given_specimen(o, cfg.material.density, |s| {
        soildem_lab::shear_rig::check_specimen(s, &cfg)
    })?;
    prepare_out(o, "shear", soildem_lab::resume::identity_config(&cfg))?;
    let specimen = match given {
        Some(s) => s,
        None => {
            let s = envelope_specimen(o, "shear", |obs, saved| {
                generate_shear_specimen_from(&cfg, obs, saved)
            })?;
            soildem_lab::shear_rig::check_specimen(&s, &cfg)?;
            s
        }
    };
    let names: Vec<String> = cfg
        .normal_stresses
        .iter()
        .map(|&s| test_name("sigma", s))
        .collect();
    let ok = run_envelope(
        o,
        "shear",
        "shear",
        &cfg.normal_stresses,
        &names,
        |stress| TestIdentity::new("direct_shear", &cfg, stress, &specimen),
        |stress, obs, saved| run_shear_test_from(&specimen, &cfg, stress, obs, saved),
        |dir, r| {
            write_test(dir, r)?;
            write_cracks(dir, &r.cracks)
        },
    )?;
    for r in ok.iter().filter(|r| r.inertial_number > 1e-3) {
        eprintln!(
            "warning: the test at {} Pa reached an inertial number I = {:.2e} > 1e-3: it is not \
             quasi-static (lower shear_velocity, or timestep with density scaling)",
            r.normal_stress_target, r.inertial_number
        );
    }
    let env = if ok.len() >= 2 {
        Some(shear_envelope_fit(&ok)?)
    } else {
        None
    };
    let tests: Vec<_> = ok
        .iter()
        .zip(&names)
        .map(|(r, name)| {
            json!({
                "name": name,
                "normal_stress_pa": r.normal_stress_target,
                "peak_shear_stress_pa": r.peak_shear_stress,
                "peak_displacement_m": r.peak_displacement,
                "residual_shear_stress_pa": r.residual_shear_stress,
                "peak_shear_stress_corrected_pa": r.peak_shear_stress_corrected,
                "residual_shear_stress_corrected_pa": r.residual_shear_stress_corrected,
                "cracks": r.cracks.len(),
                "bonds_installed": r.bonds_installed,
                "max_servo_error": r.max_servo_error,
                "inertial_number": r.inertial_number,
            })
        })
        .collect();
    let summary = json!({
        "test": "direct_shear",
        "tests": tests,
        "cohesion_pa": env.as_ref().map(|e| e.peak.cohesion),
        "friction_angle_deg": env.as_ref().map(|e| e.peak.friction_angle_deg),
        "r_squared": env.as_ref().map(|e| e.peak.r_squared),
        "fit": "least squares tau_peak = c + sigma_n tan(phi) on the nominal area",
        "envelopes": env.as_ref(),
    });
    crate::plots::shear(&o.out, &ok, env.as_ref())?;
    write_json(&o.out.join("summary.json"), &summary)?;
    let run = json!({
        "soildem_version": env!("CARGO_PKG_VERSION"),
        "command": "shear",
        "config": &cfg,
        "specimen": &specimen.report,
        "specimen_file": o.specimen.as_ref().map(|p| p.display().to_string()),
        "assumptions": ok.first().map(|r| &r.assumptions),
        "tests": names,
        "wall_time_s": t0.elapsed().as_secs_f64(),
        "resumed": o.resume,
    });
    write_json(&o.out.join("run.json"), &run)?;
    match &env {
        Some(e) => println!(
            "direct shear envelope: c = {:.1} Pa, phi = {:.2} deg (R2 = {:.3}, {} tests) -> {}",
            e.peak.cohesion,
            e.peak.friction_angle_deg,
            e.peak.r_squared,
            ok.len(),
            o.out.join("summary.json").display()
        ),
        None => println!(
            "direct shear: one test, peak shear stress {:.1} Pa (an envelope needs two or more) -> {}",
            ok[0].peak_shear_stress,
            o.out.join("summary.json").display()
        ),
    }
    Ok(())
}
