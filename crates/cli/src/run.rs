//! `soildem run`: runs a scene file, writes its outputs, checkpoints and resumes.

use crate::convert;
use crate::groups::Members;
use crate::output::{Rows, Writers, FINAL_PACKING};
use crate::run_end::{End, Progress, RunLength};
use crate::scene::{HistoryBalls, Scene};
use crate::stage_plan::Plan;
use crate::vtk::VtkSeries;
use anyhow::{anyhow, bail, Context, Result};
use soildem_engine::packing::packing_csv;
use soildem_engine::{Simulation, Timestep};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Options of `soildem run`.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Scene file.
    pub scene: PathBuf,
    /// Output directory overriding `[output] directory`.
    pub out: Option<PathBuf>,
    /// Worker threads overriding `simulation.threads` [-].
    pub threads: Option<usize>,
    /// Write `DIR/checkpoint.bin` every this many steps [steps].
    pub checkpoint_every: Option<u64>,
    /// Continue from this checkpoint.
    pub resume: Option<PathBuf>,
    /// Build and check the model, print it and the resolved scene, run nothing, write nothing.
    pub check: bool,
    /// Print nothing but errors.
    pub quiet: bool,
}

/// Largest number of steps run in one engine call [steps].
const CHUNK: u64 = 256;

/// Name of the checkpoint file in the output directory.
pub const CHECKPOINT: &str = "checkpoint.bin";
/// Name of the checkpoint's companion file (step, time, scene fingerprint) in the output directory.
pub const CHECKPOINT_INFO: &str = "checkpoint.json";

/// The command that continues an interrupted run into the same output directory, with the same
/// thread count and checkpoint interval.
fn continue_command(opts: &RunOptions, dir: &Path, checkpoint: &Path) -> String {
    let mut c = format!(
        "soildem run {} --out {} --resume {}",
        opts.scene.display(),
        dir.display(),
        checkpoint.display()
    );
    if let Some(t) = opts.threads {
        c += &format!(" --threads {t}");
    }
    if let Some(n) = opts.checkpoint_every {
        c += &format!(" --checkpoint-every {n}");
    }
    c
}

/// FNV-1a 64-bit hash of `bytes` (scene fingerprint in `checkpoint.json`).
fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// `run.json`'s `stages`: each stage begun in this leg of the run (name, the step and time its
/// changes were made) and whether it is an `until` stage that ended at its step limit, with its
/// last ratio.
fn stages_report(p: &Plan) -> serde_json::Value {
    p.started
        .iter()
        .map(|s| {
            let unsettled = p.unsettled.iter().find(|u| u.name == s.name);
            serde_json::json!({
                "name": s.name,
                "start_step": s.step,
                "start_time": s.time,
                "ended_unsettled": unsettled.is_some(),
                // null when not unsettled, or infinite (no contact force at all).
                "unsettled_ratio": unsettled.map(|u| u.ratio),
            })
        })
        .collect()
}

/// The output directory: `--out`, else `[output] directory`, else `out/<scene stem>`.
fn output_dir(opts: &RunOptions, scene: &Scene) -> PathBuf {
    if let Some(o) = &opts.out {
        return o.clone();
    }
    if let Some(d) = &scene.output.directory {
        return PathBuf::from(d);
    }
    let stem = opts
        .scene
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "scene".into());
    Path::new("out").join(stem)
}

/// The `checkpoint.json` beside the checkpoint `ck`, if it describes the checkpoint's step `step`
/// (a run killed between the two writes leaves one of the checkpoint before).
fn checkpoint_info(ck: &Path, step: u64) -> Option<serde_json::Value> {
    let text = std::fs::read_to_string(ck.with_file_name(CHECKPOINT_INFO)).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    (v["step"].as_u64() == Some(step)).then_some(v)
}

/// With a fixed timestep (and no density scaling), the critical timestep looked at again at every
/// output: contacts that form during the run (a pack settling) lower it, and a run whose Δt
/// comes to exceed it is told so, once.
struct TimestepWatch {
    /// The smallest critical timestep seen [s] (at the start and at the outputs); `None` when not
    /// watched (automatic timestep or density scaling) or no ball limits it.
    least: Option<f64>,
    watched: bool,
    warned: bool,
    /// A fixed timestep: the walls with mass are watched (density scaling leaves their mass).
    walls_watched: bool,
    wall_warned: bool,
}

