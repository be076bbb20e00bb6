//! The cell list for wide size distributions (physics.md §1.1 step 2), as LAMMPS's `neigh_modify
//! multi` serves mixtures of sizes.
//!
//! The plain cell list ([`crate::detect::candidate_pairs`]) takes cells of the largest ball's
//! reach, 2R_max + margin + skin, and tests each ball against every ball of its own and the 13
//! neighbouring cells of the upper half. With balls of one size a cell holds one or two. With
//! fines among coarse grains (R_max/R_min = 10) such a cell holds tens of fines (about 50 in the
//! benchmark's pack at a solid fraction of 0.30; several hundred in a dense one): each small ball
//! tests hundreds of balls or more, and a rebuild of 20,000 balls took 16–22 times as long as
//! for balls of one size (BENCHMARKS.md, "Neighbour rebuilds: wide size distributions").
//!
//! Here the cells have a small ball's reach, 2R_q + margin + skin with R_q the radius at the
//! 50th, 75th or 90th percentile (`wide_cell`), and each pair is found
//! once, from its larger ball (by radius, then by index): that ball tests every ball of the cells
//! within its own reach 2R_i + margin + skin, which holds every partner no larger than itself. A
//! small ball so tests the balls of about 27 small cells; a large one, those of the block of cells
//! its reach spans (as many as the small balls around it: its partners). The same pairs as the
//! plain cell list, bit for bit (the same test, `|x_i − x_j|² < (R_i + R_j + extra)²`), in the
//! same (i, j) order, for any number of threads.

use crate::detect::{cell_sort, map_on, sorted_pairs, CellSort, Grid};
use crate::periodic::Image;
use crate::team::Team;
use glam::DVec3;

/// The cell edge [m] of the wide search for the balls at `x` [m] of radii `r` [m], when it is
/// expected to take less than half the time of the plain cell list's, whose cells have the edge
/// `cell` (2R_max + `extra`); `None` (the plain cell list) otherwise. The edges tried are 2R_q +
/// `extra` for the radii R_q at the 50th, 75th and 90th percentiles; the time of each search is
/// estimated from the balls' number density ρ in the grid: the plain list tests ≈ 13.5 ρ cell³
/// balls a ball (a cell and its 13 upper neighbours) plus ~20 for its cell runs; the wide search
/// ρ (2h_i + edge)³ a ball, h_i = 2R_i + `extra` its reach, plus ~4 a row of cells it reads,
/// (2h_i/edge + 1)² rows.
pub(crate) fn wide_cell(x: &[DVec3], r: &[f64], extra: f64, cell: f64) -> Option<f64> {
    // A cheap test first: sizes within a factor of two never qualify.
    let rmin = r.iter().cloned().fold(f64::INFINITY, f64::min);
    if cell <= 2.0 * (2.0 * rmin + extra) {
        return None;
    }
    let n = r.len() as f64;
    let mut v = r.to_vec();
    let quantile = |v: &mut Vec<f64>, q: f64| {
        let k = ((v.len() as f64 * q) as usize).min(v.len() - 1);
        *v.select_nth_unstable_by(k, f64::total_cmp).1
    };
    let grid = Grid::new(x, cell);
    let volume = grid.count() as f64 * grid.size.powi(3);
    let density = n / volume;
    if !(density.is_finite() && density > 0.0) {
        return None;
    }
    let plain = n * (13.5 * density * grid.size.powi(3) + 20.0);
    let mut best: Option<(f64, f64)> = None;
    for q in [0.5, 0.75, 0.9] {
        let edge = (2.0 * quantile(&mut v, q) + extra).max(1e-12);
        if cell <= 2.0 * edge {
            continue;
        }
        let cost: f64 = r
            .iter()
            .map(|&ri| {
                let h = 2.0 * ri + extra;
                density * (2.0 * h + edge).powi(3) + 4.0 * (2.0 * h / edge + 1.0).powi(2)
            })
            .sum();
        if best.is_none_or(|(c, _)| cost < c) {
            best = Some((cost, edge));
        }
    }
    best.and_then(|(cost, edge)| (cost < 0.5 * plain).then_some(edge))
}

