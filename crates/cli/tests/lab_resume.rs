//! `soildem triaxial` (and, through the same code, `soildem shear`) stopped by Ctrl-C and
//! continued with `--resume`: the running test saves its checkpoint, the command exits 130 naming
//! how to continue, and the resumed envelope writes the same files as an uninterrupted one.

#![cfg(unix)]

mod common;

use common::{interrupt_at, BIN};
use std::path::Path;
use std::process::Command;

/// Two confinements of a small cell, loaded far enough to take a few seconds.
const CELL: &str = r#"
size = [0.3, 0.3, 0.6]
confining_stresses = [50000.0, 80000.0]
final_axial_strain = 0.15
output_interval = 0.001
[specimen]
radius_min = 0.02
radius_max = 0.026
"#;

fn run(args: &[&str], dir: &Path) -> std::process::Output {
    Command::new(BIN)
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

fn ok(args: &[&str], dir: &Path) {
    let o = run(args, dir);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

fn files(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            if e.path().is_dir() {
                stack.push(e.path());
            } else {
                let rel = e.path().strip_prefix(dir).unwrap().display().to_string();
                out.push(rel);
            }
        }
    }
    out.sort();
    out
}

#[test]
fn an_interrupted_envelope_resumes_and_ends_as_an_uninterrupted_one() {
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    std::fs::write(t.join("cell.toml"), CELL).unwrap();
    let common = ["--config", "cell.toml", "--threads", "1", "--vtk"];
    // Interrupt once the first test has begun its axial loading.
    let mut args = vec!["triaxial"];
    args.extend(common);
    args.extend(["--out", "cut", "--checkpoint-every", "0"]);
    let (status, log) = interrupt_at(&args, t, "[sigma3_50000Pa] loading");
    assert_eq!(status.code(), Some(130), "{log}");
    assert!(
        log.contains("0 finished, 1 saved (sigma3_50000Pa/checkpoint.bin), 1 not started")
            && log.contains(
                "continue with `soildem triaxial --config cell.toml --threads 1 --vtk --out cut \
                 --checkpoint-every 0 --resume`"
            ),
        "{log}"
    );
    let cut = t.join("cut");
    assert!(cut.join("sigma3_50000Pa/checkpoint.bin").is_file());
    assert!(cut.join("specimen.json").is_file() && !cut.join("summary.json").exists());
    assert!(!cut.join("sigma3_50000Pa/result.json").exists());
    assert!(cut.join("sigma3_50000Pa/vtk/series.pvd.part").is_file());

    // A changed configuration is refused, naming the key; so is a directory with nothing to resume.
    std::fs::write(
        t.join("other.toml"),
        CELL.replace("output_interval = 0.001", "output_interval = 0.002"),
    )
    .unwrap();
    let o = run(
        &[
            "triaxial",
            "--config",
            "other.toml",
            "--out",
            "cut",
            "--resume",
            "--vtk",
            "-q",
        ],
        t,
    );
    let msg = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success()
            && msg.contains("`output_interval` is 0.002 now, 0.001 in the saved test")
            && !t.join("cut/sigma3_80000Pa").exists(),
        "{msg}"
    );
    let o = run(&["triaxial", "--out", "nowhere", "--resume", "-q"], t);
    let msg = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && msg.contains("nothing to resume"),
        "{msg}"
    );
    // The options that shape the outputs, and the command, must be those of the interrupted run.
    let refused = |extra: &[&str], what: &str| {
        let mut args = vec![
            "triaxial",
            "--config",
            "cell.toml",
            "--out",
            "cut",
            "--resume",
            "-q",
        ];
        args.extend(extra);
        let o = run(&args, t);
        let msg = String::from_utf8_lossy(&o.stderr).to_string();
        assert!(
            o.status.code() == Some(1) && msg.contains(what),
            "{extra:?}: {msg}"
        );
    };
    refused(&[], "no --vtk");
    refused(&["--vtk", "--vtk-every", "3"], "--vtk --vtk-every 10");
    refused(
        &["--vtk", "--specimen", "cut/specimen.json"],
        "generated its specimen",
    );
    let o = run(&["shear", "--out", "cut", "--resume", "-q"], t);
    let msg = String::from_utf8_lossy(&o.stderr);
    assert!(msg.contains("holds a `soildem triaxial` envelope"), "{msg}");
    for bad in ["-1", "1e30", "nan"] {
        let o = run(
            &[
                "triaxial",
                "--out",
                "cut",
                "--resume",
                "--checkpoint-every",
                bad,
            ],
            t,
        );
        let msg = String::from_utf8_lossy(&o.stderr);
        assert!(
            o.status.code() == Some(2) && msg.contains("allowed range (0 to 1e9)"),
            "{bad}: {msg}"
        );
    }
    // None of the refusals wrote or ran anything.
    assert!(!cut.join("sigma3_80000Pa").exists() && !cut.join("summary.json").exists());

    let mut args = vec!["triaxial"];
    args.extend(common);
    ok(
        &[&args[..], &["--out", "cut", "--resume", "-q"]].concat(),
        t,
    );
    ok(&[&args[..], &["--out", "full", "-q"]].concat(), t);
    let full = t.join("full");
    let listing = files(&full);
    assert_eq!(files(&cut), listing);
    assert!(listing.iter().any(|f| f.ends_with(".vtp")));
    for f in &listing {
        if f == "run.json" {
            continue; // holds the wall time
        }
        let (a, b) = (
            std::fs::read(cut.join(f)).unwrap(),
            std::fs::read(full.join(f)).unwrap(),
        );
        assert!(a == b, "{f} differs");
    }
    // A resume of a finished envelope keeps every test and writes the same summary again.
    let o = run(&[&args[..], &["--out", "cut", "--resume"]].concat(), t);
    let msg = String::from_utf8_lossy(&o.stderr);
    assert!(
        o.status.success() && msg.matches("finished earlier: kept").count() == 2,
        "{msg}"
    );
    assert_eq!(
        std::fs::read(cut.join("summary.json")).unwrap(),
        std::fs::read(full.join("summary.json")).unwrap()
    );
    // A new run may read the specimen an earlier run saved in the same folder.
    ok(
        &[
            &args[..],
            &["--out", "full", "--specimen", "full/specimen.json", "-q"],
        ]
        .concat(),
        t,
    );
    assert!(t.join("full/specimen.json").is_file());
    assert_eq!(
        std::fs::read(cut.join("summary.json")).unwrap(),
        std::fs::read(full.join("summary.json")).unwrap()
    );
}

