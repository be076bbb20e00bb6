//! Helpers for the tests of the scenes of `examples/`: running one as written and reading its
//! outputs.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use super::BIN;

/// Runs `examples/NAME.toml` into a fresh directory; returns it.
pub fn run(name: &str, tmp: &Path) -> PathBuf {
    run_with(name, tmp, name, &[])
}

/// Runs `examples/NAME.toml` into `TMP/OUT` with the extra arguments `extra`; returns it.
pub fn run_with(name: &str, tmp: &Path, out: &str, extra: &[&str]) -> PathBuf {
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../examples/{name}.toml"));
    let out = tmp.join(out);
    let o = Command::new(BIN)
        .args([
            "run",
            "-q",
            scene.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .args(extra)
        .output()
        .expect("run soildem");
    assert!(
        o.status.success(),
        "{name}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    out
}

/// The rows of a CSV as maps from column name to text.
pub fn rows(p: &Path) -> Vec<HashMap<String, String>> {
    let text = std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    lines
        .map(|l| {
            header
                .iter()
                .cloned()
                .zip(l.split(',').map(String::from))
                .collect()
        })
        .collect()
}

/// The number in column `k` of a row.
pub fn num(r: &HashMap<String, String>, k: &str) -> f64 {
    r[k].parse().unwrap()
}

/// The step of a row.
pub fn step(r: &HashMap<String, String>) -> u64 {
    r["step"].parse().unwrap()
}

/// `run.json` of the run in `out`.
pub fn run_json(out: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap()
}

/// The first step of the stage `name` of a run's `run.json`.
pub fn stage_start(run: &serde_json::Value, name: &str) -> u64 {
    let stages = run["stages"].as_array().unwrap();
    let s = stages.iter().find(|s| s["name"] == name).unwrap();
    s["start_step"].as_u64().unwrap()
}

/// The rows of `walls.csv` of wall `id` at the last step.
pub fn last_wall(out: &Path, id: &str) -> HashMap<String, String> {
    rows(&out.join("walls.csv"))
        .into_iter()
        .rfind(|r| r["wall"] == id)
        .unwrap()
}
