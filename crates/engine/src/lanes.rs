//! Lane types for the contact laws: one formula, evaluated on one contact (`f64`), on eight
//! contacts at once (`Z8`, AVX-512, on processors that have it) or on four (`Y4`, AVX2, in
//! `lanes_avx2`, on processors without AVX-512).
//!
//! The laws of [`crate::law`] are written once, generic over [`Real`]. A `Z8` operation is the same
//! IEEE operation applied lane by lane (no fused multiply–add, no approximate reciprocal), so a
//! contact gives bit-identical results whether it is computed alone or in a lane of eight.
//! Branches become [`Real::select`]: both sides are computed and one is kept.

use glam::DVec3;
use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

/// A number, or a lane of numbers, the contact laws compute with.
pub trait Real:
    Copy
    + std::fmt::Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// Result of a comparison (one flag per lane).
    type Mask: Copy
        + std::fmt::Debug
        + BitAnd<Output = Self::Mask>
        + BitOr<Output = Self::Mask>
        + Not<Output = Self::Mask>;
    /// Every lane `v`.
    fn splat(v: f64) -> Self;
    /// Square root (correctly rounded).
    fn sqrt(self) -> Self;
    /// Absolute value.
    fn abs(self) -> Self;
    /// `self < o`.
    fn lt(self, o: Self) -> Self::Mask;
    /// `self <= o`.
    fn le(self, o: Self) -> Self::Mask;
    /// `self > o`.
    fn gt(self, o: Self) -> Self::Mask;
    /// `self == o`.
    fn eq(self, o: Self) -> Self::Mask;
    /// `a` where `m` holds, else `b`.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
    /// True when `m` holds in some lane (used to skip work that no lane needs).
    fn any(m: Self::Mask) -> bool;
    /// (sin, cos) of a small rotation angle [rad]: the series to fourth order below 10⁻² rad, the
    /// library functions above.
    fn small_sin_cos(self) -> (Self, Self);
}

/// A [`Real`] of `N` lanes that can be filled and read lane by lane.
pub trait Lanes: Real {
    /// Number of lanes.
    const N: usize;
    /// Lanes `f(0) … f(N − 1)`.
    fn from_fn(f: impl Fn(usize) -> f64) -> Self;
    /// Flags `f(0) … f(N − 1)`.
    fn mask_from_fn(f: impl Fn(usize) -> bool) -> Self::Mask;
    /// Lane `l`.
    fn get(self, l: usize) -> f64;
    /// Flag of lane `l`.
    fn mask_get(m: Self::Mask, l: usize) -> bool;
    /// Lanes `a[0] … a[N − 1]`.
    fn load(a: &[f64]) -> Self;
    /// Writes the lanes to `out[0] … out[N − 1]`.
    fn write(self, out: &mut [f64; 8]);
    /// Lanes `*base.add(idx[l])`.
    ///
    /// # Safety
    /// Every `base.add(idx[l])`, l < N, must point to an initialised f64 of one allocation.
    unsafe fn gather(base: *const f64, idx: &[i32; 8]) -> Self;
    /// Three columns from rows of three consecutive f64: column j, lane l =
    /// `*base.add(idx[l] + j)`.
    ///
    /// # Safety
    /// As [`Lanes::gather`], for j < 3.
    #[inline(always)]
    unsafe fn gather3(base: *const f64, idx: &[i32; 8]) -> [Self; 3] {
        // SAFETY: the caller's contract.
        unsafe {
            [
                Self::gather(base, idx),
                Self::gather(base.add(1), idx),
                Self::gather(base.add(2), idx),
            ]
        }
    }
    /// True when [`Lanes::gather_rows`] and [`Lanes::rows`] are faster than column by column
    /// (a transpose in registers), so that a caller takes them.
    const ROWS: bool = false;
    /// Four columns from rows of four consecutive f64: column j, lane l = `*base.add(idx[l] + j)`.
    ///
    /// # Safety
    /// Every `base.add(idx[l] + j)`, l < N, j < 4, must point to an initialised f64 of one
    /// allocation.
    #[inline(always)]
    unsafe fn gather_rows(base: *const f64, idx: &[i32; 8]) -> [Self; 4] {
        // SAFETY: the caller's contract.
        unsafe {
            [
                Self::gather(base, idx),
                Self::gather(base.add(1), idx),
                Self::gather(base.add(2), idx),
                Self::gather(base.add(3), idx),
            ]
        }
    }
    /// Four columns as rows: `out[l][j]` = lane l of column j, for l < N.
    #[inline(always)]
    fn rows(cols: [Self; 4], out: &mut [[f64; 4]; 8]) {
        let mut c = [[0.0; 8]; 4];
        for (j, col) in cols.into_iter().enumerate() {
            col.write(&mut c[j]);
        }
        for (l, row) in out.iter_mut().enumerate().take(Self::N) {
            *row = [c[0][l], c[1][l], c[2][l], c[3][l]];
        }
    }
}

