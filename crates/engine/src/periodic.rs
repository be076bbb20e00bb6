//! Periodic boundaries (PFC's periodic space, LAMMPS's `boundary p`): on a periodic axis the model
//! is one cell of an infinite row of copies of itself (physics.md §1.6).
//!
//! A ball near one face of the cell touches the balls near the opposite face through the face:
//! each ball–ball contact takes the nearest image of its end2, d = x_B − x_A − kL with k the whole
//! number of cell lengths that brings |d_i| to at most L_i/2 (the minimum-image convention). The
//! balls are brought back into the cell at each neighbour rebuild (so between rebuilds a ball may
//! stand up to half a skin outside it), a clump by its centre with all its members. A fixed cell
//! (the default) does not deform, so velocities are the same in every image; a deforming one
//! ([`Periodic::strain_rate`], [`Periodic::servo`]) carries the balls with it, and the laws add
//! the homogeneous field's relative velocity ([`crate::cell`]). Walls see the balls where
//! they stand, not their images: a wall on a periodic axis either spans the whole cell and beyond
//! (a floor) or keeps clear of its faces, and [`Periodic::check_walls`] refuses any other.

use crate::balls::CLUMP_MEMBER;
use crate::error::{invalid, EngineError};
pub use crate::periodic_list::candidate_pairs;
pub use crate::shear::{Axis, CellShear, ImageShear};
use crate::sim::{Simulation, State};
use crate::walls::{Wall, WallShape};
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// The periodic cell: its span [min, max] on each periodic axis (`None`: the axis is not
/// periodic).
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Periodic {
    /// The cell's span on x, [x_min, x_max] [m]; `None`: x is not periodic.
    #[serde(default)]
    pub x: Option<[f64; 2]>,
    /// The cell's span on y, [y_min, y_max] [m]; `None`: y is not periodic.
    #[serde(default)]
    pub y: Option<[f64; 2]>,
    /// The cell's span on z, [z_min, z_max] [m]; `None`: z is not periodic.
    #[serde(default)]
    pub z: Option<[f64; 2]>,
    /// The cell's strain rate ε̇ on x, y, z [1/s] (positive: the cell lengthens), 0 on the axes
    /// that are not periodic; all 0 (the default): a fixed cell. A deforming cell grows about its
    /// centre, L_i ← L_i(1 + ε̇_i Δt) a step, carrying the balls with it
    /// ([`crate::cell`]); the spans above are then the cell of the present step.
    #[serde(default)]
    pub strain_rate: [f64; 3],
    /// A stress servo on the cell's axes (x, y and z all periodic): each axis given a target
    /// stress has its strain rate set every step ([`crate::cell`]); the others keep theirs.
    #[serde(default)]
    pub servo: Option<CellServo>,
    /// Simple shear of the cell (Lees–Edwards boundaries, [`crate::shear`]): the images up the
    /// gradient axis slide along the flow axis; `None` (the default): none.
    #[serde(default)]
    pub shear: Option<CellShear>,
}

/// A stress servo for a periodic cell (the walls' servo of physics.md §4.2 on the cell's
/// lengths): ε̇_i = α(σ_ii − σ^t_i)/(K_i Δt), at most `max_rate` either way, with σ the cell's
/// stress and K_i = (1/V) Σ_c k_c (n_i d_i)² the contacts' stiffness of σ_ii against ε_i.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CellServo {
    /// Target stress σ^t_xx [Pa] (compression +); `None`: x keeps its strain rate.
    #[serde(default)]
    pub x: Option<f64>,
    /// Target stress σ^t_yy [Pa] (compression +); `None`: y keeps its strain rate.
    #[serde(default)]
    pub y: Option<f64>,
    /// Target stress σ^t_zz [Pa] (compression +); `None`: z keeps its strain rate.
    #[serde(default)]
    pub z: Option<f64>,
    /// Target shear stress τ^t [Pa] of the cell's simple shear ([`Periodic::shear`], which must
    /// be given for its axes): τ = −σ_ij, i the flow axis and j the gradient axis (positive
    /// where a positive γ̇ loads the cell). The servo sets the shear rate γ̇ every step;
    /// `None`: the shear keeps its rate.
    #[serde(default)]
    pub shear: Option<f64>,
    /// Gain factor α, 0 < α ≤ 1 [-].
    #[serde(default = "default_cell_gain")]
    pub gain_factor: f64,
    /// Largest |ε̇_i| (and |γ̇|) the servo sets [1/s].
    pub max_rate: f64,
}

fn default_cell_gain() -> f64 {
    0.5
}

