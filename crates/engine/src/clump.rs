//! Clumps: rigid bodies made of balls (PFC's clumps, EDEM's and LIGGGHTS's multi-sphere
//! particles; physics.md §1.5).
//!
//! A clump's members are ordinary balls: they touch other balls and walls, carry bonds to balls
//! of other clumps, and appear in every output. They make no contacts among themselves and are
//! not moved by the law of motion of free balls ([`crate::balls::CLUMP_MEMBER`]). After the
//! contact laws, each clump sums its members' forces and moments, applies gravity, applied
//! forces and local damping to the sums, and moves as one rigid body: the centre of mass by the
//! central-difference scheme, the rotation by its angular momentum L (Δt-leapfrog, L exact under
//! a zero moment), ω = R I⁻¹ Rᵀ L taken at the half step's orientation. The members are then put
//! back on the body: x_i = x_c + R b_i, v_i = V + ω × r_i, ω_i = ω.
//!
//! Mass properties are the members' sums: M = Σm_i, x_c = Σm_i x_i / M and
//! I = Σ[I_i 1 + m_i(|r_i|² 1 − r_i r_iᵀ)], as PFC5 computes them from pebbles; the volume that
//! overlapping members share counts once for each.

use crate::balls::{Balls, CLUMP_MEMBER, FIX_ROTATION, FIX_TRANSLATION};
use crate::law::damping::local_damping;
use crate::motion::MotionReport;
use glam::{DMat3, DQuat, DVec3};
use serde::{Deserialize, Serialize};

/// One rigid clump of balls.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Clump {
    /// User identifier (PFC `cl_id`); unique among the clumps.
    pub id: u64,
    /// Indices of the member balls, ascending.
    pub members: Vec<u32>,
    /// Each member's centre in the body frame, relative to the centre of mass, b_i [m].
    pub offsets: Vec<DVec3>,
    /// Mass M = Σm_i (the members' gravitational masses) [kg].
    pub mass: f64,
    /// Inertial mass Σ of the members' inertial masses [kg].
    pub inertial_mass: f64,
    /// Inertia tensor about the centre of mass in the body frame, I [kg·m²] (the members'
    /// inertial masses and moments).
    pub inertia: DMat3,
    /// Its inverse I⁻¹ [1/(kg·m²)].
    pub inverse_inertia: DMat3,
    /// Centre of mass x_c [m], at the step's time t.
    pub position: DVec3,
    /// Orientation q: the rotation from the body frame to the world frame, at t.
    pub orientation: DQuat,
    /// Velocity of the centre of mass V [m/s], at t − Δt/2.
    pub velocity: DVec3,
    /// Angular velocity ω [rad/s], world frame, at t − Δt/2.
    pub angular_velocity: DVec3,
    /// Angular momentum L about the centre of mass [kg·m²/s], world frame, at t − Δt/2.
    pub angular_momentum: DVec3,
    /// Fixity flags ([`FIX_TRANSLATION`], [`FIX_ROTATION`]): fixed components keep their velocity.
    pub fixity: u8,
    /// Summed contact force on the members, F [N], of the last step.
    pub force: DVec3,
    /// Summed contact moment about the centre of mass, M [N·m], of the last step.
    pub moment: DVec3,
}

/// A clump to make with [`crate::Simulation::with_clumps`]: its id, its members' indices, and
/// optionally its motion and fixity.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ClumpSpec {
    /// User identifier.
    pub id: u64,
    /// Indices of the member balls.
    pub members: Vec<usize>,
    /// Velocity of the centre of mass V [m/s]; `None`: the members' momentum over M.
    pub velocity: Option<DVec3>,
    /// Angular velocity ω [rad/s], world frame; `None`: from the members' angular momentum.
    pub angular_velocity: Option<DVec3>,
    /// Fixity flags ([`FIX_TRANSLATION`], [`FIX_ROTATION`]).
    pub fixity: u8,
}

impl ClumpSpec {
    /// A free clump `id` of the balls `members`, moving as they do.
    pub fn new(id: u64, members: Vec<usize>) -> Self {
        Self {
            id,
            members,
            ..Self::default()
        }
    }
}

