//! `[[stage]]` entries of `soildem run`: a run in stages whose changes (gravity, walls, groups of
//! balls, bonds installed) take effect at each stage's start, checked against the kinematics they
//! imply; stages of a step count, a duration and until equilibrium; and a staged run interrupted
//! and resumed ending as an uninterrupted one.

mod common;

use common::{read, soildem, write};
use std::path::Path;

/// Two touching balls (1, 2) and a free one (3) fall for 300 steps of 1 µs; at step 300 the
/// touching pair is bonded and the floor starts rising at 10 mm/s; at step 600 gravity is turned
/// off, the pair held, and ball 2 pulled along x at 1 m/s for 300 steps.
const STAGED: &str = r#"
[simulation]
timestep = 1.0e-6
gravity = [0.0, 0.0, -9.81]
local_damping = 0.0
[contact]
convention = "contact"
kn = 1.0e5
ks = 5.0e4
[bond]
gap = 1.0e-6
radius_multiplier = 1.0
kn = 1.0e9
ks = 5.0e8
normal_strength = 1.0e9
shear_strength = 1.0e9
moment_factor = 1.0
[[ball]]
id = 1
position = [0.0, 0.0, 0.0]
radius = 0.001
density = 2600.0
[[ball]]
id = 2
position = [0.002, 0.0, 0.0]
radius = 0.001
density = 2600.0
[[ball]]
id = 3
position = [0.05, 0.0, 0.0]
radius = 0.001
density = 2600.0
[[wall]]
id = 1
kind = "rectangle"
center = [0.0, 0.0, -0.05]
normal = [0.0, 0.0, 1.0]
axis_u = [1.0, 0.0, 0.0]
half_u = 0.01
half_v = 0.01
kn = 1.0e5
ks = 5.0e4
[[group]]
name = "pair"
ids = [1, 2]
[[stage]]
name = "fall"
steps = 300
[[stage]]
name = "bond"
steps = 300
install_bonds = true
[[stage.wall]]
id = 1
velocity = [0.0, 0.0, 0.01]
[[stage]]
name = "pull"
steps = 300
gravity = [0.0, 0.0, 0.0]
[[stage.group]]
name = "pair"
fixed = true
velocity = [0.0, 0.0, 0.0]
[[stage.group]]
name = "right"
ids = [2]
velocity = [PULL, 0.0, 0.0]
[output]
interval = INTERVAL
"#;

fn last_row<'a>(csv: &'a str, col: usize, key: &str) -> Vec<&'a str> {
    csv.lines()
        .rfind(|l| l.split(',').nth(col) == Some(key))
        .unwrap()
        .split(',')
        .collect()
}

#[test]
fn each_stage_changes_the_model_at_its_start() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = STAGED.replace("PULL", "1.0").replace("INTERVAL", "100");
    write(tmp.path(), "s.toml", &scene);
    let o = soildem(&["run", "s.toml", "--out", "o"], tmp.path());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("stage `bond` from step 300") && err.contains("stage `pull` from step 600")
    );
    let d = tmp.path().join("o");
    let run: serde_json::Value = serde_json::from_str(&read(&d.join("run.json"))).unwrap();
    let starts: Vec<(&str, u64)> = run["stages"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| {
            (
                s["name"].as_str().unwrap(),
                s["start_step"].as_u64().unwrap(),
            )
        })
        .collect();
    assert_eq!(starts, [("fall", 0), ("bond", 300), ("pull", 600)]);
    assert_eq!(
        (run["final_step"].as_u64(), run["bonds"].as_u64()),
        (Some(900), Some(1))
    );
    // The free ball fell under gravity for the 600 steps of the first two stages alone.
    let history = read(&d.join("history.csv"));
    let ball3 = last_row(&history, 2, "3");
    let vz: f64 = ball3[8].parse().unwrap();
    assert!((vz / (-9.81 * 600e-6) - 1.0).abs() < 1e-9, "{vz}");
    // The floor rose at 10 mm/s from step 300.
    let walls = read(&d.join("walls.csv"));
    let z: f64 = last_row(&walls, 2, "1")[8].parse().unwrap();
    // (600 additions of 1e-8 m: rounding of order 1e-15 m.)
    assert!((z - (-0.05 + 0.01 * 600e-6)).abs() < 1e-13, "{z}");
    // The bond: no rows before its stage, then stretched by 1 m/s × 300 µs = 0.3 mm in the last:
    // F̄n = −k̄n Ā Δ = −1e9 · π (1e-3)² · 3e-4 = −0.9425 N (one step's increment: 0.33 %).
    let bonds = read(&d.join("bonds.csv"));
    let steps: Vec<&str> = bonds
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    assert_eq!(steps.first(), Some(&"300"), "{bonds}");
    let fn_: f64 = bonds
        .lines()
        .last()
        .unwrap()
        .split(',')
        .nth(5)
        .unwrap()
        .parse()
        .unwrap();
    let expected = -1e9 * std::f64::consts::PI * 1e-6 * 3e-4;
    assert!((fn_ / expected - 1.0).abs() < 4e-3, "{fn_} vs {expected}");
    // Ball 1 held at rest from step 600.
    let ball1 = last_row(&history, 2, "1");
    assert_eq!((ball1[6], ball1[7], ball1[8]), ("0", "0", "0"));
}

