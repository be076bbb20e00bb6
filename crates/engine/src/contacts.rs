//! Contacts in flat arenas and the force–displacement step (physics.md §1.1 step 3, §2, §3).
//!
//! Ball–ball contacts live in one `Vec`, sorted by (end1, end2) ball index; each has a parallel bond
//! slot in a second `Vec` of the same length. Ball–wall contacts live in a third `Vec`, sorted by
//! (ball, wall). A contact exists from the moment its gap is within the detection margin (plus the
//! neighbour skin); its linear part is active only while the balls overlap, its bond while intact.

use crate::lanes::{Real, V3};
use crate::law::bond::{Bond, BondModel, BondSlot, BondState, CrackMode};
use crate::law::damping::Dashpot;
use crate::law::linear::{linear_law, LinearUpdate};
use crate::law::rolling::RollingModel;
use crate::law::FrameRotation;
use crate::walls::Wall;
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// Flag: the linear part was active (overlapping) on the last step.
pub const ACTIVE: u32 = 1;
/// Flag: the contact slid (Coulomb limit reached) on the last step.
pub const SLIP: u32 = 2;
/// Flag: the contact carries a bond slot in use (intact or broken).
pub const HAS_BOND: u32 = 4;
/// Flag: the contact's bond is intact (set with [`HAS_BOND`] when the bond is installed, cleared when
/// it breaks), so that the approach test reads the contact record alone.
pub const INTACT: u32 = 8;
/// Flag: the contact's bond broke in shear (set with the clearing of [`INTACT`]; a broken bond
/// without it broke in tension).
pub const SHEAR_BREAK: u32 = 32;
/// The flags that describe a contact's bond: kept by every update of its other flags.
pub const BOND_FLAGS: u32 = HAS_BOND | INTACT | SHEAR_BREAK;
/// Flag: the pair was found apart and its history cleared ([`release_idle`]); set only there and
/// dropped by every store of an engaged pair, so a pair that stays apart is not cleared again each
/// step (its record, and its cross slot, are left as they are: cleared already).
pub const CLEAN: u32 = 16;

/// [`BallContact::bond_model`] of a bond with the model's parameters.
pub const MODEL_BOND: u32 = u32::MAX;

/// The parameters of every bond: the model's, and the table of bonds' own
/// ([`BallContact::bond_model`]).
#[derive(Debug, Clone, Copy)]
pub struct BondModels<'a> {
    /// The model's parameters ([`crate::config::EngineConfig::bond`]).
    pub model: Option<&'a BondModel>,
    /// The bonds' own parameters ([`crate::sim::State::bond_models`]).
    pub own: &'a [BondModel],
}

impl<'a> BondModels<'a> {
    /// The parameters of the bond of contact `c` (`None`: no bond model).
    #[inline(always)]
    pub fn of(&self, c: &BallContact) -> Option<&'a BondModel> {
        match c.bond_model {
            MODEL_BOND => self.model,
            i => self.own.get(i as usize),
        }
    }
}

/// A ball–ball contact: end1 = ball `a`, end2 = ball `b` (indices, a < b). Only what changes from
/// step to step lives here (72 bytes); the constants of its laws are in [`Coefficients`], kept in a
/// parallel arena, and its normal force follows from the gap ([`BallContact::normal_force`]).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct BallContact {
    /// Index of ball A (end1).
    pub a: u32,
    /// Index of ball B (end2).
    pub b: u32,
    /// Flags ([`ACTIVE`], [`SLIP`], [`HAS_BOND`], [`INTACT`]).
    pub flags: u32,
    /// Where the parameters of the contact's bond are: [`MODEL_BOND`], the model's
    /// ([`crate::config::EngineConfig::bond`]), or the index of the bond's own in
    /// [`crate::sim::State::bond_models`] (it fills the record's padding: still 72 bytes).
    pub bond_model: u32,
    /// Unit normal n from A to B, last step [-].
    pub normal: DVec3,
    /// Gap g = d − (R_A + R_B), last step [m]; +∞ for an unbonded pair found apart (its exact gap is
    /// not computed).
    pub gap: f64,
    /// Linear shear force on B, F_s [N].
    pub fs: DVec3,
}

