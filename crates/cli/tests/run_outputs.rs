//! Outputs of `soildem run` beyond the per-step files: the final packing (`packing.csv`), which a
//! later scene's `[packing] file` reads back bit for bit (a pack settled by one scene is bonded
//! and loaded by the next), the balls a removing domain took out (`removed.csv`), and the balls of
//! `[[group]]` entries (set by range and id, and chosen for `history.csv`).

mod common;

use common::{read, soildem, write};

/// Eight balls of R = 1 mm dropped in a column of two by two onto a floor: settled by 3,000 damped
/// steps.
const SETTLE: &str = r#"
[simulation]
timestep = "auto"
steps = 3000
gravity = [0.0, 0.0, -9.81]
local_damping = 0.7
[contact]
convention = "contact"
kn = 1.0e4
ks = 5.0e3
friction = 0.5
[[wall]]
id = 1
kind = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
kn = 1.0e4
ks = 5.0e3
[packing]
file = "column.csv"
density = 2600.0
[output]
interval = 1000
"#;

fn column() -> String {
    let mut text = String::from("id,x,y,z,radius\n");
    for k in 0..8u32 {
        let (x, y, z) = (k % 2, (k / 2) % 2, k / 4);
        let at = |i: u32| f64::from(i) * 0.0021 + 0.0011;
        text.push_str(&format!("{},{},{},{},0.001\n", 10 + k, at(x), at(y), at(z)));
    }
    text
}

/// (id, x, y, z, radius) of every row of a packing CSV.
fn rows(csv: &str) -> Vec<(u64, [f64; 4])> {
    csv.lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            assert_eq!(f.len(), 5, "{l}");
            let v = |i: usize| f[i].parse::<f64>().unwrap();
            (f[0].parse().unwrap(), [v(1), v(2), v(3), v(4)])
        })
        .collect()
}

/// The bits of ball `id`'s centre in the `history.csv` row that starts with `prefix` (its step).
fn centre_bits(history: &str, prefix: &str, id: u64) -> [u64; 3] {
    let row = history
        .lines()
        .find(|l| l.starts_with(prefix) && l.split(',').nth(2) == Some(&id.to_string()))
        .unwrap_or_else(|| panic!("no row {prefix}… of ball {id}"));
    let f: Vec<f64> = row
        .split(',')
        .skip(3)
        .take(3)
        .map(|s| s.parse().unwrap())
        .collect();
    [f[0], f[1], f[2]].map(f64::to_bits)
}

