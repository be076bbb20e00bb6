//! Average stress from contact forces: in a measurement sphere (PFC `measure` stress) and over a
//! whole specimen (Love–Weber).
//!
//! Sign convention: compression positive, as the wall stresses of the rigs (physics.md §4.4).
//!
//! - **Measurement sphere** (PFC3D 4 `m_s11` …, Potyondy & Cundall 2004 eq. 9 with PFC's sign): over
//!   the N_b balls whose **centroid** lies in the sphere,
//!   σ = −(1 − n)/(Σ_b V_b) · Σ_b Σ_{c ∈ b} (x_C − x_b) ⊗ f_{c,b},
//!   with f_{c,b} the force contact c exerts on ball b, x_C its contact point, V_b the ball volumes and
//!   n the porosity of the sphere. Each ball's sum is its own share of the stress over its share of
//!   the volume, V_b/(1 − n), so the formula is exact for a homogeneous packing when n is the
//!   packing's porosity, and converges with the measured porosity as R_S/r grows.
//! - **Specimen** (Love–Weber): σ = −(1/V) Σ_c Σ_{ends} (x_C − x_b) ⊗ f_{c,b} over every contact of
//!   every ball, for a region of volume V bounded by walls; in equilibrium it equals the wall stresses.
//!
//! [`ball_forces`] lists the contact forces of a model in the form both use.

// Units are written in brackets, `[m]`, as in the rest of the workspace; rustdoc would read them as links.
#![allow(rustdoc::broken_intra_doc_links)]

use crate::measure::{check_positive, MeasureError};
use glam::{DMat3, DVec3};
use soildem_engine::Simulation;
use std::f64::consts::PI;

/// One contact force on one ball.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BallForce {
    /// Index of the ball in the model's ball order.
    pub ball: usize,
    /// Contact point x_C [m].
    pub point: DVec3,
    /// Force of the contact on the ball f_{c,b} [N] (linear part and parallel bond).
    pub force: DVec3,
}

/// Every active contact's force on each of its balls: two entries per ball–ball contact (equal and
/// opposite, at x_C = x_A + (R_A + g/2)n), one per ball–wall contact (at the ball's surface point
/// projected onto the wall, x_b + (R_b + g)n). Intact parallel bonds add their force F̄ to the
/// ball–ball entries, also on pairs that do not touch.
pub fn ball_forces(sim: &Simulation) -> Vec<BallForce> {
    let b = sim.balls();
    let mut out = Vec::new();
    let hertz = sim.state.config.contact.stiffness.is_hertz();
    for (c, bond, k) in sim.contacts() {
        let mut f = DVec3::ZERO;
        if c.is_active() {
            f += c.normal * c.normal_force(k, hertz) + c.fs;
        }
        if bond.is_bonded() {
            f += c.normal * bond.fn_ + bond.fs;
        }
        if f == DVec3::ZERO {
            continue;
        }
        let (ia, ib) = (c.a as usize, c.b as usize);
        let point = b.position[ia] + (b.radius[ia] + 0.5 * c.gap) * c.normal;
        // F is the force on B (compression along n pushes B away from A).
        out.push(BallForce {
            ball: ib,
            point,
            force: f,
        });
        out.push(BallForce {
            ball: ia,
            point,
            force: -f,
        });
    }
    for c in sim.wall_contacts().iter().filter(|c| c.is_active()) {
        let i = c.ball as usize;
        out.push(BallForce {
            ball: i,
            point: b.position[i] + (b.radius[i] + c.gap) * c.normal,
            // The stored force acts on the wall (end2); the ball gets the opposite.
            force: -(c.normal * c.fn_ + c.fs),
        });
    }
    out
}

