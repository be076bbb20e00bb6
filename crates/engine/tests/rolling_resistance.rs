//! Rolling resistance (the PFC5 `rrlinear` model, `law::rolling`): the rolling spring's stiffness
//! in a rocking oscillation, its cap and its slip energy, no load from twist, a ball rolling to a
//! stop on a floor at a = μ_r R g/(d + I/(m d)), a ball on a slope that stays below
//! tan θ = μ_r and rolls above it, and a settling pack: energy balance, bit-identical for any
//! thread count, and a restart from a checkpoint.

mod common;

use common::{config, pack_sim, plane, RHO};
use soildem_engine::*;
use std::f64::consts::PI;

const R: f64 = 0.01;
const KN: f64 = 1e5;
const KS: f64 = 5e3;

fn mass() -> f64 {
    RHO * 4.0 / 3.0 * PI * R.powi(3)
}

fn inertia() -> f64 {
    0.4 * mass() * R * R
}

/// Ball A held at the origin and ball B at (2R − δ, 0, 0), its translation held; B spins at `w`.
fn pair(delta: f64, w: DVec3, b_fixity: u8, mu: f64, mu_r: Option<f64>, dt: f64) -> Simulation {
    let mut balls = Balls::new();
    let a = balls.push(1, DVec3::ZERO, R, RHO);
    let b = balls.push(2, DVec3::new(2.0 * R - delta, 0.0, 0.0), R, RHO);
    balls.fixity[a] = FIX_TRANSLATION | FIX_ROTATION;
    balls.fixity[b] = b_fixity;
    balls.angular_velocity[b] = w;
    let mut cfg = config(KN, KS, mu, dt);
    cfg.rolling = mu_r.map(|friction| RollingModel { friction });
    Simulation::new(cfg, balls, vec![]).unwrap()
}

/// The times at which ω_z of ball B changes sign from + to −, over `steps` steps.
fn down_crossings(sim: &mut Simulation, steps: u64) -> Vec<f64> {
    let (mut out, mut last) = (Vec::new(), sim.balls().angular_velocity[1].z);
    for _ in 0..steps {
        sim.step().unwrap();
        let w = sim.balls().angular_velocity[1].z;
        if last > 0.0 && w <= 0.0 {
            // Linear interpolation within the step (the spins live at half steps).
            let t = sim.time() - sim.dt() * w / (w - last) - 0.5 * sim.dt();
            out.push(t);
        }
        last = w;
    }
    out
}

/// Ball B, free to turn but not to move, rocks against A: its shear spring (lever l_B = R − δ/2)
/// and its rolling spring k_r = k_s R̄², R̄ = R/2, act in parallel, so it oscillates with period
/// 2π√(I/(k_s l_B² + k_r)); without rolling resistance 2π√(I/(k_s l_B²)), √1.25 times longer.
/// No friction limit is reached, nothing dissipates, and the energy is conserved.
#[test]
fn a_rocking_ball_feels_the_rolling_spring_in_parallel_with_the_shear_spring() {
    let (delta, dt) = (1e-4, 2e-7);
    let lb = R - 0.5 * delta;
    for (mu_r, kr) in [(Some(1e3), KS * 0.25 * R * R), (None, 0.0)] {
        let mut sim = pair(
            delta,
            DVec3::new(0.0, 0.0, 0.5),
            FIX_TRANSLATION,
            1e3,
            mu_r,
            dt,
        );
        let e0 = sim.energy().mechanical();
        let t = down_crossings(&mut sim, 90_000);
        assert!(t.len() >= 3, "{t:?}");
        let period = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
        let exact = 2.0 * PI * (inertia() / (KS * lb * lb + kr)).sqrt();
        let err = period / exact - 1.0;
        let e = sim.energy();
        let drift = e.residual() / e0;
        eprintln!(
            "mu_r {mu_r:?}: period {period:.9e} s against {exact:.9e} s ({err:.2e}); energy residual {drift:.2e} of {e0:.3e} J, rolling strain now {:.3e} J",
            e.rolling_strain
        );
        // The leapfrog's period error, (ω Δt)²/24 ≈ 2e-9 here, and the crossings' interpolation.
        assert!(err.abs() < 1e-6, "period {period} against {exact}");
        assert!(drift.abs() < 1e-6, "energy residual {drift:e}");
        assert_eq!(e.rolling_slip, 0.0);
        assert_eq!(sim.state.rolling.is_empty(), mu_r.is_none());
    }
}

