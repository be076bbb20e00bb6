//! Shared builders for the engine's analytic tests.
#![allow(dead_code)]

use soildem_engine::*;

/// A config with no gravity, no damping, contact-level stiffnesses and a fixed timestep.
pub fn config(kn: f64, ks: f64, mu: f64, dt: f64) -> EngineConfig {
    EngineConfig {
        timestep: Timestep::Fixed(dt),
        gravity: DVec3::ZERO,
        local_damping: 0.0,
        contact: LinearModel {
            stiffness: StiffnessConvention::Contact { kn, ks },
            friction: mu,
        },
        ..EngineConfig::default()
    }
}

/// An infinite plane wall.
pub fn plane(id: u64, point: DVec3, normal: DVec3, kn: f64, ks: f64, mu: f64) -> Wall {
    Wall::new(id, WallShape::Plane { point, normal }, kn, ks, mu)
}

/// A tube about the x axis through the origin, radius `rc`, half length 0.05 m, the balls
/// inside (a trough, a drum).
pub fn x_tube(rc: f64, kn: f64, ks: f64, mu: f64) -> Wall {
    let shape = WallShape::Cylinder {
        center: DVec3::ZERO,
        axis: DVec3::X,
        radius: rc,
        half_length: 0.05,
        inside: true,
    };
    Wall::new(1, shape, kn, ks, mu)
}

/// Bond model with PFC4 strengths.
pub fn bond_model(lambda: f64, kn: f64, ks: f64, sn: f64, ss: f64, beta: f64) -> BondModel {
    BondModel {
        radius_multiplier: lambda,
        kn,
        ks,
        strength: BondStrength::Pfc4 {
            normal_strength: sn,
            shear_strength: ss,
        },
        moment_factor: beta,
    }
}

/// Ball radius of the test packs [m].
pub const R: f64 = 0.003;
/// Ball density of the test packs [kg/m³].
pub const RHO: f64 = 2600.0;

/// A small bonded pack in a box with gravity: used for determinism and restart checks.
pub fn pack_sim(threads: usize) -> Simulation {
    let cfg = pack_config(threads);
    let mut balls = Balls::new();
    let mut id = 1;
    // A jittered cubic lattice, deterministic.
    let mut h: u64 = 12345;
    let mut rnd = || {
        h ^= h << 13;
        h ^= h >> 7;
        h ^= h << 17;
        (h % 1000) as f64 / 1000.0 - 0.5
    };
    for k in 0..10 {
        for j in 0..8 {
            for i in 0..8 {
                let p = DVec3::new(
                    0.004 + 0.0062 * i as f64 + 2e-4 * rnd(),
                    0.004 + 0.0062 * j as f64 + 2e-4 * rnd(),
                    0.004 + 0.0062 * k as f64,
                );
                let r = R * (1.0 + 0.05 * rnd());
                balls.push(id, p, r, RHO);
                id += 1;
            }
        }
    }
    let mut sim = Simulation::new(cfg, balls, pack_box()).unwrap();
    sim.run(3000).unwrap();
    sim.install_bonds(2e-4).unwrap();
    sim
}

/// The test packs' model: the linear law (μ = 0.6), gravity, local damping 0.3, bonds of
/// λ̄ = 0.5 for `install_bonds`, on `threads` threads.
pub fn pack_config(threads: usize) -> EngineConfig {
    let mut cfg = config(2e4, 1e4, 0.6, 1e-5);
    cfg.gravity = DVec3::new(0.0, 0.0, -9.81);
    cfg.local_damping = 0.3;
    cfg.threads = threads;
    cfg.bond = Some(bond_model(0.5, 2e6, 1e6, 8e3, 4e3, 1.0));
    cfg
}

/// The test packs' open box: a floor and four sides, 53 mm square, μ = 0.3.
pub fn pack_box() -> Vec<Wall> {
    let l = 0.053;
    vec![
        plane(1, DVec3::ZERO, DVec3::Z, 2e4, 1e4, 0.3),
        plane(2, DVec3::ZERO, DVec3::X, 2e4, 1e4, 0.3),
        plane(3, DVec3::new(l, 0.0, 0.0), -DVec3::X, 2e4, 1e4, 0.3),
        plane(4, DVec3::ZERO, DVec3::Y, 2e4, 1e4, 0.3),
        plane(5, DVec3::new(0.0, l, 0.0), -DVec3::Y, 2e4, 1e4, 0.3),
    ]
}

/// Bits of every ball state, bond normal force and the slip energy.
pub fn fingerprint(sim: &Simulation) -> Vec<u64> {
    let b = sim.balls();
    let mut v = Vec::new();
    for i in 0..b.len() {
        for q in [
            b.position[i],
            b.velocity[i],
            b.angular_velocity[i],
            b.force[i],
        ] {
            v.extend([q.x.to_bits(), q.y.to_bits(), q.z.to_bits()]);
        }
    }
    for (_, _, bond) in sim.bonds() {
        v.push(bond.fn_.to_bits());
    }
    v.push(sim.energy().slip.to_bits());
    v
}

