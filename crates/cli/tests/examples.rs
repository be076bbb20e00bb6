//! Every scene of `examples/` that checks one law runs as written and gives the analytic result its
//! header states (the tools, the wheel, the clumps and the periodic ring: `examples_tools.rs`).

mod common;

use std::collections::HashMap;
use std::path::Path;

use common::examples::{last_wall, num, rows, run, run_with};

#[test]
fn two_ball_pull_breaks_in_tension_at_one_millimetre() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run("two_ball_pull", tmp.path());
    let cracks = rows(&out.join("cracks.csv"));
    assert_eq!(cracks.len(), 1);
    let c = &cracks[0];
    // δ* = σ̄c/k̄n = 1 mm at 10 mm/s: t* = 0.1 s, step 100,000 with Δt = 1 µs.
    assert_eq!(c["mode"], "tension");
    assert!((num(c, "step") - 1e5).abs() <= 2.0, "{c:?}");
    assert!((num(c, "sigma") / 1e6 - 1.0).abs() < 2e-3, "{c:?}");
}

#[test]
fn bounce_rises_to_e_squared_h0_and_the_dashpot_takes_the_drop() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run("bounce", tmp.path());
    let h = rows(&out.join("history.csv"));
    // After the first impact (t1 = 0.1428 s) the centre rises to R + e²h0 = 30 mm (29.5 mm with
    // this timestep: the explicit dashpot lowers e by about 1 %).
    let apex = h
        .iter()
        .filter(|r| num(r, "time") > 0.15)
        .map(|r| num(r, "z"))
        .fold(0.0, f64::max);
    assert!((apex - 0.0295).abs() < 3e-4, "apex {apex} m");
    let e = rows(&out.join("energy.csv")).pop().unwrap();
    // At rest: the body work m·g·h0 = 1.335e-3 J all in the dashpot, the residual first order in
    // Δt (0.6 % here).
    assert!(num(&e, "kinetic") < 1e-12 && (num(&e, "body_work") / 1.335e-3 - 1.0).abs() < 2e-3);
    assert!(
        num(&e, "residual").abs() < 0.01 * num(&e, "body_work"),
        "{e:?}"
    );
}

#[test]
fn hertz_bounce_keeps_one_restitution_for_every_impact() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run("hertz_bounce", tmp.path());
    let h = rows(&out.join("history.csv"));
    let apex = |t0: f64, t1: f64| {
        h.iter()
            .filter(|r| (t0..t1).contains(&num(r, "time")))
            .map(|r| num(r, "z"))
            .fold(0.0, f64::max)
    };
    // R + e²h0 = 30 mm after the first impact (1.4 m/s), R + e⁴h0 = 11.25 mm after the second
    // (0.7 m/s): Tsuji's dashpot keeps e at both speeds (measured 29.85 and 11.13 mm).
    let (first, second) = (apex(0.15, 0.28), apex(0.29, 0.35));
    assert!((first - 0.030).abs() < 2e-4, "first apex {first} m");
    assert!((second - 0.01125).abs() < 2e-4, "second apex {second} m");
    let e = rows(&out.join("energy.csv")).pop().unwrap();
    assert!(
        num(&e, "residual").abs() < 1e-3 * num(&e, "body_work"),
        "{e:?}"
    );
}

#[test]
fn cantilever_sags_as_the_beam_of_point_loads() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run("cantilever", tmp.path());
    let tip = rows(&out.join("history.csv"))
        .into_iter()
        .rfind(|r| r["id"] == "10")
        .unwrap();
    // 945 P a³/(EI) + 45 P/(k̄s Ā) = 0.1028 + 0.0006 mm.
    let z = num(&tip, "z");
    assert!((z / -1.034e-4 - 1.0).abs() < 0.01, "tip z {z} m");
}

