//! Files written by the virtual tests: per-test `history.csv`, `cracks.csv`, `result.json`, and
//! the envelope's `summary.json` and `run.json`. Every file is written under a temporary name and
//! renamed when complete.

use crate::output::{num, PartFile, CRACKS_HEADER};
use anyhow::{Context, Result};
use serde::Serialize;
use soildem_engine::Crack;
use std::path::Path;

/// A CSV table: header and rows of numbers (or preformatted cells).
pub struct Table {
    header: String,
    body: String,
}

impl Table {
    /// A table with the given column names.
    pub fn new(columns: &[&str]) -> Self {
        Self {
            header: columns.join(","),
            body: String::new(),
        }
    }

    /// Appends one row of numbers.
    pub fn row(&mut self, values: &[f64]) {
        for (k, v) in values.iter().enumerate() {
            if k > 0 {
                self.body.push(',');
            }
            if v.is_nan() {
                // Undefined (e.g. no ball in a measurement sphere): empty cell.
            } else {
                num(&mut self.body, *v);
            }
        }
        self.body.push('\n');
    }

    /// Writes `DIR/NAME` atomically.
    pub fn write(&self, dir: &Path, name: &str) -> Result<()> {
        let mut f = PartFile::create(dir, name, &self.header)?;
        f.write(&self.body)?;
        f.finish()?;
        Ok(())
    }
}

/// Writes `DIR/cracks.csv` (`step,time,id1,id2,x,y,z,mode,sigma,tau`).
pub fn write_cracks(dir: &Path, cracks: &[Crack]) -> Result<()> {
    let mut f = PartFile::create(dir, "cracks.csv", CRACKS_HEADER)?;
    let mut s = String::new();
    for c in cracks {
        s.push_str(&format!("{},", c.step));
        num(&mut s, c.time);
        s.push_str(&format!(",{},{},", c.id1, c.id2));
        for v in [c.position.x, c.position.y, c.position.z] {
            num(&mut s, v);
            s.push(',');
        }
        s.push_str(c.mode.as_str());
        s.push(',');
        num(&mut s, c.sigma);
        s.push(',');
        num(&mut s, c.tau);
        s.push('\n');
    }
    f.write(&s)?;
    f.finish()?;
    Ok(())
}

/// Writes `value` as pretty JSON to `path` atomically.
pub fn write_json<T: Serialize>(path: &Path, value: &T) -> Result<()> {
    let text = serde_json::to_string_pretty(value)?;
    let part = path.with_extension("json.part");
    std::fs::write(&part, text.as_bytes())
        .with_context(|| format!("cannot write {}", part.display()))?;
    std::fs::rename(&part, path).with_context(|| format!("cannot rename {}", part.display()))?;
    Ok(())
}

/// Refuses `dir` when a file of that name is in the way of the directory to be made.
pub fn refuse_file(dir: &Path) -> Result<()> {
    if dir.exists() && !dir.is_dir() {
        anyhow::bail!(
            "cannot create {}: a file of that name exists (a directory is needed)",
            dir.display()
        );
    }
    Ok(())
}

/// Creates `dir` (and parents).
pub fn ensure_dir(dir: &Path) -> Result<()> {
    refuse_file(dir)?;
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))
}
