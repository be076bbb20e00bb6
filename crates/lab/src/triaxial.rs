//! The virtual triaxial test (the paper's §2.4 and Table 1 "Triaxial (DEM)"; physics.md §4.4, §6.3, §6.4).
//!
//! A cuboid specimen (default 0.5 × 0.5 × 1.0 m, z axial) made by radius expansion sits in six
//! frictionless rectangular walls. All six walls servo to the confinement σ₃ until equilibrium
//! (isotropic consolidation); then the two platens approach each other at constant speed while the
//! four lateral walls hold σ₃. Every output interval (a step of axial strain) one
//! [`TriaxialRecord`] is taken: strains, σ₁, σ₃, q = σ₁ − σ₃, cracks, intact bonds and coordination
//! number. [`run_triaxial_test`] returns the curve with the peak deviator, E₅₀, ν and E₀
//! (`soildem_analysis::moduli`), and [`triaxial_envelope_fit`] fits the Mohr–Coulomb envelope (c, φ)
//! through several tests in s–t space (`soildem_analysis::mohr_coulomb`).
//!
//! Every reading of the paper that the code had to make is written into
//! [`TriaxialResult::assumptions`].

// Units are written in brackets, `[m]`, as in the rest of the workspace; rustdoc would read them as links.
#![allow(rustdoc::broken_intra_doc_links)]

pub use crate::triaxial_config::{
    BondTiming, PostPeakStop, TriaxialConfig, TriaxialConsolidation, TriaxialServo,
};

use crate::error::LabError;
use crate::genesis::{generate, generate_from};
use crate::observer::Observer;
use crate::resume::{self, TestIdentity};
use crate::rig::{box_walls, BoxWalls};
use crate::specimen::{Specimen, SpecimenReport};
use crate::triaxial_rig::{
    strains, CellState, ConsolidationProgress, ServoSettings, TriaxialRig, LATERAL_WALLS,
};
use glam::DVec3;
use serde::{Deserialize, Serialize};
use soildem_analysis::moduli::{triaxial_moduli, TriaxialModuli};
use soildem_analysis::mohr_coulomb::{fit_triaxial_st, pair_tangents, PairTangent, TriaxialFit};
use soildem_engine::{Balls, CrackMode, EngineConfig, Simulation, Timestep};
use std::path::Path;

/// One point of the triaxial curve. Strains are relative to the start of axial loading.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TriaxialRecord {
    /// Engine step.
    pub step: u64,
    /// Model time since the start of axial loading [s].
    pub time: f64,
    /// Axial strain ε_a = (H₀ − H)/H₀ [-] (compression +).
    pub axial_strain: f64,
    /// Volumetric strain ε_v = (V₀ − V)/V₀ [-] (compression +).
    pub volumetric_strain: f64,
    /// Radial strain ε_r = (ε_v − ε_a)/2 [-].
    pub radial_strain: f64,
    /// Axial stress σ₁ = σ_zz from the platens [Pa].
    pub sigma1: f64,
    /// Mean lateral stress σ₃ = (σ_xx + σ_yy)/2 from the side walls [Pa].
    pub sigma3: f64,
    /// σ_xx [Pa].
    pub sigma_xx: f64,
    /// σ_yy [Pa].
    pub sigma_yy: f64,
    /// Deviator q = σ₁ − σ₃ [Pa].
    pub deviator: f64,
    /// Largest relative error of a lateral wall stress from the target σ₃ [-].
    pub servo_error: f64,
    /// Cracks (broken bonds) since the bonds were installed.
    pub cracks: u64,
    /// Of which tensile.
    pub tension_cracks: u64,
    /// Of which shear.
    pub shear_cracks: u64,
    /// Intact bonds.
    pub intact_bonds: usize,
    /// Mean coordination number C_n (ball and wall contacts per ball) [-].
    pub coordination_number: f64,
    /// Specimen height H [m].
    pub height: f64,
}

