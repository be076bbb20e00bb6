//! `soildem specimen shear|triaxial`: makes a specimen file once.

use crate::labrun::{generate_specimen, resume_command};
use crate::progress::{multi_progress, TestObserver};
use anyhow::{Context, Result};
use soildem_lab::observer::Observer;
use soildem_lab::specimen_io;
use std::path::PathBuf;
use std::time::Instant;

/// What `soildem specimen` was asked for.
pub struct SpecimenOptions {
    /// The direct shear box's specimen (`true`) or the triaxial test's.
    pub shear: bool,
    /// TOML file overriding the test's defaults.
    pub config: Option<PathBuf>,
    /// Output stem: STEM.csv, STEM.json (and STEM.checkpoint while the generation runs).
    pub stem: PathBuf,
    /// Print nothing but errors and the result line.
    pub quiet: bool,
    /// Go on from STEM.checkpoint if there is one.
    pub resume: bool,
    /// Save STEM.checkpoint every this many seconds of wall time; 0: only at an interrupt [s].
    pub checkpoint_every: f64,
}

/// The checkpoint of the generation of the specimen `stem` (STEM.checkpoint).
pub fn checkpoint_path(stem: &std::path::Path) -> PathBuf {
    let mut name = stem.file_name().unwrap_or_default().to_os_string();
    name.push(".checkpoint");
    stem.with_file_name(name)
}

/// Generates the specimen of the direct shear or triaxial test from its configuration and writes
/// STEM.csv and STEM.json; an interrupted generation saves STEM.checkpoint and goes on from it with
/// `--resume`.
pub fn specimen(o: &SpecimenOptions) -> Result<()> {
    let t0 = Instant::now();
    let stem = &o.stem;
    let text = stem.as_os_str().to_string_lossy();
    if stem.is_dir() || text.ends_with('/') || text.ends_with(std::path::MAIN_SEPARATOR) {
        anyhow::bail!(
            "invalid value for `--out`: {text} is a directory (allowed: a stem such as DIR/NAME, \
             which writes DIR/NAME.csv and DIR/NAME.json)"
        );
    }
    if let Some(parent) = stem.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).with_context(|| {
            format!("cannot create the directory {} of --out", parent.display())
        })?;
    }
    // Before the generation (minutes): can the files be written at all?
    crate::output::check_writable(&specimen_io::specimen_paths(stem).0)
        .with_context(|| format!("--out {}", stem.display()))?;
    let ck = checkpoint_path(stem);
    let again = resume_command("specimen", stem);
    // The configuration first: a bad key is refused before anything runs.
    enum Test {
        Shear(soildem_lab::shear::ShearConfig),
        Triaxial(soildem_lab::triaxial::TriaxialConfig),
    }
    let test = match o.shear {
        true => Test::Shear(crate::shear_cmd::resolve_config(o.config.as_deref(), &[])?),
        false => Test::Triaxial(crate::triaxial_cmd::resolve_config(
            o.config.as_deref(),
            &[],
        )?),
    };
    let gen = |obs: &mut dyn Observer, saved: Option<(&[u8], &std::path::Path)>| match &test {
        Test::Shear(cfg) => soildem_lab::shear::generate_shear_specimen_from(cfg, obs, saved),
        Test::Triaxial(cfg) => {
            soildem_lab::triaxial::generate_triaxial_specimen_from(cfg, obs, saved)
        }
    };
    let spec = generate_specimen(o.quiet, &ck, o.checkpoint_every, o.resume, &again, gen)?;
    let (csv, json) = specimen_io::save(&spec, stem)?;
    crate::labrun::remove_if_present(&ck)?;
    let mut obs = TestObserver::new("specimen", multi_progress(true).as_ref(), None, o.quiet);
    obs.note(&format!("written {} and {}", csv.display(), json.display()));
    obs.finish()?;
    // A graded specimen: each class's share of the solid as made.
    let graded = match spec.report.gradation.as_slice() {
        [] => String::new(),
        shares => {
            let s: Vec<String> = shares.iter().map(|f| format!("{f:.3}")).collect();
            format!(", classes {} of the solid", s.join(" / "))
        }
    };
    println!(
        "specimen: {} balls, porosity {:.4}, coordination {:.2}, bulk density {:.0} kg/m3{graded} ({:.1} s) -> {}",
        spec.report.balls,
        spec.report.porosity,
        spec.report.coordination_number,
        spec.report.bulk_density,
        t0.elapsed().as_secs_f64(),
        json.display()
    );
    Ok(())
}
