//! The Hertz–Mindlin law against analytic results: the duration, the deepest overlap and the
//! rebound of an elastic impact between two balls and on a wall (Hertz), the shear stiffness
//! 8G*√(R*U) and its Coulomb cap (Mindlin), Tsuji's dashpot (one restitution for every impact
//! velocity, as its equation of motion integrated apart), the timestep at a pressed contact, and a
//! Hertz pack run bit for bit alike on one or two threads, in lanes or one contact at a time, and
//! restarted from a checkpoint.

mod common;
use common::*;
use soildem_engine::*;
use std::f64::consts::PI;

/// Shear modulus G [Pa], Poisson's ratio ν [-], radius [m], density [kg/m³].
const G: f64 = 1.0e7;
const NU: f64 = 0.3;
const RADIUS: f64 = 0.002;
const DENSITY: f64 = 2600.0;

fn hertz_config(dt: f64) -> EngineConfig {
    let mut cfg = config(0.0, 0.0, 0.0, dt);
    cfg.contact.stiffness = StiffnessConvention::Hertz {
        shear_modulus: G,
        poisson: NU,
        shear_history: ShearHistory::Force,
    };
    cfg
}

fn mass() -> f64 {
    DENSITY * 4.0 / 3.0 * PI * RADIUS.powi(3)
}

/// E* = E/(2(1 − ν²)) = G/(1 − ν) of two bodies of the material [Pa].
fn e_star() -> f64 {
    G / (1.0 - NU)
}

/// The elastic Hertz impact of a body of reduced mass `m` and radius `r_star` at relative speed
/// `v`: the deepest overlap δ = (15 m v²/(16 E* √R*))^{2/5} [m] and the contact's duration
/// t_c = 2 δ/v ∫₀¹ (1 − x^{5/2})^{−1/2} dx = (4/5) B(2/5, 1/2) δ/v [s].
fn impact(m: f64, r_star: f64, v: f64) -> (f64, f64) {
    let delta = (15.0 * m * v * v / (16.0 * e_star() * r_star.sqrt())).powf(0.4);
    // B(2/5, 1/2) = Γ(2/5)Γ(1/2)/Γ(9/10).
    let beta = 2.218_159_543_757_688 * PI.sqrt() / 1.068_628_702_119_319;
    (delta, 0.8 * beta * delta / v)
}

/// Steps with an overlap, the deepest overlap and the final velocities of a run of `steps`, the
/// overlap given by `overlap`, and the worst departure of the mechanical energy from `e0` [J].
fn watch(
    sim: &mut Simulation,
    steps: usize,
    overlap: impl Fn(&Simulation) -> f64,
    e0: f64,
) -> (usize, f64, f64) {
    let (mut touching, mut deepest, mut drift) = (0, 0.0_f64, 0.0_f64);
    for _ in 0..steps {
        sim.step().unwrap();
        let u = overlap(sim);
        if u > 0.0 {
            touching += 1;
            deepest = deepest.max(u);
        }
        drift = drift.max((sim.energy().mechanical() - e0).abs() / e0);
    }
    (touching, deepest, drift)
}

#[test]
fn head_on_impact_of_two_balls_follows_hertz() {
    let v = 1.0;
    let (delta, tc) = impact(0.5 * mass(), 0.5 * RADIUS, v);
    let dt = tc / 20_000.0;
    let mut balls = Balls::new();
    balls.push(1, DVec3::new(-RADIUS - 1e-6, 0.0, 0.0), RADIUS, DENSITY);
    balls.push(2, DVec3::new(RADIUS + 1e-6, 0.0, 0.0), RADIUS, DENSITY);
    balls.velocity[0] = DVec3::new(0.5 * v, 0.0, 0.0);
    balls.velocity[1] = DVec3::new(-0.5 * v, 0.0, 0.0);
    let mut sim = Simulation::new(hertz_config(dt), balls, vec![]).unwrap();
    let e0 = 0.25 * mass() * v * v;
    let overlap = |s: &Simulation| {
        let x = &s.balls().position;
        2.0 * RADIUS - x[0].distance(x[1])
    };
    let (touching, deepest, drift) = watch(&mut sim, 24_000, overlap, e0);
    let duration = touching as f64 * dt;
    let rebound = (sim.balls().velocity[1].x - sim.balls().velocity[0].x) / v;
    eprintln!(
        "ball–ball: t_c {duration:e} s (Hertz {tc:e}), δ {deepest:e} m (Hertz {delta:e}), \
         rebound {rebound:.9}, energy drift {drift:e}"
    );
    // The contact is counted in whole steps (1/20,000 of it) and its deepest overlap sampled
    // at steps: both within 1e-4; the leapfrog returns the energy to 1e-7.
    assert!((duration / tc - 1.0).abs() < 1e-4, "{duration} vs {tc}");
    assert!((deepest / delta - 1.0).abs() < 1e-4, "{deepest} vs {delta}");
    assert!((rebound - 1.0).abs() < 1e-7, "rebound {rebound}");
    assert!(drift < 1e-6, "energy drift {drift:e}");
    // The energy balance: no slip, no damping, nothing left over.
    let e = sim.energy();
    assert!(e.contact_strain == 0.0 && e.residual().abs() < 1e-9 * e0);
}