/// Marks a ball in no clump in [`clump_of`].
pub const NO_CLUMP: u32 = u32::MAX;

impl Clump {
    /// A clump of the balls `members` (indices, any order, at least one) as they are now: its
    /// mass properties from theirs, its velocity and angular momentum those of the members
    /// (their momentum and angular momentum are kept: a perfectly inelastic joining), the body
    /// frame the world frame. The members are not changed: see [`Clump::place_members`]. Gives
    /// the reason when the members are not a valid set (empty, repeated, out of range).
    pub fn from_balls(id: u64, members: &[usize], balls: &Balls) -> Result<Self, String> {
        let mut m: Vec<u32> = Vec::with_capacity(members.len());
        for &i in members {
            if i >= balls.len() {
                return Err(format!("ball index {i} (the model has {})", balls.len()));
            }
            m.push(i as u32);
        }
        m.sort_unstable();
        if m.is_empty() {
            return Err("no members (a clump needs at least one ball)".into());
        }
        if let Some(w) = m.windows(2).find(|w| w[0] == w[1]) {
            return Err(format!("ball id {} listed twice", balls.id[w[0] as usize]));
        }
        let mass: f64 = m.iter().map(|&i| balls.mass[i as usize]).sum();
        let mut moment = DVec3::ZERO;
        for &i in &m {
            moment += balls.mass[i as usize] * balls.position[i as usize];
        }
        let position = moment / mass;
        let offsets: Vec<DVec3> = m
            .iter()
            .map(|&i| balls.position[i as usize] - position)
            .collect();
        let mut c = Self {
            id,
            members: m,
            offsets,
            mass,
            inertial_mass: 0.0,
            inertia: DMat3::ZERO,
            inverse_inertia: DMat3::ZERO,
            position,
            orientation: DQuat::IDENTITY,
            velocity: DVec3::ZERO,
            angular_velocity: DVec3::ZERO,
            angular_momentum: DVec3::ZERO,
            fixity: 0,
            force: DVec3::ZERO,
            moment: DVec3::ZERO,
        };
        c.update_inertia(balls);
        // The members' momentum and angular momentum about the centre of mass.
        let (mut p, mut l) = (DVec3::ZERO, DVec3::ZERO);
        for (&i, b) in c.members.iter().zip(&c.offsets) {
            let i = i as usize;
            p += balls.inertial_mass[i] * balls.velocity[i];
            l += balls.inertial_mass[i] * b.cross(balls.velocity[i])
                + balls.inertial_inertia[i] * balls.angular_velocity[i];
        }
        c.velocity = p / c.inertial_mass;
        c.angular_momentum = l;
        c.angular_velocity = c.world_inverse(c.orientation) * c.angular_momentum;
        Ok(c)
    }

    /// Computes the inertial mass and the body-frame inertia tensor again from the members'
    /// inertial masses and moments (after density scaling changed them).
    pub fn update_inertia(&mut self, balls: &Balls) {
        let (mut mi, mut t) = (0.0, DMat3::ZERO);
        for (&i, b) in self.members.iter().zip(&self.offsets) {
            let i = i as usize;
            let (m, ii) = (balls.inertial_mass[i], balls.inertial_inertia[i]);
            mi += m;
            t +=
                DMat3::from_diagonal(DVec3::splat(ii + m * b.length_squared())) - outer(*b, *b) * m;
        }
        self.inertial_mass = mi;
        self.inertia = t;
        self.inverse_inertia = t.inverse();
    }

    /// The inertia tensor in the world frame at orientation `q`, R I Rᵀ [kg·m²].
    pub fn world_inertia(&self, q: DQuat) -> DMat3 {
        let r = DMat3::from_quat(q);
        r * self.inertia * r.transpose()
    }

    /// The inverse inertia tensor in the world frame at orientation `q` [1/(kg·m²)].
    fn world_inverse(&self, q: DQuat) -> DMat3 {
        let r = DMat3::from_quat(q);
        r * self.inverse_inertia * r.transpose()
    }

    /// Sets the clump's velocity `v` [m/s] and angular velocity `w` [rad/s] (world frame) and
    /// its members' (see [`Clump::place_members`]).
    pub fn set_motion(&mut self, v: DVec3, w: DVec3, balls: &mut Balls) {
        self.velocity = v;
        self.angular_velocity = w;
        self.angular_momentum = self.world_inertia(self.orientation) * w;
        self.place_members(balls, self.orientation);
    }

