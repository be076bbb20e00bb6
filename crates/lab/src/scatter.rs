//! Bond strengths scattered from bond to bond (Potyondy & Cundall's bonded-particle model: the
//! strengths of each bond drawn from a normal distribution of given mean and standard deviation,
//! PFC's `pb_sn_mean`/`pb_sn_sdev`), so that a specimen does not fail along the first plane of
//! equally loaded bonds.
//!
//! A bond's draws depend on the model's seed and its two balls' ids alone: the same bond gets the
//! same strengths whatever the order of installation, the thread count or the balls' numbering,
//! and the same standard normal deviates whenever its parameters are set again.

use rand_core::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};
use soildem_engine::{BondModel, BondStrength};

/// Standard deviations of a bond's two strengths [Pa]; 0: every bond has the mean.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct StrengthScatter {
    /// Of the normal strength σ̄_c (`pfc4`) or the tensile strength σ̄_c (`pfc5`) [Pa].
    pub normal: f64,
    /// Of the shear strength τ̄_c (`pfc4`) or the cohesion c̄ (`pfc5`) [Pa].
    pub shear: f64,
}

impl StrengthScatter {
    /// True when both deviations are 0 (no draw: every bond has the mean strengths).
    pub fn is_none(&self) -> bool {
        self.normal == 0.0 && self.shear == 0.0
    }
}

/// `model` with its two strengths drawn for the bond between the balls of ids `id1` and `id2`
/// (either order): each from a normal distribution with the model's value as mean and `sd`'s as
/// standard deviation, truncated to positive values (a draw ≤ 0 is drawn again). The friction
/// angle of the `pfc5` form is not scattered.
pub fn scattered(
    model: &BondModel,
    sd: &StrengthScatter,
    seed: u64,
    id1: u64,
    id2: u64,
) -> BondModel {
    let (lo, hi) = (id1.min(id2), id1.max(id2));
    let mut rng = Pcg64::seed_from_u64(mix(mix(mix(seed) ^ lo) ^ hi));
    let mut draw = |mean: f64, sd: f64| {
        if sd == 0.0 {
            return mean;
        }
        // Bounded: a draw is positive with probability Φ(mean/sd) ≥ 1/2 for mean ≥ 0.
        for _ in 0..1000 {
            let z: f64 = StandardNormal.sample(&mut rng);
            let v = mean + sd * z;
            if v > 0.0 {
                return v;
            }
        }
        mean
    };
    let mut m = *model;
    m.strength = match model.strength {
        BondStrength::Pfc4 {
            normal_strength,
            shear_strength,
        } => BondStrength::Pfc4 {
            normal_strength: draw(normal_strength, sd.normal),
            shear_strength: draw(shear_strength, sd.shear),
        },
        BondStrength::Pfc5 {
            tensile_strength,
            cohesion,
            friction_angle_deg,
        } => BondStrength::Pfc5 {
            tensile_strength: draw(tensile_strength, sd.normal),
            cohesion: draw(cohesion, sd.shear),
            friction_angle_deg,
        },
    };
    m
}

/// The two strengths of `model` that [`scattered`] draws [Pa]: (σ̄_c, τ̄_c) under `pfc4`, the
/// tensile strength and the cohesion c̄ under `pfc5`.
pub fn strengths(model: &BondModel) -> (f64, f64) {
    match model.strength {
        BondStrength::Pfc4 {
            normal_strength,
            shear_strength,
        } => (normal_strength, shear_strength),
        BondStrength::Pfc5 {
            tensile_strength,
            cohesion,
            ..
        } => (tensile_strength, cohesion),
    }
}

