//! The virtual direct shear box test (paper §2.3, Table 1 "Shear box (DEM)"; physics.md §4.3): its
//! configuration, its results and the Mohr–Coulomb envelope of a series of tests.
//!
//! The procedure and the walls live in [`crate::shear_rig`]; [`run_shear_test`] is re-exported here.
//!
//! Geometry: the box is [0, L] × [0, L] in plan; the lower half occupies 0 ≤ z ≤ h, the upper half
//! h ≤ z ≤ 2h, and the shear plane is z = h. The lower half moves in +x at the shear velocity v; the
//! upper half is fixed and its top platen is servo-controlled in z to the normal stress σ_n.

// Units are written in brackets, `[m]`, as in the rest of the workspace; rustdoc would read them as links.
#![allow(rustdoc::broken_intra_doc_links)]

use crate::error::LabError;
use crate::genesis::{generate, generate_from};
use crate::material::Material;
use crate::observer::Observer;
use crate::specimen::{Method, Specimen, SpecimenConfig, SpecimenReport};
use glam::DVec3;
use serde::{Deserialize, Serialize};
use soildem_analysis::mohr_coulomb::{fit_direct_shear, MohrCoulombFit};
use soildem_engine::Crack;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

pub use crate::shear_rig::{run_shear_test, run_shear_test_from};

/// Number of mean grain diameters taken as the shear-band thickness when the inertial number is
/// estimated: γ̇ = v/(10·d̄) (physics.md §1.4 uses a 60 mm band for d̄ = 6 mm).
pub const SHEAR_BAND_DIAMETERS: f64 = 10.0;

/// The paper's DEM particle count for the shear box (Table 1) [-].
pub const PAPER_BALL_COUNT: usize = 1859;

/// When the parallel bonds are installed (physics.md §5.3; the paper does not say).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum BondTiming {
    /// Bond right after generation, before the normal load is applied (default).
    #[default]
    BeforeLoad,
    /// Bond after the specimen has been consolidated under σ_n, just before shearing.
    AfterLoad,
    /// No parallel bonds: the unbonded material (linear contacts only).
    None,
}

/// How the paper's inconsistent box size and particle count are read (physics.md §7).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum Reading {
    /// The stated box, L × L × 2h = 200 × 200 × 40 mm at n = 0.40 (about 8,300 balls of 2.55–3.45 mm).
    #[default]
    Physical,
    /// The stated count: the box side is scaled so that `paper_ball_count` balls give the target porosity
    /// in a box of height 2h (1859 balls: L ≈ 95 mm).
    PaperCount,
}

/// Which contacts the sliding fraction counts (physics.md §2.3).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum SlidingRule {
    /// All contacts with F_n > 0, bonded ones tested through their linear part (PFC4 wording; default).
    #[default]
    IncludeBonded,
    /// Contacts carrying an intact parallel bond are left out.
    ExcludeBonded,
}

