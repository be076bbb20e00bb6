//! Bonds with parameters of their own (PFC's `contact property ... range`): each bond's strength
//! and stiffness act as the model's would, bonds of both kinds side by side in the same lanes,
//! set again on intact bonds, checked, and kept by a checkpoint, on one or two threads.

mod common;
use common::*;
use soildem_engine::*;
use std::f64::consts::PI;

const R: f64 = 0.001;
const RHO: f64 = 2600.0;
const KBN: f64 = 1.0e9; // the model's k̄n [Pa/m]
const SN: f64 = 1.0e6; // the model's σ̄c [Pa]
const AREA: f64 = PI * R * R;
const V: f64 = 0.1; // pulling speed [m/s]
const DT: f64 = 1e-6; // [s]

/// Pairs (1, 2), (3, 4), ... of touching balls 1 cm apart, the second of each pulled along x at
/// V, with a bond-only model (k_n = k_s = 0): the bonds alone are measured. The pairs' bonds lie
/// next to each other in the contact arena, so they share the lanes of one group.
fn pairs(n: usize) -> Simulation {
    let mut cfg = config(0.0, 0.0, 0.5, DT);
    cfg.bond = Some(bond_model(1.0, KBN, 5e8, SN, 1e12, 1.0));
    let mut balls = Balls::new();
    for p in 0..n {
        let y = 0.01 * p as f64;
        balls.push(2 * p as u64 + 1, DVec3::new(0.0, y, 0.0), R, RHO);
        balls.push(2 * p as u64 + 2, DVec3::new(2.0 * R, y, 0.0), R, RHO);
        balls.velocity[2 * p + 1] = DVec3::X * V;
    }
    balls.fixity = vec![FIX_TRANSLATION | FIX_ROTATION; 2 * n];
    Simulation::new(cfg, balls, vec![]).unwrap()
}

/// The model's parameters with k̄n and σ̄c replaced.
fn own(kn: f64, sn: f64) -> BondModel {
    bond_model(1.0, kn, 5e8, sn, 1e12, 1.0)
}

/// Steps to the end of `steps`, gathering every crack: (pair, step, σ̄).
fn cracks(sim: &mut Simulation, steps: u64) -> Vec<(u64, u64, f64)> {
    let mut out = Vec::new();
    for _ in 0..steps {
        sim.step().unwrap();
        out.extend(
            sim.take_cracks()
                .iter()
                .map(|c| (c.id1.div_ceil(2), c.step, c.sigma)),
        );
    }
    out.sort_by_key(|c| c.0);
    out
}

/// Five pairs, pair 2 and pair 4 with their own k̄n and σ̄c: every bond carries F̄n = −k̄nĀδ of
/// its own k̄n and breaks when σ̄ = F̄n/Ā reaches its own σ̄c, at δ* = σ̄c/k̄n, whatever its
/// neighbours in the lanes have.
#[test]
fn own_strength_and_stiffness_act_bond_by_bond() {
    let mut sim = pairs(5);
    let table = |a: usize, _b: usize| match a / 2 + 1 {
        2 => Some(own(0.5 * KBN, 2.0 * SN)),
        4 => Some(own(2.0 * KBN, 0.5 * SN)),
        _ => None,
    };
    let mut f = table;
    assert_eq!(sim.install_bonds_with(1e-9, None, &mut f).unwrap(), 5);
    assert_eq!(sim.state.bond_models.len(), 2);
    sim.run(1000).unwrap();
    let delta = V * DT * 1000.0;
    for (a, _, bond) in sim.bonds() {
        let kn = table(a as usize, 0).map_or(KBN, |m| m.kn);
        let expected = -kn * AREA * delta;
        assert!(
            (bond.fn_ - expected).abs() < 1e-9 * expected.abs(),
            "pair {}: F̄n {} vs {expected}",
            a / 2 + 1,
            bond.fn_
        );
    }
    let got = cracks(&mut sim, 50_000);
    assert_eq!(got.len(), 5, "{got:?}");
    for (pair, step, sigma) in got {
        let (kn, sn) = match pair {
            2 => (0.5 * KBN, 2.0 * SN),
            4 => (2.0 * KBN, 0.5 * SN),
            _ => (KBN, SN),
        };
        // σ̄ grows by k̄n V Δt a step: the break comes within one step of δ*/V.
        let due = sn / kn / (V * DT);
        assert!(
            (step as f64 - due).abs() <= 1.01,
            "pair {pair}: step {step} vs {due}"
        );
        assert!(
            sigma >= sn * (1.0 - 1e-12) && sigma <= sn + kn * V * DT * 1.01,
            "pair {pair}: σ̄ {sigma} vs σ̄c {sn}"
        );
    }
}

