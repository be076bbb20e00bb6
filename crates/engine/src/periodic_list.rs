//! The cell list of a model with periodic axes (physics.md §1.6): the candidate pairs of a
//! neighbour rebuild through the faces of the cell, and through the sheared faces of a cell in
//! simple shear (Lees–Edwards, [`crate::periodic::CellShear`]).

use crate::detect::{bulk_box, cell_sort, pairs_within, sorted_pairs, CellSort};
use crate::periodic::Image;
use crate::team::Team;
use glam::DVec3;

/// Candidate ball–ball pairs (i < j) whose nearest images lie within `R_i + R_j + extra`, sorted
/// by (i, j), in a model with periodic axes: [`crate::detect::candidate_pairs`] with cells that
/// wrap round the periodic faces (for a wide size distribution, the search of
/// [`crate::detect_wide::periodic_pairs_wide`], as in the open cell list). The cell's lengths
/// must pass [`Periodic::check_length`]. The same list for any number of threads.
pub fn candidate_pairs(
    x: &[DVec3],
    r: &[f64],
    extra: f64,
    im: &Image,
    team: Option<&Team>,
) -> Vec<(u32, u32)> {
    let n = x.len();
    if n < 2 {
        return Vec::new();
    }
    let rmax = r.iter().cloned().fold(0.0, f64::max);
    let cell = (2.0 * rmax + extra).max(1e-12);
    // Positions brought into the cell on the periodic axes; the box of the balls on the others.
    let xs: Vec<DVec3> = x.iter().map(|p| *p + im.into_cell(*p)).collect();
    if let Some(small) = crate::detect_wide::wide_cell(&xs, r, extra, cell) {
        return crate::detect_wide::periodic_pairs_wide(&xs, r, extra, im, small, team);
    }
    let (mut lo, mut hi) = (xs[0], xs[0]);
    for p in &xs {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    let mut size = cell;
    let cap = (8 * n).max(64) as f64;
    // The cells along each axis at cell size `size` (counted in f64: a ball far out along a
    // non-periodic axis must not overflow the count).
    let cells_along = |size: f64, lo: DVec3, hi: DVec3| -> [f64; 3] {
        std::array::from_fn(|k| {
            if im.axes[k] {
                (im.length[k] / size).floor().max(3.0)
            } else {
                ((hi[k] - lo[k]) / size).floor() + 1.0
            }
        })
    };
    let cells_over = |size: f64, lo: DVec3, hi: DVec3| -> bool {
        cells_along(size, lo, hi).iter().product::<f64>() > cap
    };
    if cells_over(size, lo, hi) {
        // As in the open cell list: a few balls far from the rest along a non-periodic axis lie
        // in the border cells of a grid over the bulk (clamped below; no pair is lost).
        (lo, hi) = bulk_box(&xs);
    }
    while cells_over(size, lo, hi) {
        size *= 1.5;
    }
    let dims = cells_along(size, lo, hi).map(|d| d as usize);
    let mut origin = lo;
    let mut side = DVec3::splat(size);
    for k in 0..3 {
        if im.axes[k] {
            origin[k] = im.min[k];
            side[k] = im.length[k] / dims[k] as f64;
        }
    }
    let cell_of = |p: DVec3| -> [usize; 3] {
        std::array::from_fn(|k| {
            (((p[k] - origin[k]) / side[k]).floor().max(0.0) as usize).min(dims[k] - 1)
        })
    };
    let flat = |c: [usize; 3]| (c[2] * dims[1] + c[1]) * dims[0] + c[0];
    // The balls sorted into cells, their positions (in the cell) and radii in that order.
    let cells: Vec<usize> = xs.iter().map(|p| flat(cell_of(*p))).collect();
    let CellSort {
        start,
        sorted,
        x: xo,
        r: ro,
    } = cell_sort(&cells, dims[0] * dims[1] * dims[2], &xs, r);
    // The neighbour of cell `c` at offset `o`, wrapped on the periodic axes, with the shift [m]
    // that carries its balls to their images beside `c`; `None` past the edge of a non-periodic
    // axis. With at least three cells on each periodic axis, each pair of neighbouring cells is
    // one cell and one of the 13 offsets of the upper half, and the shift gives the nearest image.
    let neighbour = |c: [usize; 3], o: [i64; 3]| -> Option<(usize, DVec3)> {
        let mut out = [0usize; 3];
        let mut shift = DVec3::ZERO;
        for k in 0..3 {
            let (d, v) = (dims[k] as i64, c[k] as i64 + o[k]);
            out[k] = if im.axes[k] {
                if v < 0 {
                    shift[k] = -im.length[k];
                    (v + d) as usize
                } else if v >= d {
                    shift[k] = im.length[k];
                    (v - d) as usize
                } else {
                    v as usize
                }
            } else if (0..d).contains(&v) {
                v as usize
            } else {
                return None;
            };
        }
        Some((flat(out), shift))
    };
    let mut offsets = Vec::with_capacity(13);
    for dz in -1i64..=1 {
        for dy in -1i64..=1 {
            for dx in -1i64..=1 {
                if dz > 0 || (dz == 0 && dy > 0) || (dz == 0 && dy == 0 && dx > 0) {
                    offsets.push([dx, dy, dz]);
                }
            }
        }
    }
    let layer_pairs = |ck: usize| {
        let mut out: Vec<(u32, u32)> = Vec::new();
        // The balls of a cell's upper-half neighbours at their images beside it, gathered once a
        // cell.
        let (mut nx, mut nr, mut nid) = (Vec::new(), Vec::new(), Vec::new());
        for cj in 0..dims[1] {
            for ci in 0..dims[0] {
                let c = [ci, cj, ck];
                let (lo, hi) = (start[flat(c)] as usize, start[flat(c) + 1] as usize);
                if lo == hi {
                    continue;
                }
                nx.clear();
                nr.clear();
                nid.clear();
                for o in &offsets {
                    if let Some(sh) = im.shear {
                        // Through a sliding face: below, from the upper layer only.
                        let v = c[sh.gradient] as i64 + o[sh.gradient];
                        if v < 0 || v >= dims[sh.gradient] as i64 {
                            continue;
                        }
                    }
                    if let Some((f, shift)) = neighbour(c, *o) {
                        let range = start[f] as usize..start[f + 1] as usize;
                        nx.extend(xo[range.clone()].iter().map(|q| *q + shift));
                        nr.extend_from_slice(&ro[range.clone()]);
                        nid.extend_from_slice(&sorted[range]);
                    }
                }
                if let Some(sh) = im
                    .shear
                    .filter(|sh| c[sh.gradient] + 1 == dims[sh.gradient])
                {
                    // The upper layer's neighbours through the sliding face: the lower layer's
                    // balls at their images one length L_j up, shifted δ along the flow axis i.
                    // Those within a cell of c along i lie in four cells of the lower layer
                    // (three where the offset is a whole number of cells), each pair once.
                    let (i, j) = (sh.flow, sh.gradient);
                    let k = 3 - i - j;
                    let m = (sh.offset / side[i]).floor() as i64;
                    let mut flows: Vec<usize> = (-2..=1)
                        .map(|t| (c[i] as i64 - m + t).rem_euclid(dims[i] as i64) as usize)
                        .collect();
                    flows.sort_unstable();
                    flows.dedup();
                    let centre = origin[i] + (c[i] as f64 + 0.5) * side[i];
                    for ok in -1i64..=1 {
                        let mut o = [0i64; 3];
                        o[k] = ok;
                        // The third axis as any neighbour's (wrapped, or the edge of the box).
                        let Some((_, shift)) = neighbour(c, o) else {
                            continue;
                        };
                        for &fi in &flows {
                            let mut cell = c;
                            cell[i] = fi;
                            cell[j] = 0;
                            cell[k] = (c[k] as i64 + ok).rem_euclid(dims[k] as i64) as usize;
                            let f = flat(cell);
                            let range = start[f] as usize..start[f + 1] as usize;
                            nx.extend(xo[range.clone()].iter().map(|q| {
                                let mut p = *q + shift;
                                p[j] += im.length[j];
                                let d = p[i] + sh.offset - centre;
                                p[i] = centre + (d - (d / im.length[i]).round() * im.length[i]);
                                p
                            }));
                            nr.extend_from_slice(&ro[range.clone()]);
                            nid.extend_from_slice(&sorted[range]);
                        }
                    }
                }
                for p in lo..hi {
                    let (xp, rp, a) = (xo[p], ro[p], sorted[p]);
                    let rest = p + 1..hi;
                    let (x, rr, ids) = (&xo[rest.clone()], &ro[rest.clone()], &sorted[rest]);
                    // The cell with itself (each pair once), then the neighbours.
                    pairs_within(xp, rp, a, x, rr, ids, extra, &mut out);
                    pairs_within(xp, rp, a, &nx, &nr, &nid, extra, &mut out);
                }
            }
        }
        out
    };
    let found = crate::detect::map_on(team, dims[2], layer_pairs).concat();
    sorted_pairs(&found, n)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::periodic::Periodic;

    /// A uniform number in [0, 1) from a splitmix64 state.
    pub(crate) fn unit(state: &mut u64) -> f64 {
        *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = *state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Every pair the brute-force nearest-image test finds, and none twice.
    pub(crate) fn brute(x: &[DVec3], r: &[f64], extra: f64, im: &Image) -> Vec<(u32, u32)> {
        let mut out = Vec::new();
        for i in 0..x.len() {
            for j in i + 1..x.len() {
                let d = im.nearest(x[j] - x[i]);
                let cut = r[i] + r[j] + extra;
                if d.length_squared() < cut * cut {
                    out.push((i as u32, j as u32));
                }
            }
        }
        out
    }

    #[test]
    fn the_cell_list_finds_the_pairs_through_the_faces() {
        let mut rng = 7u64;
        for (case, cell) in [
            Periodic {
                x: Some([0.0, 0.03]),
                y: None,
                z: None,
                ..Default::default()
            },
            Periodic {
                x: Some([-0.01, 0.02]),
                y: Some([0.0, 0.012]),
                z: None,
                ..Default::default()
            },
            Periodic {
                x: Some([0.0, 0.012]),
                y: Some([0.0, 0.012]),
                z: Some([0.0, 0.012]),
                ..Default::default()
            },
            // Three cells along x and y, the fewest the list allows.
            Periodic {
                x: Some([0.0, 0.0065]),
                y: Some([0.0, 0.0065]),
                z: None,
                ..Default::default()
            },
        ]
        .iter()
        .enumerate()
        {
            same_as_brute_force(cell, &mut rng, &format!("case {case}"));
        }
    }

    /// The cell list of `cell` on 400 random balls against the brute-force test, on one thread
    /// and two.
    fn same_as_brute_force(cell: &Periodic, rng: &mut u64, case: &str) {
        let im = cell.image();
        let n = 400;
        let (r, extra) = (1e-3, 1e-4);
        cell.check_length(r, extra).unwrap();
        // Balls in and a little outside the cell (as between rebuilds), 0 to 0.02 on the others.
        let x: Vec<DVec3> = (0..n)
            .map(|_| {
                let mut p = DVec3::new(unit(rng), unit(rng), unit(rng)) * 0.02;
                for k in 0..3 {
                    if im.axes[k] {
                        p[k] = im.min[k] + (unit(rng) * 1.04 - 0.02) * im.length[k];
                    }
                }
                p
            })
            .collect();
        let radii = vec![r; n];
        let want = brute(&x, &radii, extra, &im);
        assert!(want.len() > 50, "{case}: {} pairs", want.len());
        assert_eq!(
            candidate_pairs(&x, &radii, extra, &im, None),
            want,
            "{case}"
        );
        let team = Team::new(2).unwrap();
        assert_eq!(
            candidate_pairs(&x, &radii, extra, &im, Some(&team)),
            want,
            "{case}"
        );
    }

    #[test]
    fn the_cell_list_finds_the_pairs_through_sliding_faces() {
        use crate::shear::{Axis, CellShear};
        let mut rng = 11u64;
        let spans = |l: [f64; 3]| {
            (
                Some([0.0, l[0]]),
                Some([-0.004, l[1] - 0.004]),
                Some([0.001, l[2] + 0.001]),
            )
        };
        // Every pair of axes, offsets from −L_i/2 to L_i/2 (whole cells among them), three cells
        // along the flow axis (the fewest) and more, the third axis periodic or not.
        let axes = [Axis::X, Axis::Y, Axis::Z];
        let mut cases = 0;
        for (flow, gradient) in [(0, 2), (2, 0), (0, 1), (1, 0), (1, 2), (2, 1)] {
            for (lengths, third_periodic) in [
                ([0.012, 0.0135, 0.0171], true),
                ([0.0065, 0.0065, 0.0065], true),
                ([0.0153, 0.0112, 0.0098], false),
            ] {
                for frac in [-0.5, -0.37, 0.0, 0.21, 0.25, 0.4999] {
                    let (x, y, z) = spans(lengths);
                    let mut cell = Periodic {
                        x,
                        y,
                        z,
                        shear: Some(CellShear {
                            flow: axes[flow],
                            gradient: axes[gradient],
                            rate: 0.0,
                            offset: frac * lengths[flow],
                        }),
                        ..Default::default()
                    };
                    if !third_periodic {
                        match 3 - flow - gradient {
                            0 => cell.x = None,
                            1 => cell.y = None,
                            _ => cell.z = None,
                        }
                    }
                    cell.validate().unwrap();
                    let case =
                        format!("flow {flow}, gradient {gradient}, {lengths:?}, δ = {frac} L");
                    same_as_brute_force(&cell, &mut rng, &case);
                    cases += 1;
                }
            }
        }
        assert_eq!(cases, 108);
    }
}
