//! Progress of a running test or generation: a bar per test on a terminal (plain log lines
//! otherwise), VTK snapshots and checkpoints through the lab's observer.

use crate::vtk::VtkSeries;
use anyhow::Result;
use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use soildem_engine::Simulation;
use soildem_lab::observer::Observer;
use soildem_lab::resume::CheckpointRequest;
use soildem_lab::LabError;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::{Duration, Instant};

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
    checkpoint: Option<Checkpointing>,
    resumed_at: Option<u64>,
}

/// Where and how often a test's checkpoint is saved.
struct Checkpointing {
    path: PathBuf,
    every: Option<Duration>,
    last: Instant,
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
            m.add(styled_bar(
                ProgressBar::new(1000),
                "{prefix:>14} {msg:<14} [{bar:30}] {percent:>3}%  {elapsed_precise}  ETA {eta}",
                name,
            ))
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
            checkpoint: None,
            resumed_at: None,
        }
    }

    /// Saves checkpoints to `path` when interrupted, and every `every_s` seconds if > 0.
    pub fn with_checkpoints(mut self, path: PathBuf, every_s: f64) -> Self {
        self.checkpoint = Some(Checkpointing {
            path,
            every: (every_s > 0.0).then(|| Duration::from_secs_f64(every_s)),
            last: Instant::now(),
        });
        self
    }

    /// Writes only every `n`-th snapshot (the first always) to VTK.
    pub fn with_vtk_every(mut self, n: usize) -> Self {
        self.vtk_every = n.max(1);
        self
    }

    /// Writes the model as a VTK frame (starting, or continuing after a resume, the series).
    fn write_frame(&mut self, sim: &Simulation) {
        if self.vtk_error.is_some() {
            return;
        }
        if let Some((dir, series)) = &mut self.vtk {
            let r = (|| -> Result<()> {
                if series.is_none() {
                    *series = Some(match self.resumed_at {
                        Some(step) => VtkSeries::resume(dir, Some(sim), step)?,
                        None => VtkSeries::new(dir, sim)?,
                    });
                }
                series.as_mut().unwrap().write_step(sim)
            })();
            if let Err(e) = r {
                self.vtk_error = Some(e);
            }
        }
    }

    /// Closes the bar and leaves the VTK series as it is (`series.pvd.part`), for a test that
    /// stopped at an interrupt and will be resumed.
    pub fn abandon(self) -> Result<()> {
        if let Some(bar) = &self.bar {
            bar.abandon_with_message("saved");
        }
        // A frame that failed before the checkpoint would not be written again on resume.
        self.vtk_error.map_or(Ok(()), Err)
    }

    /// Closes the VTK series (writing its .pvd) and the bar; returns the first VTK error, if any.
    pub fn finish(mut self) -> Result<()> {
        if let Some(bar) = &self.bar {
            bar.finish_with_message("done");
        }
        if let Some(e) = self.vtk_error.take() {
            return Err(e);
        }
        match (self.vtk.take(), self.resumed_at) {
            (Some((_, Some(series))), _) => {
                series.finish()?;
            }
            // Resumed after its last snapshot: the series saved before the interrupt, finished.
            (Some((dir, None)), Some(step)) => {
                VtkSeries::resume(&dir, None, step)?.finish()?;
            }
            _ => {}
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
        if k.is_multiple_of(self.vtk_every) {
            self.write_frame(sim);
        }
    }

    fn final_state(&mut self, sim: &Simulation) {
        // The last snapshot's frame, if `--vtk-every` skipped it.
        let k = self.snapshots;
        if k > 0 && !(k - 1).is_multiple_of(self.vtk_every) {
            self.write_frame(sim);
        }
    }

    fn checkpoint_request(&mut self) -> CheckpointRequest {
        let Some(c) = &self.checkpoint else {
            return CheckpointRequest::Continue;
        };
        if crate::interrupt::requested() {
            CheckpointRequest::SaveAndStop
        } else if c.every.is_some_and(|e| c.last.elapsed() >= e) {
            CheckpointRequest::Save
        } else {
            CheckpointRequest::Continue
        }
    }

    fn save_checkpoint(&mut self, bytes: &[u8]) -> Result<(), LabError> {
        let Some(c) = &mut self.checkpoint else {
            return Ok(());
        };
        if let Some(dir) = c.path.parent() {
            std::fs::create_dir_all(dir).map_err(|e| LabError::io(dir, e))?;
        }
        soildem_engine::checkpoint::write_atomic(&c.path, bytes)
            .map_err(|e| LabError::io(&c.path, e))?;
        c.last = Instant::now();
        Ok(())
    }

    fn resumed(&mut self, step: u64, snapshots: usize) {
        self.snapshots = snapshots;
        self.resumed_at = Some(step);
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

/// A progress callback `(done, total)` for a long loop of steps labelled `label`: a bar on a
/// terminal, otherwise a line on stderr at every tenth of the total.
pub fn steps_bar(label: &str) -> impl FnMut(u64, u64) {
    let label = label.to_string();
    let mut bar: Option<ProgressBar> = None;
    let mut next_tenth = 1;
    let t0 = Instant::now();
    move |done, total| {
        if std::io::stderr().is_terminal() {
            let pb = bar.get_or_insert_with(|| {
                styled_bar(
                    ProgressBar::new(total),
                    "{prefix:>10} [{bar:30}] {pos}/{len} steps  {elapsed_precise}  ETA {eta}",
                    &label,
                )
            });
            pb.set_position(done);
            if done >= total {
                pb.finish_and_clear();
            }
        } else if done * 10 >= next_tenth * total {
            eprintln!(
                "{label}: {done}/{total} steps ({:.0} s)",
                t0.elapsed().as_secs_f64()
            );
            next_tenth = done * 10 / total.max(1) + 1;
        }
    }
}

/// `pb` drawn with indicatif template `template` and labelled `prefix`.
fn styled_bar(pb: ProgressBar, template: &str, prefix: &str) -> ProgressBar {
    pb.set_style(
        ProgressStyle::with_template(template)
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    pb.set_prefix(prefix.to_string());
    pb
}