/// The consolidated state at the start of axial loading.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ConsolidationSummary {
    /// Steps of the isotropic phase.
    pub steps: u64,
    /// Stress tolerance and equilibrium both met.
    pub converged: bool,
    /// Largest wall stress error at the end [-].
    pub stress_error: f64,
    /// Mean unbalanced-force ratio at the end [-].
    pub unbalanced_ratio: f64,
    /// Volumetric strain of the consolidation relative to the specimen box [-].
    pub volumetric_strain: f64,
    /// Porosity of the cell after consolidation n = 1 − V_solid/V [-].
    pub porosity: f64,
    /// L_x, L_y, H after consolidation [m].
    pub size: DVec3,
    /// Cracks during consolidation.
    pub cracks: u64,
}

/// Result of one triaxial test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TriaxialResult {
    /// Confinement σ₃ [Pa].
    pub confining_stress: f64,
    /// Peak deviator q_peak = max(σ₁ − σ₃) [Pa].
    pub peak_deviator: f64,
    /// σ₁ at the peak, σ₃ + q_peak [Pa].
    pub peak_sigma1: f64,
    /// Axial strain at the peak ε_a,peak [-].
    pub peak_axial_strain: f64,
    /// Secant modulus E₅₀ [Pa] (None when the curve has no usable peak; see `moduli_error`).
    pub e50: Option<f64>,
    /// Poisson's ratio ν from start to half peak [-].
    pub poisson_ratio: Option<f64>,
    /// Initial tangent modulus E₀ over 0–30 % of q_peak [Pa].
    pub e0: Option<f64>,
    /// Full moduli record (`soildem_analysis::moduli::triaxial_moduli`).
    pub moduli: Option<TriaxialModuli>,
    /// Why the moduli could not be computed, if so.
    pub moduli_error: Option<String>,
    /// Bonds installed.
    pub bonds_installed: usize,
    /// Cracks in total (consolidation + loading).
    pub cracks: u64,
    /// Tensile cracks in total.
    pub tension_cracks: u64,
    /// Shear cracks in total.
    pub shear_cracks: u64,
    /// Every crack (broken bond) of the test, consolidation included, in order.
    pub crack_records: Vec<soildem_engine::Crack>,
    /// The consolidated state.
    pub consolidation: ConsolidationSummary,
    /// Steps of axial loading.
    pub loading_steps: u64,
    /// Timestep Δt at the start of axial loading [s] (fixed with density scaling).
    pub timestep: f64,
    /// Axial strain rate ε̇_a = 2v/H₀ [1/s].
    pub strain_rate: f64,
    /// Inertial solid density with density scaling, Σm_inertial/ΣV [kg/m³].
    pub inertial_density: f64,
    /// Inertial number I = ε̇_a d̄ √(ρ_inertial/σ₃) [-] (d̄ mean diameter); quasi-static when ≪ 1e-3.
    pub inertial_number: f64,
    /// Largest lateral servo error over the records after the first [-].
    pub max_servo_error: f64,
    /// The specimen's generation report.
    pub specimen: SpecimenReport,
    /// The curve, one record per output interval, from the start of axial loading.
    pub history: Vec<TriaxialRecord>,
    /// Every assumption made in reading the paper.
    pub assumptions: Vec<String>,
}

/// Generates the specimen described by `cfg` (radius expansion by default; physics.md §5.2).
/// `progress` receives the genesis steps done.
pub fn generate_triaxial_specimen(
    cfg: &TriaxialConfig,
    progress: &mut dyn FnMut(u64),
) -> Result<Specimen, LabError> {
    cfg.validate()?;
    generate(&cfg.specimen, &cfg.material, cfg.size, progress)
}

/// [`generate_triaxial_specimen`], reporting to `obs` and offering it checkpoints; with `saved` (a checkpoint's bytes
/// and its file), it goes on from that checkpoint (see [`generate_from`]).
pub fn generate_triaxial_specimen_from(
    cfg: &TriaxialConfig,
    obs: &mut dyn crate::observer::Observer,
    saved: Option<(&[u8], &std::path::Path)>,
) -> Result<Specimen, LabError> {
    cfg.validate()?;
    generate_from(
        "triaxial",
        &cfg.specimen,
        &cfg.material,
        cfg.size,
        obs,
        saved,
    )
}

