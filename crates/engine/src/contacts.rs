//! Contacts in flat arenas and the force–displacement step (physics.md §1.1 step 3, §2, §3).
//!
//! Ball–ball contacts live in one `Vec`, sorted by (end1, end2) ball index; each has a parallel bond
//! slot in a second `Vec` of the same length. Ball–wall contacts live in a third `Vec`, sorted by
//! (ball, wall). A contact exists from the moment its gap is within the detection margin (plus the
//! neighbour skin); its linear part is active only while the balls overlap, its bond while intact.

use crate::law::bond::{Bond, BondModel};
use crate::law::damping::Dashpot;
use crate::law::linear::linear_update;
use crate::law::rotate_into_plane;
use crate::walls::Wall;
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// Flag: the linear part was active (overlapping) on the last step.
pub const ACTIVE: u8 = 1;
/// Flag: the contact slid (Coulomb limit reached) on the last step.
pub const SLIP: u8 = 2;
/// Flag: the contact carries a bond slot in use (intact or broken).
pub const HAS_BOND: u8 = 4;

/// A ball–ball contact: end1 = ball `a`, end2 = ball `b` (indices, a < b).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct BallContact {
    /// Index of ball A (end1).
    pub a: u32,
    /// Index of ball B (end2).
    pub b: u32,
    /// Flags ([`ACTIVE`], [`SLIP`], [`HAS_BOND`]).
    pub flags: u8,
    /// Unit normal n from A to B, last step [-].
    pub normal: DVec3,
    /// Gap g = d − (R_A + R_B), last step [m]; +∞ for an unbonded pair found apart (its exact gap is
    /// not computed).
    pub gap: f64,
    /// Normal stiffness k_n [N/m].
    pub kn: f64,
    /// Shear stiffness k_s [N/m].
    pub ks: f64,
    /// Friction coefficient μ [-].
    pub mu: f64,
    /// Linear normal force F_n (compression +) [N].
    pub fn_: f64,
    /// Linear shear force on B, F_s [N].
    pub fs: DVec3,
    /// Normal dashpot coefficient c_n = 2β_n√(m_c k_n) [N·s/m] (0 without dashpots).
    pub cn: f64,
    /// Shear dashpot coefficient c_s = 2β_s√(m_c k_s) [N·s/m].
    pub cs: f64,
    /// Energy dissipated by friction slip at this contact so far [J].
    pub slip_energy: f64,
    /// Energy dissipated by the dashpot at this contact so far [J].
    pub dashpot_energy: f64,
}

impl BallContact {
    /// A fresh contact without history.
    pub fn new(a: u32, b: u32, kn: f64, ks: f64, mu: f64) -> Self {
        Self {
            a,
            b,
            flags: 0,
            normal: DVec3::X,
            gap: f64::INFINITY,
            kn,
            ks,
            mu,
            fn_: 0.0,
            fs: DVec3::ZERO,
            cn: 0.0,
            cs: 0.0,
            slip_energy: 0.0,
            dashpot_energy: 0.0,
        }
    }

    /// True when the linear part overlaps (U > 0).
    pub fn is_active(&self) -> bool {
        self.flags & ACTIVE != 0
    }

    /// True when the linear part slid on the last step.
    pub fn is_sliding(&self) -> bool {
        self.flags & SLIP != 0
    }

    /// Linear strain energy F_n²/(2k_n) + |F_s|²/(2k_s) [J].
    pub fn strain_energy(&self) -> f64 {
        spring_energy(self.fn_, self.kn) + spring_energy(self.fs.length_squared().sqrt(), self.ks)
    }
}

