//! Checkpoints: the full model state in a versioned binary file, written atomically.
//!
//! Layout: the 8 magic bytes `SOILDEMC`, a little-endian u32 format version, the little-endian u64
//! length of the body, the body (the postcard encoding of [`State`]) and the little-endian CRC-32
//! of the body. A file is written to `NAME.tmp`, flushed and renamed, so a crash never leaves a
//! truncated checkpoint under the final name; a file damaged later fails its checksum, and a body
//! that decodes to an inconsistent state (by hand, or a checksum collision) fails the checks of
//! [`crate::state_check`]: either is refused with the reason, never run.

use crate::error::EngineError;
use crate::sim::{Simulation, State};
use std::io::Write;
use std::path::Path;

/// Magic bytes at the start of every checkpoint.
pub const MAGIC: &[u8; 8] = b"SOILDEMC";
/// Format version written by this build.
pub const VERSION: u32 = 25;

/// Bytes before the body: magic, version, body length.
const HEADER: usize = 8 + 4 + 8;

fn err(path: &Path, reason: impl std::fmt::Display) -> EngineError {
    EngineError::Checkpoint {
        path: path.display().to_string(),
        reason: reason.to_string(),
    }
}

/// Writes `bytes` to `path` atomically (temporary file `PATH.tmp`, fsync, rename): `path` is
/// either its old self or complete. On failure the temporary file is removed.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let tmp = path.with_extension(match path.extension() {
        Some(e) => format!("{}.tmp", e.to_string_lossy()),
        None => "tmp".to_string(),
    });
    let written = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if written.is_err() {
        std::fs::remove_file(&tmp).ok();
    }
    written
}

/// Frames `body` as a file of kind `magic`, format `version`: magic, version, body length, body,
/// CRC-32 of the body (the layout of the module documentation).
pub fn frame(magic: &[u8; 8], version: u32, body: &[u8]) -> Vec<u8> {
    let mut bytes = Vec::with_capacity(HEADER + body.len() + 4);
    bytes.extend_from_slice(magic);
    bytes.extend_from_slice(&version.to_le_bytes());
    bytes.extend_from_slice(&(body.len() as u64).to_le_bytes());
    bytes.extend_from_slice(body);
    bytes.extend_from_slice(&crc32fast::hash(body).to_le_bytes());
    bytes
}

/// The body of a file framed by [`frame`] with `magic` and `version`, or why it is refused (not
/// such a file — `what` names the kind, e.g. "checkpoint" —, another format version, truncated,
/// trailing bytes, a checksum that disagrees).
pub fn unframe<'a>(
    bytes: &'a [u8],
    magic: &[u8; 8],
    version: u32,
    what: &str,
) -> Result<&'a [u8], String> {
    if bytes.len() < 12 || &bytes[..8] != magic {
        return Err(format!("not a soildem {what} (bad magic bytes)"));
    }
    let found = u32::from_le_bytes(bytes[8..12].try_into().unwrap());
    if found != version {
        return Err(format!(
            "format version {found}, this build reads version {version}"
        ));
    }
    if bytes.len() < HEADER {
        return Err("truncated (no body length)".into());
    }
    let len = u64::from_le_bytes(bytes[12..HEADER].try_into().unwrap());
    let body = usize::try_from(len)
        .ok()
        .and_then(|l| bytes.get(HEADER..HEADER.checked_add(l)?))
        .ok_or_else(|| format!("truncated: the body of {len} bytes is not all there"))?;
    let end = HEADER + body.len();
    let Some(sum) = bytes.get(end..end + 4) else {
        return Err("truncated: no checksum".into());
    };
    if bytes.len() != end + 4 {
        return Err(format!(
            "{} bytes after the checksum",
            bytes.len() - end - 4
        ));
    }
    let (stored, computed) = (
        u32::from_le_bytes(sum.try_into().unwrap()),
        crc32fast::hash(body),
    );
    if stored != computed {
        return Err(format!(
            "damaged: checksum {computed:08x} of the body, {stored:08x} stored"
        ));
    }
    Ok(body)
}

impl Simulation {
    /// The full state as the bytes of a checkpoint file (what [`Simulation::save_checkpoint`] writes).
    pub fn checkpoint_bytes(&self) -> Result<Vec<u8>, EngineError> {
        let body =
            postcard::to_allocvec(&self.state).map_err(|e| err(Path::new("checkpoint"), e))?;
        Ok(frame(MAGIC, VERSION, &body))
    }

    /// Saves the full state to `path`.
    pub fn save_checkpoint(&self, path: &Path) -> Result<(), EngineError> {
        let bytes = self.checkpoint_bytes().map_err(|e| match e {
            EngineError::Checkpoint { reason, .. } => err(path, reason),
            other => other,
        })?;
        write_atomic(path, &bytes).map_err(|e| err(path, e))
    }

    /// Loads a model from a checkpoint; `threads` overrides the stored thread count if given.
    pub fn load_checkpoint(path: &Path, threads: Option<usize>) -> Result<Simulation, EngineError> {
        let bytes = std::fs::read(path).map_err(|e| err(path, e))?;
        Self::from_checkpoint_bytes(&bytes, threads, path)
    }

    /// A model from the bytes of a checkpoint file; `threads` overrides the stored thread count if
    /// given; `path` names the file in errors.
    pub fn from_checkpoint_bytes(
        bytes: &[u8],
        threads: Option<usize>,
        path: &Path,
    ) -> Result<Simulation, EngineError> {
        let body = unframe(bytes, MAGIC, VERSION, "checkpoint").map_err(|r| err(path, r))?;
        let mut state: State = postcard::from_bytes(body).map_err(|e| err(path, e))?;
        if let Some(t) = threads {
            state.config.threads = t;
        }
        crate::state_check::check_state(&state, true)
            .map_err(|r| err(path, format!("inconsistent state: {r}")))?;
        Simulation::from_state(state).map_err(|e| match e {
            EngineError::Checkpoint { .. } => e,
            other => err(path, other),
        })
    }
}
