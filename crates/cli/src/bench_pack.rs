//! Making a benchmark pack: a loose lattice let fall and settled under the benchmark's physics
//! (`soildem bench --lattice N --settle STEPS --write-pack FILE`), or any pack settled further
//! (`--pack FILE --settle ...`). This is how `bench/packs/settled200000.csv` is made
//! (bench/README.md); the suite makes it the same way when the file is absent.

use crate::bench::{model, BenchOptions, DENSITY, MU};
use anyhow::{bail, Context, Result};
use soildem_engine::{Balls, DVec3, Simulation};
use soildem_lab::genesis::MAX_SPECIMEN_BALLS;
use std::path::Path;

/// Least gap of [`lattice`] between balls and to the walls [m].
pub const LATTICE_CLEAR: f64 = 1e-4;
/// Largest shift of a [`lattice`] ball along each axis [m].
pub const LATTICE_JITTER: f64 = 5e-5;
/// Friction coefficient μ while the balls fall in [`settle`] [-]: low, so that they pack densely
/// (the 200,000-ball pack then holds 2.40 contacts a ball, the 20,000-ball pack 2.45).
pub const FALL_FRICTION: f64 = 0.2;
/// Local damping α of the second half of [`settle`] [-]: PFC's default.
pub const SETTLE_DAMPING: f64 = 0.7;
/// Side of the columns along which [`column_order`] numbers a pack [m]: the 20,000-ball box's.
pub const COLUMN: f64 = 0.1575;

/// The standard 200,000-ball pack: [`lattice`] in its box, [`settle`]d for this many steps [-].
pub const STANDARD_SETTLE_STEPS: u64 = 30_000;

/// `n` balls of radius `r` [m] on a jittered simple cubic lattice filling the box of `o` from
/// the floor up (x fastest, then y, then z; the top layer may be partial): every ball at least
/// [`LATTICE_CLEAR`] from its neighbours and the walls, each shifted along each axis by up to
/// [`LATTICE_JITTER`] by a fixed pseudo-random sequence, so the lattice is always the same. The
/// start from which [`settle`] makes a pack; ids 1..n.
pub fn lattice(n: usize, r: f64, o: &BenchOptions) -> Result<Balls> {
    crate::bench::check_box(o)?;
    let lo = r + LATTICE_CLEAR + LATTICE_JITTER;
    let pitch = 2.0 * r + LATTICE_CLEAR + 2.0 * LATTICE_JITTER;
    // Counted in f64 (a box of kilometres must not overflow an integer), capped at the most balls
    // a model may hold.
    let count = |len: f64| (((len - 2.0 * lo) / pitch).floor() + 1.0).max(0.0);
    let (nx, ny, nz) = (count(o.lx), count(o.ly), count(o.h));
    let fits = (nx * ny * nz).min(MAX_SPECIMEN_BALLS);
    if n as f64 > fits || n == 0 {
        bail!(
            "invalid value for `--lattice`: {n} (allowed: 1 to {fits:.0} balls of radius {r} m in \
             this box; at most {MAX_SPECIMEN_BALLS:.0} in any box)"
        );
    }
    let (nx, ny) = (nx as usize, ny as usize);
    let layer = nx.saturating_mul(ny);
    let nz = n.div_ceil(layer);
    let step = |len: f64, k: usize| {
        if k > 1 {
            (len - 2.0 * lo) / (k - 1) as f64
        } else {
            0.0
        }
    };
    let (sx, sy, sz) = (step(o.lx, nx), step(o.ly, ny), step(o.h, nz));
    // xorshift64: a fixed sequence in [-1, 1).
    let mut state: u64 = 0x2545_f491_4f6c_dd1d;
    let mut rnd = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    };
    let mut balls = Balls::new();
    for k in 0..n {
        let (ix, iy, iz) = (k % nx, k / nx % ny, k / layer);
        let x = lo + ix as f64 * sx + LATTICE_JITTER * rnd();
        let y = lo + iy as f64 * sy + LATTICE_JITTER * rnd();
        let z = lo + iz as f64 * sz + LATTICE_JITTER * rnd();
        balls.push(k as u64 + 1, DVec3::new(x, y, z), r, DENSITY);
    }
    Ok(balls)
}