impl BallContact {
    /// A fresh contact without history.
    pub fn new(a: u32, b: u32) -> Self {
        Self {
            a,
            b,
            flags: 0,
            bond_model: MODEL_BOND,
            normal: DVec3::X,
            gap: f64::INFINITY,
            fs: DVec3::ZERO,
        }
    }

    /// Normal force F_n = k_n U (compression +; 0 without overlap) [N] at the last gap, with the
    /// contact's constants `k`: the force the law gave on the last step (physics.md §2.1); with
    /// `hertz` (the model's [`crate::law::linear::StiffnessConvention::is_hertz`]) h_n U^{3/2}.
    pub fn normal_force(&self, k: &Coefficients, hertz: bool) -> f64 {
        if self.gap >= 0.0 {
            0.0
        } else if hertz {
            crate::law::hertz::normal_force(k.kn, -self.gap)
        } else {
            k.kn * -self.gap
        }
    }

    /// True when the linear part overlaps (U > 0).
    pub fn is_active(&self) -> bool {
        self.flags & ACTIVE != 0
    }

    /// True when the pair was found apart and its history cleared, and has not touched since
    /// (flag [`CLEAN`]).
    pub fn is_clean(&self) -> bool {
        self.flags & CLEAN != 0
    }

    /// State of the contact's bond, from its flags.
    pub fn bond_state(&self) -> BondState {
        match (
            self.flags & HAS_BOND != 0,
            self.flags & INTACT != 0,
            self.flags & SHEAR_BREAK != 0,
        ) {
            (false, _, _) => BondState::Unbonded,
            (true, true, _) => BondState::Bonded,
            (true, false, false) => BondState::BrokenTension,
            (true, false, true) => BondState::BrokenShear,
        }
    }

    /// True while the contact carries an intact bond.
    pub fn is_bonded(&self) -> bool {
        self.flags & INTACT != 0
    }

    /// The whole bond of this contact: its loads `slot`, its state from the flags and its radius
    /// from its parameters in `models` and the balls' radii `radius` [m] ([`Bond::NONE`] without a
    /// bond).
    pub fn bond(&self, slot: &BondSlot, models: &BondModels, radius: &[f64]) -> Bond {
        match (self.flags & HAS_BOND != 0, models.of(self)) {
            (true, Some(m)) => slot.bond(
                self.bond_state(),
                m.bond_radius(radius[self.a as usize], radius[self.b as usize]),
            ),
            _ => Bond::NONE,
        }
    }

    /// Marks the contact's bond broken in `mode` (its loads are cleared by the caller).
    pub fn break_bond(&mut self, mode: CrackMode) {
        self.flags &= !INTACT;
        if mode == CrackMode::Shear {
            self.flags |= SHEAR_BREAK;
        }
    }

    /// True when the linear part slid on the last step.
    pub fn is_sliding(&self) -> bool {
        self.flags & SLIP != 0
    }

    /// Strain energy F_n²/(2k_n) + |F_s|²/(2k_s) [J], with the contact's constants `k`; with
    /// `hertz`, (2/5)F_n U + |F_s|²/(2k_s) at the secant k_s = h_s √U ([`crate::law::hertz`]).
    pub fn strain_energy(&self, k: &Coefficients, hertz: bool) -> f64 {
        let fs = self.fs.length_squared().sqrt();
        if hertz {
            let u = (-self.gap).max(0.0);
            crate::law::hertz::normal_energy(k.kn, u)
                + spring_energy(fs, crate::law::hertz::stiffness_at(k.ks, u))
        } else {
            spring_energy(self.normal_force(k, false), k.kn) + spring_energy(fs, k.ks)
        }
    }
}

/// The constants of a ball–ball contact's laws, set from its balls and the model when the contact
/// is created (the dashpot's whenever the inertial masses may have changed). Kept beside the
/// contact arena (one per contact, same order): the step reads them only for engaged contacts, and
/// not at all when every contact has the same ones.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct Coefficients {
    /// Normal stiffness k_n [N/m].
    pub kn: f64,
    /// Shear stiffness k_s [N/m].
    pub ks: f64,
    /// Friction coefficient μ [-].
    pub mu: f64,
    /// Normal dashpot coefficient c_n = 2β_n√(m_c k_n) [N·s/m] (0 without dashpots).
    pub cn: f64,
    /// Shear dashpot coefficient c_s = 2β_s√(m_c k_s) [N·s/m].
    pub cs: f64,
}

