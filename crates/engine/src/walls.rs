//! Walls (physics.md §4.1): planes, rectangles, discs and open cylinders; and the wall servo
//! (§4.2).
//!
//! A wall is one-sided: a flat wall's `normal` points into the region where balls live, a
//! cylinder holds them inside or outside. Walls move as rigid
//! bodies: they translate with a prescribed velocity (or the velocity a [`Servo`] computes each
//! step) and turn with a prescribed angular velocity about a pivot that moves with them.

use crate::wall_body::WallBody;
use glam::{DQuat, DVec3};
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
    /// Flat disc: centre, unit normal and radius (a round platen, a plate-sinkage plate, a
    /// cylinder's end cap).
    Disk {
        /// Centre of the disc [m].
        center: DVec3,
        /// Unit normal pointing to the active side [-].
        normal: DVec3,
        /// Radius [m].
        radius: f64,
    },
    /// Open cylindrical tube (no end caps) about an axis: a drum, a cell or a trough with the balls
    /// `inside`, a post or a shaft with them outside.
    Cylinder {
        /// Centre of the axis segment [m].
        center: DVec3,
        /// Unit direction of the axis [-].
        axis: DVec3,
        /// Radius [m].
        radius: f64,
        /// Half length along the axis [m].
        half_length: f64,
        /// The balls are inside the tube (its active side faces the axis).
        inside: bool,
    },
    /// Flat triangle, a facet of a mesh ([`crate::mesh`]; made with [`crate::mesh::triangle`]).
    Triangle {
        /// Vertices a, b, c [m], counter-clockwise seen from the active side.
        vertices: [DVec3; 3],
        /// Unit normal (b − a) × (c − a)/|…| towards the active side [-].
        normal: DVec3,
    },
}

impl WallShape {
    /// Unit normal towards the active side; a cylinder's axis (its surface has no one normal).
    pub fn normal(&self) -> DVec3 {
        match *self {
            WallShape::Plane { normal, .. }
            | WallShape::Rectangle { normal, .. }
            | WallShape::Disk { normal, .. }
            | WallShape::Triangle { normal, .. } => normal,
            WallShape::Cylinder { axis, .. } => axis,
        }
    }

    /// True for the flat shapes (plane, rectangle, disc, triangle), whose normal is the surface's
    /// everywhere.
    pub fn is_flat(&self) -> bool {
        !matches!(self, WallShape::Cylinder { .. })
    }

    /// Reference point (plane point, rectangle or disc centre, the middle of a cylinder's axis, a
    /// triangle's centroid) [m].
    pub fn origin(&self) -> DVec3 {
        match *self {
            WallShape::Plane { point, .. } => point,
            WallShape::Triangle {
                vertices: [a, b, c],
                ..
            } => (a + b + c) / 3.0,
            WallShape::Rectangle { center, .. }
            | WallShape::Disk { center, .. }
            | WallShape::Cylinder { center, .. } => center,
        }
    }

    /// Moves the wall by `d` [m].
    pub fn translate(&mut self, d: DVec3) {
        match self {
            WallShape::Plane { point, .. } => *point += d,
            WallShape::Triangle { vertices, .. } => {
                for v in vertices {
                    *v += d;
                }
            }
            WallShape::Rectangle { center, .. }
            | WallShape::Disk { center, .. }
            | WallShape::Cylinder { center, .. } => *center += d,
        }
    }

    /// Turns the wall by the rotation `q` about `pivot` [m]: its reference point, normal and axis
    /// u (a cylinder's axis). They are made unit and orthogonal again, so that no drift builds up
    /// over many small turns.
    pub fn rotate(&mut self, q: DQuat, pivot: DVec3) {
        let turn = |p: &mut DVec3| *p = pivot + q * (*p - pivot);
        match self {
            WallShape::Plane { point, normal } => {
                turn(point);
                *normal = (q * *normal).normalize();
            }
            WallShape::Rectangle {
                center,
                normal,
                axis_u,
                ..
            } => {
                turn(center);
                *normal = (q * *normal).normalize();
                let u = q * *axis_u;
                *axis_u = (u - u.dot(*normal) * *normal).normalize();
            }
            WallShape::Disk { center, normal, .. } => {
                turn(center);
                *normal = (q * *normal).normalize();
            }
            WallShape::Cylinder { center, axis, .. } => {
                turn(center);
                *axis = (q * *axis).normalize();
            }
            WallShape::Triangle { vertices, normal } => {
                for v in vertices {
                    turn(v);
                }
                *normal = (q * *normal).normalize();
            }
        }
    }

