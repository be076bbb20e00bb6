//! The first half of step (3) for ball–ball contacts: which pairs of a group are engaged
//! (physics.md §1.1, §2.1, §3).
//!
//! A pair is engaged when its balls overlap or touch, or when it carries an intact bond; only the
//! squared centre distance is compared here. Engaged pairs are appended, in contact order, to an
//! [`Engaged`] group with their centre-to-centre vector (their normal and gap follow in lanes, see
//! [`crate::contacts::pair_geometry`]); the others, unless already cleared on an earlier step
//! (flag [`CLEAN`]), to an [`Idle`] list, whose history is then cleared. [`approach`] takes one
//! contact at a time; on processors with AVX-512 whose gathers are quick (all but AMD's, see
//! [`crate::blocks::gathers_are_quick`]) the step runs `approach_avx512` instead, eight
//! contacts at a time with the same IEEE operations, so the lists come out identical.

use crate::contacts::{
    ball_ball_approach, ball_ball_approach_periodic, BallContact, BallView, CLEAN, INTACT,
};
use crate::law::bond::BondSlot;
use crate::pairs::{Engaged, GROUP};
use crate::periodic::Image;

/// The pairs of a group found apart and not yet cleared: contact index and cross slot (or
/// `u32::MAX`).
pub struct Idle {
    /// Number of entries.
    pub len: usize,
    /// Contact indices.
    pub k: [u32; GROUP + 8],
    /// Cross slots.
    pub slot: [u32; GROUP + 8],
}

impl Default for Idle {
    fn default() -> Self {
        Self {
            len: 0,
            k: [0; GROUP + 8],
            slot: [0; GROUP + 8],
        }
    }
}

/// What the approach test of one group reads.
pub struct Span<'a> {
    /// The block's contacts (the group is `g0..g1` of them).
    pub contacts: &'a [BallContact],
    /// Their bond slots (only prefetched here).
    pub bonds: &'a [BondSlot],
    /// First contact of the group.
    pub g0: usize,
    /// One past the last contact of the group (at most `g0 + GROUP`).
    pub g1: usize,
    /// One past the block's last ball: a contact whose end2 is at or beyond it is a cross contact.
    pub end: usize,
    /// True when the model has bonds (only then are the intact-bond flags tested and the bond slots
    /// prefetched for the laws).
    pub bond_model: bool,
    /// Prefetch the records ahead in the one-contact test ([`crate::contacts::StepParams::prefetch`];
    /// the eight-lane test always does).
    pub prefetch: bool,
    /// The minimum-image rule of a model with periodic boundaries (read by [`approach_periodic`]
    /// only).
    pub image: Option<Image>,
}

/// Sorts the contacts `g0..g1` into `group` (engaged) and `idle`, one at a time; `slot` is the
/// next cross slot of the block and advances past the group's cross contacts.
#[inline(always)]
pub fn approach(s: &Span, balls: &BallView, slot: &mut u32, group: &mut Engaged, idle: &mut Idle) {
    approach_in::<false>(s, balls, slot, group, idle)
}

/// [`approach`] in a model with periodic boundaries: each pair's centre-to-centre vector is the
/// nearest image ([`Span::image`], which must be set).
#[inline(always)]
pub fn approach_periodic(
    s: &Span,
    balls: &BallView,
    slot: &mut u32,
    group: &mut Engaged,
    idle: &mut Idle,
) {
    approach_in::<true>(s, balls, slot, group, idle)
}

#[inline(always)]
fn approach_in<const PERIODIC: bool>(
    s: &Span,
    balls: &BallView,
    slot: &mut u32,
    group: &mut Engaged,
    idle: &mut Idle,
) {
    let image = if PERIODIC {
        s.image.expect("the periodic approach test without a cell")
    } else {
        Image {
            min: glam::DVec3::ZERO,
            length: glam::DVec3::ZERO,
            half: glam::DVec3::ZERO,
            axes: [false; 3],
            shear: None,
        }
    };
    assert!(s.bonds.len() == s.contacts.len());
    assert!(s.g1 <= s.g0 + GROUP);
    // The counters live in registers through the loop (in the lists, each append would wait for
    // the store of the one before).
    let (mut len, mut bonded_bits, mut idle_len, mut next_slot) = (0usize, 0u128, 0usize, *slot);
    for k in s.g0..s.g1 {
        if s.prefetch {
            prefetch_ahead(s, k, 1);
            if let Some(c) = s.contacts.get(k + 16) {
                // End2 of the contact 16 ahead (end1 streams in order).
                balls.prefetch(c.b as usize, true);
            }
        }
        let c = &s.contacts[k];
        let cross_pair = c.b as usize >= s.end;
        let slot_of = if cross_pair { next_slot } else { u32::MAX };
        let (d, bonded, engaged) = if PERIODIC {
            ball_ball_approach_periodic(c, balls, &image)
        } else {
            ball_ball_approach(c, balls)
        };
        // A branch-free append: always written, kept when engaged (a bonded pair is engaged).
        group.k[len] = k as u32;
        group.slot[len] = slot_of;
        (group.dx[len], group.dy[len], group.dz[len]) = (d.x, d.y, d.z);
        (group.a[len], group.b[len]) = (c.a, c.b);
        bonded_bits |= u128::from(bonded) << len;
        len += usize::from(engaged);
        (idle.k[idle_len], idle.slot[idle_len]) = (k as u32, slot_of);
        idle_len += usize::from(!engaged && c.flags & CLEAN == 0);
        next_slot += u32::from(cross_pair);
    }
    (group.len, group.bonded, idle.len, *slot) = (len, bonded_bits, idle_len, next_slot);
}

