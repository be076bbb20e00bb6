//! `[[generate]]`: balls placed at random without overlap in a box or a cylinder (PFC's `ball
//! generate`), to a target porosity of the region or a number of balls, with radii uniform in
//! [R_min, R_max] or by size classes. Each generated ball keeps clear of the `[[ball]]` entries,
//! the packing's balls and the balls of the entries before it ([`soildem_lab::placement`]); a box
//! that spans a periodic cell on an axis is filled across the cell's faces there. Such placement reaches a
//! solid fraction of about 0.25–0.35; a denser pack is compacted in stages (gravity, a servo platen or
//! the periodic cell's servo).

use anyhow::{bail, Result};
use rand_core::SeedableRng;
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};
use soildem_engine::{Axis, Balls, DVec3, Periodic};
use soildem_lab::gradation::{self, GradationBin};
use soildem_lab::placement::{self, uniform, Obstacles, Region};

/// The most balls one entry may generate (about 10 GB of model).
const MAX_BALLS: f64 = 1.0e7;

/// `[[generate]]`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct GenerateEntry {
    /// The region, a box: `{ min = [x, y, z], max = [x, y, z] }` [m].
    #[serde(default, rename = "box", skip_serializing_if = "Option::is_none")]
    pub cuboid: Option<BoxRegion>,
    /// The region, an upright cylinder: `{ base = [x, y, z], axis = "z", radius, length }` [m].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cylinder: Option<CylinderRegion>,
    /// Target porosity n of the region [-]: balls are added while their solid volume stays
    /// within half a ball of (1 − n) V. One of `porosity` and `count`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub porosity: Option<f64>,
    /// Number of balls [-]. One of `porosity` and `count`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub count: Option<u64>,
    /// Radii [R_min, R_max] [m], drawn uniformly. One of `radius` and `gradation`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<[f64; 2]>,
    /// Size classes (the lab's `specimen.gradation`): each a radius range [m] and a share of the
    /// solid volume; a ball draws its class by the classes' shares of the number of balls, then
    /// its radius uniformly in the class, and the balls are placed largest first. One of
    /// `radius` and `gradation`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub gradation: Vec<GradationBin>,
    /// Solid density ρ [kg/m³].
    pub density: f64,
    /// Identifier of the first ball; the others follow one by one (default: one past the largest
    /// identifier of the balls before).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub first_id: Option<u64>,
    /// Seed of the entry's random numbers (default: `simulation.seed` plus the entry's index).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
}

/// `generate.box`.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BoxRegion {
    /// Lower corner [m].
    pub min: [f64; 3],
    /// Upper corner [m].
    pub max: [f64; 3],
}

/// `generate.cylinder`.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CylinderRegion {
    /// Centre of the lower disc [m].
    pub base: [f64; 3],
    /// The axis it stands along ("x", "y" or "z").
    pub axis: Axis,
    /// Radius [m].
    pub radius: f64,
    /// Length along the axis [m].
    pub length: f64,
}

impl GenerateEntry {
    /// The largest radius it may draw [m].
    fn largest(&self) -> f64 {
        self.gradation
            .iter()
            .map(|c| c.radius_max)
            .chain(self.radius.map(|r| r[1]))
            .fold(0.0, f64::max)
    }

    /// The region.
    fn region(&self) -> Region {
        match (self.cuboid, self.cylinder) {
            (Some(b), _) => Region::Box {
                lo: DVec3::from_array(b.min),
                hi: DVec3::from_array(b.max),
            },
            (None, Some(c)) => Region::Cylinder {
                base: DVec3::from_array(c.base),
                axis: c.axis.index(),
                radius: c.radius,
                length: c.length,
            },
            (None, None) => unreachable!("validated: one region"),
        }
    }
}

