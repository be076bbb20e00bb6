//! Helpers shared by the command-line tests: running `soildem`, writing and reading files, and
//! interrupting a run.

#![allow(dead_code)]

pub mod examples;

use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

/// The `soildem` binary under test.
pub const BIN: &str = env!("CARGO_BIN_EXE_soildem");

/// Runs `soildem ARGS` in `cwd`.
pub fn soildem(args: &[&str], cwd: &Path) -> Output {
    Command::new(BIN)
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("run soildem")
}

/// Writes `text` to `DIR/NAME`; returns the path.
pub fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Runs the scene `text`, written to `DIR/NAME`, into `DIR/OUT` (quietly); it must succeed.
/// Returns the output directory.
pub fn run_scene(dir: &Path, name: &str, text: &str, out: &str) -> PathBuf {
    write(dir, name, text);
    let o = soildem(&["run", name, "--out", out, "-q"], dir);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    dir.join(out)
}

/// The last row of the CSV text `csv`, by column name.
pub fn last_values(csv: &str) -> std::collections::HashMap<String, f64> {
    let header = csv.lines().next().unwrap().split(',');
    let last = csv.lines().last().unwrap().split(',');
    header
        .zip(last)
        .map(|(h, v)| (h.to_string(), v.parse().unwrap()))
        .collect()
}

/// Runs the scene `text` (written to `DIR/bad.toml`) and returns its error log; the run must
/// fail.
pub fn refused(dir: &Path, text: &str) -> String {
    write(dir, "bad.toml", text);
    let o = soildem(&["run", "bad.toml", "--out", "b"], dir);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(!o.status.success(), "accepted: {text}");
    err
}

/// The text of `p` (naming it on failure).
pub fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// Runs `soildem ARGS` in `dir` and sends it SIGINT once its log shows a line holding `marker`;
/// returns its exit status and its whole log.
#[cfg(unix)]
pub fn interrupt_at(args: &[&str], dir: &Path, marker: &str) -> (std::process::ExitStatus, String) {
    let mut child = Command::new(BIN)
        .args(args)
        .current_dir(dir)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut err = BufReader::new(child.stderr.take().unwrap());
    let mut log = String::new();
    loop {
        let mut line = String::new();
        assert!(
            err.read_line(&mut line).unwrap() > 0,
            "the run ended before `{marker}`: {log}"
        );
        log.push_str(&line);
        if line.contains(marker) {
            break;
        }
    }
    // SAFETY: sends a signal to the child process, which is still running (its stderr is open).
    assert_eq!(unsafe { libc::kill(child.id() as i32, libc::SIGINT) }, 0);
    err.read_to_string(&mut log).unwrap();
    (child.wait().unwrap(), log)
}

/// Runs `soildem ARGS` in `dir` and sends it SIGINT once the file `part` holds its first flushed
/// output (a quiet run logs nothing to wait for); returns its output.
#[cfg(unix)]
pub fn interrupt_when_flushed(args: &[&str], dir: &Path, part: &Path) -> Output {
    let mut child = Command::new(BIN)
        .args(args)
        .current_dir(dir)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = std::time::Instant::now();
    while std::fs::metadata(part).map_or(0, |m| m.len()) == 0 {
        assert!(t0.elapsed().as_secs() < 120, "no output flushed");
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended too soon"
        );
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    // SAFETY: sends a signal to the child process, which is still running (checked above).
    assert_eq!(unsafe { libc::kill(child.id() as i32, libc::SIGINT) }, 0);
    child.wait_with_output().unwrap()
}
