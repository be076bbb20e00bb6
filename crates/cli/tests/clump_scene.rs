//! Clumps in scenes: a free dumbbell's centre of mass moves at its velocity and its members keep
//! their distance; a held clump turns at its angular velocity; bonds form only between clumps
//! and free balls; run.json and `--check` list the clumps with every default; bad entries are
//! refused by name; an interrupted or resumed run ends as an uninterrupted one.

mod common;

use common::{read, refused, run_scene, soildem, write};
use std::path::Path;

/// A dumbbell of balls 1 and 2 (R = 5 mm, centres 6 mm apart) and ball 3, free, far off; no
/// gravity, no damping.
const DUMBBELL: &str = r#"
[simulation]
timestep = 1.0e-5
steps = 20000
gravity = [0.0, 0.0, 0.0]
local_damping = 0.0
[contact]
convention = "contact"
kn = 1.0e5
ks = 5.0e4
friction = 0.5
[[ball]]
id = 1
position = [-0.003, 0.0, 0.0]
radius = 0.005
density = 2600.0
velocity = [5.0, 5.0, 5.0]
[[ball]]
id = 2
position = [0.003, 0.0, 0.0]
radius = 0.005
density = 2600.0
[[ball]]
id = 3
position = [1.0, 1.0, 1.0]
radius = 0.005
density = 2600.0
[[clump]]
id = 7
balls = [1, 2]
velocity = [0.01, -0.02, 0.005]
angular_velocity = [1.0, 2.0, 3.0]
[output]
interval = 1000
"#;

/// The rows of a CSV as vectors of numbers, each with its header's names.
fn table(text: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

/// The column `name` of a table.
fn col(header: &[String], name: &str) -> usize {
    header.iter().position(|h| h == name).unwrap()
}

/// The positions of ball `id` in `history.csv`, one an output step.
fn positions(history: &str, id: f64) -> Vec<[f64; 3]> {
    let (h, rows) = table(history);
    let (i, x) = (col(&h, "id"), col(&h, "x"));
    rows.iter()
        .filter(|r| r[i] == id)
        .map(|r| [r[x], r[x + 1], r[x + 2]])
        .collect()
}

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>().sqrt()
}

