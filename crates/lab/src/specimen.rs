//! Specimens: seeded sphere packs in a box, made by gravitational settling (the paper's method,
//! physics.md §5.1) or by radius expansion (§5.2), with floater elimination; saved as files so that
//! one specimen serves many tests. The generation procedure itself is in [`crate::genesis`].

use crate::error::LabError;
use crate::material::Material;
use glam::DVec3;
use rand_core::Rng;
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
    /// drawn from the bins of `gradation`, which must lie within [R_min, R_max].
    pub radius_max: f64,
    /// A graded specimen (PFC's `ball distribute` bins): size classes, each with radii uniform
    /// in its own range and a share of the solid volume; empty (the default): radii uniform in
    /// [R_min, R_max]. In a file, one `[[specimen.gradation]]` table a class.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub gradation: Vec<GradationBin>,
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

/// One size class of a graded specimen ([`SpecimenConfig::gradation`]).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct GradationBin {
    /// Smallest radius of the class [m].
    pub radius_min: f64,
    /// Largest radius of the class [m]; its radii are uniform in [radius_min, radius_max].
    pub radius_max: f64,
    /// The class's share of the solid volume (of the mass, for one grain density) [-]; the
    /// shares of all classes add up to 1.
    pub volume_fraction: f64,
}

impl GradationBin {
    /// Mean ball volume E[(4/3)πR³] for R uniform in the class [m³].
    fn mean_volume(&self) -> f64 {
        mean_volume(self.radius_min, self.radius_max)
    }
}

/// Mean ball volume E[(4/3)πR³] for R uniform in [`a`, `b`] [m³].
fn mean_volume(a: f64, b: f64) -> f64 {
    4.0 / 3.0 * std::f64::consts::PI * (a + b) * (a * a + b * b) / 4.0
}

