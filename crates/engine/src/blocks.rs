//! Steps (3) and (4) of the cycle over a fixed partition of the balls into blocks (physics.md §1.1).
//!
//! The balls are cut into blocks of [`block_size`] consecutive indices; a ball–ball contact belongs to the
//! block of its end1 (the arena is sorted by end1, so each block owns a contiguous run of contacts),
//! a ball–wall contact to the block of its ball. `block_forces` applies the force–displacement laws
//! to one block's contacts (the single pass of [`crate::pass`] runs it for every block) and adds each
//! result at once to the two balls' sums when both are in the block.
//! A contact whose end2 lies in a later block (a *cross* contact) leaves its force on end2 in a slot of
//! a small buffer instead; the law of motion adds those slots to end2's sum in ascending contact order.
//!
//! The partition depends only on the number of balls, never on the number of threads, and every sum
//! is taken in one fixed order, so results are bit-identical for any thread count.

use crate::approach::{approach, Idle, Span};
use crate::contacts::{ball_wall_geometry, release_idle};
use crate::contacts::{BallContact, BallView, Coefficients, StepParams, Tally};
use crate::contacts::{WallContact, ACTIVE};
use crate::lanes::Lanes;
use crate::law::bond::{BondSlot, Crack};
use crate::law::rolling::RollingSpring;
use crate::pairs::{engaged_lanes, BlockSums, Engaged, GROUP};
use crate::wall_lanes::{wall_lanes, WallGroup};
use crate::walls::Wall;
use glam::DVec3;
use std::sync::atomic::{AtomicBool, AtomicU8, AtomicUsize, Ordering};

/// Smallest block [balls].
pub const MIN_BLOCK: usize = 512;
/// Largest block [balls].
pub const MAX_BLOCK: usize = 16384;

/// From this many balls in a block [balls] its force and moment sums (48 bytes a ball) are zeroed
/// group by group as the contacts reach them rather than all at once (measured with
/// `bench/ab.sh`: a gain with blocks of 16,384 balls, a loss with 2,048, whose sums stay in the
/// second-level cache). The default of [`set_lazy_zero`].
pub const LAZY_ZERO: usize = 8192;

static LAZY_ZERO_FROM: AtomicUsize = AtomicUsize::new(LAZY_ZERO);

/// Zeroes the sums of blocks of at least `balls` balls group by group (default [`LAZY_ZERO`]; 0:
/// every block, `usize::MAX`: none). Process-wide; results are bit-identical either way.
pub fn set_lazy_zero(balls: usize) {
    LAZY_ZERO_FROM.store(balls, Ordering::Relaxed);
}

/// Balls per block for a model of `n` balls: about n/16 (a power of two in
/// [`MIN_BLOCK`], [`MAX_BLOCK`]), so that a block spans several layers of a spatially ordered pack
/// and few contacts cross blocks, while there are blocks enough for the threads. It depends on `n`
/// only, never on the thread count.
pub fn block_size(n: usize) -> usize {
    (n / 16).next_power_of_two().clamp(MIN_BLOCK, MAX_BLOCK)
}

/// What a cross contact leaves for its end2 ball: the force on B [N] and the moment on B about its
/// centre [N·m].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CrossForce {
    /// Force on B [N].
    pub force: DVec3,
    /// Moment on B about B's centre [N·m].
    pub torque: DVec3,
}

/// What one block's active contacts with one wall add up to (physics.md §4.2: the servo needs the
/// force and the summed stiffness).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct WallSum {
    /// Force exerted by the balls on the wall [N].
    pub force: DVec3,
    /// Summed normal stiffness of the active contacts K^c [N/m].
    pub stiffness: f64,
    /// Number of active contacts.
    pub count: u32,
    /// Moment of those forces about the wall's pivot [N·m].
    pub moment: DVec3,
    /// A cylinder's: those forces along the outward radius at each contact point [N].
    pub radial: f64,
}

impl WallSum {
    /// Adds `o` to these sums.
    pub fn add(&mut self, o: &WallSum) {
        self.force += o.force;
        self.moment += o.moment;
        self.radial += o.radial;
        self.stiffness += o.stiffness;
        self.count += o.count;
    }
}

