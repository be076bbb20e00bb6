//! # soildem-engine
//!
//! A small 3D discrete element engine: spheres, the linear contact model with Coulomb friction,
//! rolling resistance, the Potyondy–Cundall parallel bond, rigid clumps of balls, periodic boundaries, walls (planes, rectangles, discs,
//! cylinders, triangles and meshes of them) that translate and turn, with servo control or a
//! mass of their own, local and viscous damping, an automatic critical timestep, energy
//! bookkeeping and checkpoints. It knows nothing of soil tests;
//! the virtual laboratory is built on top of it.
//!
//! Conventions follow the project's physics specification: SI units; contact normal from end1 (A) to
//! end2 (B); stored forces act on B; normal forces are compression-positive; bond normal stress σ̄ is
//! tension-positive.
//!
//! The calculation cycle ([`Simulation::step`]) is:
//! 1. move the walls (prescribed velocity or servo),
//! 2. detect contacts (cell list with a skin, rebuilt only when needed),
//! 3. apply the force–displacement laws to every contact (linear, bond, dashpot),
//! 4. sum the forces on each ball and apply local damping,
//! 5. apply the law of motion (central differences).

// Units are written in brackets, `[m]`, throughout the workspace; rustdoc would read them as links.
#![allow(rustdoc::broken_intra_doc_links)]
#![warn(missing_docs)]

pub mod approach;
pub mod balls;
pub mod blocks;
pub mod bonding;
pub mod cell;
pub mod checkpoint;
pub mod clump;
pub mod config;
pub mod contacts;
pub mod detect;
pub mod detect_wide;
pub mod domain;
pub mod energy;
pub mod error;
pub mod huge;
pub mod lanes;
#[cfg(target_arch = "x86_64")]
mod lanes_avx2;
#[cfg(target_arch = "x86_64")]
mod lanes_avx512;
pub mod law;
pub mod mesh;
pub mod motion;
mod motion_lanes;
pub mod packing;
pub mod pairs;
pub mod pass;
pub mod periodic;
pub mod periodic_list;
pub mod shear;
pub mod sim;
mod sim_clumps;
mod sim_constants;
mod sim_energy;
mod sim_rolling;
mod sim_walls;
pub mod state_check;
pub mod team;
pub mod timestep;
pub mod validate;
pub mod wall_body;
pub mod wall_grid;
pub mod wall_lanes;
pub mod walls;

pub use balls::{
    ball_friction, contact_friction, own_or_model, Balls, CLUMP_MEMBER, FIX_ROTATION,
    FIX_TRANSLATION,
};
pub use clump::{Clump, ClumpSpec};
pub use config::{check_threads, Domain, DomainExit, EngineConfig, Timestep, MAX_THREADS};
pub use contacts::{BallContact, WallContact};
pub use domain::RemovedBall;
pub use energy::Energy;
pub use error::EngineError;
pub use glam::DVec3;
pub use law::bond::{Bond, BondModel, BondState, BondStrength, Crack, CrackMode};
pub use law::damping::{Dashpot, DashpotMode};
pub use law::hertz::ShearHistory;
pub use law::linear::{BallStiffness, LinearModel, StiffnessConvention};
pub use law::rolling::{RollingModel, RollingSpring};
pub use periodic::{Axis, CellServo, CellShear, Periodic};
pub use sim::{Simulation, State};
pub use wall_body::{Freedom, WallBody};
pub use walls::{Servo, ServoTarget, Wall, WallShape};
