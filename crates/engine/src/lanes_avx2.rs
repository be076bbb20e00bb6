//! Four lanes in one AVX2 register (`Y4`), for processors without AVX-512. Every operation is
//! `#[inline(always)]` and only ever reached from code compiled with `avx2` enabled, run on a
//! processor that has it. As for [`crate::lanes::Z8`], each operation is the IEEE operation of
//! the one-contact code applied lane by lane (no fused multiply–add), so results are bit-identical.

use crate::lanes::{Lanes, Real};
use std::arch::x86_64::*;
use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

/// Four f64 lanes.
#[derive(Debug, Clone, Copy)]
pub struct Y4(pub __m256d);

/// Four flags: every bit of a lane set (true) or clear (false).
#[derive(Debug, Clone, Copy)]
pub struct M4(pub __m256d);

macro_rules! binop {
    ($tr:ident, $f:ident, $intr:ident) => {
        impl $tr for Y4 {
            type Output = Y4;
            #[inline(always)]
            fn $f(self, o: Y4) -> Y4 {
                // SAFETY: see the module doc.
                Y4(unsafe { $intr(self.0, o.0) })
            }
        }
    };
}
binop!(Add, add, _mm256_add_pd);
binop!(Sub, sub, _mm256_sub_pd);
binop!(Mul, mul, _mm256_mul_pd);
binop!(Div, div, _mm256_div_pd);

/// The sign bit of every lane.
#[inline(always)]
fn sign_bits() -> __m256d {
    // SAFETY: see the module doc.
    unsafe { _mm256_castsi256_pd(_mm256_set1_epi64x(i64::MIN)) }
}

impl Neg for Y4 {
    type Output = Y4;
    #[inline(always)]
    fn neg(self) -> Y4 {
        // SAFETY: see the module doc. Flips the sign bit (−0 ↔ +0 as scalar negation).
        Y4(unsafe { _mm256_xor_pd(self.0, sign_bits()) })
    }
}

macro_rules! maskop {
    ($tr:ident, $f:ident, $intr:ident) => {
        impl $tr for M4 {
            type Output = M4;
            #[inline(always)]
            fn $f(self, o: M4) -> M4 {
                // SAFETY: see the module doc.
                M4(unsafe { $intr(self.0, o.0) })
            }
        }
    };
}
maskop!(BitAnd, bitand, _mm256_and_pd);
maskop!(BitOr, bitor, _mm256_or_pd);

impl Not for M4 {
    type Output = M4;
    #[inline(always)]
    fn not(self) -> M4 {
        // SAFETY: see the module doc.
        M4(unsafe { _mm256_xor_pd(self.0, _mm256_castsi256_pd(_mm256_set1_epi64x(-1))) })
    }
}

macro_rules! cmp {
    ($f:ident, $pred:ident) => {
        #[inline(always)]
        fn $f(self, o: Y4) -> M4 {
            // SAFETY: see the module doc. Ordered predicates: NaN compares false, as in Rust.
            M4(unsafe { _mm256_cmp_pd::<$pred>(self.0, o.0) })
        }
    };
}

impl Real for Y4 {
    type Mask = M4;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        // SAFETY: see the module doc.
        Y4(unsafe { _mm256_set1_pd(v) })
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        // SAFETY: see the module doc.
        Y4(unsafe { _mm256_sqrt_pd(self.0) })
    }
    #[inline(always)]
    fn abs(self) -> Self {
        // SAFETY: see the module doc. Clears the sign bit.
        Y4(unsafe { _mm256_andnot_pd(sign_bits(), self.0) })
    }
    cmp!(lt, _CMP_LT_OQ);
    cmp!(le, _CMP_LE_OQ);
    cmp!(gt, _CMP_GT_OQ);
    cmp!(eq, _CMP_EQ_OQ);
    #[inline(always)]
    fn select(m: M4, a: Self, b: Self) -> Self {
        // SAFETY: see the module doc. Lanes whose flag is set come from `a`.
        Y4(unsafe { _mm256_blendv_pd(b.0, a.0, m.0) })
    }
    #[inline(always)]
    fn any(m: M4) -> bool {
        // SAFETY: see the module doc.
        unsafe { _mm256_movemask_pd(m.0) != 0 }
    }
    #[inline(always)]
    fn small_sin_cos(self) -> (Self, Self) {
        crate::lanes::lanes_sin_cos(self)
    }
}