impl CellServo {
    /// The targets by axis.
    pub fn targets(&self) -> [Option<f64>; 3] {
        [self.x, self.y, self.z]
    }
}

impl Periodic {
    /// The spans by axis.
    fn spans(&self) -> [Option<[f64; 2]>; 3] {
        [self.x, self.y, self.z]
    }

    /// True when some axis is periodic.
    pub fn any(&self) -> bool {
        self.spans().iter().any(Option::is_some)
    }

    /// True when the cell deforms (some strain rate is not 0, a servo drives it, or it is sheared
    /// at a rate other than 0).
    pub fn deforms(&self) -> bool {
        self.strain_rate.iter().any(|&r| r != 0.0)
            || self.servo.is_some()
            || self.shear.is_some_and(|sh| sh.rate != 0.0)
    }

    /// Checks every span: finite, min < max, the strain rates: finite, 0 on an axis that is not
    /// periodic, the servo and the shear ([`CellShear::validate`]). The error names the key:
    /// `simulation.periodic.x` (y, z), `simulation.periodic.strain_rate`, `...servo.*` or
    /// `...shear.*`.
    pub fn validate(&self) -> Result<(), EngineError> {
        for ((axis, span), rate) in ["x", "y", "z"]
            .iter()
            .zip(self.spans())
            .zip(self.strain_rate)
        {
            if !rate.is_finite() || (span.is_none() && rate != 0.0) {
                return Err(invalid(
                    "simulation.periodic.strain_rate",
                    format!("{:?}", self.strain_rate),
                    &format!(
                        "finite rates [1/s], 0 on an axis that is not periodic ({axis} is {})",
                        if span.is_some() { "periodic" } else { "not" }
                    ),
                ));
            }
        }
        if let Some(sv) = &self.servo {
            let key = |k: &str| format!("simulation.periodic.servo.{k}");
            if self.spans().iter().any(Option::is_none) {
                return Err(invalid(
                    "simulation.periodic.servo",
                    "a cell not periodic on all of x, y and z",
                    "a cell periodic on x, y and z (its stress is taken over its volume)",
                ));
            }
            for (axis, t) in ["x", "y", "z", "shear"]
                .iter()
                .zip(sv.targets().iter().chain([&sv.shear]))
            {
                if let Some(t) = t.filter(|t| !t.is_finite()) {
                    return Err(invalid(&key(axis), t, "a finite stress [Pa]"));
                }
            }
            if let (Some(t), None) = (sv.shear, self.shear) {
                return Err(invalid(
                    &key("shear"),
                    t,
                    "a target shear stress of a sheared cell (give its axes with \
                     `simulation.periodic.shear = { flow, gradient }`)",
                ));
            }
            if !(sv.gain_factor > 0.0 && sv.gain_factor <= 1.0) {
                return Err(invalid(&key("gain_factor"), sv.gain_factor, "0 < α ≤ 1"));
            }
            if !(sv.max_rate > 0.0 && sv.max_rate.is_finite()) {
                return Err(invalid(&key("max_rate"), sv.max_rate, "> 0 [1/s], finite"));
            }
        }
        for (axis, span) in ["x", "y", "z"].iter().zip(self.spans()) {
            if let Some([lo, hi]) = span {
                if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                    return Err(invalid(
                        &format!("simulation.periodic.{axis}"),
                        format!("[{lo}, {hi}]"),
                        "[min, max] with finite min < max [m]",
                    ));
                }
            }
        }
        if let Some(sh) = &self.shear {
            sh.validate(self.spans())?;
        }
        Ok(())
    }

    /// The minimum-image rule of this cell.
    pub fn image(&self) -> Image {
        let mut im = Image {
            min: DVec3::ZERO,
            length: DVec3::ZERO,
            half: DVec3::ZERO,
            axes: [false; 3],
            shear: self.shear.map(|sh| sh.image()),
        };
        for (k, span) in self.spans().into_iter().enumerate() {
            if let Some([lo, hi]) = span {
                im.min[k] = lo;
                im.length[k] = hi - lo;
                im.half[k] = 0.5 * (hi - lo);
                im.axes[k] = true;
            }
        }
        im
    }

    /// Checks that each periodic length L is at least three detection cells (3 × (2R_max +
    /// `extra`), `extra` the detection margin plus the skin [m]), so that a pair meets through at
    /// most one face and the cell list finds it once. The error names the axis, L and the least
    /// length.
    pub fn check_length(&self, rmax: f64, extra: f64) -> Result<(), EngineError> {
        let least = 3.0 * (2.0 * rmax + extra);
        for (axis, span) in ["x", "y", "z"].iter().zip(self.spans()) {
            if let Some([lo, hi]) = span {
                if hi - lo < least {
                    return Err(invalid(
                        &format!("simulation.periodic.{axis}"),
                        format!("[{lo}, {hi}] (length {} m)", hi - lo),
                        &format!(
                            "a length of at least 3 × (2 R_max + bond gap + skin) = {least} m"
                        ),
                    ));
                }
            }
        }
        Ok(())
    }
}