/// Configuration of the direct shear test. `Default` is the paper's Table 1 "Shear box (DEM)" column.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct ShearConfig {
    /// Inner side of the square box L [m] (Table 1: 200 mm); with `reading = paper_count` it is replaced by
    /// the side that holds `paper_ball_count` balls.
    pub box_side: f64,
    /// Height of each half box h [m] (Table 1: 2 × 20 mm); the shear plane is z = h.
    pub half_height: f64,
    /// Normal stresses σ_n of the series [Pa] (paper: 48.7, 54.1, 66.7, 79.4 kPa).
    pub normal_stresses: Vec<f64>,
    /// Shear velocity v of the lower half in +x [m/s] (Table 1: 300 mm/min = 5e-3 m/s); the
    /// shearing, δ_max/(v Δt) steps, may take at most [`crate::MAX_STEPS`].
    pub shear_velocity: f64,
    /// Total shear displacement δ_max [m] (paper: 30 mm).
    pub shear_displacement: f64,
    /// Reading of the paper's box size against its particle count: `physical` (the 200 mm box) or
    /// `paper_count` (the box that holds `paper_ball_count` balls).
    pub reading: Reading,
    /// Particle count used by `reading = paper_count` [-] (Table 1: 1859).
    pub paper_ball_count: usize,
    /// Specimen generation: radius expansion to n = 0.40 with genesis friction 0.05 by default, which locks in
    /// an isotropic stress σ₀ ≈ 12 kPa ≈ 0.25·σ_n,min (physics.md §5.2 step 3). Frictionless expansion leaves
    /// the 200 mm box unjammed at n = 0.40 (it never equilibrates); μ = 0.3 locks in ≈ 76 kPa, more than σ_n.
    /// `settle` is the paper's literal method. Missing keys keep these shear defaults.
    #[serde(deserialize_with = "de_specimen")]
    pub specimen: SpecimenConfig,
    /// Micro-parameters (Table 1 shear box column; missing keys keep them).
    #[serde(deserialize_with = "de_material")]
    pub material: Material,
    /// When the bonds are installed: `before_load`, `after_load` (after consolidation under σ_n),
    /// or `none` (no parallel bonds: the unbonded material).
    pub bond_timing: BondTiming,
    /// Friction μ_p of the bottom plate and the top platen [-]; left out, the ball–ball μ. Rough plates
    /// grip the soil as a real box's serrated plates do; the side walls and flanges use `material.wall`.
    pub plate_friction: Option<f64>,
    /// Gain factor α of the platen servo, G = α/(K^c Δt) (physics.md §4.2), 0 < α ≤ 1 [-].
    pub servo_gain: f64,
    /// Largest platen speed |v_z| [m/s].
    pub servo_max_velocity: f64,
    /// Consolidation ends when |σ − σ_n|/σ_n is below this [-] (0.5 %) …
    pub consolidation_tolerance: f64,
    /// … and the mean unbalanced-force ratio is below this [-].
    pub equilibrium_ratio: f64,
    /// Safety cap on the consolidation steps [steps]; if reached, shearing starts anyway and the result says so.
    pub consolidation_max_steps: u64,
    /// Gravity g = 9.81 m/s² in −z during the test (the weight adds ≈ ρ_b·g·2h ≈ 0.6 kPa at the bottom).
    pub gravity: bool,
    /// Density scaling with the fixed timestep `timestep` (physics.md §1.4); off: automatic timestep, true
    /// masses.
    pub density_scaling: bool,
    /// Fixed timestep Δt with density scaling [s]; the inertial masses are raised so that Δt is stable.
    pub timestep: f64,
    /// A record is taken every this much shear displacement Δδ [m] (0.1 mm).
    pub output_interval: f64,
    /// Number of measurement spheres on the shear plane z = h, at x = L·k/(count + 1), y = L/2 [-].
    pub measurement_spheres: usize,
    /// Radius of the measurement spheres R_S [m]; each sphere must lie inside the box.
    pub measurement_radius: f64,
    /// Sliding-fraction rule: `include_bonded` or `exclude_bonded`.
    pub sliding_rule: SlidingRule,
    /// Engine worker threads per test (1 lets the command-line tool run tests in parallel) [-].
    pub threads: usize,
}

impl Default for ShearConfig {
    fn default() -> Self {
        Self {
            box_side: 0.200,
            half_height: 0.020,
            normal_stresses: vec![48.7e3, 54.1e3, 66.7e3, 79.4e3],
            shear_velocity: 5.0e-3,
            shear_displacement: 0.030,
            reading: Reading::Physical,
            paper_ball_count: PAPER_BALL_COUNT,
            specimen: default_specimen(),
            material: Material::direct_shear(),
            bond_timing: BondTiming::BeforeLoad,
            plate_friction: None,
            servo_gain: 0.5,
            servo_max_velocity: 0.05,
            consolidation_tolerance: 0.005,
            equilibrium_ratio: 1e-3,
            consolidation_max_steps: 50_000,
            gravity: true,
            density_scaling: true,
            timestep: 1.5e-4,
            output_interval: 1.0e-4,
            measurement_spheres: 3,
            measurement_radius: 0.018,
            sliding_rule: SlidingRule::IncludeBonded,
            threads: 1,
        }
    }
}