impl Lanes for Y4 {
    const N: usize = 4;
    #[inline(always)]
    fn from_fn(f: impl Fn(usize) -> f64) -> Self {
        // SAFETY: see the module doc.
        Y4(unsafe { _mm256_setr_pd(f(0), f(1), f(2), f(3)) })
    }
    #[inline(always)]
    fn mask_from_fn(f: impl Fn(usize) -> bool) -> M4 {
        let m = |l| -i64::from(f(l));
        // SAFETY: see the module doc.
        M4(unsafe { _mm256_castsi256_pd(_mm256_setr_epi64x(m(0), m(1), m(2), m(3))) })
    }
    #[inline(always)]
    fn get(self, l: usize) -> f64 {
        let mut a = [0.0; 8];
        self.write(&mut a);
        a[l]
    }
    #[inline(always)]
    fn mask_get(m: M4, l: usize) -> bool {
        // SAFETY: see the module doc.
        unsafe { _mm256_movemask_pd(m.0) >> l & 1 != 0 }
    }
    #[inline(always)]
    fn load(a: &[f64]) -> Self {
        assert!(a.len() >= 4);
        // SAFETY: see the module doc; `a` holds four f64 (checked).
        Y4(unsafe { _mm256_loadu_pd(a.as_ptr()) })
    }
    #[inline(always)]
    fn write(self, out: &mut [f64; 8]) {
        // SAFETY: see the module doc; `out` holds at least four f64.
        unsafe { _mm256_storeu_pd(out.as_mut_ptr(), self.0) }
    }
    #[inline(always)]
    unsafe fn gather(base: *const f64, idx: &[i32; 8]) -> Self {
        // SAFETY: the caller's contract, and the module doc.
        // Four loads rather than the gather instruction: faster on processors whose gather
        // is microcoded (AMD Zen 3: BENCHMARKS.md).
        unsafe {
            let at = |l: usize| *base.offset(idx[l] as isize);
            Y4(_mm256_setr_pd(at(0), at(1), at(2), at(3)))
        }
    }
    #[inline(always)]
    unsafe fn gather3(base: *const f64, idx: &[i32; 8]) -> [Self; 3] {
        // SAFETY: the caller's contract (three f64 from each `base + idx[l]`), and the module
        // doc. x and y as one 128-bit load a lane, z alone.
        unsafe {
            let at = |l: usize| base.offset(idx[l] as isize);
            let xy = |l: usize| _mm_loadu_pd(at(l));
            let (a, b, c, d) = (xy(0), xy(1), xy(2), xy(3));
            let pair = |lo: __m128d, hi: __m128d| {
                _mm256_insertf128_pd::<1>(_mm256_castpd128_pd256(lo), hi)
            };
            let x = pair(_mm_unpacklo_pd(a, b), _mm_unpacklo_pd(c, d));
            let y = pair(_mm_unpackhi_pd(a, b), _mm_unpackhi_pd(c, d));
            let z = _mm256_setr_pd(*at(0).add(2), *at(1).add(2), *at(2).add(2), *at(3).add(2));
            [Y4(x), Y4(y), Y4(z)]
        }
    }
    const ROWS: bool = true;
    #[inline(always)]
    unsafe fn gather_rows(base: *const f64, idx: &[i32; 8]) -> [Self; 4] {
        // SAFETY: the caller's contract (four f64 from each `base + idx[l]`), and the module doc.
        unsafe {
            let row = |l: usize| _mm256_loadu_pd(base.offset(idx[l] as isize));
            transpose([row(0), row(1), row(2), row(3)]).map(Y4)
        }
    }
    #[inline(always)]
    fn rows(cols: [Self; 4], out: &mut [[f64; 4]; 8]) {
        let r = transpose(cols.map(|c| c.0));
        for (l, r) in r.into_iter().enumerate() {
            // SAFETY: see the module doc; `out[l]` holds four f64.
            unsafe { _mm256_storeu_pd(out[l].as_mut_ptr(), r) }
        }
    }
}