/// The block partition of the current contact arenas (derived data, rebuilt with the contact list).
#[derive(Debug, Clone, Default)]
pub struct Blocks {
    /// Balls per block [-].
    pub size: usize,
    /// Offsets into the ball–ball arena of each block's contacts, length blocks + 1.
    pub contact_start: Vec<u32>,
    /// Offsets into the ball–wall arena of each block's contacts, length blocks + 1.
    pub wall_start: Vec<u32>,
    /// Offsets into the cross buffer of each block's cross contacts, length blocks + 1.
    pub cross_start: Vec<u32>,
    /// Offsets into `cross_list` by end2 ball, length N + 1.
    pub cross_b_start: Vec<u32>,
    /// Cross slots where the ball is end2, ascending (= ascending contact index).
    pub cross_list: Vec<u32>,
    /// For each block, the lowest block with a contact into it (the block itself when none): the
    /// blocks whose contact laws read this block's balls.
    pub cross_from: Vec<u32>,
}

impl Blocks {
    /// Builds the partition for `n` balls and the given arenas (sorted by end1 / by ball).
    pub fn build(n: usize, contacts: &[BallContact], wall_contacts: &[WallContact]) -> Self {
        let size = block_size(n);
        let nb = n.div_ceil(size);
        let mut contact_start = vec![0u32; nb + 1];
        let mut cross_start = vec![0u32; nb + 1];
        let mut cross_b_start = vec![0u32; n + 1];
        let mut cross_from: Vec<u32> = (0..nb as u32).collect();
        for c in contacts {
            let k = c.a as usize / size;
            contact_start[k + 1] += 1;
            let kb = c.b as usize / size;
            if kb != k {
                cross_start[k + 1] += 1;
                cross_b_start[c.b as usize + 1] += 1;
                cross_from[kb] = cross_from[kb].min(k as u32);
            }
        }
        let mut wall_start = vec![0u32; nb + 1];
        for c in wall_contacts {
            wall_start[c.ball as usize / size + 1] += 1;
        }
        for k in 0..nb {
            contact_start[k + 1] += contact_start[k];
            cross_start[k + 1] += cross_start[k];
            wall_start[k + 1] += wall_start[k];
        }
        for i in 0..n {
            cross_b_start[i + 1] += cross_b_start[i];
        }
        let mut fill = cross_b_start.clone();
        let mut cross_list = vec![0u32; cross_start[nb] as usize];
        let mut slot = 0u32;
        for c in contacts {
            if c.b as usize / size != c.a as usize / size {
                let f = &mut fill[c.b as usize];
                cross_list[*f as usize] = slot;
                *f += 1;
                slot += 1;
            }
        }
        Self {
            size,
            contact_start,
            wall_start,
            cross_start,
            cross_b_start,
            cross_list,
            cross_from,
        }
    }

    /// Number of cross slots.
    pub fn cross_len(&self) -> usize {
        self.cross_start.last().map_or(0, |&s| s as usize)
    }

    /// Heap memory [bytes].
    pub fn memory_bytes(&self) -> usize {
        (self.contact_start.capacity()
            + self.wall_start.capacity()
            + self.cross_start.capacity()
            + self.cross_b_start.capacity()
            + self.cross_list.capacity()
            + self.cross_from.capacity())
            * 4
    }
}

/// The mutable arenas and sums one step of contact forces writes.
pub struct ForcePass<'a> {
    /// Ball–ball contacts.
    pub contacts: &'a mut [BallContact],
    /// Bond slots, parallel to `contacts`.
    pub bonds: &'a mut [BondSlot],
    /// Dissipated-energy tallies, parallel to `contacts`.
    pub tallies: &'a mut [Tally],
    /// Constants of the laws, parallel to `contacts`.
    pub coefficients: &'a [Coefficients],
    /// Rolling springs, parallel to `contacts` (empty without rolling resistance).
    pub rolling: &'a mut [RollingSpring],
    /// Ball–wall contacts.
    pub wall_contacts: &'a mut [WallContact],
    /// Cross buffer (length [`Blocks::cross_len`]).
    pub cross: &'a mut [CrossForce],
    /// Per-ball contact force sums, without the cross contributions [N].
    pub force: &'a mut [DVec3],
    /// Per-ball contact moment sums, without the cross contributions [N·m].
    pub moment: &'a mut [DVec3],
}

