//! The laws of engaged ball–ball pairs, eight at a time (physics.md §2, §1.3, §3).
//!
//! [`pair_law`] is the linear law with its frame rotation and the dashpot, written once over
//! [`Real`]; [`engaged_lanes`] gathers up to eight engaged contacts into lanes, evaluates it, and
//! then, contact by contact and in contact order, stores the new state, applies the parallel bond
//! where one is intact and adds the result to the block's sums. Lanes compute exactly what one
//! contact alone would (see [`crate::lanes`]), so the grouping never changes a result.

use crate::blocks::CrossForce;
use crate::contacts::{
    pair_geometry, BallContact, BallView, Coefficients, StepParams, Tally, ACTIVE, BOND_FLAGS, SLIP,
};
use crate::lanes::{f64_offset, f64_stride, offsets};
use crate::lanes::{Columns, Lanes, Real, V3};
use crate::law::bond::{section, BondLaw, BondLoads, BondModel, BondSlot, BondState, Crack};
use crate::law::damping::Dashpot;
use crate::law::linear::{linear_law, LinearUpdate};
use crate::law::rolling::{rolling_lanes, RollingSpring};
use crate::law::FrameRotation;
use glam::DVec3;

/// What the law of an engaged pair reads.
#[derive(Debug, Clone, Copy)]
pub struct PairState<T: Real> {
    /// Unit normal n from A to B, this step [-].
    pub n: V3<T>,
    /// Gap g [m] (negative: overlap).
    pub gap: T,
    /// Unit normal of the last step [-].
    pub n0: V3<T>,
    /// Linear shear force of the last step [N].
    pub fs: V3<T>,
    /// Radius R_A [m].
    pub ra: T,
    /// Radius R_B [m].
    pub rb: T,
    /// Velocity of A [m/s].
    pub va: V3<T>,
    /// Velocity of B [m/s].
    pub vb: V3<T>,
    /// Angular velocity of A [rad/s].
    pub wa: V3<T>,
    /// Angular velocity of B [rad/s].
    pub wb: V3<T>,
    /// Normal stiffness k_n [N/m].
    pub kn: T,
    /// Shear stiffness k_s [N/m].
    pub ks: T,
    /// Friction coefficient μ [-].
    pub mu: T,
    /// Normal dashpot coefficient c_n [N·s/m].
    pub cn: T,
    /// Shear dashpot coefficient c_s [N·s/m].
    pub cs: T,
    /// The linear part did not overlap on the last step.
    pub newly_active: T::Mask,
}

/// What the law of an engaged pair gives (without the bond).
#[derive(Debug, Clone, Copy)]
pub struct PairLaw<T: Real> {
    /// The linear part.
    pub lin: LinearUpdate<T>,
    /// Force on B, linear + dashpot [N].
    pub force: V3<T>,
    /// Dashpot power × Δt, F_d·v_rel Δt (0 unless touching) [J].
    pub dashpot_work: T,
    /// The frame rotation of this step.
    pub rot: FrameRotation<T>,
    /// Normal displacement increment Δδ_n [m].
    pub ddn: T,
    /// Shear displacement increment Δδ_s [m].
    pub dds: V3<T>,
    /// Lever arm from A's centre to the contact point [m].
    pub la: T,
    /// Lever arm from B's centre to the contact point [m].
    pub lb: T,
}

