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

#[cfg(test)]
mod tests {
    use super::Staged;
    use crate::output::PartFile;

    #[test]
    fn a_failure_while_staging_leaves_no_file_under_its_final_name() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path();
        let mut csv = PartFile::create(dir, "a.csv", "x").unwrap();
        csv.write("1\n").unwrap();
        let (part, path) = csv.stage().unwrap();
        let mut staged = Staged {
            dir: dir.to_path_buf(),
            renames: vec![(part, path)],
            files: vec!["a.csv".into()],
        };
        staged.add("packing.csv", b"id\n").unwrap();
        // run.json cannot be written (its `.part` name is taken by a directory): an error, and
        // nothing renamed: the two staged files are still `.part` files.
        std::fs::create_dir(dir.join("run.json.part")).unwrap();
        let err = staged.add("run.json", b"{}").unwrap_err();
        assert!(format!("{err:#}").contains("run.json.part"), "{err:#}");
        let names = |d: &std::path::Path| {
            let mut v: Vec<String> = std::fs::read_dir(d)
                .unwrap()
                .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect();
            v.sort();
            v
        };
        assert_eq!(
            names(dir),
            ["a.csv.part", "packing.csv.part", "run.json.part"]
        );
        // Once everything is written, commit gives the final names in order.
        std::fs::remove_dir(dir.join("run.json.part")).unwrap();
        staged.add("run.json", b"{}").unwrap();
        assert_eq!(staged.files, ["a.csv", "packing.csv", "run.json"]);
        staged.commit().unwrap();
        assert_eq!(names(dir), ["a.csv", "packing.csv", "run.json"]);
        assert_eq!(
            std::fs::read_to_string(dir.join("a.csv")).unwrap(),
            "x\n1\n"
        );
    }
}
