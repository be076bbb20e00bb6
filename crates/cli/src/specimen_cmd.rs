//! `soildem specimen shear|triaxial`: makes a specimen file once.

use crate::labrun::{multi_progress, TestObserver};
use anyhow::{Context, Result};
use soildem_lab::observer::Observer;
use soildem_lab::specimen_io;
use std::path::Path;
use std::time::Instant;

/// Generates the specimen of the direct shear (`true`) or triaxial test from its configuration and
/// writes STEM.csv and STEM.json.
pub fn specimen(shear: bool, config: Option<&Path>, stem: &Path, quiet: bool) -> Result<()> {
    let t0 = Instant::now();
    if let Some(parent) = stem.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).with_context(|| {
            format!("cannot create the directory {} of --out", parent.display())
        })?;
    }
    // Before the generation (minutes): can the files be written at all?
    crate::output::check_writable(&specimen_io::specimen_paths(stem).0)
        .with_context(|| format!("--out {}", stem.display()))?;
    let spec = if shear {
        crate::shear_cmd::specimen_for(
            &crate::shear_cmd::resolve_config(config, &[])?,
            None,
            quiet,
        )?
    } else {
        crate::triaxial_cmd::specimen_for(
            &crate::triaxial_cmd::resolve_config(config, &[])?,
            None,
            quiet,
        )?
    };
    let (csv, json) = specimen_io::save(&spec, stem)?;
    let mut obs = TestObserver::new("specimen", multi_progress(true).as_ref(), None, quiet);
    obs.note(&format!("written {} and {}", csv.display(), json.display()));
    obs.finish()?;
    println!(
        "specimen: {} balls, porosity {:.4}, coordination {:.2}, bulk density {:.0} kg/m3 ({:.1} s) -> {}",
        spec.report.balls,
        spec.report.porosity,
        spec.report.coordination_number,
        spec.report.bulk_density,
        t0.elapsed().as_secs_f64(),
        json.display()
    );
    Ok(())
}