/// Candidate ball–ball pairs (i < j) within `R_i + R_j + extra`, sorted by (i, j), by the search
/// of this module in cubic cells of edge at least `cell` [m] (any edge above 0 gives the same
/// list; the cells grow where there would be more than ~8 a ball); the layers of the grid
/// shared out among the members of `team` (one thread without it). The same list for any number
/// of threads.
pub fn candidate_pairs_wide(
    x: &[DVec3],
    r: &[f64],
    extra: f64,
    cell: f64,
    team: Option<&Team>,
) -> Vec<(u32, u32)> {
    if x.len() < 2 {
        return Vec::new();
    }
    search(x, r, x.len(), &[], extra, cell, team)
}

/// [`candidate_pairs_wide`] in a model with periodic axes: the pairs whose nearest images lie
/// within `R_i + R_j + extra`, for balls at `x` [m] already brought into the cell. Each ball
/// within the largest reach 2R_max + `extra` of a periodic face gets an image beyond the opposite
/// face (axis by axis, so that a ball near an edge or a corner gets its images across both or all
/// three; in a sheared cell the gradient axis first, its images shifted by the offset δ along the
/// flow axis and brought back into the cell along it), and the balls search the balls and images
/// around them. With cells at least three reaches long ([`crate::Periodic::check_length`]) a
/// pair has at most one image within reach: its nearest.
pub fn periodic_pairs_wide(
    x: &[DVec3],
    r: &[f64],
    extra: f64,
    im: &Image,
    cell: f64,
    team: Option<&Team>,
) -> Vec<(u32, u32)> {
    let n = x.len();
    if n < 2 {
        return Vec::new();
    }
    let rmax = r.iter().cloned().fold(0.0, f64::max);
    let band = (2.0 * rmax + extra) * (1.0 + 1e-9);
    let (mut xa, mut ra) = (x.to_vec(), r.to_vec());
    let mut ghost_of: Vec<u32> = Vec::new();
    let first = im.shear.map(|sh| sh.gradient);
    let order = first
        .into_iter()
        .chain((0..3).filter(|&k| im.axes[k] && Some(k) != first));
    for k in order {
        let (lo, len) = (im.min[k], im.length[k]);
        for e in 0..xa.len() {
            let p = xa[e];
            let up = if p[k] < lo + band {
                1.0
            } else if p[k] >= lo + len - band {
                -1.0
            } else {
                continue;
            };
            let mut q = p;
            q[k] += up * len;
            if let Some(sh) = im.shear.filter(|sh| sh.gradient == k) {
                // The image one length up the gradient axis lies δ along the flow axis.
                let (i, lo_i, len_i) = (sh.flow, im.min[sh.flow], im.length[sh.flow]);
                let f = q[i] + up * sh.offset;
                q[i] = f - ((f - lo_i) / len_i).floor() * len_i;
            }
            xa.push(q);
            ra.push(ra[e]);
            ghost_of.push(if e < n { e as u32 } else { ghost_of[e - n] });
        }
    }
    search(&xa, &ra, n, &ghost_of, extra, cell, team)
}

