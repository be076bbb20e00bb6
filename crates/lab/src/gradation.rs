//! Graded specimens: size classes (PFC's `ball distribute` bins), given as classes
//! ([`SpecimenConfig::gradation`]) or read off a sieve curve ([`SpecimenConfig::sieve_curve`]),
//! the radii drawn by the classes' shares of the solid volume, and the shares a specimen got.

use crate::error::LabError;
use crate::specimen::SpecimenConfig;
use serde::{Deserialize, Serialize};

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
pub fn mean_volume(a: f64, b: f64) -> f64 {
    4.0 / 3.0 * std::f64::consts::PI * (a + b) * (a * a + b * b) / 4.0
}

/// Mean ball volume of the classes [m³]: 1/Σ_k (f_k/V̄_k), the shares f_k of the solid volume
/// over the classes' mean ball volumes V̄_k.
pub fn mean_ball_volume(classes: &[GradationBin]) -> f64 {
    1.0 / classes
        .iter()
        .map(|b| b.volume_fraction / b.mean_volume())
        .sum::<f64>()
}

/// The share of the balls (by number) in each class: f_k/V̄_k normalised [-].
pub fn number_fractions(classes: &[GradationBin]) -> Vec<f64> {
    let v = mean_ball_volume(classes);
    classes
        .iter()
        .map(|b| b.volume_fraction / b.mean_volume() * v)
        .collect()
}

/// The classes between consecutive sieves of a curve of points [d, P] (sieve size d [m]
/// ascending, percent passing P [%]): radii d/2, shares the differences of P over the curve's span
/// P_last − P_first; intervals of no share are left out. The curve must pass [`validate`].
pub(crate) fn from_sieve_curve(curve: &[[f64; 2]]) -> Vec<GradationBin> {
    let span = curve[curve.len() - 1][1] - curve[0][1];
    curve
        .windows(2)
        .filter(|w| w[1][1] > w[0][1])
        .map(|w| GradationBin {
            radius_min: 0.5 * w[0][0],
            radius_max: 0.5 * w[1][0],
            volume_fraction: (w[1][1] - w[0][1]) / span,
        })
        .collect()
}