#[test]
fn the_final_packing_is_the_last_step_and_a_later_scene_starts_from_it() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "column.csv", &column());
    let scene = write(tmp.path(), "settle.toml", SETTLE);
    let o = soildem(
        &["run", scene.to_str().unwrap(), "--out", "settled"],
        tmp.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let d = tmp.path().join("settled");
    let packing = read(&d.join("packing.csv"));
    assert_eq!(packing.lines().next(), Some("id,x,y,z,radius"));
    let last = rows(&packing);
    assert_eq!(last.len(), 8);
    // The same numbers as history.csv's rows of the final step (both written as the shortest
    // decimal of each value), and the balls came to rest on the floor: the lowest four at z ≈ R.
    let history = read(&d.join("history.csv"));
    for (id, [x, y, z, r]) in &last {
        assert_eq!(
            [*x, *y, *z].map(f64::to_bits),
            centre_bits(&history, "3000,", *id)
        );
        assert_eq!(*r, 0.001);
    }
    let mut z: Vec<f64> = last.iter().map(|(_, p)| p[2]).collect();
    z.sort_by(f64::total_cmp);
    assert!(z[..4].iter().all(|z| (z - 0.001).abs() < 2e-5), "{z:?}");
    let run: serde_json::Value = serde_json::from_str(&read(&d.join("run.json"))).unwrap();
    assert!(run["outputs"]
        .as_array()
        .unwrap()
        .iter()
        .any(|v| v == "packing.csv"));

    // A second scene bonds the settled pack; --check reads it back: the eight balls.
    let next = SETTLE
        .replace("file = \"column.csv\"", "file = \"settled/packing.csv\"")
        .replace("steps = 3000", "steps = 10")
        .replace(
            "[packing]",
            "[bond]\ngap = 1.0e-5\nkn = 1.0e9\nks = 5.0e8\nnormal_strength = 1.0e6\n\
             shear_strength = 1.0e6\n[packing]",
        );
    let scene2 = write(tmp.path(), "bonded.toml", &next);
    let o = soildem(
        &[
            "run",
            "--check",
            scene2.to_str().unwrap(),
            "--out",
            "bonded",
        ],
        tmp.path(),
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("8 balls"), "{err}");
    let o = soildem(
        &["run", scene2.to_str().unwrap(), "--out", "bonded"],
        tmp.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let run: serde_json::Value =
        serde_json::from_str(&read(&tmp.path().join("bonded/run.json"))).unwrap();
    // The four columns of two touch top on bottom; side by side the balls stay 0.1 mm apart.
    assert_eq!(run["bonds"], 4);
    // Its step 0 starts from the settled positions, bit for bit.
    let h2 = read(&tmp.path().join("bonded/history.csv"));
    for (id, [x, y, z, _]) in &last {
        assert_eq!(
            [*x, *y, *z].map(f64::to_bits),
            centre_bits(&h2, "0,0,", *id)
        );
    }

    // A scene whose packing is the final packing of its own output directory is refused before it
    // removes anything.
    let o = soildem(
        &["run", scene2.to_str().unwrap(), "--out", "settled"],
        tmp.path(),
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        err.contains("`packing.file`") && err.contains("packing.csv"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(read(&d.join("packing.csv")), packing);
}

#[test]
fn a_removing_domain_logs_the_ball_ends_its_rows_and_books_its_energy() {
    let tmp = tempfile::tempdir().unwrap();
    // Ball 41 thrown along +x at 10 m/s from x = 5 mm leaves x = 10 mm after about 500 steps;
    // ball 42 stays at rest; both listed in the history.
    let text = "[simulation]\ntimestep = 1.0e-6\nsteps = 2000\nlocal_damping = 0.0\n\
                domain = { min = [-0.01, -0.01, -0.01], max = [0.01, 0.01, 0.01], exit = \"remove\" }\n\
                [contact]\nconvention = \"contact\"\nkn = 1.0e5\nks = 5.0e4\n\
                [[ball]]\nid = 41\nposition = [0.005, 0.0, 0.0]\nradius = 0.001\ndensity = 2600.0\n\
                velocity = [10.0, 0.0, 0.0]\n\
                [[ball]]\nid = 42\nposition = [-0.005, 0.0, 0.0]\nradius = 0.001\ndensity = 2600.0\n\
                [output]\ninterval = 100\nhistory = [42, 41]\n";
    let scene = write(tmp.path(), "throw.toml", text);
    let o = soildem(&["run", scene.to_str().unwrap(), "--out", "o"], tmp.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let d = tmp.path().join("o");
    let removed = read(&d.join("removed.csv"));
    let rows: Vec<&str> = removed.lines().collect();
    assert_eq!(rows[0], "step,time,id,x,y,z,vx,vy,vz,energy");
    assert_eq!(rows.len(), 2, "{removed}");
    let f: Vec<&str> = rows[1].split(',').collect();
    let step: u64 = f[0].parse().unwrap();
    assert!((500..=520).contains(&step), "removed at step {step}");
    assert_eq!(f[2], "41");
    let (x, vx): (f64, f64) = (f[3].parse().unwrap(), f[6].parse().unwrap());
    assert!(x > 0.01 && vx == 10.0, "{}", rows[1]);
    // ½mv² of a 1 mm ball of 2,600 kg/m³ at 10 m/s.
    let ek = 0.5 * 2600.0 * 4.0 / 3.0 * std::f64::consts::PI * 1e-9 * 100.0;
    let energy: f64 = f[9].parse().unwrap();
    assert!((energy / ek - 1.0).abs() < 1e-12, "{energy} J vs {ek} J");
    // Ball 41's history rows end at its last output before the removal; ball 42's go on.
    let history = read(&d.join("history.csv"));
    let steps_of = |id: &str| -> Vec<u64> {
        history
            .lines()
            .skip(1)
            .filter(|l| l.split(',').nth(2) == Some(id))
            .map(|l| l.split(',').next().unwrap().parse().unwrap())
            .collect()
    };
    assert_eq!(steps_of("42").len(), 21);
    let last = *steps_of("41").last().unwrap();
    assert!(
        last < step && step - last <= 100,
        "last row at {last}, removed at {step}"
    );
    // energy.csv books it: at the end, removed = its energy and the residual stays small.
    let energy_csv = read(&d.join("energy.csv"));
    let end = common::last_values(&energy_csv);
    let col = |name: &str| end[name];
    assert_eq!(col("removed"), energy);
    assert_eq!(col("kinetic"), 0.0);
    assert!(
        col("residual").abs() < 1e-12 * energy,
        "residual {}",
        col("residual")
    );
    let run: serde_json::Value = serde_json::from_str(&read(&d.join("run.json"))).unwrap();
    assert_eq!(run["removed_balls"], 1);
    assert_eq!(run["balls"], 1);
    assert_eq!(run["scene"]["simulation"]["domain"]["exit"], "remove");
    assert!(read(&d.join("packing.csv"))
        .lines()
        .skip(1)
        .all(|l| l.starts_with("42,")));
    // Resumed from a checkpoint saved after the removal (step 1000), into another directory: the
    // listed ball that is gone is no error, and the run ends as the uninterrupted one.
    let o = soildem(
        &[
            "run",
            scene.to_str().unwrap(),
            "--out",
            "c",
            "--checkpoint-every",
            "1000",
        ],
        tmp.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = soildem(
        &[
            "run",
            scene.to_str().unwrap(),
            "--out",
            "r",
            "--resume",
            "c/checkpoint.bin",
        ],
        tmp.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        read(&tmp.path().join("r/packing.csv")),
        read(&d.join("packing.csv"))
    );
    let resumed = read(&tmp.path().join("r/energy.csv"));
    assert_eq!(resumed.lines().last(), energy_csv.lines().last());
    // A misspelled rule is refused, naming the allowed ones.
    let err = common::refused(tmp.path(), &text.replace("\"remove\"", "\"delete\""));
    assert!(err.contains("`stop`") && err.contains("`remove`"), "{err}");
}

#[test]
fn a_resume_refuses_output_files_cut_or_edited_since_the_checkpoint_and_warns_of_a_changed_scene() {
    let tmp = tempfile::tempdir().unwrap();
    // Ball 41 leaves the domain (and stops the run) after about 500 steps; checkpoints every 100.
    let text = "[simulation]\ntimestep = 1.0e-6\nsteps = 2000\n\
                domain = { min = [-0.01, -0.01, -0.01], max = [0.01, 0.01, 0.01] }\n\
                [contact]\nconvention = \"contact\"\nkn = 1.0e5\nks = 5.0e4\n\
                [[ball]]\nid = 41\nposition = [0.005, 0.0, 0.0]\nradius = 0.001\ndensity = 2600.0\n\
                velocity = [10.0, 0.0, 0.0]\n[output]\ninterval = 50\n";
    let scene = write(tmp.path(), "s.toml", text);
    let s = scene.to_str().unwrap();
    let o = soildem(
        &["run", s, "--out", "d", "--checkpoint-every", "100"],
        tmp.path(),
    );
    assert!(!o.status.success());
    let d = tmp.path().join("d");
    let resume = || {
        soildem(
            &["run", s, "--out", "d", "--resume", "d/checkpoint.bin"],
            tmp.path(),
        )
    };
    let info: serde_json::Value = serde_json::from_str(&read(&d.join("checkpoint.json"))).unwrap();
    let saved = info["parts"]["history.csv"].as_u64().unwrap();
    assert!(saved > 100, "{info}");
    // The scene edited (a comment): a warning, and the run goes on (to the same failure).
    write(tmp.path(), "s.toml", &format!("# edited\n{text}"));
    let o = resume();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("warning: the scene file differs"), "{err}");
    assert!(err.contains("left the model's domain"), "{err}");
    // One digit of an early row of history.csv.part changed, the size kept: refused by its CRC.
    let part = d.join("history.csv.part");
    let original = read(&part);
    let mut rows: Vec<String> = original.lines().map(String::from).collect();
    let mut cols: Vec<String> = rows[1].split(',').map(String::from).collect();
    let x = cols[3].pop().unwrap();
    cols[3].push(if x == '1' { '2' } else { '1' });
    rows[1] = cols.join(",");
    let edited = rows.join("\n") + "\n";
    assert_eq!(edited.len(), original.len());
    std::fs::write(&part, &edited).unwrap();
    let o = resume();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        err.contains("history.csv.part holds") && err.contains("CRC-32"),
        "{err}"
    );
    // Put back as written: the resume goes on (to the same failure, checkpoints saved again).
    std::fs::write(&part, &original).unwrap();
    let o = resume();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("left the model's domain"), "{err}");
    // history.csv.part cut to its header: refused, naming the file.
    let header = read(&part).lines().next().unwrap().to_string();
    std::fs::write(&part, format!("{header}\n")).unwrap();
    let o = resume();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        err.contains("history.csv.part holds") && err.contains("cut or edited since"),
        "{err}"
    );
    assert!(!d.join("run.json").exists());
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
        let err = common::refused(tmp.path(), &scene.replace(from, to));
        assert!(err.contains(what), "{what}: {err}");
    }
}