#[test]
fn impact_on_a_wall_follows_hertz_with_the_wall_a_flat_of_the_balls_material() {
    let v = 0.5;
    // A flat: R* = R; the wall does not move: m* = m.
    let (delta, tc) = impact(mass(), RADIUS, v);
    let dt = tc / 20_000.0;
    let mut balls = Balls::new();
    balls.push(1, DVec3::new(0.0, 0.0, RADIUS + 1e-6), RADIUS, DENSITY);
    balls.velocity[0] = DVec3::new(0.0, 0.0, -v);
    // The wall's own stiffnesses are not used by the Hertz law.
    let walls = vec![plane(1, DVec3::ZERO, DVec3::Z, 1.0, 1.0, 0.0)];
    let mut sim = Simulation::new(hertz_config(dt), balls, walls).unwrap();
    let e0 = 0.5 * mass() * v * v;
    let overlap = |s: &Simulation| RADIUS - s.balls().position[0].z;
    let (touching, deepest, drift) = watch(&mut sim, 23_000, overlap, e0);
    let duration = touching as f64 * dt;
    let rebound = sim.balls().velocity[0].z / v;
    eprintln!(
        "ball–wall: t_c {duration:e} s (Hertz {tc:e}), δ {deepest:e} m (Hertz {delta:e}), \
         rebound {rebound:.9}, energy drift {drift:e}"
    );
    assert!((duration / tc - 1.0).abs() < 1e-4, "{duration} vs {tc}");
    assert!((deepest / delta - 1.0).abs() < 1e-4, "{deepest} vs {delta}");
    assert!((rebound - 1.0).abs() < 1e-7, "rebound {rebound}");
    assert!(drift < 1e-6, "energy drift {drift:e}");
}

#[test]
fn mindlin_shear_stiffness_and_its_coulomb_cap() {
    let (mu, u, v, dt) = (0.5, 1e-6, 1e-4, 1e-6);
    let mut cfg = hertz_config(dt);
    cfg.contact.friction = mu;
    let mut balls = Balls::new();
    balls.push(1, DVec3::ZERO, RADIUS, DENSITY);
    balls.push(2, DVec3::new(2.0 * RADIUS - u, 0.0, 0.0), RADIUS, DENSITY);
    for i in 0..2 {
        balls.fixity[i] = FIX_TRANSLATION | FIX_ROTATION;
    }
    balls.velocity[1] = DVec3::new(0.0, v, 0.0);
    let mut sim = Simulation::new(cfg, balls, vec![]).unwrap();
    // Two balls of one material: R* = R/2, G* = G/(2(2 − ν)). B's path along y opens the
    // overlap by y²/(4R) (5e-5 of it at the end): the forces are compared at the overlap of
    // each step, in the frame of the pair's normal.
    let r_star = 0.5 * RADIUS;
    let hertz_force = |u: f64| 4.0 / 3.0 * e_star() * r_star.sqrt() * u.powf(1.5);
    let shear_stiffness = |u: f64| 8.0 * G / (2.0 * (2.0 - NU)) * (r_star * u).sqrt();
    let (mut worst_normal, mut worst_elastic, mut worst_cap) = (0.0_f64, 0.0_f64, 0.0_f64);
    let (mut elastic, mut capped, mut last) = (0.0, 0, 0.0);
    for _ in 0..6000 {
        // The forces of a step act at the positions it starts from.
        let x = &sim.balls().position;
        let d = x[1] - x[0];
        let (n, u) = (d.normalize(), 2.0 * RADIUS - d.length());
        sim.step().unwrap();
        last = u;
        let f = sim.balls().force[1];
        let fn_ = f.dot(n);
        let ft = (f - n * fn_).length();
        worst_normal = worst_normal.max((fn_ / hertz_force(u) - 1.0).abs());
        // The incremental spring: each step adds k_s(U) times the step's shear displacement.
        elastic += shear_stiffness(u) * v * dt * n.x;
        let cap = mu * hertz_force(u);
        if elastic < cap * (1.0 - 1e-6) {
            worst_elastic = worst_elastic.max((ft / elastic - 1.0).abs());
        } else if elastic > cap * (1.0 + 1e-6) {
            worst_cap = worst_cap.max((ft / cap - 1.0).abs());
            capped += 1;
        }
    }
    let fn_hertz = hertz_force(u);
    eprintln!(
        "Mindlin: k_s = {:e} N/m, F_n = {fn_hertz:e} N at the start; worst normal \
         {worst_normal:e}, worst elastic {worst_elastic:e}, worst capped {worst_cap:e} ({capped} \
         steps sliding)",
        shear_stiffness(u)
    );
    assert!(capped > 1000);
    // Measured: 9e-16, 1.4e-13 and 6e-16.
    assert!(worst_normal < 1e-12);
    assert!(worst_elastic < 1e-11 && worst_cap < 1e-12);
    let (c, _, k) = sim.contacts().next().unwrap();
    assert!((c.normal_force(k, true) / hertz_force(last) - 1.0).abs() < 1e-12);
    assert!(c.is_sliding());
}