/// The search of this module over the entries at `x` [m] of radii `r` [m]: entries `0..n` are
/// the balls, which search; entries `n + g` are images of ball `ghost_of[g]`, which are found.
/// The pairs (i, j), i < j < `n`, sorted.
#[allow(clippy::too_many_arguments)]
fn search(
    x: &[DVec3],
    r: &[f64],
    n: usize,
    ghost_of: &[u32],
    extra: f64,
    cell: f64,
    team: Option<&Team>,
) -> Vec<(u32, u32)> {
    let grid = Grid::new(x, cell.max(1e-12));
    let [_, _, nz] = grid.dims;
    let cells: Vec<usize> = x.iter().map(|p| grid.flat(grid.cell_of(*p))).collect();
    let CellSort {
        start,
        sorted,
        x: xs,
        r: rs,
    } = cell_sort(&cells, grid.count(), x, r);
    // The ball each entry is (itself, or the ball an image is of), in cell order.
    let ids: Vec<u32> = sorted
        .iter()
        .map(|&e| match (e as usize).checked_sub(n) {
            None => e,
            Some(g) => ghost_of[g],
        })
        .collect();
    let layer_pairs = |ck: usize| {
        let mut out: Vec<(u32, u32)> = Vec::new();
        let (first, last) = (
            start[grid.flat((0, 0, ck))] as usize,
            start[grid.flat((grid.dims[0] - 1, grid.dims[1] - 1, ck)) + 1] as usize,
        );
        for p in first..last {
            if sorted[p] as usize >= n {
                continue;
            }
            let (xp, rp, a) = (xs[p], rs[p], ids[p]);
            // Every partner b no larger than a lies within R_a + R_b + extra ≤ 2R_a + extra of
            // it; widened by a part in 10⁹ so that rounding in the cell index loses none.
            let reach = DVec3::splat((2.0 * rp + extra) * (1.0 + 1e-9));
            let (x0, y0, z0) = grid.cell_of(xp - reach);
            let (x1, y1, z1) = grid.cell_of(xp + reach);
            for cz in z0..=z1 {
                for cy in y0..=y1 {
                    let range = start[grid.flat((x0, cy, cz))] as usize
                        ..start[grid.flat((x1, cy, cz)) + 1] as usize;
                    smaller_within(
                        (xp, rp, a),
                        &xs[range.clone()],
                        &rs[range.clone()],
                        &ids[range],
                        extra,
                        &mut out,
                    );
                }
            }
        }
        out
    };
    let found = map_on(team, nz, layer_pairs).concat();
    sorted_pairs(&found, n)
}

/// Appends to `out` the pairs of ball `a` (position `xp` [m], radius `rp` [m]) with each ball of
/// `xs`, `rs`, `ids` that is smaller than it (a smaller radius, or the same and a lower index)
/// and closer than R_a + R_b + `extra`, as (lower index, higher index).
#[inline(always)]
fn smaller_within(
    (xp, rp, a): (DVec3, f64, u32),
    xs: &[DVec3],
    rs: &[f64],
    ids: &[u32],
    extra: f64,
    out: &mut Vec<(u32, u32)>,
) {
    // Branch-free, as `detect::pairs_within`: every ball is written, and kept when it counts.
    let mut k = out.len();
    out.resize(k + xs.len(), (0, 0));
    for ((xq, &rq), &b) in xs.iter().zip(rs).zip(ids) {
        let cut = rp + rq + extra;
        let smaller = rq < rp || (rq == rp && b < a);
        out[k] = (a.min(b), a.max(b));
        k += usize::from(smaller & (xp.distance_squared(*xq) < cut * cut));
    }
    out.truncate(k);
}