#[test]
fn bad_stages_are_named() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = STAGED.replace("PULL", "1.0").replace("INTERVAL", "100");
    for (from, to, what) in [
        (
            "[[stage]]\nname = \"fall\"\nsteps = 300",
            "[[stage]]\nname = \"fall\"\nsteps = 300\nduration = 3e-4",
            "give one of `steps`, `duration` and `until`",
        ),
        (
            "[[stage]]\nname = \"fall\"\nsteps = 300",
            "[[stage]]\nname = \"fall\"\nuntil = { ratio = 1e-4, max_steps = 0 }",
            "stage `fall`: `until.max_steps` = 0",
        ),
        (
            "steps = 300\ninstall_bonds",
            "steps = 0\ninstall_bonds",
            "stage `bond`: `steps` = 0",
        ),
        (
            "velocity = [0.0, 0.0, 0.01]",
            "stop_servo = true",
            "`velocity` is missing: with `stop_servo`",
        ),
        (
            "[[stage.wall]]\nid = 1",
            "[[stage.wall]]\nid = 7",
            "wall id 7 is not a [[wall]]",
        ),
        (
            "name = \"pair\"\nfixed",
            "name = \"pairs\"\nfixed",
            "must name a [[group]]",
        ),
        (
            "timestep = 1.0e-6",
            "timestep = 1.0e-6\nsteps = 10",
            "not used with [[stage]]",
        ),
    ] {
        assert!(scene.contains(from), "{from}");
        let err = common::refused(tmp.path(), &scene.replace(from, to));
        assert!(err.contains(what), "{what}: {err}");
    }
    // install_bonds without a [bond] table.
    let a = scene.find("[bond]").unwrap();
    let b = scene.find("[[ball]]").unwrap();
    let err = common::refused(tmp.path(), &format!("{}{}", &scene[..a], &scene[b..]));
    assert!(
        err.contains("`install_bonds` needs a [bond] table"),
        "{err}"
    );
}

#[cfg(unix)]
#[test]
fn a_staged_run_interrupted_in_its_last_stage_resumes_to_the_same_files() {
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    // The last stage made long: until a ratio it never reaches (no contact force: infinite),
    // so for its limit of 2,000,000 steps, ball 2 pulled at 0.1 mm/s. Its end is counted from
    // its start, which the checkpoint must hold.
    let scene = STAGED
        .replace("PULL", "1.0e-4")
        .replace("INTERVAL", "400000")
        .replace(
            "name = \"pull\"\nsteps = 300",
            "name = \"pull\"\nuntil = { ratio = 1e-9, check_every = 1000, max_steps = 2000000 }",
        );
    assert!(scene.contains("max_steps = 2000000"));
    common::run_scene(t, "s.toml", &scene, "whole");
    let files = [
        "history.csv",
        "bonds.csv",
        "walls.csv",
        "energy.csv",
        "packing.csv",
    ];
    let log = interrupted_and_resumed(t, "stage `pull`", &files);
    let run: serde_json::Value = serde_json::from_str(&read(&t.join("cut/run.json"))).unwrap();
    assert_eq!(run["final_step"].as_u64(), Some(2_000_600));
    check_resumed_from(t, 600, &log);
}

