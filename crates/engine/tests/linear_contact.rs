//! The linear contact model against analytic results: oscillation period and energy conservation,
//! local-damping decay, viscous restitution and Coulomb sliding (physics.md §1.2, §1.3, §2, §8.4).

mod common;
use common::*;
use soildem_engine::*;
use std::f64::consts::PI;

const R: f64 = 0.001;
const RHO: f64 = 2600.0;
const KN: f64 = 1.0e5;

fn mass() -> f64 {
    RHO * 4.0 / 3.0 * PI * R.powi(3)
}

/// Two held balls, A at the origin and B overlapping it by 1 µm along x, B moved along y at `v`
/// [m/s].
fn held_pair(v: f64) -> Balls {
    let mut balls = Balls::new();
    balls.push(1, DVec3::ZERO, R, RHO);
    balls.push(2, DVec3::new(2.0 * R - 1e-6, 0.0, 0.0), R, RHO);
    for i in 0..2 {
        balls.fixity[i] = FIX_TRANSLATION | FIX_ROTATION;
    }
    balls.velocity[1] = DVec3::new(0.0, v, 0.0);
    balls
}

/// A ball squeezed between two planes (overlap u0 on each) oscillates along x as a mass on a spring
/// of stiffness 2k_n: the linear law never loses contact for amplitudes below u0.
fn squeezed(alpha: f64, dt: f64, v0: f64, x0: f64) -> Simulation {
    let u0 = 1e-5;
    let mut cfg = config(KN, 0.5 * KN, 0.5, dt);
    cfg.local_damping = alpha;
    let mut balls = Balls::new();
    balls.push(1, DVec3::new(x0, 0.0, 0.0), R, RHO);
    balls.velocity[0] = DVec3::new(v0, 0.0, 0.0);
    let walls = vec![
        plane(
            1,
            DVec3::new(-(R - u0), 0.0, 0.0),
            DVec3::X,
            KN,
            0.5 * KN,
            0.0,
        ),
        plane(
            2,
            DVec3::new(R - u0, 0.0, 0.0),
            -DVec3::X,
            KN,
            0.5 * KN,
            0.0,
        ),
    ];
    Simulation::new(cfg, balls, walls).unwrap()
}

#[test]
fn oscillation_period_and_energy_conservation() {
    let omega = (2.0 * KN / mass()).sqrt();
    let period = 2.0 * PI / omega;
    let dt = period / 4000.0;
    let v0 = 2e-6 * omega; // amplitude 2 µm < overlap 10 µm
    let mut sim = squeezed(0.0, dt, v0, 0.0);
    let e0 = {
        sim.step().unwrap();
        sim.energy().mechanical()
    };
    // The drift is measured against the oscillation's own energy ½mv0², not against e0, which
    // also holds the static strain energy of the two preloaded overlaps (k_n·u0² = 1e-5 J, 25 × as
    // much): relative to e0 a 25 × larger drift would pass.
    let e_osc = 0.5 * mass() * v0 * v0;
    let mut crossings = Vec::new();
    let mut prev = sim.balls().position[0].x;
    let mut max_dev: f64 = 0.0;
    let periods = 50.0;
    let steps = (periods * period / dt) as usize;
    for _ in 0..steps {
        sim.step().unwrap();
        let x = sim.balls().position[0].x;
        if prev < 0.0 && x >= 0.0 {
            // Linear interpolation of the upward zero crossing.
            crossings.push(sim.time() - dt * x / (x - prev));
        }
        prev = x;
        let e = sim.energy().mechanical();
        max_dev = max_dev.max((e - e0).abs() / e_osc);
    }
    let measured = (crossings.last().unwrap() - crossings[0]) / (crossings.len() - 1) as f64;
    let rel = (measured - period).abs() / period;
    eprintln!("period rel error {rel:e}, energy drift {max_dev:e}");
    assert!(crossings.len() >= 49, "{} crossings", crossings.len());
    // Leapfrog shifts the frequency by (ωΔt)²/24 ≈ 1e-7 here.
    assert!(rel < 1e-5, "period {measured} vs {period} (rel {rel:e})");
    assert!(
        max_dev < 1e-6,
        "energy drift {max_dev:e} over {periods} periods"
    );
}

