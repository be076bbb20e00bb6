//! # soildem-lab
//!
//! The virtual soil laboratory on top of the engine: bonded-particle materials (the paper's
//! Table 1), specimens made by gravitational settling or radius expansion, the direct shear box and
//! the triaxial test, and measurement spheres.

pub mod error;
pub mod material;
pub mod measure;
pub mod observer;
pub mod rig;
pub mod shear;
pub mod shear_rig;
pub mod specimen;
pub mod specimen_io;

pub use error::LabError;
pub use material::Material;
pub use specimen::{generate, Method, Specimen, SpecimenConfig, SpecimenReport};
pub mod triaxial;
pub mod triaxial_config;
pub mod triaxial_rig;