/// Runs `DIR/s.toml` into `cut`, interrupts it with SIGINT once its log shows `marker`, resumes
/// it from its checkpoint and checks that each of `files` ends as in `whole` (the uninterrupted
/// run's directory); returns the interrupted leg's log.
fn interrupted_and_resumed(t: &Path, marker: &str, files: &[&str]) -> String {
    let (status, log) = common::interrupt_at(&["run", "s.toml", "--out", "cut"], t, marker);
    assert_eq!(status.code(), Some(130), "{log}");
    let resume = [
        "run",
        "s.toml",
        "--out",
        "cut",
        "--resume",
        "cut/checkpoint.bin",
        "-q",
    ];
    let o = soildem(&resume, t);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in files {
        let (a, b) = (read(&t.join("whole").join(f)), read(&t.join("cut").join(f)));
        assert!(a == b, "{f} differs after the resume ({log})");
    }
    log
}

/// The interrupted leg stopped inside the last stage (at `first` or after, before the end).
fn check_resumed_from(t: &Path, first: u64, log: &str) {
    let info: serde_json::Value =
        serde_json::from_str(&read(&t.join("cut/checkpoint.json"))).unwrap();
    let step = info["step"].as_u64().unwrap();
    assert!(step >= first, "{step}: {log}");
}

/// A ball dropped 0.1 mm onto a floor with local damping: stage "drop" runs until the unbalanced
/// force ratio is below 1e-3 (it rests on its contact force m g), then "rest" lasts 1 ms.
const DROP: &str = r#"
[simulation]
timestep = "auto"
gravity = [0.0, 0.0, -9.81]
local_damping = 0.7
[contact]
convention = "contact"
kn = 1.0e4
ks = 5.0e3
[[ball]]
id = 1
position = [0.0, 0.0, 0.0011]
radius = 0.001
density = 2600.0
[[wall]]
id = 1
kind = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
kn = 1.0e4
ks = 5.0e3
[[stage]]
name = "drop"
until = { ratio = 1.0e-3, check_every = 10, max_steps = MAX }
[[stage]]
name = "rest"
duration = 1.0e-3
[output]
interval = 10
"#;

#[test]
fn an_until_stage_ends_at_equilibrium_or_at_its_limit() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "d.toml", &DROP.replace("MAX", "100000"));
    let o = soildem(&["run", "d.toml", "--out", "o"], tmp.path());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success() && !err.contains("warning"), "{err}");
    let run: serde_json::Value =
        serde_json::from_str(&read(&tmp.path().join("o/run.json"))).unwrap();
    let stages = run["stages"].as_array().unwrap();
    let rest = stages[1]["start_step"].as_u64().unwrap();
    // Ended at a look (every 10 steps), well before the limit, settled.
    assert!(
        rest > 0 && rest.is_multiple_of(10) && rest < 100000,
        "{rest}"
    );
    assert_eq!(stages[0]["ended_unsettled"].as_bool(), Some(false));
    // At rest on the floor: its contact force is its weight (history.csv, last row).
    let m = 2600.0 * 4.0 / 3.0 * std::f64::consts::PI * 1e-9;
    let history = read(&tmp.path().join("o/history.csv"));
    let fz: f64 = history
        .lines()
        .last()
        .unwrap()
        .split(',')
        .nth(14)
        .unwrap()
        .parse()
        .unwrap();
    assert!((fz / (m * 9.81) - 1.0).abs() < 2e-3, "{fz}");
    let steps_to_rest = rest;
    // With a limit of 20 steps the ball is still falling: the run goes on, with a warning.
    write(tmp.path(), "d.toml", &DROP.replace("MAX", "20"));
    let o = soildem(&["run", "d.toml", "--out", "p"], tmp.path());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("warning: stage `drop` ended at its limit of 20 steps"),
        "{err}"
    );
    let run: serde_json::Value =
        serde_json::from_str(&read(&tmp.path().join("p/run.json"))).unwrap();
    assert_eq!(run["stages"][1]["start_step"].as_u64(), Some(20));
    // Still in the air: no contact force, an infinite ratio (null in JSON).
    assert_eq!(run["stages"][0]["ended_unsettled"].as_bool(), Some(true));
    assert!(run["stages"][0]["unsettled_ratio"].is_null());
    assert!(steps_to_rest > 20);
}