/// Checks every entry; the error names the entry (`generate[k]`) and the key.
pub fn validate(entries: &[GenerateEntry]) -> Result<()> {
    for (k, g) in entries.iter().enumerate() {
        let key = |s: &str| format!("`generate[{k}].{s}`");
        let finite3 = |v: [f64; 3]| v.iter().all(|x| x.is_finite());
        match (g.cuboid, g.cylinder) {
            (Some(_), Some(_)) | (None, None) => {
                bail!("`generate[{k}]`: give one region, `box` or `cylinder`")
            }
            (Some(b), None) => {
                if !(finite3(b.min) && finite3(b.max) && (0..3).all(|i| b.min[i] < b.max[i])) {
                    bail!(
                        "{} = {{ min = {:?}, max = {:?} }} (allowed: finite corners, min < max on \
                         each axis [m])",
                        key("box"),
                        b.min,
                        b.max
                    );
                }
            }
            (None, Some(c)) => {
                if !finite3(c.base) {
                    bail!(
                        "{} = {:?} (allowed: a finite point [m])",
                        key("cylinder.base"),
                        c.base
                    );
                }
                for (name, v) in [("radius", c.radius), ("length", c.length)] {
                    if !(v.is_finite() && v > 0.0) {
                        bail!(
                            "{} = {v} (allowed: > 0 m)",
                            key(&format!("cylinder.{name}"))
                        );
                    }
                }
            }
        }
        let ok = |[a, b]: [f64; 2]| a.is_finite() && b.is_finite() && 0.0 < a && a <= b;
        match (g.radius, g.gradation.is_empty()) {
            (Some(_), false) | (None, true) => {
                bail!("`generate[{k}]`: give one of `radius` and `gradation`")
            }
            (Some(r), true) if !ok(r) => bail!(
                "{} = {r:?} (allowed: [R_min, R_max] with 0 < R_min ≤ R_max [m])",
                key("radius")
            ),
            _ => {}
        }
        for (j, c) in g.gradation.iter().enumerate() {
            let class = |s: &str| key(&format!("gradation[{}].{s}", j + 1));
            if !ok([c.radius_min, c.radius_max]) {
                bail!(
                    "{} = [{}, {}] (allowed: 0 < radius_min ≤ radius_max [m])",
                    class("radius_min, radius_max"),
                    c.radius_min,
                    c.radius_max
                );
            }
            if !(c.volume_fraction > 0.0 && c.volume_fraction <= 1.0) {
                bail!(
                    "{} = {} (allowed: 0 < f ≤ 1)",
                    class("volume_fraction"),
                    c.volume_fraction
                );
            }
        }
        let total: f64 = g.gradation.iter().map(|c| c.volume_fraction).sum();
        if !g.gradation.is_empty() && (total - 1.0).abs() > 1e-6 {
            bail!(
                "{} (the volume_fraction of all classes) = {total} (allowed: a sum of 1, to 1e-6)",
                key("gradation")
            );
        }
        let rmax = g.largest();
        if !(g.density.is_finite() && g.density > 0.0) {
            bail!("{} = {} (allowed: > 0 kg/m3)", key("density"), g.density);
        }
        match (g.porosity, g.count) {
            (Some(_), Some(_)) | (None, None) => {
                bail!("`generate[{k}]`: give one of `porosity` and `count`")
            }
            (Some(n), None) if !(n > 0.0 && n < 1.0) => {
                bail!("{} = {n} (allowed: 0 < n < 1)", key("porosity"))
            }
            (None, Some(c)) if c == 0 || c as f64 > MAX_BALLS => {
                bail!("{} = {c} (allowed: 1 to {MAX_BALLS:e})", key("count"))
            }
            _ => {}
        }
        let (lo, hi) = g.region().bounds();
        let least = (hi - lo).min_element();
        if 2.0 * rmax > least {
            bail!(
                "{}: the largest ball, R = {rmax} m, is wider than the region ({least} m across; \
                 allowed: 2 R_max ≤ that)",
                key(if g.gradation.is_empty() {
                    "radius"
                } else {
                    "gradation"
                })
            );
        }
    }
    Ok(())
}

/// The volume (4/3)πR³ of a ball of radius `r` [m³].
fn ball_volume(r: f64) -> f64 {
    4.0 / 3.0 * std::f64::consts::PI * r.powi(3)
}

/// The radii of entry `g` in its region of volume `volume` [m³]: `count` of them, or as many as
/// keep the solid volume within half a ball of (1 − n) V.
fn radii(g: &GenerateEntry, volume: f64, rng: &mut Pcg64, key: &str) -> Result<Vec<f64>> {
    let mut draw = || match g.radius {
        Some([rmin, rmax]) => rmin + (rmax - rmin) * uniform(rng),
        None => gradation::draw(&g.gradation, 1, &mut || uniform(rng))[0],
    };
    if let Some(c) = g.count {
        return Ok((0..c).map(|_| draw()).collect());
    }
    let n = g.porosity.expect("validated: porosity or count");
    let target = (1.0 - n) * volume;
    let mean = match g.radius {
        Some([a, b]) => gradation::mean_volume(a, b),
        None => gradation::mean_ball_volume(&g.gradation),
    };
    let expected = target / mean;
    if expected > MAX_BALLS {
        bail!(
            "{key}: about {expected:.3e} balls for porosity {n} (allowed: at most {MAX_BALLS:e}; \
             a larger porosity, larger balls or a smaller region)"
        );
    }
    let (mut out, mut solid) = (Vec::new(), 0.0);
    loop {
        let r = draw();
        if solid + 0.5 * ball_volume(r) > target {
            return Ok(out);
        }
        solid += ball_volume(r);
        out.push(r);
    }
}

