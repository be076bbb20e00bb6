//! The scenes of `examples/` with a tool, a wheel, clumps or a periodic cell run as written and
//! give the results their headers state.

mod common;

use std::collections::HashMap;

use common::examples::{last_wall, num, rows, run, run_json, run_with, stage_start, step};

#[test]
fn tine_cuts_the_bonded_bed_and_the_bed_s_walls_take_its_draft() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run("tine", tmp.path());
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    let pull = run["stages"].as_array().unwrap()[3]["start_step"]
        .as_u64()
        .unwrap();
    let walls = rows(&out.join("walls.csv"));
    let tine: Vec<_> = walls.iter().filter(|r| r["wall"] == "7").collect();
    let steps: Vec<u64> = tine.iter().map(|r| r["step"].parse().unwrap()).collect();
    // One row a step for the whole mesh.
    let mut unique = steps.clone();
    unique.dedup();
    assert_eq!(unique, steps);
    // Untouched until it reaches the bed.
    assert_eq!((num(tine[0], "fx"), num(tine[0], "fz")), (0.0, 0.0));
    // Over the pull the pivot moves with the velocity, exactly.
    let during: Vec<_> = tine
        .iter()
        .filter(|r| r["step"].parse::<u64>().unwrap() >= pull)
        .collect();
    let (a, b) = (during[0], during[during.len() - 1]);
    let dx = num(b, "x") - num(a, "x");
    // (Within one step's travel: a step whose automatic timestep changes at its neighbour
    // rebuild moves the walls by the old Δt, before the rebuild, and the clock by the new one; the
    // differences add up to the change of Δt from the first row to the last.)
    let vt = 0.05 * (num(b, "time") - num(a, "time"));
    assert!((dx - vt).abs() < 0.05 * 2e-5, "{dx} {vt}");
    assert_eq!(num(b, "z"), num(a, "z"));
    // Its second half: the draft (−fx), and the x forces of all the walls.
    let half = &during[during.len() / 2..];
    let draft = -half.iter().map(|r| num(r, "fx")).sum::<f64>() / half.len() as f64;
    let total = half
        .iter()
        .map(|r| {
            walls
                .iter()
                .filter(|w| w["step"] == r["step"])
                .map(|w| num(w, "fx"))
                .sum::<f64>()
        })
        .sum::<f64>()
        / half.len() as f64;
    eprintln!("tine: mean draft {draft:.4} N, the walls' x forces summed {total:.4} N");
    assert!(draft > 0.2, "{draft}");
    assert!(total.abs() < 0.25 * draft, "{total} {draft}");
    // Bonds break as it cuts.
    let cracks = rows(&out.join("cracks.csv"));
    assert!(cracks
        .iter()
        .any(|c| c["step"].parse::<u64>().unwrap() >= pull));
}