#[cfg(test)]
mod tests {
    use super::{candidate_pairs_wide, periodic_pairs_wide, wide_cell};
    use crate::detect::candidate_pairs;
    use crate::detect::tests::brute_force;
    use crate::periodic_list::tests::{brute, unit};
    use crate::team::Team;
    use glam::DVec3;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        /// The wide search finds exactly the brute-force pairs, in (i, j) order, whatever the cell
        /// edge (from a tenth of the smallest ball to twice the largest), for sizes spread over a
        /// factor of up to 40, balls of equal radius among them, and balls far outside the rest.
        #[test]
        fn wide_search_finds_exactly_the_brute_force_pairs(
            balls in prop::collection::vec(
                ((0.0..0.04f64, 0.0..0.03f64, 0.0..0.05f64), 0.0..1.0f64),
                2..400,
            ),
            ratio in 1.0..40.0f64,
            extra in 0.0..0.001f64,
            cell_factor in 0.1..2.0f64,
            equal in any::<bool>(),
            far in any::<bool>(),
        ) {
            let rmin = 2e-4;
            let mut x: Vec<DVec3> =
                balls.iter().map(|((a, b, c), _)| DVec3::new(*a, *b, *c)).collect();
            // Radii log-uniform over [rmin, ratio · rmin]; or three sizes only (ties by index).
            let mut r: Vec<f64> = balls
                .iter()
                .map(|(_, u)| {
                    let u = if equal { (u * 3.0).floor() / 2.0 } else { *u };
                    rmin * ratio.powf(u)
                })
                .collect();
            if far {
                x.push(DVec3::new(300.0, 0.01, 0.02));
                x.push(DVec3::new(300.0005, 0.01, 0.02));
                r.extend([3e-4, 3e-4]);
            }
            let want = brute_force(&x, &r, extra);
            let cell = cell_factor * 2.0 * rmin * ratio;
            prop_assert_eq!(&candidate_pairs_wide(&x, &r, extra, cell, None), &want);
            let team = Team::new(2).unwrap();
            prop_assert_eq!(&candidate_pairs_wide(&x, &r, extra, cell, Some(&team)), &want);
            // And the cell list that chooses between the two searches.
            prop_assert_eq!(&candidate_pairs(&x, &r, extra, None), &want);
        }
    }

    #[test]
    fn the_wide_search_serves_only_where_it_is_quicker() {
        let extra = 1e-4;
        // Balls on a lattice 1 mm apart, radius `small`, every `every`-th one of radius `big`.
        let pack = |small: f64, big: f64, every: usize| {
            let mut x = Vec::new();
            let mut r = Vec::new();
            for k in 0..8000 {
                let (i, j, l) = (k % 20, (k / 20) % 20, k / 400);
                x.push(DVec3::new(i as f64, j as f64, l as f64) * 1e-3);
                r.push(if k % every == 0 { big } else { small });
            }
            let rmax = r.iter().cloned().fold(0.0, f64::max);
            (x, r, 2.0 * rmax + extra)
        };
        // One size, or a factor of two: the plain cell list.
        let (x, r, cell) = pack(4e-4, 4e-4, 1);
        assert_eq!(wide_cell(&x, &r, extra, cell), None);
        let (x, r, cell) = pack(4e-4, 8e-4, 2);
        assert_eq!(wide_cell(&x, &r, extra, cell), None);
        // A few coarse grains (4 mm) among dense fines (0.4 mm): the wide search, in cells of
        // the fines' reach.
        let (x, r, cell) = pack(4e-4, 4e-3, 50);
        let edge = wide_cell(&x, &r, extra, cell).unwrap();
        assert!((edge - 9e-4).abs() < 1e-15, "{edge}");
        // Half and half: the median is a coarse grain, so the plain cell list.
        let (x, r, cell) = pack(4e-4, 4e-3, 2);
        assert_eq!(wide_cell(&x, &r, extra, cell), None);
        // Fines and grains far apart (a sparse cloud): few balls a cell, the plain list.
        let x: Vec<DVec3> = x.iter().map(|p| *p * 20.0).collect();
        let (_, r, cell) = pack(4e-4, 4e-3, 50);
        assert_eq!(wide_cell(&x, &r, extra, cell), None);
    }

    #[test]
    fn a_ball_spanning_the_grid_and_coincident_balls_pair_up_once() {
        // A ball of 10 mm ringed by small ones touching it and by a row just out of its reach,
        // three small ones on one spot.
        let mut x = vec![DVec3::ZERO];
        let mut r = vec![0.01];
        for k in 0..40 {
            let (s, c) = (k as f64 * 0.157).sin_cos();
            x.push(DVec3::new(c, 0.0, s) * 0.0102);
            x.push(DVec3::new(c, s, 0.0) * 0.0103);
            r.extend([2e-4, 2e-4]);
        }
        x.extend([DVec3::splat(0.002); 3]);
        r.extend([2e-4; 3]);
        let want = brute_force(&x, &r, 1e-5);
        assert!(want.iter().filter(|p| p.0 == 0).count() > 10);
        assert_eq!(candidate_pairs_wide(&x, &r, 1e-5, 5e-4, None), want);
        assert_eq!(candidate_pairs(&x, &r, 1e-5, None), want);
    }

    #[test]
    fn the_periodic_wide_search_finds_the_pairs_through_plain_and_sliding_faces() {
        use crate::periodic::{Axis, CellShear, Periodic};
        let (rmin, rmax, extra) = (2e-4, 2e-3, 1e-4);
        let mut rng = 5u64;
        let span = |lo: f64, len: f64| Some([lo, lo + len]);
        let mut cells = vec![
            Periodic {
                x: span(0.0, 0.0131),
                ..Default::default()
            },
            Periodic {
                x: span(-0.004, 0.015),
                y: span(0.001, 0.0124),
                ..Default::default()
            },
            Periodic {
                x: span(0.0, 0.0124),
                y: span(0.0, 0.0137),
                z: span(0.002, 0.016),
                ..Default::default()
            },
        ];
        let axes = [Axis::X, Axis::Y, Axis::Z];
        for (flow, gradient, third) in [(0, 2, true), (1, 0, false), (2, 1, true)] {
            for frac in [-0.5, -0.23, 0.0, 0.37] {
                let mut c = Periodic {
                    x: span(0.0, 0.0128),
                    y: span(-0.002, 0.0141),
                    z: span(0.001, 0.0133),
                    ..Default::default()
                };
                let lengths = [0.0128, 0.0141, 0.0133];
                c.shear = Some(CellShear {
                    flow: axes[flow],
                    gradient: axes[gradient],
                    rate: 0.0,
                    offset: frac * lengths[flow],
                });
                if !third {
                    match 3 - flow - gradient {
                        0 => c.x = None,
                        1 => c.y = None,
                        _ => c.z = None,
                    }
                }
                cells.push(c);
            }
        }
        let mut widest = 0;
        for (case, cell) in cells.iter().enumerate() {
            cell.validate().unwrap();
            cell.check_length(rmax, extra).unwrap();
            let im = cell.image();
            // 700 balls, radii log-uniform over [R_min, R_max] with a few of R_max, in the cell on
            // its periodic axes and 0 to 14 mm on the others.
            let (mut x, mut r) = (Vec::new(), Vec::new());
            for k in 0..700 {
                let mut p = DVec3::new(unit(&mut rng), unit(&mut rng), unit(&mut rng)) * 0.014;
                for a in 0..3 {
                    if im.axes[a] {
                        p[a] = im.min[a] + unit(&mut rng) * im.length[a];
                    }
                }
                x.push(p);
                r.push(if k % 50 == 0 {
                    rmax
                } else {
                    rmin * (rmax / rmin).powf(unit(&mut rng))
                });
            }
            let want = brute(&x, &r, extra, &im);
            assert!(want.len() > 100, "case {case}: {} pairs", want.len());
            widest = widest.max(want.iter().filter(|(a, _)| *a == 0).count());
            let team = crate::team::Team::new(2).unwrap();
            for edge in [1e-4, 5e-4, 2.2e-3] {
                for t in [None, Some(&team)] {
                    let got = periodic_pairs_wide(&x, &r, extra, &im, edge, t);
                    assert_eq!(got, want, "case {case}, cell edge {edge}");
                }
            }
            assert_eq!(
                crate::periodic::candidate_pairs(&x, &r, extra, &im, None),
                want
            );
        }
        assert!(widest > 5, "ball 0 (R_max) should have partners: {widest}");
    }
}