/// A spin about the normal is twist, which the rolling spring does not resist: B keeps spinning,
/// its rolling moment stays zero.
#[test]
fn twist_loads_no_rolling_spring() {
    let w = DVec3::new(3.0, 0.0, 0.0);
    let mut sim = pair(1e-4, w, FIX_TRANSLATION, 0.5, Some(0.3), 1e-6);
    sim.run(5000).unwrap();
    assert_eq!(sim.state.rolling[0].moment, DVec3::ZERO);
    assert_eq!(sim.balls().angular_velocity[1], w);
}

/// B turned at a held ω = w ẑ against A, without friction (so no shear force): its rolling
/// moment grows as −k_r w t until it reaches the cap μ_r R̄ F_n, F_n = k_n δ, and stays there,
/// the slip dissipating cap · w per second; the moments on the balls are ±M_r exactly.
#[test]
fn the_rolling_moment_grows_to_its_cap_and_then_slips() {
    let (delta, w, dt, mu_r) = (1e-4, 2.0, 1e-6, 0.1);
    let fixed = FIX_TRANSLATION | FIX_ROTATION;
    let mut sim = pair(delta, DVec3::new(0.0, 0.0, w), fixed, 0.0, Some(mu_r), dt);
    let (kr, r_eff) = (KS * 0.25 * R * R, 0.5 * R);
    let cap = mu_r * r_eff * KN * delta;
    let t_cap = cap / (kr * w);
    let mut worst: f64 = 0.0;
    let steps = (3.0 * t_cap / dt) as u64;
    for k in 1..=steps {
        sim.step().unwrap();
        let m = sim.state.rolling[0].moment;
        let t = k as f64 * dt;
        let exact = -(kr * w * t).min(cap);
        worst = worst.max((m.z - exact).abs() / cap);
        assert_eq!((m.x, m.y), (0.0, 0.0));
        let b = sim.balls();
        assert_eq!((b.moment[1], b.moment[0]), (m, -m));
    }
    let e = sim.energy();
    let t = steps as f64 * dt;
    let slip = cap * w * (t - t_cap);
    eprintln!(
        "cap {cap:.4e} N·m reached at {t_cap:.4e} s; worst |M_r − exact| {worst:.2e} of the cap; rolling slip {:.6e} J against {slip:.6e} J; strain {:.6e} J against {:.6e} J; residual {:.2e} J",
        e.rolling_slip,
        e.rolling_strain,
        0.5 * cap * cap / kr,
        e.residual()
    );
    // One step's increment k_r w Δt is 5e-5 of the cap; the cap is met within a step.
    assert!(worst < 1e-9, "{worst:e}");
    assert!(
        (e.rolling_slip / slip - 1.0).abs() < 2e-3,
        "{} vs {slip}",
        e.rolling_slip
    );
    assert!((e.rolling_strain / (0.5 * cap * cap / kr) - 1.0).abs() < 1e-12);
    // The work of the held ball's turning is all in the spring and the slip.
    assert!(e.residual().abs() < 2e-3 * e.boundary_work, "{e:?}");
}

/// The same held pair with the balls' own μ_r (NaN: the model's 0.1): the moment stops at the
/// cap of the smaller of the two, μ_r R̄ k_n δ, whichever ball has it; with none of their own,
/// the model's. The moment then stays at the cap exactly.
#[test]
fn the_rolling_cap_takes_the_smaller_of_the_balls_own_coefficients() {
    let (delta, w, dt) = (1e-4, 2.0, 1e-6);
    let fixed = FIX_TRANSLATION | FIX_ROTATION;
    let (kr, r_eff) = (KS * 0.25 * R * R, 0.5 * R);
    let nan = f64::NAN;
    for (own_a, own_b, expected) in [
        (nan, nan, 0.1),
        (0.05, nan, 0.05),
        (nan, 0.3, 0.1),
        (0.3, 0.02, 0.02),
        (0.0, nan, 0.0),
    ] {
        let mut sim = pair(delta, DVec3::new(0.0, 0.0, w), fixed, 0.0, Some(0.1), dt);
        let b = sim.balls_mut();
        (b.rolling_friction[0], b.rolling_friction[1]) = (own_a, own_b);
        let cap = expected * r_eff * KN * delta;
        // Past the model's cap's time (the largest), so every case has reached its own.
        let steps = (2.0 * 0.1 * r_eff * KN * delta / (kr * w) / dt) as u64;
        sim.run(steps).unwrap();
        let m = sim.state.rolling[0].moment;
        eprintln!(
            "own μ_r {own_a} and {own_b}: M_r {:.6e} N·m, cap {cap:.6e}",
            m.z
        );
        assert!(
            (m.z + cap).abs() <= 1e-12 * (0.1 * r_eff * KN * delta),
            "{m} {cap}"
        );
    }
    // A bad own coefficient is refused, naming the ball and the key.
    let mut balls = Balls::new();
    balls.push(7, DVec3::ZERO, R, RHO);
    balls.rolling_friction[0] = -0.1;
    let e = Simulation::new(config(KN, KS, 0.0, dt), balls, vec![])
        .err()
        .expect("refused")
        .to_string();
    assert!(e.contains("rolling_friction") && e.contains('7'), "{e}");
}