/// A ball–wall contact: end1 = ball, end2 = wall.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct WallContact {
    /// Ball index.
    pub ball: u32,
    /// Wall index.
    pub wall: u32,
    /// Flags ([`ACTIVE`], [`SLIP`]).
    pub flags: u8,
    /// Unit normal from the ball to the wall [-].
    pub normal: DVec3,
    /// Gap g = distance to the wall − R [m].
    pub gap: f64,
    /// Normal stiffness k_n [N/m].
    pub kn: f64,
    /// Shear stiffness k_s [N/m].
    pub ks: f64,
    /// Friction coefficient μ [-].
    pub mu: f64,
    /// Normal force F_n (compression +) [N].
    pub fn_: f64,
    /// Shear force on the wall, F_s [N].
    pub fs: DVec3,
    /// Total force on the wall this step [N].
    pub force: DVec3,
    /// Moment on the ball about its centre [N·m].
    pub torque_a: DVec3,
    /// Contact point x_C [m].
    pub point: DVec3,
    /// Energy dissipated by friction slip so far [J].
    pub slip_energy: f64,
    /// Energy dissipated by the dashpot so far [J].
    pub dashpot_energy: f64,
}

impl WallContact {
    /// A fresh contact without history.
    pub fn new(ball: u32, wall: u32, kn: f64, ks: f64, mu: f64) -> Self {
        Self {
            ball,
            wall,
            flags: 0,
            normal: DVec3::X,
            gap: f64::INFINITY,
            kn,
            ks,
            mu,
            fn_: 0.0,
            fs: DVec3::ZERO,
            force: DVec3::ZERO,
            torque_a: DVec3::ZERO,
            point: DVec3::ZERO,
            slip_energy: 0.0,
            dashpot_energy: 0.0,
        }
    }

    /// True when the ball overlaps the wall.
    pub fn is_active(&self) -> bool {
        self.flags & ACTIVE != 0
    }

    /// Linear strain energy [J].
    pub fn strain_energy(&self) -> f64 {
        spring_energy(self.fn_, self.kn) + spring_energy(self.fs.length(), self.ks)
    }
}

#[inline]
fn spring_energy(f: f64, k: f64) -> f64 {
    if k > 0.0 {
        f * f / (2.0 * k)
    } else {
        0.0
    }
}

/// Read-only ball data the force step needs.
pub struct BallView<'a> {
    /// Positions at t [m].
    pub x: &'a [DVec3],
    /// Velocities at t − Δt/2 [m/s].
    pub v: &'a [DVec3],
    /// Angular velocities at t − Δt/2 [rad/s].
    pub w: &'a [DVec3],
    /// Radii [m].
    pub r: &'a [f64],
    /// Inertial masses [kg] (for the dashpot contact mass).
    pub m: &'a [f64],
    /// Ball identifiers (for crack records).
    pub id: &'a [u64],
}

/// Everything else the ball–ball force step needs.
pub struct StepParams<'a> {
    /// Timestep Δt [s].
    pub dt: f64,
    /// Current step number (for crack records).
    pub step: u64,
    /// Current time [s].
    pub time: f64,
    /// Bond model, if bonds exist.
    pub bond: Option<&'a BondModel>,
    /// Dashpot, if any.
    pub dashpot: Option<&'a Dashpot>,
    /// Book the dissipated energies.
    pub track_energy: bool,
}

/// Where an engaged pair stands this step: unit normal n from A to B and gap g = d − (R_A + R_B).
#[derive(Debug, Clone, Copy, Default)]
pub struct Geometry {
    /// Unit normal from A to B [-].
    pub n: DVec3,
    /// Gap g [m] (negative: overlap).
    pub gap: f64,
}

/// The first half of a ball–ball contact's update: returns the geometry when the pair is engaged
/// (overlapping or touching, or bonded). A pair that is apart and unbonded exerts nothing: its linear
/// history is cleared here (the strain energy of its last overlapping step is already in the balls'
/// kinetic energy: no loss to book), its gap is set to +∞ (not computed) and `None` is returned.
#[inline(always)]
pub fn ball_ball_geometry(c: &mut BallContact, bond: &Bond, balls: &BallView) -> Option<Geometry> {
    let (ia, ib) = (c.a as usize, c.b as usize);
    let (ra, rb) = (balls.r[ia], balls.r[ib]);
    let d = balls.x[ib] - balls.x[ia];
    let bonded = c.flags & HAS_BOND != 0 && bond.is_bonded();
    let rsum = ra + rb;
    if !bonded && d.length_squared() > rsum * rsum {
        if c.flags & (ACTIVE | SLIP) != 0 || c.fs != DVec3::ZERO || c.fn_ != 0.0 {
            c.flags &= !(ACTIVE | SLIP);
            c.fn_ = 0.0;
            c.fs = DVec3::ZERO;
        }
        // Written only when it changes, so that the cache lines of idle pairs stay clean.
        if c.gap != f64::INFINITY {
            c.gap = f64::INFINITY;
        }
        return None;
    }
    let dist = d.length();
    Some(Geometry {
        n: d * (1.0 / dist),
        gap: dist - ra - rb,
    })
}

