//! The specimen generation procedure (physics.md §5), step by step and resumable.
//!
//! A generation is a sequence of phases, each a change to the model followed by cycling to
//! equilibrium: radius expansion grows the balls in five stages and then cycles to the final
//! equilibrium; gravitational settling rains in up to eight fillings and trims the balls above the
//! box; both end with up to five passes of floater elimination. Before every 200 steps of cycling
//! the generation offers its observer a checkpoint (see [`crate::resume`]): the phase, the steps
//! done, the random generator and the engine's full state. A generation resumed from one ends
//! with the same specimen, bit for bit, as an uninterrupted one.

use crate::error::LabError;
use crate::material::Material;
use crate::observer::Observer;
use crate::resume::{self, TestIdentity};
use crate::rig::{box_walls, BoxWalls};
use crate::specimen::{
    draw_radii, engine_config, random_positions, solid_in_box, spatial_order, unbalanced_ratio,
    Method, Specimen, SpecimenConfig, SpecimenReport,
};
use glam::DVec3;
use rand_core::SeedableRng;
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};
use soildem_engine::{Balls, Simulation};
use std::path::Path;

/// Growth stages of radius expansion (the overlaps stay moderate).
const GROWTH_STAGES: u32 = 5;
/// Most fillings of gravitational settling.
const FILLINGS: u32 = 8;
/// Most passes of floater elimination.
const FLOATER_PASSES: u32 = 5;
/// Steps between two checks of the equilibrium (and two checkpoint offers).
const CHUNK: u64 = 200;
/// The most balls a specimen may hold (about 10 GB of model): a larger box is refused before any
/// memory is taken, rather than failing in the allocator.
pub const MAX_SPECIMEN_BALLS: f64 = 1.0e7;

/// The phase a generation is in.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
enum Phase {
    /// Radius expansion: growth stage `1..=GROWTH_STAGES`.
    Grow(u32),
    /// Radius expansion: cycling to the final equilibrium.
    Equilibrate,
    /// Gravitational settling: filling `0..FILLINGS`.
    Fill(u32),
    /// Floater elimination: pass `0..FLOATER_PASSES`.
    Floaters(u32),
}

impl Phase {
    fn next(self) -> Phase {
        match self {
            Phase::Grow(s) if s < GROWTH_STAGES => Phase::Grow(s + 1),
            Phase::Grow(_) => Phase::Equilibrate,
            Phase::Equilibrate => Phase::Floaters(0),
            Phase::Fill(r) => Phase::Fill(r + 1),
            Phase::Floaters(p) => Phase::Floaters(p + 1),
        }
    }
}

/// Everything of a generation in progress besides the model (saved in its checkpoints).
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Progress {
    phase: Phase,
    /// The phase's change to the model is made; its cycling is under way.
    entered: bool,
    /// Steps of cycling done in this phase.
    done: u64,
    /// Genesis steps done in all.
    steps: u64,
    rng: Pcg64,
    /// Identifier of the next ball rained in (settling).
    next_id: u64,
    /// The balls' final radii in ball order (radius expansion) [m].
    radii: Vec<f64>,
    /// The start radii as a fraction of the final ones (radius expansion) [-].
    shrink: f64,
    /// Floaters counted at the last pass of floater elimination.
    floaters: usize,
}

/// What a checkpoint of a generation must match: the test the specimen is for (`test`), the
/// specimen and material tables and the box.
pub fn genesis_identity(
    test: &str,
    cfg: &SpecimenConfig,
    material: &Material,
    size: DVec3,
) -> TestIdentity {
    let what = serde_json::json!({ "specimen": cfg, "material": material, "size": size });
    TestIdentity {
        test: format!("{test} specimen"),
        config: resume::identity_config(&what),
        stress: 0.0,
        specimen: String::new(),
    }
}

/// Generates a specimen in a box of size `size` [m] from `material` and `cfg`. `progress`
/// receives the genesis steps done so far.
pub fn generate(
    cfg: &SpecimenConfig,
    material: &Material,
    size: DVec3,
    progress: &mut dyn FnMut(u64),
) -> Result<Specimen, LabError> {
    struct Steps<'a>(&'a mut dyn FnMut(u64), f64);
    impl Observer for Steps<'_> {
        fn progress(&mut self, _phase: &str, fraction: f64) {
            (self.0)((fraction * self.1).round() as u64)
        }
    }
    let mut obs = Steps(progress, cfg.max_steps as f64);
    generate_from("custom", cfg, material, size, &mut obs, None)
}