/// The linear law, its frame rotation and the dashpot of an engaged pair (one contact or lanes);
/// the slip energy only with `energy` (see [`linear_law`]).
#[inline(always)]
pub fn pair_law<T: Real>(
    s: &PairState<T>,
    dt: f64,
    dashpot: Option<&Dashpot>,
    energy: bool,
) -> PairLaw<T> {
    let (n, gap) = (s.n, s.gap);
    let half = T::splat(0.5);
    let dt = T::splat(dt);
    // Lever arms: x_C − x_A = la·n and x_C − x_B = −lb·n (contact point mid-gap).
    let la = s.ra + half * gap;
    let lb = s.rb + half * gap;
    let vrel = s.vb - s.va - (s.wb.scale(lb) + s.wa.scale(la)).cross(n);
    let vn = vrel.dot(n);
    let vs = vrel - n.scale(vn);
    let ddn = vn * dt;
    let dds = vs.scale(dt);
    let spin = half * (s.wa + s.wb).dot(n) * dt;

    // Linear part (physics.md §2.1), its shear force carried into the new frame (§3.6).
    let rot = FrameRotation::of(s.n0, n, spin);
    let fs_rot = V3::select(s.fs.is_zero(), V3::splat(0.0), rot.rotate(s.fs));
    let lin = linear_law(
        s.kn,
        s.ks,
        s.mu,
        -gap,
        fs_rot,
        dds,
        ddn,
        s.newly_active,
        energy,
    );
    let mut force = n.scale(lin.fn_) + lin.fs;

    // Dashpot (physics.md §1.3), only while touching.
    let mut dashpot_work = T::splat(0.0);
    if let Some(dp) = dashpot {
        let touching = gap.le(T::splat(0.0));
        let fd = dp.force_lanes(n, vn, vs, s.cn, s.cs, lin.fn_, lin.slip);
        dashpot_work = T::select(touching, fd.dot(vrel) * dt, dashpot_work);
        force = V3::select(touching, force + fd, force);
    }
    PairLaw {
        lin,
        force,
        dashpot_work,
        rot,
        ddn,
        dds,
        la,
        lb,
    }
}

/// The moments about the centres of A and B of the force `force` on B acting at the contact
/// point, plus the couple `couple` on B (and its opposite on A) [N·m]: −M − (n × F)·l_A on A and
/// M − (n × F)·l_B on B, with `None` for M = 0 (then −0 − … on A and 0 − … on B, as the moments
/// of the linear law alone always were).
#[inline(always)]
fn ball_moments<T: Real>(
    n: V3<T>,
    force: V3<T>,
    la: T,
    lb: T,
    couple: Option<(T::Mask, V3<T>)>,
) -> (V3<T>, V3<T>) {
    let nxf = n.cross(force);
    let (on_a, on_b) = match couple {
        Some((m, c)) => (
            V3::select(m, -c, V3::splat(-0.0)),
            V3::select(m, c, V3::splat(0.0)),
        ),
        None => (V3::splat(-0.0), V3::splat(0.0)),
    };
    (on_a - nxf.scale(la), on_b - nxf.scale(lb))
}

/// Contacts per group of the approach test, the geometry pass and the laws (at most 128: the
/// bonded flags of a group are the bits of a `u128`). Measured with `bench/ab.sh` (N = 2,000, one
/// thread): 16 → 11.0, 32 → 12.8, 64 → 12.9, 80 → 13.2, 88 → 13.4, 96 → 13.7–13.9, 104 → 12.6,
/// 112 → 13.2, 128 → 12.0 M particle-steps/s.
pub const GROUP: usize = 96;
const _: () = assert!(GROUP <= 128 && GROUP.is_multiple_of(8));

/// The engaged contacts of one group: contact index, cross slot (or `u32::MAX`) and centre-to-centre
/// vector d = x_B − x_A, as columns that load straight into lanes. Entries past `len` repeat the
/// first (lane padding).
pub struct Engaged {
    /// Number of engaged contacts.
    pub len: usize,
    /// Contact indices.
    pub k: [u32; GROUP + 8],
    /// Cross slots (`u32::MAX`: none).
    pub slot: [u32; GROUP + 8],
    /// x components of d [m].
    pub dx: [f64; GROUP + 8],
    /// y components of d [m].
    pub dy: [f64; GROUP + 8],
    /// z components of d [m].
    pub dz: [f64; GROUP + 8],
    /// End1 ball indices.
    pub a: [u32; GROUP + 8],
    /// End2 ball indices.
    pub b: [u32; GROUP + 8],
    /// Bit i set: entry i carries an intact bond.
    pub bonded: u128,
    /// Unit normal n, x, y, z, gap g [m] and radii R_A, R_B [m], after [`Engaged::geometry`].
    n: [[f64; GROUP + 8]; 6],
}

impl Default for Engaged {
    fn default() -> Self {
        Self {
            len: 0,
            k: [0; GROUP + 8],
            slot: [0; GROUP + 8],
            dx: [0.0; GROUP + 8],
            dy: [0.0; GROUP + 8],
            dz: [0.0; GROUP + 8],
            a: [0; GROUP + 8],
            b: [0; GROUP + 8],
            bonded: 0,
            n: [[0.0; GROUP + 8]; 6],
        }
    }
}

