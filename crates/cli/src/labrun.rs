//! Running several virtual tests side by side: a worker pool over the tests, their specimen, their
//! output folder and what `--resume` checks (the progress display is in `crate::progress`).

use crate::progress::{multi_progress, TestObserver};
use anyhow::{Context, Result};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use soildem_lab::observer::Observer;
use soildem_lab::resume::TestIdentity;
use soildem_lab::LabError;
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
    /// Continue the envelope an interrupted run left in `out`: finished tests are kept, tests with
    /// a checkpoint go on from it, the others start.
    pub resume: bool,
    /// Save each running test's checkpoint every this many seconds of wall time; 0 saves only on
    /// an interrupt [s].
    pub checkpoint_every: f64,
}

/// Generates a specimen with `generate` behind a progress display and logs what was made.
/// `generate` reports to the observer it is given, offers it checkpoints, and goes on from the
/// checkpoint (bytes and file) it is given, if any. The generation saves its checkpoint to
/// `checkpoint` at Ctrl-C or SIGTERM (and stops: the error names `continue_with`) and every
/// `every_s` seconds of wall time if > 0; with `resume`, it goes on from that file if there is
/// one. The checkpoint is left in place: the caller removes it once the specimen is saved.
pub fn generate_specimen(
    quiet: bool,
    checkpoint: &Path,
    every_s: f64,
    resume: bool,
    continue_with: &str,
    generate: impl FnOnce(
        &mut dyn Observer,
        Option<(&[u8], &Path)>,
    ) -> Result<soildem_lab::Specimen, LabError>,
) -> Result<soildem_lab::Specimen> {
    crate::interrupt::watch();
    let saved = saved_checkpoint(resume, checkpoint)?;
    let t0 = Instant::now();
    let mut obs = TestObserver::new("specimen", multi_progress(quiet).as_ref(), None, quiet)
        .with_checkpoints(checkpoint.to_path_buf(), every_s);
    if saved.is_some() {
        obs.note(&format!("resuming from {}", checkpoint.display()));
    }
    let s = match generate(&mut obs, saved.as_deref().map(|b| (b, checkpoint))) {
        Err(LabError::Interrupted { step, .. }) => {
            obs.abandon()?;
            return Err(crate::interrupt::Interrupted {
                message: format!(
                    "interrupted: the specimen generation saved at step {step} ({}); continue \
                     with {continue_with}",
                    checkpoint.display()
                ),
            }
            .into());
        }
        r => {
            obs.finish()?;
            r?
        }
    };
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
    if s.report.coordination_number < 1.0 {
        // Printed even with --quiet: the tests would start from a loose cloud.
        eprintln!(
            "warning: the specimen is not jammed (coordination {:.2}: its balls hardly touch at \
             porosity {:.4}); its tests begin by compacting it. For a specimen at rest in contact, \
             lower specimen.porosity or raise specimen.genesis_friction",
            s.report.coordination_number, s.report.porosity
        );
    }
    Ok(s)
}

/// The bytes of the checkpoint at `path` when resuming (`resume`) and there is one; `None`
/// otherwise. A checkpoint that exists but cannot be read is an error.
fn saved_checkpoint(resume: bool, path: &Path) -> Result<Option<Vec<u8>>> {
    if !resume {
        return Ok(None);
    }
    match std::fs::read(path) {
        Ok(bytes) => Ok(Some(bytes)),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(e).with_context(|| format!("cannot read {}", path.display())),
    }
}

/// Name of the file, in the output directory, that says which envelope its test folders belong to.
pub const ENVELOPE: &str = "envelope.json";

/// What must be the same for `--resume` to go on with an envelope (checked before anything runs).
#[derive(Debug, Serialize, Deserialize, PartialEq)]
struct EnvelopeIdentity {
    /// `shear` or `triaxial`.
    command: String,
    /// The configuration ([`soildem_lab::resume::identity_config`]).
    config: String,
    /// The `--specimen` file (canonical path), if one was given.
    specimen_file: Option<String>,
    /// `--vtk`, and `--vtk-every` with it (0 without).
    vtk: bool,
    vtk_every: usize,
}