/// The shear test's specimen defaults: radius expansion with genesis friction 0.05.
fn default_specimen() -> SpecimenConfig {
    SpecimenConfig {
        method: Method::Expand,
        genesis_friction: 0.05,
        ..SpecimenConfig::default()
    }
}

fn de_specimen<'de, D: serde::Deserializer<'de>>(d: D) -> Result<SpecimenConfig, D::Error> {
    crate::triaxial_config::overlay(default_specimen(), d, "shear.specimen")
}

fn de_material<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Material, D::Error> {
    crate::triaxial_config::overlay(Material::direct_shear(), d, "shear.material")
}

fn bad(key: &str, value: impl std::fmt::Debug, allowed: &str) -> LabError {
    LabError::config(&format!("shear.{key}"), value, allowed)
}

fn positive(key: &str, v: f64) -> Result<(), LabError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(bad(key, v, "finite and > 0"))
    }
}

impl ShearConfig {
    /// Refuses a shearing phase, δ_max/(v Δt) steps at the timestep `dt` [s], above
    /// [`crate::MAX_STEPS`] (naming `shear_velocity`).
    pub fn check_shearing_steps(&self, dt: f64) -> Result<(), LabError> {
        let timestep = if self.density_scaling {
            "`shear.timestep`"
        } else {
            "automatic"
        };
        let steps = self.shear_displacement / (self.shear_velocity * dt);
        crate::check_phase_steps(
            ("shear.shear_velocity", self.shear_velocity),
            "shear_displacement / (shear_velocity Δt):",
            steps,
            (dt, timestep),
        )
    }

