//! Ball state as a structure of arrays (physics.md §1.1).
//!
//! Every per-ball quantity lives in its own `Vec`, indexed by the ball's *index* (its
//! position in the arrays). The user-facing identifier is [`Balls::id`].

use crate::law::linear::BallStiffness;
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// Bit flag in [`Balls::fixity`]: the translational velocity is held at its current value.
pub const FIX_TRANSLATION: u8 = 1;
/// Bit flag in [`Balls::fixity`]: the angular velocity is held at its current value.
pub const FIX_ROTATION: u8 = 2;
/// Bit flag in [`Balls::fixity`]: the ball is a member of a clump ([`crate::clump`]), which moves
/// it; the law of motion of free balls leaves it alone.
pub const CLUMP_MEMBER: u8 = 4;

/// All balls of a model, structure-of-arrays, SI units, f64.
#[derive(Debug, Clone, Default, Serialize, Deserialize, PartialEq)]
pub struct Balls {
    /// User identifier of each ball (PFC `b_id`); unique.
    pub id: Vec<u64>,
    /// Centre position x [m].
    pub position: Vec<DVec3>,
    /// Translational velocity v [m/s], half a step out of phase with the position.
    pub velocity: Vec<DVec3>,
    /// Angular velocity ω [rad/s], half a step out of phase with the position.
    pub angular_velocity: Vec<DVec3>,
    /// Summed contact force on the ball, F (excludes gravity and damping) [N].
    pub force: Vec<DVec3>,
    /// Summed contact moment on the ball about its centre, M [N·m].
    pub moment: Vec<DVec3>,
    /// Radius R [m].
    pub radius: Vec<f64>,
    /// Gravitational mass m = ρ(4/3)πR³ [kg].
    pub mass: Vec<f64>,
    /// Moment of inertia I = (2/5)mR² [kg·m²].
    pub inertia: Vec<f64>,
    /// Inertial mass used in the law of motion [kg]; equals `mass` unless density scaling is on.
    pub inertial_mass: Vec<f64>,
    /// Inertial moment used in the law of motion [kg·m²]; equals `inertia` unless density scaling is on.
    pub inertial_inertia: Vec<f64>,
    /// Fixity flags ([`FIX_TRANSLATION`], [`FIX_ROTATION`]): fixed components keep their prescribed velocity.
    pub fixity: Vec<u8>,
    /// Externally applied force F_applied [N] (physics.md §1.1), held constant by the engine.
    pub applied_force: Vec<DVec3>,
    /// The ball's own friction coefficient μ_b ≥ 0 [-] (PFC4's ball `friction`); NaN: none, the
    /// model's μ stands for it. A ball–ball contact takes the smaller of its two balls' (see
    /// [`contact_friction`]); a ball–wall contact under `ball_series` the smaller of the ball's
    /// and the wall's.
    pub friction: Vec<f64>,
    /// The ball's own rolling friction coefficient μ_r ≥ 0 [-] (as `friction`, for the rolling
    /// resistance of [`crate::law::rolling`]); NaN: none, the model's μ_r stands for it. A
    /// ball–ball contact takes the smaller of its two balls' (see [`contact_friction`]); read
    /// only in a model with rolling resistance (`EngineConfig::rolling`). A ball–wall contact
    /// takes the wall's.
    pub rolling_friction: Vec<f64>,
    /// The ball's own normal stiffness k_n ≥ 0 [N/m] (PFC4's ball `kn`), read only under the
    /// `ball_series` convention: a contact puts its two balls' values (or the ball's and the
    /// wall's) in series. NaN: none, the model's `kn` stands for it.
    pub kn: Vec<f64>,
    /// The ball's own shear stiffness k_s ≥ 0 [N/m] (PFC4's ball `ks`), as [`Balls::kn`].
    pub ks: Vec<f64>,
    /// The ball's own modulus E > 0 [Pa], read only under the `deformability` convention: a
    /// contact is its two balls' halves in series, k_n = A/(R_A/E_A + R_B/E_B) with
    /// A = π min(R_A, R_B)² (physics.md §2.2; equal moduli give PFC5's AE/(R_A + R_B)), and a
    /// wall that takes its stiffness from the modulus gives k_n = πR E. NaN: none, the model's
    /// E* stands for it.
    pub emod: Vec<f64>,
}

/// A ball's own value of a property, `own`, or the model's `model` where it has none (NaN).
#[inline]
pub fn own_or_model(model: f64, own: f64) -> f64 {
    if own.is_nan() {
        model
    } else {
        own
    }
}

/// A ball's friction coefficient μ [-]: its own `own`, or the model's `model` where it has none
/// (NaN).
#[inline]
pub fn ball_friction(model: f64, own: f64) -> f64 {
    own_or_model(model, own)
}

/// The friction coefficient μ [-] of a contact between balls of own coefficients `a` and `b`
/// (NaN: the model's `model`): the smaller of the two, PFC4's rule.
#[inline]
pub fn contact_friction(model: f64, a: f64, b: f64) -> f64 {
    ball_friction(model, a).min(ball_friction(model, b))
}

