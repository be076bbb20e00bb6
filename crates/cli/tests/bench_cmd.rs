//! `soildem bench`: argument errors and the RESULT line.

use std::path::Path;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_soildem");

#[test]
fn bench_without_pack_fails_clearly() {
    let o = Command::new(BIN)
        .args([
            "bench", "--lx", "0.1", "--ly", "0.1", "--h", "0.1", "--steps", "10",
        ])
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("--pack"), "{err}");
}

#[test]
fn bench_help_documents_the_result_line() {
    let o = Command::new(BIN)
        .args(["bench", "--help"])
        .output()
        .unwrap();
    assert!(o.status.success());
    let out = String::from_utf8_lossy(&o.stdout);
    for k in [
        "--pack",
        "--lx",
        "--ly",
        "--h",
        "--steps",
        "--threads",
        "--bonded",
        "--warmup",
        "RESULT",
        "psps",
    ] {
        assert!(out.contains(k), "{k} missing from bench --help");
    }
}

#[test]
fn bench_prints_the_result_line() {
    let pack = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/packs/settle_box.csv");
    for bonded in [false, true] {
        let mut args = vec![
            "bench",
            "--pack",
            pack.to_str().unwrap(),
            "--lx",
            "0.0264",
            "--ly",
            "0.0264",
            "--h",
            "0.05",
            "--steps",
            "20",
            "--warmup",
            "2",
            "--threads",
            "2",
        ];
        if bonded {
            args.push("--bonded");
        }
        let o = Command::new(BIN).args(&args).output().unwrap();
        let out = String::from_utf8_lossy(&o.stdout);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let line = out
            .lines()
            .find(|l| l.starts_with("RESULT "))
            .expect("RESULT line");
        let keys: Vec<&str> = line
            .split(' ')
            .skip(1)
            .map(|kv| kv.split('=').next().unwrap())
            .collect();
        assert_eq!(
            keys,
            [
                "n",
                "threads",
                "bonded",
                "steps",
                "seconds",
                "psps",
                "contacts",
                "bytes_per_ball"
            ],
            "{line}"
        );
        assert!(
            line.contains("n=324 ") && line.contains(&format!("bonded={bonded} ")),
            "{line}"
        );
        assert!(out.lines().count() >= 2, "human line missing: {out}");
    }
}
