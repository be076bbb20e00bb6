//! Micro–macro conversions: contact and bond stiffness from moduli and back (physics.md §2.2, §3.1, §7).
//!
//! Contact normal stiffness k_n [N/m] from a contact modulus E_c [Pa], under the conventions of §2.2:
//! - **contact**: k_n is given directly (how the paper's Table 1 is reproduced);
//! - **ball_series** (PFC4, P&C04): each ball carries k = 4R·E_c and the contact is their series sum
//!   k_A k_B/(k_A + k_B), so two equal balls give 2R·E_c; a wall's own k_n joins in series too;
//! - **deformability** (PFC5 `deformability`): k_n = A·E_c/L with A = π·min(R_A, R_B)², L = R_A + R_B
//!   (equal balls: πRE_c/2); ball–wall has L = R, so k_n = πRE_c;
//! - **paper_eq6** (the paper's Eq. 3 with Eq. 6): k_n = A·E_c/L with A = π·min R² and L = 2R̄ = 2λ̄·min R.
//!
//! Shear stiffness k_s = k_n/κ with the stiffness ratio κ = k_n/k_s (2 in Table 1).
//!
//! Parallel-bond stiffness k̄_n [Pa/m] = Ē/L from the bond modulus Ē [Pa], with L = R_A + R_B (standard,
//! PFC5 `pb_deformability`, P&C04) or L = 2R̄ (paper Eq. 6); bond radius R̄ = λ̄·min(R_A, R_B) (Eq. 5).

use serde::{Deserialize, Serialize};

use crate::error::{check_positive, AnalysisError, Result};

use std::f64::consts::PI;

const RA: &str = "R_A (radius of ball A) [m]";
const RB: &str = "R_B (radius of ball B) [m]";
const EC: &str = "E_c (contact modulus) [Pa]";
const LAMBDA: &str = "λ̄ (bond radius multiplier) [-]";
const KN: &str = "k_n (contact normal stiffness) [N/m]";

/// How the contact normal stiffness k_n is specified (physics.md §2.2, `stiffness_input`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NormalStiffnessInput {
    /// k_n [N/m] given directly, the same on every contact.
    Contact {
        /// Contact normal stiffness k_n [N/m].
        kn: f64,
    },
    /// PFC4 ball stiffness k = 4R·E_c per ball, combined in series at the contact.
    BallSeries {
        /// Contact modulus E_c [Pa].
        modulus: f64,
    },
    /// PFC5 `deformability`: k_n = π·min(R_A,R_B)²·E_c/(R_A + R_B); ball–wall k_n = πRE_c.
    Deformability {
        /// Contact modulus E_c [Pa].
        modulus: f64,
    },
    /// Paper Eq. (3) with (6): k_n = π·min R²·E_c/(2λ̄·min R) = π·min R·E_c/(2λ̄).
    PaperEq6 {
        /// Contact modulus E_c [Pa].
        modulus: f64,
        /// Bond radius multiplier λ̄ [-].
        lambda: f64,
    },
}

/// The second piece of a contact (end 2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Partner {
    /// A ball of the given radius R_B [m].
    Ball {
        /// Radius R_B [m].
        radius: f64,
    },
    /// A wall (curvature 0).
    Wall {
        /// The wall's own normal stiffness [N/m], joined in series with the ball's 4R·E_c; needed only by
        /// [`NormalStiffnessInput::BallSeries`].
        kn: Option<f64>,
    },
}

/// Which length L the bond stiffness k̄_n = Ē/L uses (physics.md §3.1, §7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BondLength {
    /// L = R_A + R_B (PFC5 `pb_deformability`, P&C04).
    Standard,
    /// L = 2R̄ = 2λ̄·min(R_A, R_B) (paper Eq. 6).
    PaperEq6,
}

