//! End-to-end checks of `soildem shear`, `soildem triaxial`, `soildem config` and
//! `soildem specimen` on tiny specimens (seconds each).

use std::path::Path;
use std::process::Command;

fn soildem() -> Command {
    Command::new(env!("CARGO_BIN_EXE_soildem"))
}

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("soildem-lab-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write(path: &Path, text: &str) {
    std::fs::write(path, text).unwrap();
}

const TINY_SHEAR: &str = r#"
box_side = 0.05
half_height = 0.012
shear_displacement = 0.002
output_interval = 0.0005
measurement_radius = 0.008
normal_stresses = [50000.0, 80000.0]
[specimen]
radius_min = 0.0025
radius_max = 0.0035
porosity = 0.42
"#;

const TINY_TRIAXIAL: &str = r#"
size = [0.2, 0.2, 0.4]
confining_stresses = [50000.0, 80000.0]
final_axial_strain = 0.01
output_interval = 0.002
[specimen]
radius_min = 0.02
radius_max = 0.026
"#;

fn header(path: &Path) -> String {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .next()
        .unwrap()
        .to_string()
}

#[test]
fn shear_envelope_writes_its_files() {
    let d = tmp("shear");
    let cfg = d.join("tiny.toml");
    write(&cfg, TINY_SHEAR);
    let out = d.join("out");
    let o = soildem()
        .args(["shear", "--quiet", "--threads", "2", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{}{}",
        stdout,
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        stdout.contains("c = ") && stdout.contains("phi = "),
        "{stdout}"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["test"], "direct_shear");
    for (plot, text) in [
        ("shear_curves.svg", "σn = 50.0 kPa"),
        ("shear_dilatancy.svg", "σn = 80.0 kPa"),
        ("shear_envelope.svg", "peak: c = "),
    ] {
        let svg = std::fs::read_to_string(out.join(plot)).unwrap();
        assert!(svg.starts_with("<svg") && svg.contains(text), "{plot}");
    }
    assert_eq!(summary["tests"].as_array().unwrap().len(), 2);
    for key in [
        "normal_stress_pa",
        "peak_shear_stress_pa",
        "residual_shear_stress_pa",
        "cracks",
    ] {
        assert!(summary["tests"][0].get(key).is_some(), "missing {key}");
    }
    for key in ["cohesion_pa", "friction_angle_deg", "r_squared"] {
        assert!(summary[key].is_number(), "missing {key}");
    }
    let h = header(&out.join("sigma_50000Pa/history.csv"));
    assert!(
        h.starts_with("step,shear_displacement,shear_stress,shear_stress_corrected,normal_stress"),
        "{h}"
    );
    assert!(h.contains("sphere1_porosity"), "{h}");
    assert_eq!(
        header(&out.join("sigma_50000Pa/cracks.csv")),
        "step,time,id1,id2,x,y,z,mode,sigma,tau"
    );
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    assert!(run["assumptions"].as_array().is_some_and(|a| !a.is_empty()));
    assert_eq!(run["config"]["box_side"], 0.05);
    // No temporary file is left behind.
    for e in walk(&out) {
        assert!(!e.ends_with(".part"), "left over: {e}");
    }
}

fn walk(dir: &Path) -> Vec<String> {
    let mut v = Vec::new();
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let p = e.path();
        if p.is_dir() {
            v.extend(walk(&p));
        } else {
            v.push(p.display().to_string());
        }
    }
    v
}

