//! Contact detection: a cell list with a skin (physics.md §1.1 step 2).
//!
//! Candidate pairs are all ball pairs closer than R_A + R_B + margin + skin. The list is rebuilt only
//! when some ball (or wall) has moved far enough to make a new pair possible. The new candidate list is
//! merged with the old arena so that every surviving contact keeps its history; intact bonds are kept
//! whatever the distance. Output order is (end1, end2) ascending, independent of the thread count.

use crate::contacts::{BallContact, Coefficients, Tally, WallContact, HAS_BOND};
use crate::law::bond::Bond;
use crate::law::linear::StiffnessConvention;
use crate::walls::Wall;
use glam::DVec3;
use rayon::prelude::*;

/// Candidate ball–ball pairs (i < j) within `R_i + R_j + extra`, sorted by (i, j).
pub fn candidate_pairs(x: &[DVec3], r: &[f64], extra: f64) -> Vec<(u32, u32)> {
    let n = x.len();
    if n < 2 {
        return Vec::new();
    }
    let rmax = r.iter().cloned().fold(0.0, f64::max);
    let cell = (2.0 * rmax + extra).max(1e-12);
    let (mut lo, mut hi) = (x[0], x[0]);
    for p in x {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    // Limit the grid to ~8 cells per ball on very sparse scenes.
    let mut size = cell;
    let cap = (8 * n).max(64) as f64;
    while ((hi - lo) / size + DVec3::ONE).element_product() > cap {
        size *= 1.5;
    }
    let dims = ((hi - lo) / size).floor().as_uvec3() + glam::UVec3::ONE;
    let (nx, ny, nz) = (dims.x as usize, dims.y as usize, dims.z as usize);
    let cell_of = |p: DVec3| -> (usize, usize, usize) {
        let c = ((p - lo) / size).floor();
        (
            (c.x as usize).min(nx - 1),
            (c.y as usize).min(ny - 1),
            (c.z as usize).min(nz - 1),
        )
    };
    let flat = |(i, j, k): (usize, usize, usize)| (k * ny + j) * nx + i;
    // Counting sort of balls into cells (stable: ascending index inside a cell).
    let ncell = nx * ny * nz;
    let mut start = vec![0u32; ncell + 1];
    let cells: Vec<usize> = x.iter().map(|p| flat(cell_of(*p))).collect();
    for &c in &cells {
        start[c + 1] += 1;
    }
    for c in 0..ncell {
        start[c + 1] += start[c];
    }
    let mut fill = start.clone();
    let mut sorted = vec![0u32; n];
    for (i, &c) in cells.iter().enumerate() {
        sorted[fill[c] as usize] = i as u32;
        fill[c] += 1;
    }
    const CHUNK: usize = 512;
    let chunks: Vec<Vec<(u32, u32)>> = (0..n.div_ceil(CHUNK))
        .into_par_iter()
        .map(|ch| {
            let mut out = Vec::new();
            let mut row: Vec<u32> = Vec::new();
            for i in ch * CHUNK..((ch + 1) * CHUNK).min(n) {
                let (ci, cj, ck) = cell_of(x[i]);
                row.clear();
                for dk in ck.saturating_sub(1)..=(ck + 1).min(nz - 1) {
                    for dj in cj.saturating_sub(1)..=(cj + 1).min(ny - 1) {
                        for di in ci.saturating_sub(1)..=(ci + 1).min(nx - 1) {
                            let c = flat((di, dj, dk));
                            for &j in &sorted[start[c] as usize..start[c + 1] as usize] {
                                if (j as usize) <= i {
                                    continue;
                                }
                                let cut = r[i] + r[j as usize] + extra;
                                if x[i].distance_squared(x[j as usize]) < cut * cut {
                                    row.push(j);
                                }
                            }
                        }
                    }
                }
                row.sort_unstable();
                out.extend(row.iter().map(|&j| (i as u32, j)));
            }
            out
        })
        .collect();
    chunks.concat()
}

/// Merges the new candidate list with the old arena (both sorted by (a, b)). Surviving pairs keep their
/// history; old pairs with an intact bond are kept even when they left the candidate list; old pairs
/// with a broken bond that leave are returned in `dropped_bonds` so their crack state is not lost.
#[allow(clippy::too_many_arguments)]
pub fn merge_ball_contacts(
    old: &[BallContact],
    old_bonds: &[Bond],
    old_tallies: &[Tally],
    old_coefficients: &[Coefficients],
    pairs: &[(u32, u32)],
    x: &[DVec3],
    r: &[f64],
    model: &StiffnessConvention,
    friction: f64,
    dropped_bonds: &mut Vec<(u32, u32, Bond)>,
    dropped_energy: &mut (f64, f64),
) -> (Vec<BallContact>, Vec<Bond>, Vec<Tally>, Vec<Coefficients>) {
    let mut out = Vec::with_capacity(pairs.len() + 16);
    let mut bonds = Vec::with_capacity(pairs.len() + 16);
    let mut tallies = Vec::with_capacity(pairs.len() + 16);
    let mut coefficients = Vec::with_capacity(pairs.len() + 16);
    let (mut i, mut j) = (0, 0);
    let fresh = |(a, b): (u32, u32)| {
        let (ra, rb) = (r[a as usize], r[b as usize]);
        let (kn, ks) = model.ball_ball(ra, rb);
        let mut c = BallContact::new(a, b);
        let d = x[b as usize] - x[a as usize];
        c.normal = d.normalize_or(DVec3::X);
        c.gap = d.length() - ra - rb;
        (c, Coefficients::new(kn, ks, friction))
    };
    // Past its end, a list reads as (u32::MAX, u32::MAX), after every real pair (a < b).
    const END: (u32, u32) = (u32::MAX, u32::MAX);
    while i < old.len() || j < pairs.len() {
        let ko = old.get(i).map_or(END, |c| (c.a, c.b));
        let kp = pairs.get(j).copied().unwrap_or(END);
        match ko.cmp(&kp) {
            std::cmp::Ordering::Equal => {
                out.push(old[i]);
                bonds.push(old_bonds[i]);
                tallies.push(old_tallies[i]);
                coefficients.push(old_coefficients[i]);
                i += 1;
                j += 1;
            }
            // An old contact that no candidate pair matches.
            std::cmp::Ordering::Less => {
                keep_or_drop(
                    (
                        &old[i],
                        &old_bonds[i],
                        &old_tallies[i],
                        &old_coefficients[i],
                    ),
                    (&mut out, &mut bonds, &mut tallies, &mut coefficients),
                    dropped_bonds,
                    dropped_energy,
                );
                i += 1;
            }
            // A candidate pair new to the arena.
            std::cmp::Ordering::Greater => {
                let (c, k) = fresh(kp);
                out.push(c);
                bonds.push(Bond::NONE);
                tallies.push(Tally::default());
                coefficients.push(k);
                j += 1;
            }
        }
    }
    (out, bonds, tallies, coefficients)
}

/// The arenas a merge writes: contacts, their bond slots, their energy tallies and their constants.
type Arenas<'a> = (
    &'a mut Vec<BallContact>,
    &'a mut Vec<Bond>,
    &'a mut Vec<Tally>,
    &'a mut Vec<Coefficients>,
);

