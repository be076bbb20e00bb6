//! Rolling resistance in scenes: a stage that turns it on loads a held pair's rolling spring to
//! its cap μ_r R̄ k_n δ (the balls' moments in `history.csv`, the slip in `energy.csv`), `run
//! --check` prints the key, and bad values are refused by name.

mod common;

use common::{last_values, read, refused, run_scene, soildem, write};

/// Ball 1 held; ball 2 held at an overlap of 0.1 mm and turned at 2 rad/s about z, without
/// friction (no shear force): only a rolling spring gives it a moment.
const PAIR: &str = r#"
[simulation]
timestep = 1.0e-6
gravity = [0.0, 0.0, 0.0]
local_damping = 0.0
[contact]
convention = "contact"
kn = 1.0e5
ks = 5.0e3
friction = 0.0
[[ball]]
id = 1
position = [0.0, 0.0, 0.0]
radius = 0.01
density = 2600.0
fixed = true
[[ball]]
id = 2
position = [0.0199, 0.0, 0.0]
radius = 0.01
density = 2600.0
angular_velocity = [0.0, 0.0, 2.0]
fixed = true
[[stage]]
name = "free"
steps = 1000
[[stage]]
name = "rolling"
steps = 60000
rolling_friction = 0.1
[output]
interval = 1000
"#;

#[test]
fn a_stage_turns_rolling_resistance_on_and_the_spring_loads_to_its_cap() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run_scene(tmp.path(), "pair.toml", PAIR, "o");
    let history = read(&out.join("history.csv"));
    let rows: Vec<Vec<f64>> = history
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    // Columns: step,time,id,x,y,z,vx,vy,vz,wx,wy,wz,fx,fy,fz,mx,my,mz.
    let mz = |step: f64, id: f64| {
        rows.iter()
            .find(|r| r[0] == step && r[2] == id)
            .map(|r| r[17])
            .unwrap()
    };
    // The first stage: no rolling resistance, no moment.
    assert_eq!(mz(1000.0, 2.0), 0.0);
    // Then M_r = −k_r ω t, k_r = k_s R̄² = 0.125 N·m, up to the cap μ_r R̄ k_n δ = 5e-3 N·m,
    // reached 20 ms (20,000 steps) into the stage; ±M_r on the two balls.
    let (kr, cap) = (5e3 * 0.005f64.powi(2), 0.1 * 0.005 * 1e5 * 1e-4);
    let at = mz(11000.0, 2.0);
    assert!((at + kr * 2.0 * 0.01).abs() < 1e-12, "{at}");
    let end = mz(61000.0, 2.0);
    assert!((end + cap).abs() < 1e-12 * cap, "{end}");
    assert_eq!(mz(61000.0, 1.0), -end);
    // The slip since the cap: cap · ω · 40 ms = 4e-4 J; the spring's ½cap²/k_r = 1e-4 J.
    let e = last_values(&read(&out.join("energy.csv")));
    assert!((e["rolling_slip"] / 4e-4 - 1.0).abs() < 1e-3, "{e:?}");
    assert!((e["rolling_strain"] / 1e-4 - 1.0).abs() < 1e-9, "{e:?}");
    // The resolved scene names the key where it is given, and runs as the original.
    write(
        tmp.path(),
        "pair.toml",
        &PAIR.replace(
            "friction = 0.0\n",
            "friction = 0.0\nrolling_friction = 0.0\n",
        ),
    );
    let o = soildem(&["run", "pair.toml", "--check"], tmp.path());
    let resolved = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(o.status.success(), "{resolved}");
    assert!(resolved.contains("rolling_friction = 0.0"), "{resolved}");
    assert!(resolved.contains("rolling_friction = 0.1"), "{resolved}");
    let again = run_scene(tmp.path(), "resolved.toml", &resolved, "o2");
    assert_eq!(read(&again.join("history.csv")), history);
}