impl TimestepWatch {
    fn new(sim: &Simulation, critical: f64) -> Self {
        let c = &sim.state.config;
        let watched = matches!(c.timestep, Timestep::Fixed(_)) && !c.density_scaling;
        Self {
            least: (watched && critical.is_finite()).then_some(critical),
            watched,
            warned: false,
            walls_watched: matches!(c.timestep, Timestep::Fixed(_)),
            wall_warned: false,
        }
    }

    fn look(&mut self, sim: &Simulation, quiet: bool) {
        if self.walls_watched {
            self.look_at_walls(sim, quiet);
        }
        if !self.watched {
            return;
        }
        let (crit, ball) = sim.critical_timestep();
        if crit.is_finite() && self.least.is_none_or(|l| crit < l) {
            self.least = Some(crit);
        }
        if crit < sim.dt() && !self.warned {
            self.warned = true;
            if !quiet {
                eprintln!(
                    "warning: at step {} the critical timestep fell to {crit:.4e} s (ball {}), below \
                     `simulation.timestep` = {:.4e} s: contacts formed since the start; the run may \
                     become unstable (a smaller timestep or \"auto\" avoids it)",
                    sim.step_count(),
                    ball.map_or(0, |i| sim.balls().id[i]),
                    sim.dt()
                );
            }
        }
    }

    fn look_at_walls(&mut self, sim: &Simulation, quiet: bool) {
        let (crit, wall) = sim.wall_critical_timestep();
        if let (true, Some(j), false) = (crit < sim.dt(), wall, self.wall_warned) {
            self.wall_warned = true;
            if !quiet {
                eprintln!(
                    "warning: at step {} the critical timestep of wall {} fell to {crit:.4e} s \
                     (its mass against its contacts' stiffness), below `simulation.timestep` = \
                     {:.4e} s; the run may become unstable (a smaller timestep, \"auto\" or a \
                     heavier wall avoids it)",
                    sim.step_count(),
                    sim.walls()[j].id,
                    sim.dt()
                );
            }
        }
    }
}

/// Stops a run whose `[packing] file` `input` is the final packing it would write into `dir` (it
/// would remove that file at its start and overwrite it at its end).
fn refuse_overwrite(input: &Path, dir: &Path) -> Result<()> {
    let out = dir.join(FINAL_PACKING);
    if let (Ok(a), Ok(b)) = (input.canonicalize(), out.canonicalize()) {
        if a == b {
            bail!(
                "`packing.file` = {} is the final packing this run writes ({FINAL_PACKING} in its \
                 output directory {}): copy it elsewhere or choose another `output.directory`",
                input.display(),
                dir.display()
            );
        }
    }
    Ok(())
}

/// Builds a fresh model from the scene: balls, walls, bonds; checks the timestep after bonding.
fn fresh(
    scene: &Scene,
    scene_path: &Path,
    threads: usize,
) -> Result<(Simulation, usize, Option<PathBuf>, Vec<Members>)> {
    let dir = scene_path.parent().unwrap_or(Path::new("."));
    let mut model = convert::build(scene, dir)?;
    if model.balls.is_empty() {
        bail!("the scene has no balls: add [[ball]] entries, a [packing] table or [[generate]] entries");
    }
    model.config.threads = threads;
    // The clumps are made before the bonds go in: bonds form only between clumps and free balls.
    let mut sim = crate::clumps::new_model(model.config, model.balls, model.walls, &scene.clumps)?;
    // Balls pressed into walls, as into each other, beyond `max_overlap_ratio`.
    soildem_engine::validate::check_wall_overlaps(&sim.state)?;
    let mut bonds = 0;
    // Bonds go in at the start (among `bond.group` alone, when given), unless a stage installs
    // them.
    if let Some(b) = scene
        .bond
        .as_ref()
        .filter(|_| !scene.stages.iter().any(|s| s.install_bonds))
    {
        let group = b.group.as_deref();
        let rules = crate::bond_rules::BondRules::new(scene).expect("a [bond] table");
        bonds = rules.install(&mut sim, group, &model.groups, &model.groups)?;
    }
    if let (Timestep::Fixed(dt), false) =
        (sim.state.config.timestep, sim.state.config.density_scaling)
    {
        let (crit, ball) = sim.critical_timestep();
        if dt > crit {
            bail!(
                "`simulation.timestep` = {dt:.4e} s exceeds the critical timestep {crit:.4e} s of the bonded \
                 model (limited by ball {}); use a smaller value or \"auto\"",
                ball.map(|i| sim.balls().id[i]).unwrap_or(0)
            );
        }
    }
    Ok((sim, bonds, model.packing_file, model.groups))
}