#[test]
fn local_damping_half_cycle_decay() {
    for alpha in [0.1, 0.3, 0.7] {
        let omega = (2.0 * KN / mass()).sqrt();
        let dt = 2.0 * PI / omega / 20000.0;
        // Released from rest at amplitude 5 µm.
        let mut sim = squeezed(alpha, dt, 0.0, 5e-6);
        let mut peaks = Vec::new();
        let mut prev_v = 0.0;
        for _ in 0..40000 {
            sim.step().unwrap();
            let v = sim.balls().velocity[0].x;
            if (prev_v < 0.0 && v >= 0.0) || (prev_v > 0.0 && v <= 0.0) {
                peaks.push(sim.balls().position[0].x.abs());
            }
            prev_v = v;
        }
        let expected = ((1.0 - alpha) / (1.0 + alpha)).sqrt();
        assert!(peaks.len() >= 3);
        for w in peaks.windows(2).take(3) {
            let r = w[1] / w[0];
            eprintln!(
                "alpha {alpha}: half-cycle ratio {r:.7} (analytic {expected:.7}, error {:.1e})",
                r - expected
            );
            // The peaks are sampled at the step where v changes sign, within ωΔt/2 ≈ 1.6e-4 rad of
            // the turning point: a relative error of order (ωΔt)², measured ≤ 2.2e-7.
            assert!(
                (r - expected).abs() < 1e-6,
                "alpha {alpha}: ratio {r} vs {expected}"
            );
        }
    }
}

#[test]
fn viscous_restitution_of_a_drop() {
    for e in [0.5, 0.9] {
        let beta = Dashpot::ratio_for_restitution(e);
        let omega = (KN / mass()).sqrt();
        let dt = PI / omega / 5000.0;
        let mut cfg = config(KN, 0.5 * KN, 0.0, dt);
        cfg.dashpot = Some(Dashpot {
            normal_ratio: beta,
            shear_ratio: 0.0,
            mode: DashpotMode::Full,
        });
        let mut balls = Balls::new();
        balls.push(1, DVec3::new(0.0, 0.0, R + 1e-6), R, RHO);
        let v_in = 0.1;
        balls.velocity[0] = DVec3::new(0.0, 0.0, -v_in);
        let walls = vec![plane(1, DVec3::ZERO, DVec3::Z, KN, 0.5 * KN, 0.0)];
        let mut sim = Simulation::new(cfg, balls, walls).unwrap();
        sim.run(20000).unwrap();
        let v_out = sim.balls().velocity[0].z;
        let measured = v_out / v_in;
        eprintln!(
            "restitution: target {e}, measured {measured:.6} (error {:.1e})",
            measured - e
        );
        // Full dashpot (dp_mode 0): Kawaguchi's e(β) holds for the linear spring-dashpot; the
        // contact's start and end fall between steps, O(1/5000) of the contact time.
        assert!((measured - e).abs() < 5e-4, "e = {e}: measured {measured}");
        assert!(sim.wall_contacts().iter().all(|c| !c.is_active()));
    }
}

