//! The Hertz–Mindlin contact law (PFC5's `hertz` model with its exponent α_h = 3/2; EDEM's and
//! LIGGGHTS's Hertz–Mindlin "no slip"): a normal force that grows as U^{3/2} and a shear spring
//! whose stiffness grows as √U, with the same Coulomb cap, frame rotation and bonds as the linear
//! law.
//!
//! A contact of the convention [`super::linear::StiffnessConvention::Hertz`] keeps two
//! coefficients in the place of its stiffnesses (in [`crate::contacts::Coefficients`] and
//! [`crate::contacts::WallContact`]):
//! - h_n = 2G√(2R̃) / (3(1 − ν)) [N/m^{3/2}], so that F_n = h_n U^{3/2};
//! - h_s = 2√2 G √R̃ / (2 − ν) [N/m^{3/2}], so that the shear stiffness is k_s = h_s √U,
//!
//! with G the shear modulus [Pa], ν Poisson's ratio [-] and R̃ = 2R_A R_B/(R_A + R_B) between
//! balls (PFC5's R̃). These are the textbook forms F_n = (4/3)E*√(R*) U^{3/2} and
//! k_s = 8G*√(R* U) with R* = R̃/2, E* = G/(1 − ν) and G* = G/(2(2 − ν)) for two bodies of one
//! material. A wall is a flat of the balls' material: R* = R, R̃ = 2R (as LIGGGHTS and EDEM
//! take a wall of the particles' material; its own k_n, k_s are not used, its friction is).
//!
//! Each step the law turns them into the secant stiffnesses at the contact's overlap,
//! k_n = h_n √U and k_s = h_s √U, and runs the linear law with them: F_n = k_n U = h_n U^{3/2},
//! F_s ← F_s − k_s Δδ_s (incremental, as PFC5's `hertz`), capped at μF_n. A dashpot's coefficient
//! is taken on the secant stiffness, c = 2β√(m_c k_n) ∝ U^{1/4}: Tsuji's (1992) form, which gives
//! one restitution for every impact velocity.
//!
//! Strain energy: (2/5) F_n U in the normal spring (the work of F_n = h_n U^{3/2}), and
//! |F_s|²/(2k_s) in the shear spring at the current k_s. The shear spring's stiffness changes with
//! the overlap while its force is kept, so this energy is not a potential: a contact loaded in
//! shear and then pressed or released shows the change in the energy balance's residual (as a
//! linear contact whose stiffness is changed by hand).

use crate::lanes::Real;
use serde::{Deserialize, Serialize};

/// What a Hertz contact's shear spring keeps from step to step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ShearHistory {
    /// The force (PFC5's `hertz`, Yade's Mindlin law): F_s ← rot(F_s) − k_s Δδ_s, the force
    /// kept when k_s = h_s √U changes with the overlap.
    #[default]
    Force,
    /// The displacement (EDEM's Hertz–Mindlin, LIGGGHTS's `tangential history`): F_s = −k_s δ_s
    /// with the accumulated δ_s, so the stored force follows the stiffness, scaled by
    /// √(U/U_old) before the step's increment (and δ_s shortened where the Coulomb cap holds the
    /// force, as LIGGGHTS does).
    Displacement,
}

/// The factor √(U/U_old) that carries a stored shear force to this step's stiffness under
/// [`ShearHistory::Displacement`], from the last step's overlap `u_old` and this step's `u` [m]
/// (1 unless both are positive).
#[inline(always)]
pub fn displacement_scale<T: Real>(u_old: T, u: T) -> T {
    let zero = T::splat(0.0);
    let both = u_old.gt(zero) & u.gt(zero);
    // The lanes where the factor is not used may hold anything (their quotient is not read).
    T::select(
        both,
        (u / T::select(both, u_old, T::splat(1.0))).sqrt(),
        T::splat(1.0),
    )
}

/// The coefficients (h_n, h_s) [N/m^{3/2}] of a Hertz contact of effective radius `r_tilde`
/// (R̃ [m]) under shear modulus `g` (G [Pa]) and Poisson's ratio `nu` (ν [-]).
pub fn coefficients(g: f64, nu: f64, r_tilde: f64) -> (f64, f64) {
    let s = (2.0 * r_tilde).sqrt();
    (2.0 * g * s / (3.0 * (1.0 - nu)), 2.0 * g * s / (2.0 - nu))
}

/// PFC5's effective radius R̃ = 2R_A R_B/(R_A + R_B) of two balls [m] (R for equal ones).
pub fn effective_radius(ra: f64, rb: f64) -> f64 {
    if ra == rb {
        ra
    } else {
        2.0 * ra * rb / (ra + rb)
    }
}

