//! Bad scene input found by probing `soildem run --check`: each is refused with a message naming
//! the key or the line, never run, never a hang.

use std::path::Path;
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_soildem");

fn check(dir: &Path, scene: &str) -> Output {
    std::fs::write(dir.join("s.toml"), scene).unwrap();
    Command::new(BIN)
        .args(["run", "--check", "s.toml"])
        .current_dir(dir)
        .output()
        .expect("run soildem")
}

/// Runs `--check` on a scene expected to be refused; returns its stderr.
fn refused(dir: &Path, scene: &str) -> String {
    let o = check(dir, scene);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("error:") && !err.contains("panicked"), "{err}");
    err
}

const BALL: &str =
    "[[ball]]\nid = 1\nposition = [0.0, 0.0, 0.0]\nradius = 0.001\ndensity = 2600.0\n";

#[test]
fn a_stiffness_that_makes_the_critical_timestep_vanish_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    // kn = 1e308: the ball's stiffness sum overflows, √(m/K) = 0; an automatic timestep of 0
    // would never reach the duration.
    let scene =
        format!("[simulation]\nduration = 0.01\n[contact]\nconvention = \"contact\"\nkn = 1.0e308\nks = 1.0e308\n{BALL}");
    let err = refused(tmp.path(), &scene);
    assert!(
        err.contains("the critical timestep is 0e0 s (limited by ball 1)")
            && err.contains("`contact.kn`"),
        "{err}"
    );
    // A modulus as large, with the deformability convention.
    let scene = scene.replace(
        "convention = \"contact\"\nkn = 1.0e308\nks = 1.0e308",
        "convention = \"deformability\"\nemod = 1.0e308\nkratio = 1.0e-300",
    );
    assert!(refused(tmp.path(), &scene).contains("critical timestep is 0e0 s"));
}

#[test]
fn vectors_need_exactly_three_numbers() {
    let tmp = tempfile::tempdir().unwrap();
    let ok = format!(
        "[simulation]\ntimestep = 1.0e-6\nsteps = 10\n[contact]\nconvention = \"contact\"\nkn = 1.0e5\nks = 5.0e4\n{BALL}"
    );
    assert!(check(tmp.path(), &ok).status.success());
    for (from, to) in [
        ("steps = 10", "steps = 10\ngravity = [0.0, 0.0, -9.81, 1.0]"),
        (
            "position = [0.0, 0.0, 0.0]",
            "position = [0.0, 0.0, 0.0, 5.0]",
        ),
        ("position = [0.0, 0.0, 0.0]", "position = [0.0, 0.0]"),
    ] {
        let err = refused(tmp.path(), &ok.replace(from, to));
        assert!(err.contains("expected three numbers [x, y, z]"), "{err}");
    }
}

#[test]
fn packing_errors_name_the_line_of_the_file_and_the_field() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = "[simulation]\ntimestep = 1.0e-6\nsteps = 10\n[contact]\nconvention = \"contact\"\nkn = 1.0e5\nks = 5.0e4\n\
                 [packing]\nfile = \"p.csv\"\ndensity = 2600.0\n";
    let pack = |text: &str| std::fs::write(tmp.path().join("p.csv"), text).unwrap();
    // Comments and blank lines count: the bad row is line 6 of the file.
    pack("# a comment\nid,x,y,z,radius\n1,0,0,0,0.001\n# another\n\n2,0.01,0,0,-1\n");
    let err = refused(tmp.path(), scene);
    assert!(
        err.contains("p.csv: line 6: ball 2: `radius` = -1 (allowed: > 0 m)"),
        "{err}"
    );
    pack("id,x,y,z,radius\n1,0,0,0,0.001\n\n2,0.01,abc,0,0.001\n");
    let err = refused(tmp.path(), scene);
    assert!(
        err.contains("line 4: ball 2: `y` = `abc` is not a number"),
        "{err}"
    );
    pack("id,x,y,z,radius\n1,0,0,0,0.001\n2,0.01,0\n");
    let err = refused(tmp.path(), scene);
    assert!(
        err.contains("line 3: 3 fields, expected 5 (id,x,y,z,radius)"),
        "{err}"
    );
    // Not a file: refused at once (a device would be read forever).
    let scene = scene.replace("p.csv", "/dev/zero");
    assert!(refused(tmp.path(), &scene).contains("not a regular file"));
}

