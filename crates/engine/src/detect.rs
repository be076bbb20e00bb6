//! Contact detection: a cell list with a skin (physics.md §1.1 step 2).
//!
//! Candidate pairs are all ball pairs closer than R_A + R_B + margin + skin. The list is rebuilt only
//! when some ball (or wall) has moved far enough to make a new pair possible. The new candidate list is
//! merged with the old arena so that every surviving contact keeps its history; intact bonds are kept
//! whatever the distance. Output order is (end1, end2) ascending, independent of the thread count.

use crate::balls::{ball_friction, contact_friction, Balls};
use crate::contacts::{BallContact, BondModels, Coefficients, Tally, WallContact, HAS_BOND};
use crate::law::bond::{Bond, BondSlot};
use crate::law::linear::{LinearModel, StiffnessConvention};
use crate::law::rolling::RollingSpring;
use crate::periodic::Image;
use crate::team::Team;
use crate::wall_grid::WallIndex;
use crate::walls::Wall;
use glam::DVec3;

/// The box of the bulk of the balls at `x`: on each axis from the (k+1)-th smallest to the
/// (k+1)-th largest coordinate, k = n/1000 (at least 1, at most (n − 1)/2), so that a few far
/// outliers do not stretch it.
pub(crate) fn bulk_box(x: &[DVec3]) -> (DVec3, DVec3) {
    let n = x.len();
    let k = (n / 1000).max(1).min((n - 1) / 2);
    let mut lo = DVec3::ZERO;
    let mut hi = DVec3::ZERO;
    let mut v: Vec<f64> = Vec::with_capacity(n);
    for axis in 0..3 {
        v.clear();
        v.extend(x.iter().map(|p| p[axis]));
        lo[axis] = *v.select_nth_unstable_by(k, f64::total_cmp).1;
        hi[axis] = *v.select_nth_unstable_by(n - 1 - k, f64::total_cmp).1;
    }
    (lo, hi)
}

/// The cell grid of a cell list: the box from `lo` [m] in cubic cells of edge `size` [m],
/// `dims` cells along x, y and z; a ball outside the box lies in its border cells.
pub(crate) struct Grid {
    /// The grid's lowest corner [m].
    pub lo: DVec3,
    /// The cells' edge [m].
    pub size: f64,
    /// Cells along x, y, z.
    pub dims: [usize; 3],
}

