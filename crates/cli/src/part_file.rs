//! One output file written as `NAME.part` while a run goes on and renamed to `NAME` only when it
//! ends ([`PartFile::finish`], or [`PartFile::stage`] and [`crate::staged::Staged::commit`]), so
//! that an interrupted run never leaves a file that looks complete; a resumed run continues the
//! `.part` file it left ([`PartFile::resume`]).

use crate::staged::rename;
use anyhow::{Context, Result};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// One CSV file being written as `NAME.part`.
pub struct PartFile {
    /// Final path `DIR/NAME` [-].
    pub path: PathBuf,
    /// The path `DIR/NAME.part` being written [-].
    pub(crate) part: PathBuf,
    w: BufWriter<File>,
    /// CRC-32 of every byte written to the `.part` file so far (saved beside a checkpoint, so that
    /// a resume can tell the file was edited since).
    crc: crc32fast::Hasher,
}

impl PartFile {
    /// Creates `DIR/NAME.part` (replacing an old one) and writes `header` as its first line.
    pub fn create(dir: &Path, name: &str, header: &str) -> Result<Self> {
        let path = dir.join(name);
        let part = dir.join(format!("{name}.part"));
        let f = File::create(&part).with_context(|| format!("cannot create {}", part.display()))?;
        let mut file = Self {
            path,
            part,
            w: BufWriter::with_capacity(1 << 16, f),
            crc: crc32fast::Hasher::new(),
        };
        file.write(&format!("{header}\n"))?;
        Ok(file)
    }

    /// Continues `DIR/NAME.part`, which an interrupted run left: keeps its header line (which must
    /// be `header`) and its rows up to engine step `step` (the first column), cuts off the rest
    /// (rows written after the checkpoint, a torn last line) and appends after them. `None` when
    /// there is no such file or it has another header.
    pub fn resume(dir: &Path, name: &str, header: &str, step: u64) -> Result<Option<Self>> {
        use std::io::{BufRead, BufReader, Seek, SeekFrom};
        let path = dir.join(name);
        let part = dir.join(format!("{name}.part"));
        let Ok(mut f) = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .open(&part)
        else {
            return Ok(None);
        };
        let cannot = || format!("cannot read {}", part.display());
        let mut r = BufReader::new(&f);
        let mut line = Vec::new();
        r.read_until(b'\n', &mut line).with_context(cannot)?;
        if line != format!("{header}\n").as_bytes() {
            return Ok(None);
        }
        let mut keep = line.len() as u64;
        let mut crc = crc32fast::Hasher::new();
        crc.update(&line);
        loop {
            line.clear();
            let n = r.read_until(b'\n', &mut line).with_context(cannot)?;
            let row_step = std::str::from_utf8(&line)
                .ok()
                .and_then(|l| l.split(',').next())
                .and_then(|s| s.parse::<u64>().ok());
            match row_step {
                Some(s) if s <= step && line.ends_with(b"\n") => {
                    keep += n as u64;
                    crc.update(&line);
                }
                _ => break,
            }
        }
        drop(r);
        f.set_len(keep)
            .and_then(|_| f.seek(SeekFrom::End(0)))
            .with_context(|| format!("cannot write {}", part.display()))?;
        Ok(Some(Self {
            path,
            part,
            w: BufWriter::with_capacity(1 << 16, f),
            crc,
        }))
    }

    /// CRC-32 of the bytes written so far (flushed or not).
    pub fn crc(&self) -> u32 {
        self.crc.clone().finalize()
    }

    /// Appends text.
    pub fn write(&mut self, s: &str) -> Result<()> {
        self.crc.update(s.as_bytes());
        self.w
            .write_all(s.as_bytes())
            .with_context(|| format!("cannot write {}", self.part.display()))
    }

    /// Flushes buffered rows to the `.part` file.
    pub fn flush(&mut self) -> Result<()> {
        self.w
            .flush()
            .with_context(|| format!("cannot write {}", self.part.display()))
    }

    /// Flushes, syncs and renames `NAME.part` to `NAME`.
    pub fn finish(self) -> Result<PathBuf> {
        let (part, path) = self.stage()?;
        rename(&part, &path)?;
        Ok(path)
    }

    /// Flushes and syncs `NAME.part`; returns it with the name it is to take.
    pub fn stage(mut self) -> Result<(PathBuf, PathBuf)> {
        self.flush()?;
        self.w
            .get_ref()
            .sync_all()
            .with_context(|| format!("cannot sync {}", self.part.display()))?;
        Ok((self.part, self.path))
    }
}
