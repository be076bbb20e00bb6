//! The contact laws and the law of motion give bit-identical results whether they run eight
//! contacts (balls) at a time (AVX-512), four at a time (AVX2) or one at a time. Alone in its own test binary: the switch
//! is process-wide.

mod common;
use common::*;
use std::sync::Mutex;

/// The lane switch is process-wide: the tests of this file take turns.
static SWITCH: Mutex<()> = Mutex::new(());

/// The bonded test pack with its upper half thrown upwards: bonds stretch and break.
fn torn_pack() -> soildem_engine::Simulation {
    torn_pack_with(|_| {})
}

/// [`torn_pack`] after `change` has been applied to the settled, bonded pack.
fn torn_pack_with(change: impl Fn(&mut soildem_engine::Simulation)) -> soildem_engine::Simulation {
    torn_pack_on(1, change)
}

/// [`torn_pack_with`] on `threads` threads.
fn torn_pack_on(
    threads: usize,
    change: impl Fn(&mut soildem_engine::Simulation),
) -> soildem_engine::Simulation {
    let mut sim = pack_sim(threads);
    change(&mut sim);
    let b = sim.balls_mut();
    for i in 0..b.len() {
        if b.position[i].z > 0.03 {
            b.velocity[i].z += 3.0;
        }
    }
    sim.run(2000).unwrap();
    sim
}

#[test]
fn vector_lanes_and_one_lane_are_bit_identical() {
    let _turn = SWITCH.lock().unwrap_or_else(|e| e.into_inner());
    soildem_engine::blocks::set_vector_lanes(false);
    assert!(!soildem_engine::blocks::vector_lanes());
    let one = torn_pack();
    soildem_engine::blocks::set_vector_lanes(true);
    let eight = torn_pack();
    match soildem_engine::blocks::lane_width() {
        1 => eprintln!("this processor has neither AVX-512 nor AVX2: both runs took one lane"),
        w => eprintln!("vector run: {w} lanes"),
    }
    assert!(one.bonds().len() > 100, "the pack should carry bonds");
    assert_eq!(fingerprint(&one), fingerprint(&eight));
    // The eight-lane path with and without gathers (where the processor has AVX-512).
    for gathers in [true, false] {
        soildem_engine::blocks::set_gathers(Some(gathers));
        let other = torn_pack();
        soildem_engine::blocks::set_gathers(None);
        assert_eq!(fingerprint(&one), fingerprint(&other), "gathers {gathers}");
    }
    assert!(
        one.crack_count() > 10,
        "bonds should break: {}",
        one.crack_count()
    );
    assert_eq!(one.crack_count(), eight.crack_count());
}

/// The rolling springs (ball–ball and ball–wall) in lanes and one contact at a time: with the
/// model's μ_r alone, and with some balls' own (the smaller of a pair's taken, lane by lane).
#[test]
fn rolling_resistance_in_lanes_and_one_lane_is_bit_identical() {
    let _turn = SWITCH.lock().unwrap_or_else(|e| e.into_inner());
    for own in [false, true] {
        let roll = |sim: &mut soildem_engine::Simulation| {
            sim.state.config.rolling = Some(soildem_engine::RollingModel { friction: 0.2 });
            for w in sim.walls_mut() {
                w.rolling_friction = 0.3;
            }
            if own {
                let b = sim.balls_mut();
                for i in 0..b.len() {
                    b.rolling_friction[i] = match i % 5 {
                        0 => 0.05,
                        3 => 0.4,
                        _ => f64::NAN,
                    };
                }
            }
        };
        let springs = |sim: &soildem_engine::Simulation| {
            let walls: Vec<_> = sim.wall_contacts().iter().map(|c| c.rolling).collect();
            (sim.state.rolling.clone(), walls)
        };
        soildem_engine::blocks::set_vector_lanes(false);
        let one = torn_pack_with(roll);
        soildem_engine::blocks::set_vector_lanes(true);
        let eight = torn_pack_with(roll);
        assert!(one
            .state
            .rolling
            .iter()
            .any(|r| r.moment != soildem_engine::DVec3::ZERO));
        assert!(one
            .wall_contacts()
            .iter()
            .any(|c| c.rolling != soildem_engine::DVec3::ZERO));
        assert_eq!(fingerprint(&one), fingerprint(&eight), "own {own}");
        assert_eq!(springs(&one), springs(&eight), "own {own}");
        for gathers in [true, false] {
            soildem_engine::blocks::set_gathers(Some(gathers));
            let other = torn_pack_with(roll);
            soildem_engine::blocks::set_gathers(None);
            assert_eq!(
                fingerprint(&one),
                fingerprint(&other),
                "gathers {gathers}, own {own}"
            );
            assert_eq!(
                springs(&one),
                springs(&other),
                "gathers {gathers}, own {own}"
            );
        }
    }
}

