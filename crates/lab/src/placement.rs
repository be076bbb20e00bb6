//! Random placement of balls without overlap in a region (random sequential addition, PFC's
//! `ball generate`): each ball takes random centres until one leaves it whole inside the region
//! and clear of every ball placed before it and of the obstacles (balls already in the model).
//! Used by the specimens' generation (a box) and by the scenes' `[[generate]]` entries (a box or
//! a cylinder).
//!
//! Such placement fills a region only so far: a solid fraction of about 0.25–0.35 (the less, the
//! smaller the region, whose faces keep the centres a radius in), far below a packing's
//! 0.55–0.64. Denser packs are made by placing loose and compacting (gravity, a servo, the cell's
//! servo, or the lab's radius expansion).

use glam::DVec3;

/// A uniform number in [0, 1) from the top 53 bits of `rng`'s next u64: the draw of every
/// placement and of the specimens' radii.
pub fn uniform(rng: &mut rand_pcg::Pcg64) -> f64 {
    use rand_core::Rng;
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Tries of random centres for one ball before the region counts as full.
pub const TRIES: usize = 20_000;

/// A region the balls are placed in, each whole inside it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Region {
    /// The box [lo, hi] [m].
    Box {
        /// Lower corner [m].
        lo: DVec3,
        /// Upper corner [m].
        hi: DVec3,
    },
    /// The upright cylinder along coordinate axis `axis` (0, 1, 2) from `base` (the centre of
    /// its lower disc) [m], of radius `radius` [m] and length `length` [m].
    Cylinder {
        /// Centre of the lower disc [m].
        base: DVec3,
        /// Coordinate axis along which it stands (0 x, 1 y, 2 z).
        axis: usize,
        /// Radius [m].
        radius: f64,
        /// Length [m].
        length: f64,
    },
}

impl Region {
    /// The bounding box (lower and upper corners) [m].
    pub fn bounds(&self) -> (DVec3, DVec3) {
        match *self {
            Region::Box { lo, hi } => (lo, hi),
            Region::Cylinder {
                base,
                axis,
                radius,
                length,
            } => {
                let mut half = DVec3::splat(radius);
                half[axis] = 0.0;
                let mut top = base;
                top[axis] += length;
                (base - half, top + half)
            }
        }
    }

    /// The volume [m³].
    pub fn volume(&self) -> f64 {
        match *self {
            Region::Box { lo, hi } => (hi - lo).element_product(),
            Region::Cylinder { radius, length, .. } => {
                std::f64::consts::PI * radius * radius * length
            }
        }
    }

    /// A centre for a ball of radius `r` [m] from three uniform draws in [0, 1) (x, y, z), or
    /// `None` where it would stick out (a cylinder's corners; a region narrower than 2r). On the
    /// axes of `wrap` (a box's periodic axes) the centre may lie anywhere in the span.
    fn sample(&self, r: f64, u: [f64; 3], wrap: [bool; 3]) -> Option<DVec3> {
        let (lo, hi) = self.bounds();
        let m = DVec3::from_array(wrap.map(|w| if w { 0.0 } else { r }));
        let p = DVec3::new(
            lo.x + m.x + (hi.x - lo.x - 2.0 * m.x) * u[0],
            lo.y + m.y + (hi.y - lo.y - 2.0 * m.y) * u[1],
            lo.z + m.z + (hi.z - lo.z - 2.0 * m.z) * u[2],
        );
        if (hi - lo).min_element() < 2.0 * r {
            return None;
        }
        match *self {
            Region::Box { .. } => Some(p),
            Region::Cylinder {
                base, axis, radius, ..
            } => {
                let mut off = p - base;
                off[axis] = 0.0;
                (off.length_squared() <= (radius - r) * (radius - r)).then_some(p)
            }
        }
    }
}

