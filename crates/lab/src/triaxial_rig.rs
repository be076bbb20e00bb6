//! The triaxial cell as six servo-controlled walls around a cuboid specimen (physics.md §4.4).
//!
//! [`TriaxialRig`] owns the engine model and knows which wall is which. It measures the wall
//! stresses and strains from the current wall separations, keeps the servo areas equal to the
//! current face areas, and drives the two phases of the test: isotropic consolidation of all six
//! walls to σ₃ ([`TriaxialRig::consolidate`]) and strain-controlled axial loading with the four
//! lateral walls servoed at σ₃ ([`TriaxialRig::start_axial_loading`]). [`crate::triaxial`] builds
//! the whole test on it; the FCC array-strength test drives it directly.
//!
//! Sign conventions: stresses and strains are compression-positive. The axial direction is z.

// Units are written in brackets, `[m]`, as in the rest of the workspace; rustdoc would read them as links.
#![allow(rustdoc::broken_intra_doc_links)]

use crate::error::LabError;
use crate::specimen::unbalanced_ratio;
use serde::{Deserialize, Serialize};
use soildem_engine::{DVec3, Servo, ServoTarget, Simulation};

/// Index of the x− wall in [`crate::rig::box_walls`] order.
pub const WALL_X_MINUS: usize = 0;
/// Index of the x+ wall.
pub const WALL_X_PLUS: usize = 1;
/// Index of the y− wall.
pub const WALL_Y_MINUS: usize = 2;
/// Index of the y+ wall.
pub const WALL_Y_PLUS: usize = 3;
/// Index of the bottom platen (z−).
pub const WALL_BOTTOM: usize = 4;
/// Index of the top platen (z+).
pub const WALL_TOP: usize = 5;
/// The four lateral walls.
pub const LATERAL_WALLS: [usize; 4] = [WALL_X_MINUS, WALL_X_PLUS, WALL_Y_MINUS, WALL_Y_PLUS];

/// Current wall separations and the stresses the walls carry (physics.md §4.4).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CellState {
    /// Separation of the x walls L_x [m].
    pub lx: f64,
    /// Separation of the y walls L_y [m].
    pub ly: f64,
    /// Separation of the platens, the specimen height H [m].
    pub h: f64,
    /// σ_xx = (F_x− + F_x+)/(2 L_y H) [Pa], compression-positive.
    pub sigma_xx: f64,
    /// σ_yy = (F_y− + F_y+)/(2 L_x H) [Pa].
    pub sigma_yy: f64,
    /// σ_zz = (F_bottom + F_top)/(2 L_x L_y) [Pa], the axial stress σ₁ during loading.
    pub sigma_zz: f64,
    /// Compressive normal stress on each wall, F_n/A with its own face area, in wall order [Pa].
    pub wall_stress: [f64; 6],
}

impl CellState {
    /// Volume V = L_x L_y H [m³].
    pub fn volume(&self) -> f64 {
        self.lx * self.ly * self.h
    }

    /// Mean lateral stress σ₃ = (σ_xx + σ_yy)/2 [Pa].
    pub fn sigma_lateral(&self) -> f64 {
        0.5 * (self.sigma_xx + self.sigma_yy)
    }

    /// Largest relative deviation max_k |σ_k/σ_target − 1| over the walls `walls` [-].
    pub fn max_error(&self, walls: &[usize], target: f64) -> f64 {
        walls
            .iter()
            .map(|&k| (self.wall_stress[k] / target - 1.0).abs())
            .fold(0.0, f64::max)
    }
}

/// Servo settings shared by all walls (physics.md §4.2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ServoSettings {
    /// Gain factor α of G = α/(K^c Δt) [-].
    pub gain_factor: f64,
    /// Largest wall speed |v| [m/s].
    pub max_velocity: f64,
    /// Steps between updates of the servo areas from the current wall separations.
    pub area_interval: u64,
}