/// Series combination k_A k_B/(k_A + k_B) [N/m] of two springs k_A, k_B [N/m] (PFC4 ball stiffnesses).
///
/// # Errors
/// A stiffness that is not finite and positive.
pub fn series_stiffness(k_a: f64, k_b: f64) -> Result<f64> {
    check_positive("k_A (stiffness of end 1) [N/m]", k_a)?;
    check_positive("k_B (stiffness of end 2) [N/m]", k_b)?;
    Ok(k_a * k_b / (k_a + k_b))
}

/// PFC4 / P&C04 ball-level normal stiffness k = 4R·E_c [N/m] of a ball of radius R [m] (3D).
///
/// # Errors
/// R or E_c not finite and positive.
pub fn ball_kn_pfc4(radius: f64, modulus: f64) -> Result<f64> {
    check_positive("R (ball radius) [m]", radius)?;
    check_positive(EC, modulus)?;
    Ok(4.0 * radius * modulus)
}

/// Contact k_n [N/m] of two PFC4 balls (radii R_A, R_B [m]) with ball stiffness 4R·E_c in series:
/// 4E_c·R_A R_B/(R_A + R_B); equal balls give 2R·E_c.
///
/// # Errors
/// A radius or E_c not finite and positive.
pub fn kn_ball_series(r_a: f64, r_b: f64, modulus: f64) -> Result<f64> {
    check_positive(RA, r_a)?;
    check_positive(RB, r_b)?;
    series_stiffness(ball_kn_pfc4(r_a, modulus)?, ball_kn_pfc4(r_b, modulus)?)
}

/// Inverse of [`kn_ball_series`]: E_c [Pa] = k_n (R_A + R_B)/(4 R_A R_B).
///
/// # Errors
/// k_n or a radius not finite and positive.
pub fn modulus_from_kn_ball_series(kn: f64, r_a: f64, r_b: f64) -> Result<f64> {
    check_positive(KN, kn)?;
    check_positive(RA, r_a)?;
    check_positive(RB, r_b)?;
    Ok(kn * (r_a + r_b) / (4.0 * r_a * r_b))
}

/// PFC5 `deformability`, ball–ball: k_n [N/m] = π·min(R_A,R_B)²·E_c/(R_A + R_B); equal balls give πRE_c/2.
///
/// # Errors
/// A radius or E_c not finite and positive.
pub fn kn_deformability(r_a: f64, r_b: f64, modulus: f64) -> Result<f64> {
    check_positive(RA, r_a)?;
    check_positive(RB, r_b)?;
    check_positive(EC, modulus)?;
    let r = r_a.min(r_b);
    Ok(PI * r * r * modulus / (r_a + r_b))
}

/// Inverse of [`kn_deformability`]: E_c [Pa] = k_n (R_A + R_B)/(π·min R²).
///
/// # Errors
/// k_n or a radius not finite and positive.
pub fn modulus_from_kn_deformability(kn: f64, r_a: f64, r_b: f64) -> Result<f64> {
    check_positive(KN, kn)?;
    check_positive(RA, r_a)?;
    check_positive(RB, r_b)?;
    let r = r_a.min(r_b);
    Ok(kn * (r_a + r_b) / (PI * r * r))
}

/// PFC5 `deformability`, ball–wall (the wall adds no length, L = R): k_n [N/m] = πR·E_c.
///
/// # Errors
/// R or E_c not finite and positive.
pub fn kn_deformability_wall(radius: f64, modulus: f64) -> Result<f64> {
    check_positive("R (ball radius) [m]", radius)?;
    check_positive(EC, modulus)?;
    Ok(PI * radius * modulus)
}

/// Inverse of [`kn_deformability_wall`]: E_c [Pa] = k_n/(πR).
///
/// # Errors
/// k_n or R not finite and positive.
pub fn modulus_from_kn_deformability_wall(kn: f64, radius: f64) -> Result<f64> {
    check_positive(KN, kn)?;
    check_positive("R (ball radius) [m]", radius)?;
    Ok(kn / (PI * radius))
}