impl Balls {
    /// An empty set of balls.
    pub fn new() -> Self {
        Self::default()
    }

    /// Moves the large arrays into allocations advised for huge pages ([`crate::huge`]; a hint
    /// for models that stream from memory, no change of contents).
    pub fn rehome_large(&mut self) {
        use crate::huge::rehome;
        rehome(&mut self.id);
        for v in [
            &mut self.position,
            &mut self.velocity,
            &mut self.angular_velocity,
            &mut self.force,
            &mut self.moment,
            &mut self.applied_force,
        ] {
            rehome(v);
        }
        for v in [
            &mut self.radius,
            &mut self.mass,
            &mut self.inertia,
            &mut self.inertial_mass,
            &mut self.inertial_inertia,
            &mut self.friction,
            &mut self.rolling_friction,
            &mut self.kn,
            &mut self.ks,
            &mut self.emod,
        ] {
            rehome(v);
        }
        rehome(&mut self.fixity);
    }

    /// Ball `i` as the stiffness conventions see it: its radius and its own stiffnesses and
    /// modulus.
    pub fn stiffness(&self, i: usize) -> BallStiffness {
        BallStiffness {
            radius: self.radius[i],
            kn: self.kn[i],
            ks: self.ks[i],
            emod: self.emod[i],
        }
    }

    /// Number of balls.
    pub fn len(&self) -> usize {
        self.id.len()
    }

    /// True when there are no balls.
    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }

    /// Adds a ball of radius `radius` [m] and solid density `density` [kg/m³] at rest; returns its index.
    pub fn push(&mut self, id: u64, position: DVec3, radius: f64, density: f64) -> usize {
        let mass = density * 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3);
        let inertia = 0.4 * mass * radius * radius;
        self.id.push(id);
        self.position.push(position);
        self.velocity.push(DVec3::ZERO);
        self.angular_velocity.push(DVec3::ZERO);
        self.force.push(DVec3::ZERO);
        self.moment.push(DVec3::ZERO);
        self.radius.push(radius);
        self.mass.push(mass);
        self.inertia.push(inertia);
        self.inertial_mass.push(mass);
        self.inertial_inertia.push(inertia);
        self.fixity.push(0);
        self.applied_force.push(DVec3::ZERO);
        self.friction.push(f64::NAN);
        self.rolling_friction.push(f64::NAN);
        self.kn.push(f64::NAN);
        self.ks.push(f64::NAN);
        self.emod.push(f64::NAN);
        self.id.len() - 1
    }

    /// Keeps the balls for which `keep(index)` is true, preserving their order.
    pub fn retain_indices(&mut self, keep: &[bool]) {
        fn filt<T: Copy>(v: &mut Vec<T>, keep: &[bool]) {
            let mut k = 0;
            for i in 0..v.len() {
                if keep[i] {
                    v[k] = v[i];
                    k += 1;
                }
            }
            v.truncate(k);
        }
        filt(&mut self.id, keep);
        filt(&mut self.position, keep);
        filt(&mut self.velocity, keep);
        filt(&mut self.angular_velocity, keep);
        filt(&mut self.force, keep);
        filt(&mut self.moment, keep);
        filt(&mut self.radius, keep);
        filt(&mut self.mass, keep);
        filt(&mut self.inertia, keep);
        filt(&mut self.inertial_mass, keep);
        filt(&mut self.inertial_inertia, keep);
        filt(&mut self.fixity, keep);
        filt(&mut self.applied_force, keep);
        filt(&mut self.friction, keep);
        filt(&mut self.rolling_friction, keep);
        filt(&mut self.kn, keep);
        filt(&mut self.ks, keep);
        filt(&mut self.emod, keep);
    }

    /// Sets radius `r` [m] of ball `i`, keeping its density: mass and inertia are updated.
    pub fn set_radius(&mut self, i: usize, r: f64) {
        let density = self.mass[i] / (4.0 / 3.0 * std::f64::consts::PI * self.radius[i].powi(3));
        self.radius[i] = r;
        self.mass[i] = density * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
        self.inertia[i] = 0.4 * self.mass[i] * r * r;
        self.inertial_mass[i] = self.mass[i];
        self.inertial_inertia[i] = self.inertia[i];
    }

    /// Kinetic energy ½m v² + ½I ω² of ball `i` with its current velocities and inertial mass and
    /// inertia [J].
    pub fn kinetic_energy(&self, i: usize) -> f64 {
        0.5 * self.inertial_mass[i] * self.velocity[i].length_squared()
            + 0.5 * self.inertial_inertia[i] * self.angular_velocity[i].length_squared()
    }

    /// The index of each ball by its identifier.
    pub fn index_by_id(&self) -> std::collections::HashMap<u64, usize> {
        self.id.iter().enumerate().map(|(i, &id)| (id, i)).collect()
    }

    /// Total solid volume Σ(4/3)πR³ [m³].
    pub fn solid_volume(&self) -> f64 {
        self.radius
            .iter()
            .map(|r| 4.0 / 3.0 * std::f64::consts::PI * r.powi(3))
            .sum()
    }
}