    /// The largest distance from `p` of a point of the wall [m]; `None` for an infinite plane.
    pub fn farthest_from(&self, p: DVec3) -> Option<f64> {
        match *self {
            WallShape::Plane { .. } => None,
            WallShape::Rectangle { .. } => self
                .corners()
                .map(|c| c.iter().map(|q| (*q - p).length()).fold(0.0, f64::max)),
            WallShape::Disk {
                center,
                normal,
                radius,
            } => {
                // Out of the plane by h, ρ from the centre within it: the rim's far side.
                let r = p - center;
                let h = r.dot(normal);
                let rho = (r - h * normal).length();
                Some(h.hypot(rho + radius))
            }
            WallShape::Cylinder {
                center,
                radius,
                half_length,
                ..
            } => Some((center - p).length() + radius.hypot(half_length)),
            WallShape::Triangle { vertices, .. } => Some(
                vertices
                    .iter()
                    .map(|v| (*v - p).length())
                    .fold(0.0, f64::max),
            ),
        }
    }

    /// The corners of a rectangle [m]; `None` for the other shapes.
    pub fn corners(&self) -> Option<[DVec3; 4]> {
        match *self {
            WallShape::Plane { .. }
            | WallShape::Disk { .. }
            | WallShape::Cylinder { .. }
            | WallShape::Triangle { .. } => None,
            WallShape::Rectangle {
                center,
                normal,
                axis_u,
                half_u,
                half_v,
            } => {
                let (u, v) = (half_u * axis_u, half_v * normal.cross(axis_u));
                Some([
                    center - u - v,
                    center + u - v,
                    center + u + v,
                    center - u + v,
                ])
            }
        }
    }

    /// Area of a rectangle, 4·half_u·half_v, of a disc, πR², or of a triangle [m²]; `None` for a
    /// plane or a cylinder.
    pub fn area(&self) -> Option<f64> {
        match *self {
            WallShape::Plane { .. } | WallShape::Cylinder { .. } => None,
            WallShape::Rectangle { half_u, half_v, .. } => Some(4.0 * half_u * half_v),
            WallShape::Disk { radius, .. } => Some(std::f64::consts::PI * radius * radius),
            WallShape::Triangle {
                vertices: [a, b, c],
                ..
            } => Some(0.5 * (b - a).cross(c - a).length()),
        }
    }

    /// Closest point of the wall to `x` and the signed distance of `x` from the wall's plane
    /// (positive on the active side). Returns `None` when `x` is behind the wall.
    #[inline(always)]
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
            WallShape::Disk {
                center,
                normal,
                radius,
            } => disk_closest_point(x, center, normal, radius),
            WallShape::Cylinder {
                center,
                axis,
                radius,
                half_length,
                inside,
            } => tube_closest_point(x, center, axis, radius, half_length, inside),
            WallShape::Triangle {
                ref vertices,
                normal,
            } => triangle_closest_point(x, vertices, normal),
        }
    }

    /// The unit vector from a cylinder's axis towards `p` [-] (its outward radius there); `None` for
    /// a flat wall, or on the axis.
    #[inline]
    pub fn outward(&self, p: DVec3) -> Option<DVec3> {
        match *self {
            WallShape::Cylinder { center, axis, .. } => {
                let r = p - center;
                (r - r.dot(axis) * axis).try_normalize()
            }
            _ => None,
        }
    }

    /// False when `x` [m] is certainly farther than `reach` [m] from every point of the wall (a
    /// quick test before [`WallShape::closest_point`]; a flat wall is out of reach far on its
    /// active side, a margin keeping rounding from deciding).
    #[inline]
    pub fn may_reach(&self, x: DVec3, reach: f64) -> bool {
        if self.is_flat() {
            // (A NaN distance may reach: it fails later, naming the ball.)
            let h = (x - self.origin()).dot(self.normal());
            h.partial_cmp(&(1.001 * reach + 1e-9)) != Some(std::cmp::Ordering::Greater)
        } else {
            true
        }
    }
}

