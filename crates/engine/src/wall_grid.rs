//! The walls a ball may touch, found without testing every wall: a mesh of thousands of facets
//! (a tool or a bin from CAD) would otherwise cost every ball a test of every facet at each
//! neighbour rebuild.
//!
//! The triangles of a model with many of them are binned into a uniform grid of cells over their
//! boxes, each box grown by the largest reach a ball may have (its radius plus the detection margin
//! and the skin); a ball then tests the triangles listed in its cell, and every other wall (planes,
//! rectangles, discs, cylinders, or a few triangles) as before. The grid is made afresh at each
//! rebuild, where the walls are. A ball's candidates come in ascending wall order, so the pairs
//! found, and every result, are those of testing every wall.

use crate::walls::{Wall, WallShape};
use glam::DVec3;

/// Below this many triangles every wall is tested against every ball.
pub const GRID_MIN_TRIANGLES: usize = 32;

/// At most this many cells (the cell grows to keep the grid within it).
const MAX_CELLS: usize = 1 << 21;

/// The candidate walls of the balls of one neighbour rebuild.
#[derive(Debug, Clone, Default)]
pub struct WallIndex {
    /// The walls every ball tests (ascending indices).
    always: Vec<u32>,
    /// The grid's lower corner [m].
    origin: DVec3,
    /// Cell size [m].
    cell: f64,
    /// Cells along x, y, z.
    dims: [usize; 3],
    /// Where each cell's list starts in `list` (one more entry than cells).
    start: Vec<u32>,
    /// The triangles of each cell, ascending.
    list: Vec<u32>,
}