    /// Checks every value; the error names the key (`shear.<key>`, `specimen.<key>`, `material.<key>`),
    /// the value and the allowed range.
    pub fn validate(&self) -> Result<(), LabError> {
        self.specimen.validate()?;
        self.material.validate()?;
        self.material.check_gap(self.specimen.radius_max)?;
        let d_max = 2.0 * self.specimen.radius_max;
        positive("box_side", self.box_side)?;
        positive("half_height", self.half_height)?;
        if self.half_height < d_max {
            return Err(bad(
                "half_height",
                self.half_height,
                &format!(">= one largest diameter 2 R_max = {d_max} m"),
            ));
        }
        if self.normal_stresses.is_empty() {
            return Err(bad(
                "normal_stresses",
                &self.normal_stresses,
                "at least one stress, each > 0 Pa",
            ));
        }
        for &s in &self.normal_stresses {
            if !(s.is_finite() && s > 0.0) {
                return Err(bad(
                    "normal_stresses",
                    &self.normal_stresses,
                    "each σ_n finite and > 0 Pa",
                ));
            }
        }
        if let Some(s) = crate::repeated_stress(&self.normal_stresses) {
            return Err(bad(
                "normal_stresses",
                &self.normal_stresses,
                &format!("stresses that differ to the whole pascal ({s:.0} Pa comes twice; each test is named by it)"),
            ));
        }
        positive("shear_velocity", self.shear_velocity)?;
        if self.paper_ball_count == 0 {
            return Err(bad("paper_ball_count", 0, ">= 1"));
        }
        let l = self.box_side_effective();
        if !(l.is_finite() && l >= 2.0 * d_max) {
            return Err(bad(
                "box_side",
                l,
                &format!(">= two largest diameters 4 R_max = {} m", 2.0 * d_max),
            ));
        }
        let s = self.shear_displacement;
        if !(s.is_finite() && s > 0.0 && s <= 0.5 * l) {
            return Err(bad(
                "shear_displacement",
                s,
                &format!("0 < δ_max <= L/2 = {} m", 0.5 * l),
            ));
        }
        if !(self.servo_gain > 0.0 && self.servo_gain <= 1.0) {
            return Err(bad("servo_gain", self.servo_gain, "0 < α <= 1"));
        }
        positive("servo_max_velocity", self.servo_max_velocity)?;
        let t = self.consolidation_tolerance;
        if !(t > 0.0 && t < 0.1) {
            return Err(bad("consolidation_tolerance", t, "0 < tol < 0.1"));
        }
        let r = self.equilibrium_ratio;
        if !(r > 0.0 && r < 1.0) {
            return Err(bad("equilibrium_ratio", r, "0 < ratio < 1"));
        }
        if self.consolidation_max_steps == 0 || self.consolidation_max_steps > crate::MAX_STEPS {
            return Err(bad(
                "consolidation_max_steps",
                self.consolidation_max_steps,
                &format!("1 to {:e}", crate::MAX_STEPS as f64),
            ));
        }
        if self.density_scaling {
            positive("timestep", self.timestep)?;
            // Quasi-static: a step moves the box or the platen by at most 1 % of the smallest radius.
            let v = self.shear_velocity.max(self.servo_max_velocity);
            let most = 0.01 * self.specimen.radius_min / v;
            if self.timestep > most {
                return Err(bad(
                    "timestep",
                    self.timestep,
                    &format!(
                        "<= {most:.3e} s: a step may move the box (shear_velocity) or the platen \
                         (servo_max_velocity) by at most 1 % of specimen.radius_min"
                    ),
                ));
            }
            self.check_shearing_steps(self.timestep)?;
        }
        let o = self.output_interval;
        if !(o.is_finite() && o > 0.0 && o <= s) {
            return Err(bad(
                "output_interval",
                o,
                &format!("0 < Δδ <= shear_displacement = {s} m"),
            ));
        }
        if self.measurement_spheres > 50 {
            return Err(bad(
                "measurement_spheres",
                self.measurement_spheres,
                "0..=50",
            ));
        }
        if self.measurement_spheres > 0 {
            let rs = self.measurement_radius;
            positive("measurement_radius", rs)?;
            let spacing = l / (self.measurement_spheres + 1) as f64;
            let room = spacing.min(self.half_height);
            if rs > room {
                return Err(bad(
                    "measurement_radius",
                    rs,
                    &format!("<= {room} m, so that every sphere lies inside the box (min of L/(count+1) and h)"),
                ));
            }
        }
        if let Some(mu) = self.plate_friction {
            if !(mu.is_finite() && mu >= 0.0) {
                return Err(bad(
                    "plate_friction",
                    mu,
                    ">= 0 (or omit it to use the ball friction)",
                ));
            }
        }
        if !(1..=soildem_engine::MAX_THREADS).contains(&self.threads) {
            let range = format!(">= 1 and <= {}", soildem_engine::MAX_THREADS);
            return Err(bad("threads", self.threads, &range));
        }
        Ok(())
    }

    /// Box side L used by the test [m]: `box_side`, or with `reading = paper_count`
    /// L = √(N·V̄/((1 − n)·2h)), the side at which N balls of mean volume V̄ give porosity n.
    pub fn box_side_effective(&self) -> f64 {
        match self.reading {
            Reading::Physical => self.box_side,
            Reading::PaperCount => {
                let solid = self.paper_ball_count as f64 * self.specimen.mean_ball_volume();
                (solid / ((1.0 - self.specimen.porosity) * 2.0 * self.half_height)).sqrt()
            }
        }
    }

    /// Size of the specimen L × L × 2h [m].
    pub fn specimen_size(&self) -> DVec3 {
        let l = self.box_side_effective();
        DVec3::new(l, l, 2.0 * self.half_height)
    }

    /// Friction μ_p of the bottom plate and the platen [-]: `plate_friction`, or the ball–ball μ.
    pub fn plate_friction_effective(&self) -> f64 {
        self.plate_friction
            .unwrap_or(self.material.contact.friction)
    }

