//! `soildem bench` without `--pack`: the standard suite of the speed benchmark.
//!
//! The settled packs of `bench/packs` (2,000 and 20,000 balls; the 200,000-ball pack, when
//! `settled200000.csv` is absent, is made as `soildem bench --lattice 200000 ... --settle 30000`
//! makes it, [`crate::bench_pack`], and saved there for the next runs), each unbonded and bonded
//! (once for each gap of
//! `--bond-gap`), on each thread count; every run prints its `RESULT` line (see [`crate::bench`]).
//! The configurations of a pack take turns for `--reps` rounds and each keeps its fastest run; a
//! summary table of those follows: particle-steps per second, bonded / unbonded time for each gap,
//! the speed-up over one thread and the memory per ball.

use crate::bench::{run_one, BenchOptions, BenchResult, DENSITY};
use crate::bench_pack::{lattice, settle, write_pack, STANDARD_SETTLE_STEPS};
use crate::convert::load_packing;
use crate::output::PartFile;
use anyhow::{bail, Result};
use soildem_engine::Balls;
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
    /// Bond installation gaps g_b of the bonded runs [m]: a bonded configuration for each.
    pub bond_gaps: Vec<f64>,
    /// Particle-steps per timed run (steps = this / N, at least 20) [-].
    pub particle_steps: f64,
    /// Untimed warm-up steps [-].
    pub warmup: u64,
    /// Runs of each configuration, taking turns; the fastest counts [-].
    pub reps: usize,
    /// Also write the results to this CSV file.
    pub csv: Option<PathBuf>,
}

/// The balls of standard pack `p` from folder `dir`. The 200,000-ball pack, when its file is
/// absent, is made on `threads` threads ([`make_standard`]) and saved in `dir` for the next runs.
fn load_standard(dir: &Path, p: &StandardPack, threads: usize) -> Result<Balls> {
    let path = dir.join(p.file);
    let mut balls = Balls::new();
    if path.is_file() {
        load_packing(&path, DENSITY, &mut balls)?;
        return Ok(balls);
    }
    if p.n == 200000 && dir.is_dir() {
        eprintln!(
            "{} not found: making it ({} steps of settling on {threads} thread(s), minutes)",
            path.display(),
            STANDARD_SETTLE_STEPS
        );
        let balls = make_standard(p, threads)?;
        match write_pack(&balls, &path) {
            Ok(()) => eprintln!("saved {} for the next runs", path.display()),
            Err(e) => eprintln!("warning: {e:#} (the pack is used from memory)"),
        }
        return Ok(balls);
    }
    bail!(
        "standard pack {} not found: run `soildem bench` from the repository root, pass \
         `--packs DIR` (the folder of settled2000.csv and settled20000.csv), or `--pack FILE` \
         with its box",
        path.display()
    )
}