/// [`WallShape::closest_point`] of a disc: the foot of `x` on its plane, brought onto the disc
/// along the radius when beyond the rim (kept out of line, as the cylinder's).
#[inline(never)]
fn disk_closest_point(x: DVec3, center: DVec3, normal: DVec3, radius: f64) -> Option<(DVec3, f64)> {
    let r = x - center;
    let h = r.dot(normal);
    if h <= 0.0 {
        return None;
    }
    let q = r - h * normal;
    let rho = q.length();
    let q = if rho > radius { q * (radius / rho) } else { q };
    Some((center + q, h))
}

/// [`WallShape::closest_point`] of a triangle ([`crate::mesh::closest_feature`], kept out of
/// line as the disc's).
#[inline(never)]
fn triangle_closest_point(x: DVec3, v: &[DVec3; 3], n: DVec3) -> Option<(DVec3, f64)> {
    crate::mesh::closest_feature(x, v, n).map(|(cp, _, h)| (cp, h))
}

/// [`WallShape::closest_point`] of a cylinder (kept out of line, so that the flat walls' stays
/// small enough to inline into the step).
#[inline(never)]
fn tube_closest_point(
    x: DVec3,
    center: DVec3,
    axis: DVec3,
    radius: f64,
    half_length: f64,
    inside: bool,
) -> Option<(DVec3, f64)> {
    // The nearest point of the tube: the ball's position along the axis (clamped to the tube's
    // length) and the radius in the ball's direction from the axis.
    let r = x - center;
    let a = r.dot(axis);
    let radial = r - a * axis;
    let d = radial.length();
    let h = if inside { radius - d } else { d - radius };
    if h <= 0.0 || d == 0.0 {
        // Behind the wall, or on the axis (no direction to the wall).
        return None;
    }
    let a = a.clamp(-half_length, half_length);
    Some((center + a * axis + radial * (radius / d), h))
}

/// What a servo holds.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub enum ServoTarget {
    /// Target compressive force on the wall along its normal (or [`Servo::direction`]), F^t [N].
    Force(f64),
    /// Target compressive stress σ_req [Pa]; the force is σ·A with A = [`Servo::area`].
    Stress(f64),
}