    /// Puts the members on the body: x_i = x_c + R b_i at the clump's orientation, and
    /// v_i = V + ω × R_mid b_i, ω_i = ω with `mid` the orientation halfway through the last step
    /// (the velocities' time).
    pub fn place_members(&self, balls: &mut Balls, mid: DQuat) {
        let (r, rm) = (DMat3::from_quat(self.orientation), DMat3::from_quat(mid));
        for (&i, b) in self.members.iter().zip(&self.offsets) {
            let i = i as usize;
            (
                balls.position[i],
                balls.velocity[i],
                balls.angular_velocity[i],
            ) = self.member_state(&r, &rm, *b);
        }
    }

    /// The position, velocity and angular velocity of the member at body offset `b`, with the
    /// rotation matrices `r` of the clump's orientation and `rm` of the half step's.
    #[inline(always)]
    fn member_state(&self, r: &DMat3, rm: &DMat3, b: DVec3) -> (DVec3, DVec3, DVec3) {
        let w = self.angular_velocity;
        (self.position + *r * b, self.velocity + w.cross(*rm * b), w)
    }

    /// Kinetic energy ½MV² + ½ω·Iω with the current velocities [J].
    pub fn kinetic_energy(&self) -> f64 {
        let w = self.angular_velocity;
        0.5 * self.inertial_mass * self.velocity.length_squared()
            + 0.5 * w.dot(self.world_inertia(self.orientation) * w)
    }
}

/// The clump of each of `n` balls (its index in `clumps`), or [`NO_CLUMP`].
pub fn clump_of(clumps: &[Clump], n: usize) -> Vec<u32> {
    let mut of = vec![NO_CLUMP; n];
    for (k, c) in clumps.iter().enumerate() {
        for &i in &c.members {
            of[i as usize] = k as u32;
        }
    }
    of
}

/// What the clumps' law of motion reads.
pub struct ClumpStep {
    /// Timestep Δt [s].
    pub dt: f64,
    /// Gravity g [m/s²].
    pub gravity: DVec3,
    /// Local damping α [-].
    pub alpha: f64,
    /// Whether to report the energy terms.
    pub energy: bool,
}

/// Steps (4) and (5) for every clump: sums its members' contact forces and moments (already
/// complete in `balls`), adds gravity and the members' applied forces, applies local damping,
/// moves it one step and puts its members on it. `reference` holds the positions at the last
/// rebuild, for the report's largest displacement. The clumps are taken in chunks of
/// [`CLUMP_CHUNK`], shared out among the members of `team` when there is one; each chunk's
/// report is summed in clump order and the chunks' in chunk order, so that the results are the
/// same for any number of threads.
pub fn move_clumps(
    clumps: &mut [Clump],
    balls: &mut Balls,
    p: &ClumpStep,
    reference: &[DVec3],
    team: Option<&crate::team::Team>,
) -> MotionReport {
    let n = clumps.len();
    let chunks = n.div_ceil(CLUMP_CHUNK);
    let inp = Inputs {
        force: &balls.force,
        moment: &balls.moment,
        applied: &balls.applied_force,
        reference,
    };
    let nb = balls.len();
    assert!(inp.force.len() == nb && inp.moment.len() == nb && inp.applied.len() == nb);
    assert!(reference.len() == nb && balls.position.len() == nb);
    assert!(balls.velocity.len() == nb && balls.angular_velocity.len() == nb);
    let out = Outputs {
        position: balls.position.as_mut_ptr(),
        velocity: balls.velocity.as_mut_ptr(),
        angular_velocity: balls.angular_velocity.as_mut_ptr(),
        len: nb,
    };
    let cl = ClumpsPtr(clumps.as_mut_ptr());
    let run = |k: usize| {
        let mut rep = MotionReport::default();
        let mut dmax2: f64 = 0.0;
        for j in k * CLUMP_CHUNK..((k + 1) * CLUMP_CHUNK).min(n) {
            // SAFETY: each chunk, so each clump, is taken by one member only (`Team::map`), and
            // the clumps' members are disjoint sets of balls (`check_clumps`).
            let c = unsafe { cl.get(j) };
            move_one(c, &inp, &out, p, &mut rep, &mut dmax2);
        }
        rep.max_displacement = dmax2.sqrt();
        rep
    };
    let reports = match team {
        Some(t) if t.threads() > 1 && chunks > 1 => t.map(chunks, run),
        _ => (0..chunks).map(run).collect(),
    };
    reports
        .into_iter()
        .fold(MotionReport::default(), MotionReport::combine)
}

