//! Checkpoints of the virtual tests: a test stopped at any point where it offers a checkpoint and
//! resumed from the saved bytes ends bit for bit as the uninterrupted test (records, cracks, every
//! figure of the result); saving and going on changes nothing; a checkpoint of another test, of
//! another configuration or damaged is refused with the reason. The same for the generation of a
//! specimen.

use glam::DVec3;
use soildem_lab::observer::{Observer, Silent};
use soildem_lab::resume::CheckpointRequest;
use soildem_lab::shear::{generate_shear_specimen, run_shear_test_from, ShearConfig};
use soildem_lab::triaxial::{generate_triaxial_specimen, run_triaxial_test_from, TriaxialConfig};
use soildem_lab::{generate, generate_from, LabError, Method, SpecimenConfig};
use std::path::Path;

/// Counts the checkpoint offers; saves at every `save_every`-th and stops at the `stop_at`-th.
#[derive(Default)]
struct Stopper {
    offers: usize,
    save_every: Option<usize>,
    stop_at: Option<usize>,
    saved: Option<Vec<u8>>,
    saves: usize,
    snapshots: usize,
    resumed: Option<(u64, usize)>,
    /// Offers before the first snapshot (the end of the consolidation).
    consolidation_offers: Option<usize>,
}

impl Stopper {
    fn stop_at(k: usize) -> Self {
        Self {
            stop_at: Some(k),
            ..Self::default()
        }
    }
}

impl Observer for Stopper {
    fn snapshot(&mut self, _sim: &soildem_engine::Simulation, _phase: &str) {
        self.consolidation_offers.get_or_insert(self.offers);
        self.snapshots += 1;
    }
    fn checkpoint_request(&mut self) -> CheckpointRequest {
        self.offers += 1;
        if self.stop_at == Some(self.offers) {
            CheckpointRequest::SaveAndStop
        } else if self
            .save_every
            .is_some_and(|e| self.offers.is_multiple_of(e))
        {
            CheckpointRequest::Save
        } else {
            CheckpointRequest::Continue
        }
    }
    fn save_checkpoint(&mut self, bytes: &[u8]) -> Result<(), LabError> {
        self.saved = Some(bytes.to_vec());
        self.saves += 1;
        Ok(())
    }
    fn resumed(&mut self, step: u64, snapshots: usize) {
        self.resumed = Some((step, snapshots));
        self.snapshots = snapshots;
    }
}

fn here() -> &'static Path {
    Path::new("checkpoint.bin")
}

/// A small bonded shear box (L = 60 mm, about 400 balls), sheared 2 mm.
fn shear_config() -> ShearConfig {
    let mut c = ShearConfig {
        box_side: 0.06,
        half_height: 0.015,
        shear_displacement: 0.002,
        output_interval: 2e-4,
        measurement_radius: 0.01,
        normal_stresses: vec![54.1e3],
        ..ShearConfig::default()
    };
    c.specimen.porosity = 0.43;
    c.specimen.seed = 3;
    // Weak bonds, so that cracks form while shearing and their records cross the checkpoints.
    c.material.bond.normal_strength = 2e3;
    c.material.bond.shear_strength = 2e3;
    c
}

