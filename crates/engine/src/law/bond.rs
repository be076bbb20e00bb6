//! Parallel bond, Potyondy–Cundall / PFC4 `pb` and PFC5 `linearpbond` (physics.md §3).

use crate::lanes::{Lanes, Real, V3};
use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Strength model of the parallel bond (physics.md §3.4).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub enum BondStrength {
    /// PFC4 `pb` as the paper used it: breaks when σ̄ ≥ σ̄_c (tension) or τ̄ ≥ τ̄_c (shear).
    Pfc4 {
        /// Normal (tensile) strength σ̄_c (`pb_nstren`) [Pa].
        normal_strength: f64,
        /// Shear strength τ̄_c (`pb_sstren`) [Pa].
        shear_strength: f64,
    },
    /// PFC5 `linearpbond`: tension if σ̄ > σ̄_c; else shear if τ̄ > c̄ − σ tan φ̄, σ = −F̄_n/Ā (tension +).
    Pfc5 {
        /// Tensile strength σ̄_c (`pb_ten`) [Pa].
        tensile_strength: f64,
        /// Cohesion c̄ (`pb_coh`) [Pa].
        cohesion: f64,
        /// Friction angle φ̄ (`pb_fa`) [deg].
        friction_angle_deg: f64,
    },
}

/// Parameters of the parallel bond: the model's, shared by its bonds, or one bond's own
/// ([`crate::contacts::BallContact::bond_model`]).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct BondModel {
    /// Radius multiplier λ̄ (`pb_rad`): R̄ = λ̄·min(R_A, R_B) [-].
    pub radius_multiplier: f64,
    /// Normal stiffness per unit area k̄_n (`pb_kn`) [Pa/m].
    pub kn: f64,
    /// Shear stiffness per unit area k̄_s (`pb_ks`) [Pa/m].
    pub ks: f64,
    /// Strength model.
    pub strength: BondStrength,
    /// Moment-contribution factor β̄ (`pb_mfac` / `pb_mcf`), 0 ≤ β̄ ≤ 1 [-].
    pub moment_factor: f64,
}

impl BondModel {
    /// Bond radius R̄ = λ̄·min(R_A, R_B) [m] of a bond between balls of radii `ra` and `rb` [m]
    /// (physics.md §3.1). A bond keeps no radius of its own: it follows the balls' radii.
    #[inline(always)]
    pub fn bond_radius<T: Real>(&self, ra: T, rb: T) -> T {
        BondLaw::splat(self).bond_radius(ra, rb)
    }

    /// The PFC4 strengths (σ̄_c, τ̄_c) [Pa] the fast strength test reads; NaN for the PFC5 form
    /// (a NaN compares false everywhere: the exact test then decides).
    #[inline(always)]
    fn fast_strengths(&self) -> (f64, f64) {
        match self.strength {
            BondStrength::Pfc4 {
                normal_strength,
                shear_strength,
            } => (normal_strength, shear_strength),
            BondStrength::Pfc5 { .. } => (f64::NAN, f64::NAN),
        }
    }
}

/// The parameters of [`BondModel`] that the step reads, for one bond or lanes of bonds
/// ([`Real`]): the model's in every lane, or each lane's bond's own.
#[derive(Debug, Clone, Copy)]
pub struct BondLaw<T> {
    /// Radius multiplier λ̄ (`pb_rad`) [-].
    pub radius_multiplier: T,
    /// Normal stiffness per unit area k̄_n (`pb_kn`) [Pa/m].
    pub kn: T,
    /// Shear stiffness per unit area k̄_s (`pb_ks`) [Pa/m].
    pub ks: T,
    /// Moment-contribution factor β̄ [-].
    pub moment_factor: T,
    /// PFC4 normal strength σ̄_c [Pa]; NaN under the PFC5 form.
    pub normal_strength: T,
    /// PFC4 shear strength τ̄_c [Pa]; NaN under the PFC5 form.
    pub shear_strength: T,
}