impl Lanes for f64 {
    const N: usize = 1;
    #[inline(always)]
    fn from_fn(f: impl Fn(usize) -> f64) -> Self {
        f(0)
    }
    #[inline(always)]
    fn mask_from_fn(f: impl Fn(usize) -> bool) -> bool {
        f(0)
    }
    #[inline(always)]
    fn get(self, _l: usize) -> f64 {
        self
    }
    #[inline(always)]
    fn mask_get(m: bool, _l: usize) -> bool {
        m
    }
    #[inline(always)]
    fn load(a: &[f64]) -> Self {
        a[0]
    }
    #[inline(always)]
    fn write(self, out: &mut [f64; 8]) {
        out[0] = self;
    }
    #[inline(always)]
    unsafe fn gather(base: *const f64, idx: &[i32; 8]) -> Self {
        // SAFETY: the caller's contract.
        unsafe { *base.add(idx[0] as usize) }
    }
}

/// The series sin θ ≈ θ(1 − θ²/6), cos θ ≈ 1 − θ²/2 + θ⁴/24 (relative error < 10⁻¹² below 10⁻² rad).
#[inline(always)]
pub(crate) fn sin_cos_series<T: Real>(a: T) -> (T, T) {
    // Products with the rounded constants 1/6 and 1/24, not divisions (a vector division costs
    // as much as a dozen products); the error stays far below the series' own.
    let s2 = a * a;
    (
        a * (T::splat(1.0) - s2 * T::splat(1.0 / 6.0)),
        T::splat(1.0) - T::splat(0.5) * s2 + s2 * s2 * T::splat(1.0 / 24.0),
    )
}

/// [`Real::small_sin_cos`] of lanes: the series, and in the lanes at or above [`SERIES_ANGLE`]
/// (rare) the library functions, lane by lane.
#[inline(always)]
pub(crate) fn lanes_sin_cos<L: Lanes>(a: L) -> (L, L) {
    let (s, c) = sin_cos_series(a);
    let big = !a.abs().lt(L::splat(SERIES_ANGLE));
    if !L::any(big) {
        return (s, c);
    }
    let (mut sa, mut ca) = ([0.0; 8], [0.0; 8]);
    for l in 0..L::N {
        (sa[l], ca[l]) = (s.get(l), c.get(l));
        if L::mask_get(big, l) {
            (sa[l], ca[l]) = a.get(l).sin_cos();
        }
    }
    (L::from_fn(|l| sa[l]), L::from_fn(|l| ca[l]))
}

/// Below this angle [rad] [`Real::small_sin_cos`] uses the series.
pub(crate) const SERIES_ANGLE: f64 = 1e-2;

impl Real for f64 {
    type Mask = bool;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn lt(self, o: Self) -> bool {
        self < o
    }
    #[inline(always)]
    fn le(self, o: Self) -> bool {
        self <= o
    }
    #[inline(always)]
    fn gt(self, o: Self) -> bool {
        self > o
    }
    #[inline(always)]
    fn eq(self, o: Self) -> bool {
        self == o
    }
    #[inline(always)]
    fn select(m: bool, a: Self, b: Self) -> Self {
        if m {
            a
        } else {
            b
        }
    }
    #[inline(always)]
    fn any(m: bool) -> bool {
        m
    }
    #[inline(always)]
    fn small_sin_cos(self) -> (Self, Self) {
        if self.abs() < SERIES_ANGLE {
            sin_cos_series(self)
        } else {
            self.sin_cos()
        }
    }
}

/// A 3-vector of [`Real`]s, with the same operation order as glam's `DVec3` (so that `V3<f64>` and
/// `DVec3` give identical results).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct V3<T> {
    /// x component.
    pub x: T,
    /// y component.
    pub y: T,
    /// z component.
    pub z: T,
}

