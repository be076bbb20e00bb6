//! Hooks through which a running test reports progress and offers snapshots (for progress bars
//! and VTK output in the command-line tool).

use soildem_engine::Simulation;

/// Receives progress and snapshots from a running test. Every method has a do-nothing default.
pub trait Observer {
    /// `phase` (e.g. "consolidation", "shearing") is `fraction` ∈ [0, 1] done.
    fn progress(&mut self, _phase: &str, _fraction: f64) {}
    /// A snapshot of the model at an output step, labelled with the phase.
    fn snapshot(&mut self, _sim: &Simulation, _phase: &str) {}
    /// A line of information for the log.
    fn note(&mut self, _message: &str) {}
}

/// An observer that ignores everything.
pub struct Silent;

impl Observer for Silent {}