/// The tine under one servo for its twelve facets: it holds 1 N on the bed's surface, then, towed,
/// sinks as it cuts the bonds under it, the servo keeping the load on average below its target
/// (at its speed limit while the bed gives way); its x follows the towing velocity; the energy
/// balance closes.
#[test]
fn loaded_tine_holds_its_load_and_finds_its_depth_as_it_is_towed() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run("loaded_tine", tmp.path());
    let run = run_json(&out);
    let pull = stage_start(&run, "pull");
    let walls = rows(&out.join("walls.csv"));
    let tine: Vec<_> = walls.iter().filter(|r| r["wall"] == "7").collect();
    // The last row of "press": the servo's target, held on the surface.
    let pressed = tine.iter().rfind(|r| step(r) <= pull).unwrap();
    assert!((num(pressed, "fz") - 1.0).abs() < 1e-3, "{pressed:?}");
    let during: Vec<_> = tine.iter().filter(|r| step(r) > pull).collect();
    let (a, b) = (during[0], during[during.len() - 1]);
    let fz = during.iter().map(|r| num(r, "fz")).sum::<f64>() / during.len() as f64;
    let draft = -during.iter().map(|r| num(r, "fx")).sum::<f64>() / during.len() as f64;
    let sank = num(pressed, "z") - num(b, "z");
    eprintln!(
        "loaded tine: pressed to fz = {:.6} N at z = {:.5} m; over the pull mean fz {fz:.4} N, \
         mean draft {draft:.4} N, sank {sank:.5} m",
        num(pressed, "fz"),
        num(pressed, "z")
    );
    assert!(fz > 0.5 && fz < 1.1, "{fz}");
    assert!(sank > 5e-3, "{sank}");
    assert!(draft > 0.0, "{draft}");
    // x as towed (within one step's travel, as for the tine at a set depth).
    let vt = 0.05 * (num(b, "time") - num(a, "time"));
    assert!((num(b, "x") - num(a, "x") - vt).abs() < 0.05 * 2e-5);
    let cracks = rows(&out.join("cracks.csv"));
    assert!(cracks.iter().any(|c| step(c) > pull));
    let e = rows(&out.join("energy.csv"));
    let last = e.last().unwrap();
    assert!(num(last, "residual").abs() < 2e-3 * num(last, "boundary_work"));
}

#[test]
fn wheel_rests_on_its_weight_and_works_the_bed_as_it_is_driven() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run("wheel", tmp.path());
    let run = run_json(&out);
    let start = |name: &str| stage_start(&run, name);
    let (lower, drive) = (start("lower"), start("drive"));
    let walls = rows(&out.join("walls.csv"));
    let wheel: Vec<_> = walls.iter().filter(|r| r["wall"] == "7").collect();
    // One row a record for the 288 facets; untouched while it hovers, held up by its own load.
    assert_eq!(run["wall_facets"].as_u64(), Some(5 + 288));
    for r in wheel.iter().filter(|r| step(r) < lower) {
        assert_eq!((num(r, "fz"), num(r, "z")), (0.0, 0.045), "{r:?}");
    }
    let during: Vec<_> = wheel.iter().filter(|r| step(r) >= drive).collect();
    let (a, b) = (during[0], during[during.len() - 1]);
    // x follows the prescribed 25 mm/s (within one step's travel, as for the tine), z is free.
    let dx = num(b, "x") - num(a, "x");
    let vt = 0.025 * (num(b, "time") - num(a, "time"));
    assert!((dx - vt).abs() < 0.025 * 2e-5, "{dx} {vt}");
    assert_ne!(num(b, "z"), num(a, "z"));
    // Over the drive the bed carries the wheel's weight on average: the mean fz is m g.
    let mean = |k: &str| during.iter().map(|r| num(r, k)).sum::<f64>() / during.len() as f64;
    let weight = 0.06 * 9.81;
    eprintln!(
        "wheel: drive mean fz {:.4} N (weight {weight:.4} N), fx {:.4} N, my {:.3e} N·m; sinkage z {:.5} -> {:.5} m",
        mean("fz"),
        mean("fx"),
        mean("my"),
        num(a, "z"),
        num(b, "z")
    );
    assert!((mean("fz") - weight).abs() < 0.1 * weight, "{}", mean("fz"));
    // The prescribed motion works the bed (boundary work), and the balance closes.
    let energy = rows(&out.join("energy.csv"));
    let at = |s: u64| energy.iter().find(|r| step(r) >= s).unwrap();
    let end = energy.last().unwrap();
    let work = num(end, "boundary_work") - num(at(drive), "boundary_work");
    eprintln!(
        "wheel: boundary work over the drive {work:.4e} J; residual {:.3e} J of {:.3e} J put in",
        num(end, "residual"),
        num(end, "boundary_work") + num(end, "body_work")
    );
    assert!(work > 0.0, "{work}");
    assert!(
        num(end, "residual").abs() < 0.02 * (num(end, "boundary_work") + num(end, "body_work")),
        "{end:?}"
    );
    // Bonds break under the lugs.
    let cracks = rows(&out.join("cracks.csv"));
    assert!(cracks.iter().any(|c| step(c) >= drive));
}