#[test]
fn triaxial_envelope_writes_its_files() {
    let d = tmp("triaxial");
    let cfg = d.join("tiny.toml");
    write(&cfg, TINY_TRIAXIAL);
    let out = d.join("out");
    let o = soildem()
        .args(["triaxial", "--quiet", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{}{}",
        stdout,
        String::from_utf8_lossy(&o.stderr)
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["test"], "triaxial");
    for (plot, text) in [
        ("triaxial_curves.svg", "σ3 = 50.0 kPa"),
        ("triaxial_volumetric.svg", "σ3 = 80.0 kPa"),
        ("mohr_circles.svg", "envelope: c = "),
    ] {
        let svg = std::fs::read_to_string(out.join(plot)).unwrap();
        assert!(svg.starts_with("<svg") && svg.contains(text), "{plot}");
    }
    for key in [
        "confining_stress_pa",
        "peak_deviator_pa",
        "e50_pa",
        "poisson_ratio",
        "cracks",
    ] {
        assert!(summary["tests"][0].get(key).is_some(), "missing {key}");
    }
    assert!(summary["cohesion_pa"].is_number() && summary["friction_angle_deg"].is_number());
    let h = header(&out.join("sigma3_50000Pa/history.csv"));
    assert!(
        h.starts_with("step,time,axial_strain,volumetric_strain"),
        "{h}"
    );
}

#[test]
fn config_prints_commented_defaults() {
    for test in ["shear", "triaxial"] {
        let o = soildem().args(["config", test]).output().unwrap();
        assert!(o.status.success());
        let text = String::from_utf8(o.stdout).unwrap();
        assert!(
            text.contains("[N/m]") && text.contains("[Pa/m]"),
            "units are commented"
        );
        assert!(text.contains("normal_strength") && text.contains("radius_multiplier"));
    }
}

/// One class of a graded specimen, as a `[[specimen.gradation]]` table.
fn class(lo: f64, hi: f64, f: f64) -> String {
    format!(
        "[[specimen.gradation]]\nradius_min = {lo:e}\nradius_max = {hi:e}\nvolume_fraction = {f}\n"
    )
}

/// `soildem specimen triaxial --quiet --config CONFIG --out STEM`.
fn make_specimen(config: &Path, stem: &Path) -> std::process::Output {
    soildem()
        .args(["specimen", "triaxial", "--quiet", "--config"])
        .arg(config)
        .arg("--out")
        .arg(stem)
        .output()
        .unwrap()
}

#[test]
fn bad_config_is_rejected_naming_the_key() {
    let d = tmp("bad");
    let f = d.join("bad.toml");
    write(&f, "box_side = 0.05\nshear_speed = 1.0\n");
    let o = soildem()
        .args(["shear", "--quiet", "--config"])
        .arg(&f)
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("shear_speed"), "{err}");
    write(&f, "normal_stresses = [-5.0]\n");
    let o = soildem()
        .args(["shear", "--quiet", "--config"])
        .arg(&f)
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("normal_stresses") && err.contains("-5"),
        "{err}"
    );
    write(&f, "[material.bond]\nkn = -1.0\n");
    let o = soildem()
        .args(["triaxial", "--quiet", "--config"])
        .arg(&f)
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("bond.kn"), "{err}");
    // A graded specimen: a class outside [radius_min, radius_max], shares not adding up to 1, an
    // unknown key in a class.
    let head = "[specimen]\nradius_min = 0.008\nradius_max = 0.026\n";
    for (classes, want) in [
        (
            class(0.008, 0.01, 0.3) + &class(0.02, 0.03, 0.7),
            "specimen.gradation[2].radius_max",
        ),
        (
            class(0.008, 0.01, 0.3) + &class(0.02, 0.026, 0.6),
            "a sum of 1",
        ),
        (
            class(0.008, 0.01, 1.0).replace("volume_fraction", "mass_fraction"),
            "mass_fraction",
        ),
    ] {
        write(&f, &format!("{head}{classes}"));
        let o = make_specimen(&f, &d.join("graded"));
        assert!(!o.status.success());
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            err.contains(want) && !err.contains("panicked"),
            "{want}: {err}"
        );
        assert!(!d.join("graded.json").exists());
    }
}

