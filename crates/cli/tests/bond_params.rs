//! Bond parameters of a scene's groups and strengths scattered from bond to bond: `[[group]]`'s
//! and `[[stage.group]]`'s `bond` tables and `[bond]`'s `*_sd` keys.

mod common;
use common::{read, refused, run_scene};
use soildem_engine::{BondModel, BondStrength};
use soildem_lab::scatter::{scattered, strengths, StrengthScatter};

/// Two pairs of touching balls (1–2, and 3–4 a centimetre away), the second ball of each pulled
/// along x at 0.1 m/s: σ̄ = k̄n V Δt = 100 Pa more each step. `BOND` ends `[bond]`, `REST`
/// follows the balls.
const PULL: &str = r#"
[simulation]
timestep = 1.0e-6
STEPS
gravity = [0.0, 0.0, 0.0]
local_damping = 0.0
seed = 11
[contact]
convention = "contact"
kn = 1.0e5
ks = 5.0e4
friction = 0.5
[bond]
gap = 1.0e-6
kn = 1.0e9
ks = 5.0e8
normal_strength = 1.0e6
shear_strength = 1.0e6
BOND
[[ball]]
id = 1
position = [0.0, 0.0, 0.0]
radius = 0.001
density = 2600.0
fixed = true
[[ball]]
id = 2
position = [0.002, 0.0, 0.0]
radius = 0.001
density = 2600.0
velocity = [0.1, 0.0, 0.0]
fixed = true
[[ball]]
id = 3
position = [0.0, 0.01, 0.0]
radius = 0.001
density = 2600.0
fixed = true
[[ball]]
id = 4
position = [0.002, 0.01, 0.0]
radius = 0.001
density = 2600.0
velocity = [0.1, 0.0, 0.0]
fixed = true
REST
[output]
interval = 10000
"#;

/// σ̄ grows by this much a step [Pa].
const STEP_SIGMA: f64 = 100.0;

fn pull(bond: &str, rest: &str) -> String {
    PULL.replace("STEPS", "steps = 30000")
        .replace("BOND", bond)
        .replace("REST", rest)
}

/// The cracks of a run: (id1, id2, step, σ̄), in the file's order.
fn cracks(dir: &std::path::Path) -> Vec<(u64, u64, u64, f64)> {
    read(&dir.join("cracks.csv"))
        .lines()
        .skip(1)
        .map(|l| {
            let v: Vec<&str> = l.split(',').collect();
            (
                v[2].parse().unwrap(),
                v[3].parse().unwrap(),
                v[0].parse().unwrap(),
                v[8].parse().unwrap(),
            )
        })
        .collect()
}

/// The crack of the bond `ids`: it broke in tension at σ̄ within one step above `strength`.
fn broke_at(cracks: &[(u64, u64, u64, f64)], ids: (u64, u64), strength: f64) {
    let c = cracks
        .iter()
        .find(|c| (c.0, c.1) == ids)
        .unwrap_or_else(|| panic!("no crack of {ids:?}: {cracks:?}"));
    assert!(
        c.3 >= strength * (1.0 - 1e-9) && c.3 <= strength + 1.01 * STEP_SIGMA,
        "bond {ids:?} broke at σ̄ = {} (strength {strength}): {cracks:?}",
        c.3
    );
}

/// A scene group's `bond` table holds for the bonds between two of its balls: the pair in group
/// "strong" breaks at its own σ̄c, twice the other's, and twice as late.
#[test]
fn a_group_bonds_its_balls_with_its_own_parameters() {
    let tmp = tempfile::tempdir().unwrap();
    let group = "[[group]]\nname = \"strong\"\nids = [3, 4]\nbond = { normal_strength = 2.0e6 }";
    let out = run_scene(tmp.path(), "s.toml", &pull("", group), "o");
    let c = cracks(&out);
    assert_eq!(c.len(), 2, "{c:?}");
    broke_at(&c, (1, 2), 1.0e6);
    broke_at(&c, (3, 4), 2.0e6);
    let steps: Vec<u64> = c.iter().map(|c| c.2).collect();
    assert!(steps[1].abs_diff(2 * steps[0]) <= 2, "{steps:?}");
    let run: serde_json::Value = serde_json::from_str(&read(&out.join("run.json"))).unwrap();
    assert_eq!(run["scene"]["group"][0]["bond"]["normal_strength"], 2.0e6);
    // A group's stiffness too: k̄n halved, the same strength reached at twice the opening.
    let group = "[[group]]\nname = \"soft\"\nids = [3, 4]\nbond = { kn = 5.0e8 }";
    let out = run_scene(tmp.path(), "k.toml", &pull("", group), "k");
    let c = cracks(&out);
    broke_at(&c, (3, 4), 1.0e6);
    assert!(c[1].2.abs_diff(2 * c[0].2) <= 2, "{c:?}");
}