/// The assumptions behind a run of `cfg` (also in every [`TriaxialResult`]).
pub fn assumptions(cfg: &TriaxialConfig) -> Vec<String> {
    let m = &cfg.material;
    let walls = m.wall_stiffness_text(0.5 * (cfg.specimen.radius_min + cfg.specimen.radius_max));
    let mut a = vec![
        format!(
            "geometry: the paper's 500x1000x500 mm is read as L_x x L_y x H = 0.5 x 0.5 x 1.0 m with the 1000 mm \
             side as the height along z, the axial direction (physics.md §7: 0.25 m3); this run: {} x {} x {} m",
            cfg.size.x, cfg.size.y, cfg.size.z
        ),
        format!(
            "platen velocity: the paper's 300 mm/min is read as the relative platen velocity, each platen moving \
             at {} m/s, so eps_a_dot = 2v/H0 (5e-3 1/s for H0 = 1 m; physics.md §4.4)",
            cfg.platen_velocity
        ),
        format!(
            "walls: six one-sided rectangles, each 25 % of the largest side wider than its face on every side, \
             {}, friction {} (the paper gives no wall properties; physics.md §4.1); \
             no bonds to walls",
            walls,
            m.wall.friction
        ),
        format!(
            "servo: PFC5 form v = alpha (F_target - F)/(K_c dt), alpha = {}, |v| <= {} m/s, target force = sigma3 x \
             current face area (A_x = L_y H, A_y = L_x H, A_z = L_x L_y) updated every {} steps",
            cfg.servo.gain_factor, cfg.servo.max_velocity, cfg.servo.area_interval
        ),
        format!(
            "consolidation: all six walls servo to sigma3 until every wall stress is within {} of it and the mean \
             unbalanced-force ratio is below {} on two checks {} steps apart (at most {} steps)",
            cfg.consolidation.tolerance,
            cfg.consolidation.equilibrium_ratio,
            cfg.consolidation.check_interval,
            cfg.consolidation.max_steps
        ),
        match cfg.bonding {
            BondTiming::BeforeConsolidation => format!(
                "bond timing: parallel bonds (gap <= {} m) installed on the generated pack before the isotropic \
                 consolidation (Potyondy-Cundall genesis order; the paper does not say)",
                m.bond.gap
            ),
            BondTiming::AfterConsolidation => format!(
                "bond timing: parallel bonds (gap <= {} m) installed after the isotropic consolidation, before axial \
                 loading (the paper does not say)",
                m.bond.gap
            ),
            BondTiming::None => "bond timing: no bonds installed".to_string(),
        },
        m.strength_text(),
        if cfg.density_scaling {
            format!(
                "density scaling: inertial masses raised so that the fixed dt = {} s is stable (safety 0.8); valid \
                 because the cell has no gravity and both phases are quasi-static (inertial number recorded)",
                cfg.timestep
            )
        } else {
            "timestep: automatic, 0.8 x critical, true masses".to_string()
        },
        "gravity: off in the cell (the usual DEM triaxial convention; the self-weight of the 1 m specimen would \
         add a 18 kPa gradient that a laboratory specimen does not have)"
            .to_string(),
        format!(
            "generation: {:?} method, radii uniform {}-{} m, target porosity {}, genesis friction {}, seed {}, \
             equilibrium ratio {}; the paper's minimum coordination number {} read as the floater rule (balls with \
             fewer contacts grow by 2 %, at most 5 times)",
            cfg.specimen.method,
            cfg.specimen.radius_min,
            cfg.specimen.radius_max,
            cfg.specimen.porosity,
            cfg.specimen.genesis_friction,
            cfg.specimen.seed,
            cfg.specimen.equilibrium_ratio,
            cfg.specimen.min_coordination
        ),
        "density: rho_s = 1850/(1 - 0.3736) kg/m3 so that the bulk density is the paper's 1850 kg/m3".to_string(),
        "stiffness: Table 1 kn, ks, pb_kn, pb_ks entered directly as contact-level values (physics.md §7)".to_string(),
        format!(
            "local damping alpha = {} (PFC4 default; the paper does not give it)",
            m.local_damping
        ),
        "measurement: stresses from the wall forces over the current face areas; strains from the wall \
         separations, relative to the start of axial loading; E50, nu, E0 from that start (physics.md §6.4)"
            .to_string(),
    ];
    a.push(match cfg.stop_after_peak {
        Some(p) => format!(
            "stop: at eps_a = {} or once q <= (1 - {}) q_peak at least {} strain after the peak",
            cfg.final_axial_strain, p.drop, p.extra_strain
        ),
        None => format!("stop: at eps_a = {}", cfg.final_axial_strain),
    });
    a
}