impl<T: Real> BondLaw<T> {
    /// The parameters of `model` in every lane.
    #[inline(always)]
    pub fn splat(model: &BondModel) -> Self {
        let (ns, ss) = model.fast_strengths();
        Self {
            radius_multiplier: T::splat(model.radius_multiplier),
            kn: T::splat(model.kn),
            ks: T::splat(model.ks),
            moment_factor: T::splat(model.moment_factor),
            normal_strength: T::splat(ns),
            shear_strength: T::splat(ss),
        }
    }

    /// Bond radius R̄ = λ̄·min(R_A, R_B) [m] (physics.md §3.1).
    #[inline(always)]
    pub fn bond_radius(&self, ra: T, rb: T) -> T {
        self.radius_multiplier * T::select(rb.lt(ra), rb, ra)
    }
}

impl<T: Lanes> BondLaw<T> {
    /// Lane `l` with the parameters of `model(l)`, for `l` below [`Lanes::N`].
    #[inline(always)]
    pub fn lanes<'a>(model: impl Fn(usize) -> &'a BondModel) -> Self {
        let mut v = [[0.0; 8]; 6];
        for l in 0..T::N {
            let m = model(l);
            let (ns, ss) = m.fast_strengths();
            let p = [m.radius_multiplier, m.kn, m.ks, m.moment_factor, ns, ss];
            for (col, x) in v.iter_mut().zip(p) {
                col[l] = x;
            }
        }
        Self {
            radius_multiplier: T::load(&v[0]),
            kn: T::load(&v[1]),
            ks: T::load(&v[2]),
            moment_factor: T::load(&v[3]),
            normal_strength: T::load(&v[4]),
            shear_strength: T::load(&v[5]),
        }
    }
}

/// State of a bond.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
pub enum BondState {
    /// No bond on this contact (pb_state 0).
    Unbonded,
    /// Intact (pb_state 3).
    Bonded,
    /// Broken in tension (pb_state 1).
    BrokenTension,
    /// Broken in shear (pb_state 2).
    BrokenShear,
}

impl BondState {
    /// Name used in output files: `bonded`, `broken_tension`, `broken_shear`.
    pub fn as_str(&self) -> &'static str {
        match self {
            BondState::Unbonded => "unbonded",
            BondState::Bonded => "bonded",
            BondState::BrokenTension => "broken_tension",
            BondState::BrokenShear => "broken_shear",
        }
    }
}

/// The cross-section of a bond of radius R̄ `radius` [m] (one bond or lanes): area Ā = πR̄² [m²]
/// and second moment of area Ī = ¼πR̄⁴ [m⁴] (physics.md §3.1). Computed where needed rather than
/// stored, so that the bond records the cycle streams through stay small.
#[inline(always)]
pub fn section<T: Real>(radius: T) -> (T, T) {
    // The operations, in this order, of the values bonds used to store ((πR̄)·R̄ and ¼π·R̄⁴ with
    // R̄⁴ = (R̄²)²), so that results stay bit for bit what they were.
    let r2 = radius * radius;
    (
        T::splat(PI) * radius * radius,
        T::splat(0.25 * PI) * (r2 * r2),
    )
}

/// One parallel bond: geometry and carried forces and moments (physics.md §3.1–3.2).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct Bond {
    /// State.
    pub state: BondState,
    /// Bond radius R̄ [m].
    pub radius: f64,
    /// Normal force F̄_n (compression +) [N].
    pub fn_: f64,
    /// Shear force on B, F̄_s (⊥ n) [N].
    pub fs: DVec3,
    /// Twisting moment on B about n, M̄_t [N·m].
    pub mt: f64,
    /// Bending moment on B, M̄_b (⊥ n) [N·m].
    pub mb: DVec3,
}

/// The loads of one bond as the contact arena keeps them: F̄_n, F̄_s, M̄_t, M̄_b, 64 bytes, one
/// cache line. The bond's state lives in its contact's flags ([`crate::contacts::HAS_BOND`],
/// [`crate::contacts::INTACT`], [`crate::contacts::SHEAR_BREAK`]) and its radius follows from its
/// balls ([`BondModel::bond_radius`]), so that the step reads one line a bond; [`Bond`] is the
/// whole bond as the simulation hands it out.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
#[repr(C, align(64))]
pub struct BondSlot {
    /// Normal force F̄_n (compression +) [N].
    pub fn_: f64,
    /// Shear force on B, F̄_s (⊥ n) [N].
    pub fs: DVec3,
    /// Twisting moment on B about n, M̄_t [N·m].
    pub mt: f64,
    /// Bending moment on B, M̄_b (⊥ n) [N·m].
    pub mb: DVec3,
}