impl Coefficients {
    /// The constants of a linear contact without dashpot.
    pub fn new(kn: f64, ks: f64, mu: f64) -> Self {
        Self {
            kn,
            ks,
            mu,
            cn: 0.0,
            cs: 0.0,
        }
    }

    /// The shear stiffness k_s [N/m] at the gap `gap` [m]: the contact's own, or with `hertz`
    /// the secant h_s √U ([`crate::law::hertz`]).
    pub fn shear_stiffness(&self, gap: f64, hertz: bool) -> f64 {
        if hertz {
            crate::law::hertz::stiffness_at(self.ks, -gap)
        } else {
            self.ks
        }
    }

    /// The one set every contact of `all` shares bit for bit, if there is one (and `all` is not
    /// empty).
    pub fn shared(all: &[Coefficients]) -> Option<Coefficients> {
        let first = *all.first()?;
        let same = |a: f64, b: f64| a.to_bits() == b.to_bits();
        all.iter()
            .all(|c| {
                same(c.kn, first.kn)
                    & same(c.ks, first.ks)
                    & same(c.mu, first.mu)
                    & same(c.cn, first.cn)
                    & same(c.cs, first.cs)
            })
            .then_some(first)
    }
}

/// The energy a ball–ball contact has dissipated so far, kept beside the contact arena (one per
/// contact, same order) so that the records the cycle streams through stay small.
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize, PartialEq)]
pub struct Tally {
    /// By friction slip [J].
    pub slip: f64,
    /// By the dashpot [J].
    pub dashpot: f64,
}

/// A ball–wall contact: end1 = ball, end2 = wall.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct WallContact {
    /// Ball index.
    pub ball: u32,
    /// Wall index.
    pub wall: u32,
    /// Flags ([`ACTIVE`], [`SLIP`]).
    pub flags: u32,
    /// Unit normal from the ball to the wall [-].
    pub normal: DVec3,
    /// Gap g = distance to the wall − R [m], last step; positive (+∞ once the ball has left the wall,
    /// its exact value is then not kept) while the ball does not touch the wall.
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
    /// Energy dissipated by friction slip so far [J].
    pub slip_energy: f64,
    /// Energy dissipated by the dashpot so far [J].
    pub dashpot_energy: f64,
    /// Rolling moment M_r on the ball, ⊥ n ([`crate::law::rolling`]; zero unless the wall has
    /// rolling friction) [N·m].
    #[serde(default)]
    pub rolling: DVec3,
    /// Energy dissipated by rolling slip so far [J].
    #[serde(default)]
    pub rolling_slip: f64,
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
            slip_energy: 0.0,
            dashpot_energy: 0.0,
            rolling: DVec3::ZERO,
            rolling_slip: 0.0,
        }
    }

    /// True when the ball overlaps the wall.
    pub fn is_active(&self) -> bool {
        self.flags & ACTIVE != 0
    }

    /// True when the contact slid (Coulomb limit) on the last step.
    pub fn is_sliding(&self) -> bool {
        self.flags & SLIP != 0
    }

    /// Strain energy F_n²/(2k_n) + |F_s|²/(2k_s) [J]; with `hertz` (the model's
    /// [`crate::law::linear::StiffnessConvention::is_hertz`]), (2/5)F_n U + |F_s|²/(2k_s) at the
    /// secant k_s = h_s √U ([`crate::law::hertz`]).
    pub fn strain_energy(&self, hertz: bool) -> f64 {
        if hertz {
            let u = (-self.gap).max(0.0);
            0.4 * self.fn_ * u + spring_energy(self.fs.length(), self.shear_stiffness(hertz))
        } else {
            spring_energy(self.fn_, self.kn) + spring_energy(self.fs.length(), self.ks)
        }
    }

    /// The shear stiffness k_s [N/m] at the last gap: the contact's own, or with `hertz` the
    /// secant h_s √U.
    pub fn shear_stiffness(&self, hertz: bool) -> f64 {
        if hertz {
            crate::law::hertz::stiffness_at(self.ks, -self.gap)
        } else {
            self.ks
        }
    }

    /// Strain energy of the rolling spring ½|M_r|²/k_r, k_r = k_s R² with the ball's radius
    /// `radius` [m] and k_s at the last gap ([`WallContact::shear_stiffness`]) [J].
    pub fn rolling_energy(&self, radius: f64, hertz: bool) -> f64 {
        crate::law::rolling::rolling_strain_energy(
            self.rolling,
            crate::law::rolling::rolling_stiffness(self.shear_stiffness(hertz), radius),
        )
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
    pub x: Column<'a>,
    /// Velocities at t − Δt/2 [m/s].
    pub v: Column<'a>,
    /// Angular velocities at t − Δt/2 [rad/s].
    pub w: Column<'a>,
    /// Radii [m].
    pub r: &'a [f64],
    /// The masses the dashpots act on [kg]: the inertial masses, a clump member's its clump's
    /// (for the dashpot contact mass).
    pub m: &'a [f64],
    /// Ball identifiers (for crack records).
    pub id: &'a [u64],
    /// The balls' own rolling friction coefficients μ_r (NaN: the model's) [-], where some ball
    /// has one in a model with rolling resistance; `None`: every contact takes the model's.
    pub rolling_friction: Option<&'a [f64]>,
}