/// The cell around `specimen`, with the bonds installed if they come before consolidation; returns
/// the rig and the number of bonds installed.
/// Checks that `specimen` fits the cell of `cfg` (its `size`) and has one id, position and radius
/// per ball.
///
/// # Errors
/// A [`LabError::Config`] naming `specimen.size` or `specimen`.
pub fn check_specimen(specimen: &Specimen, cfg: &TriaxialConfig) -> Result<(), LabError> {
    let n = specimen.radii.len();
    if n == 0 || specimen.positions.len() != n || specimen.ids.len() != n {
        return Err(LabError::config(
            "specimen",
            (specimen.ids.len(), specimen.positions.len(), n),
            "a non-empty specimen with one id, position and radius per ball",
        ));
    }
    if !(specimen.size.is_finite() && specimen.size.min_element() > 0.0) {
        return Err(LabError::config(
            "specimen.size",
            specimen.size.to_array(),
            "three lengths > 0 m",
        ));
    }
    if (specimen.size - cfg.size).abs().max_element() > 1e-6 * cfg.size.max_element() {
        return Err(LabError::config(
            "specimen.size",
            specimen.size.to_array(),
            &format!(
                "the triaxial cell `size` = [{}, {}, {}] m of the configuration",
                cfg.size.x, cfg.size.y, cfg.size.z
            ),
        ));
    }
    Ok(())
}

fn build_rig(specimen: &Specimen, cfg: &TriaxialConfig) -> Result<(TriaxialRig, usize), LabError> {
    check_specimen(specimen, cfg)?;
    let n = specimen.radii.len();
    let m = &cfg.material;
    let mut balls = Balls::new();
    for i in 0..n {
        balls.push(
            specimen.ids[i],
            specimen.positions[i],
            specimen.radii[i],
            m.density,
        );
    }
    let r_mean = specimen.radii.iter().sum::<f64>() / n as f64;
    let (wkn, wks) = m.wall_stiffness(r_mean);
    let mut walls = box_walls(specimen.size, wkn, wks, m.wall.friction, BoxWalls::Closed);
    m.finish_walls(&mut walls);
    let config = EngineConfig {
        timestep: if cfg.density_scaling {
            Timestep::Fixed(cfg.timestep)
        } else {
            Timestep::Auto { safety: 0.8 }
        },
        gravity: DVec3::ZERO,
        local_damping: m.local_damping,
        contact: m.linear_model(),
        bond: (cfg.bonding != BondTiming::None).then(|| m.bond_model()),
        rolling: m.rolling_model(),
        detection_margin: if cfg.bonding == BondTiming::None {
            0.0
        } else {
            m.bond.gap
        },
        density_scaling: cfg.density_scaling,
        track_energy: false,
        max_overlap_ratio: 0.5,
        threads: cfg.threads,
        domain: Some(crate::rig::lab_domain(specimen.size)),
        periodic: None,
        ..EngineConfig::default()
    };
    let mut sim = Simulation::new(config, balls, walls)?;
    let bonds = match cfg.bonding {
        BondTiming::BeforeConsolidation => m.install_bonds(&mut sim)?,
        _ => 0,
    };
    // The engine flags a contact active only after its first force update, so the timestep (and the
    // density scaling) chosen at construction sees no contacts: one step, then choose again.
    sim.step()?;
    sim.refresh()?;
    let servo = ServoSettings {
        gain_factor: cfg.servo.gain_factor,
        max_velocity: cfg.servo.max_velocity,
        area_interval: cfg.servo.area_interval,
    };
    Ok((TriaxialRig::new(sim, servo)?, bonds))
}

/// Crack tallies by mode.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
struct Tally {
    tension: u64,
    shear: u64,
    records: Vec<soildem_engine::Crack>,
}