impl EnvelopeIdentity {
    fn new(o: &EnvelopeOptions, command: &str, config: String) -> Self {
        Self {
            command: command.to_string(),
            config,
            specimen_file: o.specimen.as_ref().map(|p| {
                std::fs::canonicalize(p)
                    .unwrap_or_else(|_| p.clone())
                    .display()
                    .to_string()
            }),
            vtk: o.vtk,
            vtk_every: if o.vtk { o.vtk_every } else { 0 },
        }
    }

    /// The first difference of `self` (asked for now) from `saved`, in words.
    fn difference(&self, saved: &EnvelopeIdentity) -> Option<String> {
        if self.command != saved.command {
            return Some(format!(
                "it holds a `soildem {}` envelope, not `soildem {}`",
                saved.command, self.command
            ));
        }
        match (&self.specimen_file, &saved.specimen_file) {
            (None, Some(f)) => {
                return Some(format!(
                    "the interrupted run used `--specimen {f}`: pass it again"
                ))
            }
            (Some(_), None) => {
                return Some(
                    "the interrupted run generated its specimen (specimen.json there): leave \
                     out --specimen"
                        .to_string(),
                )
            }
            (Some(a), Some(b)) if a != b => {
                return Some(format!(
                    "the interrupted run used `--specimen {b}`, not {a}"
                ))
            }
            _ => {}
        }
        if (self.vtk, self.vtk_every) != (saved.vtk, saved.vtk_every) {
            let show = |v: bool, e: usize| {
                if v {
                    format!("--vtk --vtk-every {e}")
                } else {
                    "no --vtk".to_string()
                }
            };
            return Some(format!(
                "the interrupted run had {}, this one {}",
                show(saved.vtk, saved.vtk_every),
                show(self.vtk, self.vtk_every)
            ));
        }
        soildem_lab::resume::config_difference(&self.config, &saved.config)
    }
}

/// Makes the output directory ready for the envelope `command` with the configuration `config`
/// ([`soildem_lab::resume::identity_config`]): a new envelope first removes what an earlier one
/// left there ([`clear_old_envelope`]) and records which envelope it is (`envelope.json`); a
/// resumed one (`--resume`) must find the same envelope there (the same configuration, specimen
/// and VTK options: a difference is refused, named, before anything runs) and removes nothing
/// (once every saved test is checked, [`run_envelope`] removes the envelope's own files, written
/// again at its end).
pub fn prepare_out(o: &EnvelopeOptions, command: &str, config: String) -> Result<()> {
    let id = EnvelopeIdentity::new(o, command, config);
    let path = o.out.join(ENVELOPE);
    if o.resume {
        if !o.out.exists() {
            anyhow::bail!(
                "nothing to resume: the output directory {} does not exist",
                o.out.display()
            );
        }
        if !o.out.is_dir() {
            anyhow::bail!("nothing to resume: {} is not a directory", o.out.display());
        }
        let saved: EnvelopeIdentity = std::fs::read_to_string(&path)
            .ok()
            .and_then(|t| serde_json::from_str(&t).ok())
            .ok_or_else(|| {
                anyhow::anyhow!(
                    "nothing to resume in {}: no readable {ENVELOPE} (the folder was not written \
                     by `soildem {command}`)",
                    o.out.display()
                )
            })?;
        if let Some(d) = id.difference(&saved) {
            anyhow::bail!(
                "cannot resume the envelope in {}: {d}; run `soildem {command}` without --resume \
                 to start it again",
                o.out.display()
            );
        }
        return Ok(());
    }
    crate::labout::ensure_dir(&o.out)?;
    clear_old_envelope(&o.out, o.specimen.as_deref())?;
    let text = serde_json::to_string_pretty(&id)?;
    soildem_engine::checkpoint::write_atomic(&path, text.as_bytes())
        .with_context(|| format!("cannot write {}", path.display()))
}

/// A configuration error `e`, saying that its key `key` was given by the option `option` when
/// `given` (a stress list from the command line replaces the configuration's).
pub fn named_option(e: LabError, given: bool, key: &str, option: &str) -> anyhow::Error {
    if given && e.to_string().contains(key) {
        anyhow::anyhow!("{e} (given by `{option}`)")
    } else {
        e.into()
    }
}

