//! One direct shear test with the default (Table 1) configuration, timed.
//!
//! Usage: `cargo run --release -p soildem-lab --example shear_one -- [key=value ...]` with keys
//! `sigma` (σ_n, Pa; default 48.7e3), `dt` (s), `dmax` (m), `reading` (physical | paper_count),
//! `method` (expand | settle), `timing` (before_load | after_load), `scale` (bond strength factor),
//! `l`, `h`, `rs` (box side, half height, sphere radius, m), `r` (rmin,rmax, m), `kbar` (bond stiffness
//! factor), `kn` (contact stiffness factor), `seed`, `n` (porosity), `gain` (servo α), `mu_gen` (genesis friction), `mu_plate` (plate
//! friction), `spec` (specimen file stem: loaded if it exists, else generated and saved), `envelope` (number of tests run at once: runs all four stresses and fits the envelope),
//! `out` (write the result JSON there).
use soildem_lab::observer::{Observer, Silent};
use soildem_lab::shear::*;
use soildem_lab::Method;
use std::time::Instant;

struct Progress(String, f64);
impl Observer for Progress {
    fn progress(&mut self, phase: &str, f: f64) {
        if phase != self.0 || f >= self.1 + 0.1 || f == 1.0 {
            eprintln!("  {phase} {:.0} %", 100.0 * f);
            self.0 = phase.to_string();
            self.1 = f;
        }
    }
    fn note(&mut self, m: &str) {
        eprintln!("  note: {m}");
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut cfg = ShearConfig::default();
    let (mut sigma, mut out, mut envelope, mut cache) = (48.7e3, None, 0usize, None);
    for a in std::env::args().skip(1) {
        let (k, v) = a.split_once('=').ok_or("arguments are key=value")?;
        match k {
            "sigma" => sigma = v.parse()?,
            "dt" => cfg.timestep = v.parse()?,
            "dmax" => cfg.shear_displacement = v.parse()?,
            "reading" => {
                cfg.reading = if v == "paper_count" {
                    Reading::PaperCount
                } else {
                    Reading::Physical
                }
            }
            "method" => {
                cfg.specimen.method = if v == "settle" {
                    Method::Settle
                } else {
                    Method::Expand
                }
            }
            "timing" => {
                cfg.bond_timing = if v == "after_load" {
                    BondTiming::AfterLoad
                } else {
                    BondTiming::BeforeLoad
                }
            }
            "scale" => {
                let f: f64 = v.parse()?;
                cfg.material.bond.normal_strength *= f;
                cfg.material.bond.shear_strength *= f;
            }
            "l" => cfg.box_side = v.parse()?,
            "h" => cfg.half_height = v.parse()?,
            "rs" => cfg.measurement_radius = v.parse()?,
            "r" => {
                let (a, b) = v.split_once(',').ok_or("r=rmin,rmax")?;
                cfg.specimen.radius_min = a.parse()?;
                cfg.specimen.radius_max = b.parse()?;
            }
            "kbar" => {
                let f: f64 = v.parse()?;
                cfg.material.bond.kn *= f;
                cfg.material.bond.ks *= f;
            }
            "mu_gen" => cfg.specimen.genesis_friction = v.parse()?,
            "kn" => {
                let f: f64 = v.parse()?;
                cfg.material.contact.kn *= f;
                cfg.material.contact.ks *= f;
            }
            "seed" => cfg.specimen.seed = v.parse()?,
            "n" => cfg.specimen.porosity = v.parse()?,
            "gain" => cfg.servo_gain = v.parse()?,
            "envelope" => envelope = v.parse()?,
            "out" => out = Some(v.to_string()),
            "spec" => cache = Some(std::path::PathBuf::from(v)),
            "mu_plate" => cfg.plate_friction = Some(v.parse()?),
            _ => return Err(format!("unknown key {k}").into()),
        }
    }
    let t = Instant::now();
    let spec = match &cache {
        Some(p) if p.with_extension("json").exists() => {
            soildem_lab::specimen_io::load(&p.with_extension("json"))?
        }
        _ => {
            let s = generate_shear_specimen(&cfg, &mut |_| {})?;
            if let Some(p) = &cache {
                soildem_lab::specimen_io::save(&s, p)?;
            }
            s
        }
    };
    let t_gen = t.elapsed().as_secs_f64();
    eprintln!("specimen: {:?} in {t_gen:.1} s", spec.report);
    if envelope > 0 {
        let t = Instant::now();
        let rs = run_shear_envelope(&spec, &cfg, envelope, &|_, _| Box::new(Silent))?;
        let te = t.elapsed().as_secs_f64();
        for r in &rs {
            println!(
                "sigma_n={:.0} peak={:.0} ({:.0} corr) at {:.4} m, residual={:.0}, max servo err={:.4}, I={:.2e}",
                r.normal_stress_target, r.peak_shear_stress, r.peak_shear_stress_corrected, r.peak_displacement,
                r.residual_shear_stress, r.max_servo_error, r.inertial_number
            );
        }
        let f = shear_envelope_fit(&rs)?;
        println!(
            "envelope ({} at a time): {te:.1} s (+ {t_gen:.1} s generation); peak c={:.0} Pa phi={:.1} deg (R2 {:.3}); \
             residual c={:.0} Pa phi={:.1} deg; corrected peak c={:.0} phi={:.1}",
            envelope, f.peak.cohesion, f.peak.friction_angle_deg, f.peak.r_squared, f.residual.cohesion,
            f.residual.friction_angle_deg, f.peak_corrected.cohesion, f.peak_corrected.friction_angle_deg
        );
        return Ok(());
    }
    let t = Instant::now();
    let r = run_shear_test(&spec, &cfg, sigma, &mut Progress(String::new(), -1.0))?;
    let ts = t.elapsed().as_secs_f64();
    println!(
        "balls={} test={ts:.1} s (gen {t_gen:.1} s) consolidation steps={} (converged {}) shearing steps={} dt={:.2e} \
         psps={:.2e}",
        spec.report.balls, r.consolidation_steps, r.consolidation_converged, r.shearing_steps, r.timestep,
        spec.report.balls as f64 * (r.consolidation_steps + r.shearing_steps) as f64 / ts
    );
    println!(
        "peak tau={:.0} Pa at {:.4} m (corrected {:.0}); residual {:.0} Pa (corrected {:.0}); max servo err {:.4} \
         (mean {:.4}); I={:.2e} rho_eff={:.0}; cracks {} of {} bonds; dilation {:.2e} m",
        r.peak_shear_stress, r.peak_displacement, r.peak_shear_stress_corrected, r.residual_shear_stress,
        r.residual_shear_stress_corrected, r.max_servo_error, r.mean_servo_error, r.inertial_number,
        r.effective_density, r.cracks.len(), r.bonds_installed, r.history.last().map_or(0.0, |h| h.platen_displacement)
    );
    for h in r.history.iter().step_by((r.history.len() / 15).max(1)) {
        println!(
            "  d={:.4} tau={:7.0} sig={:7.0} dz={:+.2e} bonds={} cracks={} sph={:?}",
            h.shear_displacement,
            h.shear_stress,
            h.normal_stress,
            h.platen_displacement,
            h.intact_bonds,
            h.cracks,
            h.spheres
                .iter()
                .map(|s| (s.porosity, s.coordination_number, s.sliding_fraction))
                .collect::<Vec<_>>()
        );
    }
    if let Some(p) = out {
        std::fs::write(&p, serde_json::to_string_pretty(&r)?)?;
    }
    Ok(())
}