/// What the model `sim` holds, as the run reports it: balls, walls, `bonds` installed, the
/// timestep and the critical one `critical` [s] ("none" without a free ball).
fn model_summary(sim: &Simulation, bonds: usize, critical: f64) -> String {
    let critical = if critical.is_finite() {
        format!("{critical:.4e} s")
    } else {
        "none: no free ball with a stiffness to limit it".into()
    };
    let (walls, engine) = (wall_entries(sim), sim.walls().len());
    let facets = if engine > walls {
        format!(" ({engine} with the meshes' facets)")
    } else {
        String::new()
    };
    let clumps = match sim.clumps().len() {
        0 => String::new(),
        n => {
            let members: usize = sim.clumps().iter().map(|c| c.members.len()).sum();
            format!(" ({members} of them in {n} clump(s))")
        }
    };
    format!(
        "{} balls{clumps}, {walls} walls{facets}, {bonds} bonds, dt = {:.4e} s (critical {critical})",
        sim.balls().len(),
        sim.dt()
    )
}

/// The number of `[[wall]]` entries the model's walls come from (a mesh's facets, side by side,
/// share its id).
fn wall_entries(sim: &Simulation) -> usize {
    let w = sim.walls();
    (0..w.len())
        .filter(|&i| i == 0 || w[i].id != w[i - 1].id)
        .count()
}

/// The rows `output.history` and `output.bonds` ask for, the ids of `scene` (or of the group it
/// names, from `groups`) matched to the balls of `sim` (an id it does not hold, or one listed
/// twice, is an error).
fn output_rows(scene: &Scene, sim: &Simulation, groups: &[Members]) -> Result<Rows> {
    let listed = match &scene.output.history {
        HistoryBalls::All => None,
        HistoryBalls::None => Some(&[][..]),
        HistoryBalls::Ids(ids) => Some(&ids[..]),
        HistoryBalls::Group(name) => match groups.iter().find(|g| &g.name == name) {
            Some(g) => Some(&g.ids[..]),
            None => bail!("invalid value for `output.history`: no [[group]] named {name:?}"),
        },
    };
    let history = match listed {
        None => None,
        Some(ids) => {
            let index = crate::output::ball_index(sim);
            let mut rows = Vec::with_capacity(ids.len());
            for id in ids {
                match index.get(id) {
                    Some(&i) => rows.push(i),
                    // A ball a removing domain took out before the checkpoint this run resumes.
                    None if sim.removed_count() > 0 => {}
                    None => bail!(
                        "invalid value for `output.history`: ball id {id} is not in the model"
                    ),
                }
            }
            rows.sort_unstable();
            if let Some(w) = rows.windows(2).find(|w| w[0] == w[1]) {
                bail!(
                    "invalid value for `output.history`: ball id {} is listed twice",
                    sim.balls().id[w[0]]
                );
            }
            Some(rows)
        }
    };
    let history_ids = match &history {
        Some(list) => list.iter().map(|&i| sim.balls().id[i]).collect(),
        None => Vec::new(),
    };
    Ok(Rows {
        history,
        history_ids,
        bonds: scene.output.bonds,
    })
}

/// Fills `scene` with every default the model `sim` resolved, and the output directory `dir`.
fn resolve(scene: &mut Scene, sim: &Simulation, dir: &Path) {
    scene.output.directory = Some(dir.display().to_string());
    convert::fill_resolved(scene, &sim.state.config, sim.state.skin, sim.walls());
}