/// A stage group's `bond` table sets the parameters of the intact bonds among its balls at the
/// stage's start: bond 1–2, loaded to 10 kPa in the first stage, then breaks at 0.5 MPa.
#[test]
fn a_stage_group_sets_the_parameters_of_existing_bonds() {
    let tmp = tempfile::tempdir().unwrap();
    let stages = r#"
[[stage]]
name = "load"
steps = 100
[[stage]]
name = "weakened"
steps = 29900
[[stage.group]]
name = "first pair"
ids = [1, 2]
bond = { normal_strength = 5.0e5 }
"#;
    let scene = PULL
        .replace("STEPS\n", "")
        .replace("BOND", "")
        .replace("REST", stages);
    let out = run_scene(tmp.path(), "s.toml", &scene, "o");
    let c = cracks(&out);
    broke_at(&c, (1, 2), 5.0e5);
    broke_at(&c, (3, 4), 1.0e6);
}

/// `*_sd` keys scatter the strengths bond by bond: each bond breaks at the strength drawn for its
/// two balls' ids and the seed (the lab's `scattered`), the same on one and two threads.
#[test]
fn scattered_strengths_break_each_bond_at_its_own() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = pull("normal_strength_sd = 2.0e5", "");
    let out = run_scene(tmp.path(), "s.toml", &scene, "o");
    let model = BondModel {
        radius_multiplier: 1.0,
        kn: 1e9,
        ks: 5e8,
        moment_factor: 1.0,
        strength: BondStrength::Pfc4 {
            normal_strength: 1e6,
            shear_strength: 1e6,
        },
    };
    let sd = StrengthScatter {
        normal: 2e5,
        shear: 0.0,
    };
    let c = cracks(&out);
    assert_eq!(c.len(), 2, "{c:?}");
    for ids in [(1, 2), (3, 4)] {
        let (normal_strength, _) = strengths(&scattered(&model, &sd, 11, ids.0, ids.1));
        assert!(
            (normal_strength - 1e6).abs() > 1e3,
            "drawn {normal_strength}"
        );
        broke_at(&c, ids, normal_strength);
    }
    // ParaView sees each intact bond's drawn strength; a broken one's as 0.
    let vtk = scene.replace("interval = 10000", "interval = 5000\nvtk = true");
    let v = run_scene(tmp.path(), "v.toml", &vtk, "v");
    let array = |file: &str, name: &str| -> Vec<f64> {
        let text = read(&v.join("vtk").join(file));
        let start = text.find(&format!("Name=\"{name}\"")).expect(name);
        let body = &text[start..];
        let body = &body[body.find('>').unwrap() + 1..body.find("</DataArray>").unwrap()];
        body.split_whitespace()
            .map(|x| x.parse().unwrap())
            .collect()
    };
    let drawn = |ids: (u64, u64)| strengths(&scattered(&model, &sd, 11, ids.0, ids.1));
    let at_start = array("bonds_000000000.vtp", "normal_strength");
    assert_eq!(at_start, vec![drawn((1, 2)).0, drawn((3, 4)).0]);
    assert_eq!(
        array("bonds_000000000.vtp", "shear_strength"),
        vec![1e6, 1e6]
    );
    assert_eq!(
        array("bonds_000030000.vtp", "normal_strength"),
        vec![0.0, 0.0]
    );
    let two = scene.replace("seed = 11", "seed = 11\nthreads = 2");
    let out2 = run_scene(tmp.path(), "t.toml", &two, "t");
    for f in ["cracks.csv", "bonds.csv", "history.csv"] {
        assert_eq!(read(&out.join(f)), read(&out2.join(f)), "{f}");
    }
}