/// Makes standard pack `p` (the 200,000-ball one): [`lattice`] in its box, [`settle`]d for
/// [`STANDARD_SETTLE_STEPS`] steps on `threads` threads; the same bits on any machine.
pub fn make_standard(p: &StandardPack, threads: usize) -> Result<Balls> {
    let o = BenchOptions {
        lx: p.lx,
        ly: p.ly,
        h: p.h,
        steps: STANDARD_SETTLE_STEPS,
        threads,
        bonded: false,
        bond_gap: 0.0,
        warmup: 0,
        rolling_friction: 0.0,
        hertz_shear_modulus: 0.0,
        periodic: false,
    };
    let balls = lattice(p.n, 0.003, &o)?;
    let mut progress = crate::progress::steps_bar("settling");
    Ok(settle(balls, &o, STANDARD_SETTLE_STEPS, &mut progress)?.0)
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
    if o.bonded && o.bond_gaps.is_empty() {
        bail!("invalid value for `--bond-gap`: empty (allowed: a list of gaps >= 0 m)");
    }
    if let Some(g) = o.bond_gaps.iter().find(|g| !(g.is_finite() && **g >= 0.0)) {
        bail!("invalid value for `--bond-gap`: {g} (allowed: >= 0 m)");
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
    // A missing 200,000-ball pack is made on the most threads the suite runs on.
    let most_threads = o.threads.iter().copied().max().unwrap_or(1);
    for p in STANDARD.iter().filter(|p| o.sizes.contains(&p.n)) {
        let balls = load_standard(&o.packs, p, most_threads)?;
        let steps = ((o.particle_steps / balls.len() as f64).round() as u64).max(20);
        // (bond gap or None for unbonded, threads).
        let mut configs = Vec::new();
        if o.unbonded {
            configs.extend(o.threads.iter().map(|&t| (None, t)));
        }
        if o.bonded {
            for &g in &o.bond_gaps {
                configs.extend(o.threads.iter().map(|&t| (Some(g), t)));
            }
        }
        // The configurations take turns, `reps` rounds; each keeps its fastest run (on a shared
        // machine a slow spell then lowers some runs of every configuration alike).
        let mut best: Vec<Option<BenchResult>> = vec![None; configs.len()];
        for _ in 0..o.reps {
            for (slot, &(gap, threads)) in best.iter_mut().zip(&configs) {
                let run = BenchOptions {
                    lx: p.lx,
                    ly: p.ly,
                    h: p.h,
                    steps,
                    threads,
                    bonded: gap.is_some(),
                    bond_gap: gap.unwrap_or(crate::bench::BOND_GAP),
                    warmup: o.warmup,
                    rolling_friction: 0.0,
                    hertz_shear_modulus: 0.0,
                    periodic: false,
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

/// The summary table: one row per N and thread count, with a bonded column and a bonded /
/// unbonded ratio for each bond gap of the results.
pub fn summary(results: &[BenchResult]) -> String {
    let mut gaps: Vec<f64> = Vec::new();
    for r in results.iter().filter(|r| r.bonded) {
        if !gaps.contains(&r.bond_gap) {
            gaps.push(r.bond_gap);
        }
    }
    let mut out = format!(
        "soildem bench summary (M particle-steps/s, best run of each; bonded/unbonded = ratio of \
         times; speed-up = against one thread; contact laws {} at a time{})\n",
        soildem_engine::blocks::lane_width(),
        match gaps.as_slice() {
            [g] => format!("; bond gap {} mm", g * 1e3),
            _ => String::new(),
        }
    );
    // One gap: the plain titles; several: each bonded column names its gap.
    let label = |g: f64, what: &str| match gaps.len() {
        1 => what.to_string(),
        _ => format!("{what} {}mm", g * 1e3),
    };
    let widths: Vec<(usize, usize)> = gaps
        .iter()
        .map(|&g| {
            (
                label(g, "bonded").len().max(10),
                label(g, "bonded/unbonded").len(),
            )
        })
        .collect();
    out += &format!("{:>8} {:>7} {:>10}", "N", "threads", "unbonded");
    for (&g, &(w1, w2)) in gaps.iter().zip(&widths) {
        out += &format!(
            " {:>w1$} {:>w2$}",
            label(g, "bonded"),
            label(g, "bonded/unbonded")
        );
    }
    out += &format!(" {:>10} {:>12}\n", "speed-up", "B/ball");
    let find = |n: usize, t: usize, gap: Option<f64>| {
        results.iter().find(|r| {
            r.n == n
                && r.threads == t
                && r.bonded == gap.is_some()
                && gap.is_none_or(|g| r.bond_gap == g)
        })
    };
    let mut rows: Vec<(usize, usize)> = Vec::new();
    for r in results {
        if !rows.contains(&(r.n, r.threads)) {
            rows.push((r.n, r.threads));
        }
    }
    let m = |r: Option<&BenchResult>| r.map_or("-".into(), |r| format!("{:.2}", r.psps / 1e6));
    for (n, t) in rows {
        let u = find(n, t, None);
        out += &format!("{n:>8} {t:>7} {:>10}", m(u));
        for (&g, &(w1, w2)) in gaps.iter().zip(&widths) {
            let b = find(n, t, Some(g));
            let ratio = match (u, b) {
                (Some(u), Some(b)) => format!("{:.2}", u.psps / b.psps),
                _ => "-".into(),
            };
            out += &format!(" {:>w1$} {ratio:>w2$}", m(b));
        }
        // The speed-up of the unbonded runs, else of the first gap's.
        let first = if u.is_some() {
            None
        } else {
            gaps.first().copied()
        };
        let speedup = match (find(n, t, first), find(n, 1, first)) {
            (Some(r), Some(one)) if t != 1 => format!("{:.2}", r.psps / one.psps),
            _ => "-".into(),
        };
        let mem = find(n, t, first).map_or(0.0, |r| r.bytes_per_ball);
        out += &format!(" {speedup:>10} {mem:>12.0}\n");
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
        "n,threads,bonded,steps,seconds,psps,contacts,bytes_per_ball,bond_gap",
    )?;
    for r in results {
        // The bond gap only for bonded runs (empty otherwise).
        let gap = if r.bonded {
            r.bond_gap.to_string()
        } else {
            String::new()
        };
        f.write(&format!(
            "{},{},{},{},{:.6},{:.6e},{},{:.0},{gap}\n",
            r.n, r.threads, r.bonded, r.steps, r.seconds, r.psps, r.contacts, r.bytes_per_ball
        ))?;
    }
    f.finish()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn result(threads: usize, gap: Option<f64>, psps: f64) -> BenchResult {
        BenchResult {
            n: 2000,
            threads,
            bonded: gap.is_some(),
            bond_gap: gap.unwrap_or(0.0),
            steps: 100,
            seconds: 2000.0 * 100.0 / psps,
            psps,
            contacts: 4500,
            bytes_per_ball: 944.0,
        }
    }

    #[test]
    fn the_summary_has_a_bonded_column_and_ratio_for_each_gap() {
        let results = [
            result(1, None, 10e6),
            result(2, None, 19e6),
            result(1, Some(1e-4), 6.5e6),
            result(2, Some(1e-4), 12e6),
            result(1, Some(0.0), 8e6),
            result(2, Some(0.0), 15.2e6),
        ];
        let table = summary(&results);
        let lines: Vec<&str> = table.lines().collect();
        assert!(lines[1].contains("bonded/unbonded 0.1mm") && lines[1].contains("bonded 0mm"));
        let row = |t: &str| -> Vec<String> {
            let l = lines
                .iter()
                .find(|l| l.split_whitespace().nth(1) == Some(t))
                .unwrap();
            l.split_whitespace().map(String::from).collect()
        };
        // N, threads, unbonded, bonded and ratio for 0.1 mm, then for 0 mm, speed-up, B/ball.
        assert_eq!(
            row("1"),
            ["2000", "1", "10.00", "6.50", "1.54", "8.00", "1.25", "-", "944"]
        );
        assert_eq!(
            row("2"),
            ["2000", "2", "19.00", "12.00", "1.58", "15.20", "1.25", "1.90", "944"]
        );
        // One gap: the plain titles, the gap in the title line.
        let one = summary(&results[..4]);
        assert!(
            one.lines().next().unwrap().contains("bond gap 0.1 mm"),
            "{one}"
        );
        assert!(one.lines().nth(1).unwrap().ends_with("B/ball"));
        assert_eq!(
            one.lines().nth(2).unwrap().split_whitespace().nth(4),
            Some("1.54")
        );
    }
}
