//! A cylinder in a scene: its servo holds a confining stress on its side area through the
//! radius, which `walls.csv` reports; `run --check` leaves the area out, and an area given is
//! refused.

mod common;

use common::{last_values, read, refused, run_scene, soildem, write};

const CELL: &str = r#"
[simulation]
steps = 3000
timestep = 5.0e-5
gravity = [0.0, 0.0, 0.0]
[contact]
convention = "contact"
kn = 1.0e4
ks = 5.0e3
[[ball]]
id = 1
position = [0.0, 0.07, 0.0]
radius = 0.01
density = 2600.0
fixed = true
[[wall]]
id = 1
kind = "cylinder"
center = [0.0, 0.0, 0.0]
axis = [1.0, 0.0, 0.0]
radius = 0.1
half_length = 0.05
kn = 1.0e4
ks = 5.0e3
[wall.servo]
target_stress = 20.0
gain_factor = 0.4
max_velocity = 1.0
[output]
interval = 100
"#;

#[test]
fn a_cylinder_s_servo_holds_a_stress_on_its_radius() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run_scene(tmp.path(), "cell.toml", CELL, "o");
    let last = last_values(&read(&out.join("walls.csv")));
    let r = last["radius"];
    // The held ball at 70 mm from the axis: the tube closes to 80 mm less the overlap F/k_n,
    // F = σ·2πR·2L.
    let force = 20.0 * 4.0 * std::f64::consts::PI * r * 0.05;
    assert!((r - (0.08 - force / 1e4)).abs() < 1e-9, "radius {r}");
    // The ball pushes the tube outwards along y.
    assert!((last["fy"] - force).abs() < 1e-6 * force, "{last:?}");
    assert_eq!(last["nx"], 1.0);
    // The resolved scene gives no area for the cylinder's servo, and runs as the original.
    write(tmp.path(), "cell.toml", CELL);
    let o = soildem(&["run", "cell.toml", "--check"], tmp.path());
    let resolved = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        o.status.success() && resolved.contains("inside = true"),
        "{resolved}"
    );
    assert!(!resolved.contains("area"), "{resolved}");
    let again = run_scene(tmp.path(), "resolved.toml", &resolved, "o2");
    assert_eq!(read(&again.join("walls.csv")), read(&out.join("walls.csv")));
    let err = refused(
        tmp.path(),
        &CELL.replace("max_velocity = 1.0", "max_velocity = 1.0\narea = 0.5"),
    );
    assert!(
        err.contains("wall 1: `servo.area` is not used on a cylinder"),
        "{err}"
    );
}

/// A round platen (`kind = "disk"`) lowered by its servo onto a held ball.
const PLATEN: &str = r#"
[simulation]
steps = 3000
timestep = 5.0e-5
gravity = [0.0, 0.0, 0.0]
[contact]
convention = "contact"
kn = 1.0e4
ks = 5.0e3
[[ball]]
id = 1
position = [0.01, 0.0, 0.0]
radius = 0.01
density = 2600.0
fixed = true
[[wall]]
id = 1
kind = "disk"
center = [0.0, 0.0, 0.05]
normal = [0.0, 0.0, -1.0]
radius = 0.04
kn = 1.0e4
ks = 5.0e3
[wall.servo]
target_stress = 50.0
gain_factor = 0.4
max_velocity = 1.0
[output]
interval = 100
vtk = true
"#;

#[test]
fn a_round_platen_holds_its_stress_on_its_disc() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run_scene(tmp.path(), "platen.toml", PLATEN, "o");
    let last = last_values(&read(&out.join("walls.csv")));
    let target = 50.0 * std::f64::consts::PI * 0.04 * 0.04;
    assert!((last["fz"] - target).abs() < 1e-9 * target, "{last:?}");
    assert_eq!((last["radius"], last["nz"]), (0.04, -1.0));
    // The servo's area is the disc's, and `run --check` writes it out.
    write(tmp.path(), "platen.toml", PLATEN);
    let o = soildem(&["run", "platen.toml", "--check"], tmp.path());
    let resolved = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(o.status.success(), "{resolved}");
    let area = format!("area = {}", std::f64::consts::PI * 0.04 * 0.04);
    assert!(resolved.contains(&area), "{resolved}");
    // In ParaView: the disc as 16 quads (each the centre and three rim points).
    let vtk = std::fs::read_dir(out.join("vtk"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.to_string_lossy().contains("walls"))
        .expect("a walls file");
    let text = read(&vtk);
    assert!(text.contains("NumberOfPolys=\"16\""), "{text}");
    for (bad, why) in [
        (PLATEN.replace("radius = 0.04\n", ""), "`radius` is missing"),
        (
            PLATEN.replace("radius = 0.04", "radius = 0.04\nhalf_u = 0.1"),
            "`half_u` is not allowed",
        ),
        (
            PLATEN.replace("normal = [0.0, 0.0, -1.0]", "normal = [0.0, 0.0, 0.0]"),
            "`normal`",
        ),
    ] {
        let err = refused(tmp.path(), &bad);
        assert!(err.contains(why), "{err}");
    }
}
