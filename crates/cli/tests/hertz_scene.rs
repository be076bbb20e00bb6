//! The Hertz–Mindlin law in scenes: a held pair carries h_n U^{3/2} and the shear force of
//! k_s = 8G*√(R*U) in `history.csv`; `restitution` sets Tsuji's damping ratio; `run --check`
//! prints the keys; bad values and the keys of the other conventions are refused by name.

mod common;

use common::{read, refused, run_scene, soildem, write};

/// Ball 1 held; ball 2 held at an overlap of 10 µm and moved along y at 0.1 mm/s.
const PAIR: &str = r#"
[simulation]
timestep = 1.0e-6
steps = 2000
gravity = [0.0, 0.0, 0.0]
local_damping = 0.0
[contact]
convention = "hertz"
shear_modulus = 1.0e7
poisson = 0.3
friction = 0.5
[[ball]]
id = 1
position = [0.0, 0.0, 0.0]
radius = 0.005
density = 2600.0
fixed = true
[[ball]]
id = 2
position = [0.00999, 0.0, 0.0]
radius = 0.005
density = 2600.0
velocity = [0.0, 1.0e-4, 0.0]
fixed = true
[output]
interval = 1000
"#;

#[test]
fn a_held_hertz_pair_carries_the_hertz_force_and_mindlin_s_shear() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run_scene(tmp.path(), "pair.toml", PAIR, "o");
    let history = read(&out.join("history.csv"));
    // Columns: step,time,id,x,y,z,vx,vy,vz,wx,wy,wz,fx,fy,fz,mx,my,mz.
    let row = |step: &str| -> Vec<f64> {
        history
            .lines()
            .find(|l| l.starts_with(&format!("{step},")) && l.split(',').nth(2) == Some("2"))
            .unwrap()
            .split(',')
            .map(|v| v.parse().unwrap())
            .collect()
    };
    let (first, second) = (row("1000"), row("2000"));
    // R* = R/2, E* = G/(1 − ν), G* = G/(2(2 − ν)); the step's overlap opens by y²/(4R), 1e-15
    // of U here.
    let (g, nu, r, u) = (1e7, 0.3_f64, 0.005_f64, 1e-5_f64);
    let r_star = r / 2.0;
    let fn_ = 4.0 / 3.0 * g / (1.0 - nu) * r_star.sqrt() * u.powf(1.5);
    let ks = 8.0 * g / (2.0 * (2.0 - nu)) * (r_star * u).sqrt();
    // Each step moves B 0.1 nm along y: 1000 steps add F_s = k_s · 1e-7 m, below μF_n. The
    // normal tilts by y/d (1e-5 rad at step 1000): the force is taken apart along it (ball 1
    // stays at the origin).
    let fs = ks * 1e-7;
    assert!(2.0 * fs < 0.5 * fn_);
    let parts = |r: &[f64]| {
        let d = (r[3] * r[3] + r[4] * r[4]).sqrt();
        let (nx, ny) = (r[3] / d, r[4] / d);
        let normal = r[12] * nx + r[13] * ny;
        let (tx, ty) = (r[12] - normal * nx, r[13] - normal * ny);
        (normal, (tx * tx + ty * ty).sqrt(), ty)
    };
    for (r, n) in [(&first, 1.0), (&second, 2.0)] {
        let (normal, shear, ty) = parts(r);
        assert!((normal / fn_ - 1.0).abs() < 1e-6, "F_n {normal} vs {fn_}");
        assert!(
            (shear / (n * fs) - 1.0).abs() < 1e-6,
            "F_s {shear} vs {}",
            n * fs
        );
        assert!(ty < 0.0, "the shear force opposes B's motion");
    }
    // The resolved scene names the keys and runs as the original.
    let o = soildem(&["run", "pair.toml", "--check"], tmp.path());
    let resolved = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(o.status.success(), "{resolved}");
    for key in [
        "convention = \"hertz\"",
        "shear_modulus = 10000000.0",
        "poisson = 0.3",
    ] {
        assert!(resolved.contains(key), "{key}: {resolved}");
    }
    let again = run_scene(tmp.path(), "resolved.toml", &resolved, "o2");
    assert_eq!(read(&again.join("history.csv")), history);
}