/// The axes on which a box region spans the periodic cell `cell` exactly (the same min and max):
/// there the balls fill the cell across its faces.
fn wrapped(region: &Region, cell: Option<&Periodic>) -> [bool; 3] {
    let (Region::Box { lo, hi }, Some(p)) = (region, cell) else {
        return [false; 3];
    };
    let spans = [p.x, p.y, p.z];
    [0, 1, 2].map(|a| spans[a] == Some([lo[a], hi[a]]))
}

/// Adds the balls of every entry to `balls`, at rest and free; `seed` is `simulation.seed`,
/// `cell` the periodic cell (a box spanning it on an axis fills it across the faces).
pub fn apply(
    entries: &[GenerateEntry],
    seed: u64,
    cell: Option<&Periodic>,
    balls: &mut Balls,
) -> Result<()> {
    for (k, g) in entries.iter().enumerate() {
        let key = format!("`generate[{k}]`");
        let region = g.region();
        let mut rng = Pcg64::seed_from_u64(g.seed.unwrap_or(seed.wrapping_add(k as u64)));
        let radii = radii(g, region.volume(), &mut rng, &key)?;
        let obstacles = Obstacles {
            position: &balls.position,
            radius: &balls.radius,
        };
        let wrap = wrapped(&region, cell);
        let unit = &mut || uniform(&mut rng);
        let placed = if g.gradation.is_empty() {
            placement::place_wrapped(&radii, &region, obstacles, wrap, unit)
        } else {
            placement::place_largest_first(&radii, &region, obstacles, wrap, unit)
        };
        let pos = placed.map_err(|full| {
            // The balls placed before the one that found no room (largest first when graded).
            let mut in_order = radii.clone();
            if !g.gradation.is_empty() {
                in_order.sort_by(|a, b| b.total_cmp(a));
            }
            let fraction =
                |r: &[f64]| r.iter().map(|&r| ball_volume(r)).sum::<f64>() / region.volume();
            anyhow::anyhow!(
                "{key}: the region is full: ball {} of {} found no room in {} tries (solid \
                 fraction {:.3} reached of {:.3} asked). Random placement without overlap fills \
                 a region to a solid fraction of about 0.25–0.35 (the less, the smaller the \
                 region): ask for a larger porosity or fewer balls, and compact the pack in \
                 stages (gravity, a servo platen, the periodic cell's servo)",
                full.index + 1,
                radii.len(),
                placement::TRIES,
                fraction(&in_order[..full.index]),
                fraction(&radii)
            )
        })?;
        let first = g
            .first_id
            .unwrap_or_else(|| balls.id.iter().max().map_or(1, |m| m + 1));
        if first.checked_add(radii.len() as u64).is_none() {
            bail!(
                "{key}: `first_id` = {first} leaves no room for {} ids",
                radii.len()
            );
        }
        for (i, (p, r)) in pos.into_iter().zip(radii).enumerate() {
            balls.push(first + i as u64, p, r, g.density);
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entry(text: &str) -> GenerateEntry {
        toml::from_str(text).unwrap()
    }

    const CUBE: &str = "box = { min = [0.0, 0.0, 0.0], max = [0.02, 0.02, 0.02] }\n\
                        radius = [0.001, 0.0015]\ndensity = 2600.0\n";

    #[test]
    fn balls_fill_the_region_to_the_porosity_clear_of_the_balls_before_and_seeded() {
        let mut balls = Balls::new();
        // A ball in the middle of the box, whose id the generated ones follow.
        balls.push(7, DVec3::splat(0.01), 0.004, 2600.0);
        let g = entry(&format!("{CUBE}porosity = 0.8"));
        validate(std::slice::from_ref(&g)).unwrap();
        apply(std::slice::from_ref(&g), 1, None, &mut balls).unwrap();
        let n = balls.len();
        let ball = |r: f64| 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
        let solid: f64 = balls.radius[1..].iter().map(|&r| ball(r)).sum();
        let target = 0.2 * 0.02f64.powi(3);
        eprintln!("{} balls, solid {solid:e} m³ for {target:e}", n - 1);
        assert!(
            (solid - target).abs() <= 0.5 * ball(0.0015),
            "{solid} vs {target}"
        );
        assert_eq!(balls.id[1..], (8..7 + n as u64).collect::<Vec<_>>()[..]);
        for i in 0..n {
            let (p, r) = (balls.position[i], balls.radius[i]);
            if i > 0 {
                assert!(p.min_element() >= r && p.max_element() <= 0.02 - r, "{p}");
                assert!((0.001..=0.0015).contains(&r));
            }
            for j in 0..i {
                let d = p.distance(balls.position[j]);
                assert!(d >= r + balls.radius[j], "{i} {j}");
            }
        }
        // The same seed, the same balls; another seed, others.
        let again = |seed: u64| {
            let mut b = Balls::new();
            b.push(7, DVec3::splat(0.01), 0.004, 2600.0);
            apply(std::slice::from_ref(&g), seed, None, &mut b).unwrap();
            b
        };
        assert_eq!(again(1).position, balls.position);
        assert_eq!(again(1).radius, balls.radius);
        assert_ne!(again(2).position, balls.position);
        // An entry's own seed wins over the scene's.
        let own = GenerateEntry {
            seed: Some(1),
            ..g.clone()
        };
        let mut b = Balls::new();
        b.push(7, DVec3::splat(0.01), 0.004, 2600.0);
        apply(&[own], 5, None, &mut b).unwrap();
        assert_eq!(b.position, balls.position);
    }

    #[test]
    fn a_box_spanning_the_periodic_cell_is_filled_across_its_faces() {
        let g = entry(&format!("{CUBE}count = 200"));
        let cell = Periodic {
            x: Some([0.0, 0.02]),
            z: Some([0.0, 0.02]),
            ..Default::default()
        };
        assert_eq!(wrapped(&g.region(), Some(&cell)), [true, false, true]);
        let shifted = Periodic {
            x: Some([0.0, 0.021]),
            ..cell
        };
        assert_eq!(wrapped(&g.region(), Some(&shifted)), [false, false, true]);
        let mut balls = Balls::new();
        apply(std::slice::from_ref(&g), 1, Some(&cell), &mut balls).unwrap();
        let near = |d: f64| d - 0.02 * (d / 0.02).round();
        let across = (0..balls.len())
            .filter(|&i| {
                let (p, r) = (balls.position[i], balls.radius[i]);
                p.x < r || p.x > 0.02 - r || p.z < r || p.z > 0.02 - r
            })
            .count();
        for i in 0..balls.len() {
            let p = balls.position[i];
            assert!(p.y >= balls.radius[i] && p.y <= 0.02 - balls.radius[i]);
            for j in 0..i {
                let d = balls.position[j] - p;
                let d = DVec3::new(near(d.x), d.y, near(d.z)).length();
                assert!(d >= balls.radius[i] + balls.radius[j], "{i} {j}");
            }
        }
        assert!(across > 10, "{across}");
    }

    #[test]
    fn a_cylinder_takes_its_count_and_keeps_every_ball_inside() {
        let g = entry(
            "cylinder = { base = [0.0, 0.0, 0.0], axis = \"x\", radius = 0.01, length = 0.03 }\n\
             radius = [0.001, 0.001]\ndensity = 1000.0\ncount = 150\nfirst_id = 100",
        );
        validate(std::slice::from_ref(&g)).unwrap();
        let mut balls = Balls::new();
        apply(&[g], 3, None, &mut balls).unwrap();
        assert_eq!(balls.len(), 150);
        assert_eq!((balls.id[0], balls.id[149]), (100, 249));
        for p in &balls.position {
            assert!(p.x >= 0.001 && p.x <= 0.029, "{p}");
            assert!(p.y.hypot(p.z) <= 0.009 * (1.0 + 1e-12), "{p}");
        }
    }

    #[test]
    fn a_graded_entry_draws_its_classes_by_their_shares() {
        // 30 % of the solid in 4–5 mm grains, 70 % in 1–1.25 mm ones, in a 6 cm cube.
        let g = entry(
            "box = { min = [0.0, 0.0, 0.0], max = [0.06, 0.06, 0.06] }\ndensity = 2600.0\n\
             porosity = 0.8\ngradation = [\n\
             { radius_min = 0.004, radius_max = 0.005, volume_fraction = 0.3 },\n\
             { radius_min = 0.001, radius_max = 0.00125, volume_fraction = 0.7 }]",
        );
        validate(std::slice::from_ref(&g)).unwrap();
        let mut balls = Balls::new();
        apply(std::slice::from_ref(&g), 1, None, &mut balls).unwrap();
        let ball = |r: f64| 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
        let coarse: f64 = balls
            .radius
            .iter()
            .filter(|&&r| r >= 0.004)
            .map(|&r| ball(r))
            .sum();
        let all: f64 = balls.radius.iter().map(|&r| ball(r)).sum();
        let n = balls.radius.iter().filter(|&&r| r >= 0.004).count();
        eprintln!(
            "{} balls, {n} coarse, coarse share {:.3}",
            balls.len(),
            coarse / all
        );
        assert!(balls
            .radius
            .iter()
            .all(|&r| (0.001..=0.00125).contains(&r) || (0.004..=0.005).contains(&r)));
        // Each ball is coarse with the classes' number share p: the count is binomial, within
        // three of its standard deviations of N p (the volume share, from 30-odd grains,
        // scatters too much to test closely).
        let p = gradation::number_fractions(&g.gradation)[0];
        let (big_n, mean) = (balls.len() as f64, balls.len() as f64 * p);
        let sd = (big_n * p * (1.0 - p)).sqrt();
        assert!(
            (n as f64 - mean).abs() < 3.0 * sd,
            "{n} coarse against {mean} ± {sd}"
        );
        assert!((coarse / all - 0.3).abs() < 0.1, "{}", coarse / all);
        assert!((all - 0.2 * 0.06f64.powi(3)).abs() <= 0.5 * ball(0.005));
        for i in 0..balls.len() {
            for j in 0..i {
                let d = balls.position[i].distance(balls.position[j]);
                assert!(d >= balls.radius[i] + balls.radius[j]);
            }
        }
    }

    #[test]
    fn bad_entries_and_a_full_region_are_named() {
        for (text, want) in [
            (CUBE.to_string(), "one of `porosity` and `count`"),
            (
                format!("{CUBE}porosity = 0.5\ncount = 3"),
                "one of `porosity` and `count`",
            ),
            (
                format!("{CUBE}porosity = 1.0"),
                "`generate[0].porosity` = 1",
            ),
            (format!("{CUBE}count = 0"), "`generate[0].count` = 0"),
            (
                CUBE.replace("[0.001, 0.0015]", "[0.002, 0.001]") + "count = 3",
                "`generate[0].radius`",
            ),
            (
                CUBE.replace("[0.001, 0.0015]", "[0.001, 0.011]") + "count = 3",
                "wider than the region",
            ),
            (
                CUBE.replace("max = [0.02, 0.02, 0.02]", "max = [0.02, 0.0, 0.02]") + "count = 3",
                "`generate[0].box`",
            ),
            (
                CUBE.replace("2600.0", "-1.0") + "count = 3",
                "`generate[0].density` = -1",
            ),
            (
                "radius = [0.001, 0.001]\ndensity = 1.0\ncount = 1".to_string(),
                "give one region",
            ),
            (
                CUBE.replace("radius = [0.001, 0.0015]\n", "") + "count = 3",
                "one of `radius` and `gradation`",
            ),
            (
                format!("{CUBE}count = 3\ngradation = [{{ radius_min = 0.001, radius_max = 0.002, volume_fraction = 1.0 }}]"),
                "one of `radius` and `gradation`",
            ),
            (
                CUBE.replace("radius = [0.001, 0.0015]\n", "")
                    + "count = 3\ngradation = [{ radius_min = 0.001, radius_max = 0.002, volume_fraction = 0.5 }]",
                "the volume_fraction of all classes",
            ),
            (
                CUBE.replace("radius = [0.001, 0.0015]\n", "")
                    + "count = 3\ngradation = [{ radius_min = 0.003, radius_max = 0.002, volume_fraction = 1.0 }]",
                "`generate[0].gradation[1].radius_min, radius_max`",
            ),
            (
                CUBE.replace("radius = [0.001, 0.0015]\n", "")
                    + "count = 3\ngradation = [{ radius_min = 0.003, radius_max = 0.012, volume_fraction = 1.0 }]",
                "`generate[0].gradation`: the largest ball",
            ),
        ] {
            let e = validate(&[entry(&text)]).unwrap_err().to_string();
            assert!(e.contains(want), "{text}: {e}");
        }
        let e = toml::from_str::<GenerateEntry>(&format!("{CUBE}count = 1\nsize = 2"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("size"), "{e}");
        // Porosity 0.5 asks for a solid fraction random placement cannot reach.
        let g = entry(&format!("{CUBE}porosity = 0.5"));
        validate(std::slice::from_ref(&g)).unwrap();
        let e = apply(&[g], 1, None, &mut Balls::new())
            .unwrap_err()
            .to_string();
        eprintln!("{e}");
        assert!(
            e.contains("`generate[0]`: the region is full") && e.contains("0.500 asked"),
            "{e}"
        );
    }
}
