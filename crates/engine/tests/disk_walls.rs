//! Disc walls: a ball pressed onto a disc rests at the overlap F/k_n; a ball beside the rim
//! touches the rim, pushed along the line from the rim to its centre; one a little farther off
//! touches nothing; a round platen's servo holds a target stress on its area πR².

mod common;

use common::{config, RHO};
use soildem_engine::*;

const R: f64 = 0.01;
const KN: f64 = 1e4;

fn disk(radius: f64) -> Wall {
    let shape = WallShape::Disk {
        center: DVec3::ZERO,
        normal: DVec3::Z,
        radius,
    };
    Wall::new(1, shape, KN, 0.5 * KN, 0.0)
}

#[test]
fn a_ball_on_a_disk_and_beside_its_rim() {
    let rd = 0.05;
    let mut cfg = config(KN, 0.5 * KN, 0.0, 5e-5);
    cfg.local_damping = 0.7;
    let mut balls = Balls::new();
    // Pressed down onto the disc by F, off its centre.
    let b0 = balls.push(1, DVec3::new(0.02, 0.01, R), R, RHO);
    let f = 0.3;
    balls.applied_force[b0] = DVec3::new(0.0, 0.0, -f);
    // Held beside the rim: 0.6R beyond it and 0.6R above the plane, 0.6√2 R from the rim.
    let b1 = balls.push(2, DVec3::new(-(rd + 0.6 * R), 0.0, 0.6 * R), R, RHO);
    balls.fixity[b1] = FIX_TRANSLATION | FIX_ROTATION;
    // Farther off: 1.01 R from the rim in the plane.
    balls.push(3, DVec3::new(0.0, rd + 1.01 * R, 1e-6), R, RHO);
    let mut sim = Simulation::new(cfg, balls, vec![disk(rd)]).unwrap();
    sim.run(20_000).unwrap();
    let overlap = R - sim.balls().position[0].z;
    let rim = DVec3::new(-rd, 0.0, 0.0);
    let d = sim.balls().position[1] - rim;
    let push = KN * (R - d.length()) * d.normalize();
    eprintln!(
        "on the disc: overlap {overlap:.6e} m (F/k_n = {:.6e} m); beside the rim: force on the ball {:?} (k_n δ along the rim–centre line: {push:?})",
        f / KN,
        sim.balls().force[1]
    );
    assert!((overlap - f / KN).abs() < 1e-9 * f / KN, "{overlap}");
    assert!((sim.balls().force[1] - push).length() < 1e-12 * push.length());
    // The disc carries both: the pressed ball's F down and the held ball's push, reversed.
    let expected = DVec3::new(0.0, 0.0, -f) - push;
    assert!((sim.walls()[0].force - expected).length() < 1e-9 * f);
    assert_eq!(sim.balls().velocity[2], DVec3::ZERO);
}

/// A round platen lowered by its servo onto a held ball: the force settles at σ·πR², the area of
/// the disc (the servo's default), the overlap at σπR²/k_n.
#[test]
fn a_round_platen_s_servo_holds_a_stress_on_its_area() {
    let (sigma, rd) = (50.0, 0.04);
    let shape = WallShape::Disk {
        center: DVec3::new(0.0, 0.0, 0.05),
        normal: -DVec3::Z,
        radius: rd,
    };
    let mut platen = Wall::new(1, shape, KN, 0.5 * KN, 0.0);
    platen.servo = Some(Servo {
        target: ServoTarget::Stress(sigma),
        gain_factor: 0.4,
        max_velocity: 1.0,
        area: 0.0,
        direction: None,
        group: None,
    });
    let mut balls = Balls::new();
    balls.push(1, DVec3::new(0.01, 0.0, 0.0), R, RHO);
    balls.fixity[0] = FIX_TRANSLATION | FIX_ROTATION;
    let mut sim = Simulation::new(config(KN, 0.5 * KN, 0.0, 5e-5), balls, vec![platen]).unwrap();
    sim.run(3_000).unwrap();
    let w = &sim.walls()[0];
    let target = sigma * std::f64::consts::PI * rd * rd;
    let z = w.shape.origin().z;
    eprintln!(
        "round platen: force {:.9} N (σπR² = {target:.9} N), at z = {z:.9} m",
        w.force.z
    );
    assert!((w.force.z - target).abs() < 1e-9 * target, "{:?}", w.force);
    assert!((z - (R - target / KN)).abs() < 1e-12, "{z}");
    assert_eq!(
        w.servo.as_ref().unwrap().area,
        std::f64::consts::PI * rd * rd
    );
}