impl Grid {
    /// The grid of cells of edge at least `cell` [m] over the balls at `x` (at least one): their
    /// bounding box, or the box of their bulk ([`bulk_box`]) when a few far outliers would make
    /// it more than ~8 cells a ball, and then cells grown by factors of 1.5 until there are at
    /// most that many.
    pub fn new(x: &[DVec3], cell: f64) -> Grid {
        let n = x.len();
        let (mut lo, mut hi) = (x[0], x[0]);
        for p in x {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        // Limit the grid to ~8 cells per ball on very sparse scenes.
        let mut size = cell;
        let cap = (8 * n).max(64) as f64;
        let cells_over = |lo: DVec3, hi: DVec3, size: f64| {
            ((hi - lo) / size + DVec3::ONE).element_product() > cap
        };
        if cells_over(lo, hi, size) {
            // A few balls far from the rest (escaped through a wall, thrown) would make every
            // cell coarse: the grid spans the bulk of the balls instead, and those outside it lie
            // in its border cells (clamped in `cell_of`; clamping keeps balls within a cell of
            // each other in the same or neighbouring cells, so no pair is lost).
            (lo, hi) = bulk_box(x);
        }
        while cells_over(lo, hi, size) {
            size *= 1.5;
        }
        let d = ((hi - lo) / size).floor().as_uvec3() + glam::UVec3::ONE;
        Grid {
            lo,
            size,
            dims: [d.x as usize, d.y as usize, d.z as usize],
        }
    }

    /// The cell of the point `p` [m], clamped into the grid (so never decreasing along an axis
    /// as `p` grows along it).
    #[inline(always)]
    pub fn cell_of(&self, p: DVec3) -> (usize, usize, usize) {
        let c = ((p - self.lo) / self.size).floor();
        (
            (c.x as usize).min(self.dims[0] - 1),
            (c.y as usize).min(self.dims[1] - 1),
            (c.z as usize).min(self.dims[2] - 1),
        )
    }

    /// The index of cell (i, j, k), x fastest.
    #[inline(always)]
    pub fn flat(&self, (i, j, k): (usize, usize, usize)) -> usize {
        (k * self.dims[1] + j) * self.dims[0] + i
    }

    /// The number of cells.
    pub fn count(&self) -> usize {
        self.dims[0] * self.dims[1] * self.dims[2]
    }
}

/// Candidate ball–ball pairs (i < j) within `R_i + R_j + extra`, sorted by (i, j); the layers of
/// the cell grid shared out among the members of `team` (one thread without it). The same list for
/// any number of threads. Cells of edge 2R_max + `extra`; for a wide size distribution, whose
/// small balls would each test hundreds in such a cell, the search of [`crate::detect_wide`] in
/// cells of a small ball's size, where it is expected to be quicker (`detect_wide::wide_cell`).
pub fn candidate_pairs(x: &[DVec3], r: &[f64], extra: f64, team: Option<&Team>) -> Vec<(u32, u32)> {
    let n = x.len();
    if n < 2 {
        return Vec::new();
    }
    let rmax = r.iter().cloned().fold(0.0, f64::max);
    let cell = (2.0 * rmax + extra).max(1e-12);
    if let Some(small) = crate::detect_wide::wide_cell(x, r, extra, cell) {
        return crate::detect_wide::candidate_pairs_wide(x, r, extra, small, team);
    }
    let grid = Grid::new(x, cell);
    let [nx, ny, nz] = grid.dims;
    let cell_of = |p: DVec3| grid.cell_of(p);
    let flat = |c: (usize, usize, usize)| grid.flat(c);
    // The balls sorted into cells, so that the balls of a run of neighbouring cells along x lie
    // side by side.
    let cells: Vec<usize> = x.iter().map(|p| flat(cell_of(*p))).collect();
    let CellSort {
        start,
        sorted,
        x: xs,
        r: rs,
    } = cell_sort(&cells, grid.count(), x, r);
    // Each pair of cells once (a cell with itself and with the 13 neighbours of its upper half),
    // layer by layer in parallel; the neighbours of one (dy, dz) row are one run of the sorted
    // balls. A pair is kept as (lower index, higher index).
    let layer_pairs = |ck: usize| {
        let mut out: Vec<(u32, u32)> = Vec::new();
        // The balls of a cell's upper-half neighbours, gathered once per cell.
        let mut nb = Near::default();
        for cj in 0..ny {
            for ci in 0..nx {
                let c = flat((ci, cj, ck));
                let (lo, hi) = (start[c] as usize, start[c + 1] as usize);
                if lo == hi {
                    continue;
                }
                let (i0, i1) = (ci.saturating_sub(1), (ci + 1).min(nx - 1));
                // The rows above (dz = +1: dy = −1, 0, +1) and beside (dz = 0, dy = +1), each
                // with dx = −1, 0, +1; then the next cell of this row (dx = +1).
                let mut runs: [(usize, usize); 5] = [(0, 0); 5];
                let mut nr = 0;
                if ck + 1 < nz {
                    for dj in cj.saturating_sub(1)..=(cj + 1).min(ny - 1) {
                        runs[nr] = (flat((i0, dj, ck + 1)), flat((i1, dj, ck + 1)));
                        nr += 1;
                    }
                }
                if cj + 1 < ny {
                    runs[nr] = (flat((i0, cj + 1, ck)), flat((i1, cj + 1, ck)));
                    nr += 1;
                }
                if ci + 1 < nx {
                    runs[nr] = (c + 1, c + 1);
                    nr += 1;
                }
                nb.clear();
                for &(f0, f1) in &runs[..nr] {
                    let range = start[f0] as usize..start[f1 + 1] as usize;
                    nb.extend(&xs[range.clone()], &rs[range.clone()], &sorted[range]);
                }
                for p in lo..hi {
                    let (xp, rp, a) = (xs[p], rs[p], sorted[p]);
                    // The cell with itself (each pair once), then the neighbours.
                    pairs_within(
                        xp,
                        rp,
                        a,
                        &xs[p + 1..hi],
                        &rs[p + 1..hi],
                        &sorted[p + 1..hi],
                        extra,
                        &mut out,
                    );
                    pairs_within(xp, rp, a, &nb.x, &nb.r, &nb.id, extra, &mut out);
                }
            }
        }
        out
    };
    let found = map_on(team, nz, layer_pairs).concat();
    sorted_pairs(&found, n)
}

/// The pairs `found` (each (i, j), i < j < `n`) sorted by (i, j): a counting sort by i, then each
/// ball's partners in ascending order.
pub(crate) fn sorted_pairs(found: &[(u32, u32)], n: usize) -> Vec<(u32, u32)> {
    let mut first = vec![0u32; n + 1];
    for &(a, _) in found {
        first[a as usize + 1] += 1;
    }
    for i in 0..n {
        first[i + 1] += first[i];
    }
    let mut at = first.clone();
    let mut pairs = vec![(0u32, 0u32); found.len()];
    for &(a, b) in found {
        pairs[at[a as usize] as usize] = (a, b);
        at[a as usize] += 1;
    }
    for i in 0..n {
        pairs[first[i] as usize..first[i + 1] as usize].sort_unstable();
    }
    pairs
}

/// Balls sorted into the cells of a cell list.
pub(crate) struct CellSort {
    /// Cell c holds the balls `sorted[start[c]..start[c + 1]]`.
    pub start: Vec<u32>,
    /// Ball indices in cell order.
    pub sorted: Vec<u32>,
    /// Their positions [m], in that order.
    pub x: Vec<DVec3>,
    /// Their radii [m], in that order.
    pub r: Vec<f64>,
}

/// The counting sort of the balls at `x` (radii `r`) into `ncell` cells, ball i in `cells[i]`.
pub(crate) fn cell_sort(cells: &[usize], ncell: usize, x: &[DVec3], r: &[f64]) -> CellSort {
    let mut start = vec![0u32; ncell + 1];
    for &c in cells {
        start[c + 1] += 1;
    }
    for c in 0..ncell {
        start[c + 1] += start[c];
    }
    let mut fill = start.clone();
    let mut sorted = vec![0u32; cells.len()];
    for (i, &c) in cells.iter().enumerate() {
        sorted[fill[c] as usize] = i as u32;
        fill[c] += 1;
    }
    let xs = sorted.iter().map(|&j| x[j as usize]).collect();
    let rs = sorted.iter().map(|&j| r[j as usize]).collect();
    CellSort {
        start,
        sorted,
        x: xs,
        r: rs,
    }
}

/// `f(0) … f(count − 1)` in index order, shared out among the members of `team` (one thread
/// without it).
pub(crate) fn map_on<T: Send + Sync>(
    team: Option<&Team>,
    count: usize,
    f: impl Fn(usize) -> T + Sync,
) -> Vec<T> {
    match team {
        Some(t) => t.map(count, f),
        None => (0..count).map(f).collect(),
    }
}

/// Balls gathered for the pair test of [`candidate_pairs`]: positions [m], radii [m], indices.
#[derive(Default)]
struct Near {
    x: Vec<DVec3>,
    r: Vec<f64>,
    id: Vec<u32>,
}

impl Near {
    fn clear(&mut self) {
        self.x.clear();
        self.r.clear();
        self.id.clear();
    }

