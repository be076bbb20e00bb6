//! Walls with mass in scenes: a platen of mass m dropped onto a held ball bounces as a spring of
//! k_n under m g (its lowest point and its rest), `run --check` prints the defaults, a stage puts
//! a load on it, and bad keys are refused by name.

mod common;

use common::{last_values, read, refused, run_scene, soildem, write};

/// Ball 1 held; a frictionless square platen of 0.2 kg, 0.1 mm above it, free along its normal,
/// dropped under gravity; normal dashpots (β = 0.8, on the ball's mass) bring it to rest.
const DROP: &str = r#"
[simulation]
timestep = 2.0e-6
gravity = [0.0, 0.0, -10.0]
local_damping = 0.0
[contact]
convention = "contact"
kn = 1.0e5
ks = 5.0e4
friction = 0.0
dashpot_normal_ratio = 0.8
[[ball]]
id = 1
position = [0.0, 0.0, 0.0]
radius = 0.01
density = 2600.0
fixed = true
[[wall]]
id = 7
kind = "rectangle"
center = [0.0, 0.0, 0.0101]
normal = [0.0, 0.0, -1.0]
axis_u = [1.0, 0.0, 0.0]
half_u = 0.02
half_v = 0.02
kn = 1.0e5
ks = 5.0e4
mass = 0.2
free = "normal"
[[stage]]
name = "drop"
steps = 100000
[[stage]]
name = "load"
steps = 100000
[[stage.wall]]
id = 7
applied_force = [0.0, 0.0, -3.0]
[output]
interval = 1000
"#;

fn platen_rows(out: &std::path::Path) -> Vec<(u64, f64, f64)> {
    read(&out.join("walls.csv"))
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect::<Vec<_>>())
        .filter(|c| c[2] == "7")
        .map(|c| {
            (
                c[0].parse().unwrap(),
                c[5].parse().unwrap(),
                c[8].parse().unwrap(),
            )
        })
        .collect()
}

#[test]
fn a_dropped_platen_rests_on_its_weight_and_then_on_its_load() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run_scene(tmp.path(), "drop.toml", DROP, "o");
    let rows = platen_rows(&out);
    // (step, fz, z): at rest on its weight, m g = 2 N, the overlap m g/k_n = 20 µm.
    let (_, fz, z) = rows.iter().find(|r| r.0 == 100_000).copied().unwrap();
    assert!((fz - 2.0).abs() < 1e-6, "{fz}");
    assert!((0.01 - z - 2e-5).abs() < 1e-11, "{z}");
    // With the 3 N load: 5 N, 50 µm.
    let (_, fz, z) = *rows.last().unwrap();
    assert_eq!(rows.last().unwrap().0, 200_000);
    assert!((fz - 5.0).abs() < 1e-6, "{fz}");
    assert!((0.01 - z - 5e-5).abs() < 1e-11, "{z}");
    // The fall brought in m g h and the load its work; the dashpots took it: the balance closes.
    let e = last_values(&read(&out.join("energy.csv")));
    assert!(e["body_work"] > 0.0 && e["dashpot"] > 0.0, "{e:?}");
    assert!(e["residual"].abs() < 1e-3 * e["body_work"], "{e:?}");
    // The resolved scene gives the defaults and runs as the original.
    let o = soildem(&["run", "drop.toml", "--check"], tmp.path());
    let resolved = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(o.status.success(), "{resolved}");
    assert!(
        resolved.contains("applied_force = [0.0, 0.0, 0.0]"),
        "{resolved}"
    );
    assert!(resolved.contains("free = \"normal\""), "{resolved}");
    let again = run_scene(tmp.path(), "resolved.toml", &resolved, "o2");
    assert_eq!(read(&again.join("walls.csv")), read(&out.join("walls.csv")));
}