#[test]
fn bonded_column_shortens_as_its_springs_in_series() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run("bonded_column", tmp.path());
    let history = rows(&out.join("history.csv"));
    // The group "load" alone: ball 10.
    assert!(history.iter().all(|r| r["id"] == "10"), "{history:?}");
    let top = history.last().unwrap();
    // 9 F/(k_n + k̄n Ā) = 9 · 0.02 / 41,415.93 N/m.
    let k = 1e4 + 1e10 * std::f64::consts::PI * 1e-6;
    let shortening = 0.018 - num(top, "z");
    assert!(
        (shortening / (9.0 * 0.02 / k) - 1.0).abs() < 1e-6,
        "shortening {shortening} m"
    );
    assert!((num(top, "fz") / 0.02 - 1.0).abs() < 1e-6, "{top:?}");
    // The base held where the packing put it; the balls in between moved.
    let packing = std::fs::read_to_string(out.join("packing.csv")).unwrap();
    let z: Vec<f64> = packing
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(3).unwrap().parse().unwrap())
        .collect();
    assert_eq!(z[0], 0.0);
    assert!(z[4] < 0.008 - 1e-6, "{z:?}");
}

#[test]
fn settle_box_rests_its_whole_weight_on_the_floor() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run("settle_box", tmp.path());
    // −N m g = −324 · 8.7127e-5 kg · 9.81 m/s² = −0.2769 N, to 4 digits; side walls frictionless.
    let floor = num(&last_wall(&out, "1"), "fz");
    assert!((floor / -0.27693 - 1.0).abs() < 1e-3, "floor fz {floor} N");
    assert!(num(&last_wall(&out, "2"), "fz").abs() < 1e-9);
    let e = rows(&out.join("energy.csv")).pop().unwrap();
    // The kinetic energy practically gone (2.2e-6 of the body work), the balance closed (2.7e-3).
    assert!(num(&e, "kinetic") < 1e-5 * num(&e, "body_work"), "{e:?}");
    assert!(
        num(&e, "residual").abs() < 5e-3 * num(&e, "body_work"),
        "{e:?}"
    );
}

#[test]
fn staged_press_holds_its_stress_then_rests_on_the_floor() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run("staged_press", tmp.path());
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    let starts: Vec<u64> = run["stages"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["start_step"].as_u64().unwrap())
        .collect();
    assert_eq!(starts, [0, 14000, 37000]);
    assert!(run["bonds"].as_u64().unwrap() > 300, "{}", run["bonds"]);
    let walls = rows(&out.join("walls.csv"));
    let at = |step: &str, id: &str| {
        let r = walls
            .iter()
            .find(|r| r["step"] == step && r["wall"] == id)
            .unwrap();
        num(r, "fz")
    };
    // The end of stage 2: σA = 1.394 N on the platen, the floor carries it plus the weight.
    assert!((at("37000", "6") / 1.39392 - 1.0).abs() < 1e-3);
    assert!((at("37000", "1") / -1.6708 - 1.0).abs() < 2e-3);
    // The end: the platen lifted clear, the floor carries the weight alone (−0.2769 N).
    assert_eq!(at("47000", "6"), 0.0);
    assert!((at("47000", "1") / -0.27693 - 1.0).abs() < 2e-3);
}

#[test]
fn servo_platen_holds_its_stress() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run("servo_platen", tmp.path());
    // σA = 2 kPa · 6.9696e-4 m² = 1.394 N on the platen; the floor carries it plus the weight.
    let platen = num(&last_wall(&out, "6"), "fz");
    let floor = num(&last_wall(&out, "1"), "fz");
    assert!(
        (platen / 1.39392 - 1.0).abs() < 1e-3,
        "platen fz {platen} N"
    );
    assert!((floor / -1.6708 - 1.0).abs() < 2e-3, "floor fz {floor} N");
}

