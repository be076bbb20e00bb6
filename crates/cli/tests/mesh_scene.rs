//! Triangle and mesh walls in scenes: a ball pressed onto a floor read from a binary STL in
//! millimetres (scaled and moved into place) rests at F/k_n on its seam, `walls.csv` gives the
//! mesh one row, VTK draws its facets, `flip` turns it over, a single `triangle` holds a ball,
//! a mesh lid under one servo holds its targets as a rectangle does, and bad input is refused by
//! name.

mod common;

use common::{last_values, read, refused, run_scene, soildem, write};
use std::path::Path;

/// A binary STL of the square [0, 100]² mm (z = 0) as two facets facing +z.
fn floor_stl(dir: &Path) {
    let p = |x: f32, y: f32| [x, y, 0.0f32];
    let facets = [
        [p(0.0, 0.0), p(100.0, 0.0), p(100.0, 100.0)],
        [p(0.0, 0.0), p(100.0, 100.0), p(0.0, 100.0)],
    ];
    let mut b = vec![0u8; 80];
    b.extend((facets.len() as u32).to_le_bytes());
    for f in facets {
        b.extend([0u8; 12]);
        for v in f {
            for c in v {
                b.extend(c.to_le_bytes());
            }
        }
        b.extend([0u8; 2]);
    }
    std::fs::write(dir.join("floor.stl"), b).unwrap();
}

/// A ball pushed down by 0.2 N onto the mesh floor, on its diagonal seam.
const FLOOR: &str = r#"
[simulation]
timestep = 5.0e-5
steps = 20000
gravity = [0.0, 0.0, 0.0]
local_damping = 0.7
[contact]
convention = "contact"
kn = 1.0e4
ks = 5.0e3
friction = 0.3
[[ball]]
id = 1
position = [0.05, 0.05, 0.01]
radius = 0.01
density = 2600.0
applied_force = [0.0, 0.0, -0.2]
[[wall]]
id = 4
kind = "mesh"
file = "floor.stl"
scale = 0.001
offset = [0.0, 0.0, 0.0]
kn = 1.0e4
ks = 5.0e3
[output]
interval = 1000
vtk = true
"#;

#[test]
fn a_ball_on_a_mesh_floor_rests_on_its_seam() {
    let tmp = tempfile::tempdir().unwrap();
    floor_stl(tmp.path());
    let out = run_scene(tmp.path(), "floor.toml", FLOOR, "o");
    let walls = read(&out.join("walls.csv"));
    let last: Vec<&str> = walls.lines().filter(|l| l.starts_with("20000,")).collect();
    assert_eq!(last.len(), 1, "one row for the mesh: {last:?}");
    let w = last_values(&walls);
    // The mesh's force, its facets' summed: the ball pushes it down by F; its place, the
    // pivot (the middle of its bounding box).
    assert!((w["fz"] + 0.2).abs() < 1e-9, "{w:?}");
    assert_eq!((w["x"], w["y"], w["z"]), (0.05, 0.05, 0.0));
    let h = last_values(&read(&out.join("history.csv")));
    assert!((0.01 - h["z"] - 2e-5).abs() < 1e-14, "{h:?}");
    // The VTK walls: the two facets.
    let vtp = std::fs::read_dir(out.join("vtk"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.to_string_lossy().contains("walls_000020000"))
        .expect("a walls file");
    let text = read(&vtp);
    assert!(text.contains("NumberOfPolys=\"2\""), "{text}");
    // run.json counts the entry once and its facets apart.
    let run: serde_json::Value = serde_json::from_str(&read(&out.join("run.json"))).unwrap();
    assert_eq!(
        (run["walls"].as_u64(), run["wall_facets"].as_u64()),
        (Some(1), Some(2))
    );
    // Turned over, the floor faces down: the ball goes through it.
    let flipped = FLOOR.replace(
        "kn = 1.0e4\nks = 5.0e3\n[output]",
        "kn = 1.0e4\nks = 5.0e3\nflip = true\n[output]",
    );
    assert_ne!(flipped, FLOOR);
    let out = run_scene(tmp.path(), "flip.toml", &flipped, "f");
    let h = last_values(&read(&out.join("history.csv")));
    assert!(h["z"] < 0.0, "{h:?}");
    // `run --check` gives the resolved mesh entry, which runs as the original.
    let o = soildem(&["run", "floor.toml", "--check"], tmp.path());
    let resolved = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        o.status.success() && resolved.contains("kind = \"mesh\""),
        "{resolved}"
    );
}