/// A ball sliding on a floor: with spin fixed it decelerates at μg and stops after v0/(μg); with
/// spin free it starts rolling at 5/7 v0 (solid sphere, no rolling resistance).
#[test]
fn coulomb_sliding_on_a_wall() {
    let g = 9.81;
    let mu = 0.3;
    let v0 = 0.2;
    for spin_free in [false, true] {
        let dt = 1e-6;
        let mut cfg = config(KN, 0.5 * KN, mu, dt);
        cfg.gravity = DVec3::new(0.0, 0.0, -g);
        let mut balls = Balls::new();
        let m = mass();
        let z0 = R - m * g / KN; // static overlap
        balls.push(1, DVec3::new(0.0, 0.0, z0), R, RHO);
        balls.velocity[0] = DVec3::new(v0, 0.0, 0.0);
        if !spin_free {
            balls.fixity[0] = FIX_ROTATION;
        }
        let walls = vec![plane(1, DVec3::ZERO, DVec3::Z, KN, 0.5 * KN, mu)];
        let mut sim = Simulation::new(cfg, balls, walls).unwrap();
        if spin_free {
            // Sliding lasts 2v0/(7μg) ≈ 19.4 ms, then it rolls.
            sim.run(40_000).unwrap();
            let v = sim.balls().velocity[0].x;
            let w = sim.balls().angular_velocity[0].y;
            eprintln!(
                "rolling: v/v0 = {:.7} (5/7 = {:.7}), ωR/v0 = {:.7}",
                v / v0,
                5.0 / 7.0,
                w * R / v0
            );
            // Measured: 3.1e-5 v0 off 5/7, ωR − v = 1.1e-4 v0 (the shear spring's elastic creep).
            assert!((v - 5.0 / 7.0 * v0).abs() < 1e-4 * v0, "rolling speed {v}");
            assert!(
                (w * R - v).abs() < 3e-4 * v0,
                "rolling without slip: ωR = {}",
                w * R
            );
        } else {
            let t_stop = v0 / (mu * g);
            let steps = (0.5 * t_stop / dt) as u64;
            sim.run(steps).unwrap();
            let v = sim.balls().velocity[0].x;
            let expected = v0 - mu * g * sim.time();
            // Measured: v exact to 1e-9 v0; x off by 1e-5 (the leapfrog's half-step offset).
            assert!((v - expected).abs() < 1e-6 * v0, "v {v} vs {expected}");
            let x = sim.balls().position[0].x;
            let xe = v0 * sim.time() - 0.5 * mu * g * sim.time().powi(2);
            assert!((x - xe).abs() < 3e-5 * xe, "x {x} vs {xe}");
            // Slip energy = friction work μmg·x.
            let slip = sim.energy().slip;
            eprintln!(
                "sliding: v {v:.9} vs {expected:.9}, x {x:.9e} vs {xe:.9e}, slip energy {slip:e} vs {:e}",
                mu * m * g * x
            );
            let we = mu * m * g * x;
            // The trapezoidal slip work of a steady slide is exact up to the overlap's settling.
            assert!((slip - we).abs() < 1e-6 * we, "slip energy {slip} vs {we}");
        }
    }
}

#[test]
fn timestep_above_critical_is_rejected() {
    let cfg = config(KN, 0.5 * KN, 0.5, 1e-3);
    let mut balls = Balls::new();
    balls.push(7, DVec3::ZERO, R, RHO);
    balls.push(8, DVec3::new(2.0 * R, 0.0, 0.0), R, RHO);
    let err = Simulation::new(cfg, balls, vec![])
        .err()
        .expect("must fail");
    let msg = err.to_string();
    assert!(
        msg.contains("timestep") && msg.contains("critical"),
        "{msg}"
    );
}

#[test]
fn overlapping_balls_are_rejected() {
    let cfg = config(KN, 0.5 * KN, 0.5, 1e-7);
    let mut balls = Balls::new();
    balls.push(7, DVec3::ZERO, R, RHO);
    balls.push(8, DVec3::new(1.0 * R, 0.0, 0.0), R, RHO);
    let msg = Simulation::new(cfg, balls, vec![])
        .err()
        .unwrap()
        .to_string();
    assert!(
        msg.contains("7") && msg.contains("8") && msg.contains("overlap"),
        "{msg}"
    );
}

#[test]
fn negative_radius_is_rejected() {
    let cfg = config(KN, 0.5 * KN, 0.5, 1e-7);
    let mut balls = Balls::new();
    balls.push(3, DVec3::ZERO, R, RHO);
    balls.radius[0] = -1.0;
    let msg = Simulation::new(cfg, balls, vec![])
        .err()
        .unwrap()
        .to_string();
    assert!(msg.contains("ball 3") && msg.contains("radius"), "{msg}");
}