    /// Centres of the measurement spheres, (L·k/(count + 1), L/2, h) for k = 1..=count [m].
    pub fn measurement_centers(&self) -> Vec<DVec3> {
        let l = self.box_side_effective();
        let n = self.measurement_spheres;
        (1..=n)
            .map(|k| DVec3::new(l * k as f64 / (n + 1) as f64, 0.5 * l, self.half_height))
            .collect()
    }
}

/// Generates the specimen of a shear test: `cfg.specimen` in the box L × L × 2h with `cfg.material`.
/// `progress` receives the genesis steps done so far.
pub fn generate_shear_specimen(
    cfg: &ShearConfig,
    progress: &mut dyn FnMut(u64),
) -> Result<Specimen, LabError> {
    cfg.validate()?;
    generate(&cfg.specimen, &cfg.material, cfg.specimen_size(), progress)
}

/// [`generate_shear_specimen`], reporting to `obs` and offering it checkpoints; with `saved` (a checkpoint's bytes
/// and its file), it goes on from that checkpoint (see [`generate_from`]).
pub fn generate_shear_specimen_from(
    cfg: &ShearConfig,
    obs: &mut dyn crate::observer::Observer,
    saved: Option<(&[u8], &std::path::Path)>,
) -> Result<Specimen, LabError> {
    cfg.validate()?;
    generate_from(
        "direct_shear",
        &cfg.specimen,
        &cfg.material,
        cfg.specimen_size(),
        obs,
        saved,
    )
}

/// State of one measurement sphere at a record.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct SphereRecord {
    /// Porosity n in the sphere [-] (PFC `m_poros`).
    pub porosity: f64,
    /// Coordination number C_n of the balls whose centroid is inside [-] (PFC `m_coord`); `None` if empty.
    pub coordination_number: Option<f64>,
    /// Sliding fraction of the contacts whose point is inside [-] (PFC `m_sfrac`); `None` if none.
    pub sliding_fraction: Option<f64>,
    /// Mean stress σ of the balls whose centroid is inside, compression positive, symmetric part
    /// `[σ_xx, σ_yy, σ_zz, σ_xy, σ_xz, σ_yz]` [Pa] (PFC `m_s11` …; [`crate::stress::sphere_stress`]
    /// with the sphere's porosity); `None` if empty. σ_zz is the normal and σ_xz the shear stress
    /// on the shear plane.
    pub stress: Option<[f64; 6]>,
}

/// One record of the shear curve, taken every `output_interval` of shear displacement.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct ShearRecord {
    /// Shear displacement δ of the lower half [m].
    pub shear_displacement: f64,
    /// Steps since the start of shearing [-].
    pub step: u64,
    /// Nominal shear stress τ = F_x/A₀, A₀ = L² [Pa]; F_x is the x force of the balls on the upper half's
    /// walls, positive when the lower half moves +x.
    pub shear_stress: f64,
    /// Shear stress on the corrected area, τ_c = F_x/(L(L − δ)) [Pa].
    pub shear_stress_corrected: f64,
    /// Normal stress σ = F_z(platen)/A₀ [Pa].
    pub normal_stress: f64,
    /// Normal stress on the corrected area, σ_c = F_z/(L(L − δ)) [Pa].
    pub normal_stress_corrected: f64,
    /// Lateral stress σ_yy on the four y walls (both halves), (ΣF_n)/(2·L·H) with H the platen height [Pa].
    pub lateral_stress: f64,
    /// Platen displacement since the start of shearing, + up (dilation) [m] (paper Fig. 6b).
    pub platen_displacement: f64,
    /// Intact parallel bonds [-].
    pub intact_bonds: usize,
    /// Broken bonds (cracks) since the bonds were installed [-].
    pub cracks: u64,
    /// Cracks in tension [-].
    pub cracks_tension: u64,
    /// Cracks in shear [-].
    pub cracks_shear: u64,
    /// Mean unbalanced-force ratio [-].
    pub unbalanced_ratio: f64,
    /// The measurement spheres, in the order of [`ShearConfig::measurement_centers`].
    pub spheres: Vec<SphereRecord>,
}

