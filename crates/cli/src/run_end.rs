//! When a `soildem run` ends (a step count or a duration) and how its progress is shown.

use crate::stage_plan::Plan;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use soildem_engine::{Simulation, Timestep};
use std::io::IsTerminal;
use std::time::Instant;

/// The most steps a run (or one stage) may take (10¹²); a duration is held to it at the Δt the run
/// (or the stage) starts with.
pub(crate) const MAX_STEPS: u64 = soildem_lab::MAX_STEPS;

/// Refuses a length of `steps` steps (a duration over Δt, so possibly huge or not finite) above
/// [`MAX_STEPS`]; `what` names the key and its value for the message (`` `simulation.duration` = 1e300 s ``).
pub(crate) fn check_steps(what: &str, steps: f64, dt: f64) -> anyhow::Result<()> {
    if steps.is_nan() || steps > MAX_STEPS as f64 {
        anyhow::bail!(
            "{what} is {steps:.3e} steps at Δt = {dt:.4e} s (allowed: at most {:e} steps, {:.4e} s \
             at this Δt)",
            MAX_STEPS as f64,
            MAX_STEPS as f64 * dt
        );
    }
    Ok(())
}

/// When the run ends.
#[derive(Debug, Clone, Copy)]
pub(crate) enum End {
    /// After this step count [steps].
    Steps(u64),
    /// Once the simulated time reaches this duration [s] (within half a timestep).
    Duration(f64),
}

impl End {
    pub(crate) fn done(&self, sim: &Simulation) -> bool {
        match *self {
            End::Steps(n) => sim.step_count() >= n,
            End::Duration(d) => sim.time() >= d - 0.5 * sim.dt(),
        }
    }

    /// Fraction of the run from (`step0`, `time0`) to the end that is done.
    pub(crate) fn fraction(&self, sim: &Simulation, step0: u64, time0: f64) -> f64 {
        match *self {
            End::Steps(n) => (sim.step_count() - step0) as f64 / (n - step0).max(1) as f64,
            End::Duration(d) => (sim.time() - time0) / (d - time0).max(f64::MIN_POSITIVE),
        }
    }

    /// How many steps can safely be run in one go without passing the end (at least 1). For a
    /// duration, the last few steps are taken one at a time, so the run stops at exactly the step a
    /// step-by-step check would stop at.
    pub(crate) fn safe_chunk(&self, sim: &Simulation) -> u64 {
        match *self {
            End::Steps(n) => n.saturating_sub(sim.step_count()).max(1),
            End::Duration(d) => {
                let r = (d - sim.time()) / sim.dt() - 0.5;
                let fixed = matches!(sim.state.config.timestep, Timestep::Fixed(_));
                // A fixed Δt only drifts by rounding; an automatic one can change at rebuilds.
                let k = if fixed { r - 2.0 } else { r / 4.0 - 1.0 };
                if k >= 1.0 {
                    k as u64
                } else {
                    1
                }
            }
        }
    }

    /// The extent of the run for the start banner: the step count, or for a duration the end time
    /// and the step count at the current Δt (an automatic Δt may change at rebuilds).
    pub(crate) fn describe(&self, sim: &Simulation) -> String {
        let n = self.remaining(sim);
        match *self {
            End::Steps(_) => format!("{n} steps"),
            End::Duration(d) if matches!(sim.state.config.timestep, Timestep::Fixed(_)) => {
                format!("{n} steps (to t = {d} s)")
            }
            End::Duration(d) => format!("to t = {d} s (≈ {n} steps at the present Δt)"),
        }
    }

    pub(crate) fn remaining(&self, sim: &Simulation) -> u64 {
        match *self {
            End::Steps(n) => n.saturating_sub(sim.step_count()),
            End::Duration(d) => ((d - sim.time()) / sim.dt()).round().max(0.0) as u64,
        }
    }
}

