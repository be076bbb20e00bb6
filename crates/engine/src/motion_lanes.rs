//! Step (5) of the cycle, eight balls at a time (AVX-512) or four (AVX2): the law of motion of
//! [`crate::motion`] evaluated on the ball arrays as they lie in memory.
//!
//! The positions, velocities, forces … of eight consecutive balls are 24 consecutive `f64`
//! (x, y, z of each ball in turn), three 8-lane registers. Every step of the law of motion is
//! component by component (local damping too: physics.md §1.2, F_i − α|F_i| sign(v_i)), so it runs
//! on those registers as they are; the per-ball numbers (Δt/m, Δt/I, m) are spread to their three
//! components by a permutation. Each lane does the same IEEE operations in the same order as the
//! one-ball code, so the results are bit-identical to it. Groups with a fixed ball, and models
//! that track energy, take the one-ball code; so does a group whose new state is not finite (to
//! report the ball).

#[cfg(target_arch = "x86_64")]
use std::arch::x86_64::*;

/// The groups' inputs (eight or four balls): slices of the block's balls (`k0..`), whole-model
/// arrays from `i0 = base + k0`.
pub(crate) struct BallGroup<'a> {
    /// Full contact force and moment sums [N], [N·m] (3 per ball).
    pub f: &'a [f64],
    pub m: &'a [f64],
    /// Applied forces [N] and positions at the last rebuild [m] (3 per ball).
    pub applied: &'a [f64],
    pub reference: &'a [f64],
    /// Gravitational mass [kg], inertial mass [kg], inertial moment of inertia [kg·m²].
    pub mass: &'a [f64],
    pub im: &'a [f64],
    pub ii: &'a [f64],
}

/// x [m], v [m/s], ω [rad/s] of the group's balls as flat `f64` (3 per ball): x(t), v(t − Δt/2),
/// ω(t − Δt/2) on entry, x(t + Δt), v(t + Δt/2), ω(t + Δt/2) once moved.
pub(crate) struct GroupState<'a> {
    pub x: &'a mut [f64],
    pub v: &'a mut [f64],
    pub w: &'a mut [f64],
}