/// A unit vector's component below this counts as none: a wall lies along that axis [-].
const ALONG: f64 = 1e-9;

/// The wall's extent [lo, hi] [m] along axis `k` (0, 1, 2 for x, y, z); `None` for a plane.
fn extent(shape: &WallShape, k: usize) -> Option<[f64; 2]> {
    // The span along k of corner points; the half extent along k of a circle of radius r and
    // unit normal n, r √(1 − n_k²).
    let span = |p: &[DVec3]| {
        let lo = p.iter().map(|q| q[k]).fold(f64::INFINITY, f64::min);
        [lo, p.iter().map(|q| q[k]).fold(f64::NEG_INFINITY, f64::max)]
    };
    let across = |r: f64, n: DVec3| r * (1.0 - n[k] * n[k]).max(0.0).sqrt();
    let (c, h) = match *shape {
        WallShape::Plane { .. } => return None,
        WallShape::Rectangle { .. } => return shape.corners().map(|q| span(&q)),
        WallShape::Triangle { vertices, .. } => return Some(span(&vertices)),
        WallShape::Disk {
            center,
            normal,
            radius,
        } => (center[k], across(radius, normal)),
        WallShape::Cylinder {
            center,
            axis,
            radius,
            half_length,
            ..
        } => (
            center[k],
            axis[k].abs() * half_length + across(radius, axis),
        ),
    };
    Some([c - h, c + h])
}

/// True when the wall is the same all along axis `k`, had it no ends: a plane or a rectangle
/// with `k` in its plane, a tube whose axis is `k`.
fn lies_along(shape: &WallShape, k: usize) -> bool {
    match *shape {
        WallShape::Plane { normal, .. } | WallShape::Rectangle { normal, .. } => {
            normal[k].abs() <= ALONG
        }
        WallShape::Cylinder { axis, .. } => 1.0 - axis[k].abs() <= ALONG,
        WallShape::Disk { .. } | WallShape::Triangle { .. } => false,
    }
}

impl Periodic {
    /// Checks that each wall either keeps clear of the faces of every periodic axis by `reach`
    /// (R_max + detection margin + skin [m]) or lies along the axis across the whole cell and
    /// `reach` beyond both faces (a floor, a lid, a tube along it): walls see the balls where they
    /// stand, not their images, so a wall near a face would miss the balls beyond it. A plane
    /// across a periodic axis is refused too. The error names the wall, its extent, the cell
    /// and `step` (the step of the neighbour rebuild that found it).
    pub fn check_walls(&self, walls: &[Wall], reach: f64, step: u64) -> Result<(), EngineError> {
        for (k, axis) in ["x", "y", "z"].iter().enumerate() {
            let Some([min, max]) = self.spans()[k] else {
                continue;
            };
            for w in walls {
                let along = lies_along(&w.shape, k);
                let span = extent(&w.shape, k);
                let fits = match span {
                    None => along,
                    Some([lo, hi]) => {
                        (lo - reach >= min && hi + reach <= max)
                            || (along && lo <= min - reach && hi >= max + reach)
                    }
                };
                if !fits {
                    let value = match span {
                        None => format!("a plane of normal {} at step {step}", w.shape.normal()),
                        Some([lo, hi]) => {
                            format!("[{lo:.6}, {hi:.6}] m along {axis} at step {step}")
                        }
                    };
                    return Err(invalid(
                        &format!("wall {}: extent", w.id),
                        value,
                        &format!(
                            "inside the cell's {axis} span [{min}, {max}] m, {reach:.3e} m (R_max + \
                             margin + skin) clear of its faces, or a plane, rectangle or tube lying \
                             along {axis} across the whole span and as far beyond it: walls see the \
                             balls where they stand, not their images through simulation.periodic.{axis}"
                        ),
                    ));
                }
            }
        }
        Ok(())
    }
}