impl WallIndex {
    /// The index of `walls` for balls of reach at most `reach` [m] (radius + margin + skin).
    pub fn new(walls: &[Wall], reach: f64) -> Self {
        let triangles: Vec<usize> = (0..walls.len())
            .filter(|&w| matches!(walls[w].shape, WallShape::Triangle { .. }))
            .collect();
        if triangles.len() < GRID_MIN_TRIANGLES || !(reach.is_finite() && reach > 0.0) {
            return Self {
                always: (0..walls.len() as u32).collect(),
                ..Self::default()
            };
        }
        let boxes: Vec<(DVec3, DVec3)> = triangles
            .iter()
            .map(|&w| {
                let WallShape::Triangle { vertices: v, .. } = walls[w].shape else {
                    unreachable!("a triangle");
                };
                let lo = v[0].min(v[1]).min(v[2]) - DVec3::splat(reach);
                let hi = v[0].max(v[1]).max(v[2]) + DVec3::splat(reach);
                (lo, hi)
            })
            .collect();
        let (lo, hi) = boxes
            .iter()
            .fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(a, b), (l, h)| {
                (a.min(*l), b.max(*h))
            });
        if !(lo.is_finite() && hi.is_finite()) {
            return Self {
                always: (0..walls.len() as u32).collect(),
                ..Self::default()
            };
        }
        // Cells of twice the reach, or larger where the grid would have too many.
        let size = hi - lo;
        let mut cell = 2.0 * reach;
        let count = |c: f64| (size / c).ceil().max(DVec3::ONE);
        while count(cell).x * count(cell).y * count(cell).z > MAX_CELLS as f64 {
            cell *= 1.5;
        }
        let d = count(cell);
        let dims = [d.x as usize, d.y as usize, d.z as usize];
        let ncells = dims[0] * dims[1] * dims[2];
        let range = |l: DVec3, h: DVec3| {
            let a = ((l - lo) / cell).floor();
            let b = ((h - lo) / cell).floor();
            let clamp = |v: f64, k: usize| (v.max(0.0) as usize).min(dims[k] - 1);
            (
                [clamp(a.x, 0), clamp(a.y, 1), clamp(a.z, 2)],
                [clamp(b.x, 0), clamp(b.y, 1), clamp(b.z, 2)],
            )
        };
        let for_cells = |l: DVec3, h: DVec3, f: &mut dyn FnMut(usize)| {
            let (a, b) = range(l, h);
            for z in a[2]..=b[2] {
                for y in a[1]..=b[1] {
                    for x in a[0]..=b[0] {
                        f((z * dims[1] + y) * dims[0] + x);
                    }
                }
            }
        };
        // Counted, then filled in wall order: each cell's list ascending.
        let mut start = vec![0u32; ncells + 1];
        for (l, h) in &boxes {
            for_cells(*l, *h, &mut |c| start[c + 1] += 1);
        }
        for c in 0..ncells {
            start[c + 1] += start[c];
        }
        let mut fill = start.clone();
        let mut list = vec![0u32; start[ncells] as usize];
        for (t, (l, h)) in boxes.iter().enumerate() {
            for_cells(*l, *h, &mut |c| {
                list[fill[c] as usize] = triangles[t] as u32;
                fill[c] += 1;
            });
        }
        let always = (0..walls.len() as u32)
            .filter(|&w| !matches!(walls[w as usize].shape, WallShape::Triangle { .. }))
            .collect();
        Self {
            always,
            origin: lo,
            cell,
            dims,
            start,
            list,
        }
    }

    /// The walls a ball at `x` [m] may touch, ascending, into `out` (cleared first).
    pub fn candidates(&self, x: DVec3, out: &mut Vec<u32>) {
        out.clear();
        let cell = self.cell_of(x).map_or(&[][..], |c| {
            &self.list[self.start[c] as usize..self.start[c + 1] as usize]
        });
        // The two ascending lists merged.
        let (mut i, mut j) = (0, 0);
        while i < self.always.len() || j < cell.len() {
            let take_always =
                j == cell.len() || (i < self.always.len() && self.always[i] < cell[j]);
            if take_always {
                out.push(self.always[i]);
                i += 1;
            } else {
                out.push(cell[j]);
                j += 1;
            }
        }
    }

    /// The cell of `x`, or `None` outside the grid (no triangle within reach there).
    fn cell_of(&self, x: DVec3) -> Option<usize> {
        if self.start.is_empty() {
            return None;
        }
        let p = (x - self.origin) / self.cell;
        if !(p.x >= 0.0 && p.y >= 0.0 && p.z >= 0.0) {
            return None;
        }
        let (cx, cy, cz) = (p.x as usize, p.y as usize, p.z as usize);
        let [nx, ny, nz] = self.dims;
        (cx < nx && cy < ny && cz < nz).then(|| (cz * ny + cy) * nx + cx)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// 80 triangles scattered over a 0.2 m cube (sizes from 1 mm to 5 cm), and two planes.
    fn walls(seed: u64) -> Vec<Wall> {
        let mut h = seed | 1;
        let mut rnd = || {
            h ^= h << 13;
            h ^= h >> 7;
            h ^= h << 17;
            (h % 10_000) as f64 / 10_000.0
        };
        let mut walls = vec![Wall::new(
            0,
            WallShape::Plane {
                point: DVec3::ZERO,
                normal: DVec3::Z,
            },
            1.0,
            1.0,
            0.0,
        )];
        while walls.len() < 81 {
            let c = DVec3::new(rnd(), rnd(), rnd()) * 0.2;
            let s = 0.001 + 0.05 * rnd();
            let v = [0, 1, 2].map(|_| c + (DVec3::new(rnd(), rnd(), rnd()) - 0.5) * s);
            if let Some(shape) = crate::mesh::triangle(v) {
                walls.push(Wall::new(walls.len() as u64, shape, 1.0, 1.0, 0.0));
            }
        }
        walls.push(Wall::new(
            99,
            WallShape::Plane {
                point: DVec3::splat(0.2),
                normal: -DVec3::X,
            },
            1.0,
            1.0,
            0.0,
        ));
        walls
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        /// The grid's candidates of a ball hold, ascending, every wall whose nearest point is
        /// within reach (brute force over all the walls), and every wall that is not a triangle.
        #[test]
        fn the_grid_misses_no_wall_within_reach(
            seed in 1u64..1_000_000,
            (x, y, z) in (-0.05..0.25f64, -0.05..0.25f64, -0.05..0.25f64),
            reach in 0.001..0.02f64,
        ) {
            let walls = walls(seed);
            let index = WallIndex::new(&walls, reach);
            prop_assert!(!index.list.is_empty(), "the grid is used");
            let p = DVec3::new(x, y, z);
            let mut got = Vec::new();
            index.candidates(p, &mut got);
            prop_assert!(got.windows(2).all(|w| w[0] < w[1]), "{:?}", got);
            for (w, wall) in walls.iter().enumerate() {
                let near = wall
                    .shape
                    .closest_point(p)
                    .is_some_and(|(cp, _)| (cp - p).length() < reach);
                let triangle = matches!(wall.shape, WallShape::Triangle { .. });
                if near || !triangle {
                    prop_assert!(got.contains(&(w as u32)), "wall {} missed", w);
                }
            }
        }
    }

    #[test]
    fn few_triangles_are_tested_by_every_ball() {
        let w = walls(7);
        let index = WallIndex::new(&w[..GRID_MIN_TRIANGLES], 0.01);
        let mut got = Vec::new();
        index.candidates(DVec3::splat(5.0), &mut got);
        assert_eq!(got, (0..GRID_MIN_TRIANGLES as u32).collect::<Vec<_>>());
        // With them all, a ball far from every triangle tests only the two planes.
        let index = WallIndex::new(&w, 0.01);
        index.candidates(DVec3::splat(5.0), &mut got);
        assert_eq!(got, vec![0, w.len() as u32 - 1]);
    }
}