/// Two held balls of radius 1 mm, ball 2 at x = 1.999 mm (1 µm into ball 1), under the linear
/// model of `convention` (k_n = 10⁵, k_s = 5·10⁴ N/m, μ = 0.5), Δt = 10⁻⁷ s, then `rest`: more
/// keys of ball 2 and the scene's other tables.
fn held_pair(convention: &str, rest: &str) -> String {
    format!(
        r#"{}[[ball]]
id = 1
position = [0.0, 0.0, 0.0]
radius = 0.001
density = 2600.0
fixed = true
[[ball]]
id = 2
position = [0.001999, 0.0, 0.0]
radius = 0.001
density = 2600.0
fixed = true
{rest}"#,
        linear_model(1.0e-7, convention)
    )
}

/// `[simulation]` with the timestep `dt` [s] and no gravity, and `[contact]`: the linear model of
/// `convention` with k_n = 10⁵, k_s = 5·10⁴ N/m, μ = 0.5.
fn linear_model(dt: f64, convention: &str) -> String {
    format!(
        "\n[simulation]\ntimestep = {dt:e}\ngravity = [0.0, 0.0, 0.0]\n[contact]\n\
         convention = \"{convention}\"\nkn = 1.0e5\nks = 5.0e4\nfriction = 0.5\n"
    )
}

/// Ball 2 overlaps ball 1 by 1 µm (F_n = 0.1 N) and is dragged along y at 1 mm/s, both held; the
/// group "lower" gives ball 1 its own friction 0.2 (the model's is 0.5), and the second stage
/// raises it to 0.4.
fn drag() -> String {
    let rest = group_in_two_stages(
        "lower",
        ("friction = 0.2", "friction = 0.4"),
        [("slide", 6000), ("rougher", 8000)],
        6000,
    );
    held_pair("contact", &format!("velocity = [0.0, 0.001, 0.0]\n{rest}"))
}

/// The group `group` of ball 1 with `set.0`, two stages (`stages`: name and steps) of which the
/// second sets `set.1` on the group, and rows of ball 2 every `interval` steps.
fn group_in_two_stages(
    group: &str,
    set: (&str, &str),
    stages: [(&str, u64); 2],
    interval: u64,
) -> String {
    let [(s0, n0), (s1, n1)] = stages;
    format!(
        r#"[[group]]
name = "{group}"
ids = [1]
{}
[[stage]]
name = "{s0}"
steps = {n0}
[[stage]]
name = "{s1}"
steps = {n1}
[[stage.group]]
name = "{group}"
{}
[output]
interval = {interval}
history = [2]
"#,
        set.0, set.1
    )
}

