//! Minimal engine-only timing of a settled pack (the full benchmark is `soildem bench`).
//! Usage: cargo run --release -p soildem-engine --example pack_bench -- PACK.csv L H STEPS THREADS [bonded]
use soildem_engine::*;
use std::time::Instant;

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let text = std::fs::read_to_string(&a[1]).expect("pack");
    let (l, h): (f64, f64) = (a[2].parse().unwrap(), a[3].parse().unwrap());
    let steps: u64 = a[4].parse().unwrap();
    let threads: usize = a[5].parse().unwrap();
    let bonded = a.get(6).is_some_and(|s| s == "bonded");
    let mut balls = Balls::new();
    for line in text.lines().skip(1) {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        balls.push(v[0] as u64, DVec3::new(v[1], v[2], v[3]), v[4], 2600.0);
    }
    let cfg = EngineConfig {
        timestep: Timestep::Fixed(1e-5),
        gravity: DVec3::new(0.0, 0.0, -9.81),
        local_damping: 0.0,
        dashpot: Some(Dashpot {
            normal_ratio: Dashpot::ratio_for_restitution(0.5),
            shear_ratio: 0.5 * Dashpot::ratio_for_restitution(0.5),
            mode: DashpotMode::Full,
        }),
        contact: LinearModel {
            stiffness: StiffnessConvention::Contact { kn: 2e4, ks: 1e4 },
            friction: 0.6,
        },
        bond: Some(BondModel {
            radius_multiplier: 1.0,
            kn: 2e6,
            ks: 1e6,
            strength: BondStrength::Pfc4 {
                normal_strength: 1e12,
                shear_strength: 1e12,
            },
            moment_factor: 1.0,
        }),
        track_energy: false,
        threads,
        ..EngineConfig::default()
    };
    let p = |id, point, normal| Wall::new(id, WallShape::Plane { point, normal }, 2e4, 1e4, 0.6);
    let walls = vec![
        p(1, DVec3::ZERO, DVec3::X),
        p(2, DVec3::new(l, 0.0, 0.0), -DVec3::X),
        p(3, DVec3::ZERO, DVec3::Y),
        p(4, DVec3::new(0.0, l, 0.0), -DVec3::Y),
        p(5, DVec3::ZERO, DVec3::Z),
        p(6, DVec3::new(0.0, 0.0, h), -DVec3::Z),
    ];
    let mut sim = Simulation::new(cfg, balls, walls).unwrap();
    if bonded {
        let nb = sim.install_bonds(1e-4).unwrap();
        eprintln!("bonds {nb}");
    }
    sim.run(20).unwrap();
    let t = Instant::now();
    sim.run(steps).unwrap();
    let s = t.elapsed().as_secs_f64();
    let n = sim.balls().len() as f64;
    println!("n={} threads={threads} bonded={bonded} steps={steps} s={s:.3} psps={:.3e} pairs={} rebuilds={}", n, n * steps as f64 / s, sim.state.contacts.len(), sim.state.rebuilds);
}
