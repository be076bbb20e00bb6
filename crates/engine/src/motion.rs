//! Steps (4) and (5) of the cycle: sum the contact forces on each ball, add gravity and applied
//! forces, apply local damping, and integrate with the central-difference scheme (physics.md §1.1–1.2).

use crate::balls::{CLUMP_MEMBER, FIX_ROTATION, FIX_TRANSLATION};
use crate::blocks::{Blocks, CrossForce};
use crate::config::EngineConfig;
use crate::law::damping::local_damping;
use glam::DVec3;

/// What one integration pass reports.
#[derive(Debug, Default, Clone, Copy)]
pub struct MotionReport {
    /// Kinetic energy at the step's integer time, ½m((v⁻ + v⁺)/2)² + rotation [J].
    pub kinetic: f64,
    /// Energy removed by local damping this step [J].
    pub damping: f64,
    /// Work of gravity and applied forces this step [J].
    pub body_work: f64,
    /// Work of the agents that hold fixed balls at their velocity this step [J].
    pub boundary_work: f64,
    /// Largest displacement of a ball since the last neighbour rebuild [m].
    pub max_displacement: f64,
    /// Lowest index of a ball whose new state is not finite.
    pub bad_ball: Option<usize>,
}

impl MotionReport {
    /// Combines the reports of two sets of balls (sums; largest displacement; lowest bad ball).
    pub fn combine(mut self, o: MotionReport) -> MotionReport {
        self.kinetic += o.kinetic;
        self.damping += o.damping;
        self.body_work += o.body_work;
        self.boundary_work += o.boundary_work;
        self.max_displacement = self.max_displacement.max(o.max_displacement);
        self.bad_ball = match (self.bad_ball, o.bad_ball) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        };
        self
    }
}

/// What the law of motion reads besides the block's own balls.
pub struct MotionParams<'a> {
    /// Local damping α, gravity, energy tracking.
    pub cfg: &'a EngineConfig,
    /// Timestep Δt [s].
    pub dt: f64,
    /// Positions at the last neighbour rebuild [m].
    pub reference: &'a [DVec3],
    /// Gravitational masses [kg].
    pub mass: &'a [f64],
    /// Inertial masses (density-scaled) [kg].
    pub inertial_mass: &'a [f64],
    /// Inertial moments of inertia (density-scaled) [kg·m²].
    pub inertial_inertia: &'a [f64],
    /// Fixity flags.
    pub fixity: &'a [u8],
    /// Applied forces [N].
    pub applied: &'a [DVec3],
    /// Prefetch the balls' records ahead in the lane paths (large models; see
    /// [`crate::contacts::StepParams::prefetch`]).
    pub prefetch: bool,
}

/// One block of balls, `base..base + state.0.len()`, moved in place.
pub struct MotionBlock<'a> {
    /// Index of the block's first ball.
    pub base: usize,
    /// x [m], v [m/s], ω [rad/s] of the block's balls: x(t), v(t − Δt/2), ω(t − Δt/2) on entry,
    /// x(t + Δt), v(t + Δt/2), ω(t + Δt/2) on return.
    pub state: (&'a mut [DVec3], &'a mut [DVec3], &'a mut [DVec3]),
    /// Block sums of the contact forces [N] on entry; the full sums on return.
    pub force: &'a mut [DVec3],
    /// Block sums of the contact moments [N·m] on entry; the full sums on return.
    pub moment: &'a mut [DVec3],
}

/// Steps (4) and (5) for one block: completes each ball's force sum with its cross contributions
/// (`cross(slot)`, see [`crate::blocks`], in ascending contact order), adds gravity and applied
/// forces, applies local damping and moves the balls one step.
pub fn integrate_block<'c>(
    b: MotionBlock,
    blocks: &Blocks,
    cross: impl Fn(u32) -> &'c CrossForce,
    p: &MotionParams,
) -> MotionReport {
    #[cfg(target_arch = "x86_64")]
    {
        if !p.cfg.track_energy && crate::blocks::eight_lanes() {
            // SAFETY: the processor has the instructions enabled for this call.
            return unsafe { integrate_block_avx512(b, blocks, cross, p) };
        }
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor has the instructions enabled for this call.
            let four = !p.cfg.track_energy && crate::blocks::four_lanes();
            return unsafe { integrate_block_avx2(b, blocks, cross, p, four) };
        }
    }
    integrate_body(b, blocks, cross, p)
}

/// [`integrate_block`] compiled for AVX2 (the same IEEE operations: no fused multiply–add);
/// with `four` (only for models that do not track energy), four balls at a time where none of
/// them is fixed.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn integrate_block_avx2<'c>(
    b: MotionBlock,
    blocks: &Blocks,
    cross: impl Fn(u32) -> &'c CrossForce,
    p: &MotionParams,
    four: bool,
) -> MotionReport {
    if !four {
        return integrate_body(b, blocks, cross, p);
    }
    // SAFETY: the processor has AVX2 (this function's own contract).
    integrate_lanes::<4>(b, blocks, cross, p, |g, o, gravity, alpha, dt| unsafe {
        crate::motion_lanes::move_four(g, o, gravity, alpha, dt)
    })
}