#[test]
fn trimmed_bed_keeps_the_balls_below_the_cut_and_bonds_above_the_base() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run("trimmed_bed", tmp.path());
    let packing = rows(&out.join("packing.csv"));
    let n = packing.len();
    assert!(n > 100 && n < 324, "{n} balls left of 324");
    assert!(packing.iter().all(|b| num(b, "z") < 0.02));
    // The floor carries the weight of the balls left (frictionless side walls).
    let weight = n as f64 * 2600.0 * 4.0 / 3.0 * std::f64::consts::PI * 0.002f64.powi(3) * 9.81;
    let floor = num(&last_wall(&out, "1"), "fz");
    assert!(
        (floor / -weight - 1.0).abs() < 1e-3,
        "floor {floor} N vs {weight} N"
    );
    // Bonds among the balls above the bottom layer only.
    let base: std::collections::HashSet<&str> = packing
        .iter()
        .filter(|b| num(b, "z") < 0.003)
        .map(|b| b["id"].as_str())
        .collect();
    assert_eq!(base.len(), 36);
    let bonds = rows(&out.join("bonds.csv"));
    let last: Vec<_> = bonds.iter().filter(|r| r["step"] == "23000").collect();
    assert!(last.len() > 200, "{} bonds", last.len());
    assert!(last
        .iter()
        .all(|r| !base.contains(r["id1"].as_str()) && !base.contains(r["id2"].as_str())));
    let energy = rows(&out.join("energy.csv"));
    assert!(num(energy.last().unwrap(), "removed") > 0.0);
}

#[test]
fn layered_bin_cracks_the_topsoil_and_keeps_the_pan() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run_with("layered_bin", tmp.path(), "one", &["--threads", "1"]);
    let cracks = rows(&out.join("cracks.csv"));
    assert!(cracks.len() > 10, "{} cracks", cracks.len());
    // Each bond broke at a stress at least its strength; every one at the topsoil's, far below
    // the pan's 500 kPa (draws of 5 ± 1.5 kPa: 20 kPa is ten deviations up).
    for c in &cracks {
        let at = num(
            c,
            if c["mode"] == "tension" {
                "sigma"
            } else {
                "tau"
            },
        );
        assert!(at > 0.0 && at < 2.0e4, "a crack at {at} Pa: {c:?}");
    }
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    let s = &run["intact_bond_strengths"];
    assert_eq!(s["normal_strength"]["max"], 5.0e5, "the pan's bonds: {s}");
    let (min, mean) = (
        s["normal_strength"]["min"].as_f64().unwrap(),
        s["normal_strength"]["mean"].as_f64().unwrap(),
    );
    assert!(min < 5.0e3 && min > 0.0 && mean > 5.0e3, "{s}");
    assert!(s["own_parameters"].as_u64().unwrap() > 100, "{s}");
    // The same files on two threads.
    let two = run_with("layered_bin", tmp.path(), "two", &["--threads", "2"]);
    for f in ["cracks.csv", "bonds.csv", "history.csv", "packing.csv"] {
        let read = |d: &Path| std::fs::read_to_string(d.join(f)).unwrap();
        assert!(read(&out) == read(&two), "{f} differs on two threads");
    }
}