impl Tally {
    fn take(&mut self, sim: &mut Simulation) {
        for c in sim.take_cracks() {
            match c.mode {
                CrackMode::Tension => self.tension += 1,
                CrackMode::Shear => self.shear += 1,
            }
            self.records.push(c);
        }
    }
    fn total(&self) -> u64 {
        self.tension + self.shear
    }
}

/// Where the axial loading stands.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Loading {
    consolidation: ConsolidationSummary,
    /// The cell at the start of loading (the strains' reference).
    start: CellState,
    /// Step and time at the start of loading.
    step0: u64,
    time0: f64,
    /// Δt at the start of loading [s].
    dt: f64,
    /// Inertial solid density at the start of loading [kg/m³].
    inertial_density: f64,
    history: Vec<TriaxialRecord>,
    /// Index of the peak deviator in `history`.
    peak: usize,
    /// The output interval under way when a checkpoint was saved inside it: its steps and the
    /// steps done (so that a resumed test runs the same steps).
    interval: Option<(u64, u64)>,
}

/// What a triaxial test has done so far, beyond the engine's state: saved in its checkpoints.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
struct TriaxialProgress {
    bonds_installed: usize,
    consolidation: ConsolidationProgress,
    tally: Tally,
    /// Set once the consolidation is over.
    loading: Option<Loading>,
}

/// Offers the observer a checkpoint of the loading: the progress `p` with the loading `ld`.
fn offer_loading(
    observer: &mut dyn Observer,
    identity: &resume::TestIdentity,
    p: &TriaxialProgress,
    ld: &Loading,
    sim: &Simulation,
) -> Result<(), LabError> {
    resume::offer(observer, "loading", sim.step_count(), || {
        let now = TriaxialProgress {
            loading: Some(ld.clone()),
            ..p.clone()
        };
        resume::encode(identity, &now, sim)
    })
}

/// Runs one triaxial test of `specimen` at confinement `confining_stress` σ₃ [Pa] (physics.md §4.4):
/// isotropic consolidation of all six walls to σ₃, then axial loading at constant platen speed with
/// the lateral walls servoed at σ₃, until `final_axial_strain` (or the post-peak stop). `observer`
/// gets progress for the phases "consolidation" and "loading" and a snapshot per output interval.
pub fn run_triaxial_test(
    specimen: &Specimen,
    cfg: &TriaxialConfig,
    confining_stress: f64,
    observer: &mut dyn Observer,
) -> Result<TriaxialResult, LabError> {
    run_triaxial_test_from(specimen, cfg, confining_stress, observer, None)
}