fn check(positions: &[DVec3], radii: &[f64], forces: &[BallForce]) -> Result<(), MeasureError> {
    if positions.len() != radii.len() {
        return Err(MeasureError::LengthMismatch {
            first: "positions (ball centres) [m]",
            first_len: positions.len(),
            second: "radii (ball radii) [m]",
            second_len: radii.len(),
        });
    }
    for (i, f) in forces.iter().enumerate() {
        if f.ball >= positions.len() {
            return Err(MeasureError::OutOfRange {
                quantity: "forces[].ball (ball index)",
                index: i,
                value: f.ball as f64,
                allowed: "an index of the ball slices",
            });
        }
        if let Some(&v) = f
            .point
            .to_array()
            .iter()
            .chain(f.force.to_array().iter())
            .find(|v| !v.is_finite())
        {
            return Err(MeasureError::NonFinite {
                quantity: "forces[] (contact point [m], force [N])",
                index: i,
                value: v,
            });
        }
    }
    Ok(())
}

/// Σ (x_C − x_b) ⊗ f over the entries whose ball satisfies `take` [N·m].
fn moment_sum(positions: &[DVec3], forces: &[BallForce], take: impl Fn(usize) -> bool) -> DMat3 {
    let mut s = DMat3::ZERO;
    for f in forces.iter().filter(|f| take(f.ball)) {
        let l = f.point - positions[f.ball];
        // (l ⊗ f)_ij = l_i f_j: column j is l·f_j.
        s += DMat3::from_cols(l * f.force.x, l * f.force.y, l * f.force.z);
    }
    s
}

/// Average stress σ [Pa] (compression positive) in the measurement sphere of centre `center` [m]
/// and radius `radius_s` R_S [m], from the balls whose centroid lies in it, with the sphere's
/// porosity `porosity` n [-] (e.g. [`crate::measure::porosity`]). `forces` lists the contact forces
/// on the balls ([`ball_forces`]). Returns `Ok(None)` when no ball centroid is inside.
///
/// # Errors
/// Slices of different lengths, a ball index out of range, a non-finite point or force, R_S not
/// finite and positive, or n outside [0, 1).
pub fn sphere_stress(
    center: DVec3,
    radius_s: f64,
    porosity: f64,
    positions: &[DVec3],
    radii: &[f64],
    forces: &[BallForce],
) -> Result<Option<DMat3>, MeasureError> {
    check_positive("R_S (measurement sphere radius) [m]", 0, radius_s)?;
    if !(porosity.is_finite() && (0.0..1.0).contains(&porosity)) {
        return Err(MeasureError::OutOfRange {
            quantity: "n (porosity of the sphere) [-]",
            index: 0,
            value: porosity,
            allowed: "[0, 1)",
        });
    }
    check(positions, radii, forces)?;
    let inside: Vec<bool> = positions
        .iter()
        .map(|x| x.distance(center) <= radius_s)
        .collect();
    let volume: f64 = radii
        .iter()
        .zip(&inside)
        .filter(|(_, &i)| i)
        .map(|(r, _)| 4.0 / 3.0 * PI * r.powi(3))
        .sum();
    if volume == 0.0 {
        return Ok(None);
    }
    let s = moment_sum(positions, forces, |b| inside[b]);
    Ok(Some(s * (-(1.0 - porosity) / volume)))
}