/// The 4 × 4 transpose: lane j of result l is lane l of `m[j]`.
#[inline(always)]
pub(crate) fn transpose(m: [__m256d; 4]) -> [__m256d; 4] {
    // SAFETY: see the module doc.
    unsafe {
        let t0 = _mm256_unpacklo_pd(m[0], m[1]); // m0[0] m1[0] m0[2] m1[2]
        let t1 = _mm256_unpackhi_pd(m[0], m[1]); // m0[1] m1[1] m0[3] m1[3]
        let t2 = _mm256_unpacklo_pd(m[2], m[3]);
        let t3 = _mm256_unpackhi_pd(m[2], m[3]);
        [
            _mm256_permute2f128_pd::<0x20>(t0, t2),
            _mm256_permute2f128_pd::<0x20>(t1, t3),
            _mm256_permute2f128_pd::<0x31>(t0, t2),
            _mm256_permute2f128_pd::<0x31>(t1, t3),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn four_lanes_match_one_bit_for_bit() {
        if !std::arch::is_x86_feature_detected!("avx2") {
            return;
        }
        #[target_feature(enable = "avx2")]
        fn check() {
            for (a, b) in [
                ([0.3, -1.7, 2.5e-9, 4.0], [1.1, 2.2, -3.3e-7, 0.5]),
                ([-0.0, 1e300, 7.25, -3.5], [2.0, 1e-300, -7.25, 9.0]),
            ] {
                let (ya, yb) = (Y4::from_fn(|l| a[l]), Y4::from_fn(|l| b[l]));
                let y = (ya * yb + ya) / (yb - ya).abs().sqrt();
                let yn = -ya;
                let ys = Y4::select(ya.lt(yb) | ya.eq(yb), ya, yb);
                let yg = Y4::select(!ya.gt(yb) & ya.le(yb), yb, ya);
                for l in 0..4 {
                    let s = (a[l] * b[l] + a[l]) / (b[l] - a[l]).abs().sqrt();
                    assert_eq!(y.get(l).to_bits(), s.to_bits(), "lane {l}");
                    assert_eq!(yn.get(l).to_bits(), (-a[l]).to_bits());
                    assert_eq!(ys.get(l).to_bits(), a[l].min(b[l]).to_bits());
                    assert_eq!(yg.get(l).to_bits(), a[l].max(b[l]).to_bits());
                }
            }
            let t = [1e-3, 0.2, -5e-3, -1.0];
            let (s4, c4) = Y4::from_fn(|l| t[l]).small_sin_cos();
            let m = Y4::mask_from_fn(|l| l % 2 == 1);
            for (l, t) in t.iter().enumerate() {
                let (s, c) = t.small_sin_cos();
                assert_eq!(
                    (s4.get(l).to_bits(), c4.get(l).to_bits()),
                    (s.to_bits(), c.to_bits())
                );
                assert_eq!(Y4::mask_get(m, l), l % 2 == 1);
            }
            let data: Vec<f64> = (0..40).map(|k| k as f64 * 0.5).collect();
            // SAFETY: every index addresses `data`.
            let g = unsafe { Y4::gather(data.as_ptr(), &[3, 0, 39, 17, 0, 0, 0, 0]) };
            assert_eq!(
                [g.get(0), g.get(1), g.get(2), g.get(3)],
                [1.5, 0.0, 19.5, 8.5]
            );
            // Rows of four, in and out, against the column-by-column default.
            let idx = [8, 0, 36, 17, 0, 0, 0, 0];
            // SAFETY: every row of four lies in `data`.
            let cols = unsafe { Y4::gather_rows(data.as_ptr(), &idx) };
            for (j, c) in cols.iter().enumerate() {
                for (l, &i) in idx.iter().enumerate().take(4) {
                    assert_eq!(c.get(l), data[i as usize + j]);
                }
            }
            // SAFETY: every row of three lies in `data`.
            let three = unsafe { Y4::gather3(data.as_ptr(), &idx) };
            for (j, c) in three.iter().enumerate() {
                for (l, &i) in idx.iter().enumerate().take(4) {
                    assert_eq!(c.get(l), data[i as usize + j]);
                }
            }
            let mut rows = [[0.0; 4]; 8];
            Y4::rows(cols, &mut rows);
            for (l, &i) in idx.iter().enumerate().take(4) {
                let i = i as usize;
                assert_eq!(rows[l], [data[i], data[i + 1], data[i + 2], data[i + 3]]);
            }
        }
        // SAFETY: the processor has AVX2 (checked above).
        unsafe { check() }
    }
}