impl Engaged {
    /// The normal, gap and radii of every entry (padded to a multiple of `L::N`), computed here
    /// for the whole group so that the square roots and divisions of its lanes overlap.
    #[inline(always)]
    pub fn geometry<L: Lanes>(&mut self, r: &[f64]) {
        for l0 in (0..self.len).step_by(L::N) {
            let ia = offsets(&self.a, l0, L::N, 1, r.len());
            let ib = offsets(&self.b, l0, L::N, 1, r.len());
            let d = V3::new(
                L::load(&self.dx[l0..]),
                L::load(&self.dy[l0..]),
                L::load(&self.dz[l0..]),
            );
            // SAFETY: the indices are below r.len() (checked by `offsets`).
            let (ra, rb) = unsafe { (L::gather(r.as_ptr(), &ia), L::gather(r.as_ptr(), &ib)) };
            let (n, gap) = pair_geometry(d, ra, rb);
            let mut out = [0.0; 8];
            for (col, v) in self.n.iter_mut().zip([n.x, n.y, n.z, gap, ra, rb]) {
                v.write(&mut out);
                col[l0..l0 + L::N].copy_from_slice(&out[..L::N]);
            }
        }
    }

    /// The highest ball index whose sums the group's contacts add to, when end2 lies below `end`
    /// (the block's end) and end1 otherwise; `None` for an empty group.
    #[inline(always)]
    pub fn reach(&self, end: u32) -> Option<u32> {
        let (a, b) = (&self.a[..self.len], &self.b[..self.len]);
        a.iter()
            .zip(b)
            .map(|(&a, &b)| if b < end { b } else { a })
            .max()
    }

    /// Fills the entries up to the next multiple of `lanes` with copies of the first.
    #[inline(always)]
    pub fn pad(&mut self, lanes: usize) {
        if self.len == 0 {
            return;
        }
        for i in self.len..self.len.next_multiple_of(lanes) {
            self.k[i] = self.k[0];
            self.slot[i] = self.slot[0];
            (self.dx[i], self.dy[i], self.dz[i]) = (self.dx[0], self.dy[0], self.dz[0]);
            (self.a[i], self.b[i]) = (self.a[0], self.b[0]);
        }
    }
}

/// Where the f64 fields of the arenas' records lie, in f64 units, for the lane gathers.
const STRIDE: usize = f64_stride!(BallContact);
const OFF_NORMAL: usize = f64_offset!(BallContact, normal);
const OFF_FS: usize = f64_offset!(BallContact, fs);
const _: () = assert!(f64_offset!(BallContact, gap) == OFF_NORMAL + 3);
const COEF_STRIDE: usize = f64_stride!(Coefficients);
const OFF_KN: usize = f64_offset!(Coefficients, kn);
const OFF_KS: usize = f64_offset!(Coefficients, ks);
const OFF_MU: usize = f64_offset!(Coefficients, mu);
const OFF_CN: usize = f64_offset!(Coefficients, cn);
const OFF_CS: usize = f64_offset!(Coefficients, cs);
const BOND_STRIDE: usize = f64_stride!(BondSlot);
const OFF_B_FN: usize = f64_offset!(BondSlot, fn_);
const OFF_B_FS: usize = f64_offset!(BondSlot, fs);
const OFF_B_MT: usize = f64_offset!(BondSlot, mt);
const OFF_B_MB: usize = f64_offset!(BondSlot, mb);
const _: () = assert!(OFF_B_FS == OFF_B_FN + 1 && OFF_B_MT == OFF_B_FN + 4);
const _: () = assert!(OFF_B_MB == OFF_B_MT + 1);
const ROLL_STRIDE: usize = f64_stride!(RollingSpring);
const OFF_R_M: usize = f64_offset!(RollingSpring, moment);
const _: () = assert!(ROLL_STRIDE == 4 && OFF_R_M == 0);

/// Where one block's sums go.
pub struct BlockSums<'a> {
    /// Index of the block's first ball.
    pub base: usize,
    /// Contact force sums of the block's balls [N].
    pub force: &'a mut [DVec3],
    /// Contact moment sums of the block's balls [N·m].
    pub moment: &'a mut [DVec3],
    /// The block's cross slots.
    pub cross: &'a mut [CrossForce],
}

