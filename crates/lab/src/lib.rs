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
pub mod material;
pub mod measure;
pub mod observer;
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
pub use specimen::{Method, Specimen, SpecimenConfig, SpecimenReport};
pub mod triaxial;
pub mod triaxial_config;
pub mod triaxial_rig;

/// The first stress of `list` [Pa] that rounds to the same whole pascal as an earlier one (the
/// tests of a series are named, and their folders written, by the stress in whole pascals).
pub fn repeated_stress(list: &[f64]) -> Option<f64> {
    let label = |s: f64| format!("{s:.0}");
    list.iter()
        .enumerate()
        .find(|(i, &s)| list[..*i].iter().any(|&t| label(t) == label(s)))
        .map(|(_, &s)| s)
}