/// Clumps per chunk of [`move_clumps`].
pub const CLUMP_CHUNK: usize = 64;

/// What [`move_one`] reads of the balls.
struct Inputs<'a> {
    force: &'a [DVec3],
    moment: &'a [DVec3],
    applied: &'a [DVec3],
    reference: &'a [DVec3],
}

/// Where [`move_one`] writes the members' states: the balls' arrays, of length `len`.
struct Outputs {
    position: *mut DVec3,
    velocity: *mut DVec3,
    angular_velocity: *mut DVec3,
    len: usize,
}

// SAFETY: the members of different clumps are different balls, so threads moving different
// clumps write different elements ([`move_clumps`]).
unsafe impl Sync for Outputs {}

impl Outputs {
    /// Writes ball `i`'s position, velocity and angular velocity.
    ///
    /// # Safety
    /// No other thread may write or read ball `i` meanwhile.
    unsafe fn put(&self, i: usize, (x, v, w): (DVec3, DVec3, DVec3)) {
        assert!(i < self.len);
        // SAFETY: in range (above); exclusive (the caller's contract).
        unsafe {
            *self.position.add(i) = x;
            *self.velocity.add(i) = v;
            *self.angular_velocity.add(i) = w;
        }
    }
}

struct ClumpsPtr(*mut Clump);
// SAFETY: each clump is reached by one thread only ([`move_clumps`]).
unsafe impl Sync for ClumpsPtr {}

impl ClumpsPtr {
    /// Clump `j`.
    ///
    /// # Safety
    /// `j` in range, and no other reference to clump `j` meanwhile.
    #[allow(clippy::mut_from_ref)]
    unsafe fn get(&self, j: usize) -> &mut Clump {
        // SAFETY: the caller's contract.
        unsafe { &mut *self.0.add(j) }
    }
}