impl BondSlot {
    /// The slot whose rows are (F̄n, F̄s) `r0` and (M̄t, M̄b) `r1`, as the slot lies in memory.
    #[inline(always)]
    pub fn from_rows(r0: [f64; 4], r1: [f64; 4]) -> Self {
        Self {
            fn_: r0[0],
            fs: DVec3::new(r0[1], r0[2], r0[3]),
            mt: r1[0],
            mb: DVec3::new(r1[1], r1[2], r1[3]),
        }
    }

    /// The slot of a contact without loads: no bond, a new one or a broken one.
    pub const EMPTY: BondSlot = BondSlot {
        fn_: 0.0,
        fs: DVec3::ZERO,
        mt: 0.0,
        mb: DVec3::ZERO,
    };

    /// The whole bond: these loads with `state` and the radius R̄ `radius` [m].
    pub fn bond(&self, state: BondState, radius: f64) -> Bond {
        Bond {
            state,
            radius,
            fn_: self.fn_,
            fs: self.fs,
            mt: self.mt,
            mb: self.mb,
        }
    }
}

/// The forces and moments a bond carries, for one bond or lanes of bonds ([`Real`]); the units and
/// signs of [`Bond`]'s fields.
#[derive(Debug, Clone, Copy)]
pub struct BondLoads<T> {
    /// Normal force F̄_n (compression +) [N].
    pub fn_: T,
    /// Shear force on B, F̄_s [N].
    pub fs: V3<T>,
    /// Twisting moment on B, M̄_t [N·m].
    pub mt: T,
    /// Bending moment on B, M̄_b [N·m].
    pub mb: V3<T>,
}

impl<T: Real> BondLoads<T> {
    /// Incremental update (physics.md §3.2) of a bond of area Ā `area` [m²] and second moment Ī
    /// `inertia` [m⁴]; see [`Bond::update`].
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn update(
        &mut self,
        law: &BondLaw<T>,
        area: T,
        inertia: T,
        n: V3<T>,
        ddn: T,
        dds: V3<T>,
        dtheta: V3<T>,
    ) {
        let (kn, ks) = (law.kn, law.ks);
        let j = T::splat(2.0) * inertia;
        let twist = dtheta.dot(n);
        let bend = dtheta - n.scale(twist);
        self.fn_ = self.fn_ - kn * area * ddn;
        self.fs = self.fs - dds.scale(ks * area);
        self.mt = self.mt - ks * j * twist;
        self.mb = self.mb - bend.scale(kn * inertia);
    }

    /// True where the bond is clearly inside both PFC4 strength limits, decided without square
    /// roots or divisions: σ̄ĀR̄ = −F̄nR̄ + 4β̄|M̄b| < σ̄cĀR̄ and τ̄ĀR̄ = |F̄s|R̄ + 2β̄|M̄t| < τ̄cĀR̄,
    /// squared, with a relative margin so that it never disagrees with the exact test of
    /// [`Bond::check_failure`]. Never true for the PFC5 strength (no fast path).
    #[inline(always)]
    pub fn surely_intact(&self, law: &BondLaw<T>, area: T, radius: T) -> T::Mask {
        const MARGIN: f64 = 1.0 - 1e-9;
        let (ns, ss) = (law.normal_strength, law.shear_strength);
        let (a, r, zero, margin) = (area, radius, T::splat(0.0), T::splat(MARGIN));
        let b = law.moment_factor;
        let p = (ns * a + self.fn_) * r;
        let q = ss * a * r - T::splat(2.0) * b * self.mt.abs();
        p.gt(zero)
            & q.gt(zero)
            & (T::splat(16.0) * b * b * self.mb.dot(self.mb)).lt(p * p * margin)
            & (self.fs.dot(self.fs) * (r * r)).lt(q * q * margin)
    }
}

/// Why a bond broke.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
pub enum CrackMode {
    /// σ̄ reached the tensile strength.
    Tension,
    /// τ̄ reached the shear strength.
    Shear,
}