/// The secant stiffnesses and dashpot coefficients of Hertz contacts at overlap `overlap` (U [m];
/// none acts at U ≤ 0): (h_n √U, h_s √U, c_n U^{1/4}, c_s U^{1/4}) from the coefficients `hn`,
/// `hs` [N/m^{3/2}] and the dashpot coefficients `cn`, `cs` taken on them [N·s/m^{5/4}].
#[inline(always)]
pub fn secant<T: Real>(hn: T, hs: T, cn: T, cs: T, overlap: T) -> (T, T, T, T) {
    let zero = T::splat(0.0);
    let root = T::select(overlap.gt(zero), overlap, zero).sqrt();
    let quarter = root.sqrt();
    (hn * root, hs * root, cn * quarter, cs * quarter)
}

/// The normal force h_n U^{3/2} [N] at overlap `u` [m] (0 at U ≤ 0).
pub fn normal_force(hn: f64, u: f64) -> f64 {
    if u > 0.0 {
        hn * u * u.sqrt()
    } else {
        0.0
    }
}

/// The tangent normal stiffness dF_n/dU = (3/2) h_n √U [N/m] at overlap `u` [m] (0 at U ≤ 0):
/// what a servo and the timestep take as the contact's stiffness.
pub fn tangent_normal(hn: f64, u: f64) -> f64 {
    1.5 * hn * u.max(0.0).sqrt()
}

/// The secant stiffness h √U [N/m] of coefficient `h` [N/m^{3/2}] at overlap `u` [m] (0 at
/// U ≤ 0): k_n = h_n √U (F_n = k_n U), k_s = h_s √U.
pub fn stiffness_at(h: f64, u: f64) -> f64 {
    h * u.max(0.0).sqrt()
}

/// The strain energy of the normal spring, (2/5) h_n U^{5/2} = (2/5) F_n U [J], at overlap `u`
/// [m].
pub fn normal_energy(hn: f64, u: f64) -> f64 {
    0.4 * normal_force(hn, u) * u.max(0.0)
}

/// The least overlap at which the timestep judges a Hertz contact, as a fraction of its R̃ [-]:
/// its stiffness grows as √U, so a contact that overlaps less (or a ball that touches nothing)
/// is judged as if it were pressed this deep.
pub const REFERENCE_OVERLAP: f64 = 0.02;

/// The deepest overlap δ = (15 m* v²/(16 E* √R*))^{2/5} = (5 m* v²/(4 h_n))^{2/5} [m] of an
/// elastic Hertz impact of `impact` = m* v² [J] (reduced mass times the square of the approach
/// speed) on a contact of coefficient `hn` [N/m^{3/2}].
pub fn impact_overlap(hn: f64, impact: f64) -> f64 {
    if impact > 0.0 && hn > 0.0 {
        (1.25 * impact / hn).powf(0.4)
    } else {
        0.0
    }
}

/// The overlap [m] at which the timestep judges a Hertz contact of coefficient `hn`
/// [N/m^{3/2}] and effective radius `r_tilde` [m] now at overlap `u` [m] and approaching with
/// `impact` = m* v² [J]: the largest of U, [`REFERENCE_OVERLAP`] R̃ and the deepest overlap of an
/// elastic impact at that speed ([`impact_overlap`]). An automatic timestep is chosen again at
/// each neighbour rebuild from the overlaps and velocities of then.
pub fn judged_overlap(hn: f64, r_tilde: f64, u: f64, impact: f64) -> f64 {
    u.max(REFERENCE_OVERLAP * r_tilde)
        .max(impact_overlap(hn, impact))
}

/// The restitution e of a normal impact under Tsuji's dashpot of critical damping ratio `beta`
/// (β [-], mode `full`), which does not depend on the velocity: the exit speed of
/// x'' = −x^{3/2} − 2β x^{1/4} x' from x = 0, x' = 1 (the impact in units of
/// (m v²/h_n)^{2/5} and its time), integrated by RK4 (steps of 2·10⁻⁴, error below 10⁻⁶).
pub fn restitution(beta: f64) -> f64 {
    let f = |x: f64, y: f64| {
        let x = x.max(0.0);
        -x * x.sqrt() - 2.0 * beta * x.sqrt().sqrt() * y
    };
    let (mut x, mut y, h) = (0.0_f64, 1.0_f64, 2e-4);
    // The undamped contact lasts 3.22 units; damping shortens it.
    for _ in 0..200_000 {
        let (k1x, k1y) = (y, f(x, y));
        let (k2x, k2y) = (y + 0.5 * h * k1y, f(x + 0.5 * h * k1x, y + 0.5 * h * k1y));
        let (k3x, k3y) = (y + 0.5 * h * k2y, f(x + 0.5 * h * k2x, y + 0.5 * h * k2y));
        let (k4x, k4y) = (y + h * k3y, f(x + h * k3x, y + h * k3y));
        let nx = x + h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        let ny = y + h / 6.0 * (k1y + 2.0 * k2y + 2.0 * k3y + k4y);
        if nx < 0.0 {
            // The exit, interpolated within the step.
            return -(y + x / (x - nx) * (ny - y));
        }
        (x, y) = (nx, ny);
    }
    0.0
}