/// Outcome of the isotropic consolidation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ConsolidationOutcome {
    /// Steps run.
    pub steps: u64,
    /// True when the stress tolerance and the equilibrium ratio were both met.
    pub converged: bool,
    /// Largest wall stress error max_k |σ_k/σ₃ − 1| at the end [-].
    pub stress_error: f64,
    /// Mean unbalanced-force ratio at the end [-].
    pub unbalanced_ratio: f64,
}

/// Where an isotropic consolidation stands ([`TriaxialRig::consolidate_from`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ConsolidationProgress {
    /// Steps run.
    pub steps: u64,
    /// Checks in a row that met both criteria.
    pub good: u32,
    /// Largest wall stress error at the last check [-].
    pub stress_error: f64,
    /// Mean unbalanced-force ratio at the last check [-].
    pub unbalanced_ratio: f64,
}

impl Default for ConsolidationProgress {
    fn default() -> Self {
        Self {
            steps: 0,
            good: 0,
            stress_error: f64::INFINITY,
            unbalanced_ratio: f64::INFINITY,
        }
    }
}

/// The triaxial cell: the engine model plus the roles of its six walls.
pub struct TriaxialRig {
    /// The engine model. Walls 0–5 are x−, x+, y−, y+, bottom, top ([`crate::rig::box_walls`]).
    pub sim: Simulation,
    /// Servo settings.
    pub servo: ServoSettings,
}

impl TriaxialRig {
    /// Wraps a model whose first six walls are the box walls in [`crate::rig::box_walls`] order with
    /// inward normals ±x, ±y, ±z.
    pub fn new(sim: Simulation, servo: ServoSettings) -> Result<Self, LabError> {
        let w = sim.walls();
        let expected = [
            DVec3::X,
            -DVec3::X,
            DVec3::Y,
            -DVec3::Y,
            DVec3::Z,
            -DVec3::Z,
        ];
        if w.len() < 6 || (0..6).any(|k| w[k].shape.normal().dot(expected[k]) < 0.999_999) {
            return Err(LabError::config(
                "triaxial walls",
                w.len(),
                "six box walls with inward normals +x, -x, +y, -y, +z, -z (rig::box_walls order)",
            ));
        }
        if !(servo.gain_factor > 0.0 && servo.gain_factor <= 1.0) {
            return Err(LabError::config(
                "triaxial.servo.gain_factor",
                servo.gain_factor,
                "0 < alpha <= 1",
            ));
        }
        if !(servo.max_velocity.is_finite() && servo.max_velocity > 0.0) {
            return Err(LabError::config(
                "triaxial.servo.max_velocity",
                servo.max_velocity,
                "> 0 m/s",
            ));
        }
        if servo.area_interval == 0 {
            return Err(LabError::config(
                "triaxial.servo.area_interval",
                0,
                ">= 1 step",
            ));
        }
        let rig = Self { sim, servo };
        let c = rig.cell();
        if !(c.lx > 0.0 && c.ly > 0.0 && c.h > 0.0) {
            return Err(LabError::config(
                "triaxial walls",
                (c.lx, c.ly, c.h),
                "positive separations of opposite walls",
            ));
        }
        Ok(rig)
    }

    /// Wall separations (L_x, L_y, H) [m] from the wall reference points.
    pub fn separations(&self) -> (f64, f64, f64) {
        let w = self.sim.walls();
        let p = |k: usize| w[k].shape.origin();
        (
            p(WALL_X_PLUS).x - p(WALL_X_MINUS).x,
            p(WALL_Y_PLUS).y - p(WALL_Y_MINUS).y,
            p(WALL_TOP).z - p(WALL_BOTTOM).z,
        )
    }

    /// Face area seen by wall `k` with the current separations: A_x = L_y H, A_y = L_x H,
    /// A_z = L_x L_y [m²].
    pub fn face_area(&self, k: usize) -> f64 {
        let (lx, ly, h) = self.separations();
        match k {
            WALL_X_MINUS | WALL_X_PLUS => ly * h,
            WALL_Y_MINUS | WALL_Y_PLUS => lx * h,
            _ => lx * ly,
        }
    }