/// Paper Eq. (3) with Eq. (6): k_n [N/m] = π·min R²·E_c/L with L = 2λ̄·min R, i.e. π·min(R_A,R_B)·E_c/(2λ̄).
///
/// # Errors
/// A radius, E_c or λ̄ not finite and positive.
pub fn kn_paper_eq6(r_a: f64, r_b: f64, lambda: f64, modulus: f64) -> Result<f64> {
    check_positive(RA, r_a)?;
    check_positive(RB, r_b)?;
    check_positive(LAMBDA, lambda)?;
    check_positive(EC, modulus)?;
    Ok(PI * r_a.min(r_b) * modulus / (2.0 * lambda))
}

/// Inverse of [`kn_paper_eq6`]: E_c [Pa] = 2λ̄·k_n/(π·min R).
///
/// # Errors
/// k_n, a radius or λ̄ not finite and positive.
pub fn modulus_from_kn_paper_eq6(kn: f64, r_a: f64, r_b: f64, lambda: f64) -> Result<f64> {
    check_positive(KN, kn)?;
    check_positive(RA, r_a)?;
    check_positive(RB, r_b)?;
    check_positive(LAMBDA, lambda)?;
    Ok(2.0 * lambda * kn / (PI * r_a.min(r_b)))
}

/// Contact normal stiffness k_n [N/m] of ball A (radius `radius_a` [m]) against `partner` under `input`.
///
/// For a wall: `Contact` returns k_n as given, `BallSeries` joins 4R·E_c with the wall's own k_n in series,
/// `Deformability` gives πR·E_c, `PaperEq6` gives πR·E_c/(2λ̄) (R̄ uses the ball only).
///
/// # Errors
/// Non-positive or non-finite values, or `BallSeries` against a wall without the wall's k_n.
pub fn contact_normal_stiffness(
    input: NormalStiffnessInput,
    radius_a: f64,
    partner: Partner,
) -> Result<f64> {
    check_positive(RA, radius_a)?;
    match (input, partner) {
        (NormalStiffnessInput::Contact { kn }, _) => {
            check_positive(KN, kn)?;
            Ok(kn)
        }
        (NormalStiffnessInput::BallSeries { modulus }, Partner::Ball { radius }) => {
            kn_ball_series(radius_a, radius, modulus)
        }
        (NormalStiffnessInput::BallSeries { modulus }, Partner::Wall { kn }) => match kn {
            Some(kw) => series_stiffness(ball_kn_pfc4(radius_a, modulus)?, kw),
            None => Err(AnalysisError::Degenerate {
                quantity: "wall k_n (wall normal stiffness) [N/m]".to_owned(),
                reason: "the ball_series convention needs the wall's own k_n to combine in series; none given"
                    .to_owned(),
            }),
        },
        (NormalStiffnessInput::Deformability { modulus }, Partner::Ball { radius }) => {
            kn_deformability(radius_a, radius, modulus)
        }
        (NormalStiffnessInput::Deformability { modulus }, Partner::Wall { .. }) => {
            kn_deformability_wall(radius_a, modulus)
        }
        (NormalStiffnessInput::PaperEq6 { modulus, lambda }, Partner::Ball { radius }) => {
            kn_paper_eq6(radius_a, radius, lambda, modulus)
        }
        (NormalStiffnessInput::PaperEq6 { modulus, lambda }, Partner::Wall { .. }) => {
            kn_paper_eq6(radius_a, radius_a, lambda, modulus)
        }
    }
}

/// Shear stiffness k_s [N/m] (or [Pa/m] for a bond) = k_n/κ, with κ = k_n/k_s [-] the stiffness ratio.
///
/// # Errors
/// k_n or κ not finite and positive.
pub fn ks_from_kn(kn: f64, kappa: f64) -> Result<f64> {
    check_positive("k_n (normal stiffness) [N/m or Pa/m]", kn)?;
    check_positive("κ (normal-to-shear stiffness ratio k_n/k_s) [-]", kappa)?;
    Ok(kn / kappa)
}