/// A held pair sheared at overlap U₁, then pressed along its normal to U₂ without sliding:
/// keeping the force, F_s stays; keeping the displacement (EDEM, LIGGGHTS), F_s = k_s(U₂)δ_s
/// grows by √(U₂/U₁).
#[test]
fn the_shear_history_keeps_the_force_or_the_displacement() {
    let (u1, v, dt) = (1e-6, 1e-4, 1e-6);
    let mut ends = Vec::new();
    for history in [ShearHistory::Force, ShearHistory::Displacement] {
        let mut cfg = hertz_config(dt);
        cfg.contact.friction = 0.5;
        if let StiffnessConvention::Hertz { shear_history, .. } = &mut cfg.contact.stiffness {
            *shear_history = history;
        }
        let mut balls = Balls::new();
        balls.push(1, DVec3::ZERO, RADIUS, DENSITY);
        balls.push(2, DVec3::new(2.0 * RADIUS - u1, 0.0, 0.0), RADIUS, DENSITY);
        for i in 0..2 {
            balls.fixity[i] = FIX_TRANSLATION | FIX_ROTATION;
        }
        balls.velocity[1] = DVec3::new(0.0, v, 0.0);
        let mut sim = Simulation::new(cfg, balls, vec![]).unwrap();
        // 1000 steps of shear (well below the cap), then 1000 of pressing along the normal
        // that doubles the overlap.
        sim.run(1000).unwrap();
        let parts = |sim: &Simulation| {
            let x = &sim.balls().position;
            let n = (x[1] - x[0]).normalize();
            let f = sim.balls().force[1];
            (
                (f - n * f.dot(n)).length(),
                2.0 * RADIUS - x[0].distance(x[1]),
                n,
            )
        };
        // A step's law acts at the overlap its step starts from: the press's first step at
        // u1b, its last at u2.
        let (fs1, u1b, n) = parts(&sim);
        sim.balls_mut().velocity[1] = -n * (u1 / (1000.0 * dt));
        sim.run(1).unwrap();
        let (fs1b, _, _) = parts(&sim);
        sim.run(998).unwrap();
        let (_, u2, _) = parts(&sim);
        sim.run(1).unwrap();
        let (fs2, _, _) = parts(&sim);
        eprintln!(
            "{history:?}: F_s {fs1:e} N after the shear, {fs2:e} N after pressing U {u1b:e} → \
             {u2:e} m"
        );
        ends.push((fs1, fs1b, fs2, u1b, u2));
    }
    let (_, fs1b, fs2, _, _) = ends[0];
    assert!(
        (fs2 / fs1b - 1.0).abs() < 1e-9,
        "force kept: {fs2} vs {fs1b}"
    );
    let (_, fs1b, fs2, u1b, u2) = ends[1];
    let expected = fs1b * (u2 / u1b).sqrt();
    assert!(
        (fs2 / expected - 1.0).abs() < 1e-9,
        "displacement kept: {fs2} vs {expected}"
    );
    assert!(u2 / u1b > 1.9, "pressed: {u1b} → {u2}");
}