    /// Separations and wall stresses from last step's wall forces.
    pub fn cell(&self) -> CellState {
        let (lx, ly, h) = self.separations();
        let w = self.sim.walls();
        let f = |k: usize| w[k].normal_force();
        let mut wall_stress = [0.0; 6];
        for (k, s) in wall_stress.iter_mut().enumerate() {
            *s = f(k) / self.face_area(k);
        }
        CellState {
            lx,
            ly,
            h,
            sigma_xx: (f(WALL_X_MINUS) + f(WALL_X_PLUS)) / (2.0 * ly * h),
            sigma_yy: (f(WALL_Y_MINUS) + f(WALL_Y_PLUS)) / (2.0 * lx * h),
            sigma_zz: (f(WALL_BOTTOM) + f(WALL_TOP)) / (2.0 * lx * ly),
            wall_stress,
        }
    }

    /// Puts a stress servo holding `sigma` [Pa] on each wall of `walls` (clearing their velocity);
    /// the servo area is the current face area.
    pub fn set_stress_servo(&mut self, walls: &[usize], sigma: f64) {
        let areas: Vec<f64> = walls.iter().map(|&k| self.face_area(k)).collect();
        let s = self.servo;
        for (&k, a) in walls.iter().zip(areas) {
            let w = &mut self.sim.walls_mut()[k];
            w.velocity = DVec3::ZERO;
            w.servo = Some(Servo {
                target: ServoTarget::Stress(sigma),
                gain_factor: s.gain_factor,
                max_velocity: s.max_velocity,
                area: a,
                direction: None,
                group: None,
            });
        }
    }

    /// Sets every servo's area to the current face area of its wall (the lateral faces shrink as the
    /// platens approach).
    pub fn update_servo_areas(&mut self) {
        let areas: Vec<f64> = (0..6).map(|k| self.face_area(k)).collect();
        for (k, a) in areas.into_iter().enumerate() {
            if let Some(s) = &mut self.sim.walls_mut()[k].servo {
                s.area = a;
            }
        }
    }

    /// Runs `n` steps, refreshing the servo areas every `area_interval` steps.
    pub fn run(&mut self, n: u64) -> Result<(), LabError> {
        let mut done = 0;
        while done < n {
            let k = self.servo.area_interval.min(n - done);
            self.sim.run(k)?;
            done += k;
            self.update_servo_areas();
        }
        Ok(())
    }

    /// Isotropic consolidation: all six walls servo to `sigma3` [Pa] until every wall stress is within
    /// `tolerance` (relative) of it and the mean unbalanced-force ratio is below `equilibrium_ratio`
    /// on two checks in a row (checked every `check_interval` steps), or `max_steps` are done.
    /// `progress` receives the fraction of `max_steps` done.
    pub fn consolidate(
        &mut self,
        sigma3: f64,
        tolerance: f64,
        equilibrium_ratio: f64,
        check_interval: u64,
        max_steps: u64,
        progress: &mut dyn FnMut(f64),
    ) -> Result<ConsolidationOutcome, LabError> {
        let mut state = ConsolidationProgress::default();
        let out = self.consolidate_from(
            sigma3,
            tolerance,
            equilibrium_ratio,
            check_interval,
            max_steps,
            &mut state,
            &mut |_, s| {
                progress(s.steps as f64 / max_steps as f64);
                Ok(())
            },
        )?;
        progress(out.steps as f64 / max_steps as f64);
        Ok(out)
    }