#[test]
fn a_free_dumbbell_moves_at_its_velocity_and_keeps_its_shape() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run_scene(tmp.path(), "d.toml", DUMBBELL, "o");
    let text = read(&out.join("clumps.csv"));
    assert!(
        text.starts_with("step,time,id,x,y,z,vx,vy,vz,wx,wy,wz,qw,qx,qy,qz,fx,fy,fz,mx,my,mz\n")
    );
    let (h, rows) = table(&text);
    assert_eq!(
        rows.len(),
        21,
        "one row a clump at steps 0, 1000, ..., 20000"
    );
    let (t, x, vx, wx) = (col(&h, "time"), col(&h, "x"), col(&h, "vx"), col(&h, "wx"));
    let v = [0.01, -0.02, 0.005];
    let mut worst: f64 = 0.0;
    for r in &rows {
        assert_eq!(r[col(&h, "id")], 7.0);
        for k in 0..3 {
            // x_c = v t from the midpoint of the members (the origin).
            worst = worst.max((r[x + k] - v[k] * r[t]).abs());
            assert!((r[vx + k] - v[k]).abs() < 1e-12, "{r:?}");
        }
    }
    // Measured: 7e-16 m.
    assert!(worst < 1e-9, "the centre of mass off its line by {worst} m");
    // The clump turns, and, a symmetric top without a moment, its angular velocity precesses
    // about the fixed angular momentum at a constant magnitude (measured: to 2.8e-11 rad/s).
    assert_eq!(&rows[0][wx..wx + 3], &[1.0, 2.0, 3.0]);
    assert!(rows.last().unwrap()[col(&h, "qw")] < 0.99);
    let w = |r: &Vec<f64>| [r[wx], r[wx + 1], r[wx + 2]];
    let norm = |v: [f64; 3]| distance(v, [0.0; 3]);
    for r in &rows {
        assert!((norm(w(r)) - 14f64.sqrt()).abs() < 1e-9, "{r:?}");
    }
    assert!(distance(w(&rows[0]), w(rows.last().unwrap())) > 0.1);
    let history = read(&out.join("history.csv"));
    let (a, b) = (positions(&history, 1.0), positions(&history, 2.0));
    assert_eq!(a.len(), 21);
    let spread = a
        .iter()
        .zip(&b)
        .map(|(p, q)| (distance(*p, *q) - 0.006).abs())
        .fold(0.0, f64::max);
    // Measured: 9e-19 m.
    assert!(spread < 1e-9, "the members' distance changed by {spread} m");
    // The free ball does not move; the members' own velocity (ball 1's) is the clump's.
    let c = positions(&history, 3.0);
    assert!(c.iter().all(|p| *p == [1.0, 1.0, 1.0]));
    // run.json: the clumps with every default.
    let run: serde_json::Value = serde_json::from_str(&read(&out.join("run.json"))).unwrap();
    assert_eq!(run["clumps"], 1);
    let entry = &run["scene"]["clump"][0];
    assert_eq!(entry["id"], 7);
    assert_eq!(entry["balls"], serde_json::json!([1, 2]));
    assert_eq!(entry["fixed"], false);
    assert_eq!(entry["velocity"], serde_json::json!([0.01, -0.02, 0.005]));
    assert!(run["outputs"]
        .as_array()
        .unwrap()
        .iter()
        .any(|f| f == "clumps.csv"));
    // `--check` prints the clump with its defaults, and the printed scene runs as the original.
    let scene = DUMBBELL.replace("angular_velocity = [1.0, 2.0, 3.0]\n", "");
    let o = soildem(
        &[
            "run",
            "--check",
            write(tmp.path(), "c.toml", &scene).to_str().unwrap(),
        ],
        tmp.path(),
    );
    let resolved = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        resolved.contains("[[clump]]")
            && resolved.contains("angular_velocity = [0.0, 0.0, 0.0]")
            && resolved.contains("fixed = false"),
        "{resolved}"
    );
    let first = run_scene(tmp.path(), "c.toml", &scene, "c1");
    let again = run_scene(tmp.path(), "r.toml", &resolved, "c2");
    for f in ["clumps.csv", "history.csv"] {
        assert_eq!(read(&first.join(f)), read(&again.join(f)), "{f}");
    }
    // Without the clump the members' overlap is refused; apart, they run without clumps.csv.
    let free = DUMBBELL.split("[[clump]]").next().unwrap().to_string();
    let err = refused(tmp.path(), &free);
    assert!(err.contains("balls 1 and 2 overlap by 4.000e-3 m"), "{err}");
    let free = free.replace("[0.003, 0.0, 0.0]", "[0.013, 0.0, 0.0]");
    let out = run_scene(tmp.path(), "f.toml", &free, "f");
    assert!(!out.join("clumps.csv").exists() && !out.join("clumps.csv.part").exists());
}