    fn extend(&mut self, x: &[DVec3], r: &[f64], id: &[u32]) {
        self.x.extend_from_slice(x);
        self.r.extend_from_slice(r);
        self.id.extend_from_slice(id);
    }
}

/// Appends to `out` the pairs of ball `a` (position `xp` [m], radius `rp` [m]) with each ball of
/// `xs`, `rs`, `ids` closer than R_a + R_b + `extra`, as (lower index, higher index).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn pairs_within(
    xp: DVec3,
    rp: f64,
    a: u32,
    xs: &[DVec3],
    rs: &[f64],
    ids: &[u32],
    extra: f64,
    out: &mut Vec<(u32, u32)>,
) {
    // Branch-free: every pair is written, and kept when close enough.
    let mut k = out.len();
    out.resize(k + xs.len(), (0, 0));
    for ((xq, rq), &b) in xs.iter().zip(rs).zip(ids) {
        let cut = rp + rq + extra;
        out[k] = (a.min(b), a.max(b));
        k += usize::from(xp.distance_squared(*xq) < cut * cut);
    }
    out.truncate(k);
}

/// The energy dissipated at the contacts a rebuild deletes [J].
#[derive(Debug, Clone, Copy, Default)]
pub struct Dropped {
    /// By friction slip.
    pub slip: f64,
    /// By the dashpots.
    pub dashpot: f64,
    /// By rolling slip.
    pub rolling: f64,
}

