//! The direct shear box rig and procedure (physics.md §4.3): walls of the two half boxes, platen
//! servo, consolidation, shearing and the records.
//!
//! Walls (one-sided rectangles, normals towards the balls), with L the box side and h the half height:
//! - lower half (moves in +x at v): bottom plate z = 0; side walls x = 0, x = L, y = 0, y = L from
//!   below the bottom up to the shear plane z = h; a flange at z = h facing up, left of the lower box
//!   (x ∈ [−δ_max, 0] at the start), which carries the upper-box balls over the strip the lower box has
//!   uncovered;
//! - upper half (fixed): side walls x = 0, x = L, y = 0, y = L from z = h up to well above the platen; a
//!   flange at z = h facing down, right of the upper box (x ∈ [L, L + δ_max]), which closes the strip of
//!   the lower box that has moved out from under the upper box; the top platen (L × L), servo-controlled in
//!   z to σ_n on A₀ = L² with the engine's [`Servo`].
//!
//! The side walls of the two halves meet exactly at the shear plane and the flanges close the two strips
//! that open as the halves slide, so no ball can escape. Walls interact only with balls, so their
//! overlaps are harmless.

// Units are written in brackets, `[m]`, as in the rest of the workspace; rustdoc would read them as links.
#![allow(rustdoc::broken_intra_doc_links)]

use crate::error::LabError;
use crate::observer::Observer;
use crate::resume::{self, TestIdentity};
use crate::shear::{
    BondTiming, Reading, ShearConfig, ShearRecord, ShearResult, SlidingRule, SHEAR_BAND_DIAMETERS,
};
use crate::specimen::{unbalanced_ratio, Specimen};
use crate::spheres::sphere_records;
use glam::DVec3;
use serde::{Deserialize, Serialize};
use soildem_analysis::curves::peak_and_residual;
use soildem_engine::{
    Balls, Crack, CrackMode, EngineConfig, Servo, ServoTarget, Simulation, Timestep, Wall,
    WallShape,
};
use std::path::Path;

/// The servo error is checked every this many steps while shearing (and consolidating) [-].
pub const SERVO_CHECK_STEPS: u64 = 10;

/// Wall identifiers of the lower half: bottom, x−, x+, y−, y+, flange.
pub const LOWER_WALL_IDS: [u64; 6] = [11, 12, 13, 14, 15, 16];
/// Wall identifiers of the upper half: x−, x+, y−, y+, flange, platen.
pub const UPPER_WALL_IDS: [u64; 6] = [21, 22, 23, 24, 25, 26];
/// Identifier of the top platen.
pub const PLATEN_ID: u64 = 26;

/// The shear box walls for a box side `l` [m], half height `h` [m], largest shear displacement
/// `travel` [m], platen start height `z_top` [m] and margin `m` [m] (how far walls reach past the box
/// edges where that is harmless). Order: [`LOWER_WALL_IDS`] then [`UPPER_WALL_IDS`]; no velocities or servo.
/// Walls get normal stiffness `kn`, shear stiffness `ks` [N/m] and friction `mu` [-].
#[allow(clippy::too_many_arguments)]
pub fn shear_box_walls(
    l: f64,
    h: f64,
    travel: f64,
    z_top: f64,
    m: f64,
    kn: f64,
    ks: f64,
    mu: f64,
) -> Vec<Wall> {
    let rect = |id, center, normal, axis_u, half_u, half_v| {
        Wall::new(
            id,
            WallShape::Rectangle {
                center,
                normal,
                axis_u,
                half_u,
                half_v,
            },
            kn,
            ks,
            mu,
        )
    };
    let c = 0.5 * l;
    let half_plan = c + m;
    // Lower side walls: z from −m to h; upper side walls: z from h to z_top + 2h.
    let (zl, hl) = (0.5 * (h - m), 0.5 * (h + m));
    let z_up = z_top + 2.0 * h;
    let (zu, hu) = (0.5 * (h + z_up), 0.5 * (z_up - h));
    let flange = 0.5 * (travel + m);
    let (x, y, z) = (DVec3::X, DVec3::Y, DVec3::Z);
    vec![
        rect(11, DVec3::new(c, c, 0.0), z, x, half_plan, half_plan),
        rect(12, DVec3::new(0.0, c, zl), x, y, half_plan, hl),
        rect(13, DVec3::new(l, c, zl), -x, y, half_plan, hl),
        rect(14, DVec3::new(c, 0.0, zl), y, z, hl, half_plan),
        rect(15, DVec3::new(c, l, zl), -y, z, hl, half_plan),
        rect(16, DVec3::new(-flange, c, h), z, x, flange, half_plan),
        rect(21, DVec3::new(0.0, c, zu), x, y, half_plan, hu),
        rect(22, DVec3::new(l, c, zu), -x, y, half_plan, hu),
        rect(23, DVec3::new(c, 0.0, zu), y, z, hu, half_plan),
        rect(24, DVec3::new(c, l, zu), -y, z, hu, half_plan),
        rect(25, DVec3::new(l + flange, c, h), -z, x, flange, half_plan),
        rect(26, DVec3::new(c, c, z_top), -z, x, c, c),
    ]
}

