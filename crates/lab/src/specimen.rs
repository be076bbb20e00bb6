//! Specimens: seeded sphere packs in a box, made by gravitational settling (the paper's method,
//! physics.md §5.1) or by radius expansion (§5.2), with floater elimination; saved as files so that
//! one specimen serves many tests. The generation procedure itself is in [`crate::genesis`].

use crate::error::LabError;
pub use crate::gradation::GradationBin;
use crate::material::Material;
use crate::placement::uniform;
use glam::DVec3;
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};
use soildem_engine::{Balls, EngineConfig, Simulation, Timestep};

/// How a specimen is generated.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Balls rain into the box under gravity (α = 0.7) in successive fillings until the box holds the
    /// target solid volume; balls above the top are removed (the paper, §2.3).
    Settle,
    /// Balls placed at low density grow by a common factor to the exact target porosity and are
    /// cycled to equilibrium (Potyondy–Cundall genesis).
    Expand,
}

/// Specimen generation parameters.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct SpecimenConfig {
    /// Generation method: `expand` (radius expansion) or `settle` (rain under gravity).
    pub method: Method,
    /// Smallest radius R_min [m].
    pub radius_min: f64,
    /// Largest radius R_max [m]; radii are uniform in [R_min, R_max] (equal: mono-sized), or
    /// drawn from the size classes of `gradation` or `sieve_curve`, which must lie within
    /// [R_min, R_max].
    pub radius_max: f64,
    /// A graded specimen (PFC's `ball distribute` bins): size classes, each with radii uniform
    /// in its own range and a share of the solid volume; empty (the default): radii uniform in
    /// [R_min, R_max]. In a file, one `[[specimen.gradation]]` table a class.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub gradation: Vec<GradationBin>,
    /// A graded specimen from a sieve curve: points [d, P] of sieve size d [m] (ascending) and
    /// percent passing P [%] (by mass, not decreasing, 100 at the last); the classes lie between
    /// consecutive sieves (radii d/2, uniform), the fraction finer than the first sieve left out.
    /// Either this or `gradation`; empty (the default): neither.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub sieve_curve: Vec<[f64; 2]>,
    /// Target porosity n [-].
    pub porosity: f64,
    /// Seed of the random generator (positions and radii) [-].
    pub seed: u64,
    /// Friction μ used while the specimen forms [-] (lower gives a denser pack).
    pub genesis_friction: f64,
    /// Floater elimination: balls with fewer contacts are grown or removed; 0 disables [-].
    pub min_coordination: u32,
    /// Equilibrium criterion: mean unbalanced-force ratio [-].
    pub equilibrium_ratio: f64,
    /// Cap on the steps of each equilibration of the genesis (after the growth, and after each
    /// fill) [steps]; the growth and floater phases have their own caps (4,000 and 5,000 steps).
    pub max_steps: u64,
}

impl Default for SpecimenConfig {
    /// The direct-shear specimen: r uniform in 2.55–3.45 mm, n = 0.40, gravitational settling.
    fn default() -> Self {
        Self {
            method: Method::Settle,
            radius_min: 2.55e-3,
            radius_max: 3.45e-3,
            gradation: Vec::new(),
            sieve_curve: Vec::new(),
            porosity: 0.40,
            seed: 1,
            genesis_friction: 0.0,
            min_coordination: 0,
            equilibrium_ratio: 1e-3,
            max_steps: 60_000,
        }
    }
}

impl SpecimenConfig {
    /// Checks the values (keys named `specimen.<key>`).
    pub fn validate(&self) -> Result<(), LabError> {
        let bad = |k: &str, v: f64, a: &str| Err(LabError::config(&format!("specimen.{k}"), v, a));
        if !(self.radius_min.is_finite() && self.radius_min > 0.0) {
            return bad("radius_min", self.radius_min, "> 0 m");
        }
        if !(self.radius_max.is_finite() && self.radius_max >= self.radius_min) {
            let at_least = format!(">= radius_min = {} m", self.radius_min);
            return bad("radius_max", self.radius_max, &at_least);
        }
        crate::gradation::validate(self)?;
        if !(self.porosity > 0.2 && self.porosity < 0.9) {
            return bad("porosity", self.porosity, "0.2 < n < 0.9");
        }
        if !(self.genesis_friction.is_finite() && self.genesis_friction >= 0.0) {
            return bad("genesis_friction", self.genesis_friction, ">= 0");
        }
        if self.min_coordination > 6 {
            return bad("min_coordination", self.min_coordination as f64, "0..=6");
        }
        if !(self.equilibrium_ratio > 0.0 && self.equilibrium_ratio < 1.0) {
            return bad("equilibrium_ratio", self.equilibrium_ratio, "0 < r < 1");
        }
        if self.max_steps == 0 || self.max_steps > crate::MAX_STEPS {
            let range = format!("1 to {:e}", crate::MAX_STEPS as f64);
            return bad("max_steps", self.max_steps as f64, &range);
        }
        Ok(())
    }