/// Average stress σ [Pa] (compression positive) of a whole specimen of volume `volume` [m³] from
/// every contact force on its balls (Love–Weber).
///
/// # Errors
/// As [`sphere_stress`]; the volume not finite and positive.
pub fn specimen_stress(
    volume: f64,
    positions: &[DVec3],
    radii: &[f64],
    forces: &[BallForce],
) -> Result<DMat3, MeasureError> {
    check_positive("V (specimen volume) [m³]", 0, volume)?;
    check(positions, radii, forces)?;
    Ok(moment_sum(positions, forces, |_| true) * (-1.0 / volume))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A simple cubic array of n³ balls of radius r, every neighbour pair along z pressed together
    /// with force fz and along x with fx; none along y.
    fn cubic(n: usize, r: f64, fx: f64, fz: f64) -> (Vec<DVec3>, Vec<f64>, Vec<BallForce>) {
        let idx = |i: usize, j: usize, k: usize| (i * n + j) * n + k;
        let mut pos = vec![DVec3::ZERO; n * n * n];
        for i in 0..n {
            for j in 0..n {
                for k in 0..n {
                    pos[idx(i, j, k)] = DVec3::new(i as f64, j as f64, k as f64) * (2.0 * r);
                }
            }
        }
        let mut forces = Vec::new();
        let mut pair = |a: usize, b: usize, f: f64| {
            let d = (pos[b] - pos[a]).normalize();
            let point = pos[a] + r * d;
            // Compression: B is pushed along +d, A along −d.
            forces.push(BallForce {
                ball: b,
                point,
                force: d * f,
            });
            forces.push(BallForce {
                ball: a,
                point,
                force: -d * f,
            });
        };
        for i in 0..n {
            for j in 0..n {
                for k in 0..n {
                    if k + 1 < n {
                        pair(idx(i, j, k), idx(i, j, k + 1), fz);
                    }
                    if i + 1 < n {
                        pair(idx(i, j, k), idx(i + 1, j, k), fx);
                    }
                }
            }
        }
        (pos, vec![r; n * n * n], forces)
    }

    #[test]
    fn sphere_stress_of_a_loaded_cubic_array_is_force_over_cell_face() {
        // σ_zz = F_z/(2r)², σ_xx = F_x/(2r)², σ_yy = 0; exact with the array's own n = 1 − π/6.
        let (r, fx, fz) = (0.01, 3.0, 7.0);
        let (pos, radii, forces) = cubic(9, r, fx, fz);
        let centre = DVec3::splat(8.0 * r);
        let n = 1.0 - PI / 6.0;
        let s = sphere_stress(centre, 5.0 * r, n, &pos, &radii, &forces)
            .unwrap()
            .unwrap();
        let face = 4.0 * r * r;
        let expected = DMat3::from_diagonal(DVec3::new(fx / face, 0.0, fz / face));
        let err = (s - expected)
            .to_cols_array()
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(err < 1e-12 * fz / face, "{s:?}");
        // With the porosity measured in the sphere the error is that of the porosity (§8 item 5).
        let measured = crate::measure::porosity(centre, 5.0 * r, &pos, &radii).unwrap();
        let s2 = sphere_stress(centre, 5.0 * r, measured, &pos, &radii, &forces)
            .unwrap()
            .unwrap();
        let rel = (s2.z_axis.z / (fz / face) - 1.0).abs();
        let expected_rel = ((1.0 - measured) / (1.0 - n) - 1.0).abs();
        assert!((rel - expected_rel).abs() < 1e-12 && rel < 0.05, "{rel}");
        // The whole array: the boundary balls' missing neighbours leave (n−1)/n of the pairs per row.
        let side = 9.0 * 2.0 * r;
        let whole = specimen_stress(side.powi(3), &pos, &radii, &forces).unwrap();
        let rows = 8.0 / 9.0;
        assert!((whole.z_axis.z / (rows * fz / face) - 1.0).abs() < 1e-12);
        assert!(whole.y_axis.y.abs() < 1e-12 && whole.x_axis.z.abs() < 1e-12);
    }

    #[test]
    fn empty_spheres_and_bad_input() {
        let (pos, radii, forces) = cubic(2, 0.01, 1.0, 1.0);
        let far = DVec3::splat(10.0);
        assert_eq!(
            sphere_stress(far, 0.01, 0.4, &pos, &radii, &forces).unwrap(),
            None
        );
        let bad = |e: MeasureError| e.to_string();
        let e = bad(sphere_stress(far, 0.01, 1.0, &pos, &radii, &forces).unwrap_err());
        assert!(e.contains("porosity") && e.contains("[0, 1)"), "{e}");
        let mut f = forces.clone();
        f[0].ball = 99;
        let e = bad(sphere_stress(far, 0.01, 0.4, &pos, &radii, &f).unwrap_err());
        assert!(e.contains("ball index"), "{e}");
        f[0].ball = 0;
        f[0].force.x = f64::NAN;
        let e = bad(specimen_stress(1.0, &pos, &radii, &f).unwrap_err());
        assert!(e.contains("not finite"), "{e}");
        let e = bad(specimen_stress(0.0, &pos, &radii, &forces).unwrap_err());
        assert!(e.contains("specimen volume"), "{e}");
    }
}