/// `soildem run --check`: what the model built from `scene` holds (on standard error) and the
/// scene with every default filled in, as TOML that runs as the original (on standard output).
fn check(
    opts: &RunOptions,
    mut scene: Scene,
    sim: &Simulation,
    bonds: usize,
    critical: f64,
    dir: &Path,
    end: &RunLength,
) -> Result<()> {
    crate::labout::refuse_file(dir).context("output directory")?;
    if !opts.quiet {
        eprintln!(
            "{}: checked, not run: {}, {}; it would write to {}",
            opts.scene.display(),
            model_summary(sim, bonds, critical),
            end.describe(sim),
            dir.display()
        );
    }
    // Filled as in run.json, except that a dashpot given by its restitution keeps that form (the
    // two are not accepted together): the ratios it sets are left out, a shear ratio of another
    // value kept.
    resolve(&mut scene, sim, dir);
    let c = &mut scene.contact;
    if c.restitution.is_some() {
        if c.dashpot_shear_ratio.map(f64::to_bits) == c.dashpot_normal_ratio.map(f64::to_bits) {
            c.dashpot_shear_ratio = None;
        }
        c.dashpot_normal_ratio = None;
    }
    let text = toml::to_string(&scene).context("cannot write the resolved scene as TOML")?;
    print!(
        "# {} with every default filled in (soildem {}, `soildem run --check`).\n\
         # A relative packing file is read from this file's directory.\n{text}",
        opts.scene.display(),
        env!("CARGO_PKG_VERSION")
    );
    Ok(())
}

fn write_json_atomic(path: &Path, v: &serde_json::Value) -> Result<()> {
    let mut text = serde_json::to_string_pretty(v)?;
    text.push('\n');
    soildem_engine::checkpoint::write_atomic(path, text.as_bytes())
        .with_context(|| format!("cannot write {}", path.display()))
}