/// Whether the contact laws may run several contacts at a time on processors with AVX-512 or
/// AVX2 (default true). Results are bit-identical either way; the switch exists to show that.
static VECTOR_LANES: AtomicBool = AtomicBool::new(true);

/// Lets the contact laws use vector instructions where the processor has them (`true`, the
/// default) or evaluates them one contact at a time (`false`). Process-wide; results are
/// bit-identical either way.
pub fn set_vector_lanes(enabled: bool) {
    VECTOR_LANES.store(enabled, Ordering::Relaxed);
}

/// Whether the step takes the paths of a model far larger than the caches: `0` by the size of
/// its contact arena ([`crate::contacts::PREFETCH_ARENA`]), `1` always, `2` never.
static LARGE_MODEL: AtomicU8 = AtomicU8::new(0);

/// Makes the step take the paths of a model far larger than the processor's caches
/// (`Some(true)`: the approach test prefetches the records ahead, and on one thread each block's
/// balls are moved right after its own contact laws), the paths of a small one
/// (`Some(false)`), or choose by the size of the contact arena (`None`, the default).
/// Process-wide; results are bit-identical either way (the switch exists to show that).
pub fn set_large_model(large: Option<bool>) {
    store_switch(&LARGE_MODEL, large);
}

/// True when a model whose ball–ball contact arena holds `arena_bytes` takes the large-model
/// paths (see [`set_large_model`]).
pub fn large_model(arena_bytes: usize) -> bool {
    load_switch(&LARGE_MODEL).unwrap_or(arena_bytes > crate::contacts::PREFETCH_ARENA)
}

/// Stores a forced switch: `0` for `None` (the default rule), `1` for `Some(true)`, `2` for
/// `Some(false)`.
fn store_switch(switch: &AtomicU8, forced: Option<bool>) {
    let v = match forced {
        None => 0,
        Some(true) => 1,
        Some(false) => 2,
    };
    switch.store(v, Ordering::Relaxed);
}

/// The forced value of a switch that [`store_switch`] set; `None` for the default rule.
fn load_switch(switch: &AtomicU8) -> Option<bool> {
    match switch.load(Ordering::Relaxed) {
        1 => Some(true),
        2 => Some(false),
        _ => None,
    }
}

/// Whether the eight-lane path loads with the gather instruction: `0` as the processor suits
/// ([`gathers_are_quick`]), `1` with gathers, `2` without.
static GATHERS: AtomicU8 = AtomicU8::new(0);

/// Makes the eight-lane path load the values of its lanes with the gather instruction and run
/// the approach test eight contacts at a time (`Some(true)`), load them one lane at a time and run
/// the approach test one contact at a time (`Some(false)`), or choose as the processor suits
/// (`None`, the default). Process-wide; results are bit-identical either way (the switch exists
/// to show that).
pub fn set_gathers(gathers: Option<bool>) {
    store_switch(&GATHERS, gathers);
}

/// True when the eight-lane path uses the gather instruction: by default on every processor
/// but AMD's, whose gathers are slow (measured on a Zen 5, BENCHMARKS.md: without them the
/// unbonded pack of 2,000 balls runs 10 % faster, the bonded one 18 %).
pub fn gathers_are_quick() -> bool {
    load_switch(&GATHERS).unwrap_or_else(|| !amd())
}

/// True on an AMD processor (asked once: CPUID traps to the hypervisor in a virtual machine).
fn amd() -> bool {
    static AMD: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *AMD.get_or_init(|| {
        #[cfg(target_arch = "x86_64")]
        {
            let id = std::arch::x86_64::__cpuid(0);
            let vendor = [id.ebx, id.edx, id.ecx].map(u32::to_le_bytes).concat();
            vendor == b"AuthenticAMD"
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            false
        }
    })
}

