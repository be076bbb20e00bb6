//! Checkpoints: the full model state in a versioned binary file, written atomically.
//!
//! Layout: the 8 magic bytes `SOILDEMC`, a little-endian u32 format version, then the postcard
//! encoding of [`State`]. A file is written to `NAME.tmp`, flushed and renamed, so a crash never
//! leaves a truncated checkpoint under the final name.

use crate::error::EngineError;
use crate::sim::{Simulation, State};
use std::io::Write;
use std::path::Path;

/// Magic bytes at the start of every checkpoint.
pub const MAGIC: &[u8; 8] = b"SOILDEMC";
/// Format version written by this build.
pub const VERSION: u32 = 4;

fn err(path: &Path, reason: impl std::fmt::Display) -> EngineError {
    EngineError::Checkpoint {
        path: path.display().to_string(),
        reason: reason.to_string(),
    }
}

/// Writes `bytes` to `path` atomically (temporary file, fsync, rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let tmp = path.with_extension(match path.extension() {
        Some(e) => format!("{}.tmp", e.to_string_lossy()),
        None => "tmp".to_string(),
    });
    {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    std::fs::rename(&tmp, path)
}

impl Simulation {
    /// Saves the full state to `path`.
    pub fn save_checkpoint(&self, path: &Path) -> Result<(), EngineError> {
        let body = postcard::to_allocvec(&self.state).map_err(|e| err(path, e))?;
        let mut bytes = Vec::with_capacity(body.len() + 12);
        bytes.extend_from_slice(MAGIC);
        bytes.extend_from_slice(&VERSION.to_le_bytes());
        bytes.extend_from_slice(&body);
        write_atomic(path, &bytes).map_err(|e| err(path, e))
    }

    /// Loads a model from a checkpoint; `threads` overrides the stored thread count if given.
    pub fn load_checkpoint(path: &Path, threads: Option<usize>) -> Result<Simulation, EngineError> {
        let bytes = std::fs::read(path).map_err(|e| err(path, e))?;
        if bytes.len() < 12 || &bytes[..8] != MAGIC {
            return Err(err(path, "not a soildem checkpoint (bad magic bytes)"));
        }
        let version = u32::from_le_bytes(bytes[8..12].try_into().unwrap());
        if version != VERSION {
            return Err(err(
                path,
                format!("format version {version}, this build reads version {VERSION}"),
            ));
        }
        let mut state: State = postcard::from_bytes(&bytes[12..]).map_err(|e| err(path, e))?;
        if let Some(t) = threads {
            state.config.threads = t;
        }
        Simulation::from_state(state)
    }
}
