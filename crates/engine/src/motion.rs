//! Steps (4) and (5) of the cycle: sum the contact forces on each ball, add gravity and applied
//! forces, apply local damping, and integrate with the central-difference scheme (physics.md §1.1–1.2).

use crate::balls::{Balls, FIX_ROTATION, FIX_TRANSLATION};
use crate::blocks::{Blocks, CrossForce};
use crate::config::EngineConfig;
use crate::law::damping::local_damping;
use glam::DVec3;
use rayon::prelude::*;

/// What one integration pass reports.
#[derive(Debug, Default, Clone, Copy)]
pub struct MotionReport {
    /// Kinetic energy at the step's integer time, ½m((v⁻ + v⁺)/2)² + rotation [J].
    pub kinetic: f64,
    /// Energy removed by local damping this step [J].
    pub damping: f64,
    /// Work of gravity and applied forces this step [J].
    pub body_work: f64,
    /// Work of the agents that hold fixed balls at their velocity this step [J].
    pub boundary_work: f64,
    /// Largest displacement of a ball since the last neighbour rebuild [m].
    pub max_displacement: f64,
    /// Lowest index of a ball whose new state is not finite.
    pub bad_ball: Option<usize>,
}

impl MotionReport {
    fn add(mut self, o: MotionReport) -> MotionReport {
        self.kinetic += o.kinetic;
        self.damping += o.damping;
        self.body_work += o.body_work;
        self.boundary_work += o.boundary_work;
        self.max_displacement = self.max_displacement.max(o.max_displacement);
        self.bad_ball = match (self.bad_ball, o.bad_ball) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        };
        self
    }
}

/// Completes each ball's force sum with its cross contributions (see [`crate::blocks`]) and moves
/// every ball one step. `balls.force`/`balls.moment` hold the block sums on entry and the full contact
/// sums on return. Partial energy sums are taken over the blocks and added in block order,
/// so the result does not depend on the number of threads.
pub fn integrate(
    balls: &mut Balls,
    cross: &[CrossForce],
    blocks: &Blocks,
    reference: &[DVec3],
    cfg: &EngineConfig,
    dt: f64,
) -> MotionReport {
    let alpha = cfg.local_damping;
    let g = cfg.gravity;
    let energy = cfg.track_energy;
    let chunk = blocks.size;
    let Balls {
        position,
        velocity,
        angular_velocity,
        force,
        moment,
        mass,
        inertial_mass,
        inertial_inertia,
        fixity,
        applied_force,
        ..
    } = balls;
    let (mass, im, ii, fixity, applied) = (
        &*mass,
        &*inertial_mass,
        &*inertial_inertia,
        &*fixity,
        &*applied_force,
    );
    let parts: Vec<MotionReport> = position
        .par_chunks_mut(chunk)
        .zip(velocity.par_chunks_mut(chunk))
        .zip(angular_velocity.par_chunks_mut(chunk))
        .zip(force.par_chunks_mut(chunk))
        .zip(moment.par_chunks_mut(chunk))
        .enumerate()
        .map(|(ch, ((((xs, vs), ws), fs), ms))| {
            let mut rep = MotionReport::default();
            let mut dmax2: f64 = 0.0;
            for k in 0..xs.len() {
                let i = ch * chunk + k;
                // (4) Sum of contact forces and moments: the block's own sum, then the cross
                // contributions in ascending contact order.
                let mut f = fs[k];
                let mut m = ms[k];
                let (s0, s1) = (blocks.cross_b_start[i], blocks.cross_b_start[i + 1]);
                for &slot in &blocks.cross_list[s0 as usize..s1 as usize] {
                    let c = &cross[slot as usize];
                    f += c.force;
                    m += c.torque;
                }
                fs[k] = f;
                ms[k] = m;
                let body = mass[i] * g + applied[i];
                let ftot = f + body;
                let v0 = vs[k];
                let w0 = ws[k];
                // (5) Law of motion.
                let (v1, fw) = if fixity[i] & FIX_TRANSLATION != 0 {
                    if energy {
                        rep.boundary_work -= ftot.dot(v0) * dt;
                    }
                    (v0, DVec3::ZERO)
                } else {
                    let fd = local_damping(ftot, v0, alpha);
                    let v1 = v0 + fd * (dt / im[i]);
                    (v1, fd - ftot)
                };
                let (w1, mw) = if fixity[i] & FIX_ROTATION != 0 {
                    if energy {
                        rep.boundary_work -= m.dot(w0) * dt;
                    }
                    (w0, DVec3::ZERO)
                } else {
                    let md = local_damping(m, w0, alpha);
                    let w1 = w0 + md * (dt / ii[i]);
                    (w1, md - m)
                };
                let x1 = xs[k] + v1 * dt;
                if !(v1.is_finite() && w1.is_finite() && x1.is_finite()) && rep.bad_ball.is_none() {
                    rep.bad_ball = Some(i);
                }
                if energy {
                    let vm = 0.5 * (v0 + v1);
                    let wm = 0.5 * (w0 + w1);
                    rep.kinetic +=
                        0.5 * im[i] * vm.length_squared() + 0.5 * ii[i] * wm.length_squared();
                    rep.damping -= (fw.dot(vm) + mw.dot(wm)) * dt;
                    rep.body_work += body.dot(vm) * dt;
                }
                vs[k] = v1;
                ws[k] = w1;
                xs[k] = x1;
                dmax2 = dmax2.max(x1.distance_squared(reference[i]));
            }
            rep.max_displacement = dmax2.sqrt();
            rep
        })
        .collect();
    parts
        .into_iter()
        .fold(MotionReport::default(), MotionReport::add)
}