/// Checks a specimen's classes: `gradation` (keys `specimen.gradation[k].<key>`, k from 1: each
/// range within [R_min, R_max], each share above 0, the shares adding up to 1 to 1e-6) or
/// `sieve_curve` (key `specimen.sieve_curve[k]`: at least two points, sizes above 0 and
/// ascending, within [2R_min, 2R_max], percent passing from 0 to 100, not decreasing, 100 at the
/// last point and below it at the first), not both.
pub(crate) fn validate(cfg: &SpecimenConfig) -> Result<(), LabError> {
    let (lo, hi) = (cfg.radius_min, cfg.radius_max);
    if !cfg.sieve_curve.is_empty() {
        if !cfg.gradation.is_empty() {
            return Err(LabError::config(
                "specimen.sieve_curve",
                format!("{:?}", cfg.sieve_curve),
                "either a sieve curve or `gradation` classes, not both",
            ));
        }
        return validate_curve(&cfg.sieve_curve, lo, hi);
    }
    for (k, bin) in cfg.gradation.iter().enumerate() {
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
    let total: f64 = cfg.gradation.iter().map(|b| b.volume_fraction).sum();
    if !cfg.gradation.is_empty() && (total - 1.0).abs() > 1e-6 {
        return Err(LabError::config(
            "specimen.gradation (the volume_fraction of all classes)",
            total,
            "a sum of 1 (to 1e-6)",
        ));
    }
    Ok(())
}

/// [`validate`] of a sieve curve, the specimen's radii within [`lo`, `hi`] [m].
fn validate_curve(curve: &[[f64; 2]], lo: f64, hi: f64) -> Result<(), LabError> {
    if curve.len() < 2 {
        return Err(LabError::config(
            "specimen.sieve_curve",
            format!("{curve:?}"),
            "at least two points [sieve size in m, percent passing]",
        ));
    }
    let last = curve.len() - 1;
    for (k, &[d, p]) in curve.iter().enumerate() {
        let key = format!("specimen.sieve_curve[{}]", k + 1);
        let point = format!("[{d}, {p}]");
        let after = (k > 0).then(|| curve[k - 1]);
        if !(d >= 2.0 * lo && d <= 2.0 * hi) {
            let within = format!(
                "a sieve size within [2 radius_min, 2 radius_max] = [{}, {}] m",
                2.0 * lo,
                2.0 * hi
            );
            return Err(LabError::config(&key, point, &within));
        }
        if after.is_some_and(|q| d <= q[0]) {
            return Err(LabError::config(&key, point, "sieve sizes ascending"));
        }
        if !((0.0..=100.0).contains(&p) && after.is_none_or(|q| p >= q[1])) {
            let allowed = "percent passing from 0 to 100, not decreasing along the curve";
            return Err(LabError::config(&key, point, allowed));
        }
        if k == last && (p != 100.0 || curve[0][1] >= 100.0) {
            let allowed = "100 % passing at the last sieve and less at the first";
            return Err(LabError::config(&key, point, allowed));
        }
    }
    Ok(())
}

/// `n` radii [m] of the `classes`: a class drawn by its share of the balls' number, then the
/// radius uniform in the class; `unit` gives uniform numbers in [0, 1), two a ball.
pub fn draw(classes: &[GradationBin], n: usize, unit: &mut dyn FnMut() -> f64) -> Vec<f64> {
    let mut upto = 0.0;
    let cumulative: Vec<f64> = number_fractions(classes)
        .iter()
        .map(|p| {
            upto += p;
            upto
        })
        .collect();
    (0..n)
        .map(|_| {
            let u = unit() * upto;
            let k = cumulative
                .iter()
                .position(|&c| u < c)
                .unwrap_or(cumulative.len() - 1);
            let b = &classes[k];
            b.radius_min + (b.radius_max - b.radius_min) * unit()
        })
        .collect()
}

/// The share of the solid volume in each class of `cfg` ([`SpecimenConfig::classes`]) of the
/// balls of radii `radii` [m]: a ball counts in the first class whose range holds it, or, grown
/// out of its class by floater elimination (at most 10 %), in the class whose range lies
/// nearest; empty without classes.
pub fn gradation_achieved(cfg: &SpecimenConfig, radii: &[f64]) -> Vec<f64> {
    let classes = cfg.classes();
    let mut v = vec![0.0; classes.len()];
    if v.is_empty() {
        return v;
    }
    let off = |b: &GradationBin, r: f64| (b.radius_min - r).max(r - b.radius_max).max(0.0);
    for &r in radii {
        let mut k = 0;
        for (j, b) in classes.iter().enumerate() {
            if off(b, r) < off(&classes[k], r) {
                k = j;
            }
        }
        v[k] += r * r * r;
    }
    let total: f64 = radii.iter().map(|r| r * r * r).sum();
    v.iter().map(|x| x / total).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_core::{Rng, SeedableRng};
    use rand_pcg::Pcg64;

    fn bin(radius_min: f64, radius_max: f64, volume_fraction: f64) -> GradationBin {
        GradationBin {
            radius_min,
            radius_max,
            volume_fraction,
        }
    }

    fn graded() -> SpecimenConfig {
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

    fn unit(rng: &mut Pcg64) -> f64 {
        (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A graded specimen's radii fall in their classes with the classes' shares of the solid
    /// volume (200,000 draws: the fine class's share of the number, 0.9171 here, and every
    /// share of the volume to within 1 % of its target); the mean ball volume is the shares'
    /// harmonic mean.
    #[test]
    fn graded_radii_follow_the_classes_shares_of_the_volume() {
        let cfg = graded();
        cfg.validate().unwrap();
        let classes = cfg.classes();
        let p = number_fractions(&classes);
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
        let radii = draw(&classes, 200_000, &mut || unit(&mut rng));
        for r in &radii {
            assert!(classes
                .iter()
                .any(|b| *r >= b.radius_min && *r <= b.radius_max));
        }
        let shares = gradation_achieved(&cfg, &radii);
        for (got, bin) in shares.iter().zip(&classes) {
            let want = bin.volume_fraction;
            assert!((got - want).abs() < 0.01 * want, "share {got} for {want}");
        }
        assert!(gradation_achieved(&SpecimenConfig::default(), &[1e-3]).is_empty());
    }

    /// A sieve curve gives the classes between its sieves: the shares the differences of percent
    /// passing over the curve's span (here 95 %: the 5 % finer than the first sieve left out),
    /// an interval with no share left out, the radii half the sieve sizes.
    #[test]
    fn a_sieve_curve_gives_the_classes_between_its_sieves() {
        let cfg = SpecimenConfig {
            radius_min: 3e-4,
            radius_max: 3e-3,
            sieve_curve: vec![
                [0.6e-3, 5.0],
                [1.18e-3, 24.0],
                [2.0e-3, 24.0],
                [4.75e-3, 62.0],
                [6.0e-3, 100.0],
            ],
            ..SpecimenConfig::default()
        };
        cfg.validate().unwrap();
        assert!(cfg.is_graded());
        let c = cfg.classes();
        assert_eq!(c.len(), 3);
        let want = [
            (3e-4, 5.9e-4, 19.0 / 95.0),
            (1e-3, 2.375e-3, 38.0 / 95.0),
            (2.375e-3, 3e-3, 38.0 / 95.0),
        ];
        for (got, (a, b, f)) in c.iter().zip(want) {
            assert_eq!((got.radius_min, got.radius_max), (a, b));
            assert!((got.volume_fraction - f).abs() < 1e-15, "{got:?}");
        }
        assert!((c.iter().map(|b| b.volume_fraction).sum::<f64>() - 1.0).abs() < 1e-15);
    }

    #[test]
    fn bad_classes_and_curves_are_refused_by_key() {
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
        let curve = |points: Vec<[f64; 2]>| {
            move |c: &mut SpecimenConfig| {
                c.gradation.clear();
                c.sieve_curve = points.clone();
            }
        };
        refused(&curve(vec![[1e-3, 100.0]]), "at least two points");
        refused(&curve(vec![[1e-3, 0.0], [7e-3, 100.0]]), "sieve_curve[2]");
        refused(&curve(vec![[1e-3, 0.0], [1e-3, 100.0]]), "ascending");
        refused(
            &curve(vec![[1e-3, 50.0], [2e-3, 40.0], [4e-3, 100.0]]),
            "not decreasing",
        );
        refused(&curve(vec![[1e-3, 0.0], [4e-3, 90.0]]), "100 % passing");
        refused(
            &curve(vec![[1e-3, f64::NAN], [4e-3, 100.0]]),
            "sieve_curve[1]",
        );
        refused(
            &|c| c.sieve_curve = vec![[1e-3, 0.0], [4e-3, 100.0]],
            "not both",
        );
    }
}
