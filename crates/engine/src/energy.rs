//! Energy bookkeeping: kinetic, contact strain, bond strain, friction slip, damping, bond breakage,
//! boundary and body work, and the balance residual.

use serde::{Deserialize, Serialize};

/// Energies of the model at one instant [J]. Stored energies are evaluated at the step's time;
/// dissipated and work terms are accumulated since the start of the run.
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize, PartialEq)]
pub struct Energy {
    /// Kinetic energy Σ½mv² + ½Iω², velocities at the step's integer time [J].
    pub kinetic: f64,
    /// Strain energy of the linear springs ΣF_n²/2k_n + |F_s|²/2k_s [J].
    pub contact_strain: f64,
    /// Strain energy of the intact parallel bonds (physics.md §8.1) [J].
    pub bond_strain: f64,
    /// Energy dissipated by friction slip, accumulated [J].
    pub slip: f64,
    /// Energy dissipated by local damping, accumulated [J].
    pub local_damping: f64,
    /// Energy dissipated by viscous dashpots, accumulated [J].
    pub dashpot: f64,
    /// Strain energy of the rolling springs Σ|M_r|²/2k_r ([`crate::law::rolling`]) [J].
    #[serde(default)]
    pub rolling_strain: f64,
    /// Energy dissipated by rolling slip, accumulated [J].
    #[serde(default)]
    pub rolling_slip: f64,
    /// Strain energy released by broken bonds, accumulated [J].
    pub bond_break: f64,
    /// Work done on the balls by walls and by fixed (velocity-driven) balls, accumulated [J].
    pub boundary_work: f64,
    /// Work done by gravity and applied forces, accumulated [J].
    pub body_work: f64,
    /// Energy taken by the balls removed on leaving the domain or by hand
    /// ([`crate::Simulation::retain_balls`]; their kinetic energy and the
    /// strain energy of their contacts and bonds), accumulated [J].
    #[serde(default)]
    pub removed: f64,
    /// Stored + kinetic energy at the start of the run [J].
    pub initial: f64,
}

impl Energy {
    /// Stored + kinetic energy now [J].
    pub fn mechanical(&self) -> f64 {
        self.kinetic + self.contact_strain + self.bond_strain + self.rolling_strain
    }

    /// Balance residual: (stored + kinetic + dissipated + removed) − (initial + work in) [J]. Zero
    /// for an exact integrator; for the leapfrog scheme it is O(Δt²), and O(Δt) with dashpots
    /// (their work is summed from the half-step velocities).
    pub fn residual(&self) -> f64 {
        self.mechanical()
            + self.slip
            + self.rolling_slip
            + self.local_damping
            + self.dashpot
            + self.bond_break
            + self.removed
            - self.initial
            - self.boundary_work
            - self.body_work
    }
}
