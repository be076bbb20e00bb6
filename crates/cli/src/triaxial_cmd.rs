//! `soildem triaxial`: the triaxial envelope (paper §2.4, Table 1 "Triaxial (DEM)").

use crate::labout::{ensure_dir, write_cracks, write_json, Table};
use crate::labrun::{
    envelope_specimen, given_specimen, load_config, prepare_out, run_envelope, test_name,
    EnvelopeOptions,
};
use anyhow::Result;
use serde_json::json;
use soildem_lab::resume::TestIdentity;
use soildem_lab::triaxial::{
    generate_triaxial_specimen_from, run_triaxial_test_from, triaxial_envelope_fit, TriaxialConfig,
    TriaxialResult,
};
use std::path::Path;
use std::time::Instant;

/// Loads the configuration (defaults overridden by the file and the options) and validates it.
pub fn resolve_config(config: Option<&Path>, stresses: &[f64]) -> Result<TriaxialConfig> {
    let mut cfg: TriaxialConfig = match config {
        Some(p) => load_config(p)?,
        None => TriaxialConfig::default(),
    };
    if !stresses.is_empty() {
        cfg.confining_stresses = stresses.to_vec();
    }
    cfg.validate().map_err(|e| {
        crate::labrun::named_option(
            e,
            !stresses.is_empty(),
            "confining_stresses",
            "--confining-stress",
        )
    })?;
    Ok(cfg)
}

fn write_test(dir: &Path, r: &TriaxialResult) -> Result<()> {
    ensure_dir(dir)?;
    let mut t = Table::new(&[
        "step",
        "time",
        "axial_strain",
        "volumetric_strain",
        "radial_strain",
        "sigma1",
        "sigma3",
        "sigma_xx",
        "sigma_yy",
        "deviator",
        "servo_error",
        "cracks",
        "cracks_tension",
        "cracks_shear",
        "intact_bonds",
        "coordination_number",
        "height",
    ]);
    for h in &r.history {
        t.row(&[
            h.step as f64,
            h.time,
            h.axial_strain,
            h.volumetric_strain,
            h.radial_strain,
            h.sigma1,
            h.sigma3,
            h.sigma_xx,
            h.sigma_yy,
            h.deviator,
            h.servo_error,
            h.cracks as f64,
            h.tension_cracks as f64,
            h.shear_cracks as f64,
            h.intact_bonds as f64,
            h.coordination_number,
            h.height,
        ]);
    }
    t.write(dir, "history.csv")?;
    write_json(&dir.join("result.json"), r)
}

/// Runs the envelope and writes `DIR/<test>/…`, `DIR/summary.json` and `DIR/run.json`.
pub fn triaxial(o: &EnvelopeOptions) -> Result<()> {
    let t0 = Instant::now();
    let cfg = resolve_config(o.config.as_deref(), &o.stresses)?;
    // Before anything is written: a given specimen of another box is refused, naming the file.
    let given = given_specimen(o, cfg.material.density, |s| {
        soildem_lab::triaxial::check_specimen(s, &cfg)
    })?;
    prepare_out(o, "triaxial", soildem_lab::resume::identity_config(&cfg))?;
    let specimen = match given {
        Some(s) => s,
        None => {
            let s = envelope_specimen(o, "triaxial", |obs, saved| {
                generate_triaxial_specimen_from(&cfg, obs, saved)
            })?;
            soildem_lab::triaxial::check_specimen(&s, &cfg)?;
            s
        }
    };
    let names: Vec<String> = cfg
        .confining_stresses
        .iter()
        .map(|&s| test_name("sigma3", s))
        .collect();
    let ok = run_envelope(
        o,
        "triaxial",
        "triaxial",
        &cfg.confining_stresses,
        &names,
        |stress| TestIdentity::new("triaxial", &cfg, stress, &specimen),
        |stress, obs, saved| run_triaxial_test_from(&specimen, &cfg, stress, obs, saved),
        |dir, r| {
            write_test(dir, r)?;
            write_cracks(dir, &r.crack_records)
        },
    )?;
    let env = if ok.len() >= 2 {
        Some(triaxial_envelope_fit(&ok)?)
    } else {
        None
    };
    let tests: Vec<_> = ok
        .iter()
        .zip(&names)
        .map(|(r, name)| {
            json!({
                "name": name,
                "confining_stress_pa": r.confining_stress,
                "peak_deviator_pa": r.peak_deviator,
                "peak_axial_strain": r.peak_axial_strain,
                "e50_pa": r.e50,
                "poisson_ratio": r.poisson_ratio,
                "e0_pa": r.e0,
                "cracks": r.cracks,
                "cracks_tension": r.tension_cracks,
                "cracks_shear": r.shear_cracks,
                "bonds_installed": r.bonds_installed,
            })
        })
        .collect();
    let summary = json!({
        "test": "triaxial",
        "tests": tests,
        "cohesion_pa": env.as_ref().map(|e| e.fit.cohesion),
        "friction_angle_deg": env.as_ref().map(|e| e.fit.friction_angle_deg),
        "r_squared": env.as_ref().map(|e| e.fit.regression.r_squared),
        "fit": "MIT s-t: t = a + s tan(alpha), sin(phi) = tan(alpha), c = a / cos(phi)",
        "pair_tangents": env.as_ref().map(|e| &e.pair_tangents),
    });
    crate::plots::triaxial(&o.out, &ok, env.as_ref())?;
    write_json(&o.out.join("summary.json"), &summary)?;
    let run = json!({
        "soildem_version": env!("CARGO_PKG_VERSION"),
        "command": "triaxial",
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
            "triaxial envelope: c = {:.1} Pa, phi = {:.2} deg (s-t fit, {} tests) -> {}",
            e.fit.cohesion,
            e.fit.friction_angle_deg,
            ok.len(),
            o.out.join("summary.json").display()
        ),
        None => println!(
            "triaxial: one test, peak deviator {:.1} Pa (an envelope needs two or more) -> {}",
            ok[0].peak_deviator,
            o.out.join("summary.json").display()
        ),
    }
    Ok(())
}