/// What the procedure keeps about the rig.
struct Rig {
    l: f64,
    area0: f64,
    lower: Vec<usize>,
    upper: Vec<usize>,
    platen: usize,
    sigma_n: f64,
    centers: Vec<DVec3>,
    radius_s: f64,
    rule: SlidingRule,
    cracks: Vec<Crack>,
    platen_z0: f64,
    step0: u64,
}

impl Rig {
    fn normal_force(&self, sim: &Simulation) -> f64 {
        sim.walls()[self.platen].normal_force()
    }
    fn servo_error(&self, sim: &Simulation) -> f64 {
        (self.normal_force(sim) / self.area0 - self.sigma_n).abs() / self.sigma_n
    }
    fn shear_displacement(&self, sim: &Simulation) -> f64 {
        sim.walls()[self.lower[0]].displacement.x
    }
    /// σ_yy on the y walls of both halves [Pa].
    fn lateral_stress(&self, sim: &Simulation) -> f64 {
        let w = sim.walls();
        let f: f64 = [self.lower[3], self.lower[4], self.upper[2], self.upper[3]]
            .iter()
            .map(|&i| w[i].normal_force())
            .sum();
        let height = w[self.platen].shape.origin().z;
        f / (2.0 * self.l * height)
    }
    fn collect_cracks(&mut self, sim: &mut Simulation) {
        self.cracks.extend(sim.take_cracks());
    }

    /// One record of the curve.
    fn record(&mut self, sim: &mut Simulation) -> Result<ShearRecord, LabError> {
        self.collect_cracks(sim);
        let delta = self.shear_displacement(sim);
        let fx: f64 = self.upper.iter().map(|&i| sim.walls()[i].force.x).sum();
        let fz = self.normal_force(sim);
        let area_c = self.l * (self.l - delta);
        let tension = self
            .cracks
            .iter()
            .filter(|c| c.mode == CrackMode::Tension)
            .count() as u64;
        let spheres: Vec<(DVec3, f64)> = self.centers.iter().map(|&c| (c, self.radius_s)).collect();
        let spheres = sphere_records(sim, &spheres, self.rule).map_err(|e| {
            LabError::config(
                "shear.measurement_spheres",
                e.to_string(),
                "finite ball data",
            )
        })?;
        Ok(ShearRecord {
            shear_displacement: delta,
            step: sim.step_count() - self.step0,
            shear_stress: fx / self.area0,
            shear_stress_corrected: fx / area_c,
            normal_stress: fz / self.area0,
            normal_stress_corrected: fz / area_c,
            lateral_stress: self.lateral_stress(sim),
            platen_displacement: sim.walls()[self.platen].shape.origin().z - self.platen_z0,
            intact_bonds: sim.intact_bond_count(),
            cracks: self.cracks.len() as u64,
            cracks_tension: tension,
            cracks_shear: self.cracks.len() as u64 - tension,
            unbalanced_ratio: unbalanced_ratio(sim),
            spheres,
        })
    }
}