impl BallView<'_> {
    /// Puts the position, velocity and angular velocity of ball `i` (and its radius with
    /// `radius`) on their way to the cache. Only a hint: no effect on results.
    #[inline(always)]
    pub fn prefetch(&self, i: usize, radius: bool) {
        #[cfg(target_arch = "x86_64")]
        {
            use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
            let i = i.min(self.r.len().saturating_sub(1));
            for p in [self.x.as_ptr(), self.v.as_ptr(), self.w.as_ptr()] {
                // SAFETY: i is below the length of each column (as long as the radii), or 0 of
                // an empty one, whose address a prefetch may take; a prefetch only hints.
                unsafe { _mm_prefetch::<_MM_HINT_T0>(p.wrapping_add(i) as *const i8) };
            }
            if radius {
                // SAFETY: as above.
                unsafe {
                    _mm_prefetch::<_MM_HINT_T0>(self.r.as_ptr().wrapping_add(i) as *const i8)
                };
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        let _ = (i, radius);
    }
}

/// A ball array that every thread of the step's pass reads while each block's law of motion
/// updates its own balls in place ([`crate::pass`]: a block's balls move only once every block whose
/// contact laws read them is done, so no read ever meets a write). It holds the array's exclusive
/// borrow for its lifetime; reads go through [`Column::get`] and raw pointers, never through a
/// shared reference that a block's update could invalidate.
#[derive(Debug, Clone, Copy)]
pub struct Column<'a> {
    ptr: *mut DVec3,
    len: usize,
    _borrow: std::marker::PhantomData<&'a mut [DVec3]>,
}

// SAFETY: a `Column` is only read, and written block by block under the pass's ordering (see the
// type's documentation); `DVec3` is plain data.
unsafe impl Send for Column<'_> {}
// SAFETY: as above.
unsafe impl Sync for Column<'_> {}

impl<'a> Column<'a> {
    /// The column of `v`, borrowed exclusively for `'a`.
    pub fn new(v: &'a mut [DVec3]) -> Self {
        Self {
            ptr: v.as_mut_ptr(),
            len: v.len(),
            _borrow: std::marker::PhantomData,
        }
    }

    /// Number of balls.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True when there are no balls.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Ball `i`'s value (panics when out of range).
    #[inline(always)]
    pub fn get(&self, i: usize) -> DVec3 {
        assert!(i < self.len, "ball index {i} out of range ({})", self.len);
        // SAFETY: in range; no block's update overlaps this read (type documentation).
        unsafe { self.ptr.add(i).read() }
    }

    /// The first element, for gathers (every offset is checked against [`Column::len`]).
    pub fn as_ptr(&self) -> *const DVec3 {
        self.ptr
    }