impl CrackMode {
    /// `tension` or `shear`.
    pub fn as_str(&self) -> &'static str {
        match self {
            CrackMode::Tension => "tension",
            CrackMode::Shear => "shear",
        }
    }
}

impl Bond {
    /// The empty slot of a contact that carries no bond.
    pub const NONE: Bond = Bond {
        state: BondState::Unbonded,
        radius: 0.0,
        fn_: 0.0,
        fs: DVec3::ZERO,
        mt: 0.0,
        mb: DVec3::ZERO,
    };

    /// A new intact bond with zero force, R̄ = λ̄·min(ra, rb) (physics.md §3.1).
    pub fn new(model: &BondModel, ra: f64, rb: f64) -> Self {
        let radius = model.bond_radius(ra, rb);
        Self {
            state: BondState::Bonded,
            radius,
            fn_: 0.0,
            fs: DVec3::ZERO,
            mt: 0.0,
            mb: DVec3::ZERO,
        }
    }

    /// Cross-section area Ā = πR̄² [m²].
    #[inline]
    pub fn area(&self) -> f64 {
        section(self.radius).0
    }

    /// Second moment of area Ī = ¼πR̄⁴ [m⁴].
    #[inline]
    pub fn inertia(&self) -> f64 {
        section(self.radius).1
    }

    /// Polar moment of area J̄ = ½πR̄⁴ [m⁴].
    #[inline]
    pub fn polar(&self) -> f64 {
        2.0 * self.inertia()
    }

    /// True while intact.
    #[inline]
    pub fn is_bonded(&self) -> bool {
        self.state == BondState::Bonded
    }

    /// Incremental force and moment update (physics.md §3.2). `fs` and `mb` must already be rotated
    /// into the current contact plane. `ddn` Δδ_n [m], `dds` Δδ_s [m], `dtheta` Δθ = (ω_B − ω_A)Δt [rad].
    #[inline]
    pub fn update(&mut self, model: &BondModel, n: DVec3, ddn: f64, dds: DVec3, dtheta: DVec3) {
        let mut l = BondLoads {
            fn_: self.fn_,
            fs: self.fs.into(),
            mt: self.mt,
            mb: self.mb.into(),
        };
        let (area, inertia) = section(self.radius);
        l.update(
            &BondLaw::splat(model),
            area,
            inertia,
            n.into(),
            ddn,
            dds.into(),
            dtheta.into(),
        );
        (self.fn_, self.fs, self.mt, self.mb) = (l.fn_, l.fs.into(), l.mt, l.mb.into());
    }

    /// Largest tensile stress σ̄ and shear stress τ̄ at the bond periphery [Pa] (physics.md §3.3):
    /// σ̄ = −F̄_n/Ā + β̄|M̄_b|R̄/Ī and τ̄ = |F̄_s|/Ā + β̄|M̄_t|R̄/J̄, evaluated as
    /// (−F̄_n + 4β̄|M̄_b|/R̄)/Ā and (|F̄_s| + 2β̄|M̄_t|/R̄)/Ā since ĀR̄/Ī = 4/R̄ and ĀR̄/J̄ = 2/R̄.
    #[inline]
    pub fn stresses(&self, model: &BondModel) -> (f64, f64) {
        let inv_r = 1.0 / self.radius;
        let inv_a = inv_r * inv_r * (1.0 / PI);
        let b = model.moment_factor;
        let sigma = (-self.fn_ + 4.0 * b * self.mb.length() * inv_r) * inv_a;
        let tau = (self.fs.length() + 2.0 * b * self.mt.abs() * inv_r) * inv_a;
        (sigma, tau)
    }