/// The end of the consolidation, as the shearing and the result need it.
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize)]
struct Consolidated {
    /// Steps at the end of consolidation.
    steps: u64,
    /// Time at the end of consolidation [s].
    time: f64,
    converged: bool,
    /// Servo error |σ − σ_n|/σ_n [-].
    error: f64,
    unbalanced_ratio: f64,
    /// σ_yy [Pa].
    lateral_stress: f64,
    /// Platen height [m].
    platen_z: f64,
    /// Step at which shearing began.
    step: u64,
}

/// What a shear test has done so far, beyond the engine's state: saved in its checkpoints.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
struct ShearProgress {
    bonds_installed: usize,
    /// σ_yy at the first servo check [Pa].
    initial_lateral_stress: Option<f64>,
    /// Set once the consolidation is over.
    consolidated: Option<Consolidated>,
    history: Vec<ShearRecord>,
    /// Cracks taken from the model so far.
    cracks: Vec<Crack>,
    /// Number of the next record.
    k_out: u64,
    /// The output interval under way when a checkpoint was saved inside it: its target
    /// displacement [m], its steps and the steps done (so that a resumed test runs the same steps).
    interval: Option<(f64, u64, u64)>,
    max_servo_error: f64,
    sum_servo_error: f64,
    servo_checks: u64,
    inertial_number: f64,
    effective_density: f64,
}

/// Effective solid density ρ_s·Σm_inertial/Σm [kg/m³] (equals ρ_s without density scaling).
fn effective_density(sim: &Simulation, rho: f64) -> f64 {
    let b = sim.balls();
    let (mi, m): (f64, f64) = (b.inertial_mass.iter().sum(), b.mass.iter().sum());
    if m > 0.0 {
        rho * mi / m
    } else {
        rho
    }
}

/// Checks that `specimen` fits the shear box of `cfg` (L × L × 2h) and has one position and
/// radius per ball.
///
/// # Errors
/// A [`LabError::Config`] naming `specimen.size` or `specimen`.
pub fn check_specimen(specimen: &Specimen, cfg: &ShearConfig) -> Result<(), LabError> {
    let size = cfg.specimen_size();
    if (specimen.size - size).abs().max_element() > 1e-6 * size.max_element() {
        return Err(LabError::config(
            "specimen.size",
            specimen.size.to_array(),
            &format!(
                "the shear box L × L × 2h = [{}, {}, {}] m (box_side, half_height, reading)",
                size.x, size.y, size.z
            ),
        ));
    }
    let n = specimen.ids.len();
    if n == 0 || specimen.positions.len() != n || specimen.radii.len() != n {
        return Err(LabError::config(
            "specimen",
            n,
            "a non-empty specimen with one position and radius per ball",
        ));
    }
    Ok(())
}

/// Runs one direct shear test on `specimen` at normal stress `normal_stress` = σ_n [Pa]: bond (before or
/// after the load), consolidate under the platen servo, then move the lower half by `shear_displacement`
/// at `shear_velocity`, recording every `output_interval`. `observer` gets progress for the phases
/// "consolidation" and "shearing" and a snapshot at the end of consolidation and at every record.
///
/// # Errors
/// An invalid configuration or σ_n, a specimen whose box is not L × L × 2h, or an engine failure.
pub fn run_shear_test(
    specimen: &Specimen,
    cfg: &ShearConfig,
    normal_stress: f64,
    observer: &mut dyn Observer,
) -> Result<ShearResult, LabError> {
    run_shear_test_from(specimen, cfg, normal_stress, observer, None)
}

