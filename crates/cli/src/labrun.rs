//! Running several virtual tests side by side: a worker pool over the tests, one progress bar per
//! test on a terminal (plain log lines otherwise), optional VTK snapshots through the lab's observer.

use crate::vtk::VtkSeries;
use anyhow::{Context, Result};
use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde::de::DeserializeOwned;
use soildem_engine::Simulation;
use soildem_lab::observer::Observer;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

/// Options shared by `soildem shear` and `soildem triaxial`.
pub struct EnvelopeOptions {
    /// TOML file overriding any subset of the defaults.
    pub config: Option<PathBuf>,
    /// Output directory.
    pub out: PathBuf,
    /// Stresses of the envelope [Pa] (σ_n or σ3; override the config's list when not empty).
    pub stresses: Vec<f64>,
    /// Tests run side by side (default: the machine's cores).
    pub threads: Option<usize>,
    /// A specimen made by `soildem specimen` (its `.json`), instead of generating one.
    pub specimen: Option<PathBuf>,
    /// Write VTK snapshots of every test.
    pub vtk: bool,
    /// Write every n-th output record as a VTK frame.
    pub vtk_every: usize,
    /// Print nothing but errors and the result line.
    pub quiet: bool,
}

/// Loads a specimen file, or generates one with `generate` (which reports genesis steps, out of
/// `max_steps`) behind a progress display, and logs what was made.
pub fn obtain_specimen(
    file: Option<&Path>,
    max_steps: u64,
    quiet: bool,
    generate: impl FnOnce(&mut dyn FnMut(u64)) -> Result<soildem_lab::Specimen, soildem_lab::LabError>,
) -> Result<soildem_lab::Specimen> {
    if let Some(f) = file {
        return Ok(soildem_lab::specimen_io::load(f)?);
    }
    let t0 = Instant::now();
    let mut obs = TestObserver::new("specimen", multi_progress(quiet).as_ref(), None, quiet);
    let cap = max_steps.max(1) as f64;
    let s = generate(&mut |d| obs.progress("generation", d as f64 / cap))?;
    obs.finish()?;
    if !quiet {
        eprintln!(
            "specimen: {} balls, porosity {:.4}, coordination {:.2}, bulk density {:.0} kg/m3 ({:.1} s)",
            s.report.balls,
            s.report.porosity,
            s.report.coordination_number,
            s.report.bulk_density,
            t0.elapsed().as_secs_f64()
        );
    }
    Ok(s)
}

/// Reads a TOML configuration that overrides any subset of the defaults; unknown keys are errors.
pub fn load_config<T: DeserializeOwned>(path: &Path) -> Result<T> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    toml::from_str(&text).map_err(|e| anyhow::anyhow!("{}: {}", path.display(), e))
}

/// Progress of one test: a bar, periodic log lines, or nothing.
pub struct TestObserver {
    name: String,
    bar: Option<ProgressBar>,
    t0: Instant,
    next_log: f64,
    phase: String,
    vtk: Option<(PathBuf, Option<VtkSeries>)>,
    vtk_error: Option<anyhow::Error>,
    vtk_every: usize,
    snapshots: usize,
    quiet: bool,
}

impl TestObserver {
    /// The name labels the bar and the log lines; `vtk_dir` enables VTK snapshots.
    pub fn new(
        name: &str,
        multi: Option<&MultiProgress>,
        vtk_dir: Option<PathBuf>,
        quiet: bool,
    ) -> Self {
        let bar = multi.map(|m| {
            let pb = m.add(ProgressBar::new(1000));
            pb.set_style(
                ProgressStyle::with_template(
                    "{prefix:>14} {msg:<14} [{bar:30}] {percent:>3}%  {elapsed_precise}  ETA {eta}",
                )
                .unwrap_or_else(|_| ProgressStyle::default_bar())
                .progress_chars("=> "),
            );
            pb.set_prefix(name.to_string());
            pb
        });
        Self {
            name: name.to_string(),
            bar,
            t0: Instant::now(),
            next_log: 0.0,
            phase: String::new(),
            vtk: vtk_dir.map(|d| (d, None)),
            vtk_error: None,
            vtk_every: 1,
            snapshots: 0,
            quiet,
        }
    }

    /// Writes only every `n`-th snapshot (the first always) to VTK.
    pub fn with_vtk_every(mut self, n: usize) -> Self {
        self.vtk_every = n.max(1);
        self
    }

