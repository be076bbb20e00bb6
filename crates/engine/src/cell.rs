//! A deforming periodic cell (physics.md §1.6; Yade's periodic cell with a velocity gradient,
//! LAMMPS's `fix deform ... remap x`): a homogeneous stretch or compression of the whole model at
//! the strain rates ε̇ of [`crate::periodic::Periodic::strain_rate`].
//!
//! The balls' velocities are their fluctuations about the homogeneous field; the field itself is
//! applied as a map. Each step, at step (1) of the cycle, the cell grows about its centre c,
//! L_i ← L_i(1 + ε̇_i Δt), and every ball (held ones too: their velocities are
//! fluctuations held at their values) and every clump's centre with it:
//! x_i ← c_i + (x_i − c_i)(1 + ε̇_i Δt) (a clump's members by its centre's shift, so the body stays
//! rigid). The contact laws then see each pair's relative velocity with the field's share,
//! v_B − v_A + ε̇ ⊙ d (d the centre-to-centre vector of the nearest image), and a ball–wall contact
//! the ball's ε̇ ⊙ (x − c): the shear springs follow the deformation as the gaps do. Local damping
//! acts on the fluctuations alone, so it does not resist the deformation. The work the
//! deformation does on the model, −Σ_c f_B·(ε̇ ⊙ d)Δt over the contacts (f_B the force on B), is
//! booked as boundary work, and [`Simulation::cell_stress`] gives the cell's average stress.
//!
//! The map is first order in ε̇Δt and leaves out the field's inertia (the fluctuations feel no
//! m ε̇ ⊙ v force): right for the quasi-static rates of soil tests, where ε̇Δt is 10⁻⁸ to 10⁻⁵.

use crate::balls::CLUMP_MEMBER;
use crate::error::{invalid, EngineError};
use crate::shear::ShearRate;
use crate::sim::{Simulation, State};
use glam::{DMat3, DVec3};

/// The largest |ε̇_i Δt| a step accepts [-] (the map is first order in it).
pub const MAX_STRAIN_STEP: f64 = 1e-3;

/// What the contact laws of a deforming cell read: the strain rates ε̇ [1/s] and the cell's
/// centre c [m] (about which it grows).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CellRate {
    /// ε̇ on x, y, z [1/s] (0 on the axes that are not periodic).
    pub rate: DVec3,
    /// The cell's centre c [m] (0 on the axes that are not periodic).
    pub centre: DVec3,
    /// The cell's simple shear ([`crate::shear`]): the field adds γ̇ (x_j − c_j) along the flow
    /// axis i; `None`: none (or at rate 0).
    pub shear: Option<ShearRate>,
}

impl CellRate {
    /// The field's velocity gradient applied to `d` [m/s]: ε̇ ⊙ d, plus γ̇ d_j along i in a
    /// sheared cell.
    pub fn field(&self, d: DVec3) -> DVec3 {
        let mut v = self.rate * d;
        if let Some(sh) = self.shear {
            v[sh.flow] += sh.rate * d[sh.gradient];
        }
        v
    }

    /// The field's work rate on a dyad sum M = Σ f_B ⊗ d [W]: Σ_ij L_ij M_ij (L the velocity
    /// gradient).
    fn power(&self, m: &DMat3) -> f64 {
        let mut p = m.x_axis.x * self.rate.x + m.y_axis.y * self.rate.y + m.z_axis.z * self.rate.z;
        if let Some(sh) = self.shear {
            // Entry (i, j) of M is column j's row i.
            p += m.col(sh.gradient)[sh.flow] * sh.rate;
        }
        p
    }
}

/// The deformation of the model's cell, if it deforms.
pub(crate) fn cell_rate(s: &State) -> Option<CellRate> {
    let p = s.config.periodic.filter(|p| p.deforms())?;
    let mut centre = DVec3::ZERO;
    for (k, span) in [p.x, p.y, p.z].into_iter().enumerate() {
        if let Some([lo, hi]) = span {
            centre[k] = 0.5 * (lo + hi);
        }
    }
    Some(CellRate {
        rate: DVec3::from_array(p.strain_rate),
        centre,
        shear: p.shear.and_then(|sh| sh.field()),
    })
}