/// The minimum-image rule of a periodic cell, as the contact loops use it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Image {
    /// The cell's lower corner on the periodic axes (0 on the others) [m].
    pub min: DVec3,
    /// The cell's length L on the periodic axes (0 on the others) [m].
    pub length: DVec3,
    /// L/2 [m].
    pub half: DVec3,
    /// Which axes are periodic (x, y, z).
    pub axes: [bool; 3],
    /// The sliding images of a sheared cell ([`crate::shear`]); `None`: none.
    pub shear: Option<ImageShear>,
}

impl Image {
    /// The nearest image of a centre-to-centre vector `d` [m]: on each periodic axis one length
    /// L is taken off (or added) where |d_i| > L/2. Exact for |d_i| < 3L/2, which every pair of
    /// balls in or near the cell satisfies. In a sheared cell the gradient axis j goes first, and
    /// a length L_j taken off takes the offset δ off the flow axis with it.
    #[inline(always)]
    pub fn nearest(&self, mut d: DVec3) -> DVec3 {
        if let Some(sh) = self.shear {
            let j = sh.gradient;
            let shift = f64::from(i8::from(d[j] > self.half[j]) - i8::from(d[j] < -self.half[j]));
            d[j] -= shift * self.length[j];
            d[sh.flow] -= shift * sh.offset;
        }
        for k in 0..3 {
            if self.axes[k] {
                let (l, h) = (self.length[k], self.half[k]);
                let shift = f64::from(i8::from(d[k] > h) - i8::from(d[k] < -h));
                d[k] -= shift * l;
            }
        }
        d
    }

    /// The shift [m] that brings `p` into the cell [min, min + L) on every periodic axis (zero
    /// where it is inside). In a sheared cell the gradient axis goes first: n lengths L_j carry
    /// n offsets δ along the flow axis, which is then brought in.
    pub fn into_cell(&self, p: DVec3) -> DVec3 {
        let mut s = DVec3::ZERO;
        let mut p = p;
        let mut done = usize::MAX;
        if let Some(sh) = self.shear {
            let j = sh.gradient;
            let n = self.lengths_into(p[j], j);
            s[j] = n * self.length[j];
            s[sh.flow] = n * sh.offset;
            p += s;
            done = j;
        }
        for k in 0..3 {
            if self.axes[k] && k != done {
                let (lo, l) = (self.min[k], self.length[k]);
                if !(p[k] >= lo && p[k] < lo + l) && p[k].is_finite() {
                    let mut t = -((p[k] - lo) / l).floor() * l;
                    // Rounding may leave p + t on the far face: one more length.
                    if p[k] + t >= lo + l {
                        t -= l;
                    } else if p[k] + t < lo {
                        t += l;
                    }
                    s[k] += t;
                }
            }
        }
        s
    }

    /// The whole number n of lengths L_k that brings the coordinate `x` on axis `k` into
    /// [min, min + L) (0 inside or not finite).
    fn lengths_into(&self, x: f64, k: usize) -> f64 {
        let (lo, l) = (self.min[k], self.length[k]);
        if (x >= lo && x < lo + l) || !x.is_finite() {
            return 0.0;
        }
        let mut n = -((x - lo) / l).floor();
        if x + n * l >= lo + l {
            n -= 1.0;
        } else if x + n * l < lo {
            n += 1.0;
        }
        n
    }
}

/// The minimum-image rule of a model's configuration: `None` without a periodic axis.
pub fn image_of(config: &crate::config::EngineConfig) -> Option<Image> {
    config.periodic.filter(Periodic::any).map(|p| p.image())
}

/// The centre-to-centre vector `d` [m] of a pair: its nearest image in a model with periodic
/// axes (`image`), `d` itself without.
pub fn nearest_in(image: Option<&Image>, d: DVec3) -> DVec3 {
    image.map_or(d, |im| im.nearest(d))
}

/// Brings every ball into the cell: a free ball by itself, a clump's members by the shift that
/// brings the clump's centre in (so the body stays whole). Balls inside keep their bits.
pub(crate) fn wrap_balls(s: &mut State, im: &Image) {
    let b = &mut s.balls;
    for (p, &f) in b.position.iter_mut().zip(&b.fixity) {
        if f & CLUMP_MEMBER == 0 {
            *p += im.into_cell(*p);
        }
    }
    for c in &mut s.clumps {
        let shift = im.into_cell(c.position);
        if shift != DVec3::ZERO {
            c.position += shift;
            for &m in &c.members {
                b.position[m as usize] += shift;
            }
        }
    }
}

/// How far from its periodic cell a ball may start, in cell lengths: the faces bring it in with
/// an error of about 2·10⁻¹⁰ cell lengths (the rounding of a coordinate 10⁶ lengths out).
pub const FAR_IMAGES: f64 = 1e6;

