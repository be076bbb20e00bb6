//! `soildem bench` without `--pack`: the standard suite of the speed benchmark.
//!
//! The settled packs of `bench/packs` (2,000 and 20,000 balls; the 200,000-ball pack is the 20,000
//! pack tiled 5 × 2, built in memory when `settled200000.csv` is absent, exactly as
//! `bench/packs/tile_pack.py` writes it), each unbonded and fully bonded, on each thread count;
//! every run prints its `RESULT` line (see [`crate::bench`]). The configurations of a pack take
//! turns for `--reps` rounds and each keeps its fastest run; a summary table of those follows:
//! particle-steps per second, bonded / unbonded time, the speed-up over one thread and the memory
//! per ball.

use crate::bench::{run_one, BenchOptions, BenchResult, DENSITY};
use crate::convert::load_packing;
use crate::output::PartFile;
use anyhow::{bail, Result};
use soildem_engine::{Balls, DVec3};
use std::path::{Path, PathBuf};

/// One standard pack: N, file name, box LX, LY, H [m].
pub struct StandardPack {
    /// Number of balls N [-].
    pub n: usize,
    /// File name in the packs folder.
    pub file: &'static str,
    /// Box size along x, LX [m].
    pub lx: f64,
    /// Box size along y, LY [m].
    pub ly: f64,
    /// Box height along z, H [m].
    pub h: f64,
}

/// The standard packs of `bench/packs` and their boxes (bench/README.md).
pub const STANDARD: [StandardPack; 3] = [
    StandardPack {
        n: 2000,
        file: "settled2000.csv",
        lx: 0.0693,
        ly: 0.0693,
        h: 0.1134,
    },
    StandardPack {
        n: 20000,
        file: "settled20000.csv",
        lx: 0.1575,
        ly: 0.1575,
        h: 0.2079,
    },
    StandardPack {
        n: 200000,
        file: "settled200000.csv",
        lx: 0.7875,
        ly: 0.315,
        h: 0.2079,
    },
];

/// Tiles of the 200,000-ball pack along x and y (their pitch is the 20,000 box's side).
const TILES: (usize, usize) = (5, 2);

/// Options of the suite.
#[derive(Debug, Clone)]
pub struct SuiteOptions {
    /// Folder of the standard packs.
    pub packs: PathBuf,
    /// Pack sizes N to run [-].
    pub sizes: Vec<usize>,
    /// Thread counts to run [-].
    pub threads: Vec<usize>,
    /// Run the unbonded packs.
    pub unbonded: bool,
    /// Run the bonded packs.
    pub bonded: bool,
    /// Bond installation gap g_b of the bonded runs [m].
    pub bond_gap: f64,
    /// Particle-steps per timed run (steps = this / N, at least 20) [-].
    pub particle_steps: f64,
    /// Untimed warm-up steps [-].
    pub warmup: u64,
    /// Runs of each configuration, taking turns; the fastest counts [-].
    pub reps: usize,
    /// Also write the results to this CSV file.
    pub csv: Option<PathBuf>,
}

/// The balls of standard pack `p` from folder `dir` (the 200,000-ball pack tiled from the
/// 20,000-ball one when its file is absent).
fn load_standard(dir: &Path, p: &StandardPack) -> Result<Balls> {
    let path = dir.join(p.file);
    let mut balls = Balls::new();
    if path.is_file() {
        load_packing(&path, DENSITY, &mut balls)?;
        return Ok(balls);
    }
    if p.n == 200000 {
        let src = dir.join(STANDARD[1].file);
        if src.is_file() {
            let mut tile = Balls::new();
            load_packing(&src, DENSITY, &mut tile)?;
            let ((nx, ny), pitch) = (TILES, STANDARD[1].lx);
            let mut id = 0;
            for ix in 0..nx {
                for iy in 0..ny {
                    let shift = DVec3::new(ix as f64 * pitch, iy as f64 * pitch, 0.0);
                    for (x, &r) in tile.position.iter().zip(&tile.radius) {
                        id += 1;
                        balls.push(id, *x + shift, r, DENSITY);
                    }
                }
            }
            return Ok(balls);
        }
    }
    bail!(
        "standard pack {} not found: run `soildem bench` from the repository root, pass \
         `--packs DIR` (the folder of settled2000.csv and settled20000.csv), or `--pack FILE` \
         with its box",
        path.display()
    )
}