/// The critical damping ratio β [-] of Tsuji's dashpot that gives the restitution `e`
/// (0 < e ≤ 1; below [`restitution`]`(0.999)` the largest ratio allowed, 0.999): the inverse of
/// [`restitution`], by bisection to 10⁻¹².
pub fn ratio_for_restitution(e: f64) -> f64 {
    if e >= 1.0 {
        return 0.0;
    }
    let (mut lo, mut hi) = (0.0_f64, 0.999_f64);
    while hi - lo > 1e-12 {
        let mid = 0.5 * (lo + hi);
        if restitution(mid) > e {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coefficients_are_the_textbook_forms() {
        // Two equal balls of one material: E* = E/(2(1 − ν²)), E = 2G(1 + ν), R* = R/2,
        // G* = G/(2(2 − ν)); F_n = (4/3)E*√R* U^{3/2}, k_s = 8G*√(R* U).
        let (g, nu, r) = (1e8, 0.3, 0.004);
        let (hn, hs) = coefficients(g, nu, effective_radius(r, r));
        let e = 2.0 * g * (1.0 + nu);
        let (es, gs, rs) = (e / (2.0 * (1.0 - nu * nu)), g / (2.0 * (2.0 - nu)), r / 2.0);
        assert!((hn / (4.0 / 3.0 * es * rs.sqrt()) - 1.0).abs() < 1e-14);
        assert!((hs / (8.0 * gs * rs.sqrt()) - 1.0).abs() < 1e-14);
        // PFC5's k_s = 2(3G²(1 − ν)R̃)^{1/3}/(2 − ν) F_n^{1/3} at any overlap.
        let u = 1e-5;
        let pfc =
            2.0 * (3.0 * g * g * (1.0 - nu) * r).cbrt() / (2.0 - nu) * normal_force(hn, u).cbrt();
        assert!((stiffness_at(hs, u) / pfc - 1.0).abs() < 1e-13);
        assert_eq!(effective_radius(0.002, 0.006), 0.003);
    }

    #[test]
    fn secant_stiffnesses_give_the_hertz_force_and_vanish_apart() {
        let (hn, hs, cn, cs) = (3.0e6, 2.0e6, 5.0, 4.0);
        let u: f64 = 4e-6;
        let (kn, ks, c_n, c_s) = secant(hn, hs, cn, cs, u);
        assert!((kn * u / normal_force(hn, u) - 1.0).abs() < 1e-15);
        assert_eq!(ks, hs * u.sqrt());
        assert!((c_n / (cn * u.powf(0.25)) - 1.0).abs() < 1e-15);
        assert!((c_s / (cs * u.powf(0.25)) - 1.0).abs() < 1e-15);
        assert_eq!(secant(hn, hs, cn, cs, -1e-6), (0.0, 0.0, 0.0, 0.0));
        // The normal energy is the work of the force: ∫ h_n U^{3/2} dU = (2/5) h_n U^{5/2}.
        let steps = 100_000;
        let du = u / steps as f64;
        let work: f64 = (0..steps)
            .map(|i| normal_force(hn, (i as f64 + 0.5) * du) * du)
            .sum();
        assert!((work / normal_energy(hn, u) - 1.0).abs() < 1e-8);
    }

    #[test]
    fn tsuji_restitution_and_its_inverse() {
        assert!(
            (restitution(0.0) - 1.0).abs() < 1e-6,
            "{}",
            restitution(0.0)
        );
        let e = restitution(0.2);
        // The engine's impact on a wall at β = 0.2 (tests/hertz.rs) rebounds at 0.564843–0.564845.
        assert!((e - 0.564_848).abs() < 2e-6, "{e}");
        for e in [0.3, 0.5, 0.9] {
            let beta = ratio_for_restitution(e);
            assert!((restitution(beta) - e).abs() < 1e-9, "{e}: β {beta}");
        }
        assert_eq!(ratio_for_restitution(1.0), 0.0);
    }
}