/// A pair that comes apart has its history cleared once and is flagged clean (physics.md §2.1: no
/// force without overlap); while it stays apart it is passed over; when it touches again the flag
/// goes and the shear force builds from zero, as on a first contact.
#[test]
fn separated_pair_is_cleared_once_and_starts_afresh_on_new_contact() {
    let dt = 1e-7;
    let v = 0.01;
    let mut cfg = config(KN, 0.5 * KN, 0.5, dt);
    cfg.skin = Some(0.5 * R);
    // B overlaps A by 1 µm and slides past it along y: the shear force builds to
    // k_s·v·Δt·500 = 0.025 N, below the Coulomb limit μ·k_n·1 µm = 0.05 N.
    let mut sim = Simulation::new(cfg, held_pair(v), vec![]).unwrap();
    let contact = |sim: &Simulation| *sim.contacts().next().expect("one contact").0;
    sim.run(500).unwrap();
    let c = contact(&sim);
    let built = c.fs.length();
    assert!(c.is_active() && !c.is_clean(), "{c:?}");
    assert!(
        (built - 0.5 * KN * v * dt * 500.0).abs() < 0.01 * built,
        "{c:?}"
    );
    // Pull B straight away: after 2 µm it is 1 µm apart, within the skin.
    sim.balls_mut().velocity[1] = DVec3::new(v, 0.0, 0.0);
    sim.run(2000).unwrap();
    let c = contact(&sim);
    assert!(
        c.gap.is_infinite() && c.fs == DVec3::ZERO && !c.is_active(),
        "{c:?}"
    );
    assert!(c.is_clean(), "{c:?}");
    sim.run(5).unwrap();
    assert!(contact(&sim).is_clean());
    // Straight back into contact (1 µm overlap again): the flag goes, and with no sliding the
    // shear force is that of a fresh contact (≈ 0), not the 0.025 N carried before.
    sim.balls_mut().velocity[1] = DVec3::new(-v, 0.0, 0.0);
    sim.run(2000).unwrap();
    let c = contact(&sim);
    assert!(c.is_active() && !c.is_clean(), "{c:?}");
    assert!(
        c.fs.length() < 1e-3 * built,
        "|F_s| = {} of {built}",
        c.fs.length()
    );
}

/// The dashpot modes of physics.md §1.3 (PFC5 `dp_mode`): with the full dashpot the normal force
/// on the wall turns to tension as the ball leaves it; `no_tension` (and `both`) cut the dashpot so
/// that F_n + F^d_n ≥ 0, which returns more of the energy.
#[test]
fn dashpot_no_tension_mode_never_pulls() {
    let beta = 0.5;
    let omega = (KN / mass()).sqrt();
    let dt = PI / omega / 5000.0;
    let bounce = |mode: DashpotMode| {
        let mut cfg = config(KN, 0.5 * KN, 0.0, dt);
        cfg.dashpot = Some(Dashpot {
            normal_ratio: beta,
            shear_ratio: 0.0,
            mode,
        });
        let mut balls = Balls::new();
        balls.push(1, DVec3::new(0.0, 0.0, R + 1e-6), R, RHO);
        balls.velocity[0] = DVec3::new(0.0, 0.0, -0.1);
        let walls = vec![plane(1, DVec3::ZERO, DVec3::Z, KN, 0.5 * KN, 0.0)];
        let mut sim = Simulation::new(cfg, balls, walls).unwrap();
        let mut least = f64::INFINITY;
        for _ in 0..20_000 {
            sim.step().unwrap();
            // The wall's force from the ball along −z: compression positive.
            least = least.min(-sim.walls()[0].force.z);
        }
        (least, sim.balls().velocity[0].z / 0.1)
    };
    let (full_least, full_e) = bounce(DashpotMode::Full);
    assert!(
        full_least < 0.0,
        "the full dashpot pulls at the end: {full_least}"
    );
    // Kawaguchi's e(β) for the full dashpot, as in `viscous_restitution_of_a_drop`.
    let e = (-PI * beta / (1.0 - beta * beta).sqrt()).exp();
    assert!((full_e - e).abs() < 5e-4, "{full_e} vs {e}");
    for mode in [DashpotMode::NoTension, DashpotMode::Both] {
        let (least, e_cut) = bounce(mode);
        assert!(least >= 0.0, "{mode:?}: tension {least}");
        assert!(e_cut > full_e + 0.01, "{mode:?}: e {e_cut} vs {full_e}");
    }
}