#[test]
fn towed_wheel_takes_no_moment_and_the_driven_one_balances_its_torque() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run("towed_wheel", tmp.path());
    let run = run_json(&out);
    let start = |name: &str| stage_start(&run, name);
    let (tow, drive) = (start("tow"), start("drive"));
    let walls = rows(&out.join("walls.csv"));
    let wheel: Vec<_> = walls.iter().filter(|r| r["wall"] == "7").collect();
    // Each stage's last three quarters: the means of a column.
    let mean = |from: u64, to: u64, k: &str| {
        let rows: Vec<_> = wheel
            .iter()
            .filter(|r| (from..to).contains(&step(r)))
            .collect();
        let rows = &rows[rows.len() / 4..];
        rows.iter().map(|r| num(r, k)).sum::<f64>() / rows.len() as f64
    };
    let torque = 1.5e-3;
    let (my_tow, my_drive) = (mean(tow, drive, "my"), mean(drive, u64::MAX, "my"));
    let (wy_tow, wy_drive) = (mean(tow, drive, "wy"), mean(drive, u64::MAX, "wy"));
    let (fx_tow, fx_drive) = (mean(tow, drive, "fx"), mean(drive, u64::MAX, "fx"));
    let slip = |w: f64| 1.0 - 0.025 / (w * 0.008);
    eprintln!(
        "towed wheel: my {my_tow:.3e} N·m, wy {wy_tow:.3} rad/s (slip {:.3}), fx {fx_tow:.4} N; driven by {torque:.1e} N·m: my {my_drive:.3e}, wy {wy_drive:.3} (slip {:.3}), fx {fx_drive:.4} N",
        slip(wy_tow),
        slip(wy_drive)
    );
    // Towed: no net moment, and it rolls forward.
    assert!(my_tow.abs() < 0.1 * torque, "{my_tow}");
    assert!(wy_tow > 0.0, "{wy_tow}");
    // Driven: the soil's moment balances the torque; it turns faster and pulls harder.
    assert!((my_drive + torque).abs() < 0.3 * torque, "{my_drive}");
    assert!(wy_drive > wy_tow && fx_drive > fx_tow);
    let fz = mean(tow, u64::MAX, "fz");
    assert!((fz - 0.06 * 9.81).abs() < 0.1 * 0.06 * 9.81, "{fz}");
    let end = rows(&out.join("energy.csv")).pop().unwrap();
    let put_in = num(&end, "body_work") + num(&end, "boundary_work").abs();
    eprintln!(
        "towed wheel: residual {:.3e} J of {put_in:.3e} J",
        num(&end, "residual")
    );
    assert!(num(&end, "residual").abs() < 0.02 * put_in, "{end:?}");
}

