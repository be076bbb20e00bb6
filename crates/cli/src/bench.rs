//! `soildem bench`: the speed benchmark that mirrors the LAMMPS/LIGGGHTS inputs in `bench/peers`.
//!
//! A settled pack (CSV `id,x,y,z,radius`, R = 3 mm, ρ = 2600 kg/m³) in a box of six planes at
//! x = 0, LX, y = 0, LY, z = 0, H (inward normals); linear contacts kn = 2e4 N/m, ks = 1e4 N/m,
//! μ = 0.6 (balls and walls alike); viscous dashpots for restitution e = 0.5, β_n = 0.2155 and
//! β_s = β_n/√2 (so c_s = c_n/2, the peers' γt = γn/2), the shear dashpot off while a contact slides
//! (so the shear force stays at the Coulomb limit, as in the peers' `hooke/history`); no local
//! damping; gravity (0, 0, −9.81) m/s²; Δt = 1e-5 s; energy tracking off. `--bonded` adds parallel
//! bonds on every pair within the bond gap, by default 0.1 mm as the lab's default material
//! (`--bond-gap`; 0 bonds the touching pairs alone, PFC5's default), with k̄n = 2e6 Pa/m,
//! k̄s = 1e6 Pa/m and unbreakable strengths 1e12 Pa.

use crate::convert::load_packing;
use anyhow::{bail, Context, Result};
use soildem_engine::{
    Balls, BondModel, BondStrength, DVec3, Dashpot, DashpotMode, EngineConfig, LinearModel,
    RollingModel, Simulation, StiffnessConvention, Timestep, Wall, WallShape,
};
use std::path::Path;
use std::time::Instant;

/// Options of `soildem bench`.
#[derive(Debug, Clone)]
pub struct BenchOptions {
    /// Box size along x [m].
    pub lx: f64,
    /// Box size along y [m].
    pub ly: f64,
    /// Box height along z [m].
    pub h: f64,
    /// Timed steps [-].
    pub steps: u64,
    /// Worker threads [-].
    pub threads: usize,
    /// Install parallel bonds.
    pub bonded: bool,
    /// Bond installation gap g_b of the bonded runs [m] (default [`BOND_GAP`]).
    pub bond_gap: f64,
    /// Untimed warm-up steps [-].
    pub warmup: u64,
    /// Rolling friction coefficient μ_r of every ball–ball and ball–wall contact [-] (0: no
    /// rolling resistance, the peers' model).
    pub rolling_friction: f64,
    /// Shear modulus G of the Hertz–Mindlin law instead of the linear springs [Pa] (ν =
    /// [`HERTZ_POISSON`]; 0: the linear law, the peers' model).
    pub hertz_shear_modulus: f64,
    /// Periodic boundaries on x and y over the box instead of its four side walls (the floor
    /// and the lid stay): what periodic boundaries cost.
    pub periodic: bool,
}

/// Poisson's ratio ν of the benchmark's Hertz runs [-].
pub const HERTZ_POISSON: f64 = 0.3;

/// Contact normal stiffness kn [N/m].
pub const KN: f64 = 2e4;
/// Contact shear stiffness ks [N/m].
pub const KS: f64 = 1e4;
/// Friction coefficient μ [-].
pub const MU: f64 = 0.6;
/// Timestep Δt [s].
pub const DT: f64 = 1e-5;
/// Ball density ρ [kg/m³].
pub const DENSITY: f64 = 2600.0;
/// Bond installation gap g_b of the bonded runs unless `--bond-gap` says otherwise [m]: the lab's
/// default material's.
pub const BOND_GAP: f64 = 1e-4;
/// Bond normal stiffness k̄n [Pa/m].
pub const BOND_KN: f64 = 2e6;
/// Bond shear stiffness k̄s [Pa/m].
pub const BOND_KS: f64 = 1e6;

/// Approximate heap memory of the model [bytes] (the engine's own estimate: ball vectors,
/// contacts, bonds, wall contacts and the derived per-step buffers).
pub fn model_bytes(sim: &Simulation) -> usize {
    sim.memory_bytes()
}

/// What one benchmark run measured.
#[derive(Debug, Clone, Copy)]
pub struct BenchResult {
    /// Number of balls N [-].
    pub n: usize,
    /// Worker threads [-].
    pub threads: usize,
    /// Parallel bonds installed.
    pub bonded: bool,
    /// Their installation gap g_b [m] (bonded runs).
    pub bond_gap: f64,
    /// Timed steps [-].
    pub steps: u64,
    /// Wall time of the timed steps [s].
    pub seconds: f64,
    /// Particle-steps per second, N × steps / seconds [1/s].
    pub psps: f64,
    /// Active ball–ball contacts (touching or bonded) at the end [-].
    pub contacts: usize,
    /// Approximate model memory per ball [bytes].
    pub bytes_per_ball: f64,
}