/// `no_shear_while_sliding` (and `both`): a sliding contact's shear force is the Coulomb limit
/// alone, so a ball sliding on a floor with its spin held decelerates at exactly μg (physics.md
/// §1.3); the full shear dashpot adds c_s·v_s on top and brakes it harder.
#[test]
fn dashpot_shear_off_while_sliding() {
    let (g, mu, v0, dt) = (9.81, 0.3, 0.2, 1e-6);
    let slide = |mode: DashpotMode| {
        let mut cfg = config(KN, 0.5 * KN, mu, dt);
        cfg.gravity = DVec3::new(0.0, 0.0, -g);
        cfg.dashpot = Some(Dashpot {
            normal_ratio: 0.0,
            shear_ratio: 0.3,
            mode,
        });
        let mut balls = Balls::new();
        let z0 = R - mass() * g / KN;
        balls.push(1, DVec3::new(0.0, 0.0, z0), R, RHO);
        balls.velocity[0] = DVec3::new(v0, 0.0, 0.0);
        balls.fixity[0] = FIX_ROTATION;
        let walls = vec![plane(1, DVec3::ZERO, DVec3::Z, KN, 0.5 * KN, mu)];
        let mut sim = Simulation::new(cfg, balls, walls).unwrap();
        sim.run(20_000).unwrap();
        (sim.balls().velocity[0].x, v0 - mu * g * sim.time())
    };
    for mode in [DashpotMode::NoShearWhileSliding, DashpotMode::Both] {
        let (v, expected) = slide(mode);
        assert!(
            (v - expected).abs() < 1e-6 * v0,
            "{mode:?}: v {v} vs {expected}"
        );
    }
    let (v, expected) = slide(DashpotMode::Full);
    assert!(
        v < expected - 1e-3 * v0,
        "full dashpot: v {v} vs Coulomb alone {expected}"
    );
}

#[test]
fn a_contact_takes_the_smaller_of_its_balls_friction() {
    // Two held balls overlapping 1 µm (F_n = k_n · 1 µm = 0.1 N), B dragged sideways at 1 mm/s:
    // the shear force grows at k_s v and stops at μ F_n, μ the smaller of the balls' own
    // coefficients, the model's (0.5) standing in for a ball without one (PFC4's rule).
    let (dt, v) = (1e-7, 1e-3);
    let cfg = config(KN, 0.5 * KN, 0.5, dt);
    let mut balls = held_pair(v);
    balls.friction[0] = 0.2;
    let mut sim = Simulation::new(cfg, balls, vec![]).unwrap();
    // (|F_s|, μ, F_n): the normal force of the last step, a little under 0.1 N as B moves off.
    let shear = |sim: &Simulation| {
        let (c, _, k) = sim.contacts().next().expect("one contact");
        (c.fs.length(), k.mu, c.normal_force(k, false))
    };
    // k_s v Δt = 5e-6 N a step: the limit 0.02 N is reached after 4,000 steps.
    sim.run(6000).unwrap();
    let (fs, mu, fn_) = shear(&sim);
    assert_eq!(mu, 0.2);
    assert!((fn_ / (KN * 1e-6) - 1.0).abs() < 1e-3, "{fn_}");
    assert!((fs / (0.2 * fn_) - 1.0).abs() < 1e-9, "{fs} {fn_}");
    // Ball 1's own coefficient taken away (and the contacts told): the model's 0.5 on both.
    sim.balls_mut().friction[0] = f64::NAN;
    sim.refresh_friction().unwrap();
    sim.run(12000).unwrap();
    let (fs, mu, fn_) = shear(&sim);
    assert_eq!(mu, 0.5);
    assert!((fs / (0.5 * fn_) - 1.0).abs() < 1e-9, "{fs} {fn_}");
    // A negative coefficient is refused, naming the ball.
    sim.balls_mut().friction[1] = -0.1;
    let err = sim.refresh_friction().unwrap_err().to_string();
    assert!(err.contains("friction") && err.contains('2'), "{err}");
}