#[test]
fn a_single_triangle_holds_a_pressed_ball() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = FLOOR.replace(
        "kind = \"mesh\"\nfile = \"floor.stl\"\nscale = 0.001\noffset = [0.0, 0.0, 0.0]\n",
        "kind = \"triangle\"\nvertices = [[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.0, 0.1, 0.0]]\n",
    );
    let scene = scene.replace(
        "position = [0.05, 0.05, 0.01]",
        "position = [0.02, 0.03, 0.01]",
    );
    let out = run_scene(tmp.path(), "tri.toml", &scene, "o");
    let w = last_values(&read(&out.join("walls.csv")));
    assert!((w["fz"] + 0.2).abs() < 1e-9, "{w:?}");
    // A single triangle's place is its centroid, its normal its own.
    assert!(
        (w["x"] - 0.1 / 3.0).abs() < 1e-15 && w["nz"] == 1.0,
        "{w:?}"
    );
}

#[test]
fn bad_meshes_and_triangles_are_refused_by_name() {
    let tmp = tempfile::tempdir().unwrap();
    floor_stl(tmp.path());
    write(
        tmp.path(),
        "junk.stl",
        "solid x\n  facet normal 0 0 1\n    outer loop\n      vertex 0 0\n",
    );
    for (from, to, want) in [
        ("file = \"floor.stl\"", "file = \"none.stl\"", "wall 4: `file` = "),
        ("file = \"floor.stl\"", "file = \"junk.stl\"", "line 4: a vertex needs three numbers"),
        ("file = \"floor.stl\"\n", "", "wall 4: `file` is missing"),
        ("scale = 0.001", "scale = 0.0", "wall 4: `scale` = 0.0 (allowed: > 0)"),
        ("offset = [0.0, 0.0, 0.0]", "offset = [0.0, inf, 0.0]", "wall 4: `offset`"),
        ("scale = 0.001", "scale = 0.001\nradius = 1.0", "`radius` is not allowed for kind = \"mesh\""),
        ("scale = 0.001", "scale = 0.001\nmass = 1.0\nfree = \"normal\"", "wall 4: `free` = \"normal\" is not allowed for kind = \"mesh\""),
        (
            "scale = 0.001",
            "scale = 0.001\nservo = { target_force = 1.0, max_velocity = 0.1 }",
            "wall 4: `servo.direction` is missing (required for a mesh",
        ),
        (
            "scale = 0.001",
            "scale = 0.001\nservo = { target_stress = 1.0, max_velocity = 0.1, direction = [0.0, 0.0, 1.0] }",
            "wall 4: `servo.area` is missing (required for a mesh with a target stress",
        ),
        (
            "scale = 0.001",
            "scale = 0.001\nservo = { target_force = 1.0, max_velocity = 0.1, direction = [0.0, 0.0, 0.0] }",
            "wall 4: `servo.direction` = [0.0, 0.0, 0.0] (allowed: finite non-zero vector)",
        ),
        (
            "scale = 0.001",
            "scale = 0.001\nmass = 1.0\nservo = { target_force = 1.0, max_velocity = 0.1, direction = [0.0, 0.0, 1.0] }",
            "wall 4: `servo`: a wall with `mass` is moved by its forces, not by a servo",
        ),
        (
            "kind = \"mesh\"\nfile = \"floor.stl\"\nscale = 0.001\noffset = [0.0, 0.0, 0.0]\n",
            "kind = \"triangle\"\nvertices = [[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.2, 0.0, 0.0]]\n",
            "wall 4: `vertices` = [[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.2, 0.0, 0.0]] (allowed: three finite points not on one line)",
        ),
        (
            "kind = \"mesh\"\nfile = \"floor.stl\"\nscale = 0.001\noffset = [0.0, 0.0, 0.0]\n",
            "kind = \"triangle\"\n",
            "wall 4: `vertices` is missing",
        ),
    ] {
        assert!(FLOOR.contains(from), "{from}");
        let err = refused(tmp.path(), &FLOOR.replacen(from, to, 1));
        assert!(err.contains(want), "{to}: {err}");
    }
    // A stage's servo on a mesh.
    let staged = FLOOR.replace("steps = 20000\n", "").replace(
        "[output]",
        "[[stage]]\nname = \"s\"\nsteps = 10\n[[stage.wall]]\nid = 4\nservo = { target_force = 1.0, max_velocity = 0.1 }\n[output]",
    );
    let err = refused(tmp.path(), &staged);
    assert!(
        err.contains("stage `s`, wall 4: `servo.direction` is missing (required for a mesh"),
        "{err}"
    );
}