#[test]
fn bad_walls_with_mass_are_refused_by_name() {
    let tmp = tempfile::tempdir().unwrap();
    for (from, to, want) in [
        (
            "mass = 0.2",
            "mass = -1.0",
            "wall 7: `mass` = -1.0 (allowed: > 0 kg)",
        ),
        ("mass = 0.2", "mass = nan", "wall 7: `mass` = NaN"),
        (
            "mass = 0.2\n",
            "",
            "wall 7: `free` is only for a wall with `mass`",
        ),
        (
            "free = \"normal\"",
            "free = \"normal\"\nfree_axis = [0.0, 0.0, 1.0]",
            "give `free` or `free_axis`, not both",
        ),
        (
            "free = \"normal\"",
            "free_axis = [0.0, 0.0, 0.0]",
            "wall 7: `free_axis` = [0.0, 0.0, 0.0] (allowed: finite non-zero vector)",
        ),
        (
            "free = \"normal\"",
            "free = \"sideways\"",
            "unknown variant `sideways`",
        ),
        (
            "free = \"normal\"",
            "free = \"normal\"\n[wall.servo]\ntarget_force = 1.0\nmax_velocity = 0.1",
            "wall 7: `servo`: a wall with `mass` is moved by its forces",
        ),
        (
            "applied_force = [0.0, 0.0, -3.0]",
            "servo = { target_force = 1.0, max_velocity = 0.1 }",
            "stage `load`, wall 7: `servo`: a wall with `mass`",
        ),
        (
            "applied_force = [0.0, 0.0, -3.0]",
            "applied_force = [0.0, nan, -3.0]",
            "stage `load`, wall 7: `applied_force`",
        ),
    ] {
        assert!(DROP.contains(from), "{from}");
        let err = refused(tmp.path(), &DROP.replacen(from, to, 1));
        assert!(err.contains(want), "{to}: {err}");
    }
    // A timestep too large for the platen's mass against its contact: refused, naming the wall.
    let light = DROP.replace("mass = 0.2", "mass = 1e-7").replace(
        "center = [0.0, 0.0, 0.0101]",
        "center = [0.0, 0.0, 0.00999]",
    );
    let err = refused(tmp.path(), &light);
    assert!(
        err.contains("wall 7") && err.contains("critical timestep"),
        "{err}"
    );
}

/// A light platen let go over two held balls with a fixed timestep: accepted (one contact at a
/// time is within its critical timestep), and warned of, naming the wall, once it rests on both.
#[test]
fn a_light_platen_landing_on_two_balls_is_warned_of() {
    let tmp = tempfile::tempdir().unwrap();
    let two = DROP
        .replace("mass = 0.2", "mass = 1e-6")
        .replace("dashpot_normal_ratio = 0.8", "dashpot_normal_ratio = 0.1")
        .replace("[0.0, 0.0, -3.0]", "[0.0, 0.0, -1e-5]")
        .replace(
            "[[wall]]",
            "[[ball]]\nid = 2\nposition = [0.02, 0.0, 0.0]\nradius = 0.01\ndensity = 2600.0\nfixed = true\n[[wall]]",
        )
        .replace("half_u = 0.02", "half_u = 0.04")
        .replace("steps = 100000", "steps = 20000");
    write(tmp.path(), "two.toml", &two);
    let o = soildem(&["run", "two.toml", "--out", "o"], tmp.path());
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("the critical timestep of wall 7 fell to"),
        "{err}"
    );
}

/// The platen of [`DROP`] as a mesh of two facets (an ASCII STL of [−20, 20]² mm, turned over to
/// face down), free along z: one rigid body, it drops, rests on its weight and then on the stage's
/// load exactly as the rectangle does, row for row (its force and its pivot's height).
#[test]
fn a_mesh_platen_with_mass_drops_and_rests_as_the_rectangle() {
    let tmp = tempfile::tempdir().unwrap();
    let facet = |v: [[i32; 3]; 3]| {
        let mut s = String::from("facet normal 0 0 1\nouter loop\n");
        for p in v {
            s += &format!("vertex {} {} {}\n", p[0], p[1], p[2]);
        }
        s + "endloop\nendfacet\n"
    };
    let stl = format!(
        "solid plate\n{}{}endsolid plate\n",
        facet([[-20, -20, 0], [20, -20, 0], [20, 20, 0]]),
        facet([[-20, -20, 0], [20, 20, 0], [-20, 20, 0]])
    );
    write(tmp.path(), "plate.stl", &stl);
    let rect = "kind = \"rectangle\"\ncenter = [0.0, 0.0, 0.0101]\nnormal = [0.0, 0.0, -1.0]\n\
                axis_u = [1.0, 0.0, 0.0]\nhalf_u = 0.02\nhalf_v = 0.02\n";
    assert!(DROP.contains(rect));
    let mesh = DROP
        .replace(
            rect,
            "kind = \"mesh\"\nfile = \"plate.stl\"\nscale = 0.001\noffset = [0.0, 0.0, 0.0101]\n\
             flip = true\n",
        )
        .replace("free = \"normal\"", "free_axis = [0.0, 0.0, 1.0]");
    let a = platen_rows(&run_scene(tmp.path(), "rect.toml", DROP, "r"));
    let b = platen_rows(&run_scene(tmp.path(), "mesh.toml", &mesh, "m"));
    assert_eq!(b.len(), 201, "one row a record for the mesh");
    assert_eq!(a, b);
    // A mesh free along its normal is refused: its facets' normals differ.
    let err = refused(
        tmp.path(),
        &mesh.replace("free_axis = [0.0, 0.0, 1.0]", "free = \"normal\""),
    );
    assert!(
        err.contains("wall 7: `free` = \"normal\" is not allowed for kind = \"mesh\""),
        "{err}"
    );
}