/// Everything one direct shear test produces (serialised into the run's JSON).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct ShearResult {
    /// Target normal stress σ_n [Pa].
    pub normal_stress_target: f64,
    /// Box side L [m].
    pub box_side: f64,
    /// Half-box height h [m].
    pub half_height: f64,
    /// The shear curve.
    pub history: Vec<ShearRecord>,
    /// Every bond that broke (consolidation and shearing), in order.
    pub cracks: Vec<Crack>,
    /// Peak nominal shear stress τ_B = max τ [Pa] (paper Eq. 7).
    pub peak_shear_stress: f64,
    /// Shear displacement at the nominal peak δ_B [m].
    pub peak_displacement: f64,
    /// Peak corrected-area shear stress max τ_c [Pa].
    pub peak_shear_stress_corrected: f64,
    /// Shear displacement at the corrected peak [m].
    pub peak_displacement_corrected: f64,
    /// Corrected-area normal stress σ_c at the corrected peak [Pa].
    pub peak_normal_stress_corrected: f64,
    /// Residual nominal shear stress τ_r: mean over the last 20 % of the displacement [Pa].
    pub residual_shear_stress: f64,
    /// Residual corrected-area shear stress, same window [Pa].
    pub residual_shear_stress_corrected: f64,
    /// Mean corrected-area normal stress over the residual window [Pa].
    pub residual_normal_stress_corrected: f64,
    /// Bonds installed [-].
    pub bonds_installed: usize,
    /// Consolidation steps [-].
    pub consolidation_steps: u64,
    /// Simulated consolidation time [s].
    pub consolidation_time: f64,
    /// Whether the consolidation criterion was met within `consolidation_max_steps`.
    pub consolidation_converged: bool,
    /// Platen settlement during consolidation, + down [m].
    pub consolidation_settlement: f64,
    /// Normal-stress error |σ − σ_n|/σ_n at the end of consolidation [-].
    pub consolidation_error: f64,
    /// Lateral stress σ_yy locked in the specimen as it enters the box (first servo check) [Pa].
    pub initial_lateral_stress: f64,
    /// Lateral stress σ_yy at the end of consolidation [Pa]; σ_yy/σ_n is the at-rest ratio K₀.
    pub consolidation_lateral_stress: f64,
    /// Unbalanced-force ratio at the end of consolidation [-].
    pub consolidation_unbalanced_ratio: f64,
    /// Shearing steps [-].
    pub shearing_steps: u64,
    /// Simulated shearing time [s].
    pub shearing_time: f64,
    /// Timestep Δt during shearing [s].
    pub timestep: f64,
    /// Largest |σ − σ_n|/σ_n during shearing, checked every `SERVO_CHECK_STEPS` steps [-].
    pub max_servo_error: f64,
    /// Mean |σ − σ_n|/σ_n during shearing, same checks [-].
    pub mean_servo_error: f64,
    /// Largest inertial number I = γ̇·d̄·√(ρ_eff/σ_n) of the records, γ̇ = v/(10 d̄) [-] (physics.md §1.4).
    pub inertial_number: f64,
    /// Largest effective (density-scaled) solid density ρ_eff = ρ_s·Σm_inertial/Σm of the records [kg/m³].
    pub effective_density: f64,
    /// Centres of the measurement spheres [m].
    pub measurement_centers: Vec<DVec3>,
    /// Radius of the measurement spheres R_S [m].
    pub measurement_radius: f64,
    /// The specimen the test started from.
    pub specimen: SpecimenReport,
    /// Every choice the paper leaves open, in words (for run.json).
    pub assumptions: Vec<String>,
}

/// Mohr–Coulomb envelopes τ = c + σ·tan φ of a direct shear series (physics.md §6.2).
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct ShearEnvelope {
    /// Peak: (σ_n target, nominal τ_B); c [Pa], φ [deg].
    pub peak: MohrCoulombFit,
    /// Residual: (σ_n target, nominal τ_r).
    pub residual: MohrCoulombFit,
    /// Peak on the corrected area: (σ_c at the peak, τ_c peak).
    pub peak_corrected: MohrCoulombFit,
    /// Residual on the corrected area: (mean σ_c, τ_c residual) over the residual window.
    pub residual_corrected: MohrCoulombFit,
}