/// The engaged contacts `group[l0 .. l0 + L::N]` (fewer at the end of the group): updates the
/// contacts and their bonds, adds the forces to `sums` in contact order, and appends any crack to
/// `cracks`. The group must be padded to a multiple of `L::N` ([`Engaged::pad`]). With `BONDS`
/// false (a group without intact bonds) the bond block is compiled out, and with `ROLL` false (a
/// model without rolling resistance nor a deforming periodic cell) the rolling block and the
/// cell's field, and with `HERTZ` (the Hertz–Mindlin law)
/// the stiffnesses are taken at the overlap: the loop then holds only the code it runs, which this
/// loop's speed depends on (BENCHMARKS.md).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn engaged_lanes<L: Lanes, const BONDS: bool, const ROLL: bool, const HERTZ: bool>(
    group: &Engaged,
    l0: usize,
    contacts: &mut [BallContact],
    bonds: &mut [BondSlot],
    tallies: &mut [Tally],
    coefficients: &[Coefficients],
    rolling: &mut [RollingSpring],
    balls: &BallView,
    p: &StepParams,
    sums: &mut BlockSums,
    cracks: &mut Vec<Crack>,
) {
    let len = (group.len - l0).min(L::N);
    debug_assert!(len > 0 && L::N <= 8);
    // Gather: contact fields at index k, ball fields at a and b (in f64 units).
    let nballs = balls.r.len();
    let ic = offsets(&group.k, l0, L::N, STRIDE, contacts.len());
    let ball = |col: &[u32], scale| offsets(col, l0, L::N, scale, nballs);
    let (ia, ib, ia3, ib3) = (
        ball(&group.a, 1),
        ball(&group.b, 1),
        ball(&group.a, 3),
        ball(&group.b, 3),
    );
    let cp = contacts.as_ptr() as *const f64;
    let (xv, xw) = (
        balls.v.as_ptr() as *const f64,
        balls.w.as_ptr() as *const f64,
    );
    let col = |i: usize| L::load(&group.n[i][l0..]);
    // The constants: one set for all, or gathered from their arena.
    let (kn, ks, mu, cn, cs) = match p.shared {
        Some(k) => (
            L::splat(k.kn),
            L::splat(k.ks),
            L::splat(k.mu),
            L::splat(k.cn),
            L::splat(k.cs),
        ),
        None => {
            let iq = offsets(&group.k, l0, L::N, COEF_STRIDE, coefficients.len());
            let qp = coefficients.as_ptr() as *const f64;
            // SAFETY: the offsets address records of the coefficient arena (checked by `offsets`)
            // and name f64 fields of `Coefficients` (asserted at compile time).
            unsafe {
                (
                    L::gather(qp.add(OFF_KN), &iq),
                    L::gather(qp.add(OFF_KS), &iq),
                    L::gather(qp.add(OFF_MU), &iq),
                    L::gather(qp.add(OFF_CN), &iq),
                    L::gather(qp.add(OFF_CS), &iq),
                )
            }
        }
    };
    let (n, gap, ra, rb) = (V3::new(col(0), col(1), col(2)), col(3), col(4), col(5));
    // Hertz–Mindlin: the secant stiffnesses at this step's overlap (law::hertz).
    let (kn, ks, cn, cs) = if HERTZ {
        crate::law::hertz::secant(kn, ks, cn, cs, -gap)
    } else {
        (kn, ks, cn, cs)
    };
    // SAFETY: the offsets address records of the contact arena and the ball arrays (checked by
    // `offsets`); the field offsets name f64 fields of `BallContact` (asserted at compile time),
    // and `DVec3` is three f64 in a row.
    let mut state = unsafe {
        PairState::<L> {
            n,
            gap,
            n0: if L::ROWS {
                // The old normal and gap are a row of four (asserted at compile time).
                let [x, y, z, _] = L::gather_rows(cp.add(OFF_NORMAL), &ic);
                V3::new(x, y, z)
            } else {
                V3::gather(cp.add(OFF_NORMAL), &ic)
            },
            fs: V3::gather(cp.add(OFF_FS), &ic),
            ra,
            rb,
            va: V3::gather(xv, &ia3),
            vb: V3::gather(xv, &ib3),
            wa: V3::gather(xw, &ia3),
            wb: V3::gather(xw, &ib3),
            kn,
            ks,
            mu,
            cn,
            cs,
            newly_active: L::mask_from_fn(|l| {
                contacts[group.k[l0 + l] as usize].flags & ACTIVE == 0
            }),
        }
    };
    if let (true, Some(cell)) = (ROLL, p.cell) {
        // A deforming cell (in the rolling copies, so that the others compile as they did): the
        // field's share of the relative velocity, ε̇ ⊙ d (and γ̇ d_j along i in simple shear).
        let d = |c: &[f64; GROUP + 8], r: f64| L::load(&c[l0..]) * L::splat(r);
        let r = cell.rate;
        let mut v = [d(&group.dx, r.x), d(&group.dy, r.y), d(&group.dz, r.z)];
        if let Some(sh) = cell.shear {
            let dj = [&group.dx, &group.dy, &group.dz][sh.gradient];
            v[sh.flow] = v[sh.flow] + d(dj, sh.rate);
        }
        state.vb = state.vb + V3::new(v[0], v[1], v[2]);
    }
    if HERTZ && p.hertz_displacement {
        // The stored force follows the stiffness: k_s(U)/k_s(U_old) = √(U/U_old).
        // SAFETY: as above.
        let old = unsafe { L::gather(cp.add(OFF_NORMAL + 3), &ic) };
        state.fs = state
            .fs
            .scale(crate::law::hertz::displacement_scale(-old, -gap));
    }
    let law = pair_law(&state, p.dt, p.dashpot, p.track_energy);
    let (mut slip_energy, mut dashpot_work) = ([0.0; 8], [0.0; 8]);
    law.lin.slip_energy.write(&mut slip_energy);
    law.dashpot_work.write(&mut dashpot_work);
    let fs = law.lin.fs.write();

    // Parallel bonds (physics.md §3.2–3.5) of the lanes that carry an intact one.
    let bits = (group.bonded >> l0) as u8 & (((1u16 << len) - 1) as u8);
    let bonded: [bool; 8] = std::array::from_fn(|l| bits >> l & 1 != 0);
    let bonded_lanes = L::mask_from_fn(|l| bonded[l]);
    let mut force = law.force;
    let mut couple = None;
    let mut loads = None;
    if BONDS && L::any(bonded_lanes) {
        let model = p.bonds.model.expect("bonded contact without a bond model");
        let ix = offsets(&group.k, l0, L::N, BOND_STRIDE, bonds.len());
        let bp = bonds.as_ptr() as *const f64;
        // SAFETY: the offsets address records of the bond arena (checked by `offsets`) and name
        // f64 fields of `BondSlot` (asserted at compile time).
        let mut b = unsafe {
            if L::ROWS {
                // A slot is two rows of four: F̄n, F̄s and M̄t, M̄b (asserted at compile time).
                let [fn_, fsx, fsy, fsz] = L::gather_rows(bp.add(OFF_B_FN), &ix);
                let [mt, mbx, mby, mbz] = L::gather_rows(bp.add(OFF_B_MT), &ix);
                BondLoads {
                    fn_,
                    fs: V3::new(fsx, fsy, fsz),
                    mt,
                    mb: V3::new(mbx, mby, mbz),
                }
            } else {
                BondLoads {
                    fn_: L::gather(bp.add(OFF_B_FN), &ix),
                    fs: V3::gather(bp.add(OFF_B_FS), &ix),
                    mt: L::gather(bp.add(OFF_B_MT), &ix),
                    mb: V3::gather(bp.add(OFF_B_MB), &ix),
                }
            }
        };
        // The parameters: the model's, or each lane's bond's own.
        let params = if p.bonds.own.is_empty() {
            BondLaw::splat(model)
        } else {
            BondLaw::lanes(|l| {
                p.bonds
                    .of(&contacts[group.k[l0 + l] as usize])
                    .unwrap_or(model)
            })
        };
        let radius = params.bond_radius(ra, rb);
        let (area, inertia) = section(radius);
        b.fs = law.rot.rotate(b.fs);
        b.mb = law.rot.rotate(b.mb);
        let dtheta = (state.wb - state.wa).scale(L::splat(p.dt));
        b.update(&params, area, inertia, n, law.ddn, law.dds, dtheta);
        let intact = b.surely_intact(&params, area, radius);
        let fb = law.force + (n.scale(b.fn_) + b.fs);
        force = V3::select(bonded_lanes, fb, force);
        couple = Some((bonded_lanes, n.scale(b.mt) + b.mb));
        let out = if L::ROWS {
            let mut rows = [[[0.0; 4]; 8]; 2];
            L::rows([b.fn_, b.fs.x, b.fs.y, b.fs.z], &mut rows[0]);
            L::rows([b.mt, b.mb.x, b.mb.y, b.mb.z], &mut rows[1]);
            NewLoads::Rows(rows)
        } else {
            let (mut bfn, mut bmt) = ([0.0; 8], [0.0; 8]);
            b.fn_.write(&mut bfn);
            b.mt.write(&mut bmt);
            NewLoads::Columns(bfn, b.fs.write(), bmt, b.mb.write())
        };
        loads = Some((model, out, intact));
    }
    // Rolling resistance (law::rolling) of the lanes that touch, a couple beside the bond's.
    let mut rolled = None;
    if let (true, Some(model)) = (ROLL, p.rolling) {
        let ir = offsets(&group.k, l0, L::N, ROLL_STRIDE, rolling.len());
        let rp = rolling.as_ptr() as *const f64;
        // SAFETY: the offsets address records of the rolling arena (checked by `offsets`), whose
        // moment is its first three f64 (asserted at compile time).
        let m0 = unsafe {
            if L::ROWS {
                let [x, y, z, _] = L::gather_rows(rp.add(OFF_R_M), &ir);
                V3::new(x, y, z)
            } else {
                V3::gather(rp.add(OFF_R_M), &ir)
            }
        };
        let m_rot = V3::select(m0.is_zero(), V3::splat(0.0), law.rot.rotate(m0));
        let r_eff = ra * rb / (ra + rb);
        let mu_r = match balls.rolling_friction {
            None => L::splat(model.friction),
            Some(own) => {
                // SAFETY: the indices are below the number of balls (checked by `offsets`), the
                // length of `own`.
                let (a, b) =
                    unsafe { (L::gather(own.as_ptr(), &ia), L::gather(own.as_ptr(), &ib)) };
                // Each ball's own (NaN: the model's), the smaller of the two (PFC4's rule, as
                // `contact_friction`).
                let m = L::splat(model.friction);
                let (a, b) = (L::select(a.eq(a), a, m), L::select(b.eq(b), b, m));
                L::select(b.lt(a), b, a)
            }
        };
        let u = rolling_lanes(
            m_rot,
            (state.wb - state.wa).scale(L::splat(p.dt)),
            n,
            ks * r_eff * r_eff,
            mu_r * r_eff * law.lin.fn_,
            gap.lt(L::splat(0.0)),
            p.track_energy,
        );
        let all = L::mask_from_fn(|_| true);
        couple = Some(match couple {
            Some((m, c)) => (all, V3::select(m, c, V3::splat(0.0)) + u.moment),
            None => (all, u.moment),
        });
        let mut e = [0.0; 8];
        u.slip_energy.write(&mut e);
        rolled = Some((u.moment.write(), e));
    }
    let (torque_a, torque_b) = ball_moments(n, force, law.la, law.lb, couple);
    let (force, torque_a, torque_b) = (force.write(), torque_a.write(), torque_b.write());
    // The new normals and gaps as rows where that is faster (measured: the bonded loop only).
    let mut normal_gap = [[0.0; 4]; 8];
    if L::ROWS && BONDS {
        L::rows([n.x, n.y, n.z, gap], &mut normal_gap);
    }

    // Store, bond, sum: contact by contact, in order.
    for l in 0..len {
        let (k, s) = (group.k[l0 + l] as usize, group.slot[l0 + l]);
        let (ia, ib) = (ia[l] as usize, ib[l] as usize);
        let (c, bond) = (&mut contacts[k], &mut bonds[k]);
        let (j, g) = (l0 + l, &group.n);
        let (n, gap) = if L::ROWS && BONDS {
            let r = normal_gap[l];
            (DVec3::new(r[0], r[1], r[2]), r[3])
        } else {
            (DVec3::new(g[0][j], g[1][j], g[2][j]), g[3][j])
        };
        let slip = L::mask_get(law.lin.slip, l);
        // Tallies are kept only with energy tracking on, and touched only when something was
        // dissipated (slip energies are never −0, so skipping zeros changes no sum).
        if p.track_energy && slip_energy[l] != 0.0 {
            tallies[k].slip += slip_energy[l];
        }
        c.fs = fs.at(l);
        let touching = gap <= 0.0;
        if p.track_energy && p.dashpot.is_some() && touching {
            tallies[k].dashpot -= dashpot_work[l];
        }
        c.flags = (c.flags & BOND_FLAGS)
            | if touching { ACTIVE } else { 0 }
            | if slip { SLIP } else { 0 };
        let (mut f, mut ta, mut tb) = (force.at(l), torque_a.at(l), torque_b.at(l));
        if let (true, Some((model, out, intact))) = (bonded[l], &loads) {
            *bond = match out {
                NewLoads::Rows(rows) => BondSlot::from_rows(rows[0][l], rows[1][l]),
                NewLoads::Columns(bfn, bfs, bmt, bmb) => BondSlot {
                    fn_: bfn[l],
                    fs: bfs.at(l),
                    mt: bmt[l],
                    mb: bmb.at(l),
                },
            };
            if !L::mask_get(*intact, l)
                && check_bond(
                    bond,
                    c,
                    model,
                    balls,
                    (ia, ib),
                    law.la.get(l) * n,
                    p,
                    cracks,
                )
            {
                // A broken bond carries nothing this step: the linear part alone.
                f = law.force.lane(l);
                let roll = rolled.as_ref().map(|(mr, _)| (true, V3::from(mr.at(l))));
                let (a, b) = ball_moments(n.into(), f.into(), law.la.get(l), law.lb.get(l), roll);
                (ta, tb) = (a.into(), b.into());
            }
        }
        if let Some((mr, e)) = &rolled {
            let spring = &mut rolling[k];
            spring.moment = mr.at(l);
            if p.track_energy {
                spring.slip_energy += e[l];
            }
        }
        c.normal = n;
        c.gap = gap;
        let i = ia - sums.base;
        sums.force[i] -= f;
        sums.moment[i] += ta;
        if s == u32::MAX {
            let j = ib - sums.base;
            sums.force[j] += f;
            sums.moment[j] += tb;
        } else {
            sums.cross[s as usize] = CrossForce {
                force: f,
                torque: tb,
            };
        }
    }
}

