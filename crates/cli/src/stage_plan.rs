//! Running the `[[stage]]`s of a scene ([`crate::stages`]).
//!
//! A stage's changes are made right after the step that ends the stage before it (stage 1's before
//! the first step and the first output), before any output row or checkpoint of that step. Which
//! stage the run is in and where that stage began (step and time) are kept with the model
//! ([`soildem_engine::State::application_data`]), so every checkpoint holds them and a resumed run
//! goes on in the same stage, its end measured from the same start: it ends as the uninterrupted
//! run.

use crate::bond_rules::BondRules;
use crate::groups::Members;
use crate::run_end::End;
use crate::stages::{Length, StageEntry};
use anyhow::{bail, Context, Result};
use soildem_engine::{DVec3, Simulation};

/// Tag of the stage progress in the model's application data.
const TAG: &[u8; 4] = b"STG1";

/// A stage begun in this leg of the run, as `run.json` lists it.
#[derive(Debug, Clone)]
pub struct Started {
    /// The stage's name.
    pub name: String,
    /// The step after which its changes were made [-].
    pub step: u64,
    /// The time then [s].
    pub time: f64,
}

/// An `until` stage that reached its step limit before its ratio: name and the last ratio seen.
#[derive(Debug, Clone)]
pub struct Unsettled {
    /// The stage's name.
    pub name: String,
    /// The mean unbalanced-force ratio at its last step [-].
    pub ratio: f64,
}

/// The stages of a run and how far it is through them.
pub struct Plan {
    stages: Vec<StageEntry>,
    /// Some ball of the scene has its own rolling friction (a stage's model μ_r of 0 then keeps
    /// the rolling resistance, for them).
    own_rolling: bool,
    /// Stages begun (the one in progress is `applied - 1`).
    applied: usize,
    /// Step and time [s] at which the stage in progress began.
    start: (u64, f64),
    /// The stages begun in this leg.
    pub started: Vec<Started>,
    /// The `until` stages that ended at their step limit.
    pub unsettled: Vec<Unsettled>,
}

impl Plan {
    /// The plan of `stages` (validated, not empty), none begun yet; `own_rolling`: some ball of
    /// the scene has its own rolling friction ([`crate::scene::Scene::own_rolling`]).
    pub fn new(stages: &[StageEntry], own_rolling: bool) -> Self {
        Self {
            stages: stages.to_vec(),
            own_rolling,
            applied: 0,
            start: (0, 0.0),
            started: Vec::new(),
            unsettled: Vec::new(),
        }
    }

    /// Takes the progress a checkpoint holds (loaded into `sim`).
    pub fn resumed(&mut self, sim: &Simulation) -> Result<()> {
        let d = &sim.state.application_data;
        if d.len() != 24 || &d[..4] != TAG {
            bail!(
                "the checkpoint holds no stage progress (it was not saved by a run of a scene \
                 with [[stage]] entries)"
            );
        }
        let word = |i: usize| u64::from_le_bytes(d[i..i + 8].try_into().expect("8 bytes"));
        let applied = u32::from_le_bytes(d[4..8].try_into().expect("4 bytes")) as usize;
        if applied == 0 || applied > self.stages.len() {
            bail!(
                "the checkpoint is in stage {applied}, and the scene has {} [[stage]] entries",
                self.stages.len()
            );
        }
        self.applied = applied;
        self.start = (word(8), f64::from_bits(word(16)));
        Ok(())
    }

    fn save(&self, sim: &mut Simulation) {
        let mut d = Vec::with_capacity(24);
        d.extend_from_slice(TAG);
        d.extend_from_slice(&(self.applied as u32).to_le_bytes());
        d.extend_from_slice(&self.start.0.to_le_bytes());
        d.extend_from_slice(&self.start.1.to_bits().to_le_bytes());
        sim.state.application_data = d;
    }

    /// The changes of the stages begun so far, in order, made on `cfg`: gravity, local damping,
    /// the periodic cell and rolling resistance (a resumed run compares the scene's settings, so changed, with the
    /// checkpoint's).
    pub fn settings(&self, cfg: &mut soildem_engine::EngineConfig) {
        for s in &self.stages[..self.applied] {
            if let Some(g) = s.gravity {
                cfg.gravity = DVec3::from(g);
            }
            if let Some(a) = s.local_damping {
                cfg.local_damping = a;
            }
            if let Some(sp) = &s.periodic {
                // Checked with the scene (`stages::validate`).
                let _ = sp.apply_to(&mut cfg.periodic, &s.name);
            }
            if let Some(mu) = s.rolling_friction {
                cfg.rolling = crate::convert::rolling_model(mu, self.own_rolling);
            }
        }
    }

    /// Steps of the stage in progress so far.
    fn steps_in(&self, sim: &Simulation) -> u64 {
        sim.step_count() - self.start.0
    }

    /// True when the stage in progress has ended (for an `until` stage, `ratio` is asked for the
    /// unbalanced-force ratio only at its looks).
    fn stage_done(&self, sim: &Simulation) -> bool {
        let n = self.steps_in(sim);
        match self.stages[self.applied - 1].length() {
            Length::Steps(k) => n >= k,
            Length::Duration(d) => End::Duration(self.start.1 + d).done(sim),
            Length::Until(u) => {
                n >= u.max_steps
                    || (n > 0
                        && n.is_multiple_of(u.check_every)
                        && sim.unbalanced_ratio() < u.ratio)
            }
        }
    }

