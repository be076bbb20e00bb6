//! Helpers shared by the command-line tests: running `soildem`, writing and reading files, and
//! interrupting a run.

#![allow(dead_code)]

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
