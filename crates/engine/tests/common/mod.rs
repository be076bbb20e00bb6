//! Shared builders for the engine's analytic tests.
#![allow(dead_code)]

use soildem_engine::*;

/// A config with no gravity, no damping, contact-level stiffnesses and a fixed timestep.
pub fn config(kn: f64, ks: f64, mu: f64, dt: f64) -> EngineConfig {
    EngineConfig {
        timestep: Timestep::Fixed(dt),
        gravity: DVec3::ZERO,
        local_damping: 0.0,
        contact: LinearModel {
            stiffness: StiffnessConvention::Contact { kn, ks },
            friction: mu,
        },
        ..EngineConfig::default()
    }
}

/// An infinite plane wall.
pub fn plane(id: u64, point: DVec3, normal: DVec3, kn: f64, ks: f64, mu: f64) -> Wall {
    Wall::new(id, WallShape::Plane { point, normal }, kn, ks, mu)
}

/// Bond model with PFC4 strengths.
pub fn bond_model(lambda: f64, kn: f64, ks: f64, sn: f64, ss: f64, beta: f64) -> BondModel {
    BondModel {
        radius_multiplier: lambda,
        kn,
        ks,
        strength: BondStrength::Pfc4 {
            normal_strength: sn,
            shear_strength: ss,
        },
        moment_factor: beta,
    }
}