/// True when this process evaluates the contact laws eight contacts at a time: the switch is on
/// and the processor has every extension the eight-lane code is compiled for (AVX-512 F, VL, DQ,
/// BW and CD, BMI1, BMI2, POPCNT, LZCNT: every processor with AVX-512 since Skylake-SP). No fused
/// multiply–add is among them: the lanes do the one-contact code's IEEE operations.
pub fn eight_lanes() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::is_x86_feature_detected as has;
        VECTOR_LANES.load(Ordering::Relaxed)
            && has!("avx512f")
            && has!("avx512vl")
            && has!("avx512dq")
            && has!("avx512bw")
            && has!("avx512cd")
            && bit_instructions()
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// True when this process evaluates the contact laws four contacts at a time: the switch is on,
/// the processor has no AVX-512 ([`eight_lanes`]) but AVX2 with BMI1, BMI2, POPCNT and LZCNT
/// (every AVX2 processor since Haswell and Zen 1). No fused multiply–add here either.
pub fn four_lanes() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::is_x86_feature_detected as has;
        VECTOR_LANES.load(Ordering::Relaxed) && !eight_lanes() && has!("avx2") && bit_instructions()
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// BMI1, BMI2, POPCNT and LZCNT: the bit instructions both vector paths are compiled for.
#[cfg(target_arch = "x86_64")]
fn bit_instructions() -> bool {
    use std::arch::is_x86_feature_detected as has;
    has!("bmi1") && has!("bmi2") && has!("popcnt") && has!("lzcnt")
}

/// Contacts the laws evaluate at a time in this process: 8 ([`eight_lanes`]), 4 ([`four_lanes`])
/// or 1.
pub fn lane_width() -> usize {
    if eight_lanes() {
        8
    } else if four_lanes() {
        4
    } else {
        1
    }
}

/// True when the contact laws run several contacts at a time ([`lane_width`] > 1).
pub fn vector_lanes() -> bool {
    lane_width() > 1
}

/// One block's contacts; `base` is the index of the block's first ball. The laws run eight or
/// four contacts at a time where the processor allows it ([`lane_width`]), else one at a time. A
/// model with periodic boundaries takes the nearest images in its approach test
/// ([`crate::approach::approach_periodic`], one contact at a time, with the lanes loaded one at a
/// time); the paths of models without periodic axes stay as they were.
pub(crate) fn block_forces(
    base: usize,
    job: &mut ForcePass,
    walls: &[Wall],
    balls: &BallView,
    p: &StepParams,
    wall_sums: &mut [WallSum],
) -> Vec<Crack> {
    match p.periodic {
        Some(_) => {
            let sort = crate::approach::approach_periodic;
            block_forces_with(base, job, walls, balls, p, wall_sums, sort, false)
        }
        None => block_forces_with(base, job, walls, balls, p, wall_sums, approach, true),
    }
}

/// [`block_forces`] with the approach test `sort`; `gathers`: the eight-lane path may use the
/// gather instruction and its own approach test where gathers are quick ([`gathers_are_quick`]).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
#[cfg_attr(not(target_arch = "x86_64"), allow(unused_variables))]
fn block_forces_with(
    base: usize,
    job: &mut ForcePass,
    walls: &[Wall],
    balls: &BallView,
    p: &StepParams,
    wall_sums: &mut [WallSum],
    sort: impl Fn(&Span, &BallView, &mut u32, &mut Engaged, &mut Idle),
    gathers: bool,
) -> Vec<Crack> {
    #[cfg(target_arch = "x86_64")]
    {
        if eight_lanes() {
            // SAFETY: the processor has the instructions enabled for this call.
            return unsafe {
                if gathers && gathers_are_quick() {
                    block_forces_avx512(base, job, walls, balls, p, wall_sums)
                } else {
                    block_forces_avx512_loads(base, job, walls, balls, p, wall_sums, sort)
                }
            };
        }
        if four_lanes() {
            // SAFETY: the processor has the instructions enabled for this call.
            return unsafe { block_forces_avx2(base, job, walls, balls, p, wall_sums, sort) };
        }
    }
    block_forces_body::<f64>(base, job, walls, balls, p, wall_sums, sort)
}

