//! Eight lanes in one AVX-512 register (`Z8`). Every operation is `#[inline(always)]` and only
//! ever reached from code compiled with `avx512f` enabled, run on a processor that has it. Each
//! operation is the IEEE operation of the one-contact code applied lane by lane (no fused
//! multiply–add), so results are bit-identical.

use crate::lanes::{Lanes, Real};
use crate::lanes_avx2::transpose;
use std::arch::x86_64::*;
use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

/// Eight f64 lanes. `G`: load several values of the lanes' rows with the gather instruction
/// (`true`), or with one load a lane (`false`: faster where gathers are slow, as on AMD's
/// processors; [`crate::blocks::gathers_are_quick`]). The values are the same either way.
#[derive(Debug, Clone, Copy)]
pub struct Z8<const G: bool = true>(pub __m512d);

/// Eight flags.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct K8(pub __mmask8);

macro_rules! binop {
    ($tr:ident, $f:ident, $intr:ident) => {
        impl<const G: bool> $tr for Z8<G> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                // SAFETY: see the module doc.
                Self(unsafe { $intr(self.0, o.0) })
            }
        }
    };
}
binop!(Add, add, _mm512_add_pd);
binop!(Sub, sub, _mm512_sub_pd);
binop!(Mul, mul, _mm512_mul_pd);
binop!(Div, div, _mm512_div_pd);

impl<const G: bool> Neg for Z8<G> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        // SAFETY: see the module doc. Flips the sign bit (−0 ↔ +0 as scalar negation).
        Self(unsafe {
            _mm512_castsi512_pd(_mm512_xor_si512(
                _mm512_castpd_si512(self.0),
                _mm512_set1_epi64(i64::MIN),
            ))
        })
    }
}

impl BitAnd for K8 {
    type Output = K8;
    #[inline(always)]
    fn bitand(self, o: K8) -> K8 {
        K8(self.0 & o.0)
    }
}
impl BitOr for K8 {
    type Output = K8;
    #[inline(always)]
    fn bitor(self, o: K8) -> K8 {
        K8(self.0 | o.0)
    }
}
impl Not for K8 {
    type Output = K8;
    #[inline(always)]
    fn not(self) -> K8 {
        K8(!self.0)
    }
}

macro_rules! cmp {
    ($f:ident, $pred:ident) => {
        #[inline(always)]
        fn $f(self, o: Self) -> K8 {
            // SAFETY: see the module doc. Ordered predicates: NaN compares false, as in Rust.
            K8(unsafe { _mm512_cmp_pd_mask::<$pred>(self.0, o.0) })
        }
    };
}

impl<const G: bool> Real for Z8<G> {
    type Mask = K8;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        // SAFETY: see the module doc.
        Self(unsafe { _mm512_set1_pd(v) })
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        // SAFETY: see the module doc.
        Self(unsafe { _mm512_sqrt_pd(self.0) })
    }
    #[inline(always)]
    fn abs(self) -> Self {
        // SAFETY: see the module doc.
        Self(unsafe { _mm512_abs_pd(self.0) })
    }
    cmp!(lt, _CMP_LT_OQ);
    cmp!(le, _CMP_LE_OQ);
    cmp!(gt, _CMP_GT_OQ);
    cmp!(eq, _CMP_EQ_OQ);
    #[inline(always)]
    fn select(m: K8, a: Self, b: Self) -> Self {
        // SAFETY: see the module doc. Lanes whose bit is set come from `a`.
        Self(unsafe { _mm512_mask_blend_pd(m.0, b.0, a.0) })
    }
    #[inline(always)]
    fn any(m: K8) -> bool {
        m.0 != 0
    }
    #[inline(always)]
    fn small_sin_cos(self) -> (Self, Self) {
        crate::lanes::lanes_sin_cos(self)
    }
}