impl<T: Real> V3<T> {
    /// (x, y, z).
    #[inline(always)]
    pub fn new(x: T, y: T, z: T) -> Self {
        Self { x, y, z }
    }
    /// Every component `v`.
    #[inline(always)]
    pub fn splat(v: f64) -> Self {
        Self::new(T::splat(v), T::splat(v), T::splat(v))
    }
    /// Scalar product (x x' + y y') + z z'.
    #[inline(always)]
    pub fn dot(self, o: Self) -> T {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    /// Vector product.
    #[inline(always)]
    pub fn cross(self, o: Self) -> Self {
        Self::new(
            self.y * o.z - o.y * self.z,
            self.z * o.x - o.z * self.x,
            self.x * o.y - o.x * self.y,
        )
    }
    /// Every component times `s`.
    #[inline(always)]
    pub fn scale(self, s: T) -> Self {
        Self::new(self.x * s, self.y * s, self.z * s)
    }
    /// Every component divided by `s`.
    #[inline(always)]
    pub fn div_by(self, s: T) -> Self {
        Self::new(self.x / s, self.y / s, self.z / s)
    }
    /// True where all three components are zero (−0 counts as zero).
    #[inline(always)]
    pub fn is_zero(self) -> T::Mask {
        let z = T::splat(0.0);
        self.x.eq(z) & self.y.eq(z) & self.z.eq(z)
    }
    /// `a` where `m` holds, else `b`.
    #[inline(always)]
    pub fn select(m: T::Mask, a: Self, b: Self) -> Self {
        Self::new(
            T::select(m, a.x, b.x),
            T::select(m, a.y, b.y),
            T::select(m, a.z, b.z),
        )
    }
}

impl<T: Real> Add for V3<T> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Self::new(self.x + o.x, self.y + o.y, self.z + o.z)
    }
}

impl<T: Real> Sub for V3<T> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Self::new(self.x - o.x, self.y - o.y, self.z - o.z)
    }
}

impl<T: Real> Neg for V3<T> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Self::new(-self.x, -self.y, -self.z)
    }
}

impl From<DVec3> for V3<f64> {
    #[inline(always)]
    fn from(v: DVec3) -> Self {
        Self::new(v.x, v.y, v.z)
    }
}

impl From<V3<f64>> for DVec3 {
    #[inline(always)]
    fn from(v: V3<f64>) -> Self {
        DVec3::new(v.x, v.y, v.z)
    }
}

impl<T: Lanes> V3<T> {
    /// Lanes from `T::N` vectors `f(0) … f(N − 1)`.
    #[inline(always)]
    pub fn from_fn(f: impl Fn(usize) -> DVec3) -> Self {
        Self::new(
            T::from_fn(|l| f(l).x),
            T::from_fn(|l| f(l).y),
            T::from_fn(|l| f(l).z),
        )
    }

    /// Lane `l` as a vector.
    #[inline(always)]
    pub fn lane(&self, l: usize) -> DVec3 {
        DVec3::new(self.x.get(l), self.y.get(l), self.z.get(l))
    }

    /// Lanes `(*base.add(idx[l]), *base.add(idx[l] + 1), *base.add(idx[l] + 2))`.
    ///
    /// # Safety
    /// As [`Lanes::gather`], for all three components.
    #[inline(always)]
    pub unsafe fn gather(base: *const f64, idx: &[i32; 8]) -> Self {
        // SAFETY: the caller's contract.
        let [x, y, z] = unsafe { T::gather3(base, idx) };
        Self::new(x, y, z)
    }

    /// The lanes as three columns of eight components (the first `T::N` meaningful).
    #[inline(always)]
    pub fn write(self) -> Columns {
        let mut c = Columns {
            x: [0.0; 8],
            y: [0.0; 8],
            z: [0.0; 8],
        };
        self.x.write(&mut c.x);
        self.y.write(&mut c.y);
        self.z.write(&mut c.z);
        c
    }
}

/// Eight vectors stored as three columns, as [`V3::write`] leaves them.
#[derive(Debug, Clone, Copy)]
pub struct Columns {
    /// x components.
    pub x: [f64; 8],
    /// y components.
    pub y: [f64; 8],
    /// z components.
    pub z: [f64; 8],
}

impl Columns {
    /// Vector `l`.
    #[inline(always)]
    pub fn at(&self, l: usize) -> DVec3 {
        DVec3::new(self.x[l], self.y[l], self.z[l])
    }
}

/// Offset of an f64 field in f64 units (its alignment checked at compile time).
macro_rules! f64_offset {
    ($t:ty, $f:ident) => {{
        let off = std::mem::offset_of!($t, $f);
        assert!(off.is_multiple_of(8));
        off / 8
    }};
}

