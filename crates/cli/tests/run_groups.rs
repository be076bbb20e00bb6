//! `[[group]]` entries of `soildem run`: balls of a packing chosen by ranges and ids, their
//! velocities and fixity set, and `output.history` restricted to one group.

use std::path::Path;
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_soildem");

fn soildem(args: &[&str], cwd: &Path) -> Output {
    Command::new(BIN)
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("run soildem")
}

/// Six balls of R = 1 mm, 5 mm apart in a column (no contacts), falling under gravity for 1,000
/// steps of 1 µs: the two lowest held as a base, the fourth moved sideways, the top one given a
/// constant upward force of twice its weight.
const SCENE: &str = r#"
[simulation]
timestep = 1.0e-6
steps = 1000
gravity = [0.0, 0.0, -9.81]
local_damping = 0.0
[contact]
convention = "contact"
kn = 1.0e5
ks = 5.0e4
[packing]
file = "column.csv"
density = 2600.0
[[group]]
name = "base"
z = [-1.0, 0.0075]
fixed = true
[[group]]
name = "mover"
ids = [4, 5]
z = [0.0125, 0.0175]
velocity = [0.1, 0.0, 0.0]
[[group]]
name = "lifted"
ids = [6]
applied_force = [0.0, 0.0, APPLIED]
[output]
interval = 500
history = "mover"
"#;

#[test]
fn groups_set_their_balls_and_choose_the_history_rows() {
    let tmp = tempfile::tempdir().unwrap();
    let mut csv = String::from("id,x,y,z,radius\n");
    for i in 1..=6 {
        csv.push_str(&format!("{i},0.0,0.0,{},0.001\n", 0.005 * (i - 1) as f64));
    }
    std::fs::write(tmp.path().join("column.csv"), csv).unwrap();
    let mass = 2600.0 * 4.0 / 3.0 * std::f64::consts::PI * 1e-9;
    let scene = SCENE.replace("APPLIED", &format!("{:e}", 2.0 * mass * 9.81));
    std::fs::write(tmp.path().join("g.toml"), &scene).unwrap();
    let o = soildem(&["run", "g.toml", "--out", "o", "--check"], tmp.path());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("group `base`: 2 ball(s)") && err.contains("group `mover`: 1 ball(s)"),
        "{err}"
    );
    let o = soildem(&["run", "g.toml", "--out", "o", "--quiet"], tmp.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let dir = tmp.path().join("o");
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("run.json")).unwrap()).unwrap();
    assert_eq!(
        run["groups"],
        serde_json::json!([
            { "name": "base", "balls": 2 },
            { "name": "mover", "balls": 1 },
            { "name": "lifted", "balls": 1 },
        ])
    );
    // history.csv: ball 4 alone, at steps 0, 500 and 1000; x = 0.1 m/s × t; z falls as ½gt².
    let history = std::fs::read_to_string(dir.join("history.csv")).unwrap();
    let rows: Vec<Vec<f64>> = history
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 3);
    let t = 1e-3;
    let last = &rows[2];
    assert_eq!(last[2], 4.0);
    assert!((last[3] - 0.1 * t).abs() < 1e-12, "{last:?}");
    let fall = 0.015 - last[5];
    assert!((fall / (0.5 * 9.81 * t * t) - 1.0).abs() < 2e-3, "{fall}");
    // The final packing: the base did not move, the lifted ball rose as ½gt² (net force +mg).
    let packing = std::fs::read_to_string(dir.join("packing.csv")).unwrap();
    let z: Vec<f64> = packing
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(3).unwrap().parse().unwrap())
        .collect();
    assert_eq!((z[0], z[1]), (0.0, 0.005));
    let rise = z[5] - 0.025;
    assert!((rise / (0.5 * 9.81 * t * t) - 1.0).abs() < 2e-3, "{rise}");
    // A range that misses the pack, and a history naming no group, are refused.
    for (from, to, what) in [
        (
            "z = [-1.0, 0.0075]",
            "z = [1.0, 2.0]",
            "group `base` selects no ball",
        ),
        (
            "history = \"mover\"",
            "history = \"movers\"",
            "[[group]]: base, lifted, mover",
        ),
    ] {
        std::fs::write(tmp.path().join("bad.toml"), scene.replace(from, to)).unwrap();
        let o = soildem(&["run", "bad.toml", "--out", "b"], tmp.path());
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && err.contains(what), "{what}: {err}");
    }
}