/// The balls of the pack file `pack` (density [`DENSITY`]).
pub fn load(pack: &Path) -> Result<Balls> {
    if !pack.is_file() {
        bail!(
            "pack file {} {} (--pack needs a CSV with the header id,x,y,z,radius)",
            pack.display(),
            if pack.is_dir() {
                "is a directory"
            } else {
                "not found"
            }
        );
    }
    let mut balls = Balls::new();
    load_packing(pack, DENSITY, &mut balls)?;
    Ok(balls)
}

/// Checks the box of `o`: `--lx`, `--ly`, `--h` finite and positive.
pub fn check_box(o: &BenchOptions) -> Result<()> {
    for (k, v) in [("--lx", o.lx), ("--ly", o.ly), ("--h", o.h)] {
        if !(v.is_finite() && v > 0.0) {
            bail!("invalid value for `{k}`: {v} (allowed: > 0 m)");
        }
    }
    Ok(())
}

/// Checks that every ball's centre lies in the box of `o` (the pack was made for another box
/// otherwise).
pub fn check_inside(balls: &Balls, o: &BenchOptions) -> Result<()> {
    let size = DVec3::new(o.lx, o.ly, o.h);
    let outside = (0..balls.len()).find(|&i| {
        let p = balls.position[i];
        p.cmplt(DVec3::ZERO).any() || p.cmpgt(size).any()
    });
    if let Some(i) = outside {
        let p = balls.position[i];
        bail!(
            "ball {} at [{}, {}, {}] m lies outside the box [0, {}] x [0, {}] x [0, {}] m of \
             --lx, --ly, --h (the pack needs the box it was made in; bench/README.md lists them)",
            balls.id[i],
            p.x,
            p.y,
            p.z,
            o.lx,
            o.ly,
            o.h
        );
    }
    Ok(())
}

/// Runs the benchmark on `balls` (the pack of `o`, already loaded) and prints the `RESULT` line
/// and a human-readable line to stdout.
pub fn run_one(balls: Balls, o: &BenchOptions) -> Result<BenchResult> {
    check_box(o)?;
    if !(o.bond_gap.is_finite() && o.bond_gap >= 0.0) {
        bail!(
            "invalid value for `--bond-gap`: {} (allowed: >= 0 m)",
            o.bond_gap
        );
    }
    if o.threads == 0 {
        bail!("invalid value for `--threads`: 0 (allowed: >= 1)");
    }
    if o.steps == 0 {
        bail!("invalid value for `--steps`: 0 (allowed: >= 1)");
    }
    check_inside(&balls, o)?;
    let n = balls.len();
    let t_setup = Instant::now();
    // The engine's errors name its own settings; here they are fixed, not options.
    let fixed = || {
        format!(
            "the benchmark's model (its timestep dt = {DT:e} s and overlap limit of 0.1 of the \
             smaller radius are fixed, not options of `soildem bench`)"
        )
    };
    let mut sim = model(balls, o, 0.0, MU).with_context(fixed)?;
    let mut bonds = 0;
    if o.bonded {
        bonds = sim.install_bonds(o.bond_gap).with_context(fixed)?;
        let (crit, _) = sim.critical_timestep();
        if DT > crit {
            bail!(
                "bonded bench with `--bond-gap` {}: dt = {DT:e} s exceeds the critical timestep \
                 {crit:.4e} s of the bonded pack (allowed: a smaller gap)",
                o.bond_gap
            );
        }
    }
    let setup = t_setup.elapsed().as_secs_f64();
    sim.run(o.warmup).with_context(fixed)?;
    let t0 = Instant::now();
    sim.run(o.steps).with_context(fixed)?;
    let seconds = t0.elapsed().as_secs_f64();
    let contacts = sim
        .contacts()
        .filter(|(c, b, _)| c.is_active() || b.is_bonded())
        .count();
    let bytes = model_bytes(&sim);
    let per_ball = bytes as f64 / n as f64;
    let psps = n as f64 * o.steps as f64 / seconds;
    let (crit, _) = sim.critical_timestep();
    let mut gap = if o.bonded {
        format!(" bond_gap={}", o.bond_gap)
    } else {
        String::new()
    };
    if o.rolling_friction > 0.0 {
        gap += &format!(" rolling_friction={}", o.rolling_friction);
    }
    if o.hertz_shear_modulus > 0.0 {
        gap += &format!(" hertz_shear_modulus={}", o.hertz_shear_modulus);
    }
    if o.periodic {
        gap += " periodic=xy";
    }
    println!(
        "RESULT n={n} threads={} bonded={} steps={} seconds={seconds:.6} psps={psps:.6e} contacts={contacts} bytes_per_ball={per_ball:.0} lanes={}{gap}",
        o.threads, o.bonded, o.steps, soildem_engine::blocks::lane_width()
    );
    println!(
        "soildem bench: {n} balls, {bonds} bonds, {contacts} active ball-ball contacts, {} warm-up + {} timed steps \
         on {} thread(s) in {seconds:.3} s = {:.3} M particle-steps/s; setup {setup:.3} s; dt = {DT:e} s \
         (critical {crit:.3e} s); model memory ~{:.1} MiB ({per_ball:.0} B/ball)",
        o.warmup,
        o.steps,
        o.threads,
        psps / 1e6,
        bytes as f64 / (1024.0 * 1024.0)
    );
    Ok(BenchResult {
        n,
        threads: o.threads,
        bonded: o.bonded,
        bond_gap: o.bond_gap,
        steps: o.steps,
        seconds,
        psps,
        contacts,
        bytes_per_ball: per_ball,
    })
}