#[test]
fn a_fixed_timestep_that_comes_to_exceed_the_critical_one_is_reported() {
    // The settle_box example with Δt = 4.5e-5 s: fine for its balls apart at the start (critical
    // 4.8e-5 s), above the critical timestep once they rest on each other.
    let tmp = tempfile::tempdir().unwrap();
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    std::fs::create_dir(tmp.path().join("packs")).unwrap();
    std::fs::copy(
        examples.join("packs/settle_box.csv"),
        tmp.path().join("packs/settle_box.csv"),
    )
    .unwrap();
    let scene = std::fs::read_to_string(examples.join("settle_box.toml"))
        .unwrap()
        .replace("timestep = \"auto\"", "timestep = 4.5e-5")
        .replace("duration = 2.5", "duration = 0.5");
    assert!(scene.contains("timestep = 4.5e-5") && scene.contains("duration = 0.5"));
    std::fs::write(tmp.path().join("s.toml"), scene).unwrap();
    let o = Command::new(BIN)
        .args(["run", "s.toml", "--out", "o"])
        .current_dir(tmp.path())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert_eq!(err.matches("warning: at step").count(), 1, "{err}");
    assert!(
        err.contains("below `simulation.timestep` = 4.5000e-5 s"),
        "{err}"
    );
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(tmp.path().join("o/run.json")).unwrap())
            .unwrap();
    let (start, least) = (
        run["critical_timestep"].as_f64().unwrap(),
        run["critical_timestep_min"].as_f64().unwrap(),
    );
    assert!(start > 4.5e-5 && least < 4.5e-5, "{start} {least}");
}

#[test]
fn with_deformability_a_wall_without_stiffnesses_takes_them_from_the_modulus() {
    let tmp = tempfile::tempdir().unwrap();
    // A ball of R = 1 mm above a floor: the critical timestep comes from the floor's stiffness,
    // πR·E* = π N/mm with E* = 1 MPa, k_s = k_n/2, as if the wall had them written out.
    let scene = |wall_k: &str| {
        format!(
            "[simulation]\ntimestep = \"auto\"\nsteps = 10\n[contact]\nconvention = \"deformability\"\n\
             emod = 1.0e6\nkratio = 2.0\n{BALL}[[wall]]\nid = 1\nkind = \"plane\"\n\
             point = [0.0, 0.0, -0.001]\nnormal = [0.0, 0.0, 1.0]\n{wall_k}"
        )
    };
    let critical = |text: &str| {
        let o = check(tmp.path(), text);
        let err = String::from_utf8_lossy(&o.stderr).into_owned();
        assert!(o.status.success(), "{err}");
        let at = err.find("(critical ").expect("critical timestep printed");
        err[at..].split(')').next().unwrap().to_string()
    };
    let kn = std::f64::consts::PI * 1e-3 * 1e6;
    let written = critical(&scene(&format!("kn = {kn}\nks = {}\n", kn / 2.0)));
    assert_eq!(critical(&scene("")), written);
    // Different from the ball–ball value, πR·E*/2, that a wall stiffer than it would not show.
    assert_ne!(
        critical(&scene(&format!("kn = {}\nks = {}\n", kn / 4.0, kn / 8.0))),
        written
    );
    // One of the two alone is refused; with another convention both are required.
    let err = refused(tmp.path(), &scene("kn = 1000.0\n"));
    assert!(
        err.contains("wall 1: `ks` is missing (required with `kn`)"),
        "{err}"
    );
    let other = scene("").replace(
        "convention = \"deformability\"\nemod = 1.0e6\nkratio = 2.0",
        "convention = \"contact\"\nkn = 1.0e5\nks = 5.0e4",
    );
    let err = refused(tmp.path(), &other);
    assert!(err.contains("wall 1: `kn` and `ks` are missing"), "{err}");
}

