//! End-to-end tests of `soildem run`: outputs and their headers, scene errors, VTK, resume.

mod common;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_soildem");

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples")
        .join(name)
}

/// The two-ball pull, made fast: pulled at 1 m/s it breaks at step 1000 (δ* = 1 mm).
fn fast_pull(steps: u64) -> String {
    let text = std::fs::read_to_string(example("two_ball_pull.toml")).unwrap();
    let text = text
        .replace("steps = 200000", &format!("steps = {steps}"))
        .replace("velocity = [0.01, 0.0, 0.0]", "velocity = [1.0, 0.0, 0.0]");
    assert!(text.contains(&format!("steps = {steps}")));
    text
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn soildem(args: &[&str], cwd: &Path) -> Output {
    Command::new(BIN)
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("run soildem")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn first_line(p: &Path) -> String {
    read(p).lines().next().unwrap_or_default().to_string()
}

/// Runs a scene expected to fail; returns its stderr.
fn fails(scene_text: &str) -> String {
    let tmp = tempfile::tempdir().unwrap();
    let scene = write(tmp.path(), "bad.toml", scene_text);
    let o = soildem(&["run", scene.to_str().unwrap(), "--out", "o"], tmp.path());
    let err = stderr(&o);
    assert!(
        !o.status.success(),
        "expected failure, got success; stderr: {err}"
    );
    assert!(err.contains("error:"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    err
}

#[test]
fn two_ball_pull_writes_every_file_with_exact_headers() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = write(tmp.path(), "pull.toml", &fast_pull(1500));
    let o = soildem(
        &["run", scene.to_str().unwrap(), "--out", "res"],
        tmp.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let d = tmp.path().join("res");
    let headers = [
        ("history.csv", "step,time,id,x,y,z,vx,vy,vz,wx,wy,wz,fx,fy,fz,mx,my,mz"),
        ("bonds.csv", "step,time,id1,id2,state,fn,fs,mt,mb"),
        ("cracks.csv", "step,time,id1,id2,x,y,z,mode,sigma,tau"),
        (
            "energy.csv",
            "step,time,kinetic,contact_strain,bond_strain,slip,local_damping,dashpot,bond_break,boundary_work,body_work,residual,removed,rolling_strain,rolling_slip",
        ),
        ("walls.csv", "step,time,wall,fx,fy,fz,x,y,z,mx,my,mz,nx,ny,nz,radius,radial_force,vx,vy,vz,wx,wy,wz"),
        ("removed.csv", "step,time,id,x,y,z,vx,vy,vz,energy"),
    ];
    for (name, header) in headers {
        assert_eq!(first_line(&d.join(name)), header, "{name}");
        assert!(
            !d.join(format!("{name}.part")).exists(),
            "{name}.part left behind"
        );
    }
    // Output at step 0, every 100 steps and at the end: 16 output steps, 2 balls.
    let history = read(&d.join("history.csv"));
    assert_eq!(history.lines().count(), 1 + 16 * 2);
    assert!(history.lines().nth(1).unwrap().starts_with("0,0,1,"));
    // One crack, in tension, at step 1000, σ̄ ≈ σ̄c = 1 MPa; ids are ball ids.
    let cracks = read(&d.join("cracks.csv"));
    let rows: Vec<&str> = cracks.lines().skip(1).collect();
    assert_eq!(rows.len(), 1, "{cracks}");
    let f: Vec<&str> = rows[0].split(',').collect();
    assert_eq!(f.len(), 10);
    let step: u64 = f[0].parse().unwrap();
    assert!((999..=1001).contains(&step), "break step {step}");
    assert_eq!((f[2], f[3], f[7]), ("1", "2", "tension"));
    let sigma: f64 = f[8].parse().unwrap();
    assert!((sigma / 1e6 - 1.0).abs() < 2e-3, "sigma {sigma}");
    let bonds = read(&d.join("bonds.csv"));
    assert!(bonds.lines().nth(1).unwrap().starts_with("0,0,1,2,bonded,"));
    assert!(bonds
        .lines()
        .last()
        .unwrap()
        .contains(",1,2,broken_tension,"));
    // run.json: resolved config, version, counts, outputs.
    let run: serde_json::Value = serde_json::from_str(&read(&d.join("run.json"))).unwrap();
    assert_eq!(run["soildem_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(run["steps"], 1500);
    assert_eq!(run["crack_count"], 1);
    assert_eq!(run["timestep"], 1e-6);
    assert_eq!(run["seed"], 1);
    assert!(run["wall_time_s"].as_f64().unwrap() >= 0.0);
    assert!(run.get("critical_timestep").is_some());
    assert_eq!(run["scene"]["simulation"]["max_overlap_ratio"], 0.1);
    assert_eq!(run["scene"]["bond"]["strength"], "pfc4");
    // Defaults the scene left out are written as resolved.
    assert_eq!(run["scene"]["contact"]["dashpot_normal_ratio"], 0.0);
    assert_eq!(run["scene"]["contact"]["dashpot_shear_ratio"], 0.0);
    for b in run["scene"]["ball"].as_array().unwrap() {
        assert_eq!(b["fix_translation"], b["fixed"], "{b}");
        assert_eq!(b["fix_rotation"], b["fixed"], "{b}");
    }
    let skin = run["engine_config"]["skin"]
        .as_f64()
        .expect("skin resolved");
    assert_eq!(run["scene"]["simulation"]["skin"].as_f64(), Some(skin));
    let outputs: Vec<&str> = run["outputs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    for (name, _) in headers {
        assert!(outputs.contains(&name), "{outputs:?}");
    }
    assert!(outputs.contains(&"run.json"));
}

#[test]
fn unknown_key_is_rejected_naming_it() {
    let text = fast_pull(10).replace(
        "local_damping = 0.0",
        "local_damping = 0.0\nlocal_dampnig = 0.1",
    );
    let err = fails(&text);
    assert!(err.contains("local_dampnig"), "{err}");
    assert!(err.contains("bad.toml"), "file name missing: {err}");
    let err = fails(&fast_pull(10).replace("fixed = true", "fixd = true"));
    assert!(err.contains("fixd"), "{err}");
}

#[test]
fn negative_radius_is_rejected_naming_the_ball() {
    let text = fast_pull(10).replacen(
        "position = [0.002, 0.0, 0.0]\nradius = 0.001",
        "position = [0.002, 0.0, 0.0]\nradius = -0.001",
        1,
    );
    assert!(text.contains("radius = -0.001"));
    let err = fails(&text);
    assert!(err.contains("ball 2") && err.contains("radius"), "{err}");
}

#[test]
fn timestep_above_critical_is_rejected() {
    // Ball 2 free: the bond limits the timestep to ~1e-4 s.
    let text = fast_pull(10)
        .replace("timestep = 1.0e-6", "timestep = 1.0e-3")
        .replace(
            "velocity = [1.0, 0.0, 0.0]\nfixed = true",
            "velocity = [1.0, 0.0, 0.0]",
        );
    let err = fails(&text);
    assert!(err.contains("critical timestep"), "{err}");
    // A free ball with contact stiffness only: rejected by the engine's own check.
    let text = "[simulation]\ntimestep = 1.0\nsteps = 10\n[contact]\nconvention = \"contact\"\nkn = 1e5\nks = 5e4\n\
                [[ball]]\nid = 7\nposition = [0, 0, 0]\nradius = 0.001\ndensity = 2600\n";
    let err = fails(text);
    assert!(
        err.contains("critical timestep") && err.contains("ball 7"),
        "{err}"
    );
}

#[test]
fn check_writes_nothing_and_prints_a_full_scene_that_runs_as_the_original() {
    let tmp = tempfile::tempdir().unwrap();
    // A dashpot given by its restitution, a packing file, walls: the bounce with a tiny pack.
    let bounce = read(&example("bounce.toml")).replace("duration = 0.5", "duration = 0.02");
    assert!(bounce.contains("restitution"), "the bounce example gives e");
    let pack = "id,x,y,z,radius\n10,0.02,0.0,0.05,0.004\n11,0.03,0.0,0.08,0.004\n";
    write(tmp.path(), "pack.csv", pack);
    let text = format!("{bounce}\n[packing]\nfile = \"pack.csv\"\ndensity = 2000.0\n");
    let scene = write(tmp.path(), "scene.toml", &text);
    let o = soildem(&["run", "--check", "scene.toml", "--out", "o"], tmp.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        !tmp.path().join("o").exists(),
        "--check wrote its output directory"
    );
    let err = stderr(&o);
    assert!(
        err.contains("checked, not run: 3 balls, 1 walls, 0 bonds") && err.contains("2000 steps"),
        "{err}"
    );
    let full = String::from_utf8(o.stdout).unwrap();
    for key in [
        "skin = ",
        "fix_translation",
        "dashpot_mode",
        "directory = \"o\"",
    ] {
        assert!(full.contains(key), "no `{key}` in:\n{full}");
    }
    assert!(!full.contains("dashpot_normal_ratio"), "{full}");
    write(tmp.path(), "full.toml", &full);
    run_ok(
        &["run", "-q", scene.to_str().unwrap(), "--out", "a"],
        tmp.path(),
    );
    run_ok(&["run", "-q", "full.toml", "--out", "b"], tmp.path());
    for f in ["history.csv", "walls.csv", "energy.csv"] {
        let (a, b) = (
            read(&tmp.path().join("a").join(f)),
            read(&tmp.path().join("b").join(f)),
        );
        assert!(a.lines().count() > 20, "{f}");
        assert_eq!(a, b, "{f} differs between the scene and its --check print");
    }
    // Refused, with `why` in the message, printing and writing nothing.
    let refused = |args: &[&str], why: &str| {
        let o = soildem(args, tmp.path());
        let err = stderr(&o);
        assert!(!o.status.success() && err.contains(why), "{args:?}: {err}");
        assert!(!tmp.path().join("o").exists() && o.stdout.is_empty());
    };
    // The checks of a run: a timestep above the critical one.
    let bad = text.replace("timestep = 1.0e-5", "timestep = 1.0e-3");
    assert_ne!(bad, text);
    write(tmp.path(), "bad.toml", &bad);
    refused(
        &["run", "--check", "bad.toml", "--out", "o"],
        "critical timestep",
    );
    // An output directory that a file is in the way of.
    write(tmp.path(), "afile", "x");
    let afile = ["run", "--check", "scene.toml", "--out", "afile"];
    refused(&afile, "a file of that name");
    // Not together with --resume.
    let resume = ["run", "--check", "scene.toml", "--resume", "x.bin"];
    refused(&resume, "cannot be used with");
}

#[test]
fn a_ball_leaving_the_scene_domain_stops_the_run_naming_it() {
    let text = "[simulation]\ntimestep = 1.0e-6\nsteps = 2000\n\
                domain = { min = [-0.01, -0.01, -0.01], max = [0.01, 0.01, 0.01] }\n\
                [contact]\nconvention = \"contact\"\nkn = 1.0e5\nks = 5.0e4\n\
                [[ball]]\nid = 41\nposition = [0.005, 0.0, 0.0]\nradius = 0.001\ndensity = 2600.0\n\
                velocity = [10.0, 0.0, 0.0]\n";
    let err = fails(text);
    assert!(
        err.contains("ball 41 left the model's domain at step")
            && err.contains("the domain runs from [-0.01, -0.01, -0.01] to [0.01, 0.01, 0.01]")
            && err.contains("partial output left"),
        "{err}"
    );
    let err = fails(&text.replace("max = [0.01, 0.01, 0.01]", "max = [0.01, -0.02, 0.01]"));
    assert!(
        err.contains("simulation.domain") && err.contains("min < max"),
        "{err}"
    );
    let err = fails(&text.replace("max = [", "top = ["));
    assert!(err.contains("unknown field `top`"), "{err}");
}

#[test]
fn output_history_and_bonds_choose_the_rows() {
    let tmp = tempfile::tempdir().unwrap();
    let text = fast_pull(1500).replace(
        "directory = \"out/pull\"",
        "directory = \"o\"\nhistory = [2]\nbonds = false",
    );
    assert!(text.contains("history = [2]"));
    let scene = write(tmp.path(), "pull.toml", &text);
    run_ok(&["run", "-q", scene.to_str().unwrap()], tmp.path());
    let history = read(&tmp.path().join("o/history.csv"));
    let rows: Vec<&str> = history.lines().skip(1).collect();
    // Steps 0, 100, …, 1500: ball 2 alone.
    assert_eq!(rows.len(), 16, "{history}");
    assert!(
        rows.iter().all(|r| r.split(',').nth(2) == Some("2")),
        "{history}"
    );
    let bonds = read(&tmp.path().join("o/bonds.csv"));
    assert_eq!(bonds.lines().count(), 1, "{bonds}");
    // The crack is still recorded.
    assert_eq!(read(&tmp.path().join("o/cracks.csv")).lines().count(), 2);
    let err = fails(&text.replace("history = [2]", "history = [2, 5]"));
    assert!(
        err.contains("`output.history`: ball id 5 is not in the model"),
        "{err}"
    );
    let err = fails(&text.replace("history = [2]", "history = [2, 2]"));
    assert!(err.contains("ball id 2 is listed twice"), "{err}");
    let err = fails(&text.replace("history = [2]", "history = \"some\""));
    assert!(
        err.contains("\"all\", \"none\", a list of ball ids, or the name of a [[group]]"),
        "{err}"
    );
}

#[test]
fn bad_toml_syntax_gives_a_line_number() {
    let text = fast_pull(10).replace("kn = 1.0e5               # N/m", "kn = = 1.0e5");
    let line = text.lines().position(|l| l.starts_with("kn = =")).unwrap() + 1;
    let err = fails(&text);
    assert!(
        err.contains(&format!("line {line}")),
        "expected line {line}: {err}"
    );
}

#[test]
fn scene_level_checks_name_the_key() {
    let err = fails(&fast_pull(10).replace("steps = 10", "steps = 10\nduration = 0.1"));
    assert!(err.contains("duration") && err.contains("steps"), "{err}");
    let err = fails(&fast_pull(10).replace("interval = 100 ", "interval = 0 "));
    assert!(err.contains("output.interval"), "{err}");
    let err = fails(&fast_pull(10).replacen("density = 2600.0", "density = -1.0", 1));
    assert!(err.contains("ball 1") && err.contains("density"), "{err}");
    let err = fails(&fast_pull(10).replace("ks = 5.0e4               # N/m\n", ""));
    assert!(err.contains("contact.ks"), "{err}");
    let err = fails(&fast_pull(10).replace("local_damping = 0.0", "local_damping = 1.5"));
    assert!(err.contains("simulation.local_damping"), "{err}");
    let err = fails(&format!(
        "{}\n[packing]\nfile = \"missing.csv\"\ndensity = 2600.0\n",
        fast_pull(10)
    ));
    assert!(err.contains("missing.csv"), "{err}");
    let err = fails(&fast_pull(10).replace(
        "local_damping = 0.0",
        "local_damping = 0.0\nthreads = 100000000",
    ));
    assert!(
        err.contains("simulation.threads") && err.contains("100000000") && err.contains("1024"),
        "{err}"
    );
}

#[test]
fn non_finite_state_names_ball_and_step_and_keeps_part_files() {
    let text = fast_pull(100).replace(
        "velocity = [1.0, 0.0, 0.0]\nfixed = true",
        "applied_force = [1.0e308, 0.0, 0.0]",
    );
    let tmp = tempfile::tempdir().unwrap();
    let scene = write(tmp.path(), "nan.toml", &text);
    let o = soildem(&["run", scene.to_str().unwrap(), "--out", "o"], tmp.path());
    let err = stderr(&o);
    assert!(!o.status.success());
    assert!(err.contains("ball 2") && err.contains("step"), "{err}");
    let d = tmp.path().join("o");
    assert!(d.join("history.csv.part").exists());
    assert!(!d.join("history.csv").exists());
    assert!(!d.join("run.json").exists());
}

#[test]
fn vtk_files_exist_and_the_pvd_references_them() {
    let tmp = tempfile::tempdir().unwrap();
    let text = fast_pull(250).replace(
        "directory = \"out/pull\"",
        "directory = \"vtkout\"\nvtk = true",
    );
    let scene = write(tmp.path(), "pull.toml", &text);
    let o = soildem(&["run", scene.to_str().unwrap()], tmp.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let d = tmp.path().join("vtkout");
    let pvd = read(&d.join("series.pvd"));
    assert!(pvd.contains("type=\"Collection\""));
    let files: Vec<&str> = pvd
        .split("file=\"")
        .skip(1)
        .map(|s| &s[..s.find('"').unwrap()])
        .collect();
    // Steps 0, 100, 200 and the final 250: balls, bonds and contacts at each.
    assert_eq!(files.len(), 12, "{pvd}");
    for f in &files {
        let text = read(&d.join(f));
        assert!(text.contains("<VTKFile type=\"PolyData\""), "{f}");
    }
    let balls = read(&d.join("vtk/balls_000000250.vtp"));
    for name in ["radius", "velocity", "force", "id"] {
        assert!(balls.contains(&format!("Name=\"{name}\"")), "{name}");
    }
    let bonds = read(&d.join("vtk/bonds_000000250.vtp"));
    assert!(bonds.contains("Name=\"normal_force\"") && bonds.contains("Name=\"state\""));
    // The pulled pair never overlaps: no force chain.
    let chains = read(&d.join("vtk/contacts_000000250.vtp"));
    assert!(chains.contains("NumberOfLines=\"0\""), "{chains}");
    let on_disk = std::fs::read_dir(d.join("vtk")).unwrap().count();
    assert_eq!(on_disk, files.len());
    let run: serde_json::Value = serde_json::from_str(&read(&d.join("run.json"))).unwrap();
    let outputs = run["outputs"].as_array().unwrap();
    assert!(outputs.iter().any(|v| v == "series.pvd"));
    assert!(outputs.iter().any(|v| v == "vtk/balls_000000250.vtp"));
}

#[test]
fn vtk_force_chains_carry_the_contact_forces() {
    // Three fixed balls in a row, 0.1 mm of overlap between 1 and 2, 0.2 mm between 2 and 3, and
    // a pair apart, 4 sliding across 5 at 10 m/s with friction 0.1: F_n = k_n U = 10 N and 20 N;
    // ball 1 50 µm into a small rectangle below it, k_n = 1e5 N/m: 5 N.
    let tmp = tempfile::tempdir().unwrap();
    let text = "[simulation]\ntimestep = 1.0e-6\nsteps = 3\nmax_overlap_ratio = 0.5\n[contact]\nconvention = \"contact\"\nkn = 1.0e5\nks = 5.0e4\nfriction = 0.1\n\
                [[ball]]\nid = 1\nposition = [0.0, 0.0, 0.0]\nradius = 0.001\ndensity = 2600.0\nfixed = true\n\
                [[ball]]\nid = 2\nposition = [0.0019, 0.0, 0.0]\nradius = 0.001\ndensity = 2600.0\nfixed = true\n\
                [[ball]]\nid = 3\nposition = [0.0037, 0.0, 0.0]\nradius = 0.001\ndensity = 2600.0\nfixed = true\n\
                velocity = [0.0, 0.0, 0.0]\nangular_velocity = [0.0, 0.0, 0.0]\n\
                [[ball]]\nid = 4\nposition = [0.0, 0.01, 0.0]\nradius = 0.001\ndensity = 2600.0\nfixed = true\n\
                velocity = [0.0, 0.0, 10.0]\n\
                [[ball]]\nid = 5\nposition = [0.0019, 0.01, 0.0]\nradius = 0.001\ndensity = 2600.0\nfixed = true\n\
                [[wall]]\nid = 7\nkind = \"rectangle\"\ncenter = [0.0, 0.0, -0.00095]\nnormal = [0.0, 0.0, 1.0]\n\
                axis_u = [1.0, 0.0, 0.0]\nhalf_u = 0.0005\nhalf_v = 0.0005\nkn = 1.0e5\nks = 5.0e4\n\
                [output]\ninterval = 1\ndirectory = \"o\"\nvtk = true\n";
    let scene = write(tmp.path(), "chains.toml", text);
    run_ok(&["run", "-q", scene.to_str().unwrap()], tmp.path());
    let chains = read(&tmp.path().join("o/vtk/contacts_000000003.vtp"));
    assert!(chains.contains("NumberOfLines=\"4\""), "{chains}");
    // The values of a named array, as numbers.
    let array = |name: &str| -> Vec<f64> {
        let start = chains.find(&format!("Name=\"{name}\"")).expect(name);
        let body = &chains[start..];
        let body = &body[body.find('>').unwrap() + 1..body.find("</DataArray>").unwrap()];
        body.split_whitespace()
            .map(|v| v.parse().unwrap())
            .collect()
    };
    let (fn_, fs, sliding) = (
        array("normal_force"),
        array("shear_force"),
        array("sliding"),
    );
    let close = |a: f64, b: f64| (a - b).abs() < 1e-6 * b.abs();
    // Contacts in order (1, 2), (2, 3), (4, 5) by ball index, then the wall's.
    assert!(close(fn_[0], 10.0) && close(fn_[1], 20.0), "{fn_:?}");
    // Ball 4 has moved 20 µm across: its overlap is smaller by about dz²/(2d) = 1e-7 m.
    assert!((fn_[2] - 10.0).abs() < 0.02, "{fn_:?}");
    assert!(
        fs[0] == 0.0 && fs[1] == 0.0 && sliding[..2] == [0.0, 0.0],
        "{fs:?} {sliding:?}"
    );
    // k_s·v·Δt = 0.5 N a step: at the Coulomb limit μF_n ≈ 1 N from the second step on.
    assert!(
        close(fs[2], 0.1 * fn_[2]) && sliding[2] == 1.0,
        "{fs:?} {sliding:?}"
    );
    assert_eq!(
        array("connectivity"),
        [0.0, 1.0, 1.0, 2.0, 3.0, 4.0, 0.0, 5.0]
    );
    // The wall's line runs from ball 1's centre to its contact point on the rectangle.
    assert!(
        close(fn_[3], 5.0) && fs[3] == 0.0 && sliding[3] == 0.0,
        "{fn_:?}"
    );
    assert_eq!(array("wall"), [-1.0, -1.0, -1.0, 7.0]);
    let points = array("Points");
    assert_eq!(points.len(), 3 * 6);
    assert!(points[15..]
        .iter()
        .zip([0.0, 0.0, -0.00095])
        .all(|(p, q)| (p - q).abs() < 1e-15));
}

/// A 3 × 3 × 3 cube of bonded balls with a spin, thrown at a plane: contacts, wall contacts and
/// bonds that break, so that a resume has real history to carry.
fn tumbling_cube(steps: u64) -> String {
    let mut s = format!(
        "[simulation]\ntimestep = \"auto\"\nsteps = {steps}\ngravity = [0.0, 0.0, -9.81]\nlocal_damping = 0.1\n\
         [contact]\nconvention = \"contact\"\nkn = 1.0e4\nks = 5.0e3\nfriction = 0.5\nrestitution = 0.6\n\
         [bond]\ngap = 1.0e-5\nkn = 2.0e8\nks = 1.0e8\nnormal_strength = 8.0e3\nshear_strength = 8.0e3\n\
         [[wall]]\nid = 1\nkind = \"plane\"\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.1, 1.0]\nkn = 1.0e4\nks = 5.0e3\nfriction = 0.3\n\
         [output]\ninterval = 500\n"
    );
    let mut id = 0;
    for i in 0..3 {
        for j in 0..3 {
            for k in 0..3 {
                id += 1;
                let (x, y, z) = (
                    i as f64 * 0.002,
                    j as f64 * 0.002,
                    0.0015 + k as f64 * 0.002,
                );
                // Rigid spin about y plus a downward throw.
                let (vx, vz) = (30.0 * (z - 0.0035), -0.5 - 30.0 * (x - 0.002));
                s += &format!(
                    "[[ball]]\nid = {id}\nposition = [{x}, {y}, {z}]\nradius = 0.001\ndensity = 2600.0\n\
                     velocity = [{vx}, 0.0, {vz}]\nangular_velocity = [0.0, 30.0, 0.0]\n"
                );
            }
        }
    }
    s
}

fn last_rows(csv: &str, step: &str) -> Vec<String> {
    csv.lines()
        .filter(|l| l.split(',').next() == Some(step))
        .map(str::to_string)
        .collect()
}

fn run_ok(args: &[&str], cwd: &Path) {
    let o = soildem(args, cwd);
    assert!(o.status.success(), "soildem {args:?}: {}", stderr(&o));
}

fn json(p: &Path) -> serde_json::Value {
    serde_json::from_str(&read(p)).unwrap()
}

#[test]
fn resume_from_checkpoint_is_bit_identical() {
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    let full = write(t, "full.toml", &tumbling_cube(3000));
    let short = write(t, "short.toml", &tumbling_cube(250));
    let mid = write(t, "mid.toml", &tumbling_cube(1700));
    let (full, short, mid) = (
        full.to_str().unwrap(),
        short.to_str().unwrap(),
        mid.to_str().unwrap(),
    );
    run_ok(&["run", full, "--out", "full", "-q"], t);
    // Leg 1 ends at 250 with its last checkpoint at 160, during the impact (bonds breaking).
    run_ok(
        &[
            "run",
            short,
            "--out",
            "leg1",
            "--checkpoint-every",
            "160",
            "-q",
        ],
        t,
    );
    assert_eq!(json(&t.join("leg1/checkpoint.json"))["step"], 160);
    // Leg 2 resumes at 160 on two threads, ends at 1700, checkpoints at 1200 (not an output step).
    run_ok(
        &[
            "run",
            mid,
            "--out",
            "leg2",
            "--resume",
            "leg1/checkpoint.bin",
            "--threads",
            "2",
            "--checkpoint-every",
            "1200",
            "-q",
        ],
        t,
    );
    // Leg 3 resumes at 1200 and runs to the end.
    run_ok(
        &[
            "run",
            full,
            "--out",
            "leg3",
            "--resume",
            "leg2/checkpoint.bin",
            "-q",
        ],
        t,
    );
    let (a, b, c) = (t.join("full"), t.join("leg2"), t.join("leg3"));
    // The resumed CSVs start at the checkpoint's step.
    let h2 = read(&b.join("history.csv"));
    assert!(
        h2.lines().nth(1).unwrap().starts_with("160,"),
        "{}",
        h2.lines().nth(1).unwrap()
    );
    for name in ["history.csv", "bonds.csv", "walls.csv", "energy.csv"] {
        let (x, y, z) = (
            read(&a.join(name)),
            read(&b.join(name)),
            read(&c.join(name)),
        );
        for s in ["500", "1000", "1500"] {
            assert!(!last_rows(&x, s).is_empty(), "{name}: no rows at {s}");
            assert_eq!(
                last_rows(&x, s),
                last_rows(&y, s),
                "{name} at step {s} (leg 2)"
            );
        }
        for s in ["1500", "2000", "2500", "3000"] {
            assert_eq!(
                last_rows(&x, s),
                last_rows(&z, s),
                "{name} at step {s} (leg 3)"
            );
        }
    }
    let cracks_from = |p: &Path, from: u64| -> Vec<String> {
        read(&p.join("cracks.csv"))
            .lines()
            .skip(1)
            .filter(|l| l.split(',').next().unwrap().parse::<u64>().unwrap() >= from)
            .map(str::to_string)
            .collect()
    };
    assert!(
        !cracks_from(&a, 160).is_empty(),
        "the test scene should break bonds after step 160"
    );
    assert_eq!(cracks_from(&a, 160), cracks_from(&b, 0));
    let (ra, rc) = (json(&a.join("run.json")), json(&c.join("run.json")));
    assert_eq!(ra["crack_count"], rc["crack_count"]);
    assert_eq!(ra["final_time"], rc["final_time"]);
    assert_eq!(rc["start_step"], 1200);
    assert_eq!(rc["steps"], 1800);
    // A checkpoint past the scene's end is refused, whether the end is a step count or a duration.
    let before = tumbling_cube(1000);
    let by_time = before.replace("steps = 1000", "duration = 1.0e-6");
    for (name, text, key) in [
        ("steps.toml", before.as_str(), "simulation.steps"),
        ("time.toml", by_time.as_str(), "simulation.duration"),
    ] {
        let scene = write(t, name, text);
        let o = soildem(
            &[
                "run",
                scene.to_str().unwrap(),
                "--out",
                "past",
                "--resume",
                "leg2/checkpoint.bin",
                "-q",
            ],
            t,
        );
        let err = stderr(&o);
        assert!(!o.status.success(), "{name}: resumed past the end");
        assert!(
            err.contains("past the scene's end") && err.contains(key),
            "{err}"
        );
        assert!(!t.join("past/run.json").exists());
    }
}

#[test]
fn resume_rejects_a_file_that_is_not_a_checkpoint() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = write(tmp.path(), "pull.toml", &fast_pull(10));
    let o = soildem(
        &[
            "run",
            scene.to_str().unwrap(),
            "--resume",
            "pull.toml",
            "--out",
            "o",
        ],
        tmp.path(),
    );
    assert!(!o.status.success());
    assert!(stderr(&o).contains("checkpoint"), "{}", stderr(&o));
}

/// Ctrl-C (SIGINT) stops a run at a step boundary: exit status 130, the state saved as a
/// checkpoint, the CSVs left as readable `.part` files (flushed at every output), no run.json; the
/// run resumed from that checkpoint ends exactly as an uninterrupted one.
#[cfg(unix)]
#[test]
fn interrupt_saves_the_state_and_the_resumed_run_ends_as_an_uninterrupted_one() {
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    let scene = write(t, "long.toml", &tumbling_cube(200_000));
    let scene = scene.to_str().unwrap();
    let part = t.join("cut/history.csv.part");
    let o = common::interrupt_when_flushed(&["run", scene, "--out", "cut", "-q"], t, &part);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(130), "{err}");
    assert!(
        err.contains("interrupted at step") && err.contains("--resume"),
        "{err}"
    );
    let d = t.join("cut");
    assert!(!d.join("run.json").exists() && !d.join("history.csv").exists());
    let info = json(&d.join("checkpoint.json"));
    let stop = info["step"].as_u64().unwrap();
    assert!(stop > 0 && stop < 200_000, "stopped at {stop}");
    let rows = read(&part);
    assert!(rows.starts_with("step,time,id,") && rows.ends_with('\n'));
    run_ok(
        &[
            "run",
            scene,
            "--out",
            "rest",
            "--resume",
            "cut/checkpoint.bin",
            "-q",
        ],
        t,
    );
    run_ok(&["run", scene, "--out", "full", "-q"], t);
    for name in ["history.csv", "walls.csv", "energy.csv", "bonds.csv"] {
        let (a, b) = (
            read(&t.join("full").join(name)),
            read(&t.join("rest").join(name)),
        );
        assert_eq!(last_rows(&a, "200000"), last_rows(&b, "200000"), "{name}");
        assert!(!last_rows(&a, "200000").is_empty(), "{name}");
    }
    // Resumed into its own directory, as the message says, the run continues the first leg's
    // `.part` files: they end byte for byte as the uninterrupted run's. A row written after the
    // checkpoint and a torn last line (what a killed run leaves) are cut off first.
    let msg = err.lines().find(|l| l.contains("continue with")).unwrap();
    assert!(
        msg.contains("--out cut --resume cut/checkpoint.bin"),
        "{msg}"
    );
    std::fs::OpenOptions::new()
        .append(true)
        .open(&part)
        .and_then(|mut f| {
            use std::io::Write;
            write!(
                f,
                "{},0,1,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0\n{},0.1,2,0",
                stop + 1,
                stop + 2
            )
        })
        .unwrap();
    run_ok(
        &[
            "run",
            scene,
            "--out",
            "cut",
            "--resume",
            "cut/checkpoint.bin",
            "-q",
        ],
        t,
    );
    for name in [
        "history.csv",
        "walls.csv",
        "energy.csv",
        "bonds.csv",
        "cracks.csv",
    ] {
        assert!(
            read(&t.join("full").join(name)) == read(&d.join(name)),
            "{name} of the run resumed in its own directory"
        );
    }
}
