//! `soildem bench`: argument errors and the RESULT line.

use std::path::Path;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_soildem");

/// The arguments of a bench run of `steps` steps on the settled 2,000-ball pack (whose balls
/// touch) in its box, then `extra`.
fn pack_args(steps: &str, extra: &[&str]) -> Vec<String> {
    let pack = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../bench/packs/settled2000.csv");
    let box_ = [
        "--lx", "0.0693", "--ly", "0.0693", "--h", "0.1134", "--steps", steps,
    ];
    let mut args = vec![
        "bench".to_string(),
        "--pack".into(),
        pack.display().to_string(),
    ];
    args.extend(box_.iter().chain(extra).map(|s| s.to_string()));
    args
}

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
        let mut expected = vec![
            "n",
            "threads",
            "bonded",
            "steps",
            "seconds",
            "psps",
            "contacts",
            "bytes_per_ball",
            "lanes",
        ];
        if bonded {
            expected.push("bond_gap");
        }
        assert_eq!(keys, expected, "{line}");
        assert!(
            line.contains("n=324 ") && line.contains(&format!("bonded={bonded} ")),
            "{line}"
        );
        assert!(out.lines().count() >= 2, "human line missing: {out}");
    }
}

#[test]
fn bench_bond_gap_sets_the_bonds_and_rejects_a_negative_gap() {
    let run = |gap: &str| {
        Command::new(BIN)
            .args(pack_args(
                "2",
                &["--warmup", "0", "--bonded", "--bond-gap", gap],
            ))
            .output()
            .unwrap()
    };
    let bonds = |gap: &str| {
        let o = run(gap);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let out = String::from_utf8_lossy(&o.stdout).to_string();
        let words: Vec<&str> = out.split_whitespace().collect();
        let at = words
            .iter()
            .position(|w| w.starts_with("bonds"))
            .expect("bond count");
        words[at - 1].parse::<usize>().unwrap()
    };
    // A wider gap bonds more pairs; every pair within 0 m touches.
    let (touching, wide) = (bonds("0"), bonds("1e-4"));
    assert!(touching > 0 && wide > touching, "{touching} {wide}");
    // A list of gaps: a bonded run for each, in order, each naming its gap.
    let o = run("1e-4,0");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8_lossy(&o.stdout);
    let gaps: Vec<&str> = out
        .lines()
        .filter(|l| l.starts_with("RESULT "))
        .map(|l| l.rsplit(' ').next().unwrap())
        .collect();
    assert_eq!(gaps, ["bond_gap=0.0001", "bond_gap=0"], "{out}");
    let o = run("-1");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("`--bond-gap`") && err.contains("-1"),
        "{err}"
    );
    assert!(err.contains(">= 0 m"), "{err}");
}