    /// Closes the VTK series (writing its .pvd) and the bar; returns the first VTK error, if any.
    pub fn finish(mut self) -> Result<()> {
        if let Some(bar) = &self.bar {
            bar.finish_with_message("done");
        }
        if let Some(e) = self.vtk_error.take() {
            return Err(e);
        }
        if let Some((_, Some(series))) = self.vtk.take() {
            series.finish()?;
        }
        Ok(())
    }
}

impl Observer for TestObserver {
    fn progress(&mut self, phase: &str, fraction: f64) {
        if phase != self.phase {
            self.phase = phase.to_string();
            self.next_log = 0.0;
            if let Some(bar) = &self.bar {
                bar.set_message(phase.to_string());
                bar.reset_eta();
            }
        }
        let f = fraction.clamp(0.0, 1.0);
        if let Some(bar) = &self.bar {
            bar.set_position((f * 1000.0) as u64);
        } else if !self.quiet && f >= self.next_log {
            let el = self.t0.elapsed().as_secs_f64();
            eprintln!(
                "[{}] {} {:.0}% (elapsed {:.1} s)",
                self.name,
                phase,
                100.0 * f,
                el
            );
            self.next_log = (f + 0.25).min(1.0).max(self.next_log + 0.25);
        }
    }

    fn snapshot(&mut self, sim: &Simulation, _phase: &str) {
        let k = self.snapshots;
        self.snapshots += 1;
        if self.vtk_error.is_some() || !k.is_multiple_of(self.vtk_every) {
            return;
        }
        if let Some((dir, series)) = &mut self.vtk {
            let r = (|| -> Result<()> {
                if series.is_none() {
                    *series = Some(VtkSeries::new(dir, sim)?);
                }
                series.as_mut().unwrap().write_step(sim)
            })();
            if let Err(e) = r {
                self.vtk_error = Some(e);
            }
        }
    }

    fn note(&mut self, message: &str) {
        match &self.bar {
            Some(bar) => bar.println(format!("[{}] {}", self.name, message)),
            None if !self.quiet => eprintln!("[{}] {}", self.name, message),
            None => {}
        }
    }
}

/// A multi-bar display when stderr is a terminal and not quiet.
pub fn multi_progress(quiet: bool) -> Option<MultiProgress> {
    (!quiet && std::io::stderr().is_terminal())
        .then(|| MultiProgress::with_draw_target(ProgressDrawTarget::stderr()))
}

/// Runs `job(i)` for i in 0..n on `workers` threads, in order of i; results keep that order.
pub fn run_parallel<T: Send>(
    n: usize,
    workers: usize,
    job: impl Fn(usize) -> Result<T> + Sync,
) -> Vec<Result<T>> {
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Result<T>>>> = Mutex::new((0..n).map(|_| None).collect());
    std::thread::scope(|s| {
        for _ in 0..workers.clamp(1, n.max(1)) {
            s.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::SeqCst);
                if i >= n {
                    break;
                }
                let r = job(i);
                results.lock().unwrap()[i] = Some(r);
            });
        }
    });
    results
        .into_inner()
        .unwrap()
        .into_iter()
        .map(|r| r.unwrap_or_else(|| Err(anyhow::anyhow!("test did not run"))))
        .collect()
}

/// Removes what an earlier envelope left in `out`, so that a run that fails or is interrupted never
/// leaves a mixed set that looks complete: `summary.json`, `run.json`, and in every test folder
/// `<prefix>_<σ>Pa` the files a test writes (its `result.json`, CSVs, `.part` files and VTK frames);
/// a test folder left empty is removed. Files of other names are left alone.
fn clear_old_envelope(out: &Path) -> Result<()> {
    let remove = |p: &Path| -> Result<()> {
        match std::fs::remove_file(p) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                Err(e).with_context(|| format!("cannot remove old output {}", p.display()))
            }
            _ => Ok(()),
        }
    };
    remove(&out.join("summary.json"))?;
    remove(&out.join("run.json"))?;
    let Ok(entries) = std::fs::read_dir(out) else {
        return Ok(());
    };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let test = name.ends_with("Pa") && name.contains('_') && e.path().is_dir();
        if !test {
            continue;
        }
        let dir = e.path();
        for f in ["result.json", "history.csv", "cracks.csv"] {
            remove(&dir.join(f))?;
            remove(&dir.join(format!("{f}.part")))?;
        }
        let vtk = dir.join("vtk");
        crate::output::clear_old_outputs(&vtk)?;
        remove(&vtk.join("series.pvd.part"))?;
        // Empty folders only: anything else the user put there stays.
        std::fs::remove_dir(vtk.join("vtk")).ok();
        std::fs::remove_dir(&vtk).ok();
        std::fs::remove_dir(&dir).ok();
    }
    Ok(())
}