    /// Checks the strength (physics.md §3.4); returns the failure mode and (σ̄, τ̄) if the bond breaks.
    #[inline]
    pub fn check_failure(&self, model: &BondModel) -> Option<(CrackMode, f64, f64)> {
        let loads = BondLoads {
            fn_: self.fn_,
            fs: self.fs.into(),
            mt: self.mt,
            mb: self.mb.into(),
        };
        if loads.surely_intact(&BondLaw::splat(model), self.area(), self.radius) {
            return None;
        }
        let (sigma, tau) = self.stresses(model);
        match model.strength {
            BondStrength::Pfc4 {
                normal_strength,
                shear_strength,
            } => {
                if sigma >= normal_strength {
                    Some((CrackMode::Tension, sigma, tau))
                } else if tau >= shear_strength {
                    Some((CrackMode::Shear, sigma, tau))
                } else {
                    None
                }
            }
            BondStrength::Pfc5 {
                tensile_strength,
                cohesion,
                friction_angle_deg,
            } => {
                if sigma > tensile_strength {
                    return Some((CrackMode::Tension, sigma, tau));
                }
                let mean = (-self.fn_ / self.area()).min(tensile_strength);
                let tau_c = cohesion - mean * friction_angle_deg.to_radians().tan();
                (tau > tau_c).then_some((CrackMode::Shear, sigma, tau))
            }
        }
    }

    /// Strain energy E_pb = F̄_n²/(2k̄_nĀ) + |F̄_s|²/(2k̄_sĀ) + M̄_t²/(2k̄_sJ̄) + |M̄_b|²/(2k̄_nĪ) [J] (§8.1).
    pub fn strain_energy(&self, model: &BondModel) -> f64 {
        if !self.is_bonded() {
            return 0.0;
        }
        let a = self.area();
        let i = self.inertia();
        let j = 2.0 * i;
        let q = |x: f64, k: f64| if k > 0.0 { x / (2.0 * k) } else { 0.0 };
        q(self.fn_ * self.fn_, model.kn * a)
            + q(self.fs.length_squared(), model.ks * a)
            + q(self.mt * self.mt, model.ks * j)
            + q(self.mb.length_squared(), model.kn * i)
    }
}

/// A broken bond: one crack of the paper's crack count (physics.md §3.5).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct Crack {
    /// Step at which the bond broke.
    pub step: u64,
    /// Time at which the bond broke [s].
    pub time: f64,
    /// Identifier of ball A (end1).
    pub id1: u64,
    /// Identifier of ball B (end2).
    pub id2: u64,
    /// Contact point at break x_C [m].
    pub position: DVec3,
    /// Failure mode.
    pub mode: CrackMode,
    /// Tensile stress σ̄ at break [Pa].
    pub sigma: f64,
    /// Shear stress τ̄ at break [Pa].
    pub tau: f64,
    /// Strain energy the bond held when it broke [J].
    pub energy: f64,
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn exact(b: &Bond, m: &BondModel) -> Option<CrackMode> {
        let (sigma, tau) = b.stresses(m);
        match m.strength {
            BondStrength::Pfc4 {
                normal_strength,
                shear_strength,
            } => {
                if sigma >= normal_strength {
                    Some(CrackMode::Tension)
                } else if tau >= shear_strength {
                    Some(CrackMode::Shear)
                } else {
                    None
                }
            }
            _ => unreachable!(),
        }
    }

    proptest! {
        /// The square-root-free fast path never disagrees with the exact strength test.
        #[test]
        fn fast_path_agrees_with_exact_test(
            fnr in -2.0f64..2.0, fsr in 0.0f64..2.0, mtr in -2.0f64..2.0, mbr in 0.0f64..2.0,
            beta in 0.0f64..=1.0, ang in 0.0f64..std::f64::consts::TAU,
        ) {
            let m = BondModel {
                radius_multiplier: 0.5,
                kn: 1e6,
                ks: 5e5,
                strength: BondStrength::Pfc4 { normal_strength: 8e3, shear_strength: 4e3 },
                moment_factor: beta,
            };
            let mut b = Bond::new(&m, 0.003, 0.0025);
            let (a, r) = (b.area(), b.radius);
            // Scale each load to the order of its limit so that both sides of the thresholds occur.
            b.fn_ = fnr * 8e3 * a;
            b.fs = DVec3::new(0.0, ang.cos(), ang.sin()) * (fsr * 4e3 * a);
            b.mt = mtr * 4e3 * a * r / 2.0;
            b.mb = DVec3::new(0.0, ang.sin(), -ang.cos()) * (mbr * 8e3 * a * r / 4.0);
            prop_assert_eq!(b.check_failure(&m).map(|x| x.0), exact(&b, &m));
        }
    }
}