/// A lattice of 6 × 6 × 6 touching balls (540 bonds) with scattered strengths: run.json's
/// summary has the mean and deviation asked, within their sampling error (4 standard errors of
/// the mean, 20 % of the deviation: its standard error is 3 %); a group's own deviation applies
/// to its balls' bonds alone.
#[test]
fn scattered_strengths_have_the_mean_and_deviation_asked() {
    let tmp = tempfile::tempdir().unwrap();
    let mut balls = String::new();
    let mut id = 1;
    for k in 0..6 {
        for j in 0..6 {
            for i in 0..6 {
                let p = |n: i32| 0.002 * n as f64;
                balls += &format!(
                    "[[ball]]\nid = {id}\nposition = [{}, {}, {}]\nradius = 0.001\n\
                     density = 2600.0\nfixed = true\n",
                    p(i),
                    p(j),
                    p(k)
                );
                id += 1;
            }
        }
    }
    let scene = PULL.replace("STEPS", "steps = 1").replace(
        "BOND",
        "normal_strength_sd = 3.0e5\nshear_strength_sd = 1.0e5",
    );
    let scene = scene[..scene.find("[[ball]]").unwrap()].to_string() + &balls;
    let summary = |scene: &str, name: &str| {
        let out = run_scene(tmp.path(), &format!("{name}.toml"), scene, name);
        let run: serde_json::Value = serde_json::from_str(&read(&out.join("run.json"))).unwrap();
        run["intact_bond_strengths"].clone()
    };
    let s = summary(&scene, "all");
    assert_eq!(s["bonds"], 540);
    assert_eq!(s["own_parameters"], 540);
    let n = 540f64;
    for (key, mean, sd) in [("normal_strength", 1e6, 3e5), ("shear_strength", 1e6, 1e5)] {
        let (m, d) = (
            s[key]["mean"].as_f64().unwrap(),
            s[key]["sd"].as_f64().unwrap(),
        );
        assert!((m - mean).abs() < 4.0 * sd / n.sqrt(), "{key}: mean {m}");
        assert!((d / sd - 1.0).abs() < 0.2, "{key}: sd {d}");
        assert!(s[key]["min"].as_f64().unwrap() > 0.0);
    }
    // The bottom layer's 60 bonds without scatter: the others keep theirs.
    let layer = "[[group]]\nname = \"base\"\nz = [-0.001, 0.001]\n\
                 bond = { normal_strength_sd = 0.0, shear_strength_sd = 0.0 }\n";
    let s = summary(&format!("{scene}{layer}"), "layer");
    assert_eq!(s["own_parameters"], 540 - 60);
    assert!(s["normal_strength"]["sd"].as_f64().unwrap() > 2e5);
    // Without scatter or groups, no bond has parameters of its own.
    let plain = scene.replace("normal_strength_sd = 3.0e5\nshear_strength_sd = 1.0e5", "");
    let s = summary(&plain, "plain");
    assert_eq!(s["own_parameters"], 0);
    assert_eq!(s["normal_strength"]["sd"], 0.0);
}

#[test]
fn bad_bond_tables_are_named() {
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    let group = |bond: &str| format!("[[group]]\nname = \"g\"\nids = [3, 4]\nbond = {{ {bond} }}");
    for (scene, expect) in [
        (
            pull("", &group("normal_strength = -1.0")),
            "group `g`: invalid value for `bond.normal_strength`: -1.0",
        ),
        (pull("", &group("gap = 1.0")), "unknown field `gap`"),
        (
            pull("", &group("cohesion = 1.0")),
            "key `bond.cohesion` is not allowed here (only with strength = \"pfc5\")",
        ),
        (
            pull("normal_strength_sd = -5.0", ""),
            "invalid value for `bond.normal_strength_sd`: -5.0",
        ),
        (
            pull("cohesion_sd = 5.0", ""),
            "key `bond.cohesion_sd` is not allowed here",
        ),
        (
            pull(
                "",
                "[[group]]\nname = \"g\"\nids = [3]\ndelete = true\nbond = { kn = 1.0 }",
            ),
            "`bond` is given with `delete = true`",
        ),
    ] {
        let err = refused(t, &scene);
        assert!(err.contains(expect), "{expect}: {err}");
    }
    // A group's `bond` needs `[bond]`.
    let unbonded = pull("", &group("kn = 1.0"));
    let start = unbonded.find("[bond]").unwrap();
    let end = unbonded.find("[[ball]]").unwrap();
    let unbonded = format!("{}{}", &unbonded[..start], &unbonded[end..]);
    let err = refused(t, &unbonded);
    assert!(
        err.contains("group `g`: `bond` needs a [bond] table"),
        "{err}"
    );
}
