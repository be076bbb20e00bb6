//! Planar walls (physics.md §4.1) and the wall servo (§4.2).
//!
//! A wall is one-sided: its `normal` points into the region where balls live. Walls translate with
//! a prescribed velocity, or with the velocity a [`Servo`] computes each step; they do not rotate.

use glam::DVec3;
use serde::{Deserialize, Serialize};

/// Geometry of a wall.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub enum WallShape {
    /// Infinite plane through `point` with unit `normal` (towards the balls).
    Plane {
        /// A point of the plane [m].
        point: DVec3,
        /// Unit normal pointing to the active side [-].
        normal: DVec3,
    },
    /// Finite rectangle: centre, unit normal, in-plane unit axis u and half sizes along u and v = n × u.
    Rectangle {
        /// Centre of the rectangle [m].
        center: DVec3,
        /// Unit normal pointing to the active side [-].
        normal: DVec3,
        /// Unit in-plane axis u (orthogonal to the normal) [-].
        axis_u: DVec3,
        /// Half size along u [m].
        half_u: f64,
        /// Half size along v = n × u [m].
        half_v: f64,
    },
}

impl WallShape {
    /// Unit normal towards the active side.
    pub fn normal(&self) -> DVec3 {
        match *self {
            WallShape::Plane { normal, .. } | WallShape::Rectangle { normal, .. } => normal,
        }
    }

    /// Reference point (plane point or rectangle centre) [m].
    pub fn origin(&self) -> DVec3 {
        match *self {
            WallShape::Plane { point, .. } => point,
            WallShape::Rectangle { center, .. } => center,
        }
    }

    /// Moves the wall by `d` [m].
    pub fn translate(&mut self, d: DVec3) {
        match self {
            WallShape::Plane { point, .. } => *point += d,
            WallShape::Rectangle { center, .. } => *center += d,
        }
    }

    /// Area of a rectangle, 4·half_u·half_v [m²]; `None` for an infinite plane.
    pub fn area(&self) -> Option<f64> {
        match *self {
            WallShape::Plane { .. } => None,
            WallShape::Rectangle { half_u, half_v, .. } => Some(4.0 * half_u * half_v),
        }
    }

    /// Closest point of the wall to `x` and the signed distance of `x` from the wall's plane
    /// (positive on the active side). Returns `None` when `x` is behind the wall.
    #[inline]
    pub fn closest_point(&self, x: DVec3) -> Option<(DVec3, f64)> {
        match *self {
            WallShape::Plane { point, normal } => {
                let h = (x - point).dot(normal);
                (h > 0.0).then(|| (x - h * normal, h))
            }
            WallShape::Rectangle {
                center,
                normal,
                axis_u,
                half_u,
                half_v,
            } => {
                let r = x - center;
                let h = r.dot(normal);
                if h <= 0.0 {
                    return None;
                }
                let axis_v = normal.cross(axis_u);
                let u = r.dot(axis_u).clamp(-half_u, half_u);
                let v = r.dot(axis_v).clamp(-half_v, half_v);
                Some((center + u * axis_u + v * axis_v, h))
            }
        }
    }
}

/// What a servo holds.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub enum ServoTarget {
    /// Target compressive force on the wall along its normal, F^t [N].
    Force(f64),
    /// Target compressive stress σ_req [Pa]; the force is σ·A with A = [`Servo::area`].
    Stress(f64),
}

/// Servo controller for a wall, PFC5 form v = G(F^t − F^c) with G = α/(K^c Δt) (physics.md §4.2).
///
/// The wall moves along its normal towards the balls when the measured compressive force F^c is below
/// the target, away from them when above.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct Servo {
    /// Target force or stress.
    pub target: ServoTarget,
    /// Gain factor α (PFC `gain-factor`), 0 < α ≤ 1 [-].
    pub gain_factor: f64,
    /// Largest wall speed |v| [m/s].
    pub max_velocity: f64,
    /// Area A used to turn a target stress into a force [m²]; defaults to the rectangle area.
    pub area: f64,
}

impl Servo {
    /// Target compressive force F^t [N].
    pub fn target_force(&self) -> f64 {
        match self.target {
            ServoTarget::Force(f) => f,
            ServoTarget::Stress(s) => s * self.area,
        }
    }

    /// Normal speed of the wall (positive towards the balls) [m/s] given the measured compressive force
    /// `f_c` [N], the summed contact stiffness `k_c` [N/m] and the timestep `dt` [s].
    pub fn speed(&self, f_c: f64, k_c: f64, dt: f64) -> f64 {
        let err = self.target_force() - f_c;
        let v = if k_c > 0.0 {
            self.gain_factor * err / (k_c * dt)
        } else {
            // No contact yet: approach at full speed (or retreat, if the target is not compressive).
            self.max_velocity * err.signum()
        };
        v.clamp(-self.max_velocity, self.max_velocity)
    }
}

/// A wall: geometry, contact properties, motion and optional servo.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Wall {
    /// User identifier of the wall.
    pub id: u64,
    /// Geometry.
    pub shape: WallShape,
    /// Normal contact stiffness k_n of ball–wall contacts [N/m].
    pub kn: f64,
    /// Shear contact stiffness k_s of ball–wall contacts [N/m].
    pub ks: f64,
    /// With the `deformability` convention: each ball–wall contact takes k_n = πR·E* (L = R, PFC5's
    /// ball–facet contact, physics.md §2.2) and k_s = k_n/κ* from the ball's radius R, and this
    /// wall's `kn`, `ks` are unused. Ignored by the other conventions. Default false.
    #[serde(default)]
    pub modulus_stiffness: bool,
    /// Friction coefficient μ of ball–wall contacts [-].
    pub friction: f64,
    /// Prescribed velocity [m/s]; with a servo, only its components in the wall plane are used.
    pub velocity: DVec3,
    /// Optional servo acting along the normal.
    pub servo: Option<Servo>,
    /// Force exerted by the balls on the wall, summed over its contacts, last step [N].
    pub force: DVec3,
    /// Summed normal stiffness of the wall's active contacts K^c, last step [N/m].
    pub contact_stiffness: f64,
    /// Number of the wall's active contacts, last step.
    pub contact_count: u32,
    /// Displacement since the start of the run [m].
    pub displacement: DVec3,
}

impl Wall {
    /// A wall at rest with the given shape and contact properties.
    pub fn new(id: u64, shape: WallShape, kn: f64, ks: f64, friction: f64) -> Self {
        Self {
            id,
            shape,
            kn,
            ks,
            modulus_stiffness: false,
            friction,
            velocity: DVec3::ZERO,
            servo: None,
            force: DVec3::ZERO,
            contact_stiffness: 0.0,
            contact_count: 0,
            displacement: DVec3::ZERO,
        }
    }

    /// Compressive force of the balls on the wall along its normal, F^c [N] (positive when pushed).
    pub fn normal_force(&self) -> f64 {
        -self.force.dot(self.shape.normal())
    }

    /// Updates the velocity from the servo (if any) using last step's force; physics.md §1.1 step (1).
    pub fn update_velocity(&mut self, dt: f64) {
        if let Some(servo) = self.servo {
            let n = self.shape.normal();
            let tangential = self.velocity - self.velocity.dot(n) * n;
            let speed = servo.speed(self.normal_force(), self.contact_stiffness, dt);
            self.velocity = tangential + speed * n;
        }
    }
}