/// Moves eight balls one step in place; returns the largest squared displacement since the last
/// rebuild [m²], or `None` (nothing written) when some new value is not finite.
///
/// # Safety
/// The processor must have AVX-512F (every slice is checked to hold eight balls).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
#[inline]
pub(crate) unsafe fn move_eight(
    g: &BallGroup,
    o: &mut GroupState,
    gravity: [f64; 3],
    alpha: f64,
    dt: f64,
) -> Option<f64> {
    assert!(o.x.len() >= 24 && o.v.len() >= 24 && o.w.len() >= 24);
    assert!(g.f.len() >= 24 && g.m.len() >= 24 && g.applied.len() >= 24);
    assert!(g.reference.len() >= 24 && g.mass.len() >= 8 && g.im.len() >= 8 && g.ii.len() >= 8);
    let load3 = |s: &[f64]| {
        let p = s.as_ptr();
        [
            _mm512_loadu_pd(p),
            _mm512_loadu_pd(p.add(8)),
            _mm512_loadu_pd(p.add(16)),
        ]
    };
    // Ball l's number to the lanes of its x, y, z: lanes 0-7 hold balls 0,0,0,1,1,1,2,2; …
    let spread = |s: __m512d| {
        [
            _mm512_permutexvar_pd(_mm512_setr_epi64(0, 0, 0, 1, 1, 1, 2, 2), s),
            _mm512_permutexvar_pd(_mm512_setr_epi64(2, 3, 3, 3, 4, 4, 4, 5), s),
            _mm512_permutexvar_pd(_mm512_setr_epi64(5, 5, 6, 6, 6, 7, 7, 7), s),
        ]
    };
    let [gx, gy, gz] = gravity;
    let gv = [
        _mm512_setr_pd(gx, gy, gz, gx, gy, gz, gx, gy),
        _mm512_setr_pd(gz, gx, gy, gz, gx, gy, gz, gx),
        _mm512_setr_pd(gy, gz, gx, gy, gz, gx, gy, gz),
    ];
    let dtv = _mm512_set1_pd(dt);
    let av = _mm512_set1_pd(alpha);
    let zero = _mm512_setzero_pd();
    let one = _mm512_set1_pd(1.0);
    // F − α|F| sign(v), sign(0) = 0, as `local_damping`.
    let damp = |f: __m512d, v: __m512d| {
        let pos = _mm512_maskz_mov_pd(_mm512_cmp_pd_mask::<_CMP_GT_OQ>(v, zero), one);
        let neg = _mm512_maskz_mov_pd(_mm512_cmp_pd_mask::<_CMP_LT_OQ>(v, zero), one);
        let sign = _mm512_sub_pd(pos, neg);
        _mm512_sub_pd(f, _mm512_mul_pd(_mm512_mul_pd(av, _mm512_abs_pd(f)), sign))
    };
    let mass = spread(_mm512_loadu_pd(g.mass.as_ptr()));
    let step_v = spread(_mm512_div_pd(dtv, _mm512_loadu_pd(g.im.as_ptr())));
    let step_w = spread(_mm512_div_pd(dtv, _mm512_loadu_pd(g.ii.as_ptr())));
    let (x0, v0, w0) = (load3(o.x), load3(o.v), load3(o.w));
    let (f, m, applied) = (load3(g.f), load3(g.m), load3(g.applied));
    let reference = load3(g.reference);
    let mut x1 = [zero; 3];
    let mut v1 = [zero; 3];
    let mut w1 = [zero; 3];
    let mut d2 = [zero; 3];
    let mut finite = true;
    for j in 0..3 {
        let body = _mm512_add_pd(_mm512_mul_pd(mass[j], gv[j]), applied[j]);
        let ftot = _mm512_add_pd(f[j], body);
        v1[j] = _mm512_add_pd(v0[j], _mm512_mul_pd(damp(ftot, v0[j]), step_v[j]));
        w1[j] = _mm512_add_pd(w0[j], _mm512_mul_pd(damp(m[j], w0[j]), step_w[j]));
        x1[j] = _mm512_add_pd(x0[j], _mm512_mul_pd(v1[j], dtv));
        for y in [v1[j], w1[j], x1[j]] {
            // y − y is 0 exactly when y is finite.
            finite &= _mm512_cmp_pd_mask::<_CMP_EQ_OQ>(_mm512_sub_pd(y, y), zero) == 0xff;
        }
        let d = _mm512_sub_pd(x1[j], reference[j]);
        d2[j] = _mm512_mul_pd(d, d);
    }
    if !finite {
        return None;
    }
    let store3 = |s: &mut [f64], r: [__m512d; 3]| {
        let p = s.as_mut_ptr();
        _mm512_storeu_pd(p, r[0]);
        _mm512_storeu_pd(p.add(8), r[1]);
        _mm512_storeu_pd(p.add(16), r[2]);
    };
    store3(o.x, x1);
    store3(o.v, v1);
    store3(o.w, w1);
    // |x − x_ref|² of each ball as (dx² + dy²) + dz², as `distance_squared`: the components of the
    // eight balls gathered into one register each.
    let dx = deinterleave(d2, 0);
    let dy = deinterleave(d2, 1);
    let dz = deinterleave(d2, 2);
    let r2 = _mm512_add_pd(_mm512_add_pd(dx, dy), dz);
    Some(_mm512_reduce_max_pd(r2))
}

/// Component `c` (0 = x, 1 = y, 2 = z) of the eight balls whose components fill `r` in turn.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
#[inline]
unsafe fn deinterleave(r: [__m512d; 3], c: usize) -> __m512d {
    // Ball l's component lies at flat position p = c + 3l: in r[0] or r[1] while p < 16 (first
    // permutation), else in r[2] at p − 16 (second permutation, which keeps the other lanes).
    let mut lo = [0i64; 8];
    let mut hi = [0i64; 8];
    for l in 0..8 {
        let p = (c + 3 * l) as i64;
        (lo[l], hi[l]) = if p < 16 {
            (p, l as i64)
        } else {
            (0, 8 + p - 16)
        };
    }
    let first = _mm512_permutex2var_pd(r[0], _mm512_loadu_si512(lo.as_ptr().cast()), r[1]);
    _mm512_permutex2var_pd(first, _mm512_loadu_si512(hi.as_ptr().cast()), r[2])
}