#[test]
fn wall_overlaps_servo_areas_and_empty_durations_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let base = format!(
        "[simulation]\ntimestep = 1.0e-6\nsteps = 10\n[contact]\nconvention = \"contact\"\nkn = 1.0e5\nks = 5.0e4\n{BALL}\
         [[wall]]\nid = 3\nkind = \"plane\"\npoint = [0.0, 0.0, -0.00095]\nnormal = [0.0, 0.0, 1.0]\n\
         kn = 1.0e5\nks = 5.0e4\n"
    );
    // 0.05 mm into the floor: within the limit of 0.1 radius; 0.5 mm: refused.
    assert!(check(tmp.path(), &base).status.success());
    let err = refused(tmp.path(), &base.replace("-0.00095", "-0.0005"));
    assert!(
        err.contains("ball 1 overlaps wall 3 by 5.000e-4 m = 0.500000 of its radius (limit `max_overlap_ratio` = 0.1)"),
        "{err}"
    );
    // A servo's area goes with a target stress only.
    let servo = "[wall.servo]\ntarget_force = 1.0\nmax_velocity = 0.1\narea = 0.01\n";
    let err = refused(tmp.path(), &format!("{base}{servo}"));
    assert!(
        err.contains("wall 3: `servo.area` is not used with `target_force`"),
        "{err}"
    );
    // A duration shorter than half a timestep would run no step.
    let err = refused(
        tmp.path(),
        &base.replace("steps = 10", "duration = 1.0e-300"),
    );
    assert!(
        err.contains("`simulation.duration` = 1e-300 s is shorter than half a timestep"),
        "{err}"
    );
}

#[test]
fn periodic_cells_too_short_reversed_or_with_unknown_axes_are_refused_by_key() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = |cell: &str| {
        format!(
            "[simulation]\ntimestep = 1.0e-6\nsteps = 10\nperiodic = {cell}\n[contact]\nconvention = \"contact\"\nkn = 1.0e5\nks = 5.0e4\n{BALL}"
        )
    };
    let ok = check(tmp.path(), &scene("{ x = [-0.005, 0.005] }"));
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    // The resolved scene keeps the cell.
    let printed = String::from_utf8_lossy(&ok.stdout);
    assert!(printed.contains("[simulation.periodic]"), "{printed}");
    // 3 × (2 R + skin) = 3 × 2.2 mm: a 5 mm cell is too short for the 1 mm ball.
    let err = refused(tmp.path(), &scene("{ y = [0.0, 0.005] }"));
    assert!(
        err.contains("simulation.periodic.y") && err.contains("0.0066"),
        "{err}"
    );
    let err = refused(tmp.path(), &scene("{ z = [0.01, -0.01] }"));
    assert!(
        err.contains("simulation.periodic.z") && err.contains("min < max"),
        "{err}"
    );
    let err = refused(tmp.path(), &scene("{ w = [0.0, 1.0] }"));
    assert!(err.contains("unknown field `w`"), "{err}");
}