/// A disc free only to spin (`free = "none"`, `spin_axis`), under a torque a stage puts on:
/// walls.csv's wz grows as T t/I from the stage's start, the disc stays where it is; `--check`
/// gives the spin's defaults; bad spin keys are refused by name.
#[test]
fn a_free_spinning_disc_spins_up_under_a_stage_s_torque() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = r#"
[simulation]
timestep = 1.0e-4
gravity = [0.0, 0.0, 0.0]
local_damping = 0.0
[contact]
convention = "contact"
kn = 1.0e4
ks = 5.0e3
friction = 0.5
[[ball]]
id = 1
position = [0.0, 0.0, 1.0]
radius = 0.005
density = 2600.0
fixed = true
[[wall]]
id = 3
kind = "disk"
center = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
radius = 0.1
kn = 1.0e4
ks = 5.0e3
mass = 1.0
free = "none"
spin_axis = [0.0, 0.0, 2.0]
moment_of_inertia = 2.0e-3
[[stage]]
name = "rest"
steps = 100
[[stage]]
name = "torque"
steps = 1000
[[stage.wall]]
id = 3
applied_moment = 1.0e-3
[output]
interval = 100
"#;
    let out = run_scene(tmp.path(), "spin.toml", scene, "o");
    let w = last_values(&read(&out.join("walls.csv")));
    // 1000 steps of T/I·Δt = 0.05 rad/s² × 1e-4 s.
    let exact = 1e-3 / 2e-3 * 1000.0 * 1e-4;
    assert!((w["wz"] - exact).abs() < 1e-12 * exact, "{w:?}");
    assert_eq!((w["x"], w["y"], w["z"], w["vz"]), (0.0, 0.0, 0.0, 0.0));
    write(tmp.path(), "spin.toml", scene);
    let o = soildem(&["run", "spin.toml", "--check"], tmp.path());
    let resolved = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        o.status.success() && resolved.contains("applied_moment = 0.0"),
        "{resolved}"
    );
    for (from, to, want) in [
        (
            "moment_of_inertia = 2.0e-3\n",
            "",
            "wall 3: `moment_of_inertia` is missing (required with `spin_axis`)",
        ),
        (
            "moment_of_inertia = 2.0e-3",
            "moment_of_inertia = -1.0",
            "wall 3: `moment_of_inertia` = -1.0 (allowed: > 0 kg·m²)",
        ),
        (
            "spin_axis = [0.0, 0.0, 2.0]\n",
            "",
            "wall 3: `moment_of_inertia` is only for a wall with `spin_axis`",
        ),
        (
            "spin_axis = [0.0, 0.0, 2.0]\nmoment_of_inertia = 2.0e-3\n",
            "",
            "wall 3: `free` = \"none\" is only for a wall with `spin_axis`",
        ),
        (
            "mass = 1.0\nfree = \"none\"\n",
            "",
            "wall 3: `spin_axis` is only for a wall with `mass`",
        ),
        (
            "applied_moment = 1.0e-3",
            "applied_moment = inf",
            "stage `torque`, wall 3: `applied_moment` = inf (allowed: finite)",
        ),
    ] {
        assert!(scene.contains(from), "{from}");
        let err = refused(tmp.path(), &scene.replacen(from, to, 1));
        assert!(err.contains(want), "{to}: {err}");
    }
}