/// [`move_clumps`] for one clump `c`, reporting into `rep` and the squared displacement into
/// `dmax2`.
fn move_one(
    c: &mut Clump,
    inp: &Inputs,
    out: &Outputs,
    p: &ClumpStep,
    rep: &mut MotionReport,
    dmax2: &mut f64,
) {
    let dt = p.dt;
    let r0 = DMat3::from_quat(c.orientation);
    // (4) The sums about the centre of mass at t.
    let (mut f, mut m, mut applied, mut applied_m) =
        (DVec3::ZERO, DVec3::ZERO, DVec3::ZERO, DVec3::ZERO);
    for (&i, b) in c.members.iter().zip(&c.offsets) {
        let i = i as usize;
        let arm = r0 * *b;
        f += inp.force[i];
        m += inp.moment[i] + arm.cross(inp.force[i]);
        applied += inp.applied[i];
        applied_m += arm.cross(inp.applied[i]);
    }
    (c.force, c.moment) = (f, m);
    let body = c.mass * p.gravity + applied;
    let ftot = f + body;
    let mtot = m + applied_m;
    let (v0, w0) = (c.velocity, c.angular_velocity);
    // (5) Translation.
    let (v1, fw) = if c.fixity & FIX_TRANSLATION != 0 {
        if p.energy {
            rep.boundary_work -= ftot.dot(v0) * dt;
        }
        (v0, DVec3::ZERO)
    } else {
        let fd = local_damping(ftot, v0, p.alpha);
        (v0 + fd * (dt / c.inertial_mass), fd - ftot)
    };
    // Rotation: L from the damped moment, ω at the half step's orientation
    // (R I⁻¹ Rᵀ L as three products with vectors).
    let (w1, mw, rm) = if c.fixity & FIX_ROTATION != 0 {
        if p.energy {
            rep.boundary_work -= mtot.dot(w0) * dt;
        }
        let rm = DMat3::from_quat(turn(c.orientation, w0, 0.5 * dt));
        c.angular_momentum = rm * (c.inertia * (rm.transpose() * w0));
        (w0, DVec3::ZERO, rm)
    } else {
        let md = local_damping(mtot, w0, p.alpha);
        let l1 = c.angular_momentum + md * dt;
        let guess = r0 * (c.inverse_inertia * (r0.transpose() * l1));
        let rm = DMat3::from_quat(turn(c.orientation, guess, 0.5 * dt));
        c.angular_momentum = l1;
        (
            rm * (c.inverse_inertia * (rm.transpose() * l1)),
            md - mtot,
            rm,
        )
    };
    if p.energy {
        let (vm, wm) = (0.5 * (v0 + v1), 0.5 * (w0 + w1));
        let wb = r0.transpose() * wm;
        rep.kinetic += 0.5 * c.inertial_mass * vm.length_squared() + 0.5 * wb.dot(c.inertia * wb);
        rep.damping -= (fw.dot(vm) + mw.dot(wm)) * dt;
        rep.body_work += (body.dot(vm) + applied_m.dot(wm)) * dt;
    }
    c.velocity = v1;
    c.angular_velocity = w1;
    c.position += v1 * dt;
    c.orientation = turn(c.orientation, w1, dt);
    let r1 = DMat3::from_quat(c.orientation);
    for (&i, b) in c.members.iter().zip(&c.offsets) {
        let i = i as usize;
        let (x, v, w) = c.member_state(&r1, &rm, *b);
        // SAFETY: `i` is a ball of this clump's and of no other (the caller's contract), in range.
        unsafe { out.put(i, (x, v, w)) };
        if !(x.is_finite() && v.is_finite() && w.is_finite()) && rep.bad_ball.is_none() {
            rep.bad_ball = Some(i);
        }
        *dmax2 = dmax2.max(x.distance_squared(inp.reference[i]));
    }
}

/// The orientation `q` turned by the angular velocity `w` [rad/s] for `dt` [s]: the exact
/// rotation by the angle θ = |w|dt about w, normalised. Below θ/2 = 10⁻² the half angle's sine
/// and cosine come from their series to the x⁸ and x⁹ terms (relative error below 10⁻²⁰,
/// beneath the rounding of the product), which spares the two library calls.
fn turn(q: DQuat, w: DVec3, dt: f64) -> DQuat {
    let v = w * dt;
    let x2 = 0.25 * v.length_squared();
    let dq = if x2 < 1e-4 {
        // sin(x)/x and cos(x) for x = θ/2.
        let k = |n: f64| x2 * (1.0 / n);
        let s = 1.0 - k(6.0) * (1.0 - k(20.0) * (1.0 - k(42.0) * (1.0 - k(72.0))));
        let c = 1.0 - k(2.0) * (1.0 - k(12.0) * (1.0 - k(30.0) * (1.0 - k(56.0))));
        let h = 0.5 * s;
        DQuat::from_xyzw(v.x * h, v.y * h, v.z * h, c)
    } else {
        DQuat::from_scaled_axis(v)
    };
    (dq * q).normalize()
}

/// Critical timestep of the clumps [s] (physics.md §1.5), and the index of the limiting clump's
/// first member; infinite without clumps. A clump is judged as a body: √(M/K_t) with K_t the
/// members' summed K_tran (`kt` [N/m]), and 1/√λ_max(I⁻¹K_r) with K_r the rotational stiffness
/// tensor about the centre of mass: Σ_i [K_rot,i 1 + Σ_c t(|p|² 1 − p pᵀ)] over each member's
/// contacts at p = b_i + R_i n (from `dirs`; a member without contacts takes the bound
/// 2K_tran,i(|b_i|² 1 − b_i b_iᵀ + R_i² 1)). A fixed clump counts only in its free parts.
pub fn critical(
    clumps: &[Clump],
    balls: &Balls,
    (kt, kr): (&[f64], &[f64]),
    dirs: &crate::timestep::Directions,
) -> (f64, Option<usize>) {
    let mut best = (f64::INFINITY, None);
    for c in clumps {
        let (kt_sum, w2) = frequencies(c, balls, (kt, kr), dirs);
        let mut t = f64::INFINITY;
        if c.fixity & FIX_TRANSLATION == 0 && kt_sum > 0.0 {
            t = t.min((c.inertial_mass / kt_sum).sqrt());
        }
        if c.fixity & FIX_ROTATION == 0 && w2 > 0.0 {
            t = t.min(1.0 / w2.sqrt());
        }
        if t < best.0 {
            best = (t, Some(c.members[0] as usize));
        }
    }
    best
}

