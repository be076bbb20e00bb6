//! Measurement spheres in a model with periodic boundaries: a sphere straddling the cell's faces
//! sees the balls and contacts through them, so it measures what a sphere in the middle of the
//! cell measures.

use soildem_engine::*;
use soildem_lab::shear::SlidingRule;
use soildem_lab::spheres::sphere_records;

/// A simple cubic lattice of 10 × 10 × 10 balls (R = 1 mm) overlapping by δ = 1 µm, in a cell
/// periodic on x, y and z: every ball has six contacts, all equally loaded, one step taken.
fn lattice() -> Simulation {
    let (r, delta) = (1e-3, 1e-6);
    let a = 2.0 * r - delta;
    let n = 10;
    let l = n as f64 * a;
    let cfg = EngineConfig {
        timestep: Timestep::Fixed(1e-6),
        local_damping: 0.0,
        contact: LinearModel {
            stiffness: StiffnessConvention::Contact { kn: 1e5, ks: 5e4 },
            friction: 0.5,
        },
        periodic: Some(Periodic {
            x: Some([0.0, l]),
            y: Some([0.0, l]),
            z: Some([0.0, l]),
            ..Default::default()
        }),
        ..EngineConfig::default()
    };
    let mut balls = Balls::new();
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                let p = DVec3::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5) * a;
                balls.push(balls.len() as u64 + 1, p, r, 2600.0);
            }
        }
    }
    let mut sim = Simulation::new(cfg, balls, vec![]).unwrap();
    sim.step().unwrap();
    sim
}

#[test]
fn a_sphere_across_the_faces_measures_what_one_inside_measures() {
    let sim = lattice();
    let a = 2e-3 - 1e-6;
    // Both centred on a ball: one in the middle of the cell, one at its corner ball, reaching
    // 2.5 spacings through three faces.
    let middle = DVec3::splat(5.5 * a);
    let corner = DVec3::splat(0.5 * a);
    let rs = 2.5 * a;
    let rec = sphere_records(
        &sim,
        &[(middle, rs), (corner, rs)],
        SlidingRule::IncludeBonded,
    )
    .unwrap();
    let (m, c) = (&rec[0], &rec[1]);
    assert!(
        (m.porosity - c.porosity).abs() < 1e-12,
        "{} {}",
        m.porosity,
        c.porosity
    );
    assert_eq!(m.coordination_number, Some(6.0));
    assert_eq!(c.coordination_number, Some(6.0));
    let (sm, sc) = (m.stress.unwrap(), c.stress.unwrap());
    let ds = (0..6).fold(0.0f64, |w, k| w.max((sm[k] - sc[k]).abs())) / sm[0];
    eprintln!(
        "porosity {} and {}; stress {:.4e} Pa, components differ by {ds:.1e} of it",
        m.porosity, c.porosity, sm[0]
    );
    // Uniform compression along the axes: F = k_n δ on each contact.
    assert!(
        sm[0] > 0.0 && (sm[0] - sm[2]).abs() < 1e-9 * sm[0],
        "{sm:?}"
    );
    for k in 0..6 {
        assert!(
            (sm[k] - sc[k]).abs() <= 1e-9 * sm[0],
            "component {k}: {sm:?} against {sc:?}"
        );
    }
    // Too large for the cell: R_S + 2 R_max beyond half its length.
    let e = sphere_records(&sim, &[(middle, 4.5 * a)], SlidingRule::IncludeBonded)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("R_S") && e.contains("half the periodic cell"),
        "{e}"
    );
}