/// Restitution of Tsuji's dashpot, m Ü = −h U^{3/2} − 2β√(m h) U^{1/4} U̇, from its dimensionless
/// form x'' = −x^{3/2} − 2β x^{1/4} x' (x in units of (m v²/h)^{2/5}), integrated by RK4.
fn tsuji_restitution(beta: f64) -> f64 {
    let f = |x: f64, y: f64| -x.max(0.0).powf(1.5) - 2.0 * beta * x.max(0.0).powf(0.25) * y;
    let (mut x, mut y, h) = (0.0_f64, 1.0_f64, 1e-5);
    loop {
        let (k1x, k1y) = (y, f(x, y));
        let (k2x, k2y) = (y + 0.5 * h * k1y, f(x + 0.5 * h * k1x, y + 0.5 * h * k1y));
        let (k3x, k3y) = (y + 0.5 * h * k2y, f(x + 0.5 * h * k2x, y + 0.5 * h * k2y));
        let (k4x, k4y) = (y + h * k3y, f(x + h * k3x, y + h * k3y));
        let (nx, ny) = (
            x + h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x),
            y + h / 6.0 * (k1y + 2.0 * k2y + 2.0 * k3y + k4y),
        );
        if nx < 0.0 {
            // The exit, interpolated linearly within the step.
            let s = x / (x - nx);
            return -(y + s * (ny - y));
        }
        (x, y) = (nx, ny);
    }
}

#[test]
fn tsuji_dashpot_gives_one_restitution_for_every_velocity() {
    let beta = 0.2;
    let reference = tsuji_restitution(beta);
    let mut measured = Vec::new();
    for v in [0.05, 0.5, 2.0] {
        let (_, tc) = impact(mass(), RADIUS, v);
        let dt = tc / 20_000.0;
        let mut cfg = hertz_config(dt);
        cfg.dashpot = Some(Dashpot {
            normal_ratio: beta,
            shear_ratio: 0.0,
            mode: DashpotMode::Full,
        });
        let mut balls = Balls::new();
        balls.push(1, DVec3::new(0.0, 0.0, RADIUS + 1e-7), RADIUS, DENSITY);
        balls.velocity[0] = DVec3::new(0.0, 0.0, -v);
        let walls = vec![plane(1, DVec3::ZERO, DVec3::Z, 1.0, 1.0, 0.0)];
        let mut sim = Simulation::new(cfg, balls, walls).unwrap();
        sim.run(30_000).unwrap();
        let e = sim.balls().velocity[0].z / v;
        eprintln!("Tsuji, β = {beta}: v = {v} m/s, e = {e:.6} (reference {reference:.6})");
        // The energy booked as the dashpot's is the kinetic energy lost.
        let lost = 0.5 * mass() * v * v * (1.0 - e * e);
        let en = sim.energy();
        assert!(
            (en.dashpot / lost - 1.0).abs() < 1e-3,
            "{} vs {lost}",
            en.dashpot
        );
        measured.push(e);
    }
    for e in &measured {
        assert!((e - reference).abs() < 5e-4, "{e} vs {reference}");
    }
    // Tsuji's form: the same e over a 40-fold range of velocities (a linear dashpot on the
    // Hertz spring would not).
    assert!((measured[0] - measured[2]).abs() < 1e-4, "{measured:?}");
}

#[test]
fn timestep_follows_the_tangent_stiffness_of_a_pressed_contact() {
    // A ball pressed 4 % of its radius into a wall, deeper than the reference overlap of 2 %.
    let u = 0.04 * RADIUS;
    let mut cfg = hertz_config(1e-9);
    cfg.timestep = Timestep::Auto { safety: 0.5 };
    let mut balls = Balls::new();
    balls.push(1, DVec3::new(0.0, 0.0, RADIUS - u), RADIUS, DENSITY);
    let walls = vec![plane(1, DVec3::ZERO, DVec3::Z, 1.0, 1.0, 0.0)];
    let sim = Simulation::new(cfg, balls, walls).unwrap();
    // The flat: k_n = dF/dU = 2E*√(R U), k_s = 8G*√(R U), G* = G/(2(2 − ν)).
    let kn = 2.0 * e_star() * (RADIUS * u).sqrt();
    let ks = 8.0 * G / (2.0 * (2.0 - NU)) * (RADIUS * u).sqrt();
    let m = mass();
    // Translation on k_n + k_s, rotation (I = 2mR²/5) on k_s R².
    let expected = (m / (kn + ks)).sqrt().min((0.4 * m / ks).sqrt());
    let (critical, ball) = sim.critical_timestep();
    eprintln!("critical {critical:e} s, expected {expected:e} s");
    assert_eq!(ball, Some(0));
    assert!((critical / expected - 1.0).abs() < 1e-12);
    assert!((sim.dt() / (0.5 * expected) - 1.0).abs() < 1e-12);
    // A fixed step above it is refused.
    let mut cfg = hertz_config(1.01 * expected);
    cfg.timestep = Timestep::Fixed(1.01 * expected);
    let mut balls = Balls::new();
    balls.push(1, DVec3::new(0.0, 0.0, RADIUS - u), RADIUS, DENSITY);
    let walls = vec![plane(1, DVec3::ZERO, DVec3::Z, 1.0, 1.0, 0.0)];
    let err = Simulation::new(cfg, balls, walls).err().expect("refused");
    assert!(matches!(err, EngineError::TimestepTooLarge { .. }), "{err}");
}