/// A clump's K_t [N/m] and the largest ω² [1/s²] of its rotation, λ_max(I⁻¹K_r) (see
/// [`critical`]), at its present orientation.
fn frequencies(
    c: &Clump,
    balls: &Balls,
    (kt, kr): (&[f64], &[f64]),
    dirs: &crate::timestep::Directions,
) -> (f64, f64) {
    let rot = DMat3::from_quat(c.orientation);
    let (mut kt_sum, mut k) = (0.0, DMat3::ZERO);
    let diag = |v: f64| DMat3::from_diagonal(DVec3::splat(v));
    let arm = |b: DVec3| diag(b.length_squared()) - outer(b, b);
    for (&i, b) in c.members.iter().zip(&c.offsets) {
        let i = i as usize;
        let (b, r, t) = (rot * *b, balls.radius[i], kt[i]);
        kt_sum += t;
        k += diag(kr[i]);
        if dirs.undirected.get(i).copied().unwrap_or(true) {
            k += (arm(b) + diag(r * r)) * (2.0 * t);
        } else {
            let (m1, m2) = (dirs.first[i], dirs.second[i]);
            k += arm(b) * t
                + (diag(t) - m2) * (r * r)
                + (diag(2.0 * b.dot(m1)) - outer(b, m1) - outer(m1, b)) * r;
        }
    }
    (kt_sum, largest_ratio(c.world_inertia(c.orientation), k))
}

/// The outer product a bᵀ.
pub(crate) fn outer(a: DVec3, b: DVec3) -> DMat3 {
    DMat3::from_cols(a * b.x, a * b.y, a * b.z)
}

/// The largest eigenvalue of I⁻¹K for a symmetric positive definite I and a symmetric K: that
/// of L⁻¹KL⁻ᵀ, I = LLᵀ (Cholesky), by the closed form for symmetric 3 × 3 matrices. 0 when K
/// vanishes; infinite when I is not positive definite.
pub fn largest_ratio(i: DMat3, k: DMat3) -> f64 {
    let e = |m: DMat3, r: usize, c: usize| m.col(c)[r];
    // Cholesky, lower triangular.
    let l00 = e(i, 0, 0).sqrt();
    let l10 = e(i, 1, 0) / l00;
    let l20 = e(i, 2, 0) / l00;
    let l11 = (e(i, 1, 1) - l10 * l10).sqrt();
    let l21 = (e(i, 2, 1) - l20 * l10) / l11;
    let l22 = (e(i, 2, 2) - l20 * l20 - l21 * l21).sqrt();
    if !(l00 > 0.0 && l11 > 0.0 && l22 > 0.0) {
        return f64::INFINITY;
    }
    let l = DMat3::from_cols(
        DVec3::new(l00, l10, l20),
        DVec3::new(0.0, l11, l21),
        DVec3::new(0.0, 0.0, l22),
    );
    let li = l.inverse();
    let a = li * k * li.transpose();
    let (a00, a11, a22) = (e(a, 0, 0), e(a, 1, 1), e(a, 2, 2));
    let (a01, a02, a12) = (
        0.5 * (e(a, 0, 1) + e(a, 1, 0)),
        0.5 * (e(a, 0, 2) + e(a, 2, 0)),
        0.5 * (e(a, 1, 2) + e(a, 2, 1)),
    );
    let p1 = a01 * a01 + a02 * a02 + a12 * a12;
    if p1 == 0.0 {
        return a00.max(a11).max(a22).max(0.0);
    }
    let q = (a00 + a11 + a22) / 3.0;
    let p2 = (a00 - q).powi(2) + (a11 - q).powi(2) + (a22 - q).powi(2) + 2.0 * p1;
    let p = (p2 / 6.0).sqrt();
    let (b00, b11, b22) = ((a00 - q) / p, (a11 - q) / p, (a22 - q) / p);
    let (b01, b02, b12) = (a01 / p, a02 / p, a12 / p);
    let det = b00 * (b11 * b22 - b12 * b12) - b01 * (b01 * b22 - b12 * b02)
        + b02 * (b01 * b12 - b11 * b02);
    let phi = (0.5 * det).clamp(-1.0, 1.0).acos() / 3.0;
    (q + 2.0 * p * phi.cos()).max(0.0)
}