/// Fits the peak and residual envelopes, nominal and corrected-area, of `results` (one per σ_n).
///
/// # Errors
/// Fewer than 2 tests, or all at the same normal stress (`shear.normal_stresses`).
pub fn shear_envelope_fit(results: &[ShearResult]) -> Result<ShearEnvelope, LabError> {
    let fit = |sig: Vec<f64>, tau: Vec<f64>| {
        fit_direct_shear(&sig, &tau).map_err(|e| {
            bad(
                "normal_stresses",
                results
                    .iter()
                    .map(|r| r.normal_stress_target)
                    .collect::<Vec<_>>(),
                &format!("two or more distinct stresses with finite results ({e})"),
            )
        })
    };
    let col = |f: &dyn Fn(&ShearResult) -> f64| results.iter().map(f).collect::<Vec<f64>>();
    // The corrected fits stand on the measured σ_c: when those coincide, the tests did not hold
    // their σ_n (a consolidation that never converged, a platen that lost the specimen).
    let fit_measured = |what: &str, sig: Vec<f64>, tau: Vec<f64>| {
        fit_direct_shear(&sig, &tau).map_err(|e| {
            LabError::config(
                &format!("results.{what}"),
                &sig,
                &format!(
                    "two or more distinct measured normal stresses ({e}); the tests did not hold \
                     their σ_n: see `consolidation_converged` and the history of each result"
                ),
            )
        })
    };
    let sn = col(&|r| r.normal_stress_target);
    Ok(ShearEnvelope {
        peak: fit(sn.clone(), col(&|r| r.peak_shear_stress))?,
        residual: fit(sn, col(&|r| r.residual_shear_stress))?,
        peak_corrected: fit_measured(
            "peak_normal_stress_corrected",
            col(&|r| r.peak_normal_stress_corrected),
            col(&|r| r.peak_shear_stress_corrected),
        )?,
        residual_corrected: fit_measured(
            "residual_normal_stress_corrected",
            col(&|r| r.residual_normal_stress_corrected),
            col(&|r| r.residual_shear_stress_corrected),
        )?,
    })
}

/// Runs one test per `cfg.normal_stresses` on the same specimen, `parallel` at a time (each with
/// `cfg.threads` engine threads), and returns the results in the order of the stresses.
/// `make_observer(index, σ_n)` gives each test its observer.
///
/// # Errors
/// The first error of any test (the others still finish).
pub fn run_shear_envelope(
    specimen: &Specimen,
    cfg: &ShearConfig,
    parallel: usize,
    make_observer: &(dyn Fn(usize, f64) -> Box<dyn Observer + Send> + Sync),
) -> Result<Vec<ShearResult>, LabError> {
    cfg.validate()?;
    if parallel == 0 {
        return Err(bad("parallel", 0, ">= 1"));
    }
    let stresses = &cfg.normal_stresses;
    let next = AtomicUsize::new(0);
    let slots: Mutex<Vec<Option<Result<ShearResult, LabError>>>> =
        Mutex::new((0..stresses.len()).map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..parallel.min(stresses.len()) {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::SeqCst);
                if i >= stresses.len() {
                    break;
                }
                let mut obs = make_observer(i, stresses[i]);
                let r = run_shear_test(specimen, cfg, stresses[i], obs.as_mut());
                if let Ok(mut s) = slots.lock() {
                    s[i] = Some(r);
                }
            });
        }
    });
    let slots = slots
        .into_inner()
        .map_err(|_| LabError::Generation("a shear test thread panicked".into()))?;
    slots
        .into_iter()
        .map(|s| s.unwrap_or_else(|| Err(LabError::Generation("a shear test did not run".into()))))
        .collect()
}