/// [`approach`], eight contacts at a time.
///
/// # Safety
/// Only to be called from code compiled with `avx512f` enabled, on a processor that has it.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub unsafe fn approach_avx512(
    s: &Span,
    balls: &BallView,
    slot: &mut u32,
    group: &mut Engaged,
    idle: &mut Idle,
) {
    use std::arch::x86_64::*;
    const WORDS: usize = std::mem::size_of::<BallContact>() / 4;
    const OFF_A: usize = std::mem::offset_of!(BallContact, a) / 4;
    const OFF_B: usize = std::mem::offset_of!(BallContact, b) / 4;
    const OFF_FLAGS: usize = std::mem::offset_of!(BallContact, flags) / 4;
    const _: () = assert!(std::mem::size_of::<BallContact>().is_multiple_of(4));
    const _: () = assert!(OFF_B == OFF_A + 1, "a and b must lie side by side");
    (group.len, group.bonded, idle.len) = (0, 0, 0);
    let n = balls.r.len();
    assert!(s.g1 <= s.contacts.len() && s.g1 <= s.g0 + GROUP && s.bonds.len() == s.contacts.len());
    assert!(s.contacts.len() * WORDS < i32::MAX as usize && 3 * n < i32::MAX as usize);
    assert!(balls.x.len() == n && n > 0);
    let cp = s.contacts.as_ptr() as *const i32;
    let (xp, rp) = (balls.x.as_ptr() as *const f64, balls.r.as_ptr());
    // SAFETY: the module's contract for the instructions; every index is checked below before it
    // is used for a load (contacts by `last`, balls by the bound test on a and b).
    unsafe {
        let iota = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
        let last = _mm256_set1_epi32(s.g1 as i32 - 1);
        let end1 = _mm256_set1_epi32(s.end as i32 - 1);
        for k0 in (s.g0..s.g1).step_by(8) {
            let valid = if s.g1 - k0 >= 8 {
                0xffu8
            } else {
                (1u8 << (s.g1 - k0)) - 1
            };
            // Always (measured on an AVX-512 machine: no loss at N = 2,000, a gain at 200,000).
            prefetch_ahead(s, k0, 8);
            // Contact indices, the spare lanes repeating the group's last contact.
            let k = _mm256_min_epi32(_mm256_add_epi32(_mm256_set1_epi32(k0 as i32), iota), last);
            let kw = _mm256_mullo_epi32(k, _mm256_set1_epi32(WORDS as i32));
            // a and b side by side: one gather of both as a 64-bit word, then split.
            let ab = _mm512_i32gather_epi64::<4>(kw, cp.add(OFF_A) as *const i64);
            let a = _mm512_cvtepi64_epi32(ab);
            let b = _mm512_cvtepi64_epi32(_mm512_srli_epi64::<32>(ab));
            let hi = _mm256_max_epu32(a, b);
            let in_range =
                _mm256_cmpeq_epi32(_mm256_min_epu32(hi, _mm256_set1_epi32(n as i32 - 1)), hi);
            assert!(_mm256_movemask_ps(_mm256_castsi256_ps(in_range)) == 0xff);
            let (a3, b3) = (
                _mm256_mullo_epi32(a, _mm256_set1_epi32(3)),
                _mm256_mullo_epi32(b, _mm256_set1_epi32(3)),
            );
            // d = x_B − x_A, |d|² = (dx² + dy²) + dz² and (R_A + R_B)², as `ball_ball_approach`.
            let dx = _mm512_sub_pd(
                _mm512_i32gather_pd::<8>(b3, xp),
                _mm512_i32gather_pd::<8>(a3, xp),
            );
            let dy = _mm512_sub_pd(
                _mm512_i32gather_pd::<8>(b3, xp.add(1)),
                _mm512_i32gather_pd::<8>(a3, xp.add(1)),
            );
            let dz = _mm512_sub_pd(
                _mm512_i32gather_pd::<8>(b3, xp.add(2)),
                _mm512_i32gather_pd::<8>(a3, xp.add(2)),
            );
            let rsum = _mm512_add_pd(
                _mm512_i32gather_pd::<8>(a, rp),
                _mm512_i32gather_pd::<8>(b, rp),
            );
            let d2 = _mm512_add_pd(
                _mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)),
                _mm512_mul_pd(dz, dz),
            );
            // Engaged: not (|d|² > rsum²) — NaN counts as engaged, as in the scalar test.
            let apart = _mm512_cmp_pd_mask::<_CMP_GT_OQ>(d2, _mm512_mul_pd(rsum, rsum));
            let mut engaged = !apart & valid;
            let mut bonded = 0u8;
            let flags = _mm256_i32gather_epi32::<4>(cp.add(OFF_FLAGS), kw);
            let has = |bit: u32| {
                let bit = _mm256_set1_epi32(bit as i32);
                let set = _mm256_cmpeq_epi32(_mm256_and_si256(flags, bit), bit);
                _mm256_movemask_ps(_mm256_castsi256_ps(set)) as u8
            };
            if s.bond_model {
                bonded = has(INTACT) & valid;
                engaged |= bonded;
            }
            let idle_lanes = !engaged & valid & !has(CLEAN);
            // Cross slots: the cross lanes take the next slots in order, the others u32::MAX.
            let cross = (_mm256_movemask_ps(_mm256_castsi256_ps(_mm256_cmpgt_epi32(b, end1)))
                as u8)
                & valid;
            let slots64 = _mm512_mask_expand_epi64(
                _mm512_set1_epi64(u32::MAX as i64),
                cross,
                _mm512_add_epi64(
                    _mm512_set1_epi64(*slot as i64),
                    _mm512_setr_epi64(0, 1, 2, 3, 4, 5, 6, 7),
                ),
            );
            *slot += cross.count_ones();
            let k64 = _mm512_cvtepu32_epi64(k);
            // Append the engaged lanes to the group, the idle ones to the idle list, in order.
            let g = group.len;
            assert!(g + 8 <= GROUP + 8 && idle.len + 8 <= GROUP + 8);
            put_u32(group.k.as_mut_ptr().add(g), engaged, k64);
            put_u32(group.slot.as_mut_ptr().add(g), engaged, slots64);
            _mm512_storeu_pd(
                group.dx.as_mut_ptr().add(g),
                _mm512_maskz_compress_pd(engaged, dx),
            );
            _mm512_storeu_pd(
                group.dy.as_mut_ptr().add(g),
                _mm512_maskz_compress_pd(engaged, dy),
            );
            _mm512_storeu_pd(
                group.dz.as_mut_ptr().add(g),
                _mm512_maskz_compress_pd(engaged, dz),
            );
            put_u32(
                group.a.as_mut_ptr().add(g),
                engaged,
                _mm512_cvtepu32_epi64(a),
            );
            put_u32(
                group.b.as_mut_ptr().add(g),
                engaged,
                _mm512_cvtepu32_epi64(b),
            );
            // The bonded flags of the engaged lanes, in order (bit g on of the group's mask): the
            // bits of `bonded` where `engaged` is set, packed (a compress of all-ones lanes).
            if bonded != 0 {
                let ones = _mm512_maskz_mov_epi64(bonded, _mm512_set1_epi64(-1));
                let packed = _mm512_maskz_compress_epi64(engaged, ones);
                group.bonded |= u128::from(_mm512_test_epi64_mask(packed, packed)) << g;
            }
            group.len += engaged.count_ones() as usize;
            let i = idle.len;
            put_u32(idle.k.as_mut_ptr().add(i), idle_lanes, k64);
            put_u32(idle.slot.as_mut_ptr().add(i), idle_lanes, slots64);
            idle.len += idle_lanes.count_ones() as usize;
        }
    }
}