    /// Mean ball volume E[(4/3)πR³] [m³] for R uniform in [R_min, R_max], or of the graded
    /// specimen: 1/Σ_k (f_k/V̄_k), the classes' shares f_k of the solid volume over their mean
    /// ball volumes V̄_k.
    pub fn mean_ball_volume(&self) -> f64 {
        let classes = self.classes();
        if classes.is_empty() {
            return crate::gradation::mean_volume(self.radius_min, self.radius_max);
        }
        crate::gradation::mean_ball_volume(&classes)
    }

    /// True when the radii come from size classes (`gradation` or `sieve_curve`).
    pub fn is_graded(&self) -> bool {
        !(self.gradation.is_empty() && self.sieve_curve.is_empty())
    }

    /// The size classes: `gradation`'s, or those between consecutive sieves of `sieve_curve`
    /// (radii half the sieve sizes, shares the differences of percent passing over the curve's
    /// span, intervals of no share left out); empty for radii uniform in [R_min, R_max].
    pub fn classes(&self) -> Vec<GradationBin> {
        if self.sieve_curve.is_empty() {
            return self.gradation.clone();
        }
        crate::gradation::from_sieve_curve(&self.sieve_curve)
    }
}

/// What was achieved (written into the specimen file and every result).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
pub struct SpecimenReport {
    /// Number of balls.
    pub balls: usize,
    /// Porosity of the box n = 1 − V_solid/V_box [-].
    pub porosity: f64,
    /// Mean coordination number C_n (ball and wall contacts per ball) [-].
    pub coordination_number: f64,
    /// Bulk density ρ_b = ρ_s(1 − n) [kg/m³].
    pub bulk_density: f64,
    /// Balls with fewer than `min_coordination` contacts left at the end.
    pub floaters: usize,
    /// Genesis steps run.
    pub steps: u64,
    /// Generation method: `expand` (radius expansion) or `settle` (rain under gravity).
    pub method: String,
    /// A graded specimen's share of the solid volume in each class of `gradation`, as made
    /// (the classes' targets drawn at random, ball by ball) [-]; empty without gradation.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub gradation: Vec<f64>,
}

/// A sphere pack in the box [0, size.x] × [0, size.y] × [0, size.z].
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Specimen {
    /// Box size L_x, L_y, L_z [m].
    pub size: DVec3,
    /// Solid density ρ_s [kg/m³].
    pub density: f64,
    /// Ball identifiers.
    pub ids: Vec<u64>,
    /// Ball centres [m].
    pub positions: Vec<DVec3>,
    /// Ball radii [m].
    pub radii: Vec<f64>,
    /// How it was made and what it is.
    pub report: SpecimenReport,
}

/// Mean unbalanced-force ratio Σ|F_unbal| / Σ|F_contact| (PFC `model solve` convention); see
/// [`Simulation::unbalanced_ratio`].
pub fn unbalanced_ratio(sim: &Simulation) -> f64 {
    sim.unbalanced_ratio()
}

/// The engine configuration of a specimen's generation in the box [0, `size`] [m].
pub(crate) fn engine_config(
    material: &Material,
    friction: f64,
    gravity: bool,
    size: DVec3,
) -> EngineConfig {
    let mut lin = material.linear_model();
    lin.friction = friction;
    EngineConfig {
        timestep: Timestep::Auto { safety: 0.8 },
        gravity: if gravity {
            DVec3::new(0.0, 0.0, -9.81)
        } else {
            DVec3::ZERO
        },
        local_damping: 0.7,
        contact: lin,
        bond: Some(material.bond_model()),
        rolling: None,
        detection_margin: material.bond.gap,
        track_energy: false,
        max_overlap_ratio: 0.5,
        threads: 1,
        domain: Some(crate::rig::lab_domain(size)),
        periodic: None,
        ..EngineConfig::default()
    }
}

/// Places `radii` at random without overlap in the region [lo, hi] (ball fully inside); returns the
/// positions (in the order of `radii`), or an error if the region is too full. With
/// `largest_first`, the balls are placed in order of decreasing radius (ties in their order): a
/// graded specimen's coarse grains would find no room among the fines placed before them.
pub(crate) fn random_positions(
    radii: &[f64],
    lo: DVec3,
    hi: DVec3,
    rng: &mut Pcg64,
    largest_first: bool,
) -> Result<Vec<DVec3>, LabError> {
    let region = crate::placement::Region::Box { lo, hi };
    let none = crate::placement::Obstacles::default();
    let unit = &mut || uniform(rng);
    let placed = if largest_first {
        crate::placement::place_largest_first(radii, &region, none, [false; 3], unit)
    } else {
        crate::placement::place(radii, &region, none, unit)
    };
    placed.map_err(|full| {
        LabError::Generation(format!(
            "could not place ball {} of {} without overlap: the region is too full",
            full.index + 1,
            radii.len()
        ))
    })
}