/// Servo controller for a wall, PFC5 form v = G(F^t − F^c) with G = α/(K^c Δt) (physics.md §4.2).
///
/// The wall moves along its normal (or [`Servo::direction`]) towards the balls when the measured
/// compressive force F^c is below the target, away from them when above.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct Servo {
    /// Target force or stress.
    pub target: ServoTarget,
    /// Gain factor α (PFC `gain-factor`), 0 < α ≤ 1 [-].
    pub gain_factor: f64,
    /// Largest wall speed |v| [m/s].
    pub max_velocity: f64,
    /// Area A used to turn a target stress into a force [m²]; defaults to the rectangle area
    /// (required for a plane and for a servo of several walls).
    pub area: f64,
    /// The unit direction d in which the servo moves the wall towards the balls [-]; the force it
    /// measures is the balls' push against it, F^c = −F·d. `None`: the wall's normal. Required for
    /// a servo of several walls (their normals differ); a cylinder's servo, which moves its radius,
    /// takes none.
    #[serde(default)]
    pub direction: Option<DVec3>,
    /// One servo for the consecutive walls of this group (a mesh's facets): F^c = −(ΣF)·d and
    /// K^c = ΣK over all of them, and all of them moved at one velocity by the step. `None`: this
    /// wall's own servo.
    #[serde(default)]
    pub group: Option<u64>,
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
        self.speed_to(self.target_force(), f_c, k_c, dt)
    }

    /// The new velocity [m/s] of a wall moving at `velocity` [m/s] under this servo along the
    /// unit direction `d` [-] (its normal, or [`Servo::direction`]): the components across `d`
    /// kept, along `d` [`Servo::speed`] of `f_c` [N], `k_c` [N/m] and `dt` [s].
    pub fn velocity(&self, velocity: DVec3, d: DVec3, f_c: f64, k_c: f64, dt: f64) -> DVec3 {
        let across = velocity - velocity.dot(d) * d;
        across + self.speed(f_c, k_c, dt) * d
    }

    /// [`Servo::speed`] towards the target force `target` [N] (a cylinder's, whose area changes
    /// with its radius).
    pub fn speed_to(&self, target: f64, f_c: f64, k_c: f64, dt: f64) -> f64 {
        let err = target - f_c;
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
    /// Rolling friction coefficient μ_r of ball–wall contacts (PFC `rr_fric`; 0: no rolling
    /// resistance): the rolling moment is capped at μ_r R F_n, R the ball's radius
    /// ([`crate::law::rolling`]) [-].
    #[serde(default)]
    pub rolling_friction: f64,
    /// Prescribed velocity of the pivot [m/s]; with a servo, only its components across the servo's
    /// direction (in the wall plane by default) are used.
    pub velocity: DVec3,
    /// Prescribed angular velocity ω_w about the pivot [rad/s] (default 0: the wall only
    /// translates). A point p of the wall moves at `velocity` + ω_w × (p − `pivot`).
    pub angular_velocity: DVec3,
    /// The point the wall turns about [m]; it moves with `velocity`. Default: the wall's reference
    /// point (the plane's point, the rectangle's or cylinder's centre). Moved by hand during a
    /// run, it needs [`crate::Simulation::refresh`] (the rebuild test measures turns from it).
    pub pivot: DVec3,
    /// Optional servo acting along the normal (or [`Servo::direction`]).
    pub servo: Option<Servo>,
    /// A wall with mass: the balls' forces, gravity and its own load move it
    /// ([`crate::wall_body`]) instead of `velocity` (along its free directions) or a servo.
    /// Default `None`: a prescribed body.
    #[serde(default)]
    pub body: Option<WallBody>,
    /// Force exerted by the balls on the wall, summed over its contacts, last step [N].
    pub force: DVec3,
    /// Summed normal stiffness of the wall's active contacts K^c, last step [N/m].
    pub contact_stiffness: f64,
    /// Number of the wall's active contacts, last step.
    pub contact_count: u32,
    /// Moment about the pivot of the forces the balls exert on the wall, last step [N·m].
    pub moment: DVec3,
    /// A cylinder's radius changes at this rate [m/s] (positive: it widens), set by its servo each
    /// step; 0 for flat walls and cylinders without a servo.
    pub radial_velocity: f64,
    /// A cylinder's active contacts' forces on it, summed along the outward radius at each
    /// contact point, last step [N]; 0 for flat walls.
    pub radial_force: f64,
    /// The sum of |radial velocity|·Δt since the last neighbour rebuild [m] (bookkeeping).
    pub radial_travel: f64,
    /// Displacement of the pivot since the start of the run [m].
    pub displacement: DVec3,
    /// Angle turned since the last neighbour rebuild, the sum of |ω_w|Δt [rad] (bookkeeping of
    /// the engine: with [`Wall::reach`] it bounds how far a point of the wall has moved).
    pub turned: f64,
    /// Largest distance from the pivot of a point of the wall that a ball may touch before the
    /// next neighbour rebuild, set at each rebuild of a turning wall [m] (bookkeeping).
    pub reach: f64,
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
            rolling_friction: 0.0,
            velocity: DVec3::ZERO,
            angular_velocity: DVec3::ZERO,
            pivot: shape.origin(),
            servo: None,
            body: None,
            force: DVec3::ZERO,
            contact_stiffness: 0.0,
            contact_count: 0,
            moment: DVec3::ZERO,
            radial_velocity: 0.0,
            radial_force: 0.0,
            radial_travel: 0.0,
            displacement: DVec3::ZERO,
            turned: 0.0,
            reach: 0.0,
        }
    }

    /// True when the wall turns (a non-zero angular velocity).
    #[inline]
    pub fn turns(&self) -> bool {
        self.angular_velocity != DVec3::ZERO
    }

    /// Velocity of the wall's point `p` [m/s]: v + ω_w × (p − pivot).
    #[inline]
    pub fn velocity_at(&self, p: DVec3) -> DVec3 {
        if self.turns() {
            self.velocity + self.angular_velocity.cross(p - self.pivot)
        } else {
            self.velocity
        }
    }

    /// A wall with mass: its velocity at t + Δt/2 from the balls' forces at t, `balls` [N] (this
    /// step's [`Wall::force`]; for a body of several walls, the sum over them), gravity `gravity`
    /// [m/s²] and its load, over `dt` [s], and with a spin axis its angular velocity from the
    /// balls' moment about the pivot `moment` [N·m] and its applied moment (step (5) of the
    /// cycle, as for the balls; nothing for a wall without mass).
    pub fn accelerate(&mut self, balls: DVec3, moment: DVec3, dt: f64, gravity: DVec3) {
        if let Some(body) = &self.body {
            self.velocity += body.velocity_change(&self.shape, balls, gravity, dt);
            if body.spin_axis.is_some() {
                self.angular_velocity += body.spin_change(moment, dt);
            }
        }
    }

    /// (1) of the cycle for this wall: the servo's velocity, then the translation by v·Δt and the
    /// turn by ω_w·Δt about the (moved) pivot [s].
    pub fn advance(&mut self, dt: f64) {
        self.advance_turning(dt, &mut None);
    }

    /// [`Wall::advance`] with the turn of the last wall that turned, `last`: (its angle ω_wΔt
    /// [rad], the rotation), reused when this wall turns by the same angle (a mesh's facets), and
    /// replaced by this wall's otherwise.
    pub(crate) fn advance_turning(&mut self, dt: f64, last: &mut Option<(DVec3, DQuat)>) {
        if self.servo.is_none()
            && self.velocity == DVec3::ZERO
            && !self.turns()
            && self.radial_velocity == 0.0
        {
            // At rest (a mesh's thousands of facets, most walls of a box): nothing moves.
            return;
        }
        self.update_velocity(dt);
        let d = self.velocity * dt;
        self.shape.translate(d);
        self.pivot += d;
        self.displacement += d;
        if self.turns() {
            let angle = self.angular_velocity * dt;
            let q = match *last {
                Some((a, q)) if a == angle => q,
                _ => {
                    let q = DQuat::from_scaled_axis(angle);
                    *last = Some((angle, q));
                    q
                }
            };
            self.shape.rotate(q, self.pivot);
            self.turned += angle.length();
        }
        if let WallShape::Cylinder { radius, .. } = &mut self.shape {
            if self.radial_velocity != 0.0 {
                *radius += self.radial_velocity * dt;
                self.radial_travel += self.radial_velocity.abs() * dt;
            }
        }
    }

    /// The velocity of a cylinder's surface at its point `p` from the change of its radius [m/s]
    /// (along the outward radius there); `None` while the radius does not change.
    #[inline]
    pub fn radial_motion_at(&self, p: DVec3) -> Option<DVec3> {
        match self.shape {
            WallShape::Cylinder { .. } if self.radial_velocity != 0.0 => {
                self.shape.outward(p).map(|o| self.radial_velocity * o)
            }
            _ => None,
        }
    }

    /// Compressive force of the balls on the wall along its normal, F^c [N] (positive when pushed);
    /// for a cylinder, along its radius towards the balls' side.
    pub fn normal_force(&self) -> f64 {
        match self.shape {
            WallShape::Cylinder { inside, .. } => {
                if inside {
                    self.radial_force
                } else {
                    -self.radial_force
                }
            }
            _ => -self.force.dot(self.shape.normal()),
        }
    }

    /// Updates the velocity from the servo (if any) using last step's force; physics.md §1.1 step (1).
    /// A cylinder's servo moves its radius, towards the balls while the compressive force is below
    /// the target, which a target stress sets on the current side area 2πR·2L.
    pub fn update_velocity(&mut self, dt: f64) {
        if let (
            Some(servo),
            WallShape::Cylinder {
                radius,
                half_length,
                inside,
                ..
            },
        ) = (self.servo, self.shape)
        {
            let target = match servo.target {
                ServoTarget::Force(f) => f,
                ServoTarget::Stress(s) => s * 4.0 * std::f64::consts::PI * radius * half_length,
            };
            let speed = servo.speed_to(target, self.normal_force(), self.contact_stiffness, dt);
            self.radial_velocity = if inside { -speed } else { speed };
            return;
        }
        if let Some(servo) = self.servo {
            if servo.group.is_some() {
                // A servo of several walls: set over all of them by the step.
                return;
            }
            let (n, f_c) = match servo.direction {
                None => (self.shape.normal(), self.normal_force()),
                Some(d) => (d, -self.force.dot(d)),
            };
            self.velocity = servo.velocity(self.velocity, n, f_c, self.contact_stiffness, dt);
        }
    }
}