/// What [`settle`] did.
#[derive(Debug, Clone, Copy)]
pub struct Settled {
    /// Active ball–ball contacts after the fall and at the end [-].
    pub contacts: (usize, usize),
    /// Largest ball speed at the end [m/s].
    pub max_speed: f64,
    /// Kinetic energy at the end [J].
    pub kinetic: f64,
}

/// Settles `balls` in the box of `o` (no bonds) for `steps` steps: the first half with friction
/// [`FALL_FRICTION`] and no local damping (the benchmark's dashpots take the impacts), so that
/// loose balls fall at g and pack densely; the second half from rest with the benchmark's
/// friction [`MU`] and local damping [`SETTLE_DAMPING`]. Returns the balls at rest, numbered
/// 1..N in [`column_order`]. Deterministic: any thread count gives the same bits. `progress` is
/// told the steps done and the total every 1,000 steps.
pub fn settle(
    balls: Balls,
    o: &BenchOptions,
    steps: u64,
    progress: &mut dyn FnMut(u64, u64),
) -> Result<(Balls, Settled)> {
    crate::bench::check_box(o)?;
    if steps < 2 {
        bail!("invalid value for `--settle`: {steps} (allowed: >= 2 steps)");
    }
    let o = BenchOptions {
        bonded: false,
        ..o.clone()
    };
    let active = |sim: &Simulation| sim.contacts().filter(|(c, _, _)| c.is_active()).count();
    let fall = steps / 2;
    let mut done = 0;
    let mut run = |sim: &mut Simulation, n: u64| -> Result<()> {
        let end = done + n;
        while done < end {
            let chunk = (end - done).min(1000);
            sim.run(chunk)?;
            done += chunk;
            progress(done, steps);
        }
        Ok(())
    };
    let mut sim = model(balls, &o, 0.0, FALL_FRICTION)?;
    run(&mut sim, fall)?;
    let after_fall = active(&sim);
    let mut fallen = sim.balls().clone();
    fallen.velocity.fill(DVec3::ZERO);
    fallen.angular_velocity.fill(DVec3::ZERO);
    let mut sim = model(fallen, &o, SETTLE_DAMPING, MU)?;
    run(&mut sim, steps - fall)?;
    let b = sim.balls();
    let kinetic = (0..b.len())
        .map(|i| {
            0.5 * b.mass[i] * b.velocity[i].length_squared()
                + 0.5 * b.inertia[i] * b.angular_velocity[i].length_squared()
        })
        .sum();
    let settled = Settled {
        contacts: (after_fall, active(&sim)),
        max_speed: b.velocity.iter().map(|v| v.length()).fold(0.0, f64::max),
        kinetic,
    };
    let mut out = Balls::new();
    let d = 2.0 * b.radius.iter().fold(0.0_f64, |a, &r| a.max(r));
    // A periodic pack's balls may stand up to half a skin outside the cell: brought in.
    let mut at = b.position.clone();
    if o.periodic {
        for p in &mut at {
            (p.x, p.y) = (p.x.rem_euclid(o.lx), p.y.rem_euclid(o.ly));
        }
    }
    for (k, i) in column_order(&at, d).into_iter().enumerate() {
        out.push(k as u64 + 1, at[i], b.radius[i], DENSITY);
    }
    Ok((out, settled))
}