/// Generates a specimen as [`generate`] does, reporting to `obs` (phase `generation`, the
/// fraction being the genesis steps done over `cfg.max_steps`) and offering it a checkpoint
/// every 200 steps. With `saved` (the bytes of such a checkpoint and the file they came from), it
/// goes on from there; a checkpoint of a specimen for another test than `test` (`direct_shear`,
/// `triaxial`: a label, named in that error) or of another configuration is refused, naming the
/// test or the first key that differs.
pub fn generate_from(
    test: &str,
    cfg: &SpecimenConfig,
    material: &Material,
    size: DVec3,
    obs: &mut dyn Observer,
    saved: Option<(&[u8], &Path)>,
) -> Result<Specimen, LabError> {
    cfg.validate()?;
    material.validate()?;
    if !(size.is_finite() && size.min_element() > 2.0 * cfg.radius_max) {
        return Err(LabError::config(
            "specimen box",
            size.to_array(),
            "every side > 2 R_max",
        ));
    }
    let balls = (1.0 - cfg.porosity) * size.element_product() / cfg.mean_ball_volume();
    if balls > MAX_SPECIMEN_BALLS {
        return Err(LabError::config(
            "specimen box",
            size.to_array(),
            &format!(
                "at most {MAX_SPECIMEN_BALLS:.0} balls; this box at porosity {} with radii {}–{} m \
                 would hold {balls:.3e}",
                cfg.porosity, cfg.radius_min, cfg.radius_max
            ),
        ));
    }
    let identity = genesis_identity(test, cfg, material, size);
    let (mut g, mut sim) = match saved {
        Some((bytes, path)) => {
            let (g, sim): (Progress, Simulation) = resume::decode(bytes, path, &identity, 1)?;
            obs.resumed(sim.step_count(), 0);
            (g, sim)
        }
        None => start(cfg, material, size)?,
    };
    let v_box = size.element_product();
    loop {
        if !g.entered {
            match enter(&mut g, &mut sim, cfg, material, size)? {
                Entered::Cycle => {}
                Entered::Skip(next) => {
                    g.phase = next;
                    continue;
                }
                Entered::Done => break,
            }
            g.entered = true;
            g.done = 0;
        }
        let (ratio, max) = match g.phase {
            Phase::Grow(_) => (cfg.equilibrium_ratio.max(1e-2), 4000),
            Phase::Floaters(_) => (cfg.equilibrium_ratio, 5000),
            Phase::Equilibrate | Phase::Fill(_) => (cfg.equilibrium_ratio, cfg.max_steps),
        };
        while g.done < max {
            resume::offer(obs, "generation", sim.step_count(), || {
                resume::encode(&identity, &g, &sim)
            })?;
            let n = CHUNK.min(max - g.done);
            sim.run(n)?;
            g.done += n;
            g.steps += n;
            obs.progress("generation", g.steps as f64 / cfg.max_steps as f64);
            if unbalanced_ratio(&sim) < ratio {
                break;
            }
        }
        g.phase = g.phase.next();
        g.entered = false;
    }
    let b = sim.balls();
    let solid: f64 = solid_in_box(b, size.z).0;
    let porosity = 1.0 - solid / v_box;
    let counts = sim.contact_counts();
    let cn = counts.iter().map(|&c| c as f64).sum::<f64>() / counts.len().max(1) as f64;
    Ok(Specimen {
        size,
        density: material.density,
        ids: b.id.clone(),
        positions: b.position.clone(),
        radii: b.radius.clone(),
        report: SpecimenReport {
            balls: b.len(),
            porosity,
            coordination_number: cn,
            bulk_density: material.density * (1.0 - porosity),
            floaters: g.floaters,
            steps: g.steps,
            method: format!("{:?}", cfg.method).to_lowercase(),
            gradation: crate::gradation::gradation_achieved(cfg, &b.radius),
        },
    })
}