/// The contact laws four contacts at a time, compiled for the extensions [`four_lanes`] checks.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,bmi1,bmi2,popcnt,lzcnt")]
unsafe fn block_forces_avx2(
    base: usize,
    job: &mut ForcePass,
    walls: &[Wall],
    balls: &BallView,
    p: &StepParams,
    wall_sums: &mut [WallSum],
    sort: impl Fn(&Span, &BallView, &mut u32, &mut Engaged, &mut Idle),
) -> Vec<Crack> {
    block_forces_body::<crate::lanes::Y4>(base, job, walls, balls, p, wall_sums, sort)
}

/// The contact laws compiled for the extensions [`eight_lanes`] checks (measured with
/// `bench/ab.sh --bonded`, N = 2,000: 9.30 against 9.00 M particle-steps/s with `avx512f` alone).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512vl,avx512dq,avx512bw,avx512cd,bmi1,bmi2,popcnt,lzcnt")]
unsafe fn block_forces_avx512(
    base: usize,
    job: &mut ForcePass,
    walls: &[Wall],
    balls: &BallView,
    p: &StepParams,
    wall_sums: &mut [WallSum],
) -> Vec<Crack> {
    let sort = approach_avx512_checked;
    block_forces_body::<crate::lanes::Z8>(base, job, walls, balls, p, wall_sums, sort)
}

/// As [`block_forces_avx512`] without the gather instruction, for processors whose gathers are
/// slow ([`gathers_are_quick`]): the lanes load their values one lane at a time and the approach
/// test takes one contact at a time (a function of its own: in one function with the other, both
/// ran slower, measured on a Zen 5).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512vl,avx512dq,avx512bw,avx512cd,bmi1,bmi2,popcnt,lzcnt")]
unsafe fn block_forces_avx512_loads(
    base: usize,
    job: &mut ForcePass,
    walls: &[Wall],
    balls: &BallView,
    p: &StepParams,
    wall_sums: &mut [WallSum],
    sort: impl Fn(&Span, &BallView, &mut u32, &mut Engaged, &mut Idle),
) -> Vec<Crack> {
    block_forces_body::<crate::lanes::Z8<false>>(base, job, walls, balls, p, wall_sums, sort)
}

/// [`crate::approach::approach_avx512`] for a caller compiled with `avx512f`.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn approach_avx512_checked(
    s: &Span,
    balls: &BallView,
    slot: &mut u32,
    group: &mut Engaged,
    idle: &mut Idle,
) {
    // SAFETY: only reached from `block_forces_avx512`, run where the processor has AVX-512.
    unsafe { crate::approach::approach_avx512(s, balls, slot, group, idle) }
}