/// The floor z = 0 with rolling friction μ_r, and a ball on it at its static overlap.
fn on_floor(mu_r: f64, g: DVec3, v0: f64) -> Simulation {
    let m = mass();
    let fz = -m * g.z;
    let mut balls = Balls::new();
    let b = balls.push(1, DVec3::new(0.0, 0.0, R - fz / KN), R, RHO);
    balls.velocity[b] = DVec3::new(v0, 0.0, 0.0);
    balls.angular_velocity[b] = DVec3::new(0.0, v0 / (R - fz / KN), 0.0);
    let mut floor = plane(1, DVec3::ZERO, DVec3::Z, KN, KS, 0.8);
    floor.rolling_friction = mu_r;
    let mut cfg = config(KN, KS, 0.8, 2e-6);
    cfg.gravity = g;
    Simulation::new(cfg, balls, vec![floor]).unwrap()
}

/// A ball rolling on a floor with rolling friction decelerates at a = M*/(m d + I/d), M* =
/// μ_r R m g and d = R − δ the lever of the friction force, (5/7)μ_r g for d = R; it stops after
/// v₀/a and stays (the rolling spring holds it), all its kinetic energy gone into rolling slip.
#[test]
fn a_ball_rolling_on_a_floor_stops_after_v0_over_five_sevenths_mu_r_g() {
    let (mu_r, g, v0) = (0.05, 9.81, 0.1);
    let mut sim = on_floor(mu_r, DVec3::new(0.0, 0.0, -g), v0);
    let m = mass();
    let d = R - m * g / KN;
    let a = mu_r * R * m * g / (m * d + inertia() / d);
    let t_stop = v0 / a;
    let x_stop = v0 * v0 / (2.0 * a);
    let mut stopped = None;
    let e0 = sim.energy().mechanical();
    while sim.time() < 1.5 * t_stop {
        sim.step().unwrap();
        if stopped.is_none() && sim.balls().velocity[0].x <= 0.0 {
            stopped = Some((sim.time(), sim.balls().position[0].x));
        }
    }
    let (t, x) = stopped.expect("the ball stops");
    let e = sim.energy();
    eprintln!(
        "stopped at {t:.6} s against {t_stop:.6} s, at x = {x:.6e} m against {x_stop:.6e} m; later |v| {:.2e} m/s; rolling slip {:.6e} of {e0:.6e} J; residual {:.2e} J",
        sim.balls().velocity[0].length(),
        e.rolling_slip,
        e.residual()
    );
    assert!((t / t_stop - 1.0).abs() < 1e-3, "{t} vs {t_stop}");
    assert!((x / x_stop - 1.0).abs() < 1e-3, "{x} vs {x_stop}");
    // Held by the rolling spring: at most an elastic rocking of M*/k_r ~ 1e-3 rad after the stop.
    assert!((sim.balls().position[0].x - x).abs() < 2e-5);
    // The undamped rocking left: (M*/k_r)·R·ω_rock ≈ 6e-4 m/s.
    assert!(sim.balls().velocity[0].length() < 1e-2 * v0);
    assert!(
        e.slip < 1e-3 * e.rolling_slip,
        "the ball rolls, it does not slide"
    );
    assert!((e.rolling_slip / e0 - 1.0).abs() < 1e-2);
    assert!(e.residual().abs() < 1e-3 * e0, "{e:?}");
}