/// SplitMix64's finaliser: a well-spread 64-bit hash.
fn mix(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pfc4(n: f64, s: f64) -> BondModel {
        BondModel {
            radius_multiplier: 1.0,
            kn: 1e9,
            ks: 5e8,
            strength: BondStrength::Pfc4 {
                normal_strength: n,
                shear_strength: s,
            },
            moment_factor: 1.0,
        }
    }

    #[test]
    fn draws_have_the_mean_and_deviation_asked() {
        // 20,000 bonds: the sample mean is within 4 standard errors (4σ/√n = 0.028σ) of the
        // mean, the sample deviation within 3 % of σ (its standard error is σ/√(2n) = 0.5 %).
        let (mean, sd) = (1.0e5, 2.0e4);
        let model = pfc4(mean, 2.0 * mean);
        let scatter = StrengthScatter {
            normal: sd,
            shear: 2.0 * sd,
        };
        let n = 20_000u64;
        let draws: Vec<(f64, f64)> = (0..n)
            .map(|i| strengths(&scattered(&model, &scatter, 7, i, i + 1)))
            .collect();
        for (k, (m, s)) in [(0, (mean, sd)), (1, (2.0 * mean, 2.0 * sd))] {
            let v: Vec<f64> = draws
                .iter()
                .map(|d| if k == 0 { d.0 } else { d.1 })
                .collect();
            let avg = v.iter().sum::<f64>() / n as f64;
            let dev = (v.iter().map(|x| (x - avg).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt();
            assert!(
                (avg - m).abs() < 4.0 * s / (n as f64).sqrt(),
                "mean {avg} vs {m}"
            );
            assert!((dev / s - 1.0).abs() < 0.03, "deviation {dev} vs {s}");
        }
        // The two strengths of a bond are independent draws: their correlation is small.
        let (an, as_) = (mean, 2.0 * mean);
        let cov: f64 = draws.iter().map(|d| (d.0 - an) * (d.1 - as_)).sum::<f64>() / n as f64;
        assert!(
            cov.abs() / (sd * 2.0 * sd) < 0.03,
            "correlation {}",
            cov / (2.0 * sd * sd)
        );
    }

    #[test]
    fn a_bond_draws_the_same_whatever_the_order_of_its_ids() {
        let model = pfc4(1e5, 1e5);
        let scatter = StrengthScatter {
            normal: 3e4,
            shear: 3e4,
        };
        let a = scattered(&model, &scatter, 42, 3, 11);
        assert_eq!(a, scattered(&model, &scatter, 42, 11, 3));
        assert_ne!(a, scattered(&model, &scatter, 43, 3, 11));
        assert_ne!(a, scattered(&model, &scatter, 42, 3, 12));
        assert_eq!(
            scattered(&model, &StrengthScatter::default(), 42, 3, 11),
            model
        );
    }

    #[test]
    fn a_wide_scatter_stays_positive() {
        let model = pfc4(1e4, 1e4);
        let scatter = StrengthScatter {
            normal: 3e4,
            shear: 3e4,
        };
        for i in 0..2000 {
            let (n, s) = strengths(&scattered(&model, &scatter, 1, i, 5000));
            assert!(n > 0.0 && s > 0.0, "{n} {s}");
        }
    }

    /// A material with scattered strengths gives each bond of a row of touching balls its own
    /// draw (the bond of balls 2 and 3 as `scattered` draws it for their ids); without scatter the
    /// bonds keep the model's.
    #[test]
    fn a_material_installs_scattered_bonds() {
        use crate::material::Material;
        use soildem_engine::{Balls, DVec3, EngineConfig, Simulation};
        let row = |m: &Material| {
            let mut balls = Balls::new();
            for i in 0..6 {
                balls.push(i + 1, DVec3::new(0.002 * i as f64, 0.0, 0.0), 0.001, 2600.0);
            }
            let cfg = EngineConfig {
                bond: Some(m.bond_model()),
                detection_margin: m.bond.gap,
                seed: 9,
                ..EngineConfig::default()
            };
            let mut sim = Simulation::new(cfg, balls, vec![]).unwrap();
            assert_eq!(m.install_bonds(&mut sim).unwrap(), 5);
            sim
        };
        let mut m = Material::default();
        assert!(row(&m).state.bond_models.is_empty());
        assert!(m.strength_text().contains("the same for every bond"));
        (m.bond.normal_strength_sd, m.bond.shear_strength_sd) = (2e3, 1e3);
        assert!(m
            .strength_text()
            .contains("deviations 2000 Pa (normal) and 1000 Pa"));
        let sim = row(&m);
        assert_eq!(sim.state.bond_models.len(), 5);
        let c = sim
            .state
            .contacts
            .iter()
            .find(|c| (c.a, c.b) == (1, 2))
            .unwrap();
        let sd = StrengthScatter {
            normal: 2e3,
            shear: 1e3,
        };
        let expect = scattered(&m.bond_model(), &sd, 9, 2, 3);
        assert_eq!(sim.state.bond_model_of(c), Some(&expect));
        assert_ne!(expect, m.bond_model());
    }
}