#[inline(always)]
pub(crate) fn block_forces_body<L: Lanes>(
    base: usize,
    job: &mut ForcePass,
    walls: &[Wall],
    balls: &BallView,
    p: &StepParams,
    wall_sums: &mut [WallSum],
    sort: impl Fn(&Span, &BallView, &mut u32, &mut Engaged, &mut Idle),
) -> Vec<Crack> {
    let ForcePass {
        contacts,
        bonds,
        tallies,
        coefficients,
        rolling,
        wall_contacts,
        cross,
        force: f,
        moment: m,
    } = job;
    let tallies: &mut [Tally] = tallies;
    let rolling: &mut [RollingSpring] = rolling;
    let (contacts, bonds, wall_contacts, cross): (
        &mut [BallContact],
        &mut [BondSlot],
        &mut [WallContact],
        &mut [CrossForce],
    ) = (contacts, bonds, wall_contacts, cross);
    let (f, m): (&mut [DVec3], &mut [DVec3]) = (f, m);
    // The sums of a large block are zeroed as the groups reach them, not all at once: so their
    // lines are written just before the contacts add to them, while they are still in the cache.
    let mut zeroed = 0;
    let lazy = f.len() >= LAZY_ZERO_FROM.load(Ordering::Relaxed);
    if !lazy {
        zero_sums(f, m, &mut zeroed, f.len());
    }
    let end = base + f.len();
    let mut cracks = Vec::new();
    // In groups of GROUP contacts: first the approach test of each pair (engaged or idle), then the
    // normals and gaps of the engaged ones (their square roots and divisions overlap), then their
    // laws, summed in contact order.
    let mut group = Engaged::default();
    let mut idle = Idle::default();
    let mut slot = 0u32;
    for g0 in (0..contacts.len()).step_by(GROUP) {
        let span = Span {
            contacts,
            bonds,
            g0,
            g1: (g0 + GROUP).min(contacts.len()),
            end,
            bond_model: p.bonds.model.is_some(),
            prefetch: p.prefetch,
            image: p.periodic,
        };
        sort(&span, balls, &mut slot, &mut group, &mut idle);
        // Pairs apart exert nothing: their history is cleared, their cross slots zeroed.
        for (&k, &s) in idle.k[..idle.len].iter().zip(&idle.slot) {
            release_idle(&mut contacts[k as usize]);
            if let Some(r) = rolling
                .get_mut(k as usize)
                .filter(|r| r.moment != DVec3::ZERO)
            {
                r.moment = DVec3::ZERO;
            }
            if s != u32::MAX {
                cross[s as usize] = CrossForce::default();
            }
        }
        if let (true, Some(i)) = (lazy, group.reach(end as u32)) {
            zero_sums(f, m, &mut zeroed, i as usize + 1 - base);
        }
        let mut sums = BlockSums {
            base,
            force: &mut *f,
            moment: &mut *m,
            cross: &mut *cross,
        };
        group.pad(L::N);
        group.geometry::<L>(balls.r);
        // A group without intact bonds runs a copy of the laws without the bond block, so that
        // each loop holds only the code it runs.
        let args = (
            &group,
            &mut *contacts,
            &mut *bonds,
            &mut *tallies,
            *coefficients,
            &mut *rolling,
        );
        let g = (args, balls, p, &mut sums, &mut cracks);
        // The rolling copies also carry a deforming cell's field (rare: the others stay lean).
        match (
            group.bonded != 0,
            p.rolling.is_some() || p.cell.is_some(),
            p.hertz,
        ) {
            (true, false, false) => group_laws::<L, true, false, false>(g),
            (false, false, false) => group_laws::<L, false, false, false>(g),
            (true, true, false) => group_laws::<L, true, true, false>(g),
            (false, true, false) => group_laws::<L, false, true, false>(g),
            (true, false, true) => group_laws::<L, true, false, true>(g),
            (false, false, true) => group_laws::<L, false, false, true>(g),
            (true, true, true) => group_laws::<L, true, true, true>(g),
            (false, true, true) => group_laws::<L, false, true, true>(g),
        }
    }
    zero_sums(f, m, &mut zeroed, f.len());
    // Wall contacts the same way: geometry of a group, then the laws of those that touch.
    let mut wgroup = WallGroup::default();
    let massive = p.massive_walls && p.dashpot.is_some();
    let hidden = if p.triangles {
        // A mesh's seams: each ball's history carried from facet to facet first.
        crate::mesh::hand_over(wall_contacts, walls, |i| balls.x.get(i), |i| balls.r[i])
    } else {
        Vec::new()
    };
    for w0 in (0..wall_contacts.len()).step_by(GROUP) {
        let w1 = (w0 + GROUP).min(wall_contacts.len());
        wgroup.len = 0;
        if p.triangles {
            facet_geometry(&mut wgroup, w0..w1, &hidden, wall_contacts, walls, balls);
        } else {
            for (k, c) in wall_contacts.iter_mut().enumerate().take(w1).skip(w0) {
                if let Some(g) = ball_wall_geometry(c, walls, balls) {
                    wgroup.push(k, c, &g);
                }
            }
        }
        wgroup.pad(L::N);
        for l0 in (0..wgroup.len).step_by(L::N) {
            let (g, c) = (&mut wgroup, &mut *wall_contacts);
            // The copies for walls with mass also carry a deforming cell's field.
            match (p.wall_rolling, massive || p.cell.is_some(), p.hertz) {
                (false, false, false) => {
                    wall_lanes::<L, false, false, false>(g, l0, c, walls, balls, p)
                }
                (true, false, false) => {
                    wall_lanes::<L, true, false, false>(g, l0, c, walls, balls, p)
                }
                (false, true, false) => {
                    wall_lanes::<L, false, true, false>(g, l0, c, walls, balls, p)
                }
                (true, true, false) => {
                    wall_lanes::<L, true, true, false>(g, l0, c, walls, balls, p)
                }
                (false, false, true) => {
                    wall_lanes::<L, false, false, true>(g, l0, c, walls, balls, p)
                }
                (true, false, true) => {
                    wall_lanes::<L, true, false, true>(g, l0, c, walls, balls, p)
                }
                (false, true, true) => {
                    wall_lanes::<L, false, true, true>(g, l0, c, walls, balls, p)
                }
                (true, true, true) => wall_lanes::<L, true, true, true>(g, l0, c, walls, balls, p),
            }
        }
        for (j, &k) in wgroup.k[..wgroup.len].iter().enumerate() {
            let c = &wall_contacts[k as usize];
            let (force, torque) = (wgroup.force[j], wgroup.torque[j]);
            let i = c.ball as usize - base;
            f[i] -= force;
            m[i] += torque;
            if c.flags & ACTIVE != 0 {
                let sum = &mut wall_sums[c.wall as usize];
                sum.force += force;
                sum.stiffness += if p.hertz {
                    crate::law::hertz::tangent_normal(c.kn, -c.gap)
                } else {
                    c.kn
                };
                sum.count += 1;
                if p.wall_moments || p.radial_sums {
                    let point = DVec3::new(wgroup.px[j], wgroup.py[j], wgroup.pz[j]);
                    let wall = &walls[c.wall as usize];
                    if p.wall_moments {
                        // The rolling couple on the wall is −M_r (zero without rolling friction).
                        sum.moment += (point - wall.pivot).cross(force) - c.rolling;
                    }
                    if p.radial_sums {
                        sum.radial += wall.shape.outward(point).map_or(0.0, |o| force.dot(o));
                    }
                }
            }
        }
    }
    cracks
}