/// A graded specimen (a small box: about a hundred balls) is made, and its classes' shares of the
/// solid printed and written into its file.
#[test]
fn a_graded_specimen_is_made_and_its_classes_reported() {
    let d = tmp("graded");
    let f = d.join("graded.toml");
    let good = class(0.008, 0.01, 0.3) + &class(0.02, 0.026, 0.7);
    let small = "size = [0.1, 0.1, 0.15]\n[specimen]\nradius_min = 0.008\nradius_max = 0.026\n";
    write(
        &f,
        &format!("{small}min_coordination = 0\nequilibrium_ratio = 0.05\n{good}"),
    );
    let o = make_specimen(&f, &d.join("graded"));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{out} {}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(out.contains(" of the solid"), "{out}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("graded.json")).unwrap()).unwrap();
    let shares: Vec<f64> = json["report"]["gradation"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert_eq!(shares.len(), 2);
    assert!((shares[0] + shares[1] - 1.0).abs() < 1e-12, "{shares:?}");
    // The same classes read off a sieve curve (8–10 mm 30 %, 20–26 mm 70 %, nothing between):
    // the same specimen: the packing byte for byte, the same report.
    let curve = "sieve_curve = [[0.016, 0.0], [0.02, 30.0], [0.04, 30.0], [0.052, 100.0]]\n";
    write(
        &f,
        &format!("{small}min_coordination = 0\nequilibrium_ratio = 0.05\n{curve}"),
    );
    let o = make_specimen(&f, &d.join("sieved"));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let read = |name: &str| std::fs::read(d.join(name)).unwrap();
    assert!(read("graded.csv") == read("sieved.csv"), "packings differ");
    let report = |name: &str| {
        let v: serde_json::Value = serde_json::from_slice(&read(name)).unwrap();
        v["report"].clone()
    };
    assert_eq!(report("graded.json"), report("sieved.json"));
    // Both at once are refused.
    write(&f, &format!("{small}{curve}{good}"));
    let o = make_specimen(&f, &d.join("both"));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("not both"), "{err}");
}

#[test]
fn specimen_file_round_trips_into_a_test() {
    let d = tmp("spec");
    let cfg = d.join("tiny.toml");
    write(&cfg, TINY_SHEAR);
    let stem = d.join("ds");
    let o = soildem()
        .args(["specimen", "shear", "--quiet", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(&stem)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(header(&stem.with_extension("csv")), "id,x,y,z,radius");
    let o = soildem()
        .args(["shear", "--quiet", "--normal-stress", "60000", "--config"])
        .arg(&cfg)
        .arg("--specimen")
        .arg(stem.with_extension("json"))
        .arg("--out")
        .arg(d.join("out"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(d.join("out/sigma_60000Pa/history.csv").is_file());

    // What a specimen file must be: the refusals name the file and the fault.
    let shear_with = |json: &Path| {
        let o = soildem()
            .args(["shear", "--quiet", "--normal-stress", "60000", "--config"])
            .arg(&cfg)
            .arg("--specimen")
            .arg(json)
            .arg("--out")
            .arg(d.join("refused"))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr).into_owned();
        assert!(!o.status.success() && !err.contains("panicked"), "{err}");
        err
    };
    let csv = std::fs::read_to_string(stem.with_extension("csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    // A packing that lost balls no longer matches its report.
    write(
        &stem.with_extension("csv"),
        &(lines[..lines.len() / 2].join("\n") + "\n"),
    );
    let err = shear_with(&stem.with_extension("json"));
    assert!(err.contains("balls") && err.contains("report"), "{err}");
    // A ball outside the box is named.
    let mut moved = lines.clone();
    let first: Vec<&str> = moved[1].split(',').collect();
    let outside = format!("{},5,5,5,{}", first[0], first[4]);
    moved[1] = &outside;
    write(&stem.with_extension("csv"), &(moved.join("\n") + "\n"));
    let err = shear_with(&stem.with_extension("json"));
    assert!(
        err.contains(&format!("ball {}", first[0])) && err.contains("outside"),
        "{err}"
    );
    // The packing given where the report belongs.
    let err = shear_with(&stem.with_extension("csv"));
    assert!(err.contains(".json"), "{err}");
    write(&stem.with_extension("csv"), &csv);
    // A shear specimen is not a triaxial cell.
    let o = soildem()
        .args([
            "triaxial",
            "--quiet",
            "--confining-stress",
            "60000",
            "--specimen",
        ])
        .arg(stem.with_extension("json"))
        .arg("--out")
        .arg(d.join("tx"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success()
            && err.contains("does not fit this test")
            && err.contains("specimen.size")
            && !d.join("tx").exists(),
        "{err} (a refused specimen leaves no output directory)"
    );
    // A specimen made with another grain density is refused, naming both densities.
    let other = d.join("dense.toml");
    write(
        &other,
        &format!("{TINY_SHEAR}\n[material]\ndensity = 2700.0\n"),
    );
    let o = soildem()
        .args(["shear", "--quiet", "--normal-stress", "60000", "--config"])
        .arg(&other)
        .arg("--specimen")
        .arg(stem.with_extension("json"))
        .arg("--out")
        .arg(d.join("dense"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("material.density") && err.contains("2700"),
        "{err}"
    );
    // A directory is not a stem.
    let o = soildem()
        .args(["specimen", "shear", "--quiet", "--out"])
        .arg(format!("{}/", d.display()))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("`--out`") && err.contains("directory"),
        "{err}"
    );
    // A dot in the stem stays in the file names.
    let o = soildem()
        .args(["specimen", "shear", "--quiet", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(d.join("ds.v2"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(d.join("ds.v2.csv").is_file() && d.join("ds.v2.json").is_file());
}

#[test]
fn stress_lists_are_checked_before_any_test_runs() {
    let d = tmp("stresses");
    for args in [
        ["shear", "--normal-stress", "-50000", "80000"],
        ["shear", "--normal-stress", "50000.2", "50000.4"],
        ["triaxial", "--confining-stress", "60000", "60000"],
    ] {
        let o = soildem()
            .args(args)
            .arg("--out")
            .arg(d.join("o"))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(
            err.contains("_stresses") && err.contains("allowed"),
            "{err}"
        );
        assert!(!d.join("o").exists(), "{args:?}: ran before the check");
    }
}