fn keep_or_drop(
    (c, b, t, q): (&BallContact, &Bond, &Tally, &Coefficients),
    (out, bonds, tallies, coefficients): Arenas,
    dropped_bonds: &mut Vec<(u32, u32, Bond)>,
    dropped_energy: &mut (f64, f64),
) {
    if c.flags & HAS_BOND != 0 && b.is_bonded() {
        out.push(*c);
        bonds.push(*b);
        tallies.push(*t);
        coefficients.push(*q);
    } else {
        if c.flags & HAS_BOND != 0 {
            dropped_bonds.push((c.a, c.b, *b));
        }
        dropped_energy.0 += t.slip;
        dropped_energy.1 += t.dashpot;
        // A far pair that still had forces cannot exist (it would be inside the list), so the
        // remaining strain energy is zero.
    }
}

/// Candidate ball–wall pairs (ball, wall) within R + `extra`, sorted by (ball, wall), merged with the
/// old wall arena to keep history.
#[allow(clippy::too_many_arguments)]
pub fn wall_contacts(
    old: &[WallContact],
    x: &[DVec3],
    r: &[f64],
    walls: &[Wall],
    model: &StiffnessConvention,
    extra: f64,
    dropped_energy: &mut (f64, f64),
) -> Vec<WallContact> {
    const CHUNK: usize = 1024;
    let n = x.len();
    let pairs: Vec<(u32, u32)> = (0..n.div_ceil(CHUNK))
        .into_par_iter()
        .map(|ch| {
            let mut out = Vec::new();
            for i in ch * CHUNK..((ch + 1) * CHUNK).min(n) {
                for (w, wall) in walls.iter().enumerate() {
                    if let Some((cp, _)) = wall.shape.closest_point(x[i]) {
                        if (cp - x[i]).length() < r[i] + extra {
                            out.push((i as u32, w as u32));
                        }
                    }
                }
            }
            out
        })
        .collect::<Vec<_>>()
        .concat();
    let mut out = Vec::with_capacity(pairs.len());
    let mut k = 0;
    for (b, w) in pairs {
        while k < old.len() && (old[k].ball, old[k].wall) < (b, w) {
            dropped_energy.0 += old[k].slip_energy;
            dropped_energy.1 += old[k].dashpot_energy;
            k += 1;
        }
        if k < old.len() && (old[k].ball, old[k].wall) == (b, w) {
            out.push(old[k]);
            k += 1;
        } else {
            let wall = &walls[w as usize];
            let (kn, ks) = model.ball_wall(r[b as usize], wall.kn, wall.ks);
            let mut c = WallContact::new(b, w, kn, ks, wall.friction);
            if let Some((cp, _)) = wall.shape.closest_point(x[b as usize]) {
                c.gap = (cp - x[b as usize]).length() - r[b as usize];
                // The linear force at this gap, as a ball–ball contact's follows from its gap: the
                // strain energy of an overlap found before the first step counts from the start.
                if c.gap < 0.0 {
                    c.fn_ = kn * -c.gap;
                }
            }
            out.push(c);
        }
    }
    for c in &old[k..] {
        dropped_energy.0 += c.slip_energy;
        dropped_energy.1 += c.dashpot_energy;
    }
    out
}