#[test]
fn group_friction_sets_the_coulomb_limit_and_a_stage_changes_it() {
    let tmp = tempfile::tempdir().unwrap();
    common::run_scene(tmp.path(), "d.toml", &drag(), "o");
    let history = read(&tmp.path().join("o/history.csv"));
    // f on ball 2 split along the normal n (ball 1 sits at the origin) and across it: F_n and the
    // sliding shear force μ F_n (n from the positions after the step, 1e-10 m off: 1e-7).
    let ratio = |step: &str| {
        let row: Vec<f64> = history
            .lines()
            .find(|l| l.starts_with(&format!("{step},")))
            .unwrap()
            .split(',')
            .map(|v| v.parse().unwrap())
            .collect();
        let (x, f) = ([row[3], row[4], row[5]], [row[12], row[13], row[14]]);
        let d = (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]).sqrt();
        let fn_ = (0..3).map(|i| f[i] * x[i] / d).sum::<f64>();
        let ft = (0..3)
            .map(|i| (f[i] - fn_ * x[i] / d).powi(2))
            .sum::<f64>()
            .sqrt();
        assert!((fn_ / 0.1 - 1.0).abs() < 1e-3, "{row:?}");
        ft / fn_
    };
    let (first, second) = (ratio("6000"), ratio("14000"));
    assert!((first / 0.2 - 1.0).abs() < 1e-6, "{first}");
    assert!((second / 0.4 - 1.0).abs() < 1e-6, "{second}");
    // A negative coefficient is refused, naming the group.
    let err = common::refused(
        tmp.path(),
        &drag().replace("friction = 0.2", "friction = -0.2"),
    );
    assert!(err.contains("group `lower`: `friction` = -0.2"), "{err}");
}

/// Two held balls 1 µm into each other under `ball_series` (ball values 10⁵ N/m, so the contact
/// 5·10⁴): the group "stiff" gives ball 1 its own k_n = 3·10⁵ N/m, so F_n = (3·10⁵ ‖ 10⁵)·1 µm =
/// 0.075 N; the second stage gives it 10⁵ again (F_n = 0.05 N) on the contact already formed.
fn pressed() -> String {
    let rest = group_in_two_stages(
        "stiff",
        ("kn = 3.0e5", "kn = 1.0e5"),
        [("stiff", 10), ("softer", 10)],
        10,
    );
    held_pair("ball_series", &rest)
}

#[test]
fn group_stiffness_sets_the_contact_in_series_and_a_stage_changes_it() {
    let tmp = tempfile::tempdir().unwrap();
    common::run_scene(tmp.path(), "p.toml", &pressed(), "o");
    let history = read(&tmp.path().join("o/history.csv"));
    let fx = |step: &str| -> f64 { last_row(&history, 0, step)[12].parse().unwrap() };
    let u = 0.002 - 0.001999;
    for (step, k) in [("10", 3.0e5 * 1.0e5 / 4.0e5), ("20", 0.5e5)] {
        let want = k * u;
        assert!(
            (fx(step) / want - 1.0).abs() < 1e-9,
            "step {step}: {} vs {want}",
            fx(step)
        );
    }
    // The same stiffness given in the [[ball]] entry instead of the group.
    let in_ball = pressed()
        .replacen(
            "fixed = true\n[[ball]]",
            "fixed = true\nkn = 3.0e5\n[[ball]]",
            1,
        )
        .replace("ids = [1]\nkn = 3.0e5", "ids = [1]");
    assert_ne!(in_ball, pressed());
    common::run_scene(tmp.path(), "b.toml", &in_ball, "ob");
    let again = read(&tmp.path().join("ob/history.csv"));
    assert_eq!(last_row(&again, 0, "10"), last_row(&history, 0, "10"));
    // A ball's own stiffness means nothing under another convention: refused, naming the group.
    let contact = pressed().replace("\"ball_series\"", "\"contact\"");
    let err = common::refused(tmp.path(), &contact);
    assert!(
        err.contains("group `stiff`: `kn` = 300000.0") && err.contains("ball_series"),
        "{err}"
    );
    let contact = in_ball.replace("\"ball_series\"", "\"contact\"");
    let err = common::refused(tmp.path(), &contact);
    assert!(err.contains("ball 1: `kn` = 300000.0"), "{err}");
    let err = common::refused(tmp.path(), &pressed().replace("kn = 3.0e5", "kn = -3.0e5"));
    assert!(
        err.contains("group `stiff`: `kn` = -300000.0 (allowed: >= 0 N/m)"),
        "{err}"
    );
}