/// Balls already in the model that the placed ones must keep clear of: centres [m] and radii
/// [m].
#[derive(Debug, Clone, Copy, Default)]
pub struct Obstacles<'a> {
    /// Centres [m].
    pub position: &'a [DVec3],
    /// Radii [m].
    pub radius: &'a [f64],
}

/// Why a placement stopped: ball `index` (from 0, in the order of the radii; the balls before it
/// were placed) found no room in [`TRIES`] tries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RegionFull {
    /// The ball that found no room (its index in the radii) [-].
    pub index: usize,
}

/// Places balls of radii `radii` [m] at random in `region`, each whole inside it and clear of the
/// balls before it and of `obstacles`, drawing uniform numbers in [0, 1) from `unit` (three a
/// try); returns the centres in the order of `radii`.
pub fn place(
    radii: &[f64],
    region: &Region,
    obstacles: Obstacles,
    unit: &mut dyn FnMut() -> f64,
) -> Result<Vec<DVec3>, RegionFull> {
    place_wrapped(radii, region, obstacles, [false; 3], unit)
}

/// [`place`] in a box that is a periodic cell on the axes of `wrap`: on those the centres lie
/// anywhere in the box's span (a ball may straddle its faces) and every ball keeps clear of the
/// others' images one span away. `wrap` must be all false for a cylinder.
pub fn place_wrapped(
    radii: &[f64],
    region: &Region,
    obstacles: Obstacles,
    wrap: [bool; 3],
    unit: &mut dyn FnMut() -> f64,
) -> Result<Vec<DVec3>, RegionFull> {
    assert!(
        matches!(region, Region::Box { .. }) || wrap == [false; 3],
        "periodic placement in a box only"
    );
    let (lo, hi) = region.bounds();
    let rmax = radii.iter().cloned().fold(0.0, f64::max);
    // The obstacles that could touch a ball in the region, and the cell that finds every pair
    // within reach in the 27 cells about a ball's own.
    let near: Vec<usize> = (0..obstacles.position.len())
        .filter(|&k| {
            let (p, r) = (obstacles.position[k], obstacles.radius[k]);
            let mut gap = (lo - p).max(p - hi).max(DVec3::ZERO);
            for a in (0..3).filter(|&a| wrap[a]) {
                gap[a] = 0.0;
            }
            gap.length() < r + rmax
        })
        .collect();
    let omax = near
        .iter()
        .map(|&k| obstacles.radius[k])
        .fold(0.0, f64::max);
    let mut grid = Grid::new(lo, hi, rmax + rmax.max(omax), wrap);
    for &k in &near {
        grid.insert(obstacles.position[k], obstacles.radius[k]);
    }
    let mut out = Vec::with_capacity(radii.len());
    for (k, &r) in radii.iter().enumerate() {
        let mut placed = false;
        for _ in 0..TRIES {
            let u = [unit(), unit(), unit()];
            let Some(p) = region.sample(r, u, wrap) else {
                continue;
            };
            if grid.clear(p, r) {
                grid.insert(p, r);
                out.push(p);
                placed = true;
                break;
            }
        }
        if !placed {
            return Err(RegionFull { index: k });
        }
    }
    Ok(out)
}

/// The cells of a placement: the balls it knows (obstacles, placed balls and, on periodic axes,
/// their images one span away) by the cell of their centre, clamped into the box's cells.
struct Grid {
    lo: DVec3,
    hi: DVec3,
    cell: f64,
    dims: [usize; 3],
    wrap: [bool; 3],
    cells: Vec<Vec<usize>>,
    pos: Vec<DVec3>,
    rad: Vec<f64>,
}

impl Grid {
    fn new(lo: DVec3, hi: DVec3, cell: f64, wrap: [bool; 3]) -> Self {
        let d = ((hi - lo) / cell).ceil().as_uvec3().max(glam::UVec3::ONE);
        let dims = [d.x as usize, d.y as usize, d.z as usize];
        Self {
            lo,
            hi,
            cell,
            dims,
            wrap,
            cells: vec![Vec::new(); dims[0] * dims[1] * dims[2]],
            pos: Vec::new(),
            rad: Vec::new(),
        }
    }