/// A square platen of half size 0.05 m centred on the z axis at height `z`, facing down onto the
/// balls, of mass `mass` [kg] free in all directions, with k_n = `kn`, k_s = k_n/2, no friction.
pub fn platen(z: f64, mass: f64, kn: f64) -> Wall {
    let shape = WallShape::Rectangle {
        center: DVec3::new(0.0, 0.0, z),
        normal: -DVec3::Z,
        axis_u: DVec3::X,
        half_u: 0.05,
        half_v: 0.05,
    };
    let mut w = Wall::new(1, shape, kn, 0.5 * kn, 0.0);
    w.body = Some(WallBody::new(mass));
    w
}

/// The cube [0, 0.1]³ as 12 triangles, counter-clockwise seen from outside.
pub fn cube_facets() -> Vec<[DVec3; 3]> {
    let c = |i: u8| {
        let b = |k: u8| if (i >> k) & 1 == 1 { 0.1 } else { 0.0 };
        DVec3::new(b(0), b(1), b(2))
    };
    // Each face as four corners counter-clockwise from outside (bits x = 1, y = 2, z = 4).
    let faces = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    faces
        .iter()
        .flat_map(|f| [[f[0], f[1], f[2]], [f[0], f[2], f[3]]])
        .map(|t| t.map(c))
        .collect()
}

/// n³ balls of radius `r` and density `rho` jittered (by up to ±0.04r, a fixed pattern) about a
/// simple cubic lattice of spacing `a` that fills [0, n·a]³; ids 100k + 10j + i.
pub fn jittered_lattice(n: usize, a: f64, r: f64, rho: f64) -> Balls {
    let mut balls = Balls::new();
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                let jitter = |s: usize| 0.02 * r * (((i * 7 + j * 3 + k * 5 + s) % 5) as f64 - 2.0);
                let p = DVec3::new(
                    (i as f64 + 0.5) * a + jitter(0),
                    (j as f64 + 0.5) * a + jitter(1),
                    (k as f64 + 0.5) * a + jitter(2),
                );
                balls.push((100 * k + 10 * j + i) as u64, p, r, rho);
            }
        }
    }
    balls
}

/// 5³ balls (R = 1 mm, 2600 kg/m³) jittered about a lattice of spacing 2.05R in a cell periodic
/// on x, y and z, pressed for 1,500 steps of 1 µs at the strain rates `rate` [1/s] (k_n = 1e5,
/// k_s = 5e4 N/m, μ = 0.5, local damping 0.7), then bonded on every pair within 10 µm
/// (k̄_n = 1e9, k̄_s = 5e8 Pa/m, strengths 2e5 Pa); `threads` worker threads.
pub fn pressed_bonded_cube(threads: usize, rate: [f64; 3]) -> Simulation {
    let (n, r) = (5, 0.001);
    let a = 2.05 * r;
    let l = a * n as f64;
    let mut cfg = config(1e5, 5e4, 0.5, 1e-6);
    cfg.threads = threads;
    cfg.local_damping = 0.7;
    cfg.bond = Some(bond_model(1.0, 1e9, 5e8, 2e5, 2e5, 1.0));
    cfg.periodic = Some(Periodic {
        x: Some([0.0, l]),
        y: Some([0.0, l]),
        z: Some([0.0, l]),
        strain_rate: rate,
        ..Default::default()
    });
    let balls = jittered_lattice(n, a, r, 2600.0);
    let mut sim = Simulation::new(cfg, balls, vec![]).unwrap();
    sim.run(1500).unwrap();
    sim.install_bonds(1e-5).unwrap();
    sim
}

/// Held balls of radius `r` and density `rho` (translation and rotation fixed, so their velocities,
/// a deforming cell's fluctuations, stay 0): the pairs `(x_a, x_b)`, ids 1, 2, 3, ..., bonded where
/// they touch (gap 1e-9 m; every pair must be).
pub fn held_bonded_pairs(
    cfg: EngineConfig,
    pairs: &[(DVec3, DVec3)],
    r: f64,
    rho: f64,
) -> Simulation {
    let mut balls = Balls::new();
    for (k, (a, b)) in pairs.iter().enumerate() {
        for (j, p) in [a, b].into_iter().enumerate() {
            let i = balls.push((2 * k + j) as u64 + 1, *p, r, rho);
            balls.fixity[i] = FIX_TRANSLATION | FIX_ROTATION;
        }
    }
    let mut sim = Simulation::new(cfg, balls, vec![]).unwrap();
    sim.install_bonds(1e-9).unwrap();
    assert_eq!(sim.intact_bond_count(), pairs.len());
    sim
}