/// Refuses a ball whose coordinate on a periodic axis lies more than [`FAR_IMAGES`] cell lengths
/// from the cell (or is not finite): bringing it in would leave it nowhere in particular.
fn check_wrappable(s: &State, im: &Image) -> Result<(), EngineError> {
    for (i, x) in s.balls.position.iter().enumerate() {
        for k in (0..3).filter(|&k| im.axes[k]) {
            let centre = im.min[k] + 0.5 * im.length[k];
            // (written so that a NaN is refused too)
            let near = (x[k] - centre).abs() <= FAR_IMAGES * im.length[k];
            if !near {
                return Err(EngineError::InvalidBall {
                    id: s.balls.id[i],
                    key: "position",
                    value: format!("[{}, {}, {}]", x.x, x.y, x.z),
                    allowed: format!(
                        "on the periodic {} axis, within {FAR_IMAGES:e} cell lengths ({:e} m) of the cell [{}, {}] m",
                        ["x", "y", "z"][k],
                        FAR_IMAGES * im.length[k],
                        im.min[k],
                        im.min[k] + im.length[k]
                    ),
                });
            }
        }
    }
    Ok(())
}

impl Simulation {
    /// Brings the balls into the periodic cell ([`wrap_balls`]); nothing without one.
    pub(crate) fn wrap_periodic(&mut self) {
        if let Some(im) = image_of(&self.state.config) {
            wrap_balls(&mut self.state, &im);
        }
    }

    /// Checks the periodic lengths against the largest ball, the detection margin and the skin
    /// ([`Periodic::check_length`]), and the walls against the faces ([`Periodic::check_walls`]);
    /// nothing without a periodic axis.
    pub(crate) fn check_periodic(&self) -> Result<(), EngineError> {
        self.check_periodic_with(self.state.config.detection_margin)
    }

    /// [`Simulation::check_periodic`] with the detection margin `margin` [m].
    pub(crate) fn check_periodic_with(&self, margin: f64) -> Result<(), EngineError> {
        let s = &self.state;
        match s.config.periodic.filter(Periodic::any) {
            Some(p) => {
                check_wrappable(s, &p.image())?;
                let rmax = s.balls.radius.iter().cloned().fold(0.0, f64::max);
                p.check_length(rmax, margin + s.skin)?;
                p.check_walls(&s.walls, rmax + margin + s.skin, s.step)
            }
            None => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_images_and_the_shift_into_the_cell() {
        let cell = Periodic {
            x: Some([1.0, 3.0]),
            y: None,
            z: Some([0.0, 1.0]),
            ..Default::default()
        };
        let im = cell.image();
        let d = im.nearest(DVec3::new(1.9, 5.0, -0.7));
        assert_eq!(d, DVec3::new(1.9 - 2.0, 5.0, -0.7 + 1.0));
        assert_eq!(
            im.nearest(DVec3::new(0.5, 0.0, 0.2)),
            DVec3::new(0.5, 0.0, 0.2)
        );
        for p in [
            DVec3::new(3.0, 9.0, 1.0),
            DVec3::new(0.99, -4.0, -2.5),
            DVec3::new(7.25, 0.0, 0.5),
        ] {
            let q = p + im.into_cell(p);
            assert!(
                (1.0..3.0).contains(&q.x) && (0.0..1.0).contains(&q.z),
                "{p} -> {q}"
            );
            assert_eq!(q.y, p.y);
        }
        // A ball inside is not moved, not even by a rounding.
        let inside = DVec3::new(2.9999999, 0.3, 0.1);
        assert_eq!(im.into_cell(inside), DVec3::ZERO);
        let bad = Periodic {
            x: Some([1.0, 1.0]),
            ..Default::default()
        };
        let e = bad.validate().unwrap_err().to_string();
        assert!(e.contains("periodic.x") && e.contains("min < max"), "{e}");
        let e = cell.check_length(0.2, 0.1).unwrap_err().to_string();
        assert!(e.contains("periodic.z") && e.contains("1.5"), "{e}");
        // A strain rate on an axis that is not periodic, or not finite.
        for rate in [[0.0, 1.0, 0.0], [f64::NAN, 0.0, 0.0]] {
            let bad = Periodic {
                strain_rate: rate,
                ..cell
            };
            let e = bad.validate().unwrap_err().to_string();
            assert!(e.contains("periodic.strain_rate"), "{e}");
        }
        assert!(Periodic {
            strain_rate: [1.0, 0.0, -2.0],
            ..cell
        }
        .validate()
        .is_ok());
    }
}