#[test]
fn a_shear_test_resumed_from_any_phase_ends_as_the_uninterrupted_one() {
    let cfg = shear_config();
    let spec = generate_shear_specimen(&cfg, &mut |_| {}).expect("specimen");
    let sigma = cfg.normal_stresses[0];
    let mut count = Stopper::default();
    let whole = run_shear_test_from(&spec, &cfg, sigma, &mut count, None).expect("test");
    assert!(
        !whole.cracks.is_empty() && whole.history.len() == 11,
        "{} cracks, {} records",
        whole.cracks.len(),
        whole.history.len()
    );
    let c = count.consolidation_offers.expect("a snapshot");
    // Offers at every record and, between records, at every servo check.
    let shearing = count.offers - c;
    assert!(c > 10 && shearing > 10 * 3, "{c} + {shearing} offers");

    // Saving and going on changes nothing.
    let mut saver = Stopper {
        save_every: Some(4),
        ..Stopper::default()
    };
    let saved = run_shear_test_from(&spec, &cfg, sigma, &mut saver, None).expect("test");
    assert!(saver.saves > 3);
    assert_eq!(saved, whole);

    // Stopped in the consolidation, at the first shearing record, inside an output interval,
    // and late in the shearing.
    for k in [
        c / 2,
        c,
        c + 1,
        c + shearing / 2,
        count.offers - 1,
        count.offers,
    ] {
        let mut first = Stopper::stop_at(k);
        let e = run_shear_test_from(&spec, &cfg, sigma, &mut first, None).unwrap_err();
        assert!(matches!(e, LabError::Interrupted { .. }), "{e}");
        let bytes = first.saved.expect("a checkpoint");
        let mut second = Stopper::default();
        let resumed = run_shear_test_from(&spec, &cfg, sigma, &mut second, Some((&bytes, here())))
            .expect("resumed test");
        assert_eq!(resumed, whole, "stopped at offer {k}");
        assert_eq!(
            second.snapshots, count.snapshots,
            "snapshot count after offer {k}"
        );
        assert!(second.resumed.is_some());
    }
}

#[test]
fn a_shear_checkpoint_of_another_test_or_damaged_is_refused() {
    let cfg = shear_config();
    let spec = generate_shear_specimen(&cfg, &mut |_| {}).expect("specimen");
    let sigma = cfg.normal_stresses[0];
    let mut first = Stopper::stop_at(5);
    run_shear_test_from(&spec, &cfg, sigma, &mut first, None).unwrap_err();
    let bytes = first.saved.expect("a checkpoint");
    let refuse = |cfg: &ShearConfig, sigma: f64, spec, bytes: &[u8]| match run_shear_test_from(
        spec,
        cfg,
        sigma,
        &mut Silent,
        Some((bytes, here())),
    ) {
        Err(LabError::Resume(m)) => m,
        other => panic!("not refused: {:?}", other.map(|r| r.peak_shear_stress)),
    };
    let m = refuse(&cfg, 60e3, &spec, &bytes);
    assert!(m.contains("at 54100 Pa, not at 60000 Pa"), "{m}");
    let mut other = cfg.clone();
    other.material.contact.friction = 0.4;
    let m = refuse(&other, sigma, &spec, &bytes);
    assert!(m.contains("`material.contact.friction` is 0.4 now"), "{m}");
    let mut moved = spec.clone();
    moved.positions[7] += DVec3::new(1e-9, 0.0, 0.0);
    let m = refuse(&cfg, sigma, &moved, &bytes);
    assert!(m.contains("another specimen"), "{m}");
    let mut broken = bytes.clone();
    let mid = broken.len() / 2;
    broken[mid] ^= 0x10;
    let m = refuse(&cfg, sigma, &spec, &broken);
    assert!(m.contains("damaged: checksum"), "{m}");
    let m = refuse(&cfg, sigma, &spec, &bytes[..bytes.len() - 9]);
    assert!(m.contains("truncated"), "{m}");
    // More engine threads than the test had: the same test, resumed.
    let mut threads = cfg.clone();
    threads.threads = 2;
    let a = run_shear_test_from(&spec, &threads, sigma, &mut Silent, Some((&bytes, here())));
    let b = run_shear_test_from(&spec, &cfg, sigma, &mut Silent, None);
    assert_eq!(a.expect("two threads"), b.expect("whole"));
}

/// A small bonded triaxial cell (0.2 × 0.2 × 0.4 m, about 200 balls) loaded to 2 %.
fn triaxial_config() -> TriaxialConfig {
    TriaxialConfig {
        size: DVec3::new(0.2, 0.2, 0.4),
        final_axial_strain: 0.02,
        ..TriaxialConfig::default()
    }
}

