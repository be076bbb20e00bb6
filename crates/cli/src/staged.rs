//! The end of a run's output: every file written in full and synced under its `.part` name, then
//! renamed to its final name, in order ([`Staged`]).

use anyhow::{Context, Result};
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Renames queued by [`Staged`]: each `.part` file and the name it is to take.
pub type Renames = Vec<(PathBuf, PathBuf)>;

/// Renames `from` to `to`, naming both on failure.
pub fn rename(from: &Path, to: &Path) -> Result<()> {
    std::fs::rename(from, to)
        .with_context(|| format!("cannot rename {} to {}", from.display(), to.display()))
}

/// The files of a finished run, written in full and synced under their `.part` names, that
/// [`Staged::commit`] then gives their final names in the order they were added. Everything that
/// can run out of disk happens before the first rename, so a run that fails there leaves no file
/// under its final name (and `run.json`, added last, is the last to appear).
pub struct Staged {
    pub(crate) dir: PathBuf,
    pub(crate) renames: Renames,
    /// The final names, relative to the output directory, in order.
    pub files: Vec<String>,
}

impl Staged {
    /// Writes `bytes` to `DIR/NAME.part`, syncs it and queues its rename to `NAME`.
    pub fn add(&mut self, name: &str, bytes: &[u8]) -> Result<()> {
        let (part, path) = (self.dir.join(format!("{name}.part")), self.dir.join(name));
        let written = (|| {
            let mut f = File::create(&part)?;
            f.write_all(bytes)?;
            f.sync_all()
        })();
        if let Err(e) = written {
            std::fs::remove_file(&part).ok();
            return Err(e).with_context(|| format!("cannot write {}", part.display()));
        }
        self.renames.push((part, path));
        self.files.push(name.to_string());
        Ok(())
    }

    /// Lists `name` among the outputs without writing it (a file already in place).
    pub fn list(&mut self, name: &str) {
        self.files.push(name.to_string());
    }

    /// Gives every staged file its final name, in order.
    pub fn commit(self) -> Result<()> {
        for (part, path) in &self.renames {
            rename(part, path)?;
        }
        Ok(())
    }
}