/// [`run_triaxial_test`], from the start (`resume` = `None`) or from a checkpoint the same test
/// saved (its bytes and the file they came from; see [`crate::resume`]). The observer is offered a
/// checkpoint at every check of the consolidation and every record of the loading; a test resumed
/// from any of them ends bit for bit as the uninterrupted test.
///
/// # Errors
/// As [`run_triaxial_test`]; a checkpoint that is damaged or belongs to another test,
/// configuration or specimen ([`LabError::Resume`]); [`LabError::Interrupted`] when the observer
/// asked to stop.
pub fn run_triaxial_test_from(
    specimen: &Specimen,
    cfg: &TriaxialConfig,
    confining_stress: f64,
    observer: &mut dyn Observer,
    resume: Option<(&[u8], &Path)>,
) -> Result<TriaxialResult, LabError> {
    cfg.validate()?;
    let sigma3 = confining_stress;
    if !(sigma3.is_finite() && sigma3 > 0.0) {
        return Err(LabError::config(
            "triaxial.confining_stress",
            sigma3,
            "> 0 Pa",
        ));
    }
    let (mut rig, bonds_installed) = build_rig(specimen, cfg)?;
    let box0 = rig.cell();
    let identity = TestIdentity::new("triaxial", cfg, sigma3, specimen);
    let mut p = match resume {
        None => TriaxialProgress {
            bonds_installed,
            ..TriaxialProgress::default()
        },
        Some((bytes, path)) => {
            let (p, saved): (TriaxialProgress, Simulation) =
                resume::decode(bytes, path, &identity, cfg.threads)?;
            if let Some(l) = &p.loading {
                if l.peak >= l.history.len().max(1) {
                    return Err(LabError::Resume(format!(
                        "{}: inconsistent checkpoint (peak record {} of {})",
                        path.display(),
                        l.peak,
                        l.history.len()
                    )));
                }
            }
            rig.sim = saved;
            let snapshots = p.loading.as_ref().map_or(0, |l| l.history.len());
            observer.resumed(rig.sim.step_count(), snapshots);
            observer.note(&format!(
                "triaxial sigma3 = {sigma3} Pa: resumed at step {} ({})",
                rig.sim.step_count(),
                if p.loading.is_some() {
                    "loading"
                } else {
                    "consolidation"
                }
            ));
            p
        }
    };

    // Phase 1: isotropic consolidation.
    if p.loading.is_none() {
        observer.note(&format!("triaxial: consolidating to sigma3 = {sigma3} Pa"));
        let c = &cfg.consolidation;
        let mut state = p.consolidation;
        let out = rig.consolidate_from(
            sigma3,
            c.tolerance,
            c.equilibrium_ratio,
            c.check_interval,
            c.max_steps,
            &mut state,
            &mut |sim, state| {
                observer.progress("consolidation", state.steps as f64 / c.max_steps as f64);
                resume::offer(observer, "consolidation", sim.step_count(), || {
                    let now = TriaxialProgress {
                        consolidation: *state,
                        ..p.clone()
                    };
                    resume::encode(&identity, &now, sim)
                })
            },
        )?;
        p.consolidation = state;
        p.tally.take(&mut rig.sim);
        let consolidation_cracks = p.tally.total();
        if !out.converged {
            observer.note(&format!(
                "triaxial: consolidation stopped after {} steps without converging (stress error {:.3e}, unbalanced \
                 ratio {:.3e})",
                out.steps, out.stress_error, out.unbalanced_ratio
            ));
        }
        if cfg.bonding == BondTiming::AfterConsolidation {
            p.bonds_installed = cfg.material.install_bonds(&mut rig.sim)?;
        }
        observer.snapshot(&rig.sim, "consolidation");
        let start = rig.cell();
        let solid = rig.sim.balls().solid_volume();
        let consolidation = ConsolidationSummary {
            steps: out.steps,
            converged: out.converged,
            stress_error: out.stress_error,
            unbalanced_ratio: out.unbalanced_ratio,
            volumetric_strain: strains(&box0, &start).volumetric,
            porosity: 1.0 - solid / start.volume(),
            size: DVec3::new(start.lx, start.ly, start.h),
            cracks: consolidation_cracks,
        };
        // Phase 2 starts: axial loading.
        cfg.check_loading_steps(start.h, rig.sim.dt())?;
        rig.start_axial_loading(cfg.platen_velocity, sigma3)?;
        p.loading = Some(Loading {
            consolidation,
            start,
            step0: rig.sim.step_count(),
            time0: rig.sim.time(),
            dt: rig.sim.dt(),
            inertial_density: rig.inertial_density(),
            history: Vec::new(),
            peak: 0,
            interval: None,
        });
    }
    let mut ld = p.loading.take().expect("loading after consolidation");
    let (start, step0, time0, dt) = (ld.start, ld.step0, ld.time0, ld.dt);
    let strain_rate = 2.0 * cfg.platen_velocity / start.h;
    let inertial_density = ld.inertial_density;
    let d_mean = 2.0 * specimen.radii.iter().sum::<f64>() / specimen.radii.len() as f64;
    let inertial_number = strain_rate * d_mean * (inertial_density / sigma3).sqrt();
    let record = |rig: &TriaxialRig, tally: &Tally, now: &CellState| {
        let e = strains(&start, now);
        let s3 = now.sigma_lateral();
        TriaxialRecord {
            step: rig.sim.step_count(),
            time: rig.sim.time() - time0,
            axial_strain: e.axial,
            volumetric_strain: e.volumetric,
            radial_strain: e.radial,
            sigma1: now.sigma_zz,
            sigma3: s3,
            sigma_xx: now.sigma_xx,
            sigma_yy: now.sigma_yy,
            deviator: now.sigma_zz - s3,
            servo_error: now.max_error(&LATERAL_WALLS, sigma3),
            cracks: tally.total(),
            tension_cracks: tally.tension,
            shear_cracks: tally.shear,
            intact_bonds: rig.sim.intact_bond_count(),
            coordination_number: rig.coordination_number(),
            height: now.h,
        }
    };
    if ld.history.is_empty() {
        ld.history.push(record(&rig, &p.tally, &start));
    }
    // Strain-driven: ε_a grows by ε̇_a·Δt per step (Δt may change at rebuilds with automatic steps).
    let end = cfg.final_axial_strain;
    // Pieces of an output interval between which the progress is reported and a checkpoint
    // offered: whole numbers of servo-area updates, so that the pieces run the same steps as one.
    let piece = rig.servo.area_interval * (100 / rig.servo.area_interval).max(1);
    loop {
        let eps = ld.history.last().map_or(0.0, |r| r.axial_strain);
        let (steps, mut done) = match ld.interval.take() {
            Some(under_way) => under_way,
            None => {
                let step_strain = strain_rate * rig.sim.dt();
                if eps >= end - 0.5 * step_strain {
                    break;
                }
                let per_output = (cfg.output_interval / step_strain).round().max(1.0);
                let left = ((end - eps) / step_strain).round().max(1.0);
                (per_output.min(left) as u64, 0)
            }
        };
        while steps - done > piece {
            rig.run(piece)?;
            done += piece;
            let strain = eps + done as f64 * strain_rate * rig.sim.dt();
            observer.progress("loading", (strain / cfg.final_axial_strain).min(1.0));
            ld.interval = Some((steps, done));
            offer_loading(observer, &identity, &p, &ld, &rig.sim)?;
            ld.interval = None;
        }
        rig.run(steps - done)?;
        p.tally.take(&mut rig.sim);
        let now = rig.cell();
        let r = record(&rig, &p.tally, &now);
        ld.history.push(r);
        if r.deviator > ld.history[ld.peak].deviator {
            ld.peak = ld.history.len() - 1;
        }
        observer.progress(
            "loading",
            (r.axial_strain / cfg.final_axial_strain).min(1.0),
        );
        observer.snapshot(&rig.sim, "loading");
        if let Some(stop) = cfg.stop_after_peak {
            let pk = ld.history[ld.peak];
            if ld.peak > 0
                && r.axial_strain >= pk.axial_strain + stop.extra_strain
                && r.deviator <= (1.0 - stop.drop) * pk.deviator
            {
                break;
            }
        }
        offer_loading(observer, &identity, &p, &ld, &rig.sim)?;
    }
    observer.final_state(&rig.sim);
    let (history, peak, consolidation) = (ld.history, ld.peak, ld.consolidation);
    let mut tally = p.tally;
    let bonds_installed = p.bonds_installed;
    let loading_steps = rig.sim.step_count() - step0;

    let ea: Vec<f64> = history.iter().map(|r| r.axial_strain).collect();
    let ev: Vec<f64> = history.iter().map(|r| r.volumetric_strain).collect();
    let q: Vec<f64> = history.iter().map(|r| r.deviator).collect();
    let (moduli, moduli_error) = match triaxial_moduli(&ea, &ev, &q) {
        Ok(m) => (Some(m), None),
        Err(e) => (None, Some(e.to_string())),
    };
    let pk = history[peak];
    let max_servo_error = history
        .iter()
        .skip(1)
        .map(|r| r.servo_error)
        .fold(0.0, f64::max);
    let mut assumptions = assumptions(cfg);
    assumptions.push(format!(
        "quasi-static check: inertial number I = eps_a_dot d_mean sqrt(rho_inertial/sigma3) = {inertial_number:.2e} \
         (eps_a_dot = {strain_rate:.3e} 1/s, d_mean = {d_mean:.4} m, rho_inertial = {inertial_density:.0} kg/m3)"
    ));
    if specimen.density != cfg.material.density {
        assumptions.push(format!(
            "density: the specimen was generated with rho_s = {} kg/m3; the test uses the material's {} kg/m3",
            specimen.density, cfg.material.density
        ));
    }
    Ok(TriaxialResult {
        confining_stress: sigma3,
        peak_deviator: pk.deviator,
        peak_sigma1: sigma3 + pk.deviator,
        peak_axial_strain: pk.axial_strain,
        e50: moduli.map(|m| m.e50),
        poisson_ratio: moduli.map(|m| m.poisson_ratio),
        e0: moduli.map(|m| m.e0),
        moduli,
        moduli_error,
        bonds_installed,
        cracks: tally.total(),
        tension_cracks: tally.tension,
        shear_cracks: tally.shear,
        crack_records: std::mem::take(&mut tally.records),
        consolidation,
        loading_steps,
        timestep: dt,
        strain_rate,
        inertial_density,
        inertial_number,
        max_servo_error,
        specimen: specimen.report.clone(),
        history,
        assumptions,
    })
}