/// [`run_shear_test`], from the start (`resume` = `None`) or from a checkpoint the same test saved
/// (its bytes and the file they came from; see [`crate::resume`]). The observer is offered a
/// checkpoint at every servo check of the consolidation and every record of the shearing; a test
/// resumed from any of them ends bit for bit as the uninterrupted test.
///
/// # Errors
/// As [`run_shear_test`]; a checkpoint that is damaged or belongs to another test, configuration or
/// specimen ([`LabError::Resume`]); [`LabError::Interrupted`] when the observer asked to stop.
pub fn run_shear_test_from(
    specimen: &Specimen,
    cfg: &ShearConfig,
    normal_stress: f64,
    observer: &mut dyn Observer,
    resume: Option<(&[u8], &Path)>,
) -> Result<ShearResult, LabError> {
    cfg.validate()?;
    if !(normal_stress.is_finite() && normal_stress > 0.0) {
        return Err(LabError::config(
            "shear.normal_stress",
            normal_stress,
            "finite and > 0 Pa",
        ));
    }
    check_specimen(specimen, cfg)?;
    let size = cfg.specimen_size();
    let n = specimen.ids.len();
    let (l, h) = (size.x, cfg.half_height);
    let mat = &cfg.material;
    let mut balls = Balls::new();
    for i in 0..n {
        balls.push(
            specimen.ids[i],
            specimen.positions[i],
            specimen.radii[i],
            mat.density,
        );
    }
    let rmax = specimen.radii.iter().cloned().fold(0.0, f64::max);
    let rmin = specimen.radii.iter().cloned().fold(f64::INFINITY, f64::min);
    let r_mean = specimen.radii.iter().sum::<f64>() / n as f64;
    let z_top = specimen
        .positions
        .iter()
        .zip(&specimen.radii)
        .map(|(p, r)| p.z + r)
        .fold(0.0, f64::max);
    let (wkn, wks) = mat.wall_stiffness(r_mean);
    let mut walls = shear_box_walls(
        l,
        h,
        cfg.shear_displacement,
        z_top,
        2.0 * rmax,
        wkn,
        wks,
        mat.wall.friction,
    );
    mat.finish_walls(&mut walls);
    let platen = walls.len() - 1;
    let mu_plate = cfg.plate_friction_effective();
    walls[0].friction = mu_plate;
    walls[platen].friction = mu_plate;
    walls[platen].servo = Some(Servo {
        target: ServoTarget::Stress(normal_stress),
        gain_factor: cfg.servo_gain,
        max_velocity: cfg.servo_max_velocity,
        area: l * l,
        direction: None,
        group: None,
    });
    let engine = EngineConfig {
        timestep: if cfg.density_scaling {
            Timestep::Fixed(cfg.timestep)
        } else {
            Timestep::Auto { safety: 0.8 }
        },
        gravity: if cfg.gravity {
            DVec3::new(0.0, 0.0, -9.81)
        } else {
            DVec3::ZERO
        },
        local_damping: mat.local_damping,
        dashpot: None,
        contact: mat.linear_model(),
        bond: (cfg.bond_timing != BondTiming::None).then(|| mat.bond_model()),
        rolling: mat.rolling_model(),
        detection_margin: if cfg.bond_timing == BondTiming::None {
            0.0
        } else {
            mat.bond.gap
        },
        skin: None,
        density_scaling: cfg.density_scaling,
        track_energy: false,
        max_overlap_ratio: 0.5,
        threads: cfg.threads,
        seed: cfg.specimen.seed,
        domain: Some(crate::rig::lab_domain(size)),
        periodic: None,
    };
    let mut sim = Simulation::new(engine, balls, walls)?;
    let mut rig = Rig {
        l,
        area0: l * l,
        lower: (0..6).collect(),
        upper: (6..12).collect(),
        platen,
        sigma_n: normal_stress,
        centers: cfg.measurement_centers(),
        radius_s: cfg.measurement_radius,
        rule: cfg.sliding_rule,
        cracks: Vec::new(),
        platen_z0: z_top,
        step0: 0,
    };
    let rho = mat.density;
    let inertial = |sim: &Simulation| {
        let rho_eff = effective_density(sim, rho);
        let d = 2.0 * r_mean;
        let rate = cfg.shear_velocity / (SHEAR_BAND_DIAMETERS * d);
        (rate * d * (rho_eff / normal_stress).sqrt(), rho_eff)
    };
    let identity = TestIdentity::new("direct_shear", cfg, normal_stress, specimen);
    let mut p = match resume {
        None => {
            let mut p = ShearProgress::default();
            if cfg.bond_timing == BondTiming::BeforeLoad {
                p.bonds_installed = mat.install_bonds(&mut sim)?;
            }
            p
        }
        Some((bytes, path)) => {
            let (p, saved): (ShearProgress, Simulation) =
                resume::decode(bytes, path, &identity, cfg.threads)?;
            sim = saved;
            rig.cracks.clone_from(&p.cracks);
            if let Some(c) = &p.consolidated {
                (rig.platen_z0, rig.step0) = (c.platen_z, c.step);
            }
            let snapshots = if p.consolidated.is_some() {
                p.history.len() + 1
            } else {
                0
            };
            observer.resumed(sim.step_count(), snapshots);
            observer.note(&format!(
                "shear σ_n = {normal_stress} Pa: resumed at step {} ({})",
                sim.step_count(),
                if p.consolidated.is_some() {
                    "shearing"
                } else {
                    "consolidation"
                }
            ));
            p
        }
    };
    let save = |p: &mut ShearProgress, rig: &Rig, sim: &Simulation| {
        p.cracks.clone_from(&rig.cracks);
        resume::encode(&identity, &*p, sim)
    };

    // Consolidation: servo until |σ − σ_n|/σ_n < tol and the unbalanced-force ratio is small.
    let max = cfg.consolidation_max_steps;
    if p.consolidated.is_none() {
        observer.progress("consolidation", sim.step_count() as f64 / max as f64);
        let mut converged = false;
        while sim.step_count() < max {
            let k = SERVO_CHECK_STEPS.min(max - sim.step_count());
            sim.run(k)?;
            p.initial_lateral_stress
                .get_or_insert_with(|| rig.lateral_stress(&sim));
            if sim.step_count() % 200 == 0 {
                observer.progress("consolidation", sim.step_count() as f64 / max as f64);
            }
            if rig.servo_error(&sim) < cfg.consolidation_tolerance
                && unbalanced_ratio(&sim) < cfg.equilibrium_ratio
            {
                converged = true;
                break;
            }
            resume::offer(observer, "consolidation", sim.step_count(), || {
                save(&mut p, &rig, &sim)
            })?;
        }
        let c = Consolidated {
            steps: sim.step_count(),
            time: sim.time(),
            converged,
            error: rig.servo_error(&sim),
            unbalanced_ratio: unbalanced_ratio(&sim),
            lateral_stress: rig.lateral_stress(&sim),
            platen_z: sim.walls()[platen].shape.origin().z,
            step: 0,
        };
        if !converged {
            observer.note(&format!(
                "shear σ_n = {normal_stress} Pa: consolidation stopped at the cap of {max} steps \
                 (error {:.2e}, unbalanced ratio {:.2e})",
                c.error, c.unbalanced_ratio
            ));
        }
        if cfg.bond_timing == BondTiming::AfterLoad {
            p.bonds_installed = mat.install_bonds(&mut sim)?;
        }
        observer.progress("consolidation", 1.0);
        observer.snapshot(&sim, "consolidation");

        // Shearing: the lower half moves in +x; the upper half stays; the servo holds σ_n.
        for &i in &rig.lower {
            sim.walls_mut()[i].velocity = DVec3::new(cfg.shear_velocity, 0.0, 0.0);
        }
        cfg.check_shearing_steps(sim.dt())?;
        rig.platen_z0 = c.platen_z;
        rig.step0 = sim.step_count();
        p.consolidated = Some(Consolidated {
            step: rig.step0,
            ..c
        });
        let (i, r) = inertial(&sim);
        (p.inertial_number, p.effective_density) = (i, r);
        p.history.push(rig.record(&mut sim)?);
        p.k_out = 1;
        observer.snapshot(&sim, "shearing");
    }
    let c = p.consolidated.expect("consolidated before shearing");
    let t0 = c.time;
    let (d_max, dd) = (cfg.shear_displacement, cfg.output_interval);
    loop {
        let (target, steps, mut done) = match p.interval.take() {
            Some(under_way) => under_way,
            None => {
                let delta = rig.shear_displacement(&sim);
                if delta >= d_max * (1.0 - 1e-9) {
                    break;
                }
                let target = (p.k_out as f64 * dd).min(d_max);
                let steps = (((target - delta) / (cfg.shear_velocity * sim.dt())) - 1e-6)
                    .ceil()
                    .max(1.0) as u64;
                (target, steps, 0)
            }
        };
        while done < steps {
            let k = SERVO_CHECK_STEPS.min(steps - done);
            sim.run(k)?;
            done += k;
            let e = rig.servo_error(&sim);
            p.max_servo_error = p.max_servo_error.max(e);
            p.sum_servo_error += e;
            p.servo_checks += 1;
            if done < steps {
                // Between records too (an output interval may take hours at a slow speed): the
                // progress, and a checkpoint that resumes inside the interval.
                observer.progress("shearing", (rig.shear_displacement(&sim) / d_max).min(1.0));
                p.interval = Some((target, steps, done));
                resume::offer(observer, "shearing", sim.step_count(), || {
                    save(&mut p, &rig, &sim)
                })?;
                p.interval = None;
            }
        }
        if rig.shear_displacement(&sim) >= target * (1.0 - 1e-9) {
            p.k_out += 1;
            let rec = rig.record(&mut sim)?;
            p.history.push(rec);
            let (i, r) = inertial(&sim);
            p.inertial_number = p.inertial_number.max(i);
            p.effective_density = p.effective_density.max(r);
            observer.progress("shearing", (rig.shear_displacement(&sim) / d_max).min(1.0));
            observer.snapshot(&sim, "shearing");
            resume::offer(observer, "shearing", sim.step_count(), || {
                save(&mut p, &rig, &sim)
            })?;
        }
    }
    rig.collect_cracks(&mut sim);
    observer.final_state(&sim);

    let history = std::mem::take(&mut p.history);
    let delta: Vec<f64> = history.iter().map(|r| r.shear_displacement).collect();
    let col = |f: fn(&ShearRecord) -> f64| history.iter().map(f).collect::<Vec<f64>>();
    let aerr = |e: soildem_analysis::AnalysisError| {
        LabError::config("shear.output_interval", dd, &e.to_string())
    };
    let nominal = peak_and_residual(&delta, &col(|r| r.shear_stress)).map_err(aerr)?;
    let corrected = peak_and_residual(&delta, &col(|r| r.shear_stress_corrected)).map_err(aerr)?;
    let sigma_c = peak_and_residual(&delta, &col(|r| r.normal_stress_corrected)).map_err(aerr)?;
    let shearing_steps = sim.step_count() - rig.step0;
    let mut result = ShearResult {
        normal_stress_target: normal_stress,
        box_side: l,
        half_height: h,
        peak_shear_stress: nominal.peak_tau,
        peak_displacement: nominal.peak_displacement,
        peak_shear_stress_corrected: corrected.peak_tau,
        peak_displacement_corrected: corrected.peak_displacement,
        peak_normal_stress_corrected: history[corrected.peak_index].normal_stress_corrected,
        residual_shear_stress: nominal.residual_tau,
        residual_shear_stress_corrected: corrected.residual_tau,
        residual_normal_stress_corrected: sigma_c.residual_tau,
        history,
        cracks: std::mem::take(&mut rig.cracks),
        bonds_installed: p.bonds_installed,
        consolidation_steps: c.steps,
        consolidation_time: c.time,
        consolidation_converged: c.converged,
        consolidation_settlement: z_top - c.platen_z,
        consolidation_error: c.error,
        consolidation_unbalanced_ratio: c.unbalanced_ratio,
        initial_lateral_stress: p.initial_lateral_stress.unwrap_or(0.0),
        consolidation_lateral_stress: c.lateral_stress,
        shearing_steps,
        shearing_time: sim.time() - t0,
        timestep: sim.dt(),
        max_servo_error: p.max_servo_error,
        mean_servo_error: if p.servo_checks > 0 {
            p.sum_servo_error / p.servo_checks as f64
        } else {
            0.0
        },
        inertial_number: p.inertial_number,
        effective_density: p.effective_density,
        measurement_centers: rig.centers.clone(),
        measurement_radius: cfg.measurement_radius,
        specimen: specimen.report.clone(),
        assumptions: Vec::new(),
    };
    result.assumptions = assumptions(cfg, &result, (rmin, rmax), r_mean);
    observer.progress("shearing", 1.0);
    Ok(result)
}