/// Four touching balls in a row, held, with `bond_group` in the [bond] table and `stages`; the
/// group "left" holds balls 1 and 2.
fn row(bond_group: &str, stages: &str) -> String {
    let balls: String = (0..4)
        .map(|i| {
            format!(
                "[[ball]]\nid = {}\nposition = [{}, 0.0, 0.0]\nradius = 0.001\ndensity = 2600.0\n\
                 fixed = true\n",
                i + 1,
                0.002 * i as f64
            )
        })
        .collect();
    format!(
        r#"{}[bond]
gap = 1.0e-6
kn = 1.0e9
ks = 5.0e8
normal_strength = 1.0e6
shear_strength = 1.0e6
{bond_group}
{balls}[[group]]
name = "left"
ids = [1, 2]
{stages}
[output]
interval = 10
"#,
        linear_model(1.0e-6, "contact")
    )
}

/// The (id1, id2) pairs of `bonds.csv` at step `step`.
fn bonded_pairs(dir: &Path, step: &str) -> Vec<(String, String)> {
    read(&dir.join("bonds.csv"))
        .lines()
        .filter(|l| l.split(',').next() == Some(step))
        .map(|l| {
            let v: Vec<&str> = l.split(',').collect();
            (v[2].to_string(), v[3].to_string())
        })
        .collect()
}

#[test]
fn bonds_go_only_within_the_bond_group() {
    let tmp = tempfile::tempdir().unwrap();
    let pair = |a: &str, b: &str| (a.to_string(), b.to_string());
    let scene = row;
    // At the start, among "left" alone.
    let plain = |bond_group: &str| {
        scene(bond_group, "").replace("[simulation]", "[simulation]\nsteps = 10")
    };
    common::run_scene(tmp.path(), "s.toml", &plain("group = \"left\""), "s");
    assert_eq!(
        bonded_pairs(&tmp.path().join("s"), "10"),
        vec![pair("1", "2")]
    );
    // In stages: first among "left" (the stage's own group), then among every ball (the second
    // stage's changes come right after step 10, before that step's rows).
    let staged = scene(
        "",
        "[[stage]]\nname = \"left\"\nsteps = 10\ninstall_bonds = true\nbond_group = \"left\"\n\
         [[stage]]\nname = \"all\"\nsteps = 10\ninstall_bonds = true\n",
    );
    common::run_scene(tmp.path(), "t.toml", &staged, "t");
    let t = tmp.path().join("t");
    assert_eq!(bonded_pairs(&t, "0"), vec![pair("1", "2")]);
    assert_eq!(
        bonded_pairs(&t, "10"),
        vec![pair("1", "2"), pair("2", "3"), pair("3", "4")]
    );
    // A group that is not a [[group]], and a stage's bond group without bonds to install.
    for (text, want) in [
        (
            plain("group = \"right\""),
            "`bond.group` = \"right\" (allowed: the name of a [[group]]: left)",
        ),
        (
            staged.replacen("install_bonds = true\nbond_group", "bond_group", 1),
            "stage `left`: `bond_group` needs `install_bonds = true`",
        ),
    ] {
        let err = common::refused(tmp.path(), &text);
        assert!(err.contains(want), "{err}");
    }
}