#[test]
fn a_held_clump_turns_at_its_angular_velocity() {
    let tmp = tempfile::tempdir().unwrap();
    // Held against gravity, turning at |ω| = 3 rad/s about (1, 2, 2)/3 through its centre of
    // mass (the origin) for 1 s: q = (cos(|ω|t/2), n sin(|ω|t/2)).
    let scene = DUMBBELL
        .replace("gravity = [0.0, 0.0, 0.0]", "gravity = [0.0, 0.0, -9.81]")
        .replace(
            "timestep = 1.0e-5\nsteps = 20000",
            "timestep = 5.0e-5\nsteps = 20000",
        )
        .replace(
            "velocity = [0.01, -0.02, 0.005]",
            "velocity = [0.0, 0.0, 0.0]",
        )
        .replace("[1.0, 2.0, 3.0]", "[1.0, 2.0, 2.0]\nfixed = true");
    let out = run_scene(tmp.path(), "h.toml", &scene, "o");
    let (h, rows) = table(&read(&out.join("clumps.csv")));
    let (t, x, qw) = (col(&h, "time"), col(&h, "x"), col(&h, "qw"));
    let mut worst: f64 = 0.0;
    for r in &rows {
        let q = &r[qw..qw + 4];
        let s = (q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
        let angle = 2.0 * s.atan2(q[0]);
        worst = worst.max((angle - 3.0 * r[t]).abs());
        if s > 0.0 {
            let axis = [q[1] / s, q[2] / s, q[3] / s];
            assert!(
                distance(axis, [1.0 / 3.0, 2.0 / 3.0, 2.0 / 3.0]) < 1e-9,
                "{r:?}"
            );
        }
        // Held in place against gravity.
        assert_eq!(&r[x..x + 3], &[0.0, 0.0, 0.0]);
    }
    assert!((rows.last().unwrap()[t] - 1.0).abs() < 1e-9);
    // Measured: 2.9e-13 rad over 3 rad.
    assert!(worst < 1e-9, "the angle off ω t by {worst} rad");
    // The members go round with it, each 3 mm from the centre.
    let history = read(&out.join("history.csv"));
    let a = positions(&history, 1.0);
    let end = a.last().unwrap();
    assert!((distance(*end, [0.0; 3]) - 0.003).abs() < 1e-12);
    assert!(distance(*end, a[0]) > 1e-3, "ball 1 did not turn: {end:?}");
}

#[test]
fn bonds_form_only_between_clumps_and_free_balls() {
    let tmp = tempfile::tempdir().unwrap();
    // Ball 3 touches ball 2, a member of the dumbbell; balls 1 and 2 overlap, but no bond joins
    // them: they are one body.
    let scene = DUMBBELL
        .replace("steps = 20000", "steps = 100")
        .replace("position = [1.0, 1.0, 1.0]", "position = [0.013, 0.0, 0.0]")
        .replace("velocity = [0.01, -0.02, 0.005]\n", "")
        .replace("angular_velocity = [1.0, 2.0, 3.0]\n", "")
        .replace(
            "[[clump]]",
            "[bond]\ngap = 1.0e-4\nkn = 1.0e9\nks = 1.0e9\nnormal_strength = 1.0e9\nshear_strength = 1.0e9\n[[clump]]",
        );
    let out = run_scene(tmp.path(), "b.toml", &scene, "o");
    let run: serde_json::Value = serde_json::from_str(&read(&out.join("run.json"))).unwrap();
    assert_eq!(run["bonds"], 1, "{run}");
    let bonds = read(&out.join("bonds.csv"));
    let last = bonds.lines().last().unwrap();
    assert!(
        last.starts_with("100,") && last.contains(",2,3,bonded,"),
        "{bonds}"
    );
}

#[test]
fn bad_clumps_are_refused_by_name() {
    let tmp = tempfile::tempdir().unwrap();
    let with = |clumps: &str| DUMBBELL.split("[[clump]]").next().unwrap().to_string() + clumps;
    let cases = [
        (
            with("[[clump]]\nid = 1\nballs = [1, 99]\n"),
            "clump 1: `balls` lists ball id 99, which is not in the model",
        ),
        (
            with("[[clump]]\nid = 1\nballs = []\n"),
            "clump 1: `balls` = [] (allowed: a list of one ball id or more)",
        ),
        (
            with("[[clump]]\nid = 1\nballs = [1, 2]\n[[clump]]\nid = 2\nballs = [3, 2]\n"),
            "clump 2: `balls` lists ball 2, which is already in clump 1",
        ),
        (
            with("[[clump]]\nid = 1\nballs = [1, 1]\n"),
            "clump 1: `balls` lists ball 1 twice",
        ),
        (
            with("[[clump]]\nid = 1\nballs = [1]\n[[clump]]\nid = 1\nballs = [2]\n"),
            "clump id 1 is used by two [[clump]] entries",
        ),
        (
            with("[[clump]]\nid = 1\nballs = [1, 2]\n").replace(
                "id = 2\nposition = [0.003, 0.0, 0.0]",
                "id = 2\nfixed = true\nposition = [0.003, 0.0, 0.0]",
            ),
            "clump 1: `balls` lists ball 2, which is fixed",
        ),
        (
            with("[[group]]\nname = \"held\"\nids = [1]\nfix_rotation = true\n[[clump]]\nid = 1\nballs = [1, 2]\n"),
            "clump 1: `balls` lists ball 1, which is fixed",
        ),
        (
            with("[[clump]]\nid = 1\nballs = [1, 2]\nvelocity = [nan, 0.0, 0.0]\n"),
            "clump 1: `velocity` = [NaN, 0.0, 0.0] (allowed: finite vector)",
        ),
        (
            with("[[clump]]\nid = 1\nballs = [1, 2]\nangular_velocity = [1.0, 2.0]\n"),
            "three numbers",
        ),
        (
            with("[[clump]]\nid = 1\nballs = [1, 2]\nmass = 1.0\n"),
            "unknown field `mass`",
        ),
        (with("[[clump]]\nid = 1\n"), "missing field `balls`"),
    ];
    for (scene, expected) in cases {
        let err = refused(tmp.path(), &scene);
        assert!(err.contains(expected), "expected {expected:?} in {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    // Stages: a clump deleted whole or not at all, no member's motion or fixity set.
    let staged_ids = |ids: &str, group: &str| {
        with("[[clump]]\nid = 1\nballs = [1, 2]\n").replace("steps = 20000\n", "")
            + "[[stage]]\nname = \"a\"\nsteps = 10\n[[stage]]\nname = \"b\"\nsteps = 10\n[[stage.group]]\nname = \"g\"\nids = "
            + ids
            + "\n"
            + group
    };
    let staged = |group: &str| staged_ids("[2, 3]", group);
    let run = |scene: &str| {
        let path = write(tmp.path(), "s.toml", scene);
        soildem(
            &["run", path.to_str().unwrap(), "--out", "s", "-q"],
            tmp.path(),
        )
    };
    let o = run(&staged("delete = true\n"));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success()
            && err.contains("stage `b`: group `g`")
            && err.contains("1 of the 2 members of clump 1")
            && !err.contains("panicked"),
        "{err}"
    );
    let o = run(&staged_ids("[1, 2]", "delete = true\n"));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let run_json = read(&tmp.path().join("s/run.json"));
    assert!(run_json.contains("\"clumps\": 0"), "{run_json}");
    let err = refused(tmp.path(), &staged("velocity = [0.0, 0.0, 1.0]\n"));
    assert!(
        err.contains(
            "group `g`: `velocity` is given, and the group holds ball 2, a member of clump 1"
        ),
        "{err}"
    );
    // Nor grow them: a clump keeps the mass properties it was made with.
    let err = refused(tmp.path(), &staged("radius_factor = 1.1\n"));
    assert!(
        err.contains("`radius_factor` is given, and the group holds ball 2, a member of clump 1"),
        "{err}"
    );
    // A stage may push them, though: the clump sums its members' applied forces.
    let o = soildem(
        &[
            "run",
            write(
                tmp.path(),
                "s.toml",
                &staged("applied_force = [0.0, 0.0, 1.0]\n"),
            )
            .to_str()
            .unwrap(),
            "--out",
            "s",
            "-q",
        ],
        tmp.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// A dumbbell spinning as it falls onto a plane, beside a free ball, for `steps` steps: wall
/// contacts, ball contacts and friction for a resume to carry.
fn drop(steps: u64) -> String {
    format!(
        r#"
[simulation]
timestep = "auto"
steps = {steps}
gravity = [0.0, 0.0, -9.81]
local_damping = 0.1
[contact]
convention = "contact"
kn = 1.0e4
ks = 5.0e3
friction = 0.5
restitution = 0.6
[[ball]]
id = 1
position = [-0.0026, 0.0, 0.0085]
radius = 0.005
density = 2600.0
[[ball]]
id = 2
position = [0.0026, 0.0, 0.0115]
radius = 0.005
density = 2600.0
[[ball]]
id = 3
position = [0.012, 0.001, 0.006]
radius = 0.004
density = 2600.0
[[clump]]
id = 1
balls = [1, 2]
velocity = [0.05, 0.0, -0.2]
angular_velocity = [0.0, 20.0, 5.0]
[[wall]]
id = 1
kind = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
kn = 1.0e4
ks = 5.0e3
friction = 0.4
[output]
interval = 500
"#
    )
}

fn run_ok(args: &[&str], cwd: &Path) {
    let o = soildem(args, cwd);
    assert!(
        o.status.success(),
        "soildem {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// The rows of `csv` from step `from` on.
fn rows_from(csv: &str, from: u64) -> Vec<&str> {
    csv.lines()
        .skip(1)
        .filter(|l| l.split(',').next().unwrap().parse::<u64>().unwrap() >= from)
        .collect()
}

#[test]
fn a_resumed_run_ends_as_an_uninterrupted_one() {
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    write(t, "full.toml", &drop(6000));
    write(t, "short.toml", &drop(2500));
    run_ok(&["run", "full.toml", "--out", "full", "-q"], t);
    run_ok(
        &[
            "run",
            "short.toml",
            "--out",
            "leg1",
            "--checkpoint-every",
            "1700",
            "-q",
        ],
        t,
    );
    let resume = [
        "run",
        "full.toml",
        "--out",
        "leg2",
        "--resume",
        "leg1/checkpoint.bin",
        "-q",
    ];
    run_ok(&resume, t);
    let (a, b) = (t.join("full"), t.join("leg2"));
    // (The resumed files begin with a row at step 1700, which is no output step of the first.)
    for f in ["clumps.csv", "history.csv", "walls.csv"] {
        let (x, y) = (read(&a.join(f)), read(&b.join(f)));
        assert!(rows_from(&x, 2000).len() > 8, "{f}");
        assert_eq!(rows_from(&x, 2000), rows_from(&y, 2000), "{f}");
        assert!(rows_from(&y, 0)[0].starts_with("1700,"), "{f}");
    }
    // The clumps came from the checkpoint, once.
    let run: serde_json::Value = serde_json::from_str(&read(&b.join("run.json"))).unwrap();
    assert_eq!(
        (run["clumps"].as_u64(), run["start_step"].as_u64()),
        (Some(1), Some(1700))
    );
}

/// Ctrl-C, then the command the message names: the files end byte for byte as an uninterrupted
/// run's.
#[cfg(unix)]
#[test]
fn an_interrupted_run_continues_its_clumps_csv() {
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    write(t, "long.toml", &drop(200_000));
    let part = t.join("cut/clumps.csv.part");
    let o = common::interrupt_when_flushed(&["run", "long.toml", "--out", "cut", "-q"], t, &part);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(130), "{err}");
    let info: serde_json::Value =
        serde_json::from_str(&read(&t.join("cut/checkpoint.json"))).unwrap();
    let stop = info["step"].as_u64().unwrap();
    assert!(stop > 0 && stop < 200_000, "stopped at {stop}");
    assert!(info["parts"]["clumps.csv"].as_u64().unwrap() > 0, "{info}");
    let resume = [
        "run",
        "long.toml",
        "--out",
        "cut",
        "--resume",
        "cut/checkpoint.bin",
        "-q",
    ];
    run_ok(&resume, t);
    run_ok(&["run", "long.toml", "--out", "full", "-q"], t);
    for f in ["clumps.csv", "history.csv", "walls.csv", "energy.csv"] {
        assert!(
            read(&t.join("full").join(f)) == read(&t.join("cut").join(f)),
            "{f} of the run resumed at step {stop}"
        );
    }
}