/// Stores the lanes of `v` selected by `m`, in order and narrowed to 32 bits, at `dst` (eight
/// words are written).
///
/// # Safety
/// As [`approach_avx512`]; `dst` must be valid for eight `u32`.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn put_u32(dst: *mut u32, m: u8, v: std::arch::x86_64::__m512i) {
    use std::arch::x86_64::*;
    // SAFETY: the caller's contract.
    unsafe {
        _mm256_storeu_si256(
            dst as *mut __m256i,
            _mm512_cvtepi64_epi32(_mm512_maskz_compress_epi64(m, v)),
        )
    }
}

/// Puts the records of the `n` contacts 32 ahead of contact `k` (and their bond slots, in a bonded
/// model) on their way to the cache. Only a hint: no effect on results.
#[inline(always)]
fn prefetch_ahead(s: &Span, k: usize, n: usize) {
    #[cfg(target_arch = "x86_64")]
    {
        let last = s.contacts.len() - 1;
        let (from, to) = ((k + 32).min(last), (k + 31 + n).min(last));
        // SAFETY: both indices are within the arenas (bonds are as long as the contacts).
        unsafe {
            prefetch(s.contacts.as_ptr().add(from), s.contacts.as_ptr().add(to));
            if s.bond_model {
                prefetch(s.bonds.as_ptr().add(from), s.bonds.as_ptr().add(to));
            }
        }
    }
}

/// Prefetches the cache lines from `from` to the end of `to`.
///
/// # Safety
/// Both pointers must lie in one allocation.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn prefetch<T>(from: *const T, to: *const T) {
    use std::arch::x86_64::*;
    // SAFETY: a prefetch only hints the cache; the pointers are in bounds (caller).
    unsafe {
        let (mut q, end) = (
            from as *const i8,
            (to as *const i8).add(std::mem::size_of::<T>()),
        );
        while q < end {
            _mm_prefetch::<_MM_HINT_T0>(q);
            q = q.add(64);
        }
    }
}