/// The arenas of the ball–ball contacts: contacts, their bond slots, their energy tallies, their
/// constants and their rolling springs (empty without rolling resistance).
pub type BallArenas = (
    Vec<BallContact>,
    Vec<BondSlot>,
    Vec<Tally>,
    Vec<Coefficients>,
    Vec<RollingSpring>,
);

/// The old arenas a merge reads, as [`BallArenas`].
pub type OldArenas<'a> = (
    &'a [BallContact],
    &'a [BondSlot],
    &'a [Tally],
    &'a [Coefficients],
    &'a [RollingSpring],
);

/// Merges the new candidate list with the old arena (both sorted by (a, b)). Surviving pairs keep their
/// history; old pairs with an intact bond are kept even when they left the candidate list; old pairs
/// with a broken bond that leave are returned in `dropped_bonds` so their crack state is not lost.
/// The old rolling springs are either none (and so are the new) or one per old contact.
#[allow(clippy::too_many_arguments)]
pub fn merge_ball_contacts(
    (old, old_bonds, old_tallies, old_coefficients, old_rolling): OldArenas,
    pairs: &[(u32, u32)],
    balls: &Balls,
    image: Option<&Image>,
    model: &StiffnessConvention,
    friction: f64,
    bond_models: &BondModels,
    dropped_bonds: &mut Vec<(u32, u32, Bond)>,
    dropped_energy: &mut Dropped,
) -> BallArenas {
    let roll = !old_rolling.is_empty();
    assert!(!roll || old_rolling.len() == old.len());
    let mut out = Vec::with_capacity(pairs.len() + 16);
    let mut bonds = Vec::with_capacity(pairs.len() + 16);
    let mut tallies = Vec::with_capacity(pairs.len() + 16);
    let mut coefficients = Vec::with_capacity(pairs.len() + 16);
    let mut rolling = Vec::with_capacity(if roll { pairs.len() + 16 } else { 0 });
    crate::huge::advise(&out);
    crate::huge::advise(&bonds);
    crate::huge::advise(&tallies);
    crate::huge::advise(&coefficients);
    let (mut i, mut j) = (0, 0);
    let (x, r, mu) = (&balls.position, &balls.radius, &balls.friction);
    let fresh = |(a, b): (u32, u32)| {
        let (ra, rb) = (r[a as usize], r[b as usize]);
        let (kn, ks) = model.ball_ball(balls.stiffness(a as usize), balls.stiffness(b as usize));
        let mut c = BallContact::new(a, b);
        let d = crate::periodic::nearest_in(image, x[b as usize] - x[a as usize]);
        c.normal = d.normalize_or(DVec3::X);
        c.gap = d.length() - ra - rb;
        let mu = contact_friction(friction, mu[a as usize], mu[b as usize]);
        (c, Coefficients::new(kn, ks, mu))
    };
    // Past its end, a list reads as (u32::MAX, u32::MAX), after every real pair (a < b).
    const END: (u32, u32) = (u32::MAX, u32::MAX);
    while i < old.len() || j < pairs.len() {
        let ko = old.get(i).map_or(END, |c| (c.a, c.b));
        let kp = pairs.get(j).copied().unwrap_or(END);
        match ko.cmp(&kp) {
            std::cmp::Ordering::Equal => {
                // A run of surviving contacts, copied in one go.
                let run = old[i..]
                    .iter()
                    .zip(&pairs[j..])
                    .take_while(|(c, &p)| (c.a, c.b) == p)
                    .count();
                out.extend_from_slice(&old[i..i + run]);
                bonds.extend_from_slice(&old_bonds[i..i + run]);
                tallies.extend_from_slice(&old_tallies[i..i + run]);
                coefficients.extend_from_slice(&old_coefficients[i..i + run]);
                if roll {
                    rolling.extend_from_slice(&old_rolling[i..i + run]);
                }
                i += run;
                j += run;
            }
            // An old contact that no candidate pair matches.
            std::cmp::Ordering::Less => {
                keep_or_drop(
                    (
                        &old[i],
                        &old_bonds[i],
                        &old_tallies[i],
                        &old_coefficients[i],
                        old_rolling.get(i),
                    ),
                    (
                        &mut out,
                        &mut bonds,
                        &mut tallies,
                        &mut coefficients,
                        &mut rolling,
                    ),
                    |c, b| dropped_bonds.push((c.a, c.b, c.bond(b, bond_models, r))),
                    dropped_energy,
                );
                i += 1;
            }
            // A candidate pair new to the arena.
            std::cmp::Ordering::Greater => {
                let (c, k) = fresh(kp);
                out.push(c);
                bonds.push(BondSlot::EMPTY);
                tallies.push(Tally::default());
                coefficients.push(k);
                if roll {
                    rolling.push(RollingSpring::default());
                }
                j += 1;
            }
        }
    }
    (out, bonds, tallies, coefficients, rolling)
}