/// `delete = true`: a scene group deletes ball 4 of the row before the start (bonds then go on
/// the three left, 1–2 and 2–3), and a stage deletes ball 1 (its bond goes with it); in a second
/// scene a stage deletes a ball moving at 1 m/s, whose kinetic energy ½mv² is booked in
/// `energy.csv`'s `removed` (and the balance holds). A group that also sets something, or that
/// would delete every ball, is refused.
#[test]
fn groups_delete_balls_at_the_start_and_in_stages() {
    let tmp = tempfile::tempdir().unwrap();
    let pair = |a: &str, b: &str| (a.to_string(), b.to_string());
    let trimmed = row(
        "",
        "[[group]]\nname = \"trim\"\nids = [4]\ndelete = true\n\
         [[stage]]\nname = \"bond\"\nsteps = 10\ninstall_bonds = true\n\
         [[stage]]\nname = \"cut\"\nsteps = 10\n[[stage.group]]\nname = \"first\"\nids = [1]\n\
         delete = true",
    );
    common::run_scene(tmp.path(), "t.toml", &trimmed, "t");
    let t = tmp.path().join("t");
    assert_eq!(bonded_pairs(&t, "0"), vec![pair("1", "2"), pair("2", "3")]);
    assert_eq!(bonded_pairs(&t, "20"), vec![pair("2", "3")]);
    let ids = |step: &str| -> Vec<String> {
        read(&t.join("history.csv"))
            .lines()
            .filter(|l| l.split(',').next() == Some(step))
            .map(|l| l.split(',').nth(2).unwrap().to_string())
            .collect()
    };
    assert_eq!(
        (ids("0"), ids("20")),
        (
            vec!["1".into(), "2".into(), "3".into()],
            vec!["2".into(), "3".into()]
        )
    );

    // A free ball at 1 m/s, deleted by the second stage after 10 steps.
    let moving = held_pair(
        "contact",
        "[[ball]]\nid = 3\nposition = [0.0, 0.01, 0.0]\nradius = 0.001\ndensity = 2600.0\n\
         velocity = [1.0, 0.0, 0.0]\n\
         [[stage]]\nname = \"fly\"\nsteps = 10\n\
         [[stage]]\nname = \"gone\"\nsteps = 10\n[[stage.group]]\nname = \"it\"\nids = [3]\ndelete = true\n\
         [output]\ninterval = 10\nhistory = \"none\"\n",
    );
    common::run_scene(tmp.path(), "m.toml", &moving, "m");
    let last = common::last_values(&read(&tmp.path().join("m/energy.csv")));
    let m = 2600.0 * 4.0 / 3.0 * std::f64::consts::PI * 1e-9;
    let half_mv2 = 0.5 * m * 1.0;
    let (removed, residual) = (last["removed"], last["residual"]);
    assert!(
        (removed / half_mv2 - 1.0).abs() < 1e-12,
        "{removed} vs {half_mv2}"
    );
    assert!(residual.abs() < 1e-12 * half_mv2, "residual {residual}");
    assert_eq!(last["kinetic"], 0.0);

    for (text, want) in [
        (
            trimmed.replacen("delete = true", "delete = true\nfixed = true", 1),
            "group `trim`: `fixed` is given with `delete = true`",
        ),
        (
            trimmed.replacen("ids = [4]", "ids = [1, 2, 3, 4]", 1),
            "group `trim`: `delete = true` would remove every ball of the model",
        ),
    ] {
        let err = common::refused(tmp.path(), &text);
        assert!(err.contains(want), "{err}");
    }
}

/// A run whose second stage deleted ball 1 of the row, interrupted in its long last stage and
/// resumed: every file as the uninterrupted run's (the deleted ball's rows end at the same step,
/// the others' indices follow).
#[cfg(unix)]
#[test]
fn a_run_resumed_after_a_deletion_ends_as_the_whole_run() {
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    let scene = row(
        "",
        "[[stage]]\nname = \"bond\"\nsteps = 10\ninstall_bonds = true\n\
         [[stage]]\nname = \"cut\"\nsteps = 10\n[[stage.group]]\nname = \"first\"\nids = [1]\n\
         delete = true\n\
         [[stage]]\nname = \"wait\"\nuntil = { ratio = 1e-9, check_every = 1000, max_steps = 1000000 }",
    )
    .replace("interval = 10", "interval = 250000");
    common::run_scene(t, "s.toml", &scene, "whole");
    let files = ["history.csv", "bonds.csv", "energy.csv", "packing.csv"];
    let log = interrupted_and_resumed(t, "stage `wait`", &files);
    assert_eq!(bonded_pairs(&t.join("cut"), "1000020").len(), 2);
    check_resumed_from(t, 20, &log);
}