/// The 150 balls of [`hertz_pack`], friction `mu` on balls and walls, no damping, dropped into
/// their box for 60,000 steps of 1 µs: (residual, work of gravity) [J].
fn dropped_balance(mu: f64) -> (f64, f64) {
    let mut cfg = hertz_config(1e-6);
    cfg.gravity = DVec3::new(0.0, 0.0, -9.81);
    cfg.contact.friction = mu;
    let mut sim = Simulation::new(cfg, pack_balls(), box_walls(mu)).unwrap();
    sim.run(60_000).unwrap();
    let e = sim.energy();
    eprintln!(
        "dropped, μ = {mu}: residual {:e} J, gravity's work {:e} J, kinetic {:e} J, strain {:e} \
         J, slip {:e} J",
        e.residual(),
        e.body_work,
        e.kinetic,
        e.contact_strain,
        e.slip
    );
    (e.residual(), e.body_work)
}

#[test]
fn energy_balance_of_a_dropped_hertz_pack() {
    // Without friction the normal springs are a potential, (2/5)F_n U: the balance closes to the
    // leapfrog's error (measured 7e-6 of gravity's work; the tolerance 1e-4).
    let (residual, work) = dropped_balance(0.0);
    assert!(residual.abs() < 1e-4 * work, "{residual:e} of {work:e}");
    // With friction the shear spring keeps its force while its stiffness h_s √U changes with
    // the overlap: its energy |F_s|²/2k_s is not a potential, and the balance shows it
    // (measured 0.7 % of gravity's work here; the linear law's in a like drop, 0.1 %).
    let (residual, work) = dropped_balance(0.5);
    assert!(residual.abs() < 0.03 * work, "{residual:e} of {work:e}");
}

/// 150 balls of two sizes (1.9 and 1.5 mm), 0.1 mm apart on a lattice of 5 × 5 × 6.
fn pack_balls() -> Balls {
    let mut balls = Balls::new();
    let mut id = 1;
    for k in 0..6 {
        for j in 0..5 {
            for i in 0..5 {
                let r = if (i + j + k) % 2 == 0 { 0.0019 } else { 0.0015 };
                let p = DVec3::new(
                    0.0025 + 0.0035 * i as f64 + 1e-4 * (k % 3) as f64,
                    0.0025 + 0.0035 * j as f64,
                    0.0025 + 0.0035 * k as f64,
                );
                balls.push(id, p, r, DENSITY);
                id += 1;
            }
        }
    }
    balls
}

/// A box of five planes around [`pack_balls`], friction `mu` (their own stiffnesses are not
/// used by the Hertz law).
fn box_walls(mu: f64) -> Vec<Wall> {
    let l = 0.019;
    vec![
        plane(1, DVec3::ZERO, DVec3::Z, 1.0, 1.0, mu),
        plane(2, DVec3::ZERO, DVec3::X, 1.0, 1.0, mu),
        plane(3, DVec3::new(l, 0.0, 0.0), -DVec3::X, 1.0, 1.0, mu),
        plane(4, DVec3::ZERO, DVec3::Y, 1.0, 1.0, mu),
        plane(5, DVec3::new(0.0, l, 0.0), -DVec3::Y, 1.0, 1.0, mu),
    ]
}