    /// The cell of `p`, clamped into the grid.
    fn cell_of(&self, p: DVec3) -> [usize; 3] {
        let c = ((p - self.lo) / self.cell).floor();
        [0, 1, 2].map(|a| (c[a].max(0.0) as usize).min(self.dims[a] - 1))
    }

    /// Adds a ball, and on the periodic axes its images one span away where it lies within a
    /// cell of a face (those images reach into the box's edge cells).
    fn insert(&mut self, p: DVec3, r: f64) {
        let mut shifts = vec![DVec3::ZERO];
        for a in (0..3).filter(|&a| self.wrap[a]) {
            let mut step = DVec3::ZERO;
            if p[a] - self.lo[a] < self.cell {
                step[a] = self.hi[a] - self.lo[a];
            } else if self.hi[a] - p[a] < self.cell {
                step[a] = self.lo[a] - self.hi[a];
            } else {
                continue;
            }
            let more: Vec<DVec3> = shifts.iter().map(|&s| s + step).collect();
            shifts.extend(more);
        }
        for s in shifts {
            let [i, j, k] = self.cell_of(p + s);
            self.cells[(k * self.dims[1] + j) * self.dims[0] + i].push(self.pos.len());
            self.pos.push(p + s);
            self.rad.push(r);
        }
    }

    /// True when a ball of radius `r` at `p` overlaps none of the balls known.
    fn clear(&self, p: DVec3, r: f64) -> bool {
        let [ci, cj, ck] = self.cell_of(p);
        let [nx, ny, nz] = self.dims;
        for z in ck.saturating_sub(1)..=(ck + 1).min(nz - 1) {
            for y in cj.saturating_sub(1)..=(cj + 1).min(ny - 1) {
                for x in ci.saturating_sub(1)..=(ci + 1).min(nx - 1) {
                    for &j in &self.cells[(z * ny + y) * nx + x] {
                        if self.pos[j].distance_squared(p) < (r + self.rad[j]).powi(2) {
                            return false;
                        }
                    }
                }
            }
        }
        true
    }
}