    /// Balls `range` for their block's law of motion to update in place.
    ///
    /// # Safety
    /// No other thread may read or write these balls while the slice lives (the pass's ordering),
    /// and no two slices of one column may overlap.
    pub(crate) unsafe fn block_mut(&self, range: std::ops::Range<usize>) -> &'a mut [DVec3] {
        assert!(range.start <= range.end && range.end <= self.len);
        // SAFETY: in range; exclusive by the caller's contract.
        unsafe { std::slice::from_raw_parts_mut(self.ptr.add(range.start), range.len()) }
    }
}

/// Everything else the ball–ball force step needs.
pub struct StepParams<'a> {
    /// Timestep Δt [s].
    pub dt: f64,
    /// Current step number (for crack records).
    pub step: u64,
    /// Current time [s].
    pub time: f64,
    /// The bonds' parameters: the model's, if bonds exist, and the bonds' own (an empty table:
    /// every bond has the model's, and the step reads no contact's [`BallContact::bond_model`]).
    pub bonds: BondModels<'a>,
    /// Dashpot, if any.
    pub dashpot: Option<&'a Dashpot>,
    /// Book the dissipated energies.
    pub track_energy: bool,
    /// The constants every ball–ball contact shares, when they all share one set (the arena of
    /// [`Coefficients`] is then not read).
    pub shared: Option<Coefficients>,
    /// Some wall of the model turns (the wall laws then read the walls' angular velocities).
    pub turning_walls: bool,
    /// Some cylinder's radius changes (the wall laws then add its surface's radial motion).
    pub moving_tubes: bool,
    /// Some wall has mass (the dashpots of its contacts then take the reduced mass of the ball
    /// and the wall, m_b m_w/(m_b + m_w), as contact mass).
    pub massive_walls: bool,
    /// Some wall is a triangle (a mesh's facets: the rule of [`crate::mesh`] then picks which
    /// facet pushes a ball at an edge or a corner they share).
    pub triangles: bool,
    /// Sum the walls' moments about their pivots ([`crate::Simulation::set_wall_moments`], or
    /// some wall turns).
    pub wall_moments: bool,
    /// Sum the cylinders' radial forces (the model has a cylinder).
    pub radial_sums: bool,
    /// The rolling resistance of the ball–ball contacts, if any (their rolling springs are then
    /// in the step's arena).
    pub rolling: Option<RollingModel>,
    /// Some wall has rolling friction (the wall laws then load their contacts' rolling springs).
    pub wall_rolling: bool,
    /// The contacts follow the Hertz–Mindlin law ([`crate::law::hertz`]): their constants are
    /// the coefficients h_n, h_s of √U, turned into stiffnesses at each step's overlap.
    pub hertz: bool,
    /// Under the Hertz law, the shear springs keep their displacement, not their force
    /// ([`crate::law::hertz::ShearHistory::Displacement`]).
    pub hertz_displacement: bool,
    /// The paths of a model far larger than a processor's caches ([`PREFETCH_ARENA`],
    /// [`crate::blocks::set_large_model`]): prefetch the contact records ahead of the one-contact
    /// approach test (the four-lane path's; the eight-lane test always prefetches), and, on one
    /// thread, move each block's balls right after its own contact laws ([`crate::pass`]).
    pub prefetch: bool,
    /// The minimum-image rule of a model with periodic boundaries ([`crate::periodic`]).
    pub periodic: Option<crate::periodic::Image>,
    /// The strain rates and centre of a deforming periodic cell ([`crate::cell`]): the laws add
    /// the homogeneous field's relative velocity.
    pub cell: Option<crate::cell::CellRate>,
}

/// Above this size of the ball–ball contact arena [bytes] the approach test prefetches the
/// records ahead (measured with `bench/ab.sh`: a gain at N = 200,000, a loss at 2,000 and 20,000)
/// and each block is moved right after its contact laws (BENCHMARKS.md, 2026-12-25).
pub const PREFETCH_ARENA: usize = 16 << 20;

/// The first half of a ball–ball contact's update: the centre-to-centre vector d = x_B − x_A [m],
/// whether the pair carries an intact bond, and whether it is engaged (overlapping or touching, or
/// bonded). Only the squared distance is computed here; the normal and the gap of engaged pairs
/// follow in lanes ([`pair_geometry`]).
#[inline(always)]
pub fn ball_ball_approach(c: &BallContact, balls: &BallView) -> (DVec3, bool, bool) {
    approach_with(c, balls, |d| d)
}