/// Where a ball touching a wall stands: the contact point x_C on the wall [m], the distance from the
/// ball's centre to it [m] and the gap g = distance − R [m] (≤ 0).
#[derive(Debug, Clone, Copy, Default)]
pub struct WallGeometry {
    /// Contact point x_C [m].
    pub point: DVec3,
    /// Distance from the ball's centre to x_C [m].
    pub dist: f64,
    /// Gap g [m].
    pub gap: f64,
}

/// The first half of a ball–wall contact's update: the geometry when the ball touches the wall;
/// otherwise the contact is cleared (nothing acts) and `None` is returned.
#[inline(always)]
pub fn ball_wall_geometry(
    c: &mut WallContact,
    walls: &[Wall],
    balls: &BallView,
) -> Option<WallGeometry> {
    let xa = balls.x[c.ball as usize];
    let (point, dist) = match walls[c.wall as usize].shape.closest_point(xa) {
        Some((cp, _)) => (cp, (cp - xa).length()),
        None => (xa, f64::INFINITY),
    };
    let gap = dist - balls.r[c.ball as usize];
    if gap > 0.0 || dist == 0.0 {
        c.flags = 0;
        c.fn_ = 0.0;
        c.fs = DVec3::ZERO;
        c.force = DVec3::ZERO;
        c.torque_a = DVec3::ZERO;
        c.gap = gap;
        return None;
    }
    Some(WallGeometry { point, dist, gap })
}

/// The second half of a ball–wall contact's update, for a ball touching the wall with geometry `g`
/// (see [`ball_wall_geometry`]).
#[inline(always)]
pub fn wall_engaged_force(
    c: &mut WallContact,
    g: &WallGeometry,
    walls: &[Wall],
    balls: &BallView,
    p: &StepParams,
) {
    let ia = c.ball as usize;
    let wall = &walls[c.wall as usize];
    let xa = balls.x[ia];
    let WallGeometry {
        point: cp,
        dist,
        gap,
    } = *g;
    let n = (cp - xa) / dist;
    let n0 = if c.flags & ACTIVE != 0 { c.normal } else { n };
    let wa = balls.w[ia];
    let vrel = wall.velocity - (balls.v[ia] + wa.cross(cp - xa));
    let vn = vrel.dot(n);
    let vs = vrel - vn * n;
    let spin = 0.5 * wa.dot(n) * p.dt;
    let fs_rot = if c.fs != DVec3::ZERO {
        rotate_into_plane(c.fs, n0, n, spin)
    } else {
        DVec3::ZERO
    };
    let (fn_, fs, slip, slip_energy) = linear_update(
        c.kn,
        c.ks,
        c.mu,
        -gap,
        fs_rot,
        vs * p.dt,
        vn * p.dt,
        c.flags & ACTIVE == 0,
    );
    c.slip_energy += slip_energy;
    c.fn_ = fn_;
    c.fs = fs;
    c.flags = ACTIVE | if slip { SLIP } else { 0 };
    let mut f = c.fn_ * n + c.fs;
    if let Some(dp) = p.dashpot {
        let fd = dp.force(n, vn, vs, balls.m[ia], c.kn, c.ks, c.fn_, slip);
        if p.track_energy {
            c.dashpot_energy -= fd.dot(vrel) * p.dt;
        }
        f += fd;
    }
    c.normal = n;
    c.gap = gap;
    c.point = cp;
    c.force = f;
    c.torque_a = (cp - xa).cross(-f);
}