#[test]
fn tilt_table_lets_the_ball_slide_at_the_friction_angle() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run("tilt_table", tmp.path());
    let (mu, rate, dt_out) = (0.3f64, 0.05, 0.05);
    // The tangential / normal force of the ball on the table, and the table's tilt.
    let ratio_and_tilt = |r: &HashMap<String, String>| {
        let f = [num(r, "fx"), num(r, "fy"), num(r, "fz")];
        let n = [num(r, "nx"), num(r, "ny"), num(r, "nz")];
        let fn_: f64 = f.iter().zip(&n).map(|(a, b)| a * b).sum();
        let ft: f64 = f
            .iter()
            .zip(&n)
            .map(|(a, b)| (a - fn_ * b).powi(2))
            .sum::<f64>()
            .sqrt();
        (ft / fn_.abs(), n[2].acos())
    };
    let walls = rows(&out.join("walls.csv"));
    let stats: Vec<(f64, f64, f64)> = walls
        .iter()
        .filter(|r| num(r, "fz") != 0.0)
        .map(|r| {
            let (q, tilt) = ratio_and_tilt(r);
            (num(r, "time"), q, tilt)
        })
        .collect();
    let highest = stats.iter().map(|s| s.1).fold(0.0, f64::max);
    // The Coulomb limit: measured 0.3 to 3e-15.
    assert!((highest - mu).abs() < 1e-12, "largest F_t/F_n {highest}");
    let (t, _, tilt) = *stats
        .iter()
        .find(|s| s.1 >= mu * (1.0 - 1e-9))
        .expect("the ball never slides");
    // Sticking while tan θ < μ: the ratio follows tan θ before that (measured to 1.4e-4 from
    // 0.5 s on: the ball's small oscillation on the shear spring).
    for s in stats.iter().filter(|s| s.0 > 0.5 && s.0 < t - 0.5) {
        assert!((s.1 - s.2.tan()).abs() < 5e-4, "{s:?}");
    }
    // Measured: 16.759° (atan μ = 16.699°, the output interval 0.143°).
    assert!(
        tilt >= mu.atan() - 1e-4 && tilt <= mu.atan() + rate * dt_out + 1e-4,
        "slides at {}°",
        tilt.to_degrees()
    );
    assert!((tilt - rate * t).abs() < 1e-9, "tilt {tilt} at t {t}");
    let ball = rows(&out.join("history.csv"));
    let y = num(ball.last().unwrap(), "y");
    assert!(y < -0.02, "the ball did not slide down: y = {y}");
}

#[test]
fn drum_carries_the_ball_to_the_friction_angle() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run("drum", tmp.path());
    let (mu, rc, g) = (0.3f64, 0.1, 9.81);
    let ball = rows(&out.join("history.csv"));
    let last = ball.last().unwrap();
    let theta = num(last, "y").atan2(-num(last, "z"));
    // Measured: 1.3e-9 rad off atan μ.
    assert!((theta - mu.atan()).abs() < 1e-7, "θ = {theta}");
    let w = last_wall(&out, "1");
    let m = 2600.0 * 4.0 / 3.0 * std::f64::consts::PI * 1e-6;
    assert!((num(&w, "fz") + m * g).abs() < 1e-7 * m * g, "{w:?}");
    let torque = -m * g * rc * mu.atan().sin();
    assert!((num(&w, "mx") / torque - 1.0).abs() < 1e-6, "{w:?}");
    // The drum's axis in the normal's columns; drawn as 32 quads.
    assert_eq!(
        (num(&w, "nx"), num(&w, "ny"), num(&w, "nz")),
        (1.0, 0.0, 0.0)
    );
    let vtk = std::fs::read_to_string(out.join("vtk/walls_000160000.vtp")).unwrap();
    assert!(vtk.contains("NumberOfPolys=\"32\""), "{}", &vtk[..300]);
}

#[test]
fn rolling_stop_halts_the_ball_on_the_rolling_friction_strip_only() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run("rolling_stop", tmp.path());
    let (mu_r, g, v0, r, kn, ks) = (0.05f64, 9.81, 0.1, 0.01f64, 1e5, 5e3);
    let m = 2600.0 * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    let (i, d) = (0.4 * m * r * r, r - m * g / kn);
    let a = mu_r * r * m * g / (m * d + i / d);
    let history = rows(&out.join("history.csv"));
    let t_end = num(history.last().unwrap(), "time");
    let last = |id: &str| {
        history
            .iter()
            .rfind(|row| row["id"] == id && num(row, "time") == t_end)
            .unwrap()
            .clone()
    };
    let (b1, b2) = (last("1"), last("2"));
    // Measured: 14.2673 mm against v₀²/2a = 14.2705 mm (2e-4, the spring's give and the lever).
    let x_stop = v0 * v0 / (2.0 * a);
    assert!((num(&b1, "x") / x_stop - 1.0).abs() < 1e-3, "{b1:?}");
    // At rest but for the undamped rocking on its springs, (μ_r R F_n/k_r)·R·ω ≈ 6e-4 m/s.
    assert!(num(&b1, "vx").abs() < 1e-2 * v0, "{b1:?}");
    // Without rolling friction: rolling on at v₀, 40 mm at 0.4 s.
    assert!((num(&b2, "vx") - v0).abs() < 1e-6 && (num(&b2, "x") - v0 * t_end).abs() < 1e-6);
    let e = rows(&out.join("energy.csv"));
    let e = e.last().unwrap();
    let ke = 0.5 * m * v0 * v0 + 0.5 * i * (v0 / d).powi(2);
    let (slip, strain) = (num(e, "rolling_slip"), num(e, "rolling_strain"));
    // The ball's kinetic energy went into rolling slip, but for what its spring still holds and
    // its rocking (measured: 7.6238e-5 of 7.6303e-5 J).
    assert!(slip < ke && slip > 0.99 * ke, "{slip} of {ke}");
    assert!(strain > 0.0 && strain < 0.5 * (mu_r * r * m * g).powi(2) / (ks * r * r) * 1.01);
    assert!(num(e, "residual").abs() < 1e-6 * ke, "{e:?}");
}