/// Parallel-bond radius R̄ [m] = λ̄·min(R_A, R_B) (paper Eq. 5); for a wall pass the ball radius twice.
///
/// # Errors
/// A radius or λ̄ not finite and positive.
pub fn bond_radius(r_a: f64, r_b: f64, lambda: f64) -> Result<f64> {
    check_positive(RA, r_a)?;
    check_positive(RB, r_b)?;
    check_positive(LAMBDA, lambda)?;
    Ok(lambda * r_a.min(r_b))
}

/// The length L [m] of k̄_n = Ē/L: R_A + R_B ([`BondLength::Standard`]) or 2λ̄·min R ([`BondLength::PaperEq6`]).
///
/// # Errors
/// A radius or λ̄ not finite and positive.
pub fn bond_length(convention: BondLength, r_a: f64, r_b: f64, lambda: f64) -> Result<f64> {
    let r_bar = bond_radius(r_a, r_b, lambda)?;
    Ok(match convention {
        BondLength::Standard => r_a + r_b,
        BondLength::PaperEq6 => 2.0 * r_bar,
    })
}

/// Bond normal stiffness k̄_n [Pa/m] = Ē/L (paper Eq. 4), from bond modulus Ē [Pa] and length L [m].
///
/// # Errors
/// Ē or L not finite and positive.
pub fn bond_kn(bond_modulus: f64, length: f64) -> Result<f64> {
    check_positive("Ē (bond modulus) [Pa]", bond_modulus)?;
    check_positive("L (bond length) [m]", length)?;
    Ok(bond_modulus / length)
}

/// Inverse of [`bond_kn`]: Ē [Pa] = k̄_n·L.
///
/// # Errors
/// k̄_n or L not finite and positive.
pub fn bond_modulus_from_kn(bond_kn: f64, length: f64) -> Result<f64> {
    check_positive("k̄_n (bond normal stiffness) [Pa/m]", bond_kn)?;
    check_positive("L (bond length) [m]", length)?;
    Ok(bond_kn * length)
}

/// One column of the paper's Table 1, for the §7 consistency checks (equal balls of radius R assumed).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Table1Column {
    /// Which test the column describes.
    pub name: String,
    /// Representative ball radius R [m] (DS: about 3 mm; triaxial: the smallest, 20 mm).
    pub radius: f64,
    /// Bond radius multiplier λ̄ [-].
    pub lambda: f64,
    /// Contact modulus E_c [Pa] as printed.
    pub modulus: f64,
    /// Contact normal stiffness k_n [N/m] as printed.
    pub kn: f64,
    /// Bond modulus Ē [Pa] as printed.
    pub bond_modulus: f64,
    /// Bond normal stiffness k̄_n [Pa/m] as printed.
    pub bond_kn: f64,
}

/// What the Table 1 inputs imply under each convention (physics.md §7).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Table1Check {
    /// The column checked.
    pub column: Table1Column,
    /// PFC5 deformability, ball–ball, πRE_c/2 [N/m].
    pub kn_deformability: f64,
    /// PFC5 deformability, ball–wall, πRE_c [N/m].
    pub kn_deformability_wall: f64,
    /// Paper Eq. 6, πRE_c/(2λ̄) [N/m].
    pub kn_paper_eq6: f64,
    /// PFC4 ball-level 4RE_c [N/m].
    pub kn_ball_pfc4: f64,
    /// PFC4 contact from two such balls in series, 2RE_c [N/m].
    pub kn_ball_series: f64,
    /// `kn_deformability / kn` as printed [-] (0.52 for DS, 1.0 for triaxial).
    pub ratio_deformability: f64,
    /// `kn_paper_eq6 / kn` as printed [-].
    pub ratio_paper_eq6: f64,
    /// Radius [m] at which the deformability value equals the printed k_n: 2k_n/(πE_c).
    pub radius_matching_deformability: f64,
    /// Radius [m] at which the Eq. 6 value equals the printed k_n: 2λ̄k_n/(πE_c).
    pub radius_matching_paper_eq6: f64,
    /// E_c [Pa] implied by the printed k_n under the deformability rule, 2k_n/(πR).
    pub implied_modulus_deformability: f64,
    /// Bond k̄_n = Ē/(R_A + R_B) [Pa/m].
    pub bond_kn_standard: f64,
    /// Bond k̄_n = Ē/(2λ̄R) [Pa/m].
    pub bond_kn_paper_eq6: f64,
    /// The L [m] implied by the printed Ē and k̄_n: Ē/k̄_n.
    pub implied_bond_length: f64,
    /// Ē [Pa] implied by the printed k̄_n with L = R_A + R_B = 2R.
    pub implied_bond_modulus_standard: f64,
}