/// [`move_eight`] for four balls (12 `f64`, three 4-lane registers), on processors with AVX2
/// but no AVX-512: the same IEEE operations in the same order.
///
/// # Safety
/// The processor must have AVX2 (every slice is checked to hold four balls).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
pub(crate) unsafe fn move_four(
    g: &BallGroup,
    o: &mut GroupState,
    gravity: [f64; 3],
    alpha: f64,
    dt: f64,
) -> Option<f64> {
    assert!(o.x.len() >= 12 && o.v.len() >= 12 && o.w.len() >= 12);
    assert!(g.f.len() >= 12 && g.m.len() >= 12 && g.applied.len() >= 12);
    assert!(g.reference.len() >= 12 && g.mass.len() >= 4 && g.im.len() >= 4 && g.ii.len() >= 4);
    let load3 = |s: &[f64]| {
        let p = s.as_ptr();
        [
            _mm256_loadu_pd(p),
            _mm256_loadu_pd(p.add(4)),
            _mm256_loadu_pd(p.add(8)),
        ]
    };
    // Ball l's number to the lanes of its x, y, z: balls 0,0,0,1 | 1,1,2,2 | 2,3,3,3.
    let spread = |s: __m256d| {
        [
            _mm256_permute4x64_pd::<0b01_00_00_00>(s),
            _mm256_permute4x64_pd::<0b10_10_01_01>(s),
            _mm256_permute4x64_pd::<0b11_11_11_10>(s),
        ]
    };
    let [gx, gy, gz] = gravity;
    let gv = [
        _mm256_setr_pd(gx, gy, gz, gx),
        _mm256_setr_pd(gy, gz, gx, gy),
        _mm256_setr_pd(gz, gx, gy, gz),
    ];
    let dtv = _mm256_set1_pd(dt);
    let av = _mm256_set1_pd(alpha);
    let zero = _mm256_setzero_pd();
    let one = _mm256_set1_pd(1.0);
    let sign_bit = _mm256_set1_pd(-0.0);
    // F − α|F| sign(v), sign(0) = 0, as `local_damping`.
    let damp = |f: __m256d, v: __m256d| {
        let pos = _mm256_and_pd(_mm256_cmp_pd::<_CMP_GT_OQ>(v, zero), one);
        let neg = _mm256_and_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(v, zero), one);
        let sign = _mm256_sub_pd(pos, neg);
        let abs = _mm256_andnot_pd(sign_bit, f);
        _mm256_sub_pd(f, _mm256_mul_pd(_mm256_mul_pd(av, abs), sign))
    };
    let mass = spread(_mm256_loadu_pd(g.mass.as_ptr()));
    let step_v = spread(_mm256_div_pd(dtv, _mm256_loadu_pd(g.im.as_ptr())));
    let step_w = spread(_mm256_div_pd(dtv, _mm256_loadu_pd(g.ii.as_ptr())));
    let (x0, v0, w0) = (load3(o.x), load3(o.v), load3(o.w));
    let (f, m, applied) = (load3(g.f), load3(g.m), load3(g.applied));
    let reference = load3(g.reference);
    let mut x1 = [zero; 3];
    let mut v1 = [zero; 3];
    let mut w1 = [zero; 3];
    let mut d2 = [0.0; 12];
    let mut finite = true;
    for j in 0..3 {
        let body = _mm256_add_pd(_mm256_mul_pd(mass[j], gv[j]), applied[j]);
        let ftot = _mm256_add_pd(f[j], body);
        v1[j] = _mm256_add_pd(v0[j], _mm256_mul_pd(damp(ftot, v0[j]), step_v[j]));
        w1[j] = _mm256_add_pd(w0[j], _mm256_mul_pd(damp(m[j], w0[j]), step_w[j]));
        x1[j] = _mm256_add_pd(x0[j], _mm256_mul_pd(v1[j], dtv));
        for y in [v1[j], w1[j], x1[j]] {
            // y − y is 0 exactly when y is finite.
            let ok = _mm256_cmp_pd::<_CMP_EQ_OQ>(_mm256_sub_pd(y, y), zero);
            finite &= _mm256_movemask_pd(ok) == 0xf;
        }
        let d = _mm256_sub_pd(x1[j], reference[j]);
        _mm256_storeu_pd(d2.as_mut_ptr().add(4 * j), _mm256_mul_pd(d, d));
    }
    if !finite {
        return None;
    }
    let store3 = |s: &mut [f64], r: [__m256d; 3]| {
        let p = s.as_mut_ptr();
        _mm256_storeu_pd(p, r[0]);
        _mm256_storeu_pd(p.add(4), r[1]);
        _mm256_storeu_pd(p.add(8), r[2]);
    };
    store3(o.x, x1);
    store3(o.v, v1);
    store3(o.w, w1);
    // |x − x_ref|² of each ball as (dx² + dy²) + dz², as `distance_squared`.
    let mut r2: f64 = 0.0;
    for l in 0..4 {
        r2 = r2.max(d2[3 * l] + d2[3 * l + 1] + d2[3 * l + 2]);
    }
    Some(r2)
}