#[test]
fn clump_drop_rests_its_clumps_flat_on_the_plane_and_keeps_them_rigid() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run("clump_drop", tmp.path());
    let clumps = rows(&out.join("clumps.csv"));
    let history = rows(&out.join("history.csv"));
    let end = step(history.last().unwrap());
    let (r, kn, g) = (0.005, 1e5, 9.81);
    let mass = |r: f64| 2600.0 * 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
    let ball = |id: &str, at: u64| {
        let b = history
            .iter()
            .find(|b| b["id"] == id && step(b) == at)
            .unwrap();
        [num(b, "x"), num(b, "y"), num(b, "z")]
    };
    let distance = |a: [f64; 3], b: [f64; 3]| {
        a.iter()
            .zip(&b)
            .map(|(p, q)| (p - q).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    for (id, members) in [("1", &["1", "2"][..]), ("2", &["3", "4", "5"][..])] {
        let last = clumps.iter().rfind(|c| c["id"] == id).unwrap();
        assert_eq!(step(last), end);
        // At rest (measured: 6e-14 m/s and rad/s at most).
        for k in ["vx", "vy", "vz", "wx", "wy", "wz"] {
            assert!(num(last, k).abs() < 1e-9, "clump {id}: {last:?}");
        }
        // Flat on the plane: every member pressed in by its own weight, m g/k_n = 0.134 µm
        // (measured to 2e-18 m), and the centre of mass at that height.
        let z = r - mass(r) * g / kn;
        assert!((num(last, "z") - z).abs() < 1e-9, "clump {id}: {last:?}");
        for m in members {
            assert!((ball(m, end)[2] - z).abs() < 1e-9, "ball {m}");
        }
        // Rigid: the members' distances as at the start (measured to 2e-18 m).
        for (i, a) in members.iter().enumerate() {
            for b in &members[i + 1..] {
                let (d0, d1) = (
                    distance(ball(a, 0), ball(b, 0)),
                    distance(ball(a, end), ball(b, end)),
                );
                assert!(
                    (d1 - d0).abs() < 1e-9,
                    "balls {a} and {b}: {d0} m, then {d1} m"
                );
            }
        }
    }
    // The dumbbell's members 6 mm apart.
    assert!((distance(ball("1", 0), ball("2", 0)) - 0.006).abs() < 1e-9);
    // The plane carries the weight of the eight balls, 0.0872877 N (measured to 7.7e-13).
    let weight = (5.0 * mass(0.005) + 3.0 * mass(0.004)) * g;
    let fz = num(&last_wall(&out, "1"), "fz");
    assert!(
        (fz / -weight - 1.0).abs() < 1e-6,
        "plane fz {fz} N vs {weight} N"
    );
    // The members' overlaps are no contacts: the balance closes (measured −5.3e-4).
    let e = rows(&out.join("energy.csv")).pop().unwrap();
    assert!(num(&e, "kinetic") < 1e-12 * num(&e, "body_work"), "{e:?}");
    assert!(
        num(&e, "residual").abs() < 5e-3 * num(&e, "body_work"),
        "{e:?}"
    );
    // The balls' VTK frames carry each ball's clump.
    let vtk = std::fs::read_to_string(out.join(format!("vtk/balls_{end:09}.vtp"))).unwrap();
    let at = vtk.find("Name=\"clump\"").expect("a clump array");
    let values: Vec<&str> = vtk[at..]
        .lines()
        .nth(1)
        .unwrap()
        .split_whitespace()
        .collect();
    assert_eq!(values, ["1", "1", "2", "2", "2", "-1", "-1", "-1"]);
}

#[test]
fn periodic_ring_swings_at_the_periodic_chain_s_frequency() {
    use std::f64::consts::PI;
    let tmp = tempfile::tempdir().unwrap();
    let out = run("periodic_ring", tmp.path());
    let history = rows(&out.join("history.csv"));
    let (l, r, dt) = (0.016, 1e-3, 1e-6);
    let q = 2.0 * PI / l;
    // The modal velocity Σ v_i sin(q x_i) at each output step (x_i the balls' starting centres).
    let x0: HashMap<String, f64> = history
        .iter()
        .filter(|b| step(b) == 0)
        .map(|b| (b["id"].clone(), num(b, "x")))
        .collect();
    assert_eq!(x0.len(), 8);
    let mut modal: Vec<(f64, f64)> = Vec::new();
    for b in &history {
        let t = num(b, "time");
        if modal.last().is_none_or(|m| m.0 != t) {
            modal.push((t, 0.0));
        }
        modal.last_mut().unwrap().1 += num(b, "vx") * (q * x0[&b["id"]]).sin();
    }
    let mut crossings = Vec::new();
    for w in modal.windows(2) {
        let ((t0, m0), (t1, m1)) = (w[0], w[1]);
        if m0 > 0.0 && m1 <= 0.0 || m0 < 0.0 && m1 >= 0.0 {
            crossings.push(t0 + (t1 - t0) * m0 / (m0 - m1));
        }
    }
    assert!(crossings.len() >= 19, "{} crossings", crossings.len());
    let half = (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
    // ω = 2√(K/m) sin(qa/2), K = k̄n π R̄², at the central-difference scheme's frequency.
    let m = 2600.0 * 4.0 / 3.0 * PI * r * r * r;
    let k = 1e9 * PI * r * r;
    let omega = 2.0 * (k / m).sqrt() * (0.5 * q * 2.0 * r).sin();
    let omega_cd = 2.0 / dt * (0.5 * omega * dt).asin();
    let want = PI / omega_cd;
    assert!(
        (half / want - 1.0).abs() < 1e-6,
        "half period {half} s against {want} s"
    );
    assert!(
        (PI / omega - 0.241678e-3).abs() < 1e-9,
        "the header's figure"
    );
    // Eight bonds, one through the faces, none broken.
    let bonds = rows(&out.join("bonds.csv"));
    let end = step(bonds.last().unwrap());
    let last: Vec<_> = bonds.iter().filter(|b| step(b) == end).collect();
    assert_eq!(last.len(), 8);
    assert!(last.iter().all(|b| b["state"] == "bonded"));
    assert!(last.iter().any(|b| b["id1"] == "1" && b["id2"] == "8"));
    let e = rows(&out.join("energy.csv")).pop().unwrap();
    let e0 = 0.5 * m * 4.0 * 1e-8;
    assert!(num(&e, "residual").abs() < 1e-6 * e0, "{e:?}");
    // The bonds' VTK frame: the bond through the faces ends at ball 8's image, x = −1 mm, a
    // ninth point after the balls'.
    let vtk = std::fs::read_to_string(out.join("vtk/bonds_000000000.vtp")).unwrap();
    assert!(vtk.contains("NumberOfPoints=\"9\""), "{vtk}");
    let at = vtk.find("Name=\"Points\"").unwrap();
    let xs: Vec<f64> = vtk[at..]
        .lines()
        .skip(1)
        .take_while(|l| !l.starts_with("</DataArray>"))
        .flat_map(|l| l.split_whitespace())
        .map(|v| v.parse().unwrap())
        .collect();
    assert_eq!(xs.len(), 27);
    assert!((xs[24] + 0.001).abs() < 1e-12, "{:?}", &xs[24..]);
}

#[test]
fn periodic_press_brings_the_cell_to_its_target_stress() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run("periodic_press", tmp.path());
    let cell = rows(&out.join("cell.csv"));
    assert_eq!(cell.len(), 31, "a row every 1,000 steps, step 0 too");
    let (first, last) = (&cell[0], &cell[cell.len() - 1]);
    for axis in ["x", "y", "z"] {
        let span = |r: &HashMap<String, String>| {
            num(r, &format!("{axis}_max")) - num(r, &format!("{axis}_min"))
        };
        // The loose lattice has shrunk by about a tenth to make its contacts.
        assert!(span(last) < 0.95 * 0.0132, "{axis}: {}", span(last));
        assert!((span(first) - 0.0132).abs() < 1e-6 && span(first) > span(last));
        let s = num(last, &format!("s{axis}{axis}"));
        assert!((s / 5e4 - 1.0).abs() < 1e-4, "σ_{axis}{axis} = {s}");
    }
    // The cell's work is the boundary work, booked by the trapezoidal rule: the balance closes
    // to 0.058 % (0.12 % with the forces of each step's end alone).
    let energy = rows(&out.join("energy.csv"));
    let e = energy.last().unwrap();
    let work = num(e, "boundary_work");
    assert!(work > 0.0);
    assert!(num(e, "residual").abs() < 1e-3 * work, "{e:?}");
}

#[test]
fn periodic_shear_peaks_and_softens_at_a_constant_normal_stress() {
    let tmp = tempfile::tempdir().unwrap();
    // With checkpoints (results do not depend on them): the last, at step 70,000, is mid-shear.
    let out = run_with(
        "periodic_shear",
        tmp.path(),
        "periodic_shear",
        &["--checkpoint-every", "35000"],
    );
    let cell = rows(&out.join("cell.csv"));
    // The shear stage: the rows with a shear rate.
    let shear: Vec<_> = cell
        .iter()
        .filter(|r| !r["shear_rate"].is_empty())
        .collect();
    assert!(shear.len() > 50, "{}", shear.len());
    let (start, last) = (shear[0], shear[shear.len() - 1]);
    // σ_zz held at 50 kPa by the servo (a loose, breaking pack: within a few per cent), x and y
    // at their lengths.
    for r in &shear[1..] {
        let szz = num(r, "szz");
        assert!(
            (szz / 5e4 - 1.0).abs() < 0.05,
            "σ_zz = {szz} at step {}",
            r["step"]
        );
        for a in ["x", "y"] {
            let span = |r: &HashMap<String, String>| {
                num(r, &format!("{a}_max")) - num(r, &format!("{a}_min"))
            };
            assert_eq!(span(r), span(start), "{a} keeps its length");
        }
    }
    // The offset is γ̇ L_z t (L_z moving a little under the servo).
    let lz = num(last, "z_max") - num(last, "z_min");
    let gamma = 2.0 * (num(last, "time") - num(start, "time"));
    let offset = num(last, "shear_offset");
    assert!(
        (offset / (gamma * lz) - 1.0).abs() < 0.02,
        "{offset} vs {}",
        gamma * lz
    );
    // The bonded pack's shear stress (−σ_xz) peaks while the bonds hold, then falls to a
    // residual as they break.
    let tau: Vec<f64> = shear.iter().map(|r| -num(r, "sxz")).collect();
    let peak = tau.iter().cloned().fold(0.0, f64::max);
    let end = *tau.last().unwrap();
    eprintln!("peak τ = {peak:.0} Pa, end τ = {end:.0} Pa, offset {offset:e} m");
    assert!(peak > 5e4 && end < 0.6 * peak && end > 0.0, "{peak} {end}");
    assert!(rows(&out.join("cracks.csv")).len() > 50);
    let energy = rows(&out.join("energy.csv"));
    let e = energy.last().unwrap();
    let work = num(e, "boundary_work");
    assert!(num(e, "residual").abs() < 1e-3 * work, "{e:?}");
    // Resumed from the checkpoint at step 70,000 (the shear stage, the offset and the servo's
    // rates in it): the rest of the run as the uninterrupted one, row for row.
    let ck = out.join("checkpoint.bin");
    let again = run_with(
        "periodic_shear",
        tmp.path(),
        "resumed",
        &["--resume", ck.to_str().unwrap()],
    );
    for f in ["cell.csv", "history.csv", "cracks.csv", "energy.csv"] {
        let (a, b) = (rows(&out.join(f)), rows(&again.join(f)));
        let after = |r: &&HashMap<String, String>| num(r, "step") >= 70500.0;
        let (a, b): (Vec<_>, Vec<_>) = (
            a.iter().filter(after).collect(),
            b.iter().filter(after).collect(),
        );
        assert!(!a.is_empty() || f == "cracks.csv", "{f}");
        assert_eq!(a, b, "{f} of the resumed run");
    }
}

#[test]
fn periodic_shear_servo_holds_its_shear_stress_then_fails_above_the_peak() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run("periodic_shear_servo", tmp.path());
    let cell = rows(&out.join("cell.csv"));
    let cracks = rows(&out.join("cracks.csv"));
    let stage = |lo: f64, hi: f64| -> Vec<&HashMap<String, String>> {
        cell.iter()
            .filter(|r| !r["shear_rate"].is_empty() && (lo..hi).contains(&num(r, "time")))
            .collect()
    };
    // "hold" (from t ≈ 0.069 s, 0.05 s): once the servo has closed in, τ = −σ_xz and σ_zz at
    // their 50 kPa, the rate gone, no bond broken.
    let hold = stage(0.08, 0.118);
    let fail = stage(0.1191, 1.0);
    assert!(
        hold.len() > 10 && fail.len() > 10,
        "{} {}",
        hold.len(),
        fail.len()
    );
    for r in &hold {
        let (tau, szz) = (-num(r, "sxz"), num(r, "szz"));
        assert!(
            (tau / 5e4 - 1.0).abs() < 1e-3,
            "τ = {tau} at step {}",
            r["step"]
        );
        assert!(
            (szz / 5e4 - 1.0).abs() < 1e-3,
            "σ_zz = {szz} at step {}",
            r["step"]
        );
        assert!(num(r, "shear_rate").abs() < 1e-3, "{r:?}");
    }
    let first_fail = fail[0];
    let held = cracks
        .iter()
        .filter(|c| num(c, "time") < num(first_fail, "time") - 0.002)
        .count();
    // "fail": 150 kPa is above the peak, so the servo shears at its largest rate and the bonds
    // break; the stress stays below the target.
    for r in &fail[1..] {
        assert_eq!(num(r, "shear_rate"), 5.0, "{r:?}");
        assert!(-num(r, "sxz") < 1.5e5, "{r:?}");
    }
    let peak = fail.iter().map(|r| -num(r, "sxz")).fold(0.0, f64::max);
    eprintln!(
        "cracks {} ({held} before \"fail\"), peak τ in \"fail\" {peak:.0} Pa",
        cracks.len()
    );
    assert!(held == 0 && cracks.len() > 50, "{held} of {}", cracks.len());
    assert!(peak > 5e4, "{peak}");
}

