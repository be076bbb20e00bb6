//! Graded specimens (`specimen.gradation`, PFC's `ball distribute` bins): the radii keep to their
//! classes, the classes take their shares of the solid volume, and the report says what was made.

use glam::DVec3;
use soildem_lab::{generate, GradationBin, Material, Method, SpecimenConfig};

fn bin(radius_min: f64, radius_max: f64, volume_fraction: f64) -> GradationBin {
    GradationBin {
        radius_min,
        radius_max,
        volume_fraction,
    }
}

/// A gap-graded specimen (30 % of the solid in fines of 8–10 mm, 70 % in grains of 20–26 mm) made
/// by radius expansion without floater elimination: every radius in its class, the report's
/// shares those of the radii, summing to 1, near the targets (the draw of ~100 coarse grains:
/// ±0.07 is one standard deviation of their share), the target porosity reached, and the ball
/// count that of the classes' mean ball volume.
#[test]
fn a_graded_specimen_keeps_its_classes_and_their_shares() {
    let cfg = SpecimenConfig {
        method: Method::Expand,
        radius_min: 0.008,
        radius_max: 0.026,
        gradation: vec![bin(0.008, 0.010, 0.3), bin(0.020, 0.026, 0.7)],
        porosity: 0.40,
        min_coordination: 0,
        equilibrium_ratio: 1e-2,
        max_steps: 20_000,
        ..SpecimenConfig::default()
    };
    let size = DVec3::new(0.2, 0.2, 0.3);
    let spec = generate(&cfg, &Material::triaxial(), size, &mut |_| {}).expect("specimen");
    let n = spec.radii.len();
    let want = ((1.0 - cfg.porosity) * size.element_product() / cfg.mean_ball_volume()).round();
    assert_eq!(n as f64, want);
    let coarse = spec.radii.iter().filter(|&&r| r >= 0.020).count();
    for &r in &spec.radii {
        assert!(
            (0.008..=0.010).contains(&r) || (0.020..=0.026).contains(&r),
            "radius {r} m in no class"
        );
    }
    let v: f64 = spec.radii.iter().map(|r| r * r * r).sum();
    let fine: f64 = spec
        .radii
        .iter()
        .filter(|&&r| r < 0.015)
        .map(|r| r * r * r)
        .sum();
    let shares = &spec.report.gradation;
    assert_eq!(shares.len(), 2);
    assert!((shares[0] - fine / v).abs() < 1e-12, "{shares:?}");
    assert!((shares[0] + shares[1] - 1.0).abs() < 1e-12, "{shares:?}");
    assert!(
        (shares[1] - 0.7).abs() < 0.15,
        "coarse share {} ({coarse} grains)",
        shares[1]
    );
    assert!(
        (spec.report.porosity - 0.40).abs() < 0.01,
        "{}",
        spec.report.porosity
    );
    // The specimen file keeps the shares; an ungraded one writes none.
    let json = serde_json::to_string(&spec.report).unwrap();
    assert!(json.contains("\"gradation\":["), "{json}");
    let plain = serde_json::to_string(&soildem_lab::SpecimenReport::default()).unwrap();
    assert!(!plain.contains("gradation"), "{plain}");
}