/// The arenas a merge writes: contacts, their bond slots, their energy tallies, their constants
/// and their rolling springs.
type Arenas<'a> = (
    &'a mut Vec<BallContact>,
    &'a mut Vec<BondSlot>,
    &'a mut Vec<Tally>,
    &'a mut Vec<Coefficients>,
    &'a mut Vec<RollingSpring>,
);

fn keep_or_drop(
    (c, b, t, q, r): (
        &BallContact,
        &BondSlot,
        &Tally,
        &Coefficients,
        Option<&RollingSpring>,
    ),
    (out, bonds, tallies, coefficients, rolling): Arenas,
    mut drop_bond: impl FnMut(&BallContact, &BondSlot),
    dropped_energy: &mut Dropped,
) {
    if c.is_bonded() {
        out.push(*c);
        bonds.push(*b);
        tallies.push(*t);
        coefficients.push(*q);
        if let Some(r) = r {
            rolling.push(*r);
        }
    } else {
        if c.flags & HAS_BOND != 0 {
            drop_bond(c, b);
        }
        dropped_energy.slip += t.slip;
        dropped_energy.dashpot += t.dashpot;
        dropped_energy.rolling += r.map_or(0.0, |r| r.slip_energy);
        // A far pair that still had forces cannot exist (it would be inside the list), so the
        // remaining strain energy is zero.
    }
}