/// A ball at rest on a slope of angle θ: the rolling spring holds it while tan θ < μ_r (R/d); above,
/// it rolls down at a = g(sin θ − μ_r (R/d) cos θ)/(1 + I/(m d²)) once its rolling spring has
/// loaded to the cap (in the first 2 ms the ball gains a little more, so the acceleration is
/// fitted to the velocity from 50 ms on; the contact springs' rocking, undamped, averages out).
#[test]
fn a_ball_on_a_slope_stays_below_the_rolling_friction_angle_and_rolls_above_it() {
    let (mu_r, g) = (0.05f64, 9.81);
    let m = mass();
    for factor in [0.8, 1.5] {
        let theta = factor * mu_r.atan();
        let gv = DVec3::new(g * theta.sin(), 0.0, -g * theta.cos());
        let mut sim = on_floor(mu_r, gv, 0.0);
        let d = R - m * g * theta.cos() / KN;
        let x0 = sim.balls().position[0].x;
        // Least squares of v(t) over 0.05–0.2 s: sums of t, v, t², t·v.
        let (mut n, mut st, mut sv, mut stt, mut stv) = (0.0, 0.0, 0.0, 0.0, 0.0);
        while sim.time() < 0.2 {
            sim.step().unwrap();
            let (t, v) = (sim.time() - 0.5 * sim.dt(), sim.balls().velocity[0].x);
            if t > 0.05 {
                (n, st, sv, stt, stv) = (n + 1.0, st + t, sv + v, stt + t * t, stv + t * v);
            }
        }
        let fitted = (n * stv - st * sv) / (n * stt - st * st);
        let x = sim.balls().position[0].x - x0;
        let a = g * (theta.sin() - mu_r * R / d * theta.cos()) / (1.0 + inertia() / (m * d * d));
        eprintln!(
            "theta = {factor} atan(mu_r): moved {x:.4e} m in {:.3} s; acceleration {fitted:.6e} m/s² (rolling: {a:.6e})",
            sim.time()
        );
        if factor < 1.0 {
            // The elastic rocking only: |M_r|/k_r × R ≈ 1e-6 m.
            assert!(x.abs() < 2e-5, "{x}");
            assert!(fitted.abs() < 1e-3 * g, "{fitted}");
        } else {
            assert!((fitted / a - 1.0).abs() < 2e-3, "{fitted} vs {a}");
        }
    }
}

/// The state's bits: positions, velocities, spins and the rolling springs.
fn fingerprint(sim: &Simulation) -> Vec<u64> {
    let b = sim.balls();
    let mut v = Vec::new();
    for i in 0..b.len() {
        for q in [b.position[i], b.velocity[i], b.angular_velocity[i]] {
            v.extend(q.to_array().map(f64::to_bits));
        }
    }
    for r in &sim.state.rolling {
        v.extend(r.moment.to_array().map(f64::to_bits));
    }
    for c in sim.wall_contacts() {
        v.extend(c.rolling.to_array().map(f64::to_bits));
    }
    v.push(sim.energy().rolling_slip.to_bits());
    v
}

/// The bonded test pack, some balls flung up, rolling resistance on balls and walls.
fn rolling_pack(threads: usize) -> Simulation {
    let mut sim = pack_sim(threads);
    sim.state.config.rolling = Some(RollingModel { friction: 0.2 });
    for w in sim.walls_mut() {
        w.rolling_friction = 0.3;
    }
    let b = sim.balls_mut();
    for i in 0..b.len() {
        if b.position[i].z > 0.03 {
            b.velocity[i] += DVec3::new(0.5, 0.0, 3.0);
            b.angular_velocity[i] += DVec3::new(0.0, 40.0, 0.0);
        }
    }
    // The balance from the first step on (its kinetic energy is the step's).
    sim.step().unwrap();
    sim.reset_energy();
    sim
}