/// [`ball_ball_approach`] in a model with periodic boundaries: d is the nearest image of
/// x_B − x_A ([`crate::periodic::Image::nearest`]).
#[inline(always)]
pub fn ball_ball_approach_periodic(
    c: &BallContact,
    balls: &BallView,
    image: &crate::periodic::Image,
) -> (DVec3, bool, bool) {
    approach_with(c, balls, |d| image.nearest(d))
}

/// [`ball_ball_approach`] with the centre-to-centre vector taken through `image`.
#[inline(always)]
fn approach_with(
    c: &BallContact,
    balls: &BallView,
    image: impl Fn(DVec3) -> DVec3,
) -> (DVec3, bool, bool) {
    let (ia, ib) = (c.a as usize, c.b as usize);
    let rsum = balls.r[ia] + balls.r[ib];
    let d = image(balls.x.get(ib) - balls.x.get(ia));
    let bonded = c.flags & INTACT != 0;
    // Apart only when |d|² > (R_A + R_B)²: a NaN distance counts as engaged (and fails later).
    let apart = d.length_squared() > rsum * rsum;
    (d, bonded, bonded || !apart)
}

/// A pair that is apart and unbonded exerts nothing: its linear history is cleared (the strain
/// energy of its last overlapping step is already in the balls' kinetic energy: no loss to book)
/// and its gap is set to +∞ (not computed), and it is flagged [`CLEAN`], so that the approach test
/// passes it over while it stays apart.
#[inline(always)]
pub fn release_idle(c: &mut BallContact) {
    if c.flags & (ACTIVE | SLIP) != 0 || c.fs != DVec3::ZERO {
        c.flags &= !(ACTIVE | SLIP);
        c.fs = DVec3::ZERO;
    }
    if c.gap != f64::INFINITY {
        c.gap = f64::INFINITY;
    }
    c.flags |= CLEAN;
}

/// Unit normal n = d/|d| from A to B [-] and gap g = |d| − R_A − R_B [m] of an engaged pair with
/// centre-to-centre vector `d` (one contact or lanes).
#[inline(always)]
pub fn pair_geometry<T: Real>(d: V3<T>, ra: T, rb: T) -> (V3<T>, T) {
    let dist = d.dot(d).sqrt();
    (d.scale(T::splat(1.0) / dist), dist - ra - rb)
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
    let xa = balls.x.get(c.ball as usize);
    let (point, dist) = match walls[c.wall as usize].shape.closest_point(xa) {
        Some((cp, _)) => (cp, (cp - xa).length()),
        None => (xa, f64::INFINITY),
    };
    let gap = dist - balls.r[c.ball as usize];
    if gap > 0.0 || dist == 0.0 {
        release_wall_contact(c);
        return None;
    }
    Some(WallGeometry { point, dist, gap })
}

/// Clears a ball–wall contact that does not act this step (nothing acts; no history is kept).
#[inline(always)]
pub fn release_wall_contact(c: &mut WallContact) {
    // Written only when they change, so that the cache lines of idle contacts stay clean.
    if c.flags != 0 || c.fn_ != 0.0 || c.fs != DVec3::ZERO || c.rolling != DVec3::ZERO {
        c.flags = 0;
        c.fn_ = 0.0;
        c.fs = DVec3::ZERO;
        c.rolling = DVec3::ZERO;
    }
    if c.gap <= 0.0 {
        c.gap = f64::INFINITY;
    }
}