    /// True when the last stage has ended: the run is done.
    pub fn done(&self, sim: &Simulation) -> bool {
        self.applied == self.stages.len() && self.stage_done(sim)
    }

    /// How many steps can be run in one go without passing the end of the stage in progress, or
    /// an `until` stage's next look (at least 1).
    pub fn safe_chunk(&self, sim: &Simulation) -> u64 {
        let n = self.steps_in(sim);
        match self.stages[self.applied - 1].length() {
            Length::Steps(k) => k.saturating_sub(n).max(1),
            Length::Duration(d) => End::Duration(self.start.1 + d).safe_chunk(sim),
            Length::Until(u) => (u.check_every - n % u.check_every)
                .min(u.max_steps.saturating_sub(n))
                .max(1),
        }
    }

    /// Steps left, estimated: the stage in progress, then the later ones (a duration at the
    /// present Δt, an `until` stage at its step limit).
    pub fn remaining(&self, sim: &Simulation) -> u64 {
        let n = self.steps_in(sim);
        let left = |s: &StageEntry, done: u64, t0: f64| match s.length() {
            Length::Steps(k) => k.saturating_sub(done),
            Length::Duration(d) => End::Duration(t0 + d).remaining(sim),
            Length::Until(u) => u.max_steps.saturating_sub(done),
        };
        let mut total = left(&self.stages[self.applied - 1], n, self.start.1);
        for s in &self.stages[self.applied..] {
            total = total.saturating_add(left(s, 0, sim.time()));
        }
        total
    }

    /// Refuses, before the run, any stage from the one in progress on whose `duration` is more
    /// than [`crate::run_end::MAX_STEPS`] steps at the present Δt (each is checked again when it
    /// begins, at the Δt then).
    pub fn check_durations(&self, sim: &Simulation) -> Result<()> {
        let from = self.applied.saturating_sub(1);
        self.stages[from..]
            .iter()
            .try_for_each(|s| check_duration(s, sim))
    }

    /// The stages for the start banner.
    pub fn describe(&self, sim: &Simulation) -> String {
        format!(
            "{} stage(s), about {} steps",
            self.stages.len(),
            self.remaining(sim)
        )
    }

    /// Begins every stage that is due (the first before the first step; each later one once the
    /// stage before it has ended): makes its changes and keeps the progress with the model.
    /// `groups` are the scene's groups as chosen at the start, `bond` its bonds' parameters
    /// (`None` without `[bond]`). Returns
    /// a line for each stage begun or ended unsettled.
    pub fn advance(
        &mut self,
        sim: &mut Simulation,
        groups: &[Members],
        bond: Option<&BondRules>,
    ) -> Result<Vec<String>> {
        let mut lines = Vec::new();
        while self.applied < self.stages.len() && (self.applied == 0 || self.stage_done(sim)) {
            if self.applied > 0 {
                let before = &self.stages[self.applied - 1];
                if let Length::Until(u) = before.length() {
                    let ratio = sim.unbalanced_ratio();
                    if ratio >= u.ratio {
                        lines.push(unsettled_line(&before.name, ratio, u.ratio, u.max_steps));
                        self.unsettled.push(Unsettled {
                            name: before.name.clone(),
                            ratio,
                        });
                    }
                }
            }
            let s = &self.stages[self.applied];
            crate::stages::apply(s, sim, groups, bond, self.own_rolling)
                .with_context(|| format!("stage `{}` (from step {})", s.name, sim.step_count()))?;
            self.started.push(Started {
                name: s.name.clone(),
                step: sim.step_count(),
                time: sim.time(),
            });
            lines.push(format!(
                "stage `{}` from step {} (t = {:.6e} s)",
                s.name,
                sim.step_count(),
                sim.time()
            ));
            check_duration(s, sim)?;
            self.applied += 1;
            self.start = (sim.step_count(), sim.time());
            self.save(sim);
        }
        Ok(lines)
    }

    /// At the end of the run: a line if the last stage is an `until` stage that ended unsettled.
    pub fn finish(&mut self, sim: &Simulation) -> Option<String> {
        let last = &self.stages[self.applied - 1];
        let Length::Until(u) = last.length() else {
            return None;
        };
        let ratio = sim.unbalanced_ratio();
        (ratio >= u.ratio).then(|| {
            self.unsettled.push(Unsettled {
                name: last.name.clone(),
                ratio,
            });
            unsettled_line(&last.name, ratio, u.ratio, u.max_steps)
        })
    }
}

/// Refuses a stage whose `duration` is more than [`crate::run_end::MAX_STEPS`] steps at the
/// present Δt.
fn check_duration(s: &StageEntry, sim: &Simulation) -> Result<()> {
    let Length::Duration(d) = s.length() else {
        return Ok(());
    };
    let what = format!("stage `{}`: `duration` = {d:?} s", s.name);
    crate::run_end::check_steps(&what, d / sim.dt(), sim.dt())
}

fn unsettled_line(name: &str, ratio: f64, target: f64, max_steps: u64) -> String {
    format!(
        "warning: stage `{name}` ended at its limit of {max_steps} steps with the mean \
         unbalanced-force ratio at {ratio:.3e}, above its target {target:e}"
    )
}