/// Every choice the paper leaves open, in words, with the values this run used.
fn assumptions(
    cfg: &ShearConfig,
    r: &ShearResult,
    (rmin, rmax): (f64, f64),
    r_mean: f64,
) -> Vec<String> {
    let m = &cfg.material;
    let mut a = Vec::new();
    a.push(match cfg.reading {
        Reading::Physical => format!(
            "reading = physical: the stated box {:.0} x {:.0} x (2 x {:.0}) mm filled to n = {} gives {} balls of \
             R = {:.2}-{:.2} mm; Table 1's 1859 balls would fill only about 95 x 95 x 40 mm (physics.md §7)",
            r.box_side * 1e3, r.box_side * 1e3, r.half_height * 1e3, cfg.specimen.porosity, r.specimen.balls,
            rmin * 1e3, rmax * 1e3
        ),
        Reading::PaperCount => format!(
            "reading = paper_count: box side scaled to L = {:.1} mm so that {} balls give n = {} in a box of height \
             {:.0} mm (the paper's 200 mm box would need about 8,300; physics.md §7)",
            r.box_side * 1e3, cfg.paper_ball_count, cfg.specimen.porosity, 2e3 * r.half_height
        ),
    });
    a.push(format!(
        "specimen generation: {} (genesis friction {}, seed {}); the paper used gravitational settling; radius \
         expansion is faster and reaches the target porosity up to the scatter of the drawn radii (the ball \
         count is the target solid volume over the mean ball volume); it locks in a lateral stress of {:.0} Pa as \
         the specimen enters the box (K0 = {:.2} after consolidation); box porosity {:.3}, interior (spheres) {:.3}",
        r.specimen.method,
        cfg.specimen.genesis_friction,
        cfg.specimen.seed,
        r.initial_lateral_stress,
        r.consolidation_lateral_stress / r.normal_stress_target,
        r.specimen.porosity,
        r.history.first().map_or(f64::NAN, |h| {
            h.spheres.iter().map(|s| s.porosity).sum::<f64>() / h.spheres.len().max(1) as f64
        })
    ));
    a.push(format!(
        "contact stiffness: {}; parallel bonds \
         {:?} strength form, lambda = {}, kn_bar = {} Pa/m, ks_bar = {} Pa/m, sigma_c = {} Pa, tau_c = {} Pa, beta = {}",
        m.contact_text(), m.bond.strength,
        m.bond.radius_multiplier, m.bond.kn, m.bond.ks, m.bond.normal_strength, m.bond.shear_strength,
        m.bond.moment_factor
    ));
    a.push(m.strength_text());
    a.push(format!(
        "walls (paper gives none): {}; side walls and flanges \
         friction {}; bottom plate and platen friction {} (rough plates, as a real box's serrated plates: with \
         smooth plates a 200 x 20 mm half cannot carry the interface shear to the far end and fails by passive \
         wedges at the end walls, so tau would scale with 1/L)",
        m.wall_stiffness_text(r_mean),
        m.wall.friction,
        cfg.plate_friction_effective()
    ));
    a.push(format!(
        "shear velocity 300 mm/min read as v = {} m/s of the lower half in +x (paper Fig. 5b); the upper half and \
         the platen are fixed in x and y; stop at delta = {} m",
        cfg.shear_velocity, cfg.shear_displacement
    ));
    a.push(
        "area: the servo holds sigma_n on the nominal area A0 = L^2; both tau = Fx/A0 and the corrected \
         tau_c = Fx/(L(L - delta)) are recorded (the paper does not say which); Fx is the x force of the balls on the \
         upper half's walls"
            .into(),
    );
    a.push(match cfg.bond_timing {
        BondTiming::None => "bond timing: none (no parallel bonds: the unbonded material)".into(),
        t => format!(
            "bond timing: {} (physics.md §5.3; the paper does not say); bonds on every ball pair with gap <= {} m, \
             created with zero force; {} bonds",
            if t == BondTiming::BeforeLoad {
                "before_load (after generation, before the normal load)"
            } else {
                "after_load (after consolidation, before shearing)"
            },
            m.bond.gap,
            r.bonds_installed
        ),
    });
    a.push(if cfg.density_scaling {
        format!(
            "density scaling with a fixed timestep dt = {} s (inertial masses raised so dt is stable, gravity \
             uses the true mass); effective density up to {:.0} kg/m3 against {} kg/m3; inertial number \
             I = gamma_dot d sqrt(rho_eff/sigma_n) with gamma_dot = v/({} d_mean) is {:.2e} (quasi-static below 1e-3)",
            cfg.timestep, r.effective_density, m.density, SHEAR_BAND_DIAMETERS, r.inertial_number
        )
    } else {
        format!(
            "no density scaling: automatic timestep (0.8 of critical), dt = {:.3e} s; inertial number {:.2e}",
            r.timestep, r.inertial_number
        )
    });
    a.push(format!(
        "platen servo (the paper's FISH servo is unpublished): PFC5 form v = G(F_target - F), G = alpha/(K_c dt), \
         alpha = {}, |v| <= {} m/s; consolidation until |sigma - sigma_n|/sigma_n < {} and unbalanced ratio < {} \
         (converged: {}, {} steps)",
        cfg.servo_gain, cfg.servo_max_velocity, cfg.consolidation_tolerance, cfg.equilibrium_ratio,
        r.consolidation_converged, r.consolidation_steps
    ));
    a.push(format!(
        "local damping alpha = {} (PFC4 default, paper silent); gravity {}",
        m.local_damping,
        if cfg.gravity { "on (9.81 m/s2)" } else { "off" }
    ));
    a.push(
        "box: side walls of the halves meet at the shear plane; flanges at the shear plane (lower half, facing \
         up, left; upper half, facing down, right) close the strips that open as the halves slide"
            .into(),
    );
    a.push(format!(
        "measurement spheres: {} of radius {} m on the shear plane at x = L k/(count+1), y = L/2 (fixed in space); \
         sliding fraction over ball-ball contacts with Fn > 0 {} (slip when |Fs| >= 0.999 mu Fn)",
        cfg.measurement_spheres,
        cfg.measurement_radius,
        match cfg.sliding_rule {
            SlidingRule::IncludeBonded => "includes contacts with an intact parallel bond (PFC4 wording)",
            SlidingRule::ExcludeBonded => "excludes contacts with an intact parallel bond",
        }
    ));
    a.push(
        "peak = largest recorded tau; residual = displacement-weighted mean over the last 20 % of the shear \
         displacement; envelope fits use the target sigma_n (nominal) or the corrected-area sigma_c"
            .into(),
    );
    a
}