#[test]
fn measurement_spheres_read_a_loaded_cubic_array() {
    // 7 × 7 × 7 balls of R = 1 mm on a simple cubic lattice of side a = 1.999 mm (1 µm overlaps,
    // F = k_n · 1 µm = 0.1 N a contact), held by a group; two spheres at the middle ball.
    let tmp = tempfile::tempdir().unwrap();
    let a = 0.001999;
    let mut csv = String::from("id,x,y,z,radius\n");
    let mut id = 0;
    for i in 0..7 {
        for j in 0..7 {
            for k in 0..7 {
                id += 1;
                let (x, y, z) = (i as f64 * a, j as f64 * a, k as f64 * a);
                csv.push_str(&format!("{id},{x:?},{y:?},{z:?},0.001\n"));
            }
        }
    }
    write(tmp.path(), "cubic.csv", &csv);
    let c = 3.0 * a;
    let scene = format!(
        "[simulation]\ntimestep = 1.0e-6\nsteps = 10\ngravity = [0.0, 0.0, 0.0]\n\
         [contact]\nconvention = \"contact\"\nkn = 1.0e5\nks = 5.0e4\nfriction = 0.5\n\
         [packing]\nfile = \"cubic.csv\"\ndensity = 2600.0\n\
         [[group]]\nname = \"lattice\"\nx = [-1.0, 1.0]\nfixed = true\n\
         [[measure]]\nid = 1\ncenter = [{c:?}, {c:?}, {c:?}]\nradius = 0.0005\n\
         [[measure]]\nid = 2\ncenter = [{c:?}, {c:?}, {c:?}]\nradius = 0.004\n\
         [output]\ninterval = 10\n"
    );
    write(tmp.path(), "m.toml", &scene);
    let o = soildem(&["run", "m.toml", "--out", "o", "-q"], tmp.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = read(&tmp.path().join("o/measurements.csv"));
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("step,time,id,porosity,coordination_number,sliding_fraction,sxx,syy,szz,sxy,sxz,syz")
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 4, "{text}");
    let f = |r: &[&str], k: usize| -> f64 { r[k].parse().unwrap() };
    // Step 10, the small sphere inside the middle ball: no pore, its 6 contacts, no contact point
    // inside (sliding fraction undefined: empty).
    let small = &rows[2];
    assert_eq!(
        (small[2], f(small, 3), f(small, 4), small[5]),
        ("1", 0.0, 6.0, "")
    );
    // The large sphere: the lattice's porosity 1 − π/6 = 0.4764 to its boundary's 5 %, nothing
    // sliding, and the stress of the lattice, F/a² on every face, scaled by the sphere's solid
    // fraction over the lattice's (the formula's porosity correction).
    let large = &rows[3];
    let n = f(large, 3);
    let lattice = 1.0 - std::f64::consts::PI / 6.0;
    assert!((n / lattice - 1.0).abs() < 0.05, "{n}");
    assert_eq!((f(large, 4), f(large, 5)), (6.0, 0.0));
    let sigma = 0.1 / (a * a) * (1.0 - n) / (1.0 - lattice);
    for k in 6..9 {
        assert!(
            (f(large, k) / sigma - 1.0).abs() < 2e-3,
            "{large:?} vs {sigma}"
        );
    }
    for k in 9..12 {
        assert!(f(large, k).abs() < 1e-9 * sigma, "{large:?}");
    }
}
