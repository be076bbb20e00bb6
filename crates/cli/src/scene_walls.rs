//! `[[wall]]` entries of a scene: the kinds of wall, their keys, the servo table, and a wall
//! with mass's keys.

use crate::scene::{three, three_opt};
use serde::{Deserialize, Serialize};

/// `wall.kind`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WallKind {
    /// Infinite plane: `point`, `normal`.
    Plane,
    /// Finite rectangle: `center`, `normal`, `axis_u`, `half_u`, `half_v`.
    Rectangle,
    /// Flat disc: `center`, `normal`, `radius`.
    Disk,
    /// Open cylindrical tube: `center`, `axis`, `radius`, `half_length`, `inside`.
    Cylinder,
    /// Flat triangle: `vertices`, counter-clockwise seen from the balls' side.
    Triangle,
    /// The facets of an STL file as triangles that move together: `file`, `scale`, `offset`,
    /// `flip`.
    Mesh,
}

/// One `[[wall]]`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallEntry {
    /// Identifier, unique among walls [-].
    pub id: u64,
    /// Geometry kind.
    pub kind: WallKind,
    /// A point of the plane [m] (`plane`).
    #[serde(
        deserialize_with = "three_opt",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub point: Option<[f64; 3]>,
    /// Normal towards the balls [-], normalised on input (`plane`, `rectangle`, `disk`).
    #[serde(
        deserialize_with = "three_opt",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub normal: Option<[f64; 3]>,
    /// Centre [m] (`rectangle`, `disk`, `cylinder`).
    #[serde(
        deserialize_with = "three_opt",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub center: Option<[f64; 3]>,
    /// In-plane axis u [-] (`rectangle`); projected onto the plane and normalised.
    #[serde(
        deserialize_with = "three_opt",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub axis_u: Option<[f64; 3]>,
    /// Half size along u [m] (`rectangle`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub half_u: Option<f64>,
    /// Half size along v = n × u [m] (`rectangle`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub half_v: Option<f64>,
    /// Direction of the axis [-] (`cylinder`), normalised on input.
    #[serde(
        deserialize_with = "three_opt",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub axis: Option<[f64; 3]>,
    /// Radius [m] (`disk`, `cylinder`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// Half length along the axis [m] (`cylinder`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub half_length: Option<f64>,
    /// The balls are inside the tube (`cylinder`; default true: a drum or a cell; false: a post).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inside: Option<bool>,
    /// The three corners [m] (`triangle`), counter-clockwise seen from the balls' side.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vertices: Option<[[f64; 3]; 3]>,
    /// STL file, binary or ASCII (`mesh`); a relative path is taken from the scene file's
    /// directory. Each facet faces the side from which its corners run counter-clockwise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub file: Option<String>,
    /// The file's coordinates times `scale` are metres (`mesh`; default 1; 0.001 for a file in
    /// millimetres) [-].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scale: Option<f64>,
    /// Added to the scaled coordinates [m] (`mesh`; default 0).
    #[serde(
        deserialize_with = "three_opt",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub offset: Option<[f64; 3]>,
    /// Turn every facet to face the other side (`mesh`; default false).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub flip: Option<bool>,
    /// Normal stiffness of ball–wall contacts k_n ≥ 0 [N/m]; required, except with the
    /// `deformability` convention, where a wall without `kn` and `ks` takes k_n = πR·E* (L = R).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kn: Option<f64>,
    /// Shear stiffness of ball–wall contacts k_s ≥ 0 [N/m] (required with `kn`); with
    /// `deformability` and neither given, k_s = k_n/κ*.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ks: Option<f64>,
    /// Friction coefficient μ ≥ 0 [-] (default 0).
    #[serde(default)]
    pub friction: f64,
    /// Rolling friction coefficient μ_r ≥ 0 of ball–wall contacts [-] (default 0: none): a
    /// rolling spring k_s R² at each, its moment capped at μ_r R F_n, R the ball's radius.
    #[serde(default)]
    pub rolling_friction: f64,
    /// Prescribed velocity [m/s] of the pivot (default 0); with a servo only its part across the
    /// servo's direction (in-plane by default) is used.
    #[serde(deserialize_with = "three", default)]
    pub velocity: [f64; 3],
    /// Prescribed angular velocity ω_w [rad/s] about `pivot` (default 0: the wall only
    /// translates).
    #[serde(deserialize_with = "three", default)]
    pub angular_velocity: [f64; 3],
    /// The point the wall turns about [m], moving with it (default: `point` or `center`).
    #[serde(
        deserialize_with = "three_opt",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub pivot: Option<[f64; 3]>,
    /// Optional servo along the normal (or its `direction`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub servo: Option<ServoEntry>,
    /// Mass m_w > 0 [kg] (default: none, the wall moves as prescribed): the balls' forces,
    /// gravity and `applied_force` move the wall (a dead-weight platen, a loaded plate).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass: Option<f64>,
    /// Load on a wall with mass besides the balls' and gravity's [N] (default 0).
    #[serde(
        deserialize_with = "three_opt",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub applied_force: Option<[f64; 3]>,
    /// The directions a wall with mass moves in: `"all"` (default), `"normal"` (along its normal
    /// only, a guided platen; a cylinder's axis) or `"none"` (it only spins, about
    /// `spin_axis`); along the others it keeps `velocity`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub free: Option<Freedom>,
    /// A wall with mass moves along this direction only [-] (instead of `free`), normalised.
    #[serde(
        deserialize_with = "three_opt",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub free_axis: Option<[f64; 3]>,
    /// A wall with mass turns freely about this axis through its `pivot` [-] (normalised; default:
    /// none, it turns only as prescribed): the balls' moment and `applied_moment` turn it (a
    /// towed wheel, a wheel under a drive torque, a hinged flap).
    #[serde(
        deserialize_with = "three_opt",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub spin_axis: Option<[f64; 3]>,
    /// Moment of inertia I_w > 0 about `spin_axis` [kg·m²] (required with it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub moment_of_inertia: Option<f64>,
    /// Moment about `spin_axis` besides the balls', T_a [N·m] (default 0; a drive torque,
    /// positive counter-clockwise about the axis).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub applied_moment: Option<f64>,
}

/// `wall.free`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Freedom {
    /// Free in all directions.
    All,
    /// Free along the wall's normal only.
    Normal,
    /// Not free to translate (a wall that only spins freely, with `spin_axis`).
    None,
}

/// `[wall.servo]`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ServoEntry {
    /// Target compressive stress [Pa] (exactly one of `target_stress` and `target_force`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target_stress: Option<f64>,
    /// Target compressive force [N].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target_force: Option<f64>,
    /// Gain factor α, 0 < α ≤ 1 [-] (default 0.5).
    #[serde(default = "default_gain")]
    pub gain_factor: f64,
    /// Largest wall speed > 0 [m/s].
    pub max_velocity: f64,
    /// Area turning a stress into a force [m²] (default: the rectangle's, disc's or triangle's
    /// area; required for planes and meshes).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub area: Option<f64>,
    /// Direction in which the servo moves the wall towards the balls, d (a non-zero vector,
    /// normalised) [-]: it holds the balls' push against it, F^c = −F·d, and keeps the wall's
    /// velocity across d. Default: the wall's normal; required for a mesh (one servo for all its
    /// facets: their forces and stiffnesses summed); not for a cylinder.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub direction: Option<[f64; 3]>,
}

fn default_gain() -> f64 {
    0.5
}