/// Intact bonds given new parameters mid-way keep their load and break at the new strength;
/// given the model's again, the table of own parameters empties.
#[test]
fn intact_bonds_take_new_parameters() {
    let mut sim = pairs(2);
    sim.install_bonds(1e-9).unwrap();
    sim.run(100).unwrap();
    let before = sim.bonds()[0].2.fn_;
    // Pair 1 alone (its two balls) weakened to half the strength.
    let members = [true, true, false, false];
    let weak = |_: usize, _: usize| Some(own(KBN, 0.5 * SN));
    let n = sim.set_bond_models(Some(&members), &mut { weak }).unwrap();
    assert_eq!(n, 1);
    assert_eq!(sim.bonds()[0].2.fn_, before, "the load stays");
    let got = cracks(&mut sim, 6_000);
    assert_eq!(got.len(), 1, "{got:?}");
    assert_eq!(got[0].0, 1);
    assert!(
        (got[0].2 - 0.5 * SN).abs() <= KBN * V * DT * 1.01,
        "{got:?}"
    );
    // Pair 2 weakened too, then set back to the model's: no own parameter is left in use.
    sim.set_bond_models(None, &mut { weak }).unwrap();
    assert_eq!(sim.state.bond_models.len(), 1);
    sim.set_bond_models(None, &mut |_, _| None).unwrap();
    assert!(sim.state.bond_models.is_empty());
    assert_eq!(
        cracks(&mut sim, 6_000).len(),
        1,
        "pair 2 at the model's strength"
    );
}

/// Own parameters are checked as `[bond]`'s are: the error names the bond's balls and the key,
/// and no bond is installed or changed.
#[test]
fn bad_own_parameters_are_refused() {
    let mut sim = pairs(2);
    let mut bad = |a: usize, _: usize| (a == 2).then(|| own(KBN, -1.0));
    let e = sim
        .install_bonds_with(1e-9, None, &mut bad)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("bond of balls 3 and 4.normal_strength") && e.contains("-1"),
        "{e}"
    );
    assert_eq!(sim.intact_bond_count(), 0);
    sim.install_bonds(1e-9).unwrap();
    let mut soft = |_: usize, _: usize| Some(bond_model(0.0, KBN, 5e8, SN, SN, 1.0));
    let e = sim
        .set_bond_models(None, &mut soft)
        .unwrap_err()
        .to_string();
    assert!(e.contains("radius_multiplier"), "{e}");
    assert!(sim.state.bond_models.is_empty());
}

/// The bonded test pack with strengths of its own, bond by bond, some weak enough to break under
/// gravity: one and two threads give the same bits, and a run resumed from a checkpoint ends as
/// the whole run.
#[test]
fn own_parameters_are_deterministic_and_kept_by_checkpoints() {
    let scattered = |threads: usize| {
        let mut sim = pack_sim(threads);
        let mut f = |a: usize, b: usize| {
            // A tenth of the bonds keep the model's; the others 2 to 18 Pa.
            let k = (a * 7 + b * 13) % 10;
            (k > 0).then(|| bond_model(0.5, 2e6, 1e6, 2.0 * k as f64, 4e3, 1.0))
        };
        sim.set_bond_models(None, &mut f).unwrap();
        sim
    };
    let mut one = scattered(1);
    let mut two = scattered(2);
    assert!(one.state.bond_models.len() > 100);
    one.run(600).unwrap();
    two.run(600).unwrap();
    assert!(one.crack_count() > 0, "some bonds break");
    assert!(one.intact_bond_count() > 0, "some stay");
    assert_eq!(fingerprint(&one), fingerprint(&two));
    let dir = std::env::temp_dir().join(format!("soildem-own-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("own.ckpt");
    let mut half = scattered(1);
    half.run(300).unwrap();
    half.save_checkpoint(&path).unwrap();
    let mut resumed = Simulation::load_checkpoint(&path, Some(2)).unwrap();
    resumed.run(300).unwrap();
    assert_eq!(fingerprint(&resumed), fingerprint(&one));
    assert_eq!(resumed.crack_count(), one.crack_count());
    std::fs::remove_dir_all(&dir).ok();
}