/// A specimen generation (its equilibrium criterion out of reach, so that it runs to its step cap)
/// of the small cell.
const SLOW_GENESIS: &str = "equilibrium_ratio = 1e-9\nmax_steps = 40000\n";

#[test]
fn an_interrupted_specimen_generation_resumes_to_the_same_specimen() {
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    std::fs::write(t.join("cell.toml"), format!("{CELL}{SLOW_GENESIS}")).unwrap();
    // `soildem specimen`: saved as STEM.checkpoint at the interrupt, resumed with --resume.
    let args = [
        "specimen",
        "triaxial",
        "--config",
        "cell.toml",
        "--out",
        "sp/cut",
    ];
    let (status, log) = interrupt_at(&args, t, "[specimen] generation");
    assert_eq!(status.code(), Some(130), "{log}");
    assert!(
        log.contains("interrupted: the specimen generation saved at step")
            && log.contains("continue with `soildem specimen triaxial --config cell.toml --out sp/cut --resume`"),
        "{log}"
    );
    let ck = t.join("sp/cut.checkpoint");
    assert!(ck.is_file() && !t.join("sp/cut.json").exists());
    ok(&[&args[..], &["--resume", "-q"]].concat(), t);
    assert!(!ck.exists() && t.join("sp/cut.json").is_file());
    ok(
        &[
            "specimen",
            "triaxial",
            "--config",
            "cell.toml",
            "--out",
            "sp/full",
            "-q",
        ],
        t,
    );
    let full = std::fs::read(t.join("sp/full.csv")).unwrap();
    assert!(std::fs::read(t.join("sp/cut.csv")).unwrap() == full);

    // An envelope interrupted in its generation: `specimen.checkpoint` in its folder, resumed
    // with the envelope.
    let args = [
        "triaxial",
        "--config",
        "cell.toml",
        "--out",
        "env",
        "--threads",
        "1",
    ];
    let (status, log) = interrupt_at(&args, t, "[specimen] generation");
    assert_eq!(status.code(), Some(130), "{log}");
    assert!(t.join("env/specimen.checkpoint").is_file(), "{log}");
    // A changed specimen table is refused, naming the key.
    std::fs::write(
        t.join("other.toml"),
        format!("{CELL}{SLOW_GENESIS}").replace("radius_max = 0.026", "radius_max = 0.025"),
    )
    .unwrap();
    let o = run(
        &[
            "triaxial",
            "--config",
            "other.toml",
            "--out",
            "env",
            "--threads",
            "1",
            "--resume",
            "-q",
        ],
        t,
    );
    let msg = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && msg.contains("radius_max"), "{msg}");
    ok(&[&args[..], &["--resume", "-q"]].concat(), t);
    assert!(!t.join("env/specimen.checkpoint").exists());
    assert!(std::fs::read(t.join("env/specimen.csv")).unwrap() == full);
    assert!(t.join("env/summary.json").is_file());
}