/// Step (1) for a deforming cell: the cell and the balls in it grow by 1 + ε̇_i Δt about the
/// centre ([`crate::cell`]); nothing for a fixed cell. Refused, naming the key, where |ε̇_i Δt|
/// exceeds [`MAX_STRAIN_STEP`].
pub(crate) fn deform(s: &mut State) -> Result<(), EngineError> {
    let start = drive_servo(s);
    let Some(cr) = cell_rate(s) else {
        s.cell_dyads = None;
        return Ok(());
    };
    // The forces the deformation starts from, for the booking of its work.
    s.cell_dyads = s
        .config
        .track_energy
        .then(|| start.unwrap_or_else(|| dyads(s, None).sum));
    let dt = s.dt;
    // A rate the servo set is its largest rate's doing: the error names that.
    let servo = s.config.periodic.and_then(|p| p.servo);
    let named = |driven: bool, own: &str, value: String| match servo.filter(|_| driven) {
        Some(sv) => (
            "simulation.periodic.servo.max_rate".to_string(),
            format!("{:e} (the servo set the rate {value})", sv.max_rate),
        ),
        None => (format!("simulation.periodic.{own}"), value),
    };
    if let Some(sh) = cr.shear.filter(|sh| (sh.rate * dt).abs() > MAX_STRAIN_STEP) {
        let driven = servo.is_some_and(|sv| sv.shear.is_some());
        let (key, value) = named(
            driven,
            "shear.rate",
            format!("{:e} with Δt = {dt:e} s", sh.rate),
        );
        return Err(invalid(
            &key,
            value,
            &format!(
                "|γ̇ Δt| at most {MAX_STRAIN_STEP:e} (it is {:e})",
                sh.rate * dt
            ),
        ));
    }
    if let Some(k) = (0..3).find(|&k| (cr.rate[k] * dt).abs() > MAX_STRAIN_STEP) {
        let driven = servo.is_some_and(|sv| sv.targets()[k].is_some());
        let value = format!("{:?} with Δt = {dt:e} s", cr.rate.to_array());
        let (key, value) = named(driven, "strain_rate", value);
        return Err(invalid(
            &key,
            value,
            &format!(
                "|ε̇ Δt| at most {MAX_STRAIN_STEP:e} on each axis ({} has {:e})",
                ["x", "y", "z"][k],
                cr.rate[k] * dt
            ),
        ));
    }
    let f = DVec3::ONE + cr.rate * dt;
    let map = |x: DVec3| {
        let mut y = cr.centre + (x - cr.centre) * f;
        if let Some(sh) = cr.shear {
            y[sh.flow] += sh.rate * dt * (x[sh.gradient] - cr.centre[sh.gradient]);
        }
        y
    };
    let p = s.config.periodic.as_mut().expect("a deforming cell");
    let before = p.image();
    for (k, span) in [&mut p.x, &mut p.y, &mut p.z].into_iter().enumerate() {
        if let Some([lo, hi]) = span.as_mut() {
            let c = cr.centre[k];
            (*lo, *hi) = (c + (*lo - c) * f[k], c + (*hi - c) * f[k]);
        }
    }
    if let Some(sh) = p.shear.as_mut() {
        // The image lattice's vector L_j e_j + δ e_i mapped as the balls are.
        let (i, j) = (sh.flow.index(), sh.gradient.index());
        let delta = sh.offset * f[i] + sh.rate * dt * before.length[j];
        s.cell_move += (delta - sh.offset).abs();
        let li = c_length(p.x, p.y, p.z, i);
        sh.offset = crate::shear::wrap_offset(delta, li);
    }
    // Through a face the image lattice moves by the change of the lengths (and of the offset):
    // the neighbour rebuild counts it ([`crate::sim`]).
    let after = p.image();
    s.cell_move += (after.length - before.length).abs().max_element();
    let b = &mut s.balls;
    for (x, &fix) in b.position.iter_mut().zip(&b.fixity) {
        if fix & CLUMP_MEMBER == 0 {
            *x = map(*x);
        }
    }
    for c in &mut s.clumps {
        let shift = map(c.position) - c.position;
        c.position += shift;
        for &m in &c.members {
            b.position[m as usize] += shift;
        }
    }
    Ok(())
}