#[test]
fn a_triaxial_test_resumed_from_any_phase_ends_as_the_uninterrupted_one() {
    let cfg = triaxial_config();
    let spec = generate_triaxial_specimen(&cfg, &mut |_| {}).expect("specimen");
    let sigma3 = 66.7e3;
    let mut count = Stopper::default();
    let whole = run_triaxial_test_from(&spec, &cfg, sigma3, &mut count, None).expect("test");
    let c = count.consolidation_offers.expect("a snapshot");
    // Offers at every record and, inside an output interval, about every 100 steps.
    let loading = count.offers - c;
    assert!(
        whole.history.len() > 10 && c >= 2 && loading >= whole.history.len() - 1,
        "{} records, {c} + {loading} offers",
        whole.history.len(),
    );
    let mut saver = Stopper {
        save_every: Some(3),
        ..Stopper::default()
    };
    assert_eq!(
        run_triaxial_test_from(&spec, &cfg, sigma3, &mut saver, None).expect("test"),
        whole
    );
    assert!(saver.saves > 3);
    for k in [1, c, c + 1, c + loading / 2, count.offers - 1, count.offers] {
        let mut first = Stopper::stop_at(k);
        let e = run_triaxial_test_from(&spec, &cfg, sigma3, &mut first, None).unwrap_err();
        assert!(matches!(e, LabError::Interrupted { .. }), "{e}");
        let bytes = first.saved.expect("a checkpoint");
        let mut second = Stopper::default();
        let resumed =
            run_triaxial_test_from(&spec, &cfg, sigma3, &mut second, Some((&bytes, here())))
                .expect("resumed test");
        assert_eq!(resumed, whole, "stopped at offer {k}");
        assert_eq!(second.snapshots, count.snapshots, "after offer {k}");
    }
    // Output intervals of several thousand steps: offers inside them too, and a test stopped at
    // one resumes inside the interval.
    let mut long = cfg.clone();
    long.output_interval *= 8.0;
    let mut count = Stopper::default();
    let whole = run_triaxial_test_from(&spec, &long, sigma3, &mut count, None).expect("test");
    let c = count.consolidation_offers.expect("a snapshot");
    let loading = count.offers - c;
    assert!(
        loading > 2 * (whole.history.len() - 1),
        "{} records, {loading} offers",
        whole.history.len()
    );
    for k in [c + 1, c + loading / 2 + 1] {
        let mut first = Stopper::stop_at(k);
        run_triaxial_test_from(&spec, &long, sigma3, &mut first, None).unwrap_err();
        let bytes = first.saved.expect("a checkpoint");
        let resumed =
            run_triaxial_test_from(&spec, &long, sigma3, &mut Silent, Some((&bytes, here())))
                .expect("resumed test");
        assert_eq!(resumed, whole, "stopped at offer {k}");
    }
    // Another test's checkpoint is refused.
    let mut first = Stopper::stop_at(1);
    run_triaxial_test_from(&spec, &cfg, sigma3, &mut first, None).unwrap_err();
    let bytes = first.saved.expect("a checkpoint");
    let mut other = cfg.clone();
    other.platen_velocity *= 2.0;
    match run_triaxial_test_from(&spec, &other, sigma3, &mut Silent, Some((&bytes, here()))) {
        Err(LabError::Resume(m)) => assert!(m.contains("`platen_velocity`"), "{m}"),
        r => panic!("not refused: {:?}", r.map(|r| r.peak_deviator)),
    }
}