/// The benchmark's model of `balls` in the box of `o` (bonds not yet installed), with local
/// damping α `local_damping` [-] and friction coefficient μ `friction` [-] (0 and [`MU`] for the
/// timed runs).
pub(crate) fn model(
    balls: Balls,
    o: &BenchOptions,
    local_damping: f64,
    friction: f64,
) -> Result<Simulation> {
    let beta = Dashpot::ratio_for_restitution(0.5);
    let config = EngineConfig {
        timestep: Timestep::Fixed(DT),
        gravity: DVec3::new(0.0, 0.0, -9.81),
        local_damping,
        dashpot: Some(Dashpot {
            normal_ratio: beta,
            shear_ratio: beta * std::f64::consts::FRAC_1_SQRT_2,
            mode: DashpotMode::NoShearWhileSliding,
        }),
        contact: LinearModel {
            stiffness: if o.hertz_shear_modulus > 0.0 {
                StiffnessConvention::Hertz {
                    shear_modulus: o.hertz_shear_modulus,
                    poisson: HERTZ_POISSON,
                    shear_history: soildem_engine::ShearHistory::Force,
                }
            } else {
                StiffnessConvention::Contact { kn: KN, ks: KS }
            },
            friction,
        },
        bond: o.bonded.then_some(BondModel {
            radius_multiplier: 1.0,
            kn: BOND_KN,
            ks: BOND_KS,
            strength: BondStrength::Pfc4 {
                normal_strength: 1e12,
                shear_strength: 1e12,
            },
            moment_factor: 1.0,
        }),
        rolling: (o.rolling_friction > 0.0).then_some(RollingModel {
            friction: o.rolling_friction,
        }),
        detection_margin: if o.bonded { o.bond_gap } else { 0.0 },
        skin: None,
        density_scaling: false,
        track_energy: false,
        max_overlap_ratio: 0.1,
        threads: o.threads,
        seed: 1,
        domain: None,
        periodic: o.periodic.then_some(soildem_engine::Periodic {
            x: Some([0.0, o.lx]),
            y: Some([0.0, o.ly]),
            z: None,
            ..Default::default()
        }),
    };
    let plane = |id: u64, point: DVec3, normal: DVec3| {
        let mut wall = Wall::new(id, WallShape::Plane { point, normal }, KN, KS, friction);
        wall.rolling_friction = o.rolling_friction;
        wall
    };
    let mut walls = vec![
        plane(1, DVec3::ZERO, DVec3::X),
        plane(2, DVec3::new(o.lx, 0.0, 0.0), -DVec3::X),
        plane(3, DVec3::ZERO, DVec3::Y),
        plane(4, DVec3::new(0.0, o.ly, 0.0), -DVec3::Y),
        plane(5, DVec3::ZERO, DVec3::Z),
        plane(6, DVec3::new(0.0, 0.0, o.h), -DVec3::Z),
    ];
    if o.periodic {
        walls.drain(..4);
    }
    Simulation::new(config, balls, walls).context("bench model")
}