/// The length of axis `k` of the spans `x`, `y`, `z` [m] (0 where it is not periodic).
fn c_length(x: Option<[f64; 2]>, y: Option<[f64; 2]>, z: Option<[f64; 2]>, k: usize) -> f64 {
    [x, y, z][k].map_or(0.0, |[lo, hi]| hi - lo)
}

/// The cell's servo ([`crate::periodic::CellServo`]): each axis with a target stress gets
/// ε̇_i = α(σ_ii − σ^t_i)/(K_i Δt), and a target shear stress τ^t the shear rate
/// γ̇ = α(τ^t − τ)/(G Δt) (τ = −σ_ij on the flow axis i and the gradient axis j), each clamped to
/// ± the servo's largest rate, from the contacts as the last step left them (± max where there
/// is no stiffness, towards the target). Returns the contact dyad sum it read (`None` without a
/// servo).
fn drive_servo(s: &mut State) -> Option<DMat3> {
    let p = s.config.periodic?;
    let sv = p.servo?;
    let (Some(x), Some(y), Some(z)) = (p.x, p.y, p.z) else {
        return None;
    };
    let volume = (x[1] - x[0]) * (y[1] - y[0]) * (z[1] - z[0]);
    let axes = p.shear.filter(|_| sv.shear.is_some());
    let axes = axes.map(|sh| (sh.flow.index(), sh.gradient.index()));
    let d = dyads(s, axes);
    let rate = |error: f64, stiff: f64| {
        let r = if stiff > 0.0 {
            sv.gain_factor * error / (stiff * s.dt)
        } else {
            sv.max_rate.copysign(error)
        };
        r.clamp(-sv.max_rate, sv.max_rate)
    };
    let mut rates = p.strain_rate;
    for (i, target) in sv.targets().into_iter().enumerate() {
        if let Some(target) = target {
            rates[i] = rate(d.sum.col(i)[i] / volume - target, d.k[i] / volume);
        }
    }
    let shear_rate = sv.shear.zip(axes).map(|(target, (i, j))| {
        let tau = -d.sum.col(j)[i] / volume;
        rate(target - tau, d.g / volume)
    });
    let p = s.config.periodic.as_mut().expect("a periodic cell");
    p.strain_rate = rates;
    if let (Some(r), Some(sh)) = (shear_rate, p.shear.as_mut()) {
        sh.rate = r;
    }
    Some(d.sum)
}

/// What the servo reads of the contacts ([`dyads`]).
struct Dyads {
    /// Σ_c f_B ⊗ d [N·m].
    sum: DMat3,
    /// Σ_c k_c (n_i d_i)² on each axis [N·m].
    k: DVec3,
    /// Σ_c (k_c n_i² + k_c^s (1 − n_i²)) d_j² on the shear's flow axis i and gradient axis j
    /// [N·m] (0 unless asked for).
    g: f64,
}