/// Density scaling of one clump (see [`crate::timestep::scale_density`]): its inertial mass and
/// inertia from its members' (already scaled), raised so that both limits of [`critical`] are at
/// least `dt_target` [s] on the members' stiffnesses `kt`, `kr` and directions `dirs`.
pub fn scale_clump(
    c: &mut Clump,
    balls: &Balls,
    (kt, kr): (&[f64], &[f64]),
    dirs: &crate::timestep::Directions,
    dt_target: f64,
) {
    c.update_inertia(balls);
    let (k_t, w2) = frequencies(c, balls, (kt, kr), dirs);
    let d2 = dt_target * dt_target;
    c.inertial_mass = c.inertial_mass.max(k_t * d2);
    let f = w2 * d2;
    if f > 1.0 && f.is_finite() {
        c.inertia *= f;
        c.inverse_inertia *= 1.0 / f;
    }
}

/// Checks that every clump's members are in range, in no other clump, marked
/// [`CLUMP_MEMBER`], and that no other ball is; gives the reason otherwise.
pub fn check_clumps(clumps: &[Clump], balls: &Balls) -> Result<(), String> {
    let n = balls.len();
    let mut of = vec![false; n];
    let mut ids = std::collections::BTreeSet::new();
    for c in clumps {
        if !ids.insert(c.id) {
            return Err(format!("clump id {} used twice", c.id));
        }
        if c.members.is_empty() || c.members.len() != c.offsets.len() {
            return Err(format!("clump {}: members and offsets differ", c.id));
        }
        for &i in &c.members {
            let i = i as usize;
            if i >= n {
                return Err(format!("clump {}: ball index {i} out of range", c.id));
            }
            if std::mem::replace(&mut of[i], true) {
                return Err(format!("ball {} in two clumps", balls.id[i]));
            }
        }
    }
    for (i, &m) in of.iter().enumerate() {
        if m != (balls.fixity[i] & CLUMP_MEMBER != 0) {
            return Err(format!(
                "ball {}: its clump-member flag does not match the clumps",
                balls.id[i]
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn largest_ratio_is_the_largest_generalised_eigenvalue() {
        // Commuting: I = R diag(1, 2, 4) Rᵀ, K = R diag(3, 1, 2) Rᵀ: ratios 3, 1/2, 1/2.
        let r = DMat3::from_quat(DQuat::from_scaled_axis(DVec3::new(0.3, -0.7, 0.5)));
        let i = r * DMat3::from_diagonal(DVec3::new(1.0, 2.0, 4.0)) * r.transpose();
        let k = r * DMat3::from_diagonal(DVec3::new(3.0, 1.0, 2.0)) * r.transpose();
        assert!((largest_ratio(i, k) - 3.0).abs() < 1e-12);
        // Not commuting: I⁻¹K has the block [[1, 1/2], [1, 2]], λ = (3 + √3)/2.
        let i = DMat3::from_diagonal(DVec3::new(2.0, 1.0, 1.0));
        let k = DMat3::from_cols(
            DVec3::new(2.0, 1.0, 0.0),
            DVec3::new(1.0, 2.0, 0.0),
            DVec3::new(0.0, 0.0, 1.0),
        );
        assert!((largest_ratio(i, k) - (3.0 + 3f64.sqrt()) / 2.0).abs() < 1e-12);
        assert_eq!(largest_ratio(i, DMat3::ZERO), 0.0);
        assert_eq!(largest_ratio(DMat3::ZERO, k), f64::INFINITY);
    }
}
