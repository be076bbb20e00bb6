//! The contact laws give bit-identical results whether they run eight contacts at a time (AVX-512)
//! or one at a time. Alone in its own test binary: the switch is process-wide.

mod common;
use common::*;

/// The bonded test pack with its upper half thrown upwards: bonds stretch and break.
fn torn_pack() -> soildem_engine::Simulation {
    let mut sim = pack_sim(1);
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
fn eight_lanes_and_one_lane_are_bit_identical() {
    soildem_engine::blocks::set_vector_lanes(false);
    assert!(!soildem_engine::blocks::vector_lanes());
    let one = torn_pack();
    soildem_engine::blocks::set_vector_lanes(true);
    let eight = torn_pack();
    if !soildem_engine::blocks::vector_lanes() {
        eprintln!("this processor has no AVX-512: both runs took the one-lane path");
    }
    assert!(one.bonds().len() > 100, "the pack should carry bonds");
    assert_eq!(fingerprint(&one), fingerprint(&eight));
    assert!(
        one.crack_count() > 10,
        "bonds should break: {}",
        one.crack_count()
    );
    assert_eq!(one.crack_count(), eight.crack_count());
}