    /// [`TriaxialRig::consolidate`] from `state` (the default at the start; a saved one to resume).
    /// `on_check(sim, state)` is called after every check that does not end the consolidation: the
    /// point where a test reports progress and may save a checkpoint.
    #[allow(clippy::too_many_arguments)]
    pub fn consolidate_from(
        &mut self,
        sigma3: f64,
        tolerance: f64,
        equilibrium_ratio: f64,
        check_interval: u64,
        max_steps: u64,
        state: &mut ConsolidationProgress,
        on_check: &mut dyn FnMut(&Simulation, &ConsolidationProgress) -> Result<(), LabError>,
    ) -> Result<ConsolidationOutcome, LabError> {
        if !(sigma3.is_finite() && sigma3 > 0.0) {
            return Err(LabError::config("confining_stress", sigma3, "> 0 Pa"));
        }
        if state.steps == 0 {
            // Resumed, the walls keep the servos and velocities of the saved model.
            self.set_stress_servo(&[0, 1, 2, 3, 4, 5], sigma3);
        }
        let all = [0, 1, 2, 3, 4, 5];
        while state.steps < max_steps {
            let n = check_interval.max(1).min(max_steps - state.steps);
            self.run(n)?;
            state.steps += n;
            state.stress_error = self.cell().max_error(&all, sigma3);
            state.unbalanced_ratio = unbalanced_ratio(&self.sim);
            state.good =
                if state.stress_error < tolerance && state.unbalanced_ratio < equilibrium_ratio {
                    state.good + 1
                } else {
                    0
                };
            if state.good >= 2 {
                break;
            }
            on_check(&self.sim, state)?;
        }
        Ok(ConsolidationOutcome {
            steps: state.steps,
            converged: state.good >= 2,
            stress_error: state.stress_error,
            unbalanced_ratio: state.unbalanced_ratio,
        })
    }

    /// Starts strain-controlled axial loading: the platens lose their servos and move towards each
    /// other, each at `platen_velocity` [m/s]; the four lateral walls servo at `sigma3` [Pa].
    pub fn start_axial_loading(
        &mut self,
        platen_velocity: f64,
        sigma3: f64,
    ) -> Result<(), LabError> {
        if !(platen_velocity.is_finite() && platen_velocity > 0.0) {
            return Err(LabError::config(
                "triaxial.platen_velocity",
                platen_velocity,
                "> 0 m/s",
            ));
        }
        self.set_stress_servo(&LATERAL_WALLS, sigma3);
        let w = self.sim.walls_mut();
        w[WALL_BOTTOM].servo = None;
        w[WALL_BOTTOM].velocity = DVec3::new(0.0, 0.0, platen_velocity);
        w[WALL_TOP].servo = None;
        w[WALL_TOP].velocity = DVec3::new(0.0, 0.0, -platen_velocity);
        Ok(())
    }

    /// Stops every wall and removes the servos.
    pub fn stop_walls(&mut self) {
        for w in self.sim.walls_mut() {
            w.servo = None;
            w.velocity = DVec3::ZERO;
        }
    }

    /// Mean coordination number C_n: active contacts per ball (ball and wall contacts) [-].
    pub fn coordination_number(&self) -> f64 {
        let c = self.sim.contact_counts();
        c.iter().map(|&k| k as f64).sum::<f64>() / c.len().max(1) as f64
    }

    /// Effective (inertial) solid density Σm_inertial/ΣV_ball [kg/m³]; above ρ_s with density scaling.
    pub fn inertial_density(&self) -> f64 {
        let b = self.sim.balls();
        let m: f64 = b.inertial_mass.iter().sum();
        m / b.solid_volume()
    }
}

/// Strains of the cell relative to a reference state (compression-positive, physics.md §4.4).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CellStrains {
    /// Axial strain ε_a = (H₀ − H)/H₀ [-].
    pub axial: f64,
    /// Volumetric strain ε_v = (V₀ − V)/V₀ [-].
    pub volumetric: f64,
    /// Radial strain ε_r = (ε_v − ε_a)/2 [-].
    pub radial: f64,
}

/// Strains of `now` relative to `reference`.
pub fn strains(reference: &CellState, now: &CellState) -> CellStrains {
    let axial = (reference.h - now.h) / reference.h;
    let volumetric = (reference.volume() - now.volume()) / reference.volume();
    CellStrains {
        axial,
        volumetric,
        radial: 0.5 * (volumetric - axial),
    }
}