#[test]
fn a_wall_within_reach_of_a_periodic_face_is_refused_by_its_id() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = |center_x: f64| {
        format!(
            "[simulation]\ntimestep = 1.0e-6\nsteps = 10\nperiodic = {{ x = [-0.01, 0.01] }}\n[contact]\nconvention = \"contact\"\nkn = 1.0e5\nks = 5.0e4\n{BALL}\
             [[wall]]\nid = 12\nkind = \"rectangle\"\ncenter = [{center_x}, 0.0, -0.0015]\nnormal = [0.0, 0.0, 1.0]\naxis_u = [1.0, 0.0, 0.0]\nhalf_u = 0.002\nhalf_v = 0.002\nkn = 1.0e5\nks = 5.0e4\nfriction = 0.5\n"
        )
    };
    let ok = check(tmp.path(), &scene(0.0));
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    // Its edge 1 mm from the face x = 0.01: the 1 mm ball's image beyond the face would reach it.
    let err = refused(tmp.path(), &scene(0.007));
    assert!(
        err.contains("wall 12: extent")
            && err.contains("[0.005000, 0.009000] m along x")
            && err.contains("simulation.periodic.x"),
        "{err}"
    );
}

#[test]
fn runs_longer_than_1e12_steps_are_refused_by_key() {
    let tmp = tempfile::tempdir().unwrap();
    let base = format!(
        "[simulation]\ntimestep = 1.0e-6\nsteps = 10\n[contact]\nconvention = \"contact\"\nkn = 1.0e5\nks = 5.0e4\n{BALL}"
    );
    assert!(check(tmp.path(), &base).status.success());
    let err = refused(
        tmp.path(),
        &base.replace("steps = 10", "steps = 1000000000001"),
    );
    assert!(
        err.contains("`simulation.steps`: 1000000000001 (allowed: 1 to 1e12)"),
        "{err}"
    );
    // 1e6 s at Δt = 1 µs is exactly the limit; one second more is refused, and so is a duration
    // that a huge stiffness's automatic Δt stretches past it.
    assert!(
        check(tmp.path(), &base.replace("steps = 10", "duration = 1.0e6"))
            .status
            .success()
    );
    let err = refused(
        tmp.path(),
        &base.replace("steps = 10", "duration = 1.000001e6"),
    );
    assert!(
        err.contains("`simulation.duration` = 1000001.0 s is 1.000e12 steps at Δt = 1.0000e-6 s (allowed: at most 1e12 steps"),
        "{err}"
    );
    let auto = base
        .replace("timestep = 1.0e-6", "timestep = \"auto\"")
        .replace("steps = 10", "duration = 1.0")
        .replace("kn = 1.0e5", "kn = 1.0e300");
    let err = refused(tmp.path(), &auto);
    assert!(
        err.contains("`simulation.duration` = 1.0 s is 5.989e152 steps"),
        "{err}"
    );
    // Stages: a step count or an `until` limit with the scene; a duration before the run, at the
    // Δt it starts with (and again when its stage begins, at the Δt then): here a real run that
    // would reach stage `b` after 10 steps stops before its first.
    let staged = |stages: &str| base.replace("steps = 10\n", "") + stages;
    let err = refused(
        tmp.path(),
        &staged("[[stage]]\nname = \"a\"\nsteps = 2000000000000\n"),
    );
    assert!(
        err.contains("stage `a`: `steps` = 2000000000000 (allowed: 1 to 1e12)"),
        "{err}"
    );
    let err = refused(
        tmp.path(),
        &staged("[[stage]]\nname = \"a\"\nuntil = { ratio = 1e-4, max_steps = 2000000000000 }\n"),
    );
    assert!(
        err.contains("stage `a`: `until.max_steps` = 2000000000000"),
        "{err}"
    );
    let two =
        staged("[[stage]]\nname = \"a\"\nsteps = 10\n[[stage]]\nname = \"b\"\nduration = 1e300\n");
    std::fs::write(tmp.path().join("two.toml"), &two).unwrap();
    let o = Command::new(BIN)
        .args(["run", "two.toml", "--out", "two"])
        .current_dir(tmp.path())
        .output()
        .expect("run soildem");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("stage `b`: `duration` = 1e300 s is 1.000e306 steps at Δt = 1.0000e-6 s"),
        "{err}"
    );
    assert!(!err.contains("stage `a` from step"), "{err}");
}