#[test]
fn periodic_generated_fills_the_cell_across_its_faces_and_consolidates() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run("periodic_generated", tmp.path());
    let packing = rows(&out.join("packing.csv"));
    let radius: HashMap<String, f64> = packing
        .iter()
        .map(|r| (r["id"].clone(), num(r, "radius")))
        .collect();
    let l = 0.0132;
    let ball = |r: f64| 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    let solid: f64 = radius.values().map(|&r| ball(r)).sum();
    assert!(
        (solid - 0.25 * l * l * l).abs() <= 0.5 * ball(0.0011),
        "{solid}"
    );
    // At the start: inside the cell, clear of every other ball's nearest image, and some
    // straddling the faces (placed across them).
    let start: Vec<_> = rows(&out.join("history.csv"))
        .into_iter()
        .filter(|r| r["step"] == "0")
        .collect();
    let at = |r: &HashMap<String, String>| [num(r, "x"), num(r, "y"), num(r, "z")];
    let mut across = 0;
    for (i, a) in start.iter().enumerate() {
        let (p, ra) = (at(a), radius[&a["id"]]);
        assert!(p.iter().all(|&x| (0.0..l).contains(&x)), "{a:?}");
        across += usize::from(p.iter().any(|&x| x < ra || x > l - ra));
        for b in &start[..i] {
            let q = at(b);
            let d: f64 = (0..3)
                .map(|k| {
                    let d = p[k] - q[k];
                    (d - l * (d / l).round()).powi(2)
                })
                .sum::<f64>()
                .sqrt();
            assert!(d >= ra + radius[&b["id"]], "{} {}", a["id"], b["id"]);
        }
    }
    eprintln!("{} balls, {across} across a face", start.len());
    assert!(across > 20, "{across}");
    // The servo's 50 kPa on every axis.
    let last = rows(&out.join("cell.csv")).pop().unwrap();
    for s in ["sxx", "syy", "szz"] {
        assert!((num(&last, s) / 5e4 - 1.0).abs() < 1e-3, "{last:?}");
    }
}