/// The `--specimen` file, if one is given, loaded and checked against the test by `fits` and
/// against the configuration's grain density `density` [kg/m³] before anything is written (a
/// missing or unfitting file leaves no output directory behind).
pub fn given_specimen(
    o: &EnvelopeOptions,
    density: f64,
    fits: impl Fn(&soildem_lab::Specimen) -> Result<(), LabError>,
) -> Result<Option<soildem_lab::Specimen>> {
    let Some(f) = &o.specimen else {
        return Ok(None);
    };
    let s = soildem_lab::specimen_io::load(f)?;
    let unfit =
        |e: String| anyhow::anyhow!("the specimen {} does not fit this test: {e}", f.display());
    fits(&s).map_err(|e| unfit(e.to_string()))?;
    if (s.density - density).abs() > 1e-9 * density {
        return Err(unfit(format!(
            "it was made with a grain density of {} kg/m³, the configuration's `material.density` \
             is {density} kg/m³ (make the specimen with this configuration, or set the density it \
             was made with)",
            s.density
        )));
    }
    Ok(Some(s))
}

/// Name of the checkpoint of a specimen generation in progress, in an envelope's output directory.
pub const SPECIMEN_CHECKPOINT: &str = "specimen.checkpoint";

/// The specimen of the envelope `command`: the `--specimen` file; when resuming, the one the
/// interrupted run generated and saved in the output directory; otherwise generated
/// ([`generate_specimen`]: saved at an interrupt as `specimen.checkpoint`, and resumed from it)
/// and saved there as `specimen.json` + `specimen.csv`.
pub fn envelope_specimen(
    o: &EnvelopeOptions,
    command: &str,
    generate: impl FnOnce(
        &mut dyn Observer,
        Option<(&[u8], &Path)>,
    ) -> Result<soildem_lab::Specimen, LabError>,
) -> Result<soildem_lab::Specimen> {
    if let Some(f) = &o.specimen {
        return Ok(soildem_lab::specimen_io::load(f)?);
    }
    let stem = o.out.join(SPECIMEN_STEM);
    let (_, json) = soildem_lab::specimen_io::specimen_paths(&stem);
    if o.resume && json.is_file() {
        if !o.quiet {
            eprintln!("specimen: {} (saved by the earlier run)", json.display());
        }
        return Ok(soildem_lab::specimen_io::load(&json)?);
    }
    let ck = o.out.join(SPECIMEN_CHECKPOINT);
    let again = resume_command(command, &o.out);
    let s = generate_specimen(o.quiet, &ck, o.checkpoint_every, o.resume, &again, generate)?;
    soildem_lab::specimen_io::save(&s, &stem)?;
    remove_if_present(&ck)?;
    Ok(s)
}

/// Reads a TOML configuration that overrides any subset of the defaults; unknown keys are errors.
pub fn load_config<T: DeserializeOwned>(path: &Path) -> Result<T> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    toml::from_str(&text).map_err(|e| anyhow::anyhow!("{}: {}", path.display(), e))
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

/// Removes the file `p` if it is there.
pub fn remove_if_present(p: &Path) -> Result<()> {
    match std::fs::remove_file(p) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
            Err(e).with_context(|| format!("cannot remove old output {}", p.display()))
        }
        _ => Ok(()),
    }
}

/// Removes what an earlier envelope left in `out`, so that a run that fails or is interrupted never
/// leaves a mixed set that looks complete: `summary.json`, `run.json`, and in every test folder
/// `<prefix>_<σ>Pa` the files a test writes (its `result.json`, CSVs, `.part` files and VTK frames);
/// a test folder left empty is removed. Files of other names are left alone.
fn clear_old_envelope(out: &Path, keep: Option<&Path>) -> Result<()> {
    let remove = remove_if_present;
    remove(&out.join("summary.json"))?;
    remove(&out.join("run.json"))?;
    remove(&out.join(ENVELOPE))?;
    remove(&out.join(SPECIMEN_CHECKPOINT))?;
    remove(&out.join(format!("{SPECIMEN_CHECKPOINT}.tmp")))?;
    for plot in crate::plots::FILES {
        remove(&out.join(plot))?;
    }
    let (csv, json) = soildem_lab::specimen_io::specimen_paths(&out.join(SPECIMEN_STEM));
    let same = |a: &Path, b: &Path| {
        std::fs::canonicalize(a)
            .ok()
            .is_some_and(|a| std::fs::canonicalize(b).ok() == Some(a))
    };
    // Not the specimen this run is about to read (`--specimen DIR/specimen.json`).
    if !keep.is_some_and(|k| same(k, &json)) {
        remove(&csv)?;
        remove(&json)?;
    }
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
        for f in [TEST_IDENTITY, TEST_CHECKPOINT, "checkpoint.bin.tmp"] {
            remove(&dir.join(f))?;
        }
        let vtk = dir.join("vtk");
        crate::output::clear_old_outputs(&vtk, true)?;
        remove(&vtk.join("series.pvd.part"))?;
        // Empty folders only: anything else the user put there stays.
        std::fs::remove_dir(vtk.join("vtk")).ok();
        std::fs::remove_dir(&vtk).ok();
        std::fs::remove_dir(&dir).ok();
    }
    Ok(())
}