/// Sets each wall's [`Wall::reach`] for the coming neighbour list and restarts its
/// [`Wall::turned`]: the largest distance from the pivot of a point the balls may touch (of the
/// rectangle or cylinder; for a plane, the balls' centres plus their radius and `extra` [m], the
/// detection margin and the skin), plus the distance from the pivot to the reference point, whose
/// displacement the rebuild test measures.
pub(crate) fn set_reach(walls: &mut [Wall], balls: &crate::balls::Balls, extra: f64) {
    for w in walls {
        (w.turned, w.radial_travel) = (0.0, 0.0);
        let pivot = w.pivot;
        let far = match w.shape.farthest_from(pivot) {
            Some(far) => far,
            None => balls
                .position
                .iter()
                .zip(&balls.radius)
                .map(|(x, r)| (*x - pivot).length() + r + extra)
                .fold(0.0, f64::max),
        };
        w.reach = far + (w.shape.origin() - pivot).length();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]
        /// A cylinder's nearest point lies on the tube, on the ball's active side, and no point of
        /// the tube (sampled on a grid round it and along it) is nearer.
        #[test]
        fn a_cylinder_s_nearest_point_is_on_the_tube_and_nearest(
            (x, y, z) in (-0.3..0.3f64, -0.3..0.3f64, -0.3..0.3f64),
            inside in any::<bool>(),
        ) {
            let (center, axis) = (DVec3::new(0.01, -0.02, 0.03), DVec3::new(1.0, 2.0, -0.5).normalize());
            let (radius, half_length) = (0.1, 0.15);
            let tube = WallShape::Cylinder { center, axis, radius, half_length, inside };
            let p = DVec3::new(x, y, z);
            let r = p - center;
            let d = (r - r.dot(axis) * axis).length();
            let signed = if inside { radius - d } else { d - radius };
            match tube.closest_point(p) {
                None => prop_assert!(signed <= 0.0, "{}", signed),
                Some((cp, h)) => {
                    prop_assert!(h > 0.0 && (h - signed).abs() < 1e-15, "{} {}", h, signed);
                    let q = cp - center;
                    let radial = (q - q.dot(axis) * axis).length();
                    prop_assert!((radial - radius).abs() < 1e-12);
                    prop_assert!(q.dot(axis).abs() <= half_length + 1e-12);
                    let (u, v) = {
                        let u = axis.any_orthonormal_vector();
                        (u, axis.cross(u))
                    };
                    let best = (cp - p).length();
                    for i in 0..48 {
                        let a = std::f64::consts::TAU * i as f64 / 48.0;
                        for j in 0..=20 {
                            let t = -half_length + 2.0 * half_length * j as f64 / 20.0;
                            let s = center + t * axis + radius * (a.cos() * u + a.sin() * v);
                            prop_assert!((s - p).length() >= best - 1e-12);
                        }
                    }
                }
            }
        }

        /// A disc's nearest point lies on the disc, in its plane and within its radius, the
        /// signed distance is the height above the plane, and no point of the disc (sampled on
        /// a polar grid) is nearer.
        #[test]
        fn a_disk_s_nearest_point_is_on_the_disk_and_nearest(
            (x, y, z) in (-0.3..0.3f64, -0.3..0.3f64, -0.3..0.3f64),
        ) {
            let (center, normal) = (DVec3::new(0.01, -0.02, 0.03), DVec3::new(1.0, 2.0, -0.5).normalize());
            let radius = 0.1;
            let disk = WallShape::Disk { center, normal, radius };
            let p = DVec3::new(x, y, z);
            let height = (p - center).dot(normal);
            match disk.closest_point(p) {
                None => prop_assert!(height <= 0.0, "{}", height),
                Some((cp, h)) => {
                    prop_assert!(h > 0.0 && h == height, "{} {}", h, height);
                    let q = cp - center;
                    prop_assert!(q.dot(normal).abs() < 1e-15);
                    prop_assert!(q.length() <= radius * (1.0 + 1e-12));
                    let u = normal.any_orthonormal_vector();
                    let v = normal.cross(u);
                    let best = (cp - p).length();
                    for i in 0..48 {
                        let a = std::f64::consts::TAU * i as f64 / 48.0;
                        for j in 0..=20 {
                            let s = center + radius * j as f64 / 20.0 * (a.cos() * u + a.sin() * v);
                            prop_assert!((s - p).length() >= best - 1e-12);
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn a_disk_s_area_and_farthest_point() {
        let disk = WallShape::Disk {
            center: DVec3::ZERO,
            normal: DVec3::Z,
            radius: 2.0,
        };
        assert_eq!(disk.area(), Some(4.0 * std::f64::consts::PI));
        // From (1, 0, 3): the rim's far side (−2, 0, 0), √(3² + 3²) away.
        let far = disk.farthest_from(DVec3::new(1.0, 0.0, 3.0)).unwrap();
        assert!((far - 18f64.sqrt()).abs() < 1e-15, "{far}");
        assert!(disk.is_flat() && disk.corners().is_none());
    }
}