impl<const G: bool> Lanes for Z8<G> {
    const N: usize = 8;
    #[inline(always)]
    fn from_fn(f: impl Fn(usize) -> f64) -> Self {
        // SAFETY: see the module doc.
        Self(unsafe { _mm512_setr_pd(f(0), f(1), f(2), f(3), f(4), f(5), f(6), f(7)) })
    }
    #[inline(always)]
    fn mask_from_fn(f: impl Fn(usize) -> bool) -> K8 {
        let mut m = 0u8;
        for l in 0..8 {
            m |= u8::from(f(l)) << l;
        }
        K8(m)
    }
    #[inline(always)]
    fn get(self, l: usize) -> f64 {
        let mut a = [0.0; 8];
        self.write(&mut a);
        a[l]
    }
    #[inline(always)]
    fn mask_get(m: K8, l: usize) -> bool {
        m.0 >> l & 1 != 0
    }
    #[inline(always)]
    fn load(a: &[f64]) -> Self {
        assert!(a.len() >= 8);
        // SAFETY: see the module doc; `a` holds eight f64 (checked).
        Self(unsafe { _mm512_loadu_pd(a.as_ptr()) })
    }
    #[inline(always)]
    fn write(self, out: &mut [f64; 8]) {
        // SAFETY: see the module doc; `out` holds eight f64.
        unsafe { _mm512_storeu_pd(out.as_mut_ptr(), self.0) }
    }
    #[inline(always)]
    unsafe fn gather(base: *const f64, idx: &[i32; 8]) -> Self {
        // SAFETY: the caller's contract, and the module doc.
        unsafe {
            if G {
                let i = _mm256_loadu_si256(idx.as_ptr() as *const __m256i);
                Self(_mm512_i32gather_pd::<8>(i, base))
            } else {
                let at = |l: usize| *base.offset(idx[l] as isize);
                Self(_mm512_setr_pd(
                    at(0),
                    at(1),
                    at(2),
                    at(3),
                    at(4),
                    at(5),
                    at(6),
                    at(7),
                ))
            }
        }
    }
    #[inline(always)]
    unsafe fn gather3(base: *const f64, idx: &[i32; 8]) -> [Self; 3] {
        // SAFETY: the caller's contract (three f64 from each `base + idx[l]`), and the module
        // doc. Without gathers: x and y as one 128-bit load a lane, z alone.
        unsafe {
            if G {
                return [
                    Self::gather(base, idx),
                    Self::gather(base.add(1), idx),
                    Self::gather(base.add(2), idx),
                ];
            }
            let at = |l: usize| base.offset(idx[l] as isize);
            let p: [__m128d; 8] = std::array::from_fn(|l| _mm_loadu_pd(at(l)));
            let four = |q: [__m128d; 4]| {
                let z = _mm512_castpd128_pd512(q[0]);
                let z = _mm512_insertf64x2::<1>(z, q[1]);
                let z = _mm512_insertf64x2::<2>(z, q[2]);
                _mm512_insertf64x2::<3>(z, q[3])
            };
            let x = four(std::array::from_fn(|i| {
                _mm_unpacklo_pd(p[2 * i], p[2 * i + 1])
            }));
            let y = four(std::array::from_fn(|i| {
                _mm_unpackhi_pd(p[2 * i], p[2 * i + 1])
            }));
            let z = Self::from_fn(|l| *at(l).add(2));
            [Self(x), Self(y), z]
        }
    }
    const ROWS: bool = !G;
    #[inline(always)]
    unsafe fn gather_rows(base: *const f64, idx: &[i32; 8]) -> [Self; 4] {
        // SAFETY: the caller's contract (four f64 from each `base + idx[l]`), and the module doc.
        unsafe {
            if G {
                return std::array::from_fn(|j| Self::gather(base.add(j), idx));
            }
            let row = |l: usize| _mm256_loadu_pd(base.offset(idx[l] as isize));
            let lo = transpose([row(0), row(1), row(2), row(3)]);
            let hi = transpose([row(4), row(5), row(6), row(7)]);
            std::array::from_fn(|j| {
                Self(_mm512_insertf64x4::<1>(
                    _mm512_castpd256_pd512(lo[j]),
                    hi[j],
                ))
            })
        }
    }
    #[inline(always)]
    fn rows(cols: [Self; 4], out: &mut [[f64; 4]; 8]) {
        // SAFETY: see the module doc; each `out[l]` holds four f64.
        unsafe {
            let lo = transpose(cols.map(|c| _mm512_castpd512_pd256(c.0)));
            let hi = transpose(cols.map(|c| _mm512_extractf64x4_pd::<1>(c.0)));
            for l in 0..4 {
                _mm256_storeu_pd(out[l].as_mut_ptr(), lo[l]);
                _mm256_storeu_pd(out[l + 4].as_mut_ptr(), hi[l]);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The loads without gathers give the gathers' lanes: columns of rows of three and four, and
    /// rows back from columns.
    #[test]
    fn loads_match_gathers() {
        if !std::arch::is_x86_feature_detected!("avx512f")
            || !std::arch::is_x86_feature_detected!("avx512dq")
        {
            return;
        }
        #[target_feature(enable = "avx512f,avx512vl,avx512dq")]
        fn check() {
            let data: Vec<f64> = (0..64).map(|i| i as f64 * 1.5 - 7.0).collect();
            let idx = [40, 0, 12, 3, 57, 21, 9, 30];
            let bits = |z: &[Z8<true>], w: &[Z8<false>]| {
                for (a, b) in z.iter().zip(w) {
                    for l in 0..8 {
                        assert_eq!(a.get(l).to_bits(), b.get(l).to_bits(), "lane {l}");
                    }
                }
            };
            // SAFETY: every index + 3 lies within `data`.
            unsafe {
                let p = data.as_ptr();
                bits(
                    &[Z8::<true>::gather(p, &idx)],
                    &[Z8::<false>::gather(p, &idx)],
                );
                bits(
                    &Z8::<true>::gather3(p, &idx),
                    &Z8::<false>::gather3(p, &idx),
                );
                let rows = Z8::<false>::gather_rows(p, &idx);
                bits(&Z8::<true>::gather_rows(p, &idx), &rows);
                let mut out = [[0.0; 4]; 8];
                Z8::<false>::rows(rows, &mut out);
                for (l, row) in out.iter().enumerate() {
                    let i = idx[l] as usize;
                    assert_eq!(row, &[data[i], data[i + 1], data[i + 2], data[i + 3]]);
                }
            }
        }
        // SAFETY: the processor has AVX-512F and DQ (checked above; VL comes with them on every
        // processor that has both).
        unsafe { check() }
    }
}