#[test]
fn bad_rolling_friction_is_refused_by_name() {
    let tmp = tempfile::tempdir().unwrap();
    let err = refused(
        tmp.path(),
        &PAIR.replace(
            "friction = 0.0\n",
            "friction = 0.0\nrolling_friction = -0.1\n",
        ),
    );
    assert!(
        err.contains("contact.rolling_friction") && err.contains("-0.1"),
        "{err}"
    );
    let err = refused(
        tmp.path(),
        &PAIR.replace("rolling_friction = 0.1", "rolling_friction = -1.0"),
    );
    assert!(
        err.contains("stage `rolling`: `rolling_friction` = -1.0"),
        "{err}"
    );
    let wall = "[[wall]]\nid = 1\nkind = \"plane\"\npoint = [0.0, 0.0, -0.5]\nnormal = [0.0, 0.0, 1.0]\nkn = 1e5\nks = 5e3\nrolling_friction = nan\n[output]";
    let err = refused(tmp.path(), &PAIR.replace("[output]", wall));
    assert!(err.contains("wall 1: `rolling_friction` = NaN"), "{err}");
}

/// Ball 2 of [`PAIR`] with its own μ_r = 0.03 (as a `[[ball]]` key, or set by a group), the
/// model's 0 at first: the pair takes the smaller of its balls' (ball 1 the model's), so no
/// moment while the model's is 0; once the stage sets it to 0.1, the spring loads to the cap of
/// ball 2's, 0.03 R̄ k_n δ = 1.5e-3 N·m, not the model's 5e-3. Without a model's μ_r, or with a
/// bad own one, the scene is refused by name.
#[test]
fn a_ball_s_own_rolling_friction_caps_its_contacts() {
    let tmp = tempfile::tempdir().unwrap();
    let base = PAIR.replace(
        "friction = 0.0\n",
        "friction = 0.0\nrolling_friction = 0.0\n",
    );
    let ball2 = "angular_velocity = [0.0, 0.0, 2.0]\nfixed = true\n";
    assert!(base.contains(ball2));
    let own = base.replace(ball2, &format!("{ball2}rolling_friction = 0.03\n"));
    let grouped = base.replace(
        "[[stage]]\nname = \"free\"",
        "[[group]]\nname = \"two\"\nids = [2]\nrolling_friction = 0.03\n[[stage]]\nname = \"free\"",
    );
    let mut histories = Vec::new();
    for (name, scene) in [("own", &own), ("grouped", &grouped)] {
        let out = run_scene(tmp.path(), &format!("{name}.toml"), scene, name);
        let history = read(&out.join("history.csv"));
        let mz = |step: &str, id: &str| -> f64 {
            let row = history
                .lines()
                .find(|l| l.starts_with(&format!("{step},")) && l.split(',').nth(2) == Some(id))
                .unwrap();
            row.split(',').nth(17).unwrap().parse().unwrap()
        };
        assert_eq!(mz("1000", "2"), 0.0, "{name}: the model's μ_r 0 for ball 1");
        let (cap, end) = (0.03 * 0.005 * 1e5 * 1e-4, mz("61000", "2"));
        eprintln!("{name}: M_r at the end {end:.6e} N·m, the own cap {cap:.6e}");
        assert!((end + cap).abs() < 1e-12 * cap, "{name}: {end}");
        histories.push(history);
    }
    assert_eq!(histories[0], histories[1]);
    let err = refused(tmp.path(), &own.replace("rolling_friction = 0.0\n", ""));
    assert!(
        err.contains("ball 2: `rolling_friction` needs `contact.rolling_friction`"),
        "{err}"
    );
    let err = refused(tmp.path(), &grouped.replace("rolling_friction = 0.0\n", ""));
    assert!(
        err.contains("group `two`: `rolling_friction` needs `contact.rolling_friction`"),
        "{err}"
    );
    let err = refused(tmp.path(), &own.replace("= 0.03", "= -0.5"));
    assert!(err.contains("ball 2: `rolling_friction` = -0.5"), "{err}");
    let err = refused(tmp.path(), &grouped.replace("= 0.03", "= inf"));
    assert!(
        err.contains("group `two`: `rolling_friction` = inf"),
        "{err}"
    );
}
