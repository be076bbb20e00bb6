//! One default triaxial test, timed: generate (or load) the Table 1 specimen, run one confinement.
//!
//! `cargo run --release -p soildem-lab --example triaxial_one -- [SIGMA3_PA] [JSON_OVERRIDES] [SPECIMEN_JSON]`
//!
//! JSON_OVERRIDES is a partial `TriaxialConfig`, e.g. `'{"timestep":1e-3}'`. With SPECIMEN_JSON the
//! specimen is loaded from that file if it exists, otherwise generated and saved there. The result
//! (history included) is written to `triaxial_one.json` in the working directory.

use soildem_lab::observer::Observer;
use soildem_lab::specimen_io;
use soildem_lab::triaxial::{generate_triaxial_specimen, run_triaxial_test, TriaxialConfig};
use std::path::Path;
use std::time::Instant;

struct Progress {
    last: f64,
}

impl Observer for Progress {
    fn progress(&mut self, phase: &str, fraction: f64) {
        if phase == "loading" && fraction >= self.last + 0.1 {
            self.last = fraction;
            eprint!("{:.0}% ", fraction * 100.0);
        }
    }
    fn note(&mut self, message: &str) {
        eprintln!("{message}");
    }
}

/// CPU time of this process [s] (user + system, from /proc/self/stat; 0 where unavailable). Wall time
/// is misleading on a shared machine.
fn cpu_seconds() -> f64 {
    let s = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let rest = s.rsplit(')').next().unwrap_or("");
    let f: Vec<&str> = rest.split_whitespace().collect();
    let tick = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    (tick(11) + tick(12)) / 100.0
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let sigma3: f64 = args
        .get(1)
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(48.7e3);
    let cfg: TriaxialConfig = match args.get(2) {
        Some(j) if !j.is_empty() => serde_json::from_str(j)?,
        _ => TriaxialConfig::default(),
    };
    let (t, c) = (Instant::now(), cpu_seconds());
    let specimen = match args.get(3) {
        Some(p) if Path::new(p).exists() => specimen_io::load(Path::new(p))?,
        other => {
            let s = generate_triaxial_specimen(&cfg, &mut |_| {})?;
            if let Some(p) = other {
                specimen_io::save(&s, &Path::new(p).with_extension(""))?;
            }
            s
        }
    };
    let (t_gen, c_gen) = (t.elapsed().as_secs_f64(), cpu_seconds() - c);
    eprintln!(
        "specimen: {:?} in {t_gen:.1} s wall, {c_gen:.1} s CPU",
        specimen.report
    );
    let (t, c) = (Instant::now(), cpu_seconds());
    let r = run_triaxial_test(&specimen, &cfg, sigma3, &mut Progress { last: -1.0 })?;
    let (t_test, c_test) = (t.elapsed().as_secs_f64(), cpu_seconds() - c);
    eprintln!();
    println!(
        "sigma3 {sigma3} Pa: q_peak {:.0} Pa at eps_a {:.4}; E50 {:?} Pa, nu {:?}, E0 {:?} Pa; cracks {} \
         (t {} s {}); bonds {}; consolidation {:?}; loading steps {}; dt {:.2e} s; I {:.2e}; max servo error \
         {:.4}; test {t_test:.1} s wall / {c_test:.1} s CPU, specimen {t_gen:.1} s wall / {c_gen:.1} s CPU",
        r.peak_deviator,
        r.peak_axial_strain,
        r.e50.map(|v| v.round()),
        r.poisson_ratio.map(|v| (v * 1000.0).round() / 1000.0),
        r.e0.map(|v| v.round()),
        r.cracks,
        r.tension_cracks,
        r.shear_cracks,
        r.bonds_installed,
        r.consolidation,
        r.loading_steps,
        r.timestep,
        r.inertial_number,
        r.max_servo_error,
    );
    for h in r.history.iter().step_by((r.history.len() / 15).max(1)) {
        println!(
            "  ea {:.4} ev {:+.4} s1 {:8.0} s3 {:8.0} q {:8.0} err {:.4} cracks {:5} bonds {:5} Cn {:.2}",
            h.axial_strain,
            h.volumetric_strain,
            h.sigma1,
            h.sigma3,
            h.deviator,
            h.servo_error,
            h.cracks,
            h.intact_bonds,
            h.coordination_number
        );
    }
    std::fs::write("triaxial_one.json", serde_json::to_string(&r)?)?;
    Ok(())
}