/// Mohr–Coulomb envelope through several triaxial tests (physics.md §6.3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TriaxialEnvelope {
    /// Confinements σ₃ [Pa], one per test.
    pub sigma3: Vec<f64>,
    /// Major principal stress at failure σ₁ = σ₃ + q_peak [Pa].
    pub sigma1: Vec<f64>,
    /// MIT s–t fit: cohesion c [Pa] and friction angle φ [deg] with the regression.
    pub fit: TriaxialFit,
    /// Common tangents of consecutive circles (curvature of the envelope).
    pub pair_tangents: Vec<PairTangent>,
}

/// Fits c and φ in s–t space through the peaks of `results` (σ₃, σ₁ = σ₃ + q_peak), with the
/// consecutive-pair tangents (`soildem_analysis::mohr_coulomb`).
pub fn triaxial_envelope_fit(results: &[TriaxialResult]) -> Result<TriaxialEnvelope, LabError> {
    let sigma3: Vec<f64> = results.iter().map(|r| r.confining_stress).collect();
    let sigma1: Vec<f64> = results
        .iter()
        .map(|r| r.confining_stress + r.peak_deviator)
        .collect();
    let err = |e: soildem_analysis::AnalysisError| {
        LabError::config(
            "triaxial envelope (sigma3, sigma1)",
            (&sigma3, &sigma1),
            &e.to_string(),
        )
    };
    let fit = fit_triaxial_st(&sigma3, &sigma1).map_err(err)?;
    let pair_tangents = pair_tangents(&sigma3, &sigma1).map_err(err)?;
    Ok(TriaxialEnvelope {
        sigma3,
        sigma1,
        fit,
        pair_tangents,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::StiffnessInput;

    /// Under `deformability` without wall values, each ball–wall contact of the cell takes the
    /// PFC5 ball–facet k_n = πRE_c of its own ball's radius (not the mean radius's).
    #[test]
    fn deformability_walls_take_each_balls_radius() {
        let mut cfg = TriaxialConfig {
            size: DVec3::splat(0.1),
            bonding: BondTiming::None,
            ..TriaxialConfig::default()
        };
        let m = &mut cfg.material;
        m.contact.stiffness_input = StiffnessInput::Deformability;
        m.contact.emod = 1.0e6;
        // Two balls of radii 1 and 2 cm, each 10 µm into the floor.
        let (r, e) = ([0.01, 0.02], 1.0e6);
        let specimen = Specimen {
            size: cfg.size,
            density: 2600.0,
            ids: vec![1, 2],
            radii: r.to_vec(),
            positions: vec![
                DVec3::new(0.03, 0.05, r[0] - 1e-5),
                DVec3::new(0.07, 0.05, r[1] - 1e-5),
            ],
            report: SpecimenReport::default(),
        };
        let (rig, _) = build_rig(&specimen, &cfg).unwrap();
        let floor: Vec<f64> = rig
            .sim
            .wall_contacts()
            .iter()
            .filter(|c| rig.sim.walls()[c.wall as usize].shape.normal().z > 0.5)
            .map(|c| c.kn)
            .collect();
        let pi = std::f64::consts::PI;
        assert_eq!(floor, vec![pi * r[0] * e, pi * r[1] * e]);
    }
}