/// A held ball below one facet of the floor of [`floor_stl`] turned over into a lid (0.1 mm above
/// it, facing down), under one servo along −z: 2 N from the start, 5 N from a stage's new servo.
/// The lid moves row for row as the rectangle under the same servos (its facets' forces and
/// stiffnesses summed are the one facet's), and holds each target.
#[test]
fn a_mesh_lid_under_one_servo_holds_its_targets_as_the_rectangle() {
    let tmp = tempfile::tempdir().unwrap();
    floor_stl(tmp.path());
    let scene = |lid: &str, servo: &str| {
        format!(
            r#"
[simulation]
timestep = 2.0e-5
local_damping = 0.0
[contact]
convention = "contact"
kn = 1.0e4
ks = 5.0e3
friction = 0.3
[[ball]]
id = 1
position = [0.07, 0.03, 0.0]
radius = 0.01
density = 2600.0
fixed = true
[[wall]]
id = 4
{lid}kn = 1.0e4
ks = 5.0e3
servo = {{ target_force = 2.0, max_velocity = 0.05{servo} }}
[[stage]]
name = "two"
steps = 2000
[[stage]]
name = "five"
steps = 2000
[[stage.wall]]
id = 4
servo = {{ target_force = 5.0, max_velocity = 0.05{servo} }}
[output]
interval = 100
"#
        )
    };
    let rect = scene(
        "kind = \"rectangle\"\ncenter = [0.05, 0.05, 0.0101]\nnormal = [0.0, 0.0, -1.0]\n\
         axis_u = [1.0, 0.0, 0.0]\nhalf_u = 0.05\nhalf_v = 0.05\n",
        "",
    );
    let mesh = scene(
        "kind = \"mesh\"\nfile = \"floor.stl\"\nscale = 0.001\noffset = [0.0, 0.0, 0.0101]\n\
         flip = true\n",
        ", direction = [0.0, 0.0, -1.0]",
    );
    // Each row but its normal (nx, ny, nz: a mesh has no one normal, its row gives 0).
    let rows = |out: std::path::PathBuf| -> Vec<String> {
        read(&out.join("walls.csv"))
            .lines()
            .map(|l| {
                let mut c: Vec<&str> = l.split(',').collect();
                c.drain(12..15);
                c.join(",")
            })
            .collect()
    };
    let (a, b) = (
        rows(run_scene(tmp.path(), "rect.toml", &rect, "r")),
        rows(run_scene(tmp.path(), "mesh.toml", &mesh, "m")),
    );
    assert_eq!(b.len(), 42, "a row an output step for the mesh");
    assert!(a[0].contains(",mz,radius,"), "{}", a[0]);
    assert_eq!(a, b);
    let fz = |step: &str| -> f64 {
        let row = b
            .iter()
            .find(|l| l.starts_with(&format!("{step},")))
            .unwrap();
        row.split(',').nth(5).unwrap().parse().unwrap()
    };
    // The balls push the lid up: fz = +F^c.
    assert!((fz("2000") - 2.0).abs() < 1e-9, "{}", fz("2000"));
    assert!((fz("4000") - 5.0).abs() < 1e-9, "{}", fz("4000"));
}

/// An ASCII floor whose two facets write their shared corners a little differently (1e-7 mm
/// apart): welded on reading, the ball on the seam is pushed once, at F/k_n.
#[test]
fn a_floor_whose_shared_vertices_differ_a_little_is_welded() {
    let tmp = tempfile::tempdir().unwrap();
    let facet = |v: [[&str; 3]; 3]| {
        let mut s = String::from("facet normal 0 0 1\nouter loop\n");
        for p in v {
            s += &format!("vertex {} {} {}\n", p[0], p[1], p[2]);
        }
        s + "endloop\nendfacet\n"
    };
    let stl = format!(
        "solid floor\n{}{}endsolid floor\n",
        facet([["0", "0", "0"], ["100", "0", "0"], ["100", "100", "0"]]),
        facet([
            ["0.0000001", "0", "0"],
            ["100", "100.0000001", "0"],
            ["0", "100", "0"]
        ])
    );
    write(tmp.path(), "floor.stl", &stl);
    let out = run_scene(tmp.path(), "floor.toml", FLOOR, "o");
    let h = last_values(&read(&out.join("history.csv")));
    assert!((0.01 - h["z"] - 2e-5).abs() < 1e-14, "{h:?}");
}