/// Runs a scene as `soildem run` does; returns the output directory.
pub fn run(opts: &RunOptions) -> Result<PathBuf> {
    let scene_text = std::fs::read(&opts.scene)
        .with_context(|| format!("cannot read scene file {}", opts.scene.display()))?;
    let mut scene = Scene::load(&opts.scene)?;
    let scene_ctx = || format!("scene file {}", opts.scene.display());
    if let Some(t) = opts.threads {
        if t == 0 {
            bail!("invalid value for `--threads`: 0 (allowed: >= 1)");
        }
        scene.simulation.threads = t;
    }
    if opts.checkpoint_every == Some(0) {
        bail!("invalid value for `--checkpoint-every`: 0 (allowed: >= 1 steps)");
    }
    let threads = scene.simulation.threads;
    let dir = output_dir(opts, &scene);
    let fingerprint = format!("{:016x}", fnv1a(&scene_text));

    let mut plan =
        (!scene.stages.is_empty()).then(|| Plan::new(&scene.stages, scene.own_rolling()));
    let (mut sim, mut bonds_installed, packing_file, groups) = match &opts.resume {
        None => fresh(&scene, &opts.scene, threads).with_context(scene_ctx)?,
        Some(ck) => {
            let sim = Simulation::load_checkpoint(ck, Some(threads))?;
            let mut cfg = convert::engine_config(&scene);
            if let Some(plan) = &mut plan {
                // The settings as the stages the checkpoint has passed changed them.
                plan.resumed(&sim)
                    .with_context(|| ck.display().to_string())?;
                plan.settings(&mut cfg);
            }
            cfg.threads = sim.state.config.threads;
            cfg.detection_margin = sim.state.config.detection_margin;
            if let (Some(scene_cell), Some(now)) = (&mut cfg.periodic, sim.state.config.periodic) {
                // A cell's spans, rates (a servo's) and shear offset are its state at the
                // checkpoint (a deforming cell, or one an earlier stage deformed).
                (scene_cell.x, scene_cell.y, scene_cell.z) = (now.x, now.y, now.z);
                scene_cell.strain_rate = now.strain_rate;
                if let (Some(sh), Some(at)) = (&mut scene_cell.shear, now.shear) {
                    sh.offset = at.offset;
                }
            }
            if cfg != sim.state.config {
                eprintln!(
                    "warning: the scene's [simulation]/[contact]/[bond] settings differ from those in {}; \
                     the checkpoint's are used",
                    ck.display()
                );
            }
            let n = sim.bonds().len();
            // The groups as the scene selects them from its balls at the start (as in the first
            // leg), for `output.history` and run.json.
            let groups = if scene.groups.is_empty() {
                Vec::new()
            } else {
                let dir = opts.scene.parent().unwrap_or(Path::new("."));
                convert::build(&scene, dir).with_context(scene_ctx)?.groups
            };
            (sim, n, None, groups)
        }
    };
    // walls.csv reports each wall's moment about its pivot.
    sim.set_wall_moments(true);
    let rules = crate::bond_rules::BondRules::new(&scene);
    let bond = rules.as_ref();
    let mut stage_lines = Vec::new();
    let mut length = match (scene.simulation.steps, scene.simulation.duration, plan) {
        (Some(n), _, _) => RunLength::Plain(End::Steps(n)),
        (None, Some(d), _) => RunLength::Plain(End::Duration(d)),
        (None, None, Some(mut plan)) => {
            if opts.resume.is_none() {
                // Stage 1's changes, before the first step (and the first output).
                stage_lines = plan
                    .advance(&mut sim, &groups, bond)
                    .with_context(scene_ctx)?;
                bonds_installed = sim.bonds().len();
            }
            RunLength::Staged(Box::new(plan))
        }
        (None, None, None) => unreachable!("validated"),
    };
    let plain = match &length {
        RunLength::Plain(e) => Some(*e),
        RunLength::Staged(_) => None,
    };
    match plain {
        None => {
            if let RunLength::Staged(plan) = &length {
                plan.check_durations(&sim)?;
            }
        }
        Some(End::Steps(n)) if sim.step_count() > n => bail!(
            "the checkpoint is at step {}, past the scene's end (`simulation.steps` = {n})",
            sim.step_count()
        ),
        Some(End::Duration(d)) if sim.time() > d + 0.5 * sim.dt() => bail!(
            "the checkpoint is at t = {:.6e} s (step {}), past the scene's end (`simulation.duration` = {d} s)",
            sim.time(),
            sim.step_count()
        ),
        Some(End::Duration(d)) if sim.step_count() == 0 && d < 0.5 * sim.dt() => bail!(
            "`simulation.duration` = {d:e} s is shorter than half a timestep (Δt = {:.4e} s): the \
             run would do no step",
            sim.dt()
        ),
        Some(End::Duration(d)) => crate::run_end::check_steps(
            &format!("`simulation.duration` = {d:?} s"),
            (d - sim.time()) / sim.dt(),
            sim.dt(),
        )?,
        Some(End::Steps(_)) => {}
    }
    if let Some(input) = &packing_file {
        refuse_overwrite(input, &dir)?;
    }
    // What was saved beside the checkpoint (when it describes this very checkpoint).
    let info = opts
        .resume
        .as_ref()
        .and_then(|ck| checkpoint_info(ck, sim.step_count()));
    if let Some(saved) = info.as_ref().and_then(|i| i["scene_fingerprint"].as_str()) {
        if saved != fingerprint && !opts.quiet {
            eprintln!(
                "warning: the scene file differs from the one the checkpoint was saved with \
                 (fingerprint {saved}, now {fingerprint}); the checkpoint's balls, walls and \
                 contacts are used"
            );
        }
    }
    let (critical, _) = sim.critical_timestep();
    let rows = output_rows(&scene, &sim, &groups).with_context(scene_ctx)?;
    if opts.check {
        if !opts.quiet {
            for g in &groups {
                eprintln!("group `{}`: {} ball(s)", g.name, g.ids.len());
            }
        }
        return check(opts, scene, &sim, bonds_installed, critical, &dir, &length).map(|()| dir);
    }
    let start_step = sim.step_count();
    let interval = scene.output.interval;
    crate::labout::ensure_dir(&dir).context("output directory")?;
    // Resumed from a checkpoint of this very directory: the first leg's `.part` files are
    // continued, cut after the checkpoint's step, so that the files end as an uninterrupted run's.
    let same_dir = |ck: &Path| {
        let parent = ck.parent().filter(|p| !p.as_os_str().is_empty());
        let parent = parent.unwrap_or(Path::new("."));
        matches!((parent.canonicalize(), dir.canonicalize()), (Ok(a), Ok(b)) if a == b)
    };
    // clumps.csv, for a model with clumps; cell.csv, for one with periodic axes.
    let extras = crate::output::Extra::of(&sim);
    let continued = match &opts.resume {
        Some(ck) if same_dir(ck) => Writers::resume(&dir, start_step, info.as_ref(), &extras)?,
        _ => None,
    };
    let continuing = continued.is_some();
    crate::output::clear_old_outputs(&dir, !continuing)?;
    let vtk = match (scene.output.vtk, continuing) {
        (false, _) => None,
        (true, false) => Some(VtkSeries::new(&dir, &sim)?),
        (true, true) => Some(VtkSeries::resume(&dir, Some(&sim), start_step)?),
    };
    let mut last_out = start_step;
    let mut writers = match continued {
        Some(mut w) => {
            w.set_vtk(vtk);
            w.set_rows(rows, &sim);
            w.set_spheres(crate::measurements::spheres(&scene.measures));
            // The first leg wrote the rows of the checkpoint's step if it was an output step.
            if start_step % interval != 0 {
                last_out = start_step - start_step % interval;
            }
            w
        }
        None => {
            let mut w = Writers::create(&dir, vtk, &extras)?;
            w.set_rows(rows, &sim);
            w.set_spheres(crate::measurements::spheres(&scene.measures));
            w.output(&sim)?;
            w
        }
    };
    if opts.resume.is_some() && !opts.quiet {
        if continuing {
            eprintln!(
                "continuing the output files in {} after step {start_step}",
                dir.display()
            );
        } else {
            eprintln!(
                "new output files in {} from step {start_step} (the checkpoint is not in that \
                 directory, or the first leg's .part files are not there)",
                dir.display()
            );
        }
    }

    let total = length.remaining(&sim);
    if !opts.quiet {
        eprintln!(
            "{}: {}, {} from step {}, {} thread(s) -> {}",
            opts.scene.display(),
            model_summary(&sim, bonds_installed, critical),
            length.describe(&sim),
            start_step,
            threads,
            dir.display()
        );
    }
    let mut watch = TimestepWatch::new(&sim, critical);
    let mut progress = Progress::new(total, opts.quiet);
    for line in &stage_lines {
        progress.message(line);
    }
    let start_time = sim.time();
    let t0 = Instant::now();
    let checkpoint = dir.join(CHECKPOINT);
    crate::interrupt::watch();
    while !length.done(&sim) {
        // Run up to the next output, checkpoint or end in one engine call (one thread-pool entry),
        // in chunks of at most CHUNK steps so that the progress report stays alive.
        let step = sim.step_count();
        let mut k = (interval - step % interval)
            .min(CHUNK)
            .min(length.safe_chunk(&sim));
        if let Some(n) = opts.checkpoint_every {
            k = k.min(n - step % n);
        }
        if let Err(e) = sim.run(k) {
            progress.finish();
            let _ = writers.events(&mut sim);
            let _ = writers.flush();
            return Err(anyhow!(e)).context(format!(
                "the run stopped at step {}; partial output left as *.part in {}",
                sim.step_count(),
                dir.display()
            ));
        }
        writers.events(&mut sim)?;
        if let RunLength::Staged(plan) = &mut length {
            // The next stage's changes, right after the step that ended the one before.
            for line in plan.advance(&mut sim, &groups, bond)? {
                progress.message(&line);
            }
        }
        let step = sim.step_count();
        if step % interval == 0 {
            watch.look(&sim, opts.quiet);
            writers.output(&sim)?;
            // Flushed at every output, so that what a killed run leaves is readable up to there.
            writers.flush()?;
            last_out = step;
        }
        let mut save = || -> Result<()> {
            writers.flush()?;
            sim.save_checkpoint(&checkpoint)?;
            let info = serde_json::json!({
                "step": step,
                "parts": writers.part_sizes(),
                "parts_crc32": writers.part_crcs(),
                "time": sim.time(),
                "checkpoint": CHECKPOINT,
                "scene_file": opts.scene.display().to_string(),
                "scene_fingerprint": fingerprint,
                "soildem_version": env!("CARGO_PKG_VERSION"),
            });
            write_json_atomic(&dir.join(CHECKPOINT_INFO), &info)
        };
        if opts.checkpoint_every.is_some_and(|n| step % n == 0) {
            save()?;
        }
        if crate::interrupt::requested() {
            progress.finish();
            save()?;
            return Err(crate::interrupt::Interrupted {
                message: format!(
                    "interrupted at step {step} (t = {:.6e} s): the state is saved in {}, partial \
                     output left as *.part in {}; continue with `{}` (the output files go on \
                     from the checkpoint)",
                    sim.time(),
                    checkpoint.display(),
                    dir.display(),
                    continue_command(opts, &dir, &checkpoint)
                ),
            }
            .into());
        }
        progress.update(
            step,
            sim.time(),
            || length.fraction(&sim, start_step, start_time),
            || length.remaining(&sim),
        );
    }
    if let RunLength::Staged(plan) = &mut length {
        if let Some(line) = plan.finish(&sim) {
            progress.message(&line);
        }
    }
    let final_step = sim.step_count();
    if last_out != final_step {
        writers.output(&sim)?;
    }
    progress.finish();
    let wall_time = t0.elapsed().as_secs_f64();
    // Every output is written and synced under its `.part` name before any takes its final
    // name, `run.json` last: a run that fails here (a full disk) leaves no complete-looking file.
    let mut staged = writers.stage()?;
    let b = sim.balls();
    staged.add(
        FINAL_PACKING,
        packing_csv(&b.id, &b.position, &b.radius).as_bytes(),
    )?;
    if opts.checkpoint_every.is_some() && checkpoint.exists() {
        staged.list(CHECKPOINT);
        staged.list(CHECKPOINT_INFO);
    }
    let mut files = staged.files.clone();
    files.push("run.json".into());

    // Resolved scene: every default filled in.
    resolve(&mut scene, &sim, &dir);
    let mut engine_config = sim.state.config.clone();
    engine_config.skin = Some(sim.state.skin);
    let steps_run = final_step - start_step;
    let report = serde_json::json!({
        "soildem_version": env!("CARGO_PKG_VERSION"),
        "scene_file": opts.scene.display().to_string(),
        "scene_fingerprint": fingerprint,
        "scene": scene,
        "engine_config": engine_config,
        "seed": sim.state.config.seed,
        "threads": threads,
        "balls": sim.balls().len(),
        "clumps": sim.clumps().len(),
        "walls": wall_entries(&sim),
        "wall_facets": sim.walls().len(),
        "bonds": sim.bonds().len(),
        "intact_bonds": sim.intact_bond_count(),
        "intact_bond_strengths": crate::bond_rules::strength_summary(&sim),
        "packing_file": packing_file.map(|p| p.display().to_string()),
        "resumed_from": opts.resume.as_ref().map(|p| p.display().to_string()),
        "start_step": start_step,
        "steps": steps_run,
        "final_step": final_step,
        "final_time": sim.time(),
        "timestep": sim.dt(),
        "critical_timestep": critical,
        "critical_timestep_min": watch.least,
        "crack_count": sim.crack_count(),
        "removed_balls": sim.removed_count(),
        "stages": match &length {
            RunLength::Staged(p) => Some(stages_report(p)),
            RunLength::Plain(_) => None,
        },
        "groups": groups
            .iter()
            .map(|g| serde_json::json!({ "name": g.name, "balls": g.ids.len() }))
            .collect::<Vec<_>>(),
        "neighbour_rebuilds": sim.state.rebuilds,
        "wall_time_s": wall_time,
        "steps_per_second": if wall_time > 0.0 { steps_run as f64 / wall_time } else { 0.0 },
        "output_directory": dir.display().to_string(),
        "outputs": files,
    });
    let mut text = serde_json::to_string_pretty(&report)?;
    text.push('\n');
    staged.add("run.json", text.as_bytes())?;
    staged.commit()?;
    if !opts.quiet {
        eprintln!(
            "done: {} steps in {:.2} s, t = {:.6e} s, {} crack(s); output in {}",
            steps_run,
            wall_time,
            sim.time(),
            sim.crack_count(),
            dir.display()
        );
    }
    Ok(dir)
}