/// Zeroes the force and moment sums `f`, `m` from `*zeroed` up to `upto` (local indices) and
/// moves the mark there; sums below the mark are left as they are.
#[inline(always)]
fn zero_sums(f: &mut [DVec3], m: &mut [DVec3], zeroed: &mut usize, upto: usize) {
    if upto > *zeroed {
        f[*zeroed..upto].fill(DVec3::ZERO);
        m[*zeroed..upto].fill(DVec3::ZERO);
        *zeroed = upto;
    }
}

/// The engaged contacts of a group, their bond slots, energy tallies, constants and rolling
/// springs.
type GroupArenas<'a> = (
    &'a Engaged,
    &'a mut [BallContact],
    &'a mut [BondSlot],
    &'a mut [Tally],
    &'a [Coefficients],
    &'a mut [RollingSpring],
);

/// The laws of a group's engaged contacts, eight at a time ([`engaged_lanes`]), with or without
/// the bond block and the rolling block, under the linear or the Hertz law.
#[inline(always)]
fn group_laws<L: Lanes, const BONDS: bool, const ROLL: bool, const HERTZ: bool>(
    ((group, contacts, bonds, tallies, coefficients, rolling), balls, p, sums, cracks): (
        GroupArenas,
        &BallView,
        &StepParams,
        &mut BlockSums,
        &mut Vec<Crack>,
    ),
) {
    for l0 in (0..group.len).step_by(L::N) {
        engaged_lanes::<L, BONDS, ROLL, HERTZ>(
            group,
            l0,
            contacts,
            bonds,
            tallies,
            coefficients,
            &mut *rolling,
            balls,
            p,
            sums,
            cracks,
        );
    }
}

/// The geometry of the wall contacts `range` into `wgroup` in a model with triangle walls: as
/// [`ball_wall_geometry`], the contacts `hidden` marks (a mesh's edge and corner contacts that
/// another facet pushes instead, [`crate::mesh::hand_over`]) released first. Kept out of line,
/// so that the step of a model without triangles keeps its own code.
#[inline(never)]
fn facet_geometry(
    wgroup: &mut WallGroup,
    range: std::ops::Range<usize>,
    hidden: &[bool],
    wall_contacts: &mut [WallContact],
    walls: &[Wall],
    balls: &BallView,
) {
    for k in range {
        if hidden[k] {
            crate::contacts::release_wall_contact(&mut wall_contacts[k]);
            continue;
        }
        let c = &mut wall_contacts[k];
        if let Some(g) = ball_wall_geometry(c, walls, balls) {
            wgroup.push(k, c, &g);
        }
    }
}