/// Name of a running test's checkpoint in its folder.
pub const TEST_CHECKPOINT: &str = "checkpoint.bin";
/// Name of the file that marks a test as finished: its identity, written after its results.
pub const TEST_IDENTITY: &str = "identity.json";
/// Stem of the specimen an envelope generated, saved in its output directory.
pub const SPECIMEN_STEM: &str = "specimen";

/// What became of one test of an envelope.
enum Outcome<R> {
    /// Run (from the start or from a checkpoint) to its end.
    Done(R),
    /// Finished by an earlier run and kept (`--resume`).
    Kept(R),
    /// Saved a checkpoint and stopped at an interrupt.
    Interrupted,
    /// Not started because of an interrupt.
    NotStarted,
}

/// Refuses to resume when what is saved in the test folder `dir` (a finished test's identity, a
/// checkpoint) belongs to another test than `id`, naming the first difference.
fn check_saved(dir: &Path, id: &TestIdentity, command: &str) -> Result<()> {
    let again = format!("run `soildem {command}` without --resume to start the envelope again");
    if let Ok(text) = std::fs::read_to_string(dir.join(TEST_IDENTITY)) {
        if let Ok(saved) = serde_json::from_str::<TestIdentity>(&text) {
            if let Some(d) = id.difference(&saved) {
                anyhow::bail!(
                    "cannot resume: the finished test in {} is not the one asked for ({d}); {again}",
                    dir.display()
                );
            }
        }
    }
    let ck = dir.join(TEST_CHECKPOINT);
    match std::fs::read(&ck) {
        Ok(bytes) => {
            let saved = soildem_lab::resume::saved_identity(&bytes, &ck).map_err(|e| {
                let why = match e {
                    LabError::Resume(m) => m,
                    other => other.to_string(),
                };
                anyhow::anyhow!(
                    "cannot resume: {why}; remove that file to run its test again from the start, \
                     or {again}"
                )
            })?;
            if let Some(d) = id.difference(&saved) {
                anyhow::bail!(
                    "cannot resume: the checkpoint {} belongs to another test ({d}); {again}",
                    ck.display()
                );
            }
            Ok(())
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(e).with_context(|| format!("cannot read {}", ck.display())),
    }
}

/// The result of the finished test in `dir`, if its identity file says it is the test `id` (as
/// [`check_saved`] made sure) and its `result.json` reads back.
fn finished<R: DeserializeOwned>(dir: &Path, id: &TestIdentity) -> Option<R> {
    let text = std::fs::read_to_string(dir.join(TEST_IDENTITY)).ok()?;
    let saved = serde_json::from_str::<TestIdentity>(&text).ok()?;
    if id.difference(&saved).is_some() {
        return None;
    }
    let text = std::fs::read_to_string(dir.join("result.json")).ok()?;
    serde_json::from_str::<R>(&text).ok()
}

/// Runs one test per stress of an envelope side by side: each gets its folder `out/<name>`, an
/// observer (progress bar, optional VTK, checkpoints), and `write` stores its files. With
/// `o.resume`, a test already finished in `out` (by its identity, `identity(σ)`) is kept and a
/// test with a checkpoint goes on from it. An interrupt makes every running test save its
/// checkpoint and stop; the error then says how to continue. Returns the results in the order of
/// the stresses, or the first failure naming its stress.
#[allow(clippy::too_many_arguments)]
pub fn run_envelope<R: Send + DeserializeOwned>(
    o: &EnvelopeOptions,
    command: &str,
    label: &str,
    stresses: &[f64],
    names: &[String],
    identity: impl Fn(f64) -> TestIdentity + Sync,
    test: impl Fn(f64, &mut TestObserver, Option<(&[u8], &Path)>) -> Result<R, LabError> + Sync,
    write: impl Fn(&Path, &R) -> Result<()> + Sync,
) -> Result<Vec<R>> {
    if o.resume {
        // Every saved test must be the one asked for before any test runs.
        for (i, name) in names.iter().enumerate() {
            check_saved(&o.out.join(name), &identity(stresses[i]), command)?;
        }
        // Then the envelope's own files go: they are written again at its end.
        for f in ["summary.json", "run.json"]
            .into_iter()
            .chain(crate::plots::FILES)
        {
            remove_if_present(&o.out.join(f))?;
        }
    }
    crate::interrupt::watch();
    let multi = multi_progress(o.quiet);
    let results = run_parallel(stresses.len(), workers(o.threads), |i| {
        let dir = o.out.join(&names[i]);
        let id = identity(stresses[i]);
        if o.resume {
            if let Some(r) = finished::<R>(&dir, &id) {
                if !o.quiet {
                    eprintln!("[{}] finished earlier: kept", names[i]);
                }
                // Its files again from its result (one may have been lost), and no stale checkpoint.
                write(&dir, &r)?;
                for f in [TEST_CHECKPOINT, "checkpoint.bin.tmp"] {
                    std::fs::remove_file(dir.join(f)).ok();
                }
                return Ok(Outcome::Kept(r));
            }
        }
        if crate::interrupt::requested() {
            return Ok(Outcome::NotStarted);
        }
        let ck = dir.join(TEST_CHECKPOINT);
        let saved = saved_checkpoint(o.resume, &ck)?;
        let vtk = o.vtk.then(|| dir.join("vtk"));
        let mut obs = TestObserver::new(&names[i], multi.as_ref(), vtk, o.quiet)
            .with_vtk_every(o.vtk_every)
            .with_checkpoints(ck.clone(), o.checkpoint_every);
        let saved = saved.as_deref().map(|b| (b, ck.as_path()));
        let r = match test(stresses[i], &mut obs, saved) {
            Err(LabError::Interrupted { .. }) => {
                // The VTK series stays a `.part` file, continued on resume.
                obs.abandon()?;
                return Ok(Outcome::Interrupted);
            }
            Err(e) => {
                obs.finish()?;
                return Err(e.into());
            }
            Ok(r) => r,
        };
        // Made once the test has a result: a test refused or failed leaves no empty folder.
        std::fs::create_dir_all(&dir)
            .with_context(|| format!("cannot create {}", dir.display()))?;
        write(&dir, &r)?;
        // The series is finished after the results: if this fails, the checkpoint stays, and a
        // resume continues the series from its `.part` file.
        obs.finish()?;
        let text = serde_json::to_string_pretty(&id)?;
        soildem_engine::checkpoint::write_atomic(&dir.join(TEST_IDENTITY), text.as_bytes())
            .with_context(|| format!("cannot write {}", dir.join(TEST_IDENTITY).display()))?;
        remove_if_present(&ck)?;
        Ok(Outcome::Done(r))
    });
    let mut ok = Vec::with_capacity(results.len());
    let (mut saved, mut waiting) = (Vec::new(), 0);
    for (i, r) in results.into_iter().enumerate() {
        match r {
            Ok(Outcome::Done(r) | Outcome::Kept(r)) => ok.push(r),
            Ok(Outcome::Interrupted) => saved.push(names[i].as_str()),
            Ok(Outcome::NotStarted) => waiting += 1,
            Err(e) => anyhow::bail!("{label} test at {} Pa failed: {e:#}", stresses[i]),
        }
    }
    if !saved.is_empty() || waiting > 0 {
        return Err(crate::interrupt::Interrupted {
            message: format!(
                "interrupted: {} finished, {} saved ({}), {waiting} not started; continue with {}",
                ok.len(),
                saved.len(),
                saved
                    .iter()
                    .map(|n| format!("{n}/{TEST_CHECKPOINT}"))
                    .collect::<Vec<_>>()
                    .join(", "),
                resume_command(command, &o.out)
            ),
        }
        .into());
    }
    Ok(ok)
}

/// The command line that continues this one, in backquotes: its own arguments with `--resume`
/// (or, if they cannot be read, the command and `--out` with a reminder to give the same options).
pub fn resume_command(command: &str, out: &Path) -> String {
    let quote = |a: String| {
        if a.is_empty() || a.contains(|c: char| c.is_whitespace() || "'\"$`\\".contains(c)) {
            format!("'{}'", a.replace('\'', r"'\''"))
        } else {
            a
        }
    };
    let args: Option<Vec<String>> = std::env::args_os()
        .skip(1)
        .map(|a| a.into_string().ok())
        .collect();
    match args {
        Some(mut args) if args.first().map(String::as_str) == Some(command) => {
            if !args.iter().any(|a| a == "--resume") {
                args.push("--resume".into());
            }
            let line: Vec<String> = std::iter::once("soildem".to_string())
                .chain(args.into_iter().map(quote))
                .collect();
            format!("`{}`", line.join(" "))
        }
        _ => format!(
            "`soildem {command} --resume --out {}` and the same options as before",
            out.display()
        ),
    }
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
        clear_old_envelope(out, None).unwrap();
        let left: Vec<String> = walk(out);
        assert_eq!(left, ["mine.txt", "sigma_80000Pa/notes.txt"], "{left:?}");
        // Nothing there: nothing to do.
        clear_old_envelope(&out.join("absent"), None).unwrap();
        // The generated specimen goes, unless it is the `--specimen` this run reads.
        for f in [
            "specimen.json",
            "specimen.csv",
            "envelope.json",
            "shear_curves.svg",
        ] {
            put(f);
        }
        clear_old_envelope(out, Some(&out.join("specimen.json"))).unwrap();
        assert_eq!(
            walk(out),
            [
                "mine.txt",
                "sigma_80000Pa/notes.txt",
                "specimen.csv",
                "specimen.json"
            ]
        );
        clear_old_envelope(out, None).unwrap();
        assert_eq!(walk(out), ["mine.txt", "sigma_80000Pa/notes.txt"]);
    }

    /// A test resumed after its last snapshot still ends with a finished series: the frames up to
    /// the checkpoint from the `.part` list (or from `series.pvd`, if the interrupted run had
    /// finished it), those after it removed.
    #[test]
    fn a_series_resumed_after_its_last_snapshot_is_finished() {
        use soildem_lab::observer::Observer;
        let d = tempfile::tempdir().unwrap();
        let dir = d.path().join("vtk");
        std::fs::create_dir_all(dir.join("vtk")).unwrap();
        let mut list =
            String::from("<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\">\n<Collection>\n");
        for step in [0u64, 100, 200] {
            let f = format!("vtk/balls_{step:09}.vtp");
            std::fs::write(dir.join(&f), "x").unwrap();
            list.push_str(&format!(
                "<DataSet timestep=\"{step}\" group=\"\" part=\"0\" name=\"balls\" file=\"{f}\"/>\n"
            ));
        }
        list.push_str("</Collection>\n</VTKFile>\n");
        for name in ["series.pvd.part", "series.pvd"] {
            std::fs::remove_file(dir.join("series.pvd.part")).ok();
            std::fs::remove_file(dir.join("series.pvd")).ok();
            std::fs::write(dir.join(name), &list).unwrap();
            let mut obs = super::TestObserver::new("t", None, Some(dir.clone()), true);
            obs.resumed(150, 2);
            obs.finish().unwrap();
            let pvd = std::fs::read_to_string(dir.join("series.pvd")).unwrap();
            assert!(!dir.join("series.pvd.part").exists(), "{name}");
            assert!(pvd.contains("balls_000000100.vtp") && !pvd.contains("balls_000000200"));
            assert!(!dir.join("vtk/balls_000000200.vtp").exists());
            std::fs::write(dir.join("vtk/balls_000000200.vtp"), "x").unwrap();
        }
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