/// The permutation that sorts `pos` along a Morton (Z-order) curve over cells of size `cell` [m];
/// ties (same cell) keep their order.
pub fn spatial_order(pos: &[DVec3], cell: f64) -> Vec<usize> {
    fn spread(v: u64) -> u64 {
        // Inserts two zero bits between the low 21 bits of v.
        let mut x = v & 0x1f_ffff;
        x = (x | x << 32) & 0x1f_0000_0000_ffff;
        x = (x | x << 16) & 0x1f_0000_ff00_00ff;
        x = (x | x << 8) & 0x100f_00f0_0f00_f00f;
        x = (x | x << 4) & 0x10c3_0c30_c30c_30c3;
        x = (x | x << 2) & 0x1249_2492_4924_9249;
        x
    }
    let lo = pos.iter().fold(DVec3::INFINITY, |a, p| a.min(*p));
    let key = |p: DVec3| {
        let c = ((p - lo) / cell).floor().max(DVec3::ZERO).as_u64vec3();
        spread(c.x) | spread(c.y) << 1 | spread(c.z) << 2
    };
    let mut order: Vec<usize> = (0..pos.len()).collect();
    order.sort_by_key(|&k| key(pos[k]));
    order
}

/// `n` radii [m]: uniform in [R_min, R_max], one draw a ball; or, for a graded specimen,
/// [`crate::gradation::draw`] (two draws a ball).
pub(crate) fn draw_radii(cfg: &SpecimenConfig, n: usize, rng: &mut Pcg64) -> Vec<f64> {
    if !cfg.is_graded() {
        return (0..n)
            .map(|_| cfg.radius_min + (cfg.radius_max - cfg.radius_min) * uniform(rng))
            .collect();
    }
    crate::gradation::draw(&cfg.classes(), n, &mut || uniform(rng))
}

/// Solid volume of the balls below height `h` (spherical caps cut at z = h) [m³], and the top of
/// the highest ball [m].
pub fn solid_in_box(b: &Balls, h: f64) -> (f64, f64) {
    let mut v = 0.0;
    let mut top: f64 = 0.0;
    for (p, &r) in b.position.iter().zip(&b.radius) {
        top = top.max(p.z + r);
        let d = h - p.z; // distance from the centre up to the cut
        let full = 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
        v += if d >= r {
            full
        } else if d <= -r {
            0.0
        } else {
            // Part below the plane = full − cap of height r − d.
            let hc = r - d;
            full - std::f64::consts::PI * hc * hc * (3.0 * r - hc) / 3.0
        };
    }
    (v, top)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_core::{Rng, SeedableRng};

    /// The Morton order is a permutation and keeps neighbours close in index: on a shuffled
    /// 16³ lattice, the mean index distance of face neighbours drops from ≈ N/3 to a few dozen.
    #[test]
    fn spatial_order_keeps_neighbours_close() {
        let n = 16usize;
        let mut pos: Vec<DVec3> = (0..n * n * n)
            .map(|k| DVec3::new((k % n) as f64, (k / n % n) as f64, (k / (n * n)) as f64))
            .collect();
        let mut rng = Pcg64::seed_from_u64(7);
        for i in (1..pos.len()).rev() {
            let j = (rng.next_u64() % (i as u64 + 1)) as usize;
            pos.swap(i, j);
        }
        let mean_gap = |p: &[DVec3]| {
            let index: std::collections::HashMap<[i64; 3], usize> = p
                .iter()
                .enumerate()
                .map(|(i, q)| ([q.x as i64, q.y as i64, q.z as i64], i))
                .collect();
            let (mut sum, mut count) = (0usize, 0usize);
            for (i, q) in p.iter().enumerate() {
                let c = [q.x as i64, q.y as i64, q.z as i64];
                for d in 0..3 {
                    let mut nb = c;
                    nb[d] += 1;
                    if let Some(&j) = index.get(&nb) {
                        sum += i.abs_diff(j);
                        count += 1;
                    }
                }
            }
            sum as f64 / count as f64
        };
        let before = mean_gap(&pos);
        let order = spatial_order(&pos, 1.0);
        let mut seen = vec![false; pos.len()];
        for &k in &order {
            assert!(!seen[k]);
            seen[k] = true;
        }
        let sorted: Vec<DVec3> = order.iter().map(|&k| pos[k]).collect();
        let after = mean_gap(&sorted);
        assert!(before > 1000.0, "shuffled: {before}");
        assert!(after < 200.0, "Morton order: {after} (shuffled {before})");
    }

    /// Without classes the radii are drawn as they always were: uniform in [R_min, R_max], one
    /// draw a ball (so an ungraded specimen is the same ball for ball).
    #[test]
    fn ungraded_radii_take_one_draw_a_ball() {
        let plain = SpecimenConfig::default();
        assert!(!plain.is_graded() && plain.classes().is_empty());
        let (mut a, mut b) = (Pcg64::seed_from_u64(3), Pcg64::seed_from_u64(3));
        for r in draw_radii(&plain, 10, &mut a) {
            let want = plain.radius_min + (plain.radius_max - plain.radius_min) * uniform(&mut b);
            assert_eq!(r, want);
        }
    }
}