/// How long a run lasts: `simulation.steps` or `duration`, or the scene's stages.
pub(crate) enum RunLength {
    /// A step count or a duration.
    Plain(End),
    /// The `[[stage]]`s, one after the other.
    Staged(Box<Plan>),
}

impl RunLength {
    pub(crate) fn done(&self, sim: &Simulation) -> bool {
        match self {
            RunLength::Plain(e) => e.done(sim),
            RunLength::Staged(p) => p.done(sim),
        }
    }

    /// Steps that can run in one go (at least 1); see [`End::safe_chunk`], [`Plan::safe_chunk`].
    pub(crate) fn safe_chunk(&self, sim: &Simulation) -> u64 {
        match self {
            RunLength::Plain(e) => e.safe_chunk(sim),
            RunLength::Staged(p) => p.safe_chunk(sim),
        }
    }

    /// Steps left (estimated for stages of a duration or until equilibrium).
    pub(crate) fn remaining(&self, sim: &Simulation) -> u64 {
        match self {
            RunLength::Plain(e) => e.remaining(sim),
            RunLength::Staged(p) => p.remaining(sim),
        }
    }

    /// Fraction of the run from (`step0`, `time0`) to the end that is done.
    pub(crate) fn fraction(&self, sim: &Simulation, step0: u64, time0: f64) -> f64 {
        match self {
            RunLength::Plain(e) => e.fraction(sim, step0, time0),
            RunLength::Staged(p) => {
                let done = (sim.step_count() - step0) as f64;
                done / (done + p.remaining(sim) as f64).max(1.0)
            }
        }
    }

    /// The extent of the run for the start banner.
    pub(crate) fn describe(&self, sim: &Simulation) -> String {
        match self {
            RunLength::Plain(e) => e.describe(sim),
            RunLength::Staged(p) => p.describe(sim),
        }
    }
}

/// Progress report: a bar on a terminal, a few log lines otherwise.
pub(crate) enum Progress {
    Bar(ProgressBar),
    Log { next: u32, t0: Instant },
    Quiet,
}

impl Progress {
    pub(crate) fn new(total: u64, quiet: bool) -> Self {
        if quiet {
            Progress::Quiet
        } else if std::io::stderr().is_terminal() {
            let pb = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
            pb.set_style(
                ProgressStyle::with_template(
                    "{elapsed_precise} [{bar:40}] {pos}/{len} steps  {per_sec}  ETA {eta}",
                )
                .unwrap_or_else(|_| ProgressStyle::default_bar())
                .progress_chars("=> "),
            );
            Progress::Bar(pb)
        } else {
            Progress::Log {
                next: 1,
                t0: Instant::now(),
            }
        }
    }

    /// Called after every chunk of steps; `frac` is the fraction of the run done, `remaining` the estimated steps left.
    pub(crate) fn update(
        &mut self,
        step: u64,
        time: f64,
        frac: impl Fn() -> f64,
        remaining: impl Fn() -> u64,
    ) {
        match self {
            Progress::Bar(pb) => {
                pb.set_length(step.saturating_add(remaining()));
                pb.set_position(step);
            }
            Progress::Log { next, t0 } => {
                if *next > 3 {
                    return;
                }
                let f = frac();
                if f * 4.0 < *next as f64 {
                    return;
                }
                let el = t0.elapsed().as_secs_f64();
                let eta = el * (1.0 - f) / f.max(1e-9);
                eprintln!(
                    "step {step} ({:.0}%), t = {time:.6e} s, elapsed {el:.1} s, ETA {eta:.1} s",
                    100.0 * f
                );
                *next += 1;
            }
            Progress::Quiet => {}
        }
    }

    /// A line of its own (above the bar on a terminal; nothing when quiet).
    pub(crate) fn message(&self, line: &str) {
        match self {
            Progress::Bar(pb) => pb.println(line),
            Progress::Log { .. } => eprintln!("{line}"),
            Progress::Quiet => {}
        }
    }

    pub(crate) fn finish(&self) {
        if let Progress::Bar(pb) = self {
            pb.finish_and_clear();
        }
    }
}