/// [`integrate_block`] for models that do not track energy, eight balls at a time where none of
/// them is fixed ([`crate::motion_lanes`]; bit-identical to the one-ball code).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn integrate_block_avx512<'c>(
    b: MotionBlock,
    blocks: &Blocks,
    cross: impl Fn(u32) -> &'c CrossForce,
    p: &MotionParams,
) -> MotionReport {
    // SAFETY: the processor has AVX-512F (this function's own contract).
    integrate_lanes::<8>(b, blocks, cross, p, |g, o, gravity, alpha, dt| unsafe {
        crate::motion_lanes::move_eight(g, o, gravity, alpha, dt)
    })
}

/// Puts the records of balls `i .. i + W` on their way to the cache, for the law of motion (`xs`,
/// `vs`, `ws` are the block's, from ball `base`). Only a hint: no effect on results.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn prefetch_motion<const W: usize>(
    base: usize,
    (xs, vs, ws): (&[DVec3], &[DVec3], &[DVec3]),
    p: &MotionParams,
    i: usize,
) {
    use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
    // The span of W balls in an array of `size`-byte records: a byte every 64 from its first (the
    // successive groups' spans tile the array, so every line is fetched).
    fn span<T>(v: &[T], j: usize, size: usize, w: usize) {
        if j + w <= v.len() {
            let q = v[j..].as_ptr().cast::<i8>();
            for off in (0..size * w).step_by(64) {
                // SAFETY: within the span, which lies in `v`; a prefetch only hints the cache.
                unsafe { _mm_prefetch::<_MM_HINT_T0>(q.add(off)) }
            }
        }
    }
    let k = i.saturating_sub(base);
    for v in [xs, vs, ws] {
        span(v, k, 24, W);
    }
    span(p.reference, i, 24, W);
    span(p.applied, i, 24, W);
    for v in [p.mass, p.inertial_mass, p.inertial_inertia] {
        span(v, i, 8, W);
    }
}

/// The law of motion of a block, `W` balls at a time by `move_w` where none of them is fixed, the
/// others one at a time; for models that do not track energy.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn integrate_lanes<'c, const W: usize>(
    b: MotionBlock,
    blocks: &Blocks,
    cross: impl Fn(u32) -> &'c CrossForce,
    p: &MotionParams,
    move_w: impl Fn(
        &crate::motion_lanes::BallGroup,
        &mut crate::motion_lanes::GroupState,
        [f64; 3],
        f64,
        f64,
    ) -> Option<f64>,
) -> MotionReport {
    use crate::motion_lanes::{BallGroup, GroupState};
    let (xs, vs, ws) = b.state;
    let (fs, ms) = (b.force, b.moment);
    let n = xs.len();
    for k in 0..n {
        add_cross(b.base + k, &mut fs[k], &mut ms[k], blocks, &cross);
    }
    let mut rep = MotionReport::default();
    let mut dmax2: f64 = 0.0;
    let g = p.cfg.gravity;
    let flat = |v: &[DVec3]| -> &[f64] {
        // SAFETY: `DVec3` is three `f64` without padding (`repr(C)`).
        unsafe { std::slice::from_raw_parts(v.as_ptr().cast::<f64>(), 3 * v.len()) }
    };
    let flat_mut = |v: &mut [DVec3]| -> &mut [f64] {
        // SAFETY: as above; the borrow is exclusive.
        unsafe { std::slice::from_raw_parts_mut(v.as_mut_ptr().cast::<f64>(), 3 * v.len()) }
    };
    const _: () = assert!(std::mem::size_of::<DVec3>() == 24);
    let mut k = 0;
    while k < n {
        let i = b.base + k;
        if p.prefetch {
            prefetch_motion::<W>(b.base, (xs, vs, ws), p, i + 4 * W);
        }
        let group = k + W <= n && p.fixity[i..i + W].iter().all(|&f| f == 0);
        if group {
            let at = |v: &[DVec3], from: usize| flat(&v[from..from + W]);
            let input = BallGroup {
                f: at(fs, k),
                m: at(ms, k),
                applied: at(p.applied, i),
                reference: at(p.reference, i),
                mass: &p.mass[i..i + W],
                im: &p.inertial_mass[i..i + W],
                ii: &p.inertial_inertia[i..i + W],
            };
            let mut state = GroupState {
                x: flat_mut(&mut xs[k..k + W]),
                v: flat_mut(&mut vs[k..k + W]),
                w: flat_mut(&mut ws[k..k + W]),
            };
            if let Some(d2) = move_w(&input, &mut state, g.to_array(), p.cfg.local_damping, p.dt) {
                dmax2 = dmax2.max(d2);
                k += W;
                continue;
            }
        }
        // One ball at a time: a fixed ball in the group, the last balls, or a state that is not
        // finite (the one-ball code finds the ball).
        let end = if group { k + W } else { k + 1 };
        for k in k..end {
            move_ball(
                k,
                b.base,
                (&mut *xs, &mut *vs, &mut *ws),
                fs[k],
                ms[k],
                p,
                &mut rep,
                &mut dmax2,
            );
        }
        k = end;
    }
    rep.max_displacement = dmax2.sqrt();
    rep
}