/// A pack of 150 balls of two sizes under the Hertz law with friction, dashpots and gravity,
/// dropped into a box; bonded after 600 steps and then torn (its upper half thrown up).
fn hertz_pack(threads: usize, steps: u64) -> Simulation {
    let mut cfg = hertz_config(0.0);
    cfg.timestep = Timestep::Auto { safety: 0.5 };
    cfg.gravity = DVec3::new(0.0, 0.0, -9.81);
    cfg.contact.friction = 0.5;
    cfg.local_damping = 0.1;
    cfg.threads = threads;
    cfg.dashpot = Some(Dashpot {
        normal_ratio: 0.2,
        shear_ratio: 0.1,
        mode: DashpotMode::Full,
    });
    cfg.bond = Some(bond_model(0.5, 2e9, 1e9, 1e5, 1e5, 1.0));
    let mut sim = Simulation::new(cfg, pack_balls(), box_walls(0.3)).unwrap();
    sim.run(600).unwrap();
    sim.install_bonds(2e-4).unwrap();
    let b = sim.balls_mut();
    for i in 0..b.len() {
        if b.position[i].z > 0.011 {
            b.velocity[i].z += 2.0;
        }
    }
    sim.run(steps).unwrap();
    sim
}

#[test]
fn a_hertz_pack_is_bit_identical_across_threads_lanes_and_restarts() {
    let one = hertz_pack(1, 900);
    let two = hertz_pack(2, 900);
    assert_eq!(fingerprint(&one), fingerprint(&two));
    assert!(one.bonds().len() > 50, "bonds: {}", one.bonds().len());
    assert!(one.crack_count() > 5, "cracks: {}", one.crack_count());
    eprintln!(
        "Hertz pack: dt {:e} s, {} bonds, {} cracks",
        one.dt(),
        one.bonds().len(),
        one.crack_count()
    );
    soildem_engine::blocks::set_vector_lanes(false);
    let scalar = hertz_pack(1, 900);
    soildem_engine::blocks::set_vector_lanes(true);
    assert_eq!(fingerprint(&one), fingerprint(&scalar));
    // Restart: 400 steps, a checkpoint, 500 more.
    let dir = std::env::temp_dir().join(format!("soildem-hertz-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("half.ckpt");
    hertz_pack(1, 400).save_checkpoint(&path).unwrap();
    let mut resumed = Simulation::load_checkpoint(&path, None).unwrap();
    resumed.run(500).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(fingerprint(&one), fingerprint(&resumed));
}

#[test]
fn automatic_timestep_resolves_a_fast_impact() {
    // At 3 m/s this ball presses the wall 13 % of its radius deep, beyond the reference overlap
    // of 2 %: the automatic step is judged at that depth, from the ball's speed (2.1e-5 s
    // against 3.3e-5 s at 0.3 m/s). It is a stability limit, as the linear law's (which passes
    // a linear contact in about 5 steps): measured 13 and 8 steps in contact, the rebound
    // within 0.07 % and 2.8 %, the deepest overlap within 0.3 % and 1.8 %.
    for v in [0.3, 3.0] {
        let mut cfg = hertz_config(0.0);
        cfg.timestep = Timestep::Auto { safety: 0.8 };
        let mut balls = Balls::new();
        balls.push(1, DVec3::new(0.0, 0.0, RADIUS + 1e-4), RADIUS, DENSITY);
        balls.velocity[0] = DVec3::new(0.0, 0.0, -v);
        let walls = vec![plane(1, DVec3::ZERO, DVec3::Z, 1.0, 1.0, 0.0)];
        let mut sim = Simulation::new(cfg, balls, walls).unwrap();
        let (delta, tc) = impact(mass(), RADIUS, v);
        let dt = sim.dt();
        let overlap = |s: &Simulation| RADIUS - s.balls().position[0].z;
        let e0 = 0.5 * mass() * v * v;
        let steps = ((1e-4 / v + 2.0 * tc) / dt) as usize;
        let (touching, deepest, _) = watch(&mut sim, steps, overlap, e0);
        let rebound = sim.balls().velocity[0].z / v;
        eprintln!(
            "v = {v} m/s: dt {dt:e} s, δ/R = {:.4}, {touching} steps in contact (t_c {tc:e} s), \
             δ {deepest:e} m (Hertz {delta:e}), rebound {rebound:.6}",
            delta / RADIUS
        );
        assert!(touching >= 8, "{touching} steps");
        assert!((rebound - 1.0).abs() < 4e-2, "rebound {rebound}");
        assert!((deepest / delta - 1.0).abs() < 3e-2, "{deepest} vs {delta}");
    }
}