/// Runs the §7 checks on one Table 1 column.
///
/// # Errors
/// Any field not finite and positive.
pub fn table1_check(column: &Table1Column) -> Result<Table1Check> {
    let (r, lam, e, kn) = (column.radius, column.lambda, column.modulus, column.kn);
    check_positive(KN, kn)?;
    check_positive(
        "k̄_n (bond normal stiffness, as printed) [Pa/m]",
        column.bond_kn,
    )?;
    let kn_deformability = kn_deformability(r, r, e)?;
    let kn_paper_eq6 = kn_paper_eq6(r, r, lam, e)?;
    Ok(Table1Check {
        kn_deformability,
        kn_deformability_wall: kn_deformability_wall(r, e)?,
        kn_paper_eq6,
        kn_ball_pfc4: ball_kn_pfc4(r, e)?,
        kn_ball_series: kn_ball_series(r, r, e)?,
        ratio_deformability: kn_deformability / kn,
        ratio_paper_eq6: kn_paper_eq6 / kn,
        radius_matching_deformability: 2.0 * kn / (PI * e),
        radius_matching_paper_eq6: 2.0 * lam * kn / (PI * e),
        implied_modulus_deformability: modulus_from_kn_deformability(kn, r, r)?,
        bond_kn_standard: bond_kn(
            column.bond_modulus,
            bond_length(BondLength::Standard, r, r, lam)?,
        )?,
        bond_kn_paper_eq6: bond_kn(
            column.bond_modulus,
            bond_length(BondLength::PaperEq6, r, r, lam)?,
        )?,
        implied_bond_length: column.bond_modulus / column.bond_kn,
        implied_bond_modulus_standard: bond_modulus_from_kn(column.bond_kn, 2.0 * r)?,
        column: column.clone(),
    })
}

/// The two columns of the paper's Table 1 as printed (physics.md §7): direct shear (R ≈ 3 mm, λ̄ = 0.5,
/// E_c = 2.2e6 Pa, k_n = 2e4 N/m, Ē = 6e3 Pa, k̄_n = 2e6 Pa/m) and triaxial (R_min = 20 mm, λ̄ = 1,
/// E_c = 1e6 Pa, k_n = 3.14e4 N/m, Ē = 2e5 Pa, k̄_n = 5e6 Pa/m).
pub fn paper_table1() -> [Table1Column; 2] {
    [
        Table1Column {
            name: "direct shear".to_owned(),
            radius: 3.0e-3,
            lambda: 0.5,
            modulus: 2.2e6,
            kn: 2.0e4,
            bond_modulus: 6.0e3,
            bond_kn: 2.0e6,
        },
        Table1Column {
            name: "triaxial".to_owned(),
            radius: 20.0e-3,
            lambda: 1.0,
            modulus: 1.0e6,
            kn: 3.14e4,
            bond_modulus: 2.0e5,
            bond_kn: 5.0e6,
        },
    ]
}