impl Default for SpecimenConfig {
    /// The direct-shear specimen: r uniform in 2.55–3.45 mm, n = 0.40, gravitational settling.
    fn default() -> Self {
        Self {
            method: Method::Settle,
            radius_min: 2.55e-3,
            radius_max: 3.45e-3,
            gradation: Vec::new(),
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
        self.validate_gradation()?;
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

    /// Checks the classes of `gradation` (keys `specimen.gradation[k].<key>`, k from 1): each
    /// range within [R_min, R_max], each share above 0, the shares adding up to 1 (to 1e-6).
    fn validate_gradation(&self) -> Result<(), LabError> {
        let (lo, hi) = (self.radius_min, self.radius_max);
        for (k, bin) in self.gradation.iter().enumerate() {
            let key = |name: &str| format!("specimen.gradation[{}].{name}", k + 1);
            if !(bin.radius_min >= lo && bin.radius_min <= hi) {
                let within = format!("within [radius_min, radius_max] = [{lo}, {hi}] m");
                return Err(LabError::config(
                    &key("radius_min"),
                    bin.radius_min,
                    &within,
                ));
            }
            if !(bin.radius_max >= bin.radius_min && bin.radius_max <= hi) {
                let within = format!(
                    "within [this class's radius_min, specimen.radius_max] = [{}, {hi}] m",
                    bin.radius_min
                );
                return Err(LabError::config(
                    &key("radius_max"),
                    bin.radius_max,
                    &within,
                ));
            }
            if !(bin.volume_fraction > 0.0 && bin.volume_fraction <= 1.0) {
                let f = bin.volume_fraction;
                return Err(LabError::config(&key("volume_fraction"), f, "0 < f <= 1"));
            }
        }
        let total: f64 = self.gradation.iter().map(|b| b.volume_fraction).sum();
        if !self.gradation.is_empty() && (total - 1.0).abs() > 1e-6 {
            return Err(LabError::config(
                "specimen.gradation (the volume_fraction of all classes)",
                total,
                "a sum of 1 (to 1e-6)",
            ));
        }
        Ok(())
    }

    /// Mean ball volume E[(4/3)πR³] [m³] for R uniform in [R_min, R_max], or of the graded
    /// specimen: 1/Σ_k (f_k/V̄_k), the classes' shares f_k of the solid volume over their mean
    /// ball volumes V̄_k.
    pub fn mean_ball_volume(&self) -> f64 {
        if self.gradation.is_empty() {
            return mean_volume(self.radius_min, self.radius_max);
        }
        1.0 / self
            .gradation
            .iter()
            .map(|b| b.volume_fraction / b.mean_volume())
            .sum::<f64>()
    }

    /// The share of the balls (by number) in each class of `gradation`: f_k/V̄_k normalised.
    pub fn number_fractions(&self) -> Vec<f64> {
        let v = self.mean_ball_volume();
        self.gradation
            .iter()
            .map(|b| b.volume_fraction / b.mean_volume() * v)
            .collect()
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

fn uniform(rng: &mut Pcg64) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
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
    if largest_first {
        let mut order: Vec<usize> = (0..radii.len()).collect();
        order.sort_by(|&a, &b| radii[b].total_cmp(&radii[a]));
        let sorted: Vec<f64> = order.iter().map(|&k| radii[k]).collect();
        let placed = random_positions(&sorted, lo, hi, rng, false)?;
        let mut pos = vec![DVec3::ZERO; radii.len()];
        for (&k, p) in order.iter().zip(placed) {
            pos[k] = p;
        }
        return Ok(pos);
    }
    let rmax = radii.iter().cloned().fold(0.0, f64::max);
    let cell = 2.0 * rmax;
    let dims = ((hi - lo) / cell).ceil().as_uvec3().max(glam::UVec3::ONE);
    let (nx, ny, nz) = (dims.x as usize, dims.y as usize, dims.z as usize);
    let mut grid: Vec<Vec<usize>> = vec![Vec::new(); nx * ny * nz];
    let cell_of = |p: DVec3| {
        let c = ((p - lo) / cell).floor();
        (
            (c.x.max(0.0) as usize).min(nx - 1),
            (c.y.max(0.0) as usize).min(ny - 1),
            (c.z.max(0.0) as usize).min(nz - 1),
        )
    };
    let mut pos: Vec<DVec3> = Vec::with_capacity(radii.len());
    for (k, &r) in radii.iter().enumerate() {
        let mut placed = false;
        for _ in 0..20_000 {
            let p = DVec3::new(
                lo.x + r + (hi.x - lo.x - 2.0 * r) * uniform(rng),
                lo.y + r + (hi.y - lo.y - 2.0 * r) * uniform(rng),
                lo.z + r + (hi.z - lo.z - 2.0 * r) * uniform(rng),
            );
            let (ci, cj, ck) = cell_of(p);
            let mut ok = true;
            'search: for z in ck.saturating_sub(1)..=(ck + 1).min(nz - 1) {
                for y in cj.saturating_sub(1)..=(cj + 1).min(ny - 1) {
                    for x in ci.saturating_sub(1)..=(ci + 1).min(nx - 1) {
                        for &j in &grid[(z * ny + y) * nx + x] {
                            if pos[j].distance_squared(p) < (r + radii[j]).powi(2) {
                                ok = false;
                                break 'search;
                            }
                        }
                    }
                }
            }
            if ok {
                grid[(ck * ny + cj) * nx + ci].push(k);
                pos.push(p);
                placed = true;
                break;
            }
        }
        if !placed {
            return Err(LabError::Generation(format!(
                "could not place ball {} of {} without overlap: the region is too full",
                k + 1,
                radii.len()
            )));
        }
    }
    Ok(pos)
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

/// `n` radii [m]: uniform in [R_min, R_max], one draw a ball; or, for a graded specimen, a class
/// drawn by its share of the balls' number, then the radius uniform in the class (two draws).
pub(crate) fn draw_radii(cfg: &SpecimenConfig, n: usize, rng: &mut Pcg64) -> Vec<f64> {
    if cfg.gradation.is_empty() {
        return (0..n)
            .map(|_| cfg.radius_min + (cfg.radius_max - cfg.radius_min) * uniform(rng))
            .collect();
    }
    let mut upto = 0.0;
    let cumulative: Vec<f64> = cfg
        .number_fractions()
        .iter()
        .map(|p| {
            upto += p;
            upto
        })
        .collect();
    (0..n)
        .map(|_| {
            let u = uniform(rng) * upto;
            let k = cumulative
                .iter()
                .position(|&c| u < c)
                .unwrap_or(cumulative.len() - 1);
            let b = &cfg.gradation[k];
            b.radius_min + (b.radius_max - b.radius_min) * uniform(rng)
        })
        .collect()
}

/// The share of the solid volume in each class of `cfg.gradation` of the balls of radii `radii`
/// [m]: a ball counts in the first class whose range holds it, or, grown out of its class by
/// floater elimination (at most 10 %), in the class whose range lies nearest; empty without
/// gradation.
pub fn gradation_achieved(cfg: &SpecimenConfig, radii: &[f64]) -> Vec<f64> {
    let mut v = vec![0.0; cfg.gradation.len()];
    if v.is_empty() {
        return v;
    }
    let off = |b: &GradationBin, r: f64| (b.radius_min - r).max(r - b.radius_max).max(0.0);
    for &r in radii {
        let mut k = 0;
        for (j, b) in cfg.gradation.iter().enumerate() {
            if off(b, r) < off(&cfg.gradation[k], r) {
                k = j;
            }
        }
        v[k] += r * r * r;
    }
    let total: f64 = radii.iter().map(|r| r * r * r).sum();
    v.iter().map(|x| x / total).collect()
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
    use rand_core::SeedableRng;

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

    fn graded() -> SpecimenConfig {
        let bin = |radius_min, radius_max, volume_fraction| GradationBin {
            radius_min,
            radius_max,
            volume_fraction,
        };
        SpecimenConfig {
            radius_min: 3e-4,
            radius_max: 3e-3,
            gradation: vec![
                bin(3e-4, 6e-4, 0.2),
                bin(1e-3, 1.5e-3, 0.3),
                bin(2e-3, 3e-3, 0.5),
            ],
            ..SpecimenConfig::default()
        }
    }

    /// A graded specimen's radii fall in their classes with the classes' shares of the solid
    /// volume (200,000 draws: the fine class's share of the number, 0.9171 here, and every
    /// share of the volume to within 1 % of its target); the mean ball volume is the shares'
    /// harmonic mean; without gradation the radii are drawn as before, one draw a ball.
    #[test]
    fn graded_radii_follow_the_classes_shares_of_the_volume() {
        let cfg = graded();
        cfg.validate().unwrap();
        let p = cfg.number_fractions();
        assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        // By hand: V̄_k = (π/3)(a + b)(a² + b²); p_k ∝ f_k/V̄_k.
        let vbar = |a: f64, b: f64| std::f64::consts::PI / 3.0 * (a + b) * (a * a + b * b);
        let w = [
            0.2 / vbar(3e-4, 6e-4),
            0.3 / vbar(1e-3, 1.5e-3),
            0.5 / vbar(2e-3, 3e-3),
        ];
        let sum: f64 = w.iter().sum();
        assert!(
            (p[0] - w[0] / sum).abs() < 1e-12 && (p[0] - 0.9171).abs() < 1e-4,
            "{p:?}"
        );
        assert!((cfg.mean_ball_volume() - 1.0 / sum).abs() < 1e-12 / sum);
        let mut rng = Pcg64::seed_from_u64(7);
        let radii = draw_radii(&cfg, 200_000, &mut rng);
        for r in &radii {
            assert!(cfg
                .gradation
                .iter()
                .any(|b| *r >= b.radius_min && *r <= b.radius_max));
        }
        let shares = gradation_achieved(&cfg, &radii);
        for (got, bin) in shares.iter().zip(&cfg.gradation) {
            let want = bin.volume_fraction;
            assert!((got - want).abs() < 0.01 * want, "share {got} for {want}");
        }
        // Without gradation: the uniform radii of old, draw for draw.
        let plain = SpecimenConfig::default();
        let (mut a, mut b) = (Pcg64::seed_from_u64(3), Pcg64::seed_from_u64(3));
        let radii = draw_radii(&plain, 10, &mut a);
        for r in radii {
            assert_eq!(
                r,
                plain.radius_min + (plain.radius_max - plain.radius_min) * uniform(&mut b)
            );
        }
        assert!(gradation_achieved(&plain, &[1e-3]).is_empty());
    }

    #[test]
    fn a_bad_gradation_is_refused_by_key() {
        let refused = |edit: &dyn Fn(&mut SpecimenConfig), key: &str| {
            let mut cfg = graded();
            edit(&mut cfg);
            let msg = cfg.validate().unwrap_err().to_string();
            assert!(msg.contains(key), "{key}: {msg}");
        };
        refused(
            &|c| c.gradation[0].radius_min = 1e-4,
            "specimen.gradation[1].radius_min",
        );
        refused(
            &|c| c.gradation[2].radius_max = 4e-3,
            "specimen.gradation[3].radius_max",
        );
        refused(
            &|c| c.gradation[1].radius_max = 0.9e-3,
            "specimen.gradation[2].radius_max",
        );
        refused(
            &|c| c.gradation[1].volume_fraction = 0.0,
            "specimen.gradation[2].volume_fraction",
        );
        refused(
            &|c| c.gradation[1].volume_fraction = f64::NAN,
            "gradation[2].volume_fraction",
        );
        refused(&|c| c.gradation[2].volume_fraction = 0.4, "a sum of 1");
    }
}
