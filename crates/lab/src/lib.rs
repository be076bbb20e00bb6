//! # soildem-lab
//!
//! The virtual soil laboratory on top of the engine: bonded-particle materials (the paper's
//! Table 1), specimens made by gravitational settling or radius expansion, the direct shear box and
//! the triaxial test, and measurement spheres.

// Units are written in brackets, `[m]`, throughout the workspace; rustdoc would read them as links.
#![allow(rustdoc::broken_intra_doc_links)]
#![warn(missing_docs)]

pub mod error;
pub mod genesis;
pub mod gradation;
pub mod material;
pub mod measure;
pub mod observer;
pub mod placement;
pub mod resume;
pub mod rig;
pub mod scatter;
pub mod shear;
pub mod shear_rig;
pub mod specimen;
pub mod specimen_io;
pub mod spheres;
pub mod stress;

pub use error::LabError;
pub use genesis::{generate, generate_from};
pub use material::Material;
pub use specimen::{GradationBin, Method, Specimen, SpecimenConfig, SpecimenReport};
pub mod triaxial;
pub mod triaxial_config;
pub mod triaxial_rig;

/// The most steps a run, or one phase of a test, may take: 10¹² [steps]. A longer one would not
/// end in any useful time (10¹² steps of a single ball take hours, of a specimen years), and past
/// about 2⁵³ steps the simulated time, a sum of timesteps, would stop growing.
pub const MAX_STEPS: u64 = 1_000_000_000_000;

/// Refuses `key` = `value` when it makes a phase of `steps` steps (a length over a speed and Δt,
/// so possibly huge or not finite) at the timestep `dt` [s]: more than [`MAX_STEPS`]. `formula`
/// says how the steps are counted (`shear_displacement / (shear_velocity Δt)`), `timestep` where
/// Δt comes from.
pub fn check_phase_steps(
    (key, value): (&str, f64),
    formula: &str,
    steps: f64,
    (dt, timestep): (f64, &str),
) -> Result<(), LabError> {
    if steps.is_nan() || steps > MAX_STEPS as f64 {
        return Err(LabError::config(
            key,
            value,
            &format!(
                "{formula} at most {:e} steps; with Δt = {dt:.4e} s ({timestep}) it makes \
                 {steps:.3e}",
                MAX_STEPS as f64
            ),
        ));
    }
    Ok(())
}

/// The first stress of `list` [Pa] that rounds to the same whole pascal as an earlier one (the
/// tests of a series are named, and their folders written, by the stress in whole pascals).
pub fn repeated_stress(list: &[f64]) -> Option<f64> {
    let label = |s: f64| format!("{s:.0}");
    list.iter()
        .enumerate()
        .find(|(i, &s)| list[..*i].iter().any(|&t| label(t) == label(s)))
        .map(|(_, &s)| s)
}