#[test]
fn cylinder_cell_holds_its_confinement_and_the_floor_carries_the_rest() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run("cylinder_cell", tmp.path());
    let ids: std::collections::HashSet<String> = rows(&out.join("history.csv"))
        .into_iter()
        .map(|r| r["id"].clone())
        .collect();
    assert_eq!(ids.len(), 144, "the balls left after the cut");
    let m = 2600.0 * 4.0 / 3.0 * std::f64::consts::PI * 0.002f64.powi(3);
    let weight = 144.0 * m * 9.81;
    let (floor, tube, platen) = (
        last_wall(&out, "1"),
        last_wall(&out, "2"),
        last_wall(&out, "3"),
    );
    // Measured: the platen at 0.5 N to 1e-13, the floor at −(0.5 N + the weight) to 1e-5, the
    // confining stress at 500 Pa to 1e-12.
    assert!((num(&platen, "fz") - 0.5).abs() < 1e-6, "{platen:?}");
    assert!(
        (num(&floor, "fz") + 0.5 + weight).abs() < 1e-3 * weight,
        "{floor:?}"
    );
    let r = num(&tube, "radius");
    let sigma = num(&tube, "radial_force") / (2.0 * std::f64::consts::PI * r * 0.05);
    assert!((sigma - 500.0).abs() < 1e-6 * 500.0, "{tube:?}");
    assert!(
        r < 0.0132 && r > 0.009,
        "the cell closed onto the pack: {r}"
    );
    assert!(
        num(&tube, "fz").abs() < 1e-12,
        "a frictionless cell carries no weight"
    );
}

#[test]
fn dead_weight_rests_the_plate_on_its_weight_then_on_its_load() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run("dead_weight", tmp.path());
    let walls = rows(&out.join("walls.csv"));
    let at = |step: &str, id: &str, k: &str| {
        let r = walls
            .iter()
            .find(|r| r["step"] == step && r["wall"] == id)
            .unwrap();
        num(r, k)
    };
    // Held up while the pack settles.
    assert_eq!(at("14000", "6", "z"), 0.04);
    // The end of stage 2: the plate's weight, and the floor carries it and the balls'.
    let weight = 0.05 * 9.81;
    assert!((at("44000", "6", "fz") / weight - 1.0).abs() < 1e-3);
    assert!((at("44000", "1", "fz") / -(weight + 0.27693) - 1.0).abs() < 5e-3);
    // The end: the 1 N weight on as well; the plate lower.
    assert!((at("64000", "6", "fz") / (weight + 1.0) - 1.0).abs() < 1e-6);
    assert!((at("64000", "1", "fz") / -(weight + 1.27693) - 1.0).abs() < 1e-3);
    assert!(at("64000", "6", "z") < at("44000", "6", "z"));
    let e = rows(&out.join("energy.csv"));
    let last = e.last().unwrap();
    assert!(num(last, "residual").abs() < 2e-3 * num(last, "body_work"));
}