/// [`place_wrapped`] with the balls placed in order of decreasing radius (ties in their order), the
/// centres returned in the order of `radii`: a graded pack's coarse grains would find no room
/// among the fines placed before them. [`RegionFull::index`] counts in the order of placement.
pub fn place_largest_first(
    radii: &[f64],
    region: &Region,
    obstacles: Obstacles,
    wrap: [bool; 3],
    unit: &mut dyn FnMut() -> f64,
) -> Result<Vec<DVec3>, RegionFull> {
    let mut order: Vec<usize> = (0..radii.len()).collect();
    order.sort_by(|&a, &b| radii[b].total_cmp(&radii[a]));
    let sorted: Vec<f64> = order.iter().map(|&k| radii[k]).collect();
    let placed = place_wrapped(&sorted, region, obstacles, wrap, unit)?;
    let mut pos = vec![DVec3::ZERO; radii.len()];
    for (&k, p) in order.iter().zip(placed) {
        pos[k] = p;
    }
    Ok(pos)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_core::SeedableRng;

    fn clear(pos: &[DVec3], radii: &[f64], others: Obstacles) {
        for i in 0..pos.len() {
            for j in 0..i {
                let d = pos[i].distance(pos[j]);
                assert!(d >= radii[i] + radii[j], "{i} {j}: {d}");
            }
            for (p, r) in others.position.iter().zip(others.radius) {
                assert!(
                    pos[i].distance(*p) >= radii[i] + r,
                    "{i} against an obstacle"
                );
            }
        }
    }

    #[test]
    fn balls_are_placed_whole_inside_clear_of_each_other_and_of_the_obstacles() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(3);
        let radii: Vec<f64> = (0..300)
            .map(|_| 0.001 + 0.001 * uniform(&mut rng))
            .collect();
        // A big ball across the box's face and a small one inside it.
        let (op, or) = (
            [DVec3::new(0.0, 0.02, 0.02), DVec3::new(0.02, 0.02, 0.02)],
            [0.008, 0.0015],
        );
        let obstacles = Obstacles {
            position: &op,
            radius: &or,
        };
        let cylinder = Region::Cylinder {
            base: DVec3::new(0.02, 0.02, 0.0),
            axis: 2,
            radius: 0.02,
            length: 0.04,
        };
        let cube = Region::Box {
            lo: DVec3::ZERO,
            hi: DVec3::splat(0.04),
        };
        for region in [cube, cylinder] {
            let pos = place(&radii, &region, obstacles, &mut || uniform(&mut rng)).unwrap();
            clear(&pos, &radii, obstacles);
            let (lo, hi) = region.bounds();
            for (p, r) in pos.iter().zip(&radii) {
                assert!((p - *r).cmpge(lo).all() && (p + *r).cmple(hi).all(), "{p}");
                if let Region::Cylinder { base, radius, .. } = region {
                    let off = DVec3::new(p.x - base.x, p.y - base.y, 0.0);
                    assert!(off.length() + r <= radius * (1.0 + 1e-12), "{p}");
                }
            }
        }
    }

    #[test]
    fn a_periodic_box_is_filled_across_its_faces_clear_of_the_images() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(5);
        let radii: Vec<f64> = (0..400)
            .map(|_| 0.001 + 0.0005 * uniform(&mut rng))
            .collect();
        let l = 0.03;
        let region = Region::Box {
            lo: DVec3::ZERO,
            hi: DVec3::new(l, l, 0.02),
        };
        // x and y periodic, z between faces; an obstacle straddling the x faces.
        let (op, or) = ([DVec3::new(0.0005, 0.015, 0.01)], [0.003]);
        let obstacles = Obstacles {
            position: &op,
            radius: &or,
        };
        let wrap = [true, true, false];
        let pos =
            place_wrapped(&radii, &region, obstacles, wrap, &mut || uniform(&mut rng)).unwrap();
        let nearest = |d: DVec3| {
            DVec3::new(
                d.x - l * (d.x / l).round(),
                d.y - l * (d.y / l).round(),
                d.z,
            )
        };
        let mut straddle = 0;
        for i in 0..pos.len() {
            let (p, r) = (pos[i], radii[i]);
            assert!(
                p.z >= r && p.z <= 0.02 - r && (0.0..l).contains(&p.x) && (0.0..l).contains(&p.y)
            );
            if p.x < r || p.x > l - r || p.y < r || p.y > l - r {
                straddle += 1;
            }
            for j in 0..i {
                let d = nearest(pos[j] - p).length();
                assert!(d >= r + radii[j], "{i} {j}: {d}");
            }
            assert!(
                nearest(op[0] - p).length() >= r + or[0],
                "{i} against the obstacle"
            );
        }
        eprintln!("{straddle} of {} straddle a periodic face", pos.len());
        assert!(straddle > 20, "{straddle}");
    }

    #[test]
    fn a_full_region_says_which_ball_found_no_room() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(1);
        // Eight balls of 5 mm in a 2 cm cube fit (in its corners) at best; 40 do not.
        let region = Region::Box {
            lo: DVec3::ZERO,
            hi: DVec3::splat(0.02),
        };
        let e = place(&[0.005; 40], &region, Obstacles::default(), &mut || {
            uniform(&mut rng)
        });
        let full = e.unwrap_err();
        assert!(full.index >= 1 && full.index <= 8, "{full:?}");
        // A ball wider than the region has no room at all.
        let e = place(&[0.011], &region, Obstacles::default(), &mut || {
            uniform(&mut rng)
        });
        assert_eq!(e.unwrap_err(), RegionFull { index: 0 });
    }
}
