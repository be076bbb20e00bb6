//! The laws of balls touching walls, eight contacts at a time (physics.md §2, §1.3, §4).
//!
//! The geometry pass of a block appends each touching wall contact to a [`WallGroup`] (contact
//! index, ball, wall and the contact point, as columns); [`wall_lanes`] gathers the contact, ball
//! and wall fields into lanes, evaluates [`wall_law`] and stores the new state contact by contact.
//! Lanes compute exactly what one contact alone would (see [`crate::lanes`]).

use crate::contacts::{wall_law, BallView, StepParams, WallContact, WallGeometry, WallState};
use crate::contacts::{ACTIVE, SLIP};
use crate::lanes::{f64_offset, f64_stride, offsets, Lanes, V3};
use crate::law::rolling::rolling_lanes;
use crate::pairs::GROUP;
use crate::walls::Wall;

/// The touching wall contacts of one group, as columns that load straight into lanes. Entries past
/// `len` repeat the first (lane padding).
pub struct WallGroup {
    /// Number of entries.
    pub len: usize,
    /// Contact indices (into the block's wall arena).
    pub k: [u32; GROUP + 8],
    /// Ball indices.
    pub ball: [u32; GROUP + 8],
    /// Wall indices.
    pub wall: [u32; GROUP + 8],
    /// Contact point x_C, x [m].
    pub px: [f64; GROUP + 8],
    /// Contact point x_C, y [m].
    pub py: [f64; GROUP + 8],
    /// Contact point x_C, z [m].
    pub pz: [f64; GROUP + 8],
    /// Distance from the ball's centre to x_C [m].
    pub dist: [f64; GROUP + 8],
    /// Gap g [m] (≤ 0).
    pub gap: [f64; GROUP + 8],
    /// Total force on the wall, after [`wall_lanes`] [N].
    pub force: [glam::DVec3; GROUP + 8],
    /// Moment on the ball about its centre, after [`wall_lanes`] [N·m].
    pub torque: [glam::DVec3; GROUP + 8],
}

impl Default for WallGroup {
    fn default() -> Self {
        Self {
            len: 0,
            k: [0; GROUP + 8],
            ball: [0; GROUP + 8],
            wall: [0; GROUP + 8],
            px: [0.0; GROUP + 8],
            py: [0.0; GROUP + 8],
            pz: [0.0; GROUP + 8],
            dist: [0.0; GROUP + 8],
            gap: [0.0; GROUP + 8],
            force: [glam::DVec3::ZERO; GROUP + 8],
            torque: [glam::DVec3::ZERO; GROUP + 8],
        }
    }
}

impl WallGroup {
    /// Appends contact `k` of `c` with geometry `g` (at most [`GROUP`] per group).
    #[inline(always)]
    pub fn push(&mut self, k: usize, c: &WallContact, g: &WallGeometry) {
        let i = self.len;
        (self.k[i], self.ball[i], self.wall[i]) = (k as u32, c.ball, c.wall);
        (self.px[i], self.py[i], self.pz[i]) = (g.point.x, g.point.y, g.point.z);
        (self.dist[i], self.gap[i]) = (g.dist, g.gap);
        self.len += 1;
    }

    /// Fills the entries up to the next multiple of `lanes` with copies of the first.
    #[inline(always)]
    pub fn pad(&mut self, lanes: usize) {
        if self.len == 0 {
            return;
        }
        for i in self.len..self.len.next_multiple_of(lanes) {
            (self.k[i], self.ball[i], self.wall[i]) = (self.k[0], self.ball[0], self.wall[0]);
            (self.px[i], self.py[i], self.pz[i]) = (self.px[0], self.py[0], self.pz[0]);
            (self.dist[i], self.gap[i]) = (self.dist[0], self.gap[0]);
        }
    }
}

/// Where the f64 fields of a wall contact and a wall lie, in f64 units, for the lane gathers.
const STRIDE: usize = f64_stride!(WallContact);
const OFF_NORMAL: usize = f64_offset!(WallContact, normal);
const OFF_GAP: usize = f64_offset!(WallContact, gap);
const OFF_FS: usize = f64_offset!(WallContact, fs);
const OFF_KN: usize = f64_offset!(WallContact, kn);
const OFF_KS: usize = f64_offset!(WallContact, ks);
const OFF_MU: usize = f64_offset!(WallContact, mu);
const WALL_STRIDE: usize = f64_stride!(Wall);
const OFF_VELOCITY: usize = f64_offset!(Wall, velocity);
const OFF_ANGULAR: usize = f64_offset!(Wall, angular_velocity);
const OFF_PIVOT: usize = f64_offset!(Wall, pivot);
const OFF_ROLLING: usize = f64_offset!(WallContact, rolling);
const OFF_ROLLING_FRICTION: usize = f64_offset!(Wall, rolling_friction);