/// A specimen generation stopped at its checkpoint offers (`stops` of them, spread over the
/// whole generation, the last among them) and resumed ends with the uninterrupted specimen, bit
/// for bit; saving and going on changes nothing. Returns a checkpoint from the middle.
fn generation_resumes(cfg: &SpecimenConfig, size: DVec3, stops: usize) -> Vec<u8> {
    let mat = soildem_lab::Material::triaxial();
    let mut count = Stopper::default();
    let whole = generate_from("triaxial", cfg, &mat, size, &mut count, None).expect("specimen");
    assert!(count.offers > 2 * stops, "{} offers", count.offers);
    assert_eq!(
        whole,
        generate(cfg, &mat, size, &mut |_| {}).expect("specimen")
    );
    let mut saver = Stopper {
        save_every: Some(7),
        ..Stopper::default()
    };
    assert_eq!(
        generate_from("triaxial", cfg, &mat, size, &mut saver, None).expect("specimen"),
        whole
    );
    assert!(saver.saves > 3);
    let mut middle = Vec::new();
    for i in 1..=stops {
        let k = 1 + (count.offers - 1) * i / stops;
        let mut first = Stopper::stop_at(k);
        let e = generate_from("triaxial", cfg, &mat, size, &mut first, None).unwrap_err();
        assert!(matches!(e, LabError::Interrupted { .. }), "{e}");
        let bytes = first.saved.expect("a checkpoint");
        let resumed = generate_from(
            "triaxial",
            cfg,
            &mat,
            size,
            &mut Silent,
            Some((&bytes, here())),
        )
        .expect("resumed generation");
        assert_eq!(resumed, whole, "stopped at offer {k} of {}", count.offers);
        if i == stops / 2 {
            middle = bytes;
        }
    }
    middle
}

#[test]
fn a_specimen_generation_resumed_from_any_phase_ends_with_the_same_specimen() {
    // Radius expansion (five growth stages, the final equilibrium) with floater elimination.
    let expand = SpecimenConfig {
        method: Method::Expand,
        radius_min: 0.016,
        radius_max: 0.02,
        porosity: 0.38,
        min_coordination: 3,
        ..SpecimenConfig::default()
    };
    let size = DVec3::new(0.2, 0.2, 0.3);
    let bytes = generation_resumes(&expand, size, 6);
    // Gravitational settling (fillings, trim) with floater elimination.
    let settle = SpecimenConfig {
        porosity: 0.43,
        min_coordination: 3,
        seed: 3,
        equilibrium_ratio: 1e-2,
        max_steps: 6000,
        ..SpecimenConfig::default()
    };
    assert_eq!(settle.method, Method::Settle);
    generation_resumes(&settle, DVec3::new(0.06, 0.06, 0.03), 6);

    // A checkpoint of another generation or of a test is refused, naming why.
    let mat = soildem_lab::Material::triaxial();
    let refused = |cfg: &SpecimenConfig, size: DVec3, bytes: &[u8]| match generate_from(
        "triaxial",
        cfg,
        &mat,
        size,
        &mut Silent,
        Some((bytes, here())),
    ) {
        Err(LabError::Resume(m)) => m,
        other => panic!("not refused: {:?}", other.map(|s| s.report)),
    };
    let other = SpecimenConfig {
        porosity: 0.39,
        ..expand.clone()
    };
    let m = refused(&other, size, &bytes);
    assert!(m.contains("`specimen.porosity` is 0.39 now"), "{m}");
    let m = refused(&expand, DVec3::new(0.2, 0.2, 0.31), &bytes);
    assert!(m.contains("`size`"), "{m}");
    let cfg = triaxial_config();
    let spec = generate_triaxial_specimen(&cfg, &mut |_| {}).expect("specimen");
    let mut first = Stopper::stop_at(1);
    run_triaxial_test_from(&spec, &cfg, 66.7e3, &mut first, None).unwrap_err();
    let m = refused(&expand, size, &first.saved.expect("a checkpoint"));
    assert!(
        m.contains("it was saved by a triaxial run, this is a triaxial specimen run"),
        "{m}"
    );
    // A generation for the shear box is refused as such, before any key is compared.
    let mut first = Stopper::stop_at(1);
    generate_from("direct_shear", &expand, &mat, size, &mut first, None).unwrap_err();
    let m = refused(&expand, size, &first.saved.expect("a checkpoint"));
    assert!(
        m.contains("it was saved by a direct_shear specimen run, this is a triaxial specimen run"),
        "{m}"
    );
}