/// Size of a record aligned to at least 8 bytes in f64 units (checked at compile time).
macro_rules! f64_stride {
    ($t:ty) => {{
        assert!(std::mem::size_of::<$t>().is_multiple_of(8) && std::mem::align_of::<$t>() >= 8);
        std::mem::size_of::<$t>() / 8
    }};
}
pub(crate) use f64_offset;
pub(crate) use f64_stride;

/// Gather offsets `scale · col[l0 + l]` for the `n` lanes l < n (a record of `scale` f64 per
/// index). Panics unless every index is below `len` and `len · scale` fits an `i32`, so the offsets
/// address the first `len` records of an array.
#[inline(always)]
pub fn offsets(col: &[u32], l0: usize, n: usize, scale: usize, len: usize) -> [i32; 8] {
    assert!(n <= 8 && len.saturating_mul(scale) < i32::MAX as usize);
    let (mut out, mut hi) = ([0i32; 8], 0u32);
    for l in 0..n {
        let i = col[l0 + l];
        hi = hi.max(i);
        out[l] = i as i32 * scale as i32;
    }
    assert!((hi as usize) < len, "index {hi} out of {len}");
    out
}

#[cfg(target_arch = "x86_64")]
pub use crate::lanes_avx2::{M4, Y4};
#[cfg(target_arch = "x86_64")]
pub use crate::lanes_avx512::{K8, Z8};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offsets_scale_and_check_their_indices() {
        let col = [4u32, 0, 9, 2, 7];
        let o = offsets(&col, 1, 3, 17, 10);
        assert_eq!(&o[..4], &[0, 153, 34, 0]);
        assert!(std::panic::catch_unwind(|| offsets(&col, 0, 5, 3, 9)).is_err());
        assert!(std::panic::catch_unwind(|| offsets(&col, 0, 1, 1 << 28, 10)).is_err());
    }

    #[test]
    fn v3_follows_glam() {
        let (a, b) = (DVec3::new(0.1, -2.0, 3.3), DVec3::new(-4.4, 0.5, 1e-3));
        let (va, vb) = (V3::from(a), V3::from(b));
        assert_eq!(DVec3::from(va.cross(vb)), a.cross(b));
        assert_eq!(va.dot(vb).to_bits(), a.dot(b).to_bits());
        assert_eq!(DVec3::from(va.scale(0.7) - vb), a * 0.7 - b);
    }

    #[test]
    fn small_angles_follow_the_library() {
        for t in [1e-3f64, 0.2, -5e-3, -1.0, 0.0, 1e-2, 9e-3, 3.0] {
            let (s, c) = t.small_sin_cos();
            assert!(
                (s - t.sin()).abs() < 1e-12 && (c - t.cos()).abs() < 1e-12,
                "{t}"
            );
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn eight_lanes_match_one_bit_for_bit() {
        if !std::arch::is_x86_feature_detected!("avx512f") {
            return;
        }
        #[target_feature(enable = "avx512f")]
        fn check() {
            let a = [0.3, -1.7, 2.5e-9, 4.0, -0.0, 1e300, 7.25, -3.5];
            let b = [1.1, 2.2, -3.3e-7, 0.5, 2.0, 1e-300, -7.25, 9.0];
            let (za, zb) = (Z8::<true>::from_fn(|l| a[l]), Z8::<true>::from_fn(|l| b[l]));
            let z = (za * zb + za) / (zb - za).abs().sqrt();
            let zn = -za;
            let zs = Z8::<true>::select(za.lt(zb) | za.eq(zb), za, zb);
            let t = [1e-3, 0.2, -5e-3, -1.0, 0.0, 1e-2, 9e-3, 3.0];
            let (s8, c8) = Z8::<true>::from_fn(|l| t[l]).small_sin_cos();
            for l in 0..8 {
                let s = (a[l] * b[l] + a[l]) / (b[l] - a[l]).abs().sqrt();
                assert_eq!(z.get(l).to_bits(), s.to_bits(), "lane {l}");
                assert_eq!(zn.get(l).to_bits(), (-a[l]).to_bits());
                assert_eq!(zs.get(l).to_bits(), a[l].min(b[l]).to_bits());
                let (s, c) = t[l].small_sin_cos();
                assert_eq!(
                    (s8.get(l).to_bits(), c8.get(l).to_bits()),
                    (s.to_bits(), c.to_bits())
                );
            }
        }
        // SAFETY: the processor has AVX-512F (checked above).
        unsafe { check() }
    }
}