/// Candidate ball–wall pairs (ball, wall) within R + `extra`, sorted by (ball, wall), merged with the
/// old wall arena to keep history; the balls shared out among the members of `team` (one thread
/// without it).
#[allow(clippy::too_many_arguments)]
pub fn wall_contacts(
    old: &[WallContact],
    balls: &Balls,
    walls: &[Wall],
    contact: &LinearModel,
    extra: f64,
    dropped_energy: &mut Dropped,
    team: Option<&Team>,
) -> Vec<WallContact> {
    let model = &contact.stiffness;
    let (x, r, mu) = (&balls.position, &balls.radius, &balls.friction);
    // PFC4 ball properties take the smaller of the ball's and the wall's friction (physics.md
    // §2.2); the other conventions the wall's own.
    let mu_of = |wall: &Wall, ball: usize| match model {
        StiffnessConvention::BallSeries { .. } => {
            wall.friction.min(ball_friction(contact.friction, mu[ball]))
        }
        _ => wall.friction,
    };
    const CHUNK: usize = 1024;
    let n = x.len();
    // A mesh's many facets are looked up in a grid; the other walls are tested by every ball.
    let rmax = r.iter().copied().fold(0.0, f64::max);
    let index = WallIndex::new(walls, rmax + extra);
    let chunk = |ch: usize| {
        let mut out = Vec::new();
        let mut candidates = Vec::new();
        for i in ch * CHUNK..((ch + 1) * CHUNK).min(n) {
            let reach = r[i] + extra;
            index.candidates(x[i], &mut candidates);
            for &w in &candidates {
                let (w, wall) = (w as usize, &walls[w as usize]);
                // Far above a flat wall's plane, the wall is out of reach (the closest point is
                // no nearer than the plane).
                if !wall.shape.may_reach(x[i], reach) {
                    continue;
                }
                if let Some((cp, _)) = wall.shape.closest_point(x[i]) {
                    if (cp - x[i]).length() < reach {
                        out.push((i as u32, w as u32));
                    }
                }
            }
        }
        out
    };
    let pairs = map_on(team, n.div_ceil(CHUNK), chunk).concat();
    let mut out = Vec::with_capacity(pairs.len());
    let mut k = 0;
    for (b, w) in pairs {
        while k < old.len() && (old[k].ball, old[k].wall) < (b, w) {
            dropped_energy.slip += old[k].slip_energy;
            dropped_energy.dashpot += old[k].dashpot_energy;
            dropped_energy.rolling += old[k].rolling_slip;
            k += 1;
        }
        if k < old.len() && (old[k].ball, old[k].wall) == (b, w) {
            out.push(old[k]);
            k += 1;
        } else {
            let wall = &walls[w as usize];
            let ball = balls.stiffness(b as usize);
            let (kn, ks) = model.ball_wall(ball, wall.kn, wall.ks, wall.modulus_stiffness);
            let mut c = WallContact::new(b, w, kn, ks, mu_of(wall, b as usize));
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
        dropped_energy.slip += c.slip_energy;
        dropped_energy.dashpot += c.dashpot_energy;
        dropped_energy.rolling += c.rolling_slip;
    }
    out
}

#[cfg(test)]
pub(crate) mod tests {
    use super::candidate_pairs;
    use crate::team::Team;
    use glam::DVec3;
    use proptest::prelude::*;

    /// Every pair i < j with |x_i − x_j|² < (R_i + R_j + extra)², by brute force.
    pub(crate) fn brute_force(x: &[DVec3], r: &[f64], extra: f64) -> Vec<(u32, u32)> {
        let mut out = Vec::new();
        for i in 0..x.len() {
            for j in i + 1..x.len() {
                let cut = r[i] + r[j] + extra;
                if x[i].distance_squared(x[j]) < cut * cut {
                    out.push((i as u32, j as u32));
                }
            }
        }
        out
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        /// The cell list finds exactly the brute-force pairs, in (i, j) order, for packs dense and
        /// sparse, mono- and polydisperse (a large ball sets the cell size for the small ones),
        /// with up to four balls far outside the rest (two of them touching: a pair found in the
        /// border cells the grid of the bulk clamps them into).
        #[test]
        fn cell_list_finds_exactly_the_brute_force_pairs(
            balls in prop::collection::vec(
                ((0.0..0.05f64, 0.0..0.03f64, 0.0..0.08f64), 0.0005..0.004f64),
                2..300,
            ),
            extra in 0.0..0.002f64,
            big in any::<bool>(),
            far in 0..=4usize,
        ) {
            let mut x: Vec<DVec3> =
                balls.iter().map(|((a, b, c), _)| DVec3::new(*a, *b, *c)).collect();
            let mut r: Vec<f64> = balls.iter().map(|(_, r)| *r).collect();
            if big {
                r[0] = 0.012;
            }
            let outliers = [
                DVec3::new(500.0, 0.01, 0.02),
                DVec3::new(500.001, 0.01, 0.02),
                DVec3::new(-300.0, 20.0, 7.0),
                DVec3::new(0.02, 0.01, 1e4),
            ];
            for p in &outliers[..far] {
                x.push(*p);
                r.push(0.002);
            }
            let want = brute_force(&x, &r, extra);
            prop_assert_eq!(&candidate_pairs(&x, &r, extra, None), &want);
            let team = Team::new(2).unwrap();
            prop_assert_eq!(&candidate_pairs(&x, &r, extra, Some(&team)), &want);
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        /// The wall search finds exactly the balls whose closest point on a wall is within reach,
        /// however far from or close to the walls' planes, edges and tubes they lie.
        #[test]
        fn wall_search_finds_exactly_the_balls_within_reach(
            balls in prop::collection::vec(
                ((-0.02..0.07f64, -0.02..0.05f64, -0.01..0.02f64), 0.0005..0.004f64),
                1..200,
            ),
            extra in 0.0..0.002f64,
        ) {
            use crate::law::linear::StiffnessConvention;
            use crate::walls::{Wall, WallShape};
            let x: Vec<DVec3> = balls.iter().map(|((a, b, c), _)| DVec3::new(*a, *b, *c)).collect();
            let r: Vec<f64> = balls.iter().map(|(_, r)| *r).collect();
            let walls = vec![
                Wall::new(1, WallShape::Plane { point: DVec3::ZERO, normal: DVec3::Z }, 1e5, 5e4, 0.5),
                Wall::new(
                    2,
                    WallShape::Rectangle {
                        center: DVec3::new(0.02, 0.01, 0.004),
                        normal: DVec3::new(0.0, 0.6, 0.8),
                        axis_u: DVec3::X,
                        half_u: 0.015,
                        half_v: 0.01,
                    },
                    1e5,
                    5e4,
                    0.5,
                ),
                Wall::new(
                    3,
                    WallShape::Cylinder {
                        center: DVec3::new(0.025, 0.015, 0.005),
                        axis: DVec3::new(0.0, 1.0, 0.2).normalize(),
                        radius: 0.012,
                        half_length: 0.02,
                        inside: true,
                    },
                    1e5,
                    5e4,
                    0.5,
                ),
                Wall::new(
                    4,
                    WallShape::Cylinder {
                        center: DVec3::new(0.03, 0.01, 0.0),
                        axis: DVec3::Z,
                        radius: 0.005,
                        half_length: 0.01,
                        inside: false,
                    },
                    1e5,
                    5e4,
                    0.5,
                ),
                Wall::new(
                    5,
                    WallShape::Disk {
                        center: DVec3::new(0.04, 0.02, 0.006),
                        normal: DVec3::new(0.3, -0.2, 1.0).normalize(),
                        radius: 0.01,
                    },
                    1e5,
                    5e4,
                    0.5,
                ),
            ];
            let model = crate::law::linear::LinearModel {
                stiffness: StiffnessConvention::Contact { kn: 1e5, ks: 5e4 },
                friction: 0.5,
            };
            let mut b = crate::Balls::new();
            for (i, (&p, &ri)) in x.iter().zip(&r).enumerate() {
                b.push(i as u64 + 1, p, ri, 2600.0);
            }
            let found: Vec<(u32, u32)> =
                super::wall_contacts(
                    &[],
                    &b,
                    &walls,
                    &model,
                    extra,
                    &mut super::Dropped::default(),
                    None,
                )
                    .iter()
                    .map(|c| (c.ball, c.wall))
                    .collect();
            let mut want = Vec::new();
            for i in 0..x.len() {
                for (w, wall) in walls.iter().enumerate() {
                    if let Some((cp, _)) = wall.shape.closest_point(x[i]) {
                        if (cp - x[i]).length() < r[i] + extra {
                            want.push((i as u32, w as u32));
                        }
                    }
                }
            }
            prop_assert_eq!(found, want);
        }
    }

    #[test]
    fn coincident_and_collinear_balls_pair_up_once() {
        // Three balls on one spot and a row along x: every pair once, sorted.
        let mut x = vec![DVec3::splat(0.01); 3];
        x.extend((0..6).map(|k| DVec3::new(0.002 * k as f64, 0.0, 0.0)));
        let r = vec![0.001; x.len()];
        assert_eq!(
            candidate_pairs(&x, &r, 1e-4, None),
            brute_force(&x, &r, 1e-4)
        );
        assert_eq!(candidate_pairs(&x[..1], &r[..1], 1e-4, None), vec![]);
    }
}