/// The updated loads of a group's bonds: as rows of their slots (lane types with
/// [`Lanes::ROWS`]) or as the lanes' columns (F̄n, F̄s, M̄t, M̄b).
enum NewLoads {
    Rows([[[f64; 4]; 8]; 2]),
    Columns([f64; 8], Columns, [f64; 8], Columns),
}

/// The exact strength test of a bond the fast test could not pass (physics.md §3.4): breaks it
/// and records its crack if it fails (true). Kept out of the laws' loop, where it is rarely needed.
#[cold]
#[inline(never)]
#[allow(clippy::too_many_arguments)]
fn check_bond(
    bond: &mut BondSlot,
    c: &mut BallContact,
    model: &BondModel,
    balls: &BallView,
    (ia, ib): (usize, usize),
    arm: DVec3,
    p: &StepParams,
    cracks: &mut Vec<Crack>,
) -> bool {
    let model = p.bonds.of(c).unwrap_or(model);
    let radius = model.bond_radius(balls.r[ia], balls.r[ib]);
    let whole = bond.bond(BondState::Bonded, radius);
    let Some((mode, sigma, tau)) = whole.check_failure(model) else {
        return false;
    };
    cracks.push(Crack {
        step: p.step,
        time: p.time,
        id1: balls.id[ia],
        id2: balls.id[ib],
        position: balls.x.get(ia) + arm,
        mode,
        sigma,
        tau,
        energy: whole.strain_energy(model),
    });
    *bond = BondSlot::EMPTY;
    c.break_bond(mode);
    true
}