/// Checks the options; the message names the option, its value and what is allowed.
fn validate(o: &SuiteOptions) -> Result<()> {
    for &n in &o.sizes {
        if !STANDARD.iter().any(|p| p.n == n) {
            bail!(
                "invalid value for `--sizes`: {n} (allowed: 2000, 20000, 200000, the standard \
                 packs; `--pack FILE` runs any other)"
            );
        }
    }
    if o.sizes.is_empty() {
        bail!("invalid value for `--sizes`: empty (allowed: some of 2000, 20000, 200000)");
    }
    if o.threads.is_empty() {
        bail!("invalid value for `--threads`: empty (allowed: a list of counts >= 1, e.g. 1,2)");
    }
    if let Some(&t) = o.threads.iter().find(|&&t| t == 0) {
        bail!("invalid value for `--threads`: {t} (allowed: >= 1)");
    }
    if !(o.particle_steps.is_finite() && o.particle_steps >= 1.0) {
        bail!(
            "invalid value for `--ps`: {} (allowed: >= 1 particle-step)",
            o.particle_steps
        );
    }
    if o.reps == 0 {
        bail!("invalid value for `--reps`: 0 (allowed: >= 1)");
    }
    if !o.unbonded && !o.bonded {
        bail!("`--bonded` and `--unbonded` together leave nothing to run (give one or neither)");
    }
    if let Some(path) = &o.csv {
        // Before the runs (a minute or more): can the file be written at all?
        crate::output::check_writable(path)
            .map_err(|e| anyhow::anyhow!("invalid value for `--csv`: {e:#}"))?;
    }
    Ok(())
}

/// Runs the suite and prints every run and the summary table.
pub fn suite(o: &SuiteOptions) -> Result<Vec<BenchResult>> {
    validate(o)?;
    let mut results = Vec::new();
    for p in STANDARD.iter().filter(|p| o.sizes.contains(&p.n)) {
        let balls = load_standard(&o.packs, p)?;
        let steps = ((o.particle_steps / balls.len() as f64).round() as u64).max(20);
        let mut configs = Vec::new();
        for bonded in [false, true] {
            if (bonded && o.bonded) || (!bonded && o.unbonded) {
                configs.extend(o.threads.iter().map(|&t| (bonded, t)));
            }
        }
        // The configurations take turns, `reps` rounds; each keeps its fastest run (on a shared
        // machine a slow spell then lowers some runs of every configuration alike).
        let mut best: Vec<Option<BenchResult>> = vec![None; configs.len()];
        for _ in 0..o.reps {
            for (slot, &(bonded, threads)) in best.iter_mut().zip(&configs) {
                let run = BenchOptions {
                    lx: p.lx,
                    ly: p.ly,
                    h: p.h,
                    steps,
                    threads,
                    bonded,
                    bond_gap: o.bond_gap,
                    warmup: o.warmup,
                };
                let r = run_one(balls.clone(), &run)?;
                if slot.is_none_or(|b| r.psps > b.psps) {
                    *slot = Some(r);
                }
            }
        }
        results.extend(best.into_iter().flatten());
    }
    println!();
    print!("{}", summary(&results));
    if let Some(path) = &o.csv {
        write_csv(path, &results)?;
        println!("wrote {}", path.display());
    }
    Ok(results)
}

/// The summary table: one row per N and thread count.
pub fn summary(results: &[BenchResult]) -> String {
    let mut out = format!(
        "soildem bench summary (M particle-steps/s, best run of each; bonded/unbonded = ratio of \
         times; speed-up = against one thread; contact laws {} at a time)\n",
        soildem_engine::blocks::lane_width()
    );
    out += &format!(
        "{:>8} {:>7} {:>10} {:>8} {:>16} {:>10} {:>12}\n",
        "N", "threads", "unbonded", "bonded", "bonded/unbonded", "speed-up", "B/ball"
    );
    let find = |n: usize, t: usize, b: bool| {
        results
            .iter()
            .find(|r| r.n == n && r.threads == t && r.bonded == b)
    };
    let mut rows: Vec<(usize, usize)> = Vec::new();
    for r in results {
        if !rows.contains(&(r.n, r.threads)) {
            rows.push((r.n, r.threads));
        }
    }
    for (n, t) in rows {
        let (u, b) = (find(n, t, false), find(n, t, true));
        let m = |r: Option<&BenchResult>| r.map_or("-".into(), |r| format!("{:.2}", r.psps / 1e6));
        let ratio = match (u, b) {
            (Some(u), Some(b)) => format!("{:.2}", u.psps / b.psps),
            _ => "-".into(),
        };
        let speedup = match (u.or(b), find(n, 1, u.is_none())) {
            (Some(r), Some(one)) if t != 1 => format!("{:.2}", r.psps / one.psps),
            _ => "-".into(),
        };
        let mem = u.or(b).map_or(0.0, |r| r.bytes_per_ball);
        out += &format!(
            "{n:>8} {t:>7} {:>10} {:>8} {ratio:>16} {speedup:>10} {mem:>12.0}\n",
            m(u),
            m(b)
        );
    }
    out
}

/// Writes the results as CSV (through a `.part` file renamed when complete).
fn write_csv(path: &Path, results: &[BenchResult]) -> Result<()> {
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty());
    let dir = dir.unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .and_then(|s| s.to_str())
        .ok_or_else(|| anyhow::anyhow!("invalid value for `--csv`: {}", path.display()))?;
    let mut f = PartFile::create(
        dir,
        name,
        "n,threads,bonded,steps,seconds,psps,contacts,bytes_per_ball",
    )?;
    for r in results {
        f.write(&format!(
            "{},{},{},{},{:.6},{:.6e},{},{:.0}\n",
            r.n, r.threads, r.bonded, r.steps, r.seconds, r.psps, r.contacts, r.bytes_per_ball
        ))?;
    }
    f.finish()?;
    Ok(())
}