/// Under `deformability` (E* = 5·10⁷ Pa) the group "soft" gives ball 1 its own modulus 2·10⁷ Pa:
/// the held pair's 1 µm overlap carries F_n = π r²/(r/E₁ + r/E₂)·U; a stage then gives ball 1
/// the model's modulus back, and F_n = π r E*/2 · U. The same key under `contact` is refused.
#[test]
fn group_modulus_sets_the_deformability_contact() {
    let tmp = tempfile::tempdir().unwrap();
    let rest = group_in_two_stages(
        "soft",
        ("emod = 2.0e7", "emod = 5.0e7"),
        [("soft", 10), ("back", 10)],
        10,
    );
    let scene = held_pair("deformability", &rest)
        .replace("kn = 1.0e5\nks = 5.0e4", "emod = 5.0e7\nkratio = 2.0");
    common::run_scene(tmp.path(), "e.toml", &scene, "o");
    let history = read(&tmp.path().join("o/history.csv"));
    let fx = |step: &str| -> f64 { last_row(&history, 0, step)[12].parse().unwrap() };
    let (r, u, pi) = (0.001, 0.002 - 0.001999, std::f64::consts::PI);
    for (step, k) in [
        ("10", pi * r * r / (r / 2.0e7 + r / 5.0e7)),
        ("20", pi * r * 5.0e7 / 2.0),
    ] {
        let want = k * u;
        assert!(
            (fx(step) / want - 1.0).abs() < 1e-9,
            "step {step}: {} vs {want}",
            fx(step)
        );
    }
    let err = common::refused(tmp.path(), &held_pair("contact", &rest));
    assert!(
        err.contains("group `soft`: `emod` = 20000000.0") && err.contains("deformability"),
        "{err}"
    );
}

/// A stage's `angular_velocity` starts a wall turning about its pivot (its centre) at the stage's
/// start: walls.csv's normal stays until then and has turned by ωt at the end; a non-finite one
/// is named.
#[test]
fn a_stage_starts_a_wall_turning() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = |omega: &str| {
        format!(
            "{}[[ball]]\nid = 1\nposition = [0.0, 0.0, 0.0099]\nradius = 0.01\ndensity = 2600.0\n\
             [[wall]]\nid = 1\nkind = \"rectangle\"\ncenter = [0.0, 0.0, 0.0]\n\
             normal = [0.0, 0.0, 1.0]\naxis_u = [1.0, 0.0, 0.0]\nhalf_u = 0.1\nhalf_v = 0.1\n\
             kn = 1.0e4\nks = 5.0e3\nfriction = 0.5\n\
             [[stage]]\nname = \"rest\"\nsteps = 100\n\
             [[stage]]\nname = \"tilt\"\nsteps = 1000\n[[stage.wall]]\nid = 1\n\
             angular_velocity = {omega}\n[output]\ninterval = 100\n",
            linear_model(1e-4, "contact").replace("[0.0, 0.0, 0.0]", "[0.0, 0.0, -9.81]")
        )
    };
    let out = common::run_scene(tmp.path(), "t.toml", &scene("[0.1, 0.0, 0.0]"), "o");
    let walls = read(&out.join("walls.csv"));
    let header: Vec<&str> = walls.lines().next().unwrap().split(',').collect();
    let col = |row: &str, k: &str| -> f64 {
        let i = header.iter().position(|h| *h == k).unwrap();
        row.split(',').nth(i).unwrap().parse().unwrap()
    };
    let at = |step: &str| {
        walls
            .lines()
            .find(|l| l.starts_with(&format!("{step},")))
            .unwrap()
    };
    assert_eq!((col(at("100"), "ny"), col(at("100"), "nz")), (0.0, 1.0));
    let end = walls.lines().last().unwrap();
    let theta: f64 = 0.1 * 1000.0 * 1e-4;
    assert!((col(end, "ny") + theta.sin()).abs() < 1e-12, "{end}");
    assert!((col(end, "nz") - theta.cos()).abs() < 1e-12, "{end}");
    assert_eq!(
        (col(end, "x"), col(end, "y"), col(end, "z")),
        (0.0, 0.0, 0.0)
    );
    let err = common::refused(tmp.path(), &scene("[0.1, nan, 0.0]"));
    assert!(
        err.contains("stage `tilt`, wall 1: `angular_velocity`") && err.contains("finite"),
        "{err}"
    );
}