/// The model before the first phase, and the progress at its start.
fn start(
    cfg: &SpecimenConfig,
    material: &Material,
    size: DVec3,
) -> Result<(Progress, Simulation), LabError> {
    let mut rng = Pcg64::seed_from_u64(cfg.seed);
    let r_mean = 0.5 * (cfg.radius_min + cfg.radius_max);
    let (wkn, wks) = material.wall_stiffness(r_mean);
    let (sim, phase, radii, shrink) = match cfg.method {
        Method::Expand => {
            let v_box = size.element_product();
            let n_target = ((1.0 - cfg.porosity) * v_box / cfg.mean_ball_volume()).round() as usize;
            let radii = draw_radii(cfg, n_target, &mut rng);
            // Start at porosity 0.75 with shrunken radii, then grow to the target (physics.md §5.2).
            let shrink = ((1.0 - 0.75) / (1.0 - cfg.porosity)).cbrt();
            let small: Vec<f64> = radii.iter().map(|r| r * shrink).collect();
            let pos = random_positions(&small, DVec3::ZERO, size, &mut rng, cfg.is_graded())?;
            // Number the balls in space-filling-curve order: neighbours get nearby indices, which
            // keeps the engine's contact sums within its blocks and its memory accesses local.
            let order = spatial_order(&pos, 2.0 * cfg.radius_max);
            let mut balls = Balls::new();
            for (i, &k) in order.iter().enumerate() {
                balls.push(i as u64 + 1, pos[k], small[k], material.density);
            }
            let mut walls = box_walls(size, wkn, wks, material.wall.friction, BoxWalls::Closed);
            material.finish_walls(&mut walls);
            let config = engine_config(material, cfg.genesis_friction, false, size);
            let sim = Simulation::new(config, balls, walls)?;
            let radii = order.iter().map(|&k| radii[k]).collect();
            (sim, Phase::Grow(1), radii, shrink)
        }
        Method::Settle => {
            // A tall box open at the top: the fillings rain in from above the bed.
            let tall = DVec3::new(size.x, size.y, size.z * 50.0);
            let mut walls = box_walls(tall, wkn, wks, material.wall.friction, BoxWalls::OpenTop);
            material.finish_walls(&mut walls);
            let config = engine_config(material, cfg.genesis_friction, true, tall);
            let sim = Simulation::new(config, Balls::new(), walls)?;
            (sim, Phase::Fill(0), Vec::new(), 1.0)
        }
    };
    let g = Progress {
        phase,
        entered: false,
        done: 0,
        steps: 0,
        rng,
        next_id: 1,
        radii,
        shrink,
        floaters: 0,
    };
    Ok((g, sim))
}

/// What opening a phase led to.
enum Entered {
    /// The phase's change is made: cycle to equilibrium.
    Cycle,
    /// Nothing to cycle: go on with the given phase.
    Skip(Phase),
    /// The generation is complete.
    Done,
}

/// Makes the change that opens the phase `g.phase` to the model.
fn enter(
    g: &mut Progress,
    sim: &mut Simulation,
    cfg: &SpecimenConfig,
    material: &Material,
    size: DVec3,
) -> Result<Entered, LabError> {
    match g.phase {
        Phase::Grow(s) => {
            let f = g.shrink + (1.0 - g.shrink) * s as f64 / GROWTH_STAGES as f64;
            for (i, r) in g.radii.iter().enumerate() {
                sim.balls_mut().set_radius(i, r * f);
            }
        }
        Phase::Equilibrate => return Ok(Entered::Cycle),
        Phase::Fill(round) => {
            let solid_target = (1.0 - cfg.porosity) * size.element_product();
            let (have, top) = solid_in_box(sim.balls(), size.z);
            // Done when the box holds the target, or when it is full to the brim (a bed looser
            // than the target cannot get denser by adding balls on top).
            let first = sim.balls().is_empty();
            if !first
                && (round >= FILLINGS
                    || have >= solid_target * 0.999
                    || top > size.z + 2.0 * cfg.radius_max)
            {
                // Trim: keep the balls whose centre lies inside the box.
                let keep: Vec<bool> = sim.balls().position.iter().map(|p| p.z <= size.z).collect();
                sim.retain_balls(&keep)?;
                return Ok(Entered::Skip(Phase::Floaters(0)));
            }
            let need = ((solid_target - have) / cfg.mean_ball_volume() * 1.08).ceil() as usize;
            let need = need.max(1);
            let radii = draw_radii(cfg, need, &mut g.rng);
            // Loose cloud at porosity ~0.7 above the current surface.
            let h = need as f64 * cfg.mean_ball_volume() / (0.3 * size.x * size.y);
            let lo = DVec3::new(0.0, 0.0, top + cfg.radius_max);
            let hi = DVec3::new(
                size.x,
                size.y,
                top + cfg.radius_max + h + 2.0 * cfg.radius_max,
            );
            let pos = random_positions(&radii, lo, hi, &mut g.rng, cfg.is_graded())?;
            for (p, r) in pos.iter().zip(&radii) {
                sim.balls_mut().push(g.next_id, *p, *r, material.density);
                g.next_id += 1;
            }
        }
        Phase::Floaters(pass) => {
            // Floater elimination (physics.md §5.2 step 4): balls with fewer than
            // `min_coordination` contacts grow by 2 % and the model re-equilibrates.
            if cfg.min_coordination == 0 || pass >= FLOATER_PASSES {
                return Ok(Entered::Done);
            }
            let counts = sim.contact_counts();
            let floaters: Vec<usize> = (0..counts.len())
                .filter(|&i| counts[i] < cfg.min_coordination)
                .collect();
            g.floaters = floaters.len();
            if floaters.is_empty() {
                return Ok(Entered::Done);
            }
            for &i in &floaters {
                let r = sim.balls().radius[i];
                sim.balls_mut().set_radius(i, r * 1.02);
            }
        }
    }
    sim.refresh()?;
    Ok(Entered::Cycle)
}
