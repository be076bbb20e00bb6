//! Wall rigs: boxes of rectangular walls around a specimen.

use glam::DVec3;
use soildem_engine::{Domain, DomainExit, Wall, WallShape};

/// Which faces of a box get walls.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BoxWalls {
    /// Six faces.
    Closed,
    /// Five faces, no lid.
    OpenTop,
}

/// Identifiers of the box walls: x−, x+, y−, y+, z− (bottom), z+ (top).
pub const BOX_IDS: [u64; 6] = [1, 2, 3, 4, 5, 6];

/// The domain of a lab model whose box is [0, size] (`size` [m]): the box and as much again on
/// every side, so that only a ball that escapes through a wall leaves it, and then stops the test
/// with an error naming it (a timestep too large or walls too soft), rather than flying on.
pub fn lab_domain(size: DVec3) -> Domain {
    Domain {
        min: -size,
        max: 2.0 * size,
        exit: DomainExit::Stop,
    }
}

/// Rectangular walls on the faces of [0, size] with inward normals, each a little larger than its
/// face (by 25 % of the box size on every side) so that balls near an edge stay in contact while
/// the box deforms. Order: x−, x+, y−, y+, bottom, top.
pub fn box_walls(size: DVec3, kn: f64, ks: f64, friction: f64, which: BoxWalls) -> Vec<Wall> {
    let c = 0.5 * size;
    let m = 0.25 * size.max_element();
    let rect = |id: u64, center: DVec3, normal: DVec3, axis_u: DVec3, hu: f64, hv: f64| {
        Wall::new(
            id,
            WallShape::Rectangle {
                center,
                normal,
                axis_u,
                half_u: hu + m,
                half_v: hv + m,
            },
            kn,
            ks,
            friction,
        )
    };
    let mut w = vec![
        rect(1, DVec3::new(0.0, c.y, c.z), DVec3::X, DVec3::Y, c.y, c.z),
        rect(
            2,
            DVec3::new(size.x, c.y, c.z),
            -DVec3::X,
            DVec3::Y,
            c.y,
            c.z,
        ),
        rect(3, DVec3::new(c.x, 0.0, c.z), DVec3::Y, DVec3::Z, c.z, c.x),
        rect(
            4,
            DVec3::new(c.x, size.y, c.z),
            -DVec3::Y,
            DVec3::Z,
            c.z,
            c.x,
        ),
        rect(5, DVec3::new(c.x, c.y, 0.0), DVec3::Z, DVec3::X, c.x, c.y),
    ];
    if which == BoxWalls::Closed {
        w.push(rect(
            6,
            DVec3::new(c.x, c.y, size.z),
            -DVec3::Z,
            DVec3::X,
            c.x,
            c.y,
        ));
    }
    w
}