#[test]
fn generated_box_places_its_balls_to_the_porosity_and_settles_them() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run("generated_box", tmp.path());
    let packing = rows(&out.join("packing.csv"));
    let radius: HashMap<String, f64> = packing
        .iter()
        .map(|r| (r["id"].clone(), num(r, "radius")))
        .collect();
    let ball = |r: f64| 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    // The solid volume asked, (1 − 0.75) of the 26.4 × 26.4 × 50 mm box, to within half a ball.
    let solid: f64 = radius.values().map(|&r| ball(r)).sum();
    let target = 0.25 * 0.0264 * 0.0264 * 0.05;
    eprintln!(
        "{} balls, solid {solid:e} m³ for {target:e} m³",
        radius.len()
    );
    assert!(radius.len() > 200);
    assert!((solid - target).abs() <= 0.5 * ball(0.0025), "{solid}");
    // At the start: every ball whole inside the box and clear of the others.
    let start: Vec<_> = rows(&out.join("history.csv"))
        .into_iter()
        .filter(|r| r["step"] == "0")
        .collect();
    assert_eq!(start.len(), radius.len());
    let at = |r: &HashMap<String, String>| [num(r, "x"), num(r, "y"), num(r, "z")];
    for (i, a) in start.iter().enumerate() {
        let (p, ra) = (at(a), radius[&a["id"]]);
        let top = [0.0264, 0.0264, 0.05];
        assert!((0..3).all(|k| p[k] >= ra && p[k] <= top[k] - ra), "{a:?}");
        for b in &start[..i] {
            let q = at(b);
            let d = ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt();
            assert!(d >= ra + radius[&b["id"]], "{} {}", a["id"], b["id"]);
        }
    }
    // At rest on the floor, the frictionless sides carrying nothing: fz(1) = −Σ m g.
    let weight: f64 = radius.values().map(|&r| 2600.0 * ball(r) * 9.81).sum();
    let floor = last_wall(&out, "1");
    assert!(
        (num(&floor, "fz") / -weight - 1.0).abs() < 1e-6,
        "{floor:?}"
    );
    let e = rows(&out.join("energy.csv")).pop().unwrap();
    assert!(num(&e, "kinetic") < 1e-12, "{e:?}");
    assert!(
        num(&e, "residual").abs() < 1e-2 * num(&e, "body_work"),
        "{e:?}"
    );
}

#[test]
fn grown_box_grows_a_generated_pack_to_its_porosity() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run("grown_box", tmp.path());
    let packing = rows(&out.join("packing.csv"));
    let ball = |r: f64| 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    let solid: f64 = packing.iter().map(|r| ball(num(r, "radius"))).sum();
    let volume = 0.0264 * 0.0264 * 0.05;
    // Five stages of × 1.0601 on every radius: the generated solid volume (0.25 V to within half
    // a ball) times 1.0601¹⁵; the masses follow.
    let grown = 1.0601f64.powi(15);
    eprintln!(
        "{} balls, solid fraction {:.4}",
        packing.len(),
        solid / volume
    );
    assert!(
        (solid / grown - 0.25 * volume).abs() <= 0.5 * ball(0.0025),
        "{solid}"
    );
    assert!(packing
        .iter()
        .all(|r| num(r, "radius") <= 0.0025 * grown * (1.0 + 1e-12)));
    let weight: f64 = packing
        .iter()
        .map(|r| 2600.0 * ball(num(r, "radius")) * 9.81)
        .sum();
    let wall = |id: &str, k: &str| num(&last_wall(&out, id), k);
    assert!(wall("2", "fx") < -1.0, "the grown pack presses the walls");
    assert!((wall("2", "fx") + wall("3", "fx")).abs() < 1e-4 * wall("3", "fx"));
    let carried = -wall("1", "fz") - wall("6", "fz");
    assert!(
        (carried / weight - 1.0).abs() < 0.01,
        "{carried} against {weight}"
    );
}