/// Runs one test per stress of an envelope side by side: each gets its folder `out/<name>`, an
/// observer (progress bar, optional VTK), and `write` stores its files. Returns the results in the
/// order of the stresses, or the first failure naming its stress.
pub fn run_envelope<R: Send>(
    o: &EnvelopeOptions,
    label: &str,
    stresses: &[f64],
    names: &[String],
    test: impl Fn(f64, &mut TestObserver) -> Result<R, soildem_lab::LabError> + Sync,
    write: impl Fn(&Path, &R) -> Result<()> + Sync,
) -> Result<Vec<R>> {
    clear_old_envelope(&o.out)?;
    let multi = multi_progress(o.quiet);
    let results = run_parallel(stresses.len(), workers(o.threads), |i| {
        let dir = o.out.join(&names[i]);
        let vtk = o.vtk.then(|| dir.join("vtk"));
        let mut obs =
            TestObserver::new(&names[i], multi.as_ref(), vtk, o.quiet).with_vtk_every(o.vtk_every);
        let r = test(stresses[i], &mut obs);
        obs.finish()?;
        let r = r?;
        // Made once the test has a result: a test refused or failed leaves no empty folder.
        std::fs::create_dir_all(&dir)
            .with_context(|| format!("cannot create {}", dir.display()))?;
        write(&dir, &r)?;
        Ok(r)
    });
    let mut ok = Vec::with_capacity(results.len());
    for (i, r) in results.into_iter().enumerate() {
        match r {
            Ok(r) => ok.push(r),
            Err(e) => anyhow::bail!("{label} test at {} Pa failed: {e:#}", stresses[i]),
        }
    }
    Ok(ok)
}

/// Number of worker threads to use: the option, or the machine's cores.
pub fn workers(threads: Option<usize>) -> usize {
    threads
        .unwrap_or_else(|| {
            std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(1)
        })
        .max(1)
}

/// A name for a test at stress `s` [Pa], e.g. `sigma_48700Pa`.
pub fn test_name(prefix: &str, s: f64) -> String {
    format!("{prefix}_{:.0}Pa", s)
}

#[cfg(test)]
mod tests {
    use super::clear_old_envelope;

    /// An earlier envelope's files go, the user's own files stay (and keep their folders).
    #[test]
    fn old_envelope_outputs_are_removed_and_other_files_kept() {
        let d = tempfile::tempdir().unwrap();
        let out = d.path();
        let put = |p: &str| {
            let p = out.join(p);
            std::fs::create_dir_all(p.parent().unwrap()).unwrap();
            std::fs::write(p, "x").unwrap();
        };
        for f in [
            "summary.json",
            "run.json",
            "sigma_50000Pa/result.json",
            "sigma_50000Pa/history.csv",
            "sigma_50000Pa/cracks.csv.part",
            "sigma_50000Pa/vtk/series.pvd",
            "sigma_50000Pa/vtk/vtk/balls_000001.vtp",
            "sigma_80000Pa/result.json",
            "sigma_80000Pa/notes.txt",
            "mine.txt",
        ] {
            put(f);
        }
        clear_old_envelope(out).unwrap();
        let left: Vec<String> = walk(out);
        assert_eq!(left, ["mine.txt", "sigma_80000Pa/notes.txt"], "{left:?}");
        // Nothing there: nothing to do.
        clear_old_envelope(&out.join("absent")).unwrap();
    }

    fn walk(root: &std::path::Path) -> Vec<String> {
        let mut v = Vec::new();
        let mut stack = vec![root.to_path_buf()];
        while let Some(d) = stack.pop() {
            for e in std::fs::read_dir(&d).unwrap().flatten() {
                if e.path().is_dir() {
                    stack.push(e.path());
                } else {
                    let rel = e.path().strip_prefix(root).unwrap().to_path_buf();
                    v.push(rel.to_string_lossy().into_owned());
                }
            }
        }
        v.sort();
        v
    }
}