/// Adds ball `i`'s cross contributions, in ascending contact order, to its block sums `f`, `m`.
#[inline(always)]
fn add_cross<'c>(
    i: usize,
    f: &mut DVec3,
    m: &mut DVec3,
    blocks: &Blocks,
    cross: &impl Fn(u32) -> &'c CrossForce,
) {
    let (s0, s1) = (blocks.cross_b_start[i], blocks.cross_b_start[i + 1]);
    for &slot in &blocks.cross_list[s0 as usize..s1 as usize] {
        let c = cross(slot);
        *f += c.force;
        *m += c.torque;
    }
}

#[inline(always)]
fn integrate_body<'c>(
    b: MotionBlock,
    blocks: &Blocks,
    cross: impl Fn(u32) -> &'c CrossForce,
    p: &MotionParams,
) -> MotionReport {
    let (xs, vs, ws) = b.state;
    let (fs, ms) = (b.force, b.moment);
    let mut rep = MotionReport::default();
    let mut dmax2: f64 = 0.0;
    for k in 0..xs.len() {
        // (4) Sum of contact forces and moments: the block's own sum, then the cross
        // contributions in ascending contact order.
        add_cross(b.base + k, &mut fs[k], &mut ms[k], blocks, &cross);
        move_ball(
            k,
            b.base,
            (&mut *xs, &mut *vs, &mut *ws),
            fs[k],
            ms[k],
            p,
            &mut rep,
            &mut dmax2,
        );
    }
    rep.max_displacement = dmax2.sqrt();
    rep
}

/// (5) The law of motion of the block's ball `k` (model index `base + k`) under the full contact
/// force `f` and moment `m`, in place; reports into `rep`, the squared displacement into `dmax2`.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn move_ball(
    k: usize,
    base: usize,
    (xs, vs, ws): (&mut [DVec3], &mut [DVec3], &mut [DVec3]),
    f: DVec3,
    m: DVec3,
    p: &MotionParams,
    rep: &mut MotionReport,
    dmax2: &mut f64,
) {
    let alpha = p.cfg.local_damping;
    let g = p.cfg.gravity;
    let energy = p.cfg.track_energy;
    let dt = p.dt;
    let (im, ii) = (p.inertial_mass, p.inertial_inertia);
    let i = base + k;
    if p.fixity[i] & CLUMP_MEMBER != 0 {
        // Its clump moves it ([`crate::clump::move_clumps`]).
        return;
    }
    let body = p.mass[i] * g + p.applied[i];
    let ftot = f + body;
    let v0 = vs[k];
    let w0 = ws[k];
    let (v1, fw) = if p.fixity[i] & FIX_TRANSLATION != 0 {
        if energy {
            rep.boundary_work -= ftot.dot(v0) * dt;
        }
        (v0, DVec3::ZERO)
    } else {
        let fd = local_damping(ftot, v0, alpha);
        let v1 = v0 + fd * (dt / im[i]);
        (v1, fd - ftot)
    };
    let (w1, mw) = if p.fixity[i] & FIX_ROTATION != 0 {
        if energy {
            rep.boundary_work -= m.dot(w0) * dt;
        }
        (w0, DVec3::ZERO)
    } else {
        let md = local_damping(m, w0, alpha);
        let w1 = w0 + md * (dt / ii[i]);
        (w1, md - m)
    };
    let x1 = xs[k] + v1 * dt;
    if !(v1.is_finite() && w1.is_finite() && x1.is_finite()) && rep.bad_ball.is_none() {
        rep.bad_ball = Some(i);
    }
    if energy {
        let vm = 0.5 * (v0 + v1);
        let wm = 0.5 * (w0 + w1);
        rep.kinetic += 0.5 * im[i] * vm.length_squared() + 0.5 * ii[i] * wm.length_squared();
        rep.damping -= (fw.dot(vm) + mw.dot(wm)) * dt;
        rep.body_work += body.dot(vm) * dt;
    }
    vs[k] = v1;
    ws[k] = w1;
    xs[k] = x1;
    *dmax2 = dmax2.max(x1.distance_squared(p.reference[i]));
}