#[test]
fn restitution_sets_tsuji_s_ratio_under_hertz() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = PAIR.replace("friction = 0.5\n", "friction = 0.5\nrestitution = 0.5\n");
    let out = run_scene(tmp.path(), "pair.toml", &scene, "o");
    let run = read(&out.join("run.json"));
    let v: serde_json::Value = serde_json::from_str(&run).unwrap();
    let beta = v["engine_config"]["dashpot"]["normal_ratio"]
        .as_f64()
        .unwrap();
    // Tsuji's dashpot needs more damping than the linear law's β = 0.2155 for e = 0.5.
    let e = soildem_engine::law::hertz::restitution(beta);
    assert!(
        (e - 0.5).abs() < 1e-9 && (beta - 0.2409).abs() < 1e-4,
        "β {beta}, e {e}"
    );
    // Below the restitution of the largest ratio (0.999) it is refused with the range.
    let low = soildem_engine::law::hertz::restitution(0.999);
    let err = refused(
        tmp.path(),
        &PAIR.replace("friction = 0.5\n", "friction = 0.5\nrestitution = 0.001\n"),
    );
    assert!(
        err.contains("contact.restitution") && err.contains(&format!("{low:.4} <= e <= 1")),
        "{err}"
    );
}

#[test]
fn bad_hertz_keys_are_refused_by_name() {
    let tmp = tempfile::tempdir().unwrap();
    let cases = [
        (
            PAIR.replace("shear_modulus = 1.0e7\n", ""),
            "missing key `contact.shear_modulus`",
        ),
        (
            PAIR.replace("poisson = 0.3", "poisson = 0.5"),
            "`contact.poisson`: 0.5 (allowed: 0 <= nu < 0.5)",
        ),
        (
            PAIR.replace("shear_modulus = 1.0e7", "shear_modulus = -1.0"),
            "`contact.shear_modulus`: -1.0 (allowed: > 0 Pa)",
        ),
        (
            PAIR.replace("poisson = 0.3\n", "poisson = 0.3\nkn = 1.0e5\n"),
            "key `contact.kn` is not allowed here (not with convention = \"hertz\"",
        ),
        (
            PAIR.replace("convention = \"hertz\"", "convention = \"contact\"\nkn = 1e5\nks = 5e4"),
            "key `contact.shear_modulus` is not allowed here (only with convention = \"hertz\")",
        ),
        (
            PAIR.replace(
                "[output]",
                "[[wall]]\nid = 7\nkind = \"plane\"\npoint = [0.0, 0.0, -0.1]\nnormal = [0.0, 0.0, 1.0]\nkn = 1e5\nks = 5e4\n[output]",
            ),
            "wall 7: `kn` is not allowed with `contact.convention` = \"hertz\"",
        ),
    ];
    for (scene, expected) in cases {
        let err = refused(tmp.path(), &scene);
        assert!(err.contains(expected), "expected {expected:?} in {err}");
    }
    // A wall without stiffnesses is what the law wants.
    let ok = PAIR.replace(
        "[output]",
        "[[wall]]\nid = 7\nkind = \"plane\"\npoint = [0.0, 0.0, -0.1]\nnormal = [0.0, 0.0, 1.0]\n[output]",
    );
    write(tmp.path(), "ok.toml", &ok);
    let o = soildem(&["run", "ok.toml", "--check"], tmp.path());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn shear_history_is_read_with_hertz_alone() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = PAIR.replace(
        "poisson = 0.3\n",
        "poisson = 0.3\nshear_history = \"displacement\"\n",
    );
    let out = run_scene(tmp.path(), "pair.toml", &scene, "o");
    let run = read(&out.join("run.json"));
    assert!(run.contains("\"shear_history\": \"displacement\""), "{run}");
    let err = refused(tmp.path(), &scene.replace("\"displacement\"", "\"total\""));
    assert!(
        err.contains("shear_history") && err.contains("total"),
        "{err}"
    );
    let linear = scene.replace(
        "convention = \"hertz\"\nshear_modulus = 1.0e7\npoisson = 0.3\n",
        "convention = \"contact\"\nkn = 1e5\nks = 5e4\n",
    );
    let err = refused(tmp.path(), &linear);
    assert!(
        err.contains(
            "key `contact.shear_history` is not allowed here (only with convention = \"hertz\")"
        ),
        "{err}"
    );
}