/// [`table1_check`] on both columns of [`paper_table1`], direct shear first.
///
/// # Errors
/// None in practice (the printed values are all positive); kept fallible to stay panic-free.
pub fn paper_table1_checks() -> Result<Vec<Table1Check>> {
    paper_table1().iter().map(table1_check).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    #[test]
    fn triaxial_column() {
        // k_n = π·0.02·1e6/2 = 3.1416e4 (deformability); k̄_n = 2e5/0.04 = 5e6.
        let kn = kn_deformability(0.02, 0.02, 1e6).unwrap();
        assert!(rel(kn, PI * 1e4) < 1e-14 && rel(kn, 3.1416e4) < 1e-5);
        assert!(
            rel(
                bond_kn(
                    2e5,
                    bond_length(BondLength::Standard, 0.02, 0.02, 1.0).unwrap()
                )
                .unwrap(),
                5e6
            ) < 1e-14
        );
        let c = &paper_table1_checks().unwrap()[1];
        assert!(rel(c.kn_deformability, 3.1416e4) < 1e-5);
        assert!(rel(c.ratio_deformability, 1.0) < 1e-3); // printed 3.14e4
        assert!(rel(c.kn_paper_eq6, c.kn_deformability) < 1e-14); // λ̄ = 1
        assert!(rel(c.kn_ball_pfc4, 8.0e4) < 1e-14);
        assert!(rel(c.kn_ball_series, 4.0e4) < 1e-14);
        assert!(rel(c.bond_kn_standard, 5e6) < 1e-14);
        assert!(rel(c.implied_bond_length, 0.04) < 1e-14);
    }

    #[test]
    fn direct_shear_column() {
        // Eq. 6 with λ̄ = 0.5: L = 2R̄ = R, k_n = πR²E/R; equals 2.0e4 at R = 2.89 mm.
        let r = 2.0e4 / (PI * 2.2e6);
        assert!(rel(r, 2.894e-3) < 1e-3);
        assert!(rel(kn_paper_eq6(r, r, 0.5, 2.2e6).unwrap(), 2.0e4) < 1e-12);
        let c = &paper_table1_checks().unwrap()[0];
        assert!(rel(c.kn_paper_eq6, 2.0735e4) < 1e-4, "{}", c.kn_paper_eq6);
        assert!(rel(c.kn_deformability, 1.0367e4) < 1e-4);
        assert!(rel(c.ratio_deformability, 0.518) < 1e-3);
        assert!(rel(c.kn_paper_eq6, c.kn_deformability_wall) < 1e-14);
        assert!(rel(c.kn_ball_pfc4, 2.64e4) < 1e-12 && rel(c.kn_ball_series, 1.32e4) < 1e-12);
        assert!(rel(c.radius_matching_paper_eq6, r) < 1e-12);
        // Ē/k̄_n = 3 mm = 2R̄, not R_A + R_B = 6 mm.
        assert!(rel(c.implied_bond_length, 3.0e-3) < 1e-12);
        assert!(rel(c.bond_kn_paper_eq6, 2.0e6) < 1e-12);
        assert!(rel(c.bond_kn_standard, 1.0e6) < 1e-12);
        // Standard definitions: E_c = 4.24e6 Pa, Ē = 1.2e4 Pa.
        assert!(rel(c.implied_modulus_deformability, 4.244e6) < 1e-3);
        assert!(rel(c.implied_bond_modulus_standard, 1.2e4) < 1e-12);
    }

    #[test]
    fn tamas_soil_sweep() {
        // E = 0.55e6 Pa at R = 20 mm: K_n = 1.728e4 N/m, K_s = 8.64e3 N/m (κ = 2).
        let kn = contact_normal_stiffness(
            NormalStiffnessInput::Deformability { modulus: 0.55e6 },
            0.02,
            Partner::Ball { radius: 0.02 },
        )
        .unwrap();
        assert!(rel(kn, 1.728e4) < 1e-3, "{kn}");
        assert!(rel(ks_from_kn(kn, 2.0).unwrap(), 8.64e3) < 1e-3);
    }

    #[test]
    fn inverses_round_trip() {
        let (ra, rb, lam, e) = (2.5e-3, 3.4e-3, 0.7, 3.3e6);
        let k = kn_ball_series(ra, rb, e).unwrap();
        assert!(rel(modulus_from_kn_ball_series(k, ra, rb).unwrap(), e) < 1e-14);
        let k = kn_deformability(ra, rb, e).unwrap();
        assert!(rel(modulus_from_kn_deformability(k, ra, rb).unwrap(), e) < 1e-14);
        let k = kn_deformability_wall(ra, e).unwrap();
        assert!(rel(modulus_from_kn_deformability_wall(k, ra).unwrap(), e) < 1e-14);
        let k = kn_paper_eq6(ra, rb, lam, e).unwrap();
        assert!(rel(modulus_from_kn_paper_eq6(k, ra, rb, lam).unwrap(), e) < 1e-14);
        let l = bond_length(BondLength::PaperEq6, ra, rb, lam).unwrap();
        assert!(rel(l, 2.0 * lam * ra) < 1e-14);
        assert!(
            rel(
                bond_modulus_from_kn(bond_kn(6e3, l).unwrap(), l).unwrap(),
                6e3
            ) < 1e-14
        );
    }

    #[test]
    fn conventions_and_walls() {
        let r = 0.01;
        let e = 1e6;
        let ball = Partner::Ball { radius: r };
        let cn = |input| contact_normal_stiffness(input, r, ball).unwrap();
        assert!(
            rel(
                cn(NormalStiffnessInput::BallSeries { modulus: e }),
                2.0 * r * e
            ) < 1e-14
        );
        assert!(
            rel(
                cn(NormalStiffnessInput::Deformability { modulus: e }),
                PI * r * e / 2.0
            ) < 1e-14
        );
        assert!(
            rel(
                cn(NormalStiffnessInput::PaperEq6 {
                    modulus: e,
                    lambda: 1.0
                }),
                PI * r * e / 2.0
            ) < 1e-14
        );
        assert_eq!(cn(NormalStiffnessInput::Contact { kn: 2e4 }), 2e4);
        // Ball–wall: deformability doubles (L = R); ball_series needs the wall's k_n.
        let wall = |kn| Partner::Wall { kn };
        let dw = contact_normal_stiffness(
            NormalStiffnessInput::Deformability { modulus: e },
            r,
            wall(None),
        );
        assert!(rel(dw.unwrap(), PI * r * e) < 1e-14);
        let bs = NormalStiffnessInput::BallSeries { modulus: e };
        assert!(contact_normal_stiffness(bs, r, wall(None)).is_err());
        let kw = 4.0 * r * e;
        assert!(
            rel(
                contact_normal_stiffness(bs, r, wall(Some(kw))).unwrap(),
                2.0 * r * e
            ) < 1e-14
        );
        // Unequal balls: the smaller radius sets the area.
        assert!(
            rel(
                kn_deformability(0.01, 0.03, e).unwrap(),
                PI * 1e-4 * e / 0.04
            ) < 1e-14
        );
    }

    #[test]
    fn bad_input_names_the_quantity() {
        let err = kn_deformability(-1e-3, 1e-3, 1e6).unwrap_err();
        assert!(err.to_string().contains("R_A"), "{err}");
        let err = kn_paper_eq6(1e-3, 1e-3, 0.0, 1e6).unwrap_err();
        assert!(err.to_string().contains("λ̄"), "{err}");
        assert!(ks_from_kn(1e4, f64::NAN).is_err());
        assert!(bond_kn(6e3, 0.0).is_err());
        assert!(contact_normal_stiffness(
            NormalStiffnessInput::Contact { kn: -1.0 },
            1e-3,
            Partner::Wall { kn: None }
        )
        .is_err());
        let json = serde_json::to_string(&NormalStiffnessInput::PaperEq6 {
            modulus: 1e6,
            lambda: 0.5,
        })
        .unwrap();
        assert_eq!(json, r#"{"paper_eq6":{"modulus":1000000.0,"lambda":0.5}}"#);
    }
}
