//! Measurement spheres on a model as it runs: porosity, coordination number, sliding fraction and
//! mean stress of each sphere (PFC4 `m_poros`, `m_coord`, `m_sfrac`, `m_s11` …; physics.md §6.1),
//! from the geometry of [`crate::measure`] and the stress of [`crate::stress`]. The direct shear
//! test records its spheres with it, and so does `soildem run`.

use crate::measure::{self, MeasureError};
use crate::shear::{SlidingRule, SphereRecord};
use crate::stress::{self, BallForce};
use glam::DVec3;
use soildem_engine::Simulation;

/// The record of each measurement sphere (centre [m], radius R_S [m]) of `spheres` on `sim` now.
/// The sliding fraction counts the contacts with F_n > 0 whose linear shear force is within 0.1 %
/// of the Coulomb limit, bonded ones included or not as `rule` says; the stress uses the sphere's
/// own porosity. In a model with periodic boundaries each sphere sees every ball and contact point
/// at its image nearest to the sphere's centre, so a sphere may straddle the cell's faces; it must
/// then reach no farther than half the cell's length less two of the largest ball's radii
/// (R_S + 2R_max ≤ L/2 on each periodic axis).
pub fn sphere_records(
    sim: &Simulation,
    spheres: &[(DVec3, f64)],
    rule: SlidingRule,
) -> Result<Vec<SphereRecord>, MeasureError> {
    let b = sim.balls();
    let counts = sim.contact_counts();
    let (mut points, mut slipping) = (Vec::new(), Vec::new());
    let hertz = sim.state.config.contact.stiffness.is_hertz();
    for (c, bond, k) in sim.contacts() {
        let fn_ = c.normal_force(k, hertz);
        if !(c.is_active() && fn_ > 0.0) {
            continue;
        }
        if rule == SlidingRule::ExcludeBonded && bond.is_bonded() {
            continue;
        }
        let ra = b.radius[c.a as usize];
        points.push(b.position[c.a as usize] + (ra + 0.5 * c.gap) * c.normal);
        slipping.push(c.fs.length() >= (1.0 - 0.001) * k.mu * fn_);
    }
    let forces = stress::ball_forces(sim);
    let image = soildem_engine::periodic::image_of(&sim.state.config);
    let rmax = b.radius.iter().cloned().fold(0.0, f64::max);
    let mut out = Vec::with_capacity(spheres.len());
    for &(c, radius_s) in spheres {
        // With periodic axes: the balls, contact points and force points at their images nearest
        // to the centre.
        let seen = image.map(|im| {
            for k in (0..3).filter(|&k| im.axes[k]) {
                if radius_s + 2.0 * rmax > im.half[k] {
                    return Err(MeasureError::OutOfRange {
                        quantity: "R_S (measurement sphere radius) [m]",
                        index: 0,
                        value: radius_s,
                        allowed: "R_S + 2 R_max at most half the periodic cell's length",
                    });
                }
            }
            let near = |x: &DVec3| c + im.nearest(*x - c);
            let moved: Vec<BallForce> = forces
                .iter()
                .map(|f| BallForce {
                    point: near(&f.point),
                    ..*f
                })
                .collect();
            let pts: Vec<DVec3> = points.iter().map(near).collect();
            Ok((b.position.iter().map(near).collect::<Vec<_>>(), pts, moved))
        });
        let seen = seen.transpose()?;
        let (position, points, forces) = match &seen {
            Some((x, p, f)) => (x.as_slice(), p.as_slice(), f.as_slice()),
            None => (b.position.as_slice(), points.as_slice(), forces.as_slice()),
        };
        let porosity = measure::porosity(c, radius_s, position, &b.radius)?;
        let tensor = stress::sphere_stress(
            c,
            radius_s,
            porosity.clamp(0.0, 1.0 - f64::EPSILON),
            position,
            &b.radius,
            forces,
        )?;
        out.push(SphereRecord {
            porosity,
            stress: tensor.map(|s| {
                let y = 0.5 * (s + s.transpose());
                [
                    y.x_axis.x, y.y_axis.y, y.z_axis.z, y.y_axis.x, y.z_axis.x, y.z_axis.y,
                ]
            }),
            coordination_number: measure::coordination_number(c, radius_s, position, &counts)?,
            sliding_fraction: measure::sliding_fraction(c, radius_s, points, &slipping)?,
        });
    }
    Ok(out)
}