#[test]
fn bench_suite_runs_the_standard_packs_and_summarises() {
    let packs = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../bench/packs");
    let dir = std::env::temp_dir().join(format!("soildem-bench-suite-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("suite.csv");
    let o = Command::new(BIN)
        .args([
            "bench", "--sizes", "2000", "--ps", "40000", "--warmup", "1", "--reps", "2",
        ])
        .args(["--threads", "1,2", "--packs", packs.to_str().unwrap()])
        .args(["--csv", csv.to_str().unwrap()])
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // Unbonded and bonded, one and two threads, 40,000 particle-steps = 20 steps each, two rounds.
    let results: Vec<&str> = out.lines().filter(|l| l.starts_with("RESULT ")).collect();
    assert_eq!(results.len(), 8, "{out}");
    for (line, (threads, bonded)) in
        results
            .iter()
            .zip([(1, false), (2, false), (1, true), (2, true)])
    {
        assert!(
            line.contains(&format!(
                "n=2000 threads={threads} bonded={bonded} steps=20 "
            )),
            "{line}"
        );
    }
    let table: Vec<&str> = out
        .lines()
        .skip_while(|l| !l.starts_with("soildem bench summary"))
        .collect();
    assert_eq!(table.len(), 5, "{out}");
    assert!(table[1].contains("bonded/unbonded") && table[1].contains("speed-up"));
    assert!(
        table[2].split_whitespace().take(2).eq(["2000", "1"]),
        "{}",
        table[2]
    );
    assert!(
        table[3].split_whitespace().take(2).eq(["2000", "2"]),
        "{}",
        table[3]
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let rows: Vec<&str> = text.lines().collect();
    assert_eq!(
        rows[0],
        "n,threads,bonded,steps,seconds,psps,contacts,bytes_per_ball,bond_gap"
    );
    // The fastest run of each configuration.
    assert_eq!(rows.len(), 5, "{text}");
    assert!(!dir.join("suite.csv.part").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bench_suite_rejects_unknown_sizes_and_missing_packs() {
    let o = Command::new(BIN)
        .args(["bench", "--sizes", "3000"])
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("`--sizes`") && err.contains("3000"), "{err}");
    let o = Command::new(BIN)
        .args(["bench", "--sizes", "2000", "--packs", "no-such-folder"])
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("no-such-folder") && err.contains("--packs"),
        "{err}"
    );
}

/// `--lattice N --settle S` writes a settled pack, the same bytes on one and two threads, numbered
/// 1..N; the file is a pack that `--pack` reads and settles further; without `--write-pack`, or
/// without a pack, `--settle` is refused.
#[test]
fn bench_settle_writes_the_same_pack_on_any_thread_count() {
    let dir = std::env::temp_dir().join(format!("soildem-bench-settle-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let geometry = ["--lx", "0.04", "--ly", "0.04", "--h", "0.06"];
    let settle = |source: &[&str], threads: &str, out: &Path| {
        let o = Command::new(BIN)
            .arg("bench")
            .args(source)
            .args(geometry)
            .args(["--settle", "20000", "--threads", threads])
            .args(["--write-pack", out.to_str().unwrap()])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stdout).into_owned()
    };
    let (one, two) = (dir.join("one.csv"), dir.join("two.csv"));
    let out = settle(&["--lattice", "150"], "1", &one);
    assert!(out.contains("settled 150 balls for 20000 steps"), "{out}");
    settle(&["--lattice", "150"], "2", &two);
    let text = std::fs::read_to_string(&one).unwrap();
    assert_eq!(text, std::fs::read_to_string(&two).unwrap());
    let rows: Vec<&str> = text.lines().collect();
    assert_eq!(rows[0], "id,x,y,z,radius");
    assert_eq!(rows.len(), 151);
    let ids: Vec<u64> = rows[1..]
        .iter()
        .map(|r| r.split(',').next().unwrap().parse().unwrap())
        .collect();
    assert_eq!(ids, (1..=150).collect::<Vec<u64>>());
    // The balls fell: the lattice's five layers spanned the box (its top two at z = 0.057 and
    // 0.043 m); settled, the 150 balls fill about 3 cm.
    for r in &rows[1..] {
        let z: f64 = r.split(',').nth(3).unwrap().parse().unwrap();
        assert!(z < 0.035, "{r}");
    }
    let again = dir.join("again.csv");
    let out = settle(&["--pack", one.to_str().unwrap()], "1", &again);
    assert!(out.contains("settled 150 balls"), "{out}");
    let o = Command::new(BIN)
        .args(["bench", "--pack", one.to_str().unwrap()])
        .args(geometry)
        .args(["--steps", "5", "--warmup", "0"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("RESULT n=150 "));
    for args in [
        &["--lattice", "150", "--settle", "10"][..],
        &["--settle", "10", "--write-pack", "x.csv"][..],
        &[
            "--lattice",
            "100000",
            "--settle",
            "10",
            "--write-pack",
            "x.csv",
        ][..],
        &[
            "--lattice",
            "10",
            "--settle",
            "10",
            "--bonded",
            "--write-pack",
            "x.csv",
        ][..],
    ] {
        let o = Command::new(BIN)
            .arg("bench")
            .args(args)
            .args(geometry)
            .current_dir(&dir)
            .output()
            .unwrap();
        assert!(!o.status.success(), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            err.contains("--write-pack") || err.contains("--pack") || err.contains("--lattice"),
            "{args:?}: {err}"
        );
    }
    // A box that is not one: refused, naming the option and the value.
    let o = Command::new(BIN)
        .args([
            "bench",
            "--lattice",
            "10",
            "--settle",
            "10",
            "--write-pack",
            "x.csv",
        ])
        .args(["--lx=-0.04", "--ly", "0.04", "--h", "0.06"])
        .current_dir(&dir)
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("`--lx`") && err.contains("-0.04"), "{err}");
    assert!(!dir.join("x.csv").exists());
    // A --write-pack that is a directory is refused before the settling, and leaves nothing.
    std::fs::create_dir_all(dir.join("packs.d")).unwrap();
    let o = Command::new(BIN)
        .args(["bench", "--lattice", "10", "--settle", "10"])
        .args(["--write-pack", "packs.d", "--lx", "0.04", "--ly", "0.04"])
        .args(["--h", "0.06"])
        .current_dir(&dir)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("`--write-pack`") && err.contains("directory"),
        "{err}"
    );
    assert!(!dir.join("packs.tmp").exists() && !dir.join("packs.d.tmp").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A pack timed in a box it does not fit is refused, naming the ball and the box; the suite's own
/// options are refused with `--pack`, not ignored.
#[test]
fn bench_pack_refuses_a_box_it_does_not_fit_and_the_suite_options() {
    let pack = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../bench/packs/settled2000.csv");
    let pack = pack.to_str().unwrap();
    let base = ["bench", "--pack", pack, "--ly", "0.0693", "--h", "0.1134"];
    let o = Command::new(BIN)
        .args(base)
        .args(["--lx", "0.01", "--steps", "1"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("lies outside the box") && err.contains("--lx"),
        "{err}"
    );
    for extra in [
        ["--csv", "x.csv"],
        ["--reps", "2"],
        ["--ps", "1e6"],
        ["--sizes", "2000"],
    ] {
        let o = Command::new(BIN)
            .args(base)
            .args(["--lx", "0.0693", "--steps", "1"])
            .args(extra)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            !o.status.success() && err.contains(extra[0]) && err.contains("--pack"),
            "{extra:?}: {err}"
        );
    }
}

/// `--rolling-friction` gives the bench pack rolling resistance (the RESULT line says so) and is
/// refused when negative or without `--pack`; output piped into a reader that has gone ends the
/// process quietly, without a panic.
#[test]
fn bench_rolling_friction_and_a_closed_pipe() {
    let args = |mu: &str| pack_args("20", &["--rolling-friction", mu]);
    let o = Command::new(BIN).args(args("0.1")).output().unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{out}");
    assert!(out.contains("rolling_friction=0.1"), "{out}");
    let o = Command::new(BIN).args(args("-0.1")).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("`--rolling-friction`: -0.1"),
        "{err}"
    );
    let o = Command::new(BIN)
        .args(["bench", "--rolling-friction", "0.1"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("--pack"), "{err}");
    // The reader closes its end before the bench writes its lines.
    let mut child = Command::new(BIN)
        .args(args("0"))
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!err.contains("panicked"), "{err}");
}

/// `--periodic` runs the pack periodic on x and y without its four side walls (the RESULT line
/// says so; the pack settled that way, bench/packs/periodic2000.csv, has its balls inside the
/// cell), and is refused without `--pack`.
#[test]
fn bench_periodic_runs_without_side_walls_and_needs_a_pack() {
    let pack = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../bench/packs/periodic2000.csv");
    let mut args = pack_args("20", &["--periodic"]);
    args[2] = pack.display().to_string();
    let o = Command::new(BIN).args(&args).output().unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{out}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        out.contains("periodic=xy") && out.contains("n=2000"),
        "{out}"
    );
    let o = Command::new(BIN)
        .args(["bench", "--periodic"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("--periodic"), "{err}");
}