/// The order in which a benchmark pack numbers its balls: by columns of [`COLUMN`] × [`COLUMN`]
/// (along x, then y), and inside a column by layers of thickness `d` [m] (one ball diameter),
/// rows of width `d` along y, and x: so balls that touch lie close in number, as in the 20,000-ball
/// pack's own order. A permutation of `0..pos.len()`.
pub fn column_order(pos: &[DVec3], d: f64) -> Vec<usize> {
    let cell = |v: f64, size: f64| (v / size).floor() as i64;
    let key = |p: DVec3| {
        (
            cell(p.x, COLUMN),
            cell(p.y, COLUMN),
            cell(p.z, d),
            cell(p.y, d),
        )
    };
    let mut order: Vec<usize> = (0..pos.len()).collect();
    order.sort_by(|&a, &b| {
        key(pos[a])
            .cmp(&key(pos[b]))
            .then(pos[a].x.total_cmp(&pos[b].x))
    });
    order
}

/// Writes `balls` as a pack CSV (`id,x,y,z,radius`, every number as the shortest decimal that
/// reads back to the same bits), atomically: the file appears complete or not at all.
pub fn write_pack(balls: &Balls, path: &Path) -> Result<()> {
    let text = soildem_engine::packing::packing_csv(&balls.id, &balls.position, &balls.radius);
    soildem_engine::checkpoint::write_atomic(path, text.as_bytes())
        .with_context(|| format!("cannot write pack file {}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn box_of(lx: f64, ly: f64, h: f64) -> BenchOptions {
        BenchOptions {
            lx,
            ly,
            h,
            steps: 1,
            threads: 1,
            bonded: false,
            bond_gap: 0.0,
            warmup: 0,
            rolling_friction: 0.0,
            hertz_shear_modulus: 0.0,
            periodic: false,
        }
    }

    #[test]
    fn the_lattice_keeps_its_clearances_and_is_always_the_same() {
        let o = box_of(0.05, 0.04, 0.06);
        let (r, n) = (0.003, 150);
        let a = lattice(n, r, &o).unwrap();
        assert_eq!(a.len(), n);
        assert_eq!(a.position, lattice(n, r, &o).unwrap().position);
        for (i, p) in a.position.iter().enumerate() {
            for (lo, hi) in [(p.x, o.lx - p.x), (p.y, o.ly - p.y), (p.z, o.h - p.z)] {
                assert!(
                    lo.min(hi) >= r + LATTICE_CLEAR,
                    "ball {i} at {p} near a wall"
                );
            }
            for q in &a.position[i + 1..] {
                assert!(p.distance(*q) >= 2.0 * r + LATTICE_CLEAR, "{p} and {q}");
            }
        }
        // Jittered: the first row's balls are off the lattice plane, each its own way.
        assert_ne!(a.position[0].z, a.position[1].z);
        assert!((a.position[0].z - (r + LATTICE_CLEAR + LATTICE_JITTER)).abs() > 0.0);
        // Too many for the box: refused, naming the option and the limit.
        let err = lattice(10_000, r, &o).unwrap_err().to_string();
        assert!(
            err.contains("`--lattice`") && err.contains("10000"),
            "{err}"
        );
        // A box of kilometres is counted without overflow: the cap on any model is what refuses,
        // and a vast box takes a few balls without panicking.
        let err = lattice(20_000_000, r, &box_of(1e4, 1e4, 1e4))
            .unwrap_err()
            .to_string();
        assert!(err.contains("at most 10000000"), "{err}");
        assert_eq!(
            lattice(5, r, &box_of(1e300, 1e300, 1e300)).unwrap().len(),
            5
        );
    }

    #[test]
    fn column_order_is_a_permutation_by_columns_then_layers() {
        let d = 0.006;
        let pos = [
            DVec3::new(0.2, 0.01, 0.001),  // second column along x
            DVec3::new(0.01, 0.01, 0.013), // first column, third layer
            DVec3::new(0.02, 0.01, 0.001), // first column, first layer, after the next in x
            DVec3::new(0.01, 0.01, 0.002), // first column, first layer
            DVec3::new(0.01, 0.02, 0.001), // first column, first layer, next row
            DVec3::new(0.01, 0.2, 0.001),  // first x column, second y column
        ];
        assert_eq!(column_order(&pos, d), vec![3, 2, 4, 1, 5, 0]);
    }
}