/// The wall contacts `group[l0 .. l0 + L::N]` (fewer at the end of the group): their law, and the
/// new state stored contact by contact, the force and moment in the group's columns (the caller adds
/// them to the block's sums). The group must be padded to a multiple of `L::N` ([`WallGroup::pad`]);
/// with `ROLL` (some wall has rolling friction) the rolling springs too, and with `MASSIVE` (some
/// wall has mass, and the model dashpots; or a deforming periodic cell) the dashpots' reduced
/// contact masses and the cell's field, and with `HERTZ`
/// the Hertz–Mindlin stiffnesses at the overlap: each a copy of the loop compiled for the models
/// that need it.
#[inline(always)]
pub fn wall_lanes<L: Lanes, const ROLL: bool, const MASSIVE: bool, const HERTZ: bool>(
    group: &mut WallGroup,
    l0: usize,
    wall_contacts: &mut [WallContact],
    walls: &[Wall],
    balls: &BallView,
    p: &StepParams,
) {
    let cnt = (group.len - l0).min(L::N);
    debug_assert!(cnt > 0 && L::N <= 8);
    let n = balls.r.len();
    let ic = offsets(&group.k, l0, L::N, STRIDE, wall_contacts.len());
    let (ib, ib3) = (
        offsets(&group.ball, l0, L::N, 1, n),
        offsets(&group.ball, l0, L::N, 3, n),
    );
    let iw = offsets(&group.wall, l0, L::N, WALL_STRIDE, walls.len());
    let cp = wall_contacts.as_ptr() as *const f64;
    let wp = walls.as_ptr() as *const f64;
    let (xx, xv, xw) = (
        balls.x.as_ptr() as *const f64,
        balls.v.as_ptr() as *const f64,
        balls.w.as_ptr() as *const f64,
    );
    // SAFETY: the offsets address records of the wall-contact arena, the wall array and the ball
    // arrays (checked by `offsets`); the field offsets name f64 fields of `WallContact` and `Wall`
    // (asserted at compile time), and `DVec3` is three f64 in a row.
    let cpoint = V3::new(
        L::load(&group.px[l0..]),
        L::load(&group.py[l0..]),
        L::load(&group.pz[l0..]),
    );
    let mut state = unsafe {
        WallState::<L> {
            xa: V3::gather(xx, &ib3),
            cp: cpoint,
            dist: L::load(&group.dist[l0..]),
            gap: L::load(&group.gap[l0..]),
            n0: V3::gather(cp.add(OFF_NORMAL), &ic),
            active: L::mask_from_fn(|l| {
                wall_contacts[group.k[l0 + l] as usize].flags & ACTIVE != 0
            }),
            fs: V3::gather(cp.add(OFF_FS), &ic),
            va: V3::gather(xv, &ib3),
            wa: V3::gather(xw, &ib3),
            vw: V3::gather(wp.add(OFF_VELOCITY), &iw),
            ww: None,
            kn: L::gather(cp.add(OFF_KN), &ic),
            ks: L::gather(cp.add(OFF_KS), &ic),
            mu: L::gather(cp.add(OFF_MU), &ic),
            m: L::gather(balls.m.as_ptr(), &ib),
        }
    };
    if HERTZ {
        // Hertz–Mindlin: the secant stiffnesses at this step's overlap (law::hertz); the
        // dashpot takes its coefficients on them.
        let zero = L::splat(0.0);
        (state.kn, state.ks, _, _) =
            crate::law::hertz::secant(state.kn, state.ks, zero, zero, -state.gap);
        if p.hertz_displacement {
            // The stored force follows the stiffness: k_s(U)/k_s(U_old) = √(U/U_old) (a
            // contact not active last step has no force to carry).
            // SAFETY: as above; the offset names an f64 field of `WallContact`.
            let old = unsafe { L::gather(cp.add(OFF_GAP), &ic) };
            let old = L::select(state.active, old, L::splat(0.0));
            state.fs = state
                .fs
                .scale(crate::law::hertz::displacement_scale(-old, -state.gap));
        }
    }
    if p.turning_walls {
        // SAFETY: as above; the offsets name f64 fields of `Wall` (asserted at compile time).
        let (ww, pivot) = unsafe {
            (
                V3::gather(wp.add(OFF_ANGULAR), &iw),
                V3::gather(wp.add(OFF_PIVOT), &iw),
            )
        };
        // A point of a turning wall moves at v + ω_w × (x_C − pivot).
        state.vw = state.vw + ww.cross(cpoint - pivot);
        state.ww = Some(ww);
    }
    if MASSIVE {
        state.m = L::load(&reduced_masses(state.m, group, l0, L::N, walls));
    }
    if let (true, Some(cell)) = (MASSIVE, p.cell) {
        // A deforming cell (in the copies for walls with mass, so that the others compile as they
        // did): the ball moves with the field, ε̇ ⊙ (x − c) (and γ̇ (x_j − c_j) along i in simple
        // shear), as well.
        let (r, c) = (cell.rate, cell.centre);
        let field = |x: L, r: f64, c: f64| (x - L::splat(c)) * L::splat(r);
        let xa = [state.xa.x, state.xa.y, state.xa.z];
        let mut v = [
            field(xa[0], r.x, c.x),
            field(xa[1], r.y, c.y),
            field(xa[2], r.z, c.z),
        ];
        if let Some(sh) = cell.shear {
            let j = sh.gradient;
            v[sh.flow] = v[sh.flow] + field(xa[j], sh.rate, c[j]);
        }
        state.va = state.va + V3::new(v[0], v[1], v[2]);
    }
    if p.moving_tubes {
        // A cylinder whose radius changes: its surface moves along the radius at x_C.
        let [mut vx, mut vy, mut vz] = [[0.0; 8]; 3];
        for (l, j) in (l0..l0 + L::N).enumerate() {
            let point = glam::DVec3::new(group.px[j], group.py[j], group.pz[j]);
            if let Some(v) = walls[group.wall[j] as usize].radial_motion_at(point) {
                (vx[l], vy[l], vz[l]) = (v.x, v.y, v.z);
            }
        }
        state.vw = state.vw + V3::new(L::load(&vx), L::load(&vy), L::load(&vz));
    }
    let law = wall_law(&state, p.dt, p.dashpot, p.track_energy);
    let mut torque = law.torque;
    // Rolling resistance (law::rolling): R̄ = the ball's radius, the relative rotation that of
    // the ball against the wall's; a wall without rolling friction caps its lanes at 0.
    let mut rolled = None;
    if ROLL {
        // SAFETY: as above; the offsets name f64 fields of `WallContact` and `Wall` (asserted at
        // compile time).
        let (m0, mu_r, r) = unsafe {
            (
                V3::gather(cp.add(OFF_ROLLING), &ic),
                L::gather(wp.add(OFF_ROLLING_FRICTION), &iw),
                L::gather(balls.r.as_ptr(), &ib),
            )
        };
        let m_rot = V3::select(m0.is_zero(), V3::splat(0.0), law.rot.rotate(m0));
        let turn = match state.ww {
            Some(ww) => state.wa - ww,
            None => state.wa,
        };
        let u = rolling_lanes(
            m_rot,
            turn.scale(L::splat(p.dt)),
            law.n,
            state.ks * r * r,
            mu_r * r * law.lin.fn_,
            mu_r.gt(L::splat(0.0)),
            p.track_energy,
        );
        torque = torque + u.moment;
        let mut e = [0.0; 8];
        u.slip_energy.write(&mut e);
        rolled = Some((u.moment.write(), e));
    }
    let (mut fn_, mut slip_energy, mut work) = ([0.0; 8], [0.0; 8], [0.0; 8]);
    law.lin.fn_.write(&mut fn_);
    law.lin.slip_energy.write(&mut slip_energy);
    law.dashpot_work.write(&mut work);
    let (fs, n, force, torque) = (
        law.lin.fs.write(),
        law.n.write(),
        law.force.write(),
        torque.write(),
    );
    for l in 0..cnt {
        let c = &mut wall_contacts[group.k[l0 + l] as usize];
        if p.track_energy {
            c.slip_energy += slip_energy[l];
        }
        c.fn_ = fn_[l];
        c.fs = fs.at(l);
        c.flags = ACTIVE
            | if L::mask_get(law.lin.slip, l) {
                SLIP
            } else {
                0
            };
        if p.track_energy && p.dashpot.is_some() {
            c.dashpot_energy -= work[l];
        }
        if let Some((mr, e)) = &rolled {
            c.rolling = mr.at(l);
            if p.track_energy {
                c.rolling_slip += e[l];
            }
        }
        c.normal = n.at(l);
        c.gap = group.gap[l0 + l];
        group.force[l0 + l] = force.at(l);
        group.torque[l0 + l] = torque.at(l);
    }
}

/// The dashpots' contact masses of lanes `l0..l0 + n` [kg]: the ball's `m`, or with a wall with
/// mass the ball's and the wall's reduced mass m_b m_w/(m_b + m_w).
#[inline(always)]
fn reduced_masses<L: Lanes>(
    m: L,
    group: &WallGroup,
    l0: usize,
    n: usize,
    walls: &[Wall],
) -> [f64; 8] {
    let mut out = [0.0; 8];
    m.write(&mut out);
    for (l, j) in (l0..l0 + n).enumerate() {
        if let Some(body) = &walls[group.wall[j] as usize].body {
            out[l] = out[l] * body.mass / (out[l] + body.mass);
        }
    }
    out
}