/// Σ_c f_B ⊗ d over the ball–ball contacts [N·m] (see [`Simulation::contact_dyad_sum`]), and
/// Σ_c k_c (n_i d_i)² on each axis [N·m], k_c the contact's normal stiffness (k_n, or the
/// secant of a Hertz contact, while it touches) plus an intact bond's k̄_n Ā; with `shear`
/// (the flow axis i and the gradient axis j) also the stiffness of σ_ij against the shear
/// strain, Σ_c (k_c n_i² + k_c^s (1 − n_i²)) d_j², k_c^s the shear stiffness (k_s or the Hertz
/// secant while it touches, plus a bond's k̄_s Ā): the affine estimate.
fn dyads(s: &State, shear: Option<(usize, usize)>) -> Dyads {
    let hertz = s.config.contact.stiffness.is_hertz();
    let bonds = s.bond_params();
    let r = &s.balls.radius;
    let image = crate::periodic::image_of(&s.config);
    let (mut sum, mut k, mut g) = (DMat3::ZERO, DVec3::ZERO, 0.0);
    for ((c, slot), q) in s.contacts.iter().zip(&s.bonds).zip(&s.coefficients) {
        let (mut f, mut kc, mut ks) = (DVec3::ZERO, 0.0, 0.0);
        if c.is_active() {
            f += c.normal * c.normal_force(q, hertz) + c.fs;
        }
        if c.gap <= 0.0 || c.is_active() {
            kc += if hertz {
                crate::law::hertz::stiffness_at(q.kn, -c.gap.min(0.0))
            } else {
                q.kn
            };
            if shear.is_some() {
                ks += q.shear_stiffness(c.gap.min(0.0), hertz);
            }
        }
        if let (true, Some(model)) = (c.is_bonded(), bonds.of(c)) {
            let b = c.bond(slot, &bonds, r);
            f += c.normal * b.fn_ + b.fs;
            kc += model.kn * b.area();
            ks += model.ks * b.area();
        }
        if kc == 0.0 && f == DVec3::ZERO {
            continue;
        }
        let (d, n) = if c.gap.is_finite() {
            (
                c.normal * (r[c.a as usize] + r[c.b as usize] + c.gap),
                c.normal,
            )
        } else {
            // A bond installed on a pair apart since the laws last looked at it: its record has
            // no gap yet (it carries nothing, but stiffens the servo's axes).
            let x = &s.balls.position;
            let d = crate::periodic::nearest_in(image.as_ref(), x[c.b as usize] - x[c.a as usize]);
            (d, d.normalize_or_zero())
        };
        sum += DMat3::from_cols(f * d.x, f * d.y, f * d.z);
        let nd = n * d;
        k += nd * nd * kc;
        if let Some((i, j)) = shear {
            let ni2 = n[i] * n[i];
            g += (kc * ni2 + ks * (1.0 - ni2)) * d[j] * d[j];
        }
    }
    Dyads { sum, k, g }
}

impl Simulation {
    /// The sum Σ_c f_B ⊗ d over the ball–ball contacts [N·m]: f_B the force of contact c on its
    /// ball B (the linear part while it overlaps and an intact bond's F̄, dashpots left out), d the
    /// centre-to-centre vector from A to B (of the nearest image in a periodic model), entry (i, j)
    /// = Σ f_i d_j. Divided by the volume it is the contacts' average stress, compression
    /// positive (Love–Weber: a compressed contact pushes B along d); [`Simulation::cell_stress`]
    /// turns it into the cell's.
    pub fn contact_dyad_sum(&self) -> DMat3 {
        dyads(&self.state, None).sum
    }

    /// The average stress σ [Pa] of a model periodic on all three axes, compression positive
    /// (the rigs' sign, physics.md §4.4): σ = (1/V) Σ_c f_B ⊗ d over the ball–ball contacts
    /// ([`Simulation::contact_dyad_sum`]), V the cell's volume. `None` unless x, y and z are all
    /// periodic (a model with walls takes its stresses from them).
    pub fn cell_stress(&self) -> Option<DMat3> {
        let p = self.state.config.periodic?;
        let (Some(x), Some(y), Some(z)) = (p.x, p.y, p.z) else {
            return None;
        };
        let volume = (x[1] - x[0]) * (y[1] - y[0]) * (z[1] - z[0]);
        Some(self.contact_dyad_sum() * (1.0 / volume))
    }

    /// Books the work the deformation of a deforming cell did on the model this step as
    /// boundary work, by the trapezoidal rule: −½(P₀ + P₁)Δt with P = Σ_c f_B·(ε̇ ⊙ d) (and
    /// γ̇ f_B,i d_j) from the contacts' forces at the step's start (before the map) and at its
    /// end; exact for linear springs in an affine deformation. Nothing for a fixed cell or
    /// without energy bookkeeping.
    pub(crate) fn book_cell_work(&mut self) {
        let s = &self.state;
        if !s.config.track_energy {
            return;
        }
        let Some(cr) = cell_rate(s) else { return };
        let end = self.contact_dyad_sum();
        let start = self.state.cell_dyads.take().unwrap_or(end);
        let work = -0.5 * (cr.power(&start) + cr.power(&end));
        self.state.energy.boundary_work += work * self.state.dt;
    }
}