/// The paths of a model far larger than the caches (records prefetched ahead; on one thread each
/// of the pack's two blocks moved right after its own contact laws) give the bits of the small
/// model's paths, on one thread and on two.
#[test]
fn large_and_small_model_paths_are_bit_identical() {
    let _turn = SWITCH.lock().unwrap_or_else(|e| e.into_inner());
    let small = torn_pack();
    assert!(small.crack_count() > 10);
    for threads in [1, 2] {
        soildem_engine::blocks::set_large_model(Some(true));
        let large = torn_pack_on(threads, |_| {});
        soildem_engine::blocks::set_large_model(None);
        assert_eq!(
            fingerprint(&small),
            fingerprint(&large),
            "{threads} threads"
        );
        assert_eq!(small.crack_count(), large.crack_count());
        assert_eq!(small.energy(), large.energy());
    }
}

/// A block's force sums zeroed group by group as its contacts reach them (the default for large
/// blocks only) or all at once give the same bits.
#[test]
fn sums_zeroed_lazily_and_at_once_are_bit_identical() {
    let _turn = SWITCH.lock().unwrap_or_else(|e| e.into_inner());
    soildem_engine::blocks::set_lazy_zero(usize::MAX);
    let at_once = torn_pack();
    soildem_engine::blocks::set_lazy_zero(0);
    let lazily = torn_pack();
    let lazily_two_threads = torn_pack_with(|sim| sim.set_threads(2).unwrap());
    soildem_engine::blocks::set_lazy_zero(soildem_engine::blocks::LAZY_ZERO);
    assert!(at_once.crack_count() > 10);
    assert_eq!(fingerprint(&at_once), fingerprint(&lazily));
    assert_eq!(fingerprint(&at_once), fingerprint(&lazily_two_threads));
}

/// Without energy tracking the law of motion runs eight balls at a time; fixed balls (here every
/// 13th, some translation, some rotation, some both) and an applied force take the one-ball path
/// for their group, and the results agree bit for bit.
#[test]
fn eight_balls_and_one_ball_move_alike() {
    use soildem_engine::balls::{FIX_ROTATION, FIX_TRANSLATION};
    let change = |sim: &mut soildem_engine::Simulation| {
        sim.state.config.track_energy = false;
        let b = sim.balls_mut();
        for i in (0..b.len()).step_by(13) {
            b.fixity[i] = [
                FIX_TRANSLATION,
                FIX_ROTATION,
                FIX_TRANSLATION | FIX_ROTATION,
            ][i % 3];
        }
        for i in (5..b.len()).step_by(7) {
            b.applied_force[i] = glam::DVec3::new(1e-3, -2e-3, 5e-3);
        }
    };
    let _turn = SWITCH.lock().unwrap_or_else(|e| e.into_inner());
    soildem_engine::blocks::set_vector_lanes(false);
    let one = torn_pack_with(change);
    soildem_engine::blocks::set_vector_lanes(true);
    let eight = torn_pack_with(change);
    assert!(
        one.crack_count() > 10,
        "bonds should break: {}",
        one.crack_count()
    );
    assert_eq!(fingerprint(&one), fingerprint(&eight));
    assert_eq!(one.crack_count(), eight.crack_count());
    // Ball 0 was fixed in translation and kept its velocity.
    assert_eq!(one.balls().velocity[0], eight.balls().velocity[0]);
}

/// A ball whose state is not finite inside a group of eight is named as the one-ball code names
/// it (the lowest index among those gone bad: the NaN spreads to its neighbours in the same step).
#[test]
fn a_non_finite_ball_in_a_group_of_eight_is_named() {
    let _turn = SWITCH.lock().unwrap_or_else(|e| e.into_inner());
    let fail = |lanes: bool| {
        soildem_engine::blocks::set_vector_lanes(lanes);
        let mut sim = pack_sim(1);
        sim.state.config.track_energy = false;
        sim.balls_mut().velocity[101].y = f64::NAN;
        let step = sim.state.step;
        let msg = sim.run(10).expect_err("NaN must be reported").to_string();
        assert!(msg.contains(&format!("at step {step}")), "{msg}");
        msg
    };
    let one = fail(false);
    let eight = fail(true);
    assert!(one.contains("ball "), "{one}");
    assert_eq!(one, eight);
}

/// The step reads one shared set of contact constants when every contact has the same (the test
/// pack: one stiffness and friction, no dashpot) and each contact's own otherwise: the same
/// results, bit for bit, on both paths.
#[test]
fn shared_and_per_contact_constants_are_bit_identical() {
    let _turn = SWITCH.lock().unwrap_or_else(|e| e.into_inner());
    soildem_engine::blocks::set_vector_lanes(true);
    let shared = torn_pack_with(|sim| assert!(sim.uses_shared_coefficients()));
    let own = torn_pack_with(|sim| {
        sim.set_shared_coefficients(false);
        assert!(!sim.uses_shared_coefficients());
    });
    assert!(shared.crack_count() > 10, "bonds should break");
    assert_eq!(fingerprint(&shared), fingerprint(&own));
    // An overlapping contact with other constants ends the sharing, and it shows in the results.
    let changed = torn_pack_with(|sim| {
        let k = sim
            .state
            .contacts
            .iter()
            .position(|c| c.is_active())
            .unwrap();
        sim.state.coefficients[k].kn *= 2.0;
        sim.refresh().unwrap();
        assert!(!sim.uses_shared_coefficients());
    });
    assert_ne!(fingerprint(&shared), fingerprint(&changed));
}