/// A pack with rolling resistance: the same bits on one, two and three threads, the same after
/// a restart from a checkpoint, and rolling slip in its energy balance.
#[test]
fn a_pack_with_rolling_resistance_is_deterministic_restarts_and_balances_its_energy() {
    let mut a = rolling_pack(1);
    let mut b = rolling_pack(2);
    let mut c = rolling_pack(3);
    for s in [&mut a, &mut b, &mut c] {
        s.run(1000).unwrap();
    }
    assert_eq!(fingerprint(&a), fingerprint(&b));
    assert_eq!(fingerprint(&a), fingerprint(&c));
    assert!(
        a.state.rebuilds > 2,
        "the test should cross neighbour rebuilds"
    );
    let dir = std::env::temp_dir().join(format!("soildem-rolling-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("state.ckpt");
    b.save_checkpoint(&path).unwrap();
    let mut resumed = Simulation::load_checkpoint(&path, Some(1)).unwrap();
    std::fs::remove_dir_all(&dir).ok();
    resumed.run(1000).unwrap();
    a.run(1000).unwrap();
    assert_eq!(fingerprint(&a), fingerprint(&resumed));
    let e = a.energy();
    let dissipated = e.slip + e.rolling_slip + e.dashpot + e.bond_break + e.local_damping;
    let rel = e.residual().abs() / dissipated;
    eprintln!(
        "rolling slip {:.3e} J, slip {:.3e} J, rolling strain {:.3e} J, residual {rel:.2e} of the dissipated {dissipated:.3e} J",
        e.rolling_slip, e.slip, e.rolling_strain
    );
    assert!(e.rolling_slip > 0.0 && e.rolling_strain > 0.0);
    assert!(a.state.rolling.iter().any(|r| r.moment != DVec3::ZERO));
    assert!(a.wall_contacts().iter().any(|c| c.rolling != DVec3::ZERO));
    assert!(rel < 6e-2, "energy residual {rel:e}");
}

/// Rolling resistance taken away during a run: the floor's `rolling_friction` set to 0 unloads its
/// contact's spring at the next step (the ball then rolls on at the speed it had), and the
/// model's removed drops the ball–ball springs; either spring's strain energy is booked as
/// rolling slip, so the balance holds.
#[test]
fn rolling_resistance_taken_away_unloads_the_springs_and_keeps_the_balance() {
    let mut sim = on_floor(0.05, DVec3::new(0.0, 0.0, -9.81), 0.1);
    sim.run(20_000).unwrap();
    assert!(sim.wall_contacts()[0].rolling != DVec3::ZERO);
    let e0 = sim.energy();
    sim.walls_mut()[0].rolling_friction = 0.0;
    sim.step().unwrap();
    let v = sim.balls().velocity[0].x;
    sim.run(20_000).unwrap();
    let e = sim.energy();
    eprintln!(
        "after: v {v:.6e} -> {:.6e} m/s; rolling strain {:.3e} -> {:.3e} J, slip {:.6e} -> {:.6e} J; residual {:.2e} -> {:.2e} J",
        sim.balls().velocity[0].x,
        e0.rolling_strain,
        e.rolling_strain,
        e0.rolling_slip,
        e.rolling_slip,
        e0.residual(),
        e.residual()
    );
    assert_eq!(sim.wall_contacts()[0].rolling, DVec3::ZERO);
    assert_eq!(e.rolling_strain, 0.0);
    assert!((sim.balls().velocity[0].x / v - 1.0).abs() < 1e-3);
    // The shear spring that held the rolling moment's reaction is let go too: the ball rocks on
    // it, undamped, and the leapfrog's error on that rocking is all the residual (measured 6e-6 of
    // the energy, against 4e-11 before).
    assert!(e.residual().abs() < 2e-5 * e.initial, "{e:?}");
    // The model's own: the rocking pair of above, its spring loaded, then rolling resistance off.
    let mut pair = pair(
        1e-4,
        DVec3::new(0.0, 0.0, 0.5),
        FIX_TRANSLATION,
        1e3,
        Some(1e3),
        2e-7,
    );
    pair.run(2000).unwrap();
    let before = pair.energy();
    assert!(before.rolling_strain > 0.0);
    pair.state.config.rolling = None;
    pair.step().unwrap();
    let after = pair.energy();
    assert!(pair.state.rolling.is_empty());
    assert_eq!(after.rolling_strain, 0.0);
    assert!((after.rolling_slip - before.rolling_strain).abs() < 1e-3 * before.rolling_strain);
    assert!(
        after.residual().abs() < 1e-3 * before.rolling_strain,
        "{after:?}"
    );
}

/// A ball free to roll in a drum turning about its axis, rough (μ = 0.8) with rolling friction
/// μ_r, started at the angle it will ride at: the drum turns under it while its rolling spring
/// slips at the cap, the ball spinning in place as fast as the drum's surface passes. Friction
/// then balances gravity along the surface and the cap the friction's moment: m g sin θ = μ_r R
/// m g cos θ/d, tan θ = μ_r R/d (d = R − δ the friction force's lever, δ = m g cos θ/k_n).
/// The ball settles there only slowly, creeping down under local damping with the spring's
/// stick-slip (measured: 1.2e-3 rad above after 8 s, 3.8e-4 after 24 s).
#[test]
fn a_ball_rolling_in_a_turning_drum_rides_at_the_rolling_friction_angle() {
    let (rc, mu_r, g, dt) = (0.1, 0.1f64, 9.81, 5e-5);
    let m = mass();
    let mut exact = mu_r.atan();
    for _ in 0..20 {
        exact = (mu_r * R / (R - m * g * exact.cos() / KN)).atan();
    }
    let delta = m * g * exact.cos() / KN;
    let l0 = rc - R + delta;
    let mut balls = Balls::new();
    balls.push(
        1,
        DVec3::new(0.0, l0 * exact.sin(), -l0 * exact.cos()),
        R,
        RHO,
    );
    balls.angular_velocity[0] = DVec3::new(rc / (R - delta), 0.0, 0.0);
    let mut cfg = config(KN, KS, 0.8, dt);
    cfg.gravity = DVec3::new(0.0, 0.0, -g);
    cfg.local_damping = 0.7;
    let mut sim = Simulation::new(cfg, balls, vec![drum(rc, mu_r, 1.0)]).unwrap();
    sim.run(160_000).unwrap(); // 8 s
    let x = sim.balls().position[0];
    let theta = x.y.atan2(-x.z);
    let c = &sim.wall_contacts()[0];
    eprintln!(
        "rides at θ = {theta:.9} rad against {exact:.9} ({:.2e}); spin {:?} rad/s; |M_r| {:.6e} against μ_r R F_n = {:.6e} N·m",
        theta - exact,
        sim.balls().angular_velocity[0],
        c.rolling.length(),
        mu_r * R * c.fn_
    );
    assert!(theta > exact && theta - exact < 2e-3, "θ = {theta}");
    // The spring slips at its cap, against the ball's spin relative to the drum's.
    assert!((c.rolling - DVec3::new(-mu_r * R * c.fn_, 0.0, 0.0)).length() < 1e-15);
    // Spinning in place: its surface keeps pace with the drum's, ω_b d ≈ Ω R_c.
    let w = sim.balls().angular_velocity[0].x;
    assert!((w * (R - delta) / rc - 1.0).abs() < 1e-3, "{w}");
}

/// A drum about x, radius `rc`, the balls inside, friction μ = 0.8, rolling friction `mu_r`,
/// turning at `omega` rad/s.
fn drum(rc: f64, mu_r: f64, omega: f64) -> Wall {
    let mut drum = common::x_tube(rc, KN, KS, 0.8);
    drum.angular_velocity = DVec3::new(omega, 0.0, 0.0);
    drum.rolling_friction = mu_r;
    drum
}

/// The rolling spring takes the rotation of the ball relative to the wall's: a held ball turned
/// at the drum's own angular velocity against the turning drum loads none (its shear spring
/// does), and at twice it loads as −k_r Ω t.
#[test]
fn a_wall_s_rolling_spring_takes_the_rotation_relative_to_the_wall() {
    let (rc, omega, dt) = (0.1, 2.0, 1e-6);
    for spin in [omega, 2.0 * omega] {
        let mut balls = Balls::new();
        balls.push(1, DVec3::new(0.0, 0.0, -(rc - R + 1e-4)), R, RHO);
        balls.fixity[0] = FIX_TRANSLATION | FIX_ROTATION;
        balls.angular_velocity[0] = DVec3::new(spin, 0.0, 0.0);
        let mut sim =
            Simulation::new(config(KN, KS, 0.8, dt), balls, vec![drum(rc, 1e3, omega)]).unwrap();
        sim.run(1000).unwrap();
        let c = &sim.wall_contacts()[0];
        let expected = -KS * R * R * (spin - omega) * 1000.0 * dt;
        eprintln!(
            "spin {spin}: M_r {:?} against ({expected:e}, 0, 0); shear force {:?}",
            c.rolling, c.fs
        );
        assert!((c.rolling.x - expected).abs() < 1e-6 * (KS * R * R * omega * 1000.0 * dt));
        assert!(c.rolling.y.abs() < 1e-12 && c.rolling.z.abs() < 1e-12);
        assert!(c.fs.length() > 0.0);
    }
}