/// What the law of a ball touching a wall reads (one contact or lanes).
#[derive(Debug, Clone, Copy)]
pub struct WallState<T: Real> {
    /// Ball centre x_A [m].
    pub xa: V3<T>,
    /// Contact point x_C on the wall [m].
    pub cp: V3<T>,
    /// Distance |x_C − x_A| [m].
    pub dist: T,
    /// Gap g = distance − R [m] (≤ 0).
    pub gap: T,
    /// Unit normal of the last step [-].
    pub n0: V3<T>,
    /// The contact touched on the last step.
    pub active: T::Mask,
    /// Shear force of the last step [N].
    pub fs: V3<T>,
    /// Ball velocity [m/s].
    pub va: V3<T>,
    /// Ball angular velocity [rad/s].
    pub wa: V3<T>,
    /// Velocity of the wall at the contact point [m/s].
    pub vw: V3<T>,
    /// Angular velocity of the wall [rad/s]; `None` where no wall of the model turns (the contact
    /// frame then spins with the ball alone, as it always did).
    pub ww: Option<V3<T>>,
    /// Normal stiffness k_n [N/m].
    pub kn: T,
    /// Shear stiffness k_s [N/m].
    pub ks: T,
    /// Friction coefficient μ [-].
    pub mu: T,
    /// Inertial mass of the ball (the contact mass) [kg].
    pub m: T,
}

/// What the law of a ball touching a wall gives.
#[derive(Debug, Clone, Copy)]
pub struct WallLaw<T: Real> {
    /// The linear part.
    pub lin: LinearUpdate<T>,
    /// Unit normal from the ball to the wall [-].
    pub n: V3<T>,
    /// Total force on the wall [N].
    pub force: V3<T>,
    /// Moment on the ball about its centre [N·m].
    pub torque: V3<T>,
    /// Dashpot power × Δt, F_d·v_rel Δt [J].
    pub dashpot_work: T,
    /// The contact frame's rotation of this step.
    pub rot: FrameRotation<T>,
}

/// The law of a ball touching a wall (physics.md §2, §1.3): the linear law with its frame
/// rotation, and the dashpot. One contact or lanes of contacts; the slip energy only with
/// `energy` (see [`linear_law`]).
#[inline(always)]
pub fn wall_law<T: Real>(
    s: &WallState<T>,
    dt: f64,
    dashpot: Option<&Dashpot>,
    energy: bool,
) -> WallLaw<T> {
    let dt = T::splat(dt);
    let r = s.cp - s.xa;
    let n = r.scale(T::splat(1.0) / s.dist);
    let n0 = V3::select(s.active, s.n0, n);
    let vrel = s.vw - (s.va + s.wa.cross(r));
    let vn = vrel.dot(n);
    let vs = vrel - n.scale(vn);
    // The contact frame spins by the mean of the two bodies' spins about n (physics.md §3.6).
    let spin = match s.ww {
        Some(ww) => T::splat(0.5) * (s.wa + ww).dot(n) * dt,
        None => T::splat(0.5) * s.wa.dot(n) * dt,
    };
    let rot = FrameRotation::of(n0, n, spin);
    let rotated = rot.rotate(s.fs);
    let fs_rot = V3::select(s.fs.is_zero(), V3::splat(0.0), rotated);
    let lin = linear_law(
        s.kn,
        s.ks,
        s.mu,
        -s.gap,
        fs_rot,
        vs.scale(dt),
        vn * dt,
        !s.active,
        energy,
    );
    let mut force = n.scale(lin.fn_) + lin.fs;
    let mut dashpot_work = T::splat(0.0);
    if let Some(dp) = dashpot {
        let (cn, cs) = dp.coefficients_lanes(s.m, s.kn, s.ks);
        let fd = dp.force_lanes(n, vn, vs, cn, cs, lin.fn_, lin.slip);
        dashpot_work = fd.dot(vrel) * dt;
        force = force + fd;
    }
    WallLaw {
        lin,
        n,
        force,
        torque: r.cross(-force),
        dashpot_work,
        rot,
    }
}

#[cfg(test)]
mod tests {
    use super::Coefficients;

    #[test]
    fn shared_constants_only_when_every_contact_has_the_same_bits() {
        let k = Coefficients::new(2e4, 1e4, 0.6);
        assert_eq!(Coefficients::shared(&[]), None);
        assert_eq!(Coefficients::shared(&[k, k, k]), Some(k));
        let mut other = k;
        other.cs = 1e-3;
        assert_eq!(Coefficients::shared(&[k, other, k]), None);
        // Equal values with other bits (−0 and +0) are not shared: the step must see each one.
        let (mut pos, mut neg) = (k, k);
        (pos.cn, neg.cn) = (0.0, -0.0);
        assert_eq!(Coefficients::shared(&[pos, neg]), None);
    }
}
