//! Critical timestep and density scaling (physics.md §1.4).

use crate::balls::FIX_TRANSLATION;
use crate::contacts::ACTIVE;
use crate::law::rolling::{effective_radius, rolling_stiffness};
use crate::sim::State;

/// Translational and rotational stiffness sums K_tran, K_rot of every ball (physics.md §1.4,
/// recommended rule; K_rot with the rolling springs k_s R̄² where the model has them). Contacts count when overlapping or bonded. A ball without any such contact is
/// given one hypothetical contact with a ball like itself (or the stiffest wall), so that it stays stable
/// when it first touches.
pub fn stiffness_sums(s: &State) -> (Vec<f64>, Vec<f64>) {
    let n = s.balls.len();
    let mut kt = vec![0.0; n];
    let mut kr = vec![0.0; n];
    let bonds = s.bond_params();
    let rolling = s.config.rolling.is_some();
    let dash = dashpot_factor(s);
    for ((c, b), q) in s.contacts.iter().zip(&s.bonds).zip(&s.coefficients) {
        let bonded = c.is_bonded();
        // Overlapping pairs count even before their first force update.
        if c.flags & ACTIVE == 0 && c.gap > 0.0 && !bonded {
            continue;
        }
        let (mut t, mut ks_tot, mut rot) = ((q.kn + q.ks) * dash, q.ks * dash, 0.0);
        if let (true, Some(m)) = (bonded, bonds.of(c)) {
            let b = c.bond(b, &bonds, &s.balls.radius);
            let a = b.area();
            let i = b.inertia();
            t += (m.kn + m.ks) * a;
            ks_tot += m.ks * a;
            rot += m.kn * i + m.ks * 2.0 * i;
        }
        let (ra, rb) = (s.balls.radius[c.a as usize], s.balls.radius[c.b as usize]);
        // The rolling spring k_s R̄² (while the pair overlaps).
        if rolling && (c.flags & ACTIVE != 0 || c.gap <= 0.0) {
            rot += rolling_stiffness(q.ks, effective_radius(ra, rb));
        }
        for (idx, r) in [(c.a as usize, ra), (c.b as usize, rb)] {
            kt[idx] += t;
            kr[idx] += rot + ks_tot * r * r;
        }
    }
    for c in &s.wall_contacts {
        if c.flags & ACTIVE != 0 || c.gap <= 0.0 {
            let r = s.balls.radius[c.ball as usize];
            kt[c.ball as usize] += (c.kn + c.ks) * dash;
            kr[c.ball as usize] += c.ks * dash * r * r;
            if s.walls[c.wall as usize].rolling_friction > 0.0 {
                kr[c.ball as usize] += rolling_stiffness(c.ks, r);
            }
        }
    }
    // The stiffest wall for a ball of radius r [m] (k_n + k_s [N/m]).
    let model = &s.config.contact.stiffness;
    let wall_k = |i: usize| {
        let k = s.walls.iter().map(|w| {
            let ball = s.balls.stiffness(i);
            let (kn, ks) = model.ball_wall(ball, w.kn, w.ks, w.modulus_stiffness);
            kn + ks
        });
        k.fold(0.0, f64::max)
    };
    for i in 0..n {
        if kt[i] == 0.0 {
            let r = s.balls.radius[i];
            let ball = s.balls.stiffness(i);
            let (kn, ks) = model.ball_ball(ball, ball);
            let k = ((kn + ks).max(wall_k(i))) * dash;
            kt[i] = k;
            kr[i] = k * r * r;
            if rolling {
                // The hypothetical contact's rolling spring, R̄ = r/2 (a bound: k ≥ k_s).
                kr[i] += k * 0.25 * r * r;
            }
        }
    }
    (kt, kr)
}

/// The factor on the stiffnesses that stands for the dashpots in the critical timestep:
/// 1/(√(1 + β²) − β)², β the larger damping ratio (1 without dashpots) [-].
fn dashpot_factor(s: &State) -> f64 {
    s.config
        .dashpot
        .map(|d| {
            let b = d.normal_ratio.max(d.shear_ratio);
            let f = (1.0 + b * b).sqrt() - b;
            1.0 / (f * f)
        })
        .unwrap_or(1.0)
}

/// Critical timestep min_i min(√(m_i/K_tran,i), √(I_i/K_rot,i)) [s] over the balls that are free to
/// move, and the index of the limiting ball. Infinite when nothing constrains it.
pub fn critical(s: &State) -> (f64, Option<usize>) {
    let (kt, kr) = stiffness_sums(s);
    let b = &s.balls;
    let mut best = (f64::INFINITY, None);
    for i in 0..b.len() {
        if b.fixity[i] & FIX_TRANSLATION != 0 && b.fixity[i] & crate::balls::FIX_ROTATION != 0 {
            continue;
        }
        let mut t = f64::INFINITY;
        if b.fixity[i] & FIX_TRANSLATION == 0 && kt[i] > 0.0 {
            t = t.min((b.inertial_mass[i] / kt[i]).sqrt());
        }
        if b.fixity[i] & crate::balls::FIX_ROTATION == 0 && kr[i] > 0.0 {
            t = t.min((b.inertial_inertia[i] / kr[i]).sqrt());
        }
        if t < best.0 {
            best = (t, Some(i));
        }
    }
    best
}

/// Critical timestep √(m_w/K_w) of the walls with mass [s], K_w the summed k_n + k_s of the
/// touching contacts of the wall (of all the walls of a body of several), or, touching none, of
/// the stiffest contact a ball could make with it; and the index of the limiting wall (a body's
/// first); infinite without walls with mass. Density scaling leaves a wall's mass as given.
pub fn wall_critical(s: &State) -> (f64, Option<usize>) {
    let mut best = (f64::INFINITY, None);
    let model = &s.config.contact.stiffness;
    let dash = dashpot_factor(s);
    for r in crate::sim_walls::bodies(&s.walls) {
        let (j, w) = (r.start, &s.walls[r.start]);
        let Some(body) = &w.body else { continue };
        let mut k: f64 = s
            .wall_contacts
            .iter()
            .filter(|c| r.contains(&(c.wall as usize)) && (c.flags & ACTIVE != 0 || c.gap <= 0.0))
            .map(|c| c.kn + c.ks)
            .sum();
        if k == 0.0 {
            // Each of the body's sets of wall stiffnesses once (a mesh's facets share one).
            let mut seen: Option<(f64, f64, bool)> = None;
            for w in &s.walls[r.clone()] {
                let set = (w.kn, w.ks, w.modulus_stiffness);
                if seen == Some(set) {
                    continue;
                }
                seen = Some(set);
                k = (0..s.balls.len())
                    .map(|i| {
                        let (kn, ks) = model.ball_wall(s.balls.stiffness(i), set.0, set.1, set.2);
                        kn + ks
                    })
                    .fold(k, f64::max);
            }
        }
        if k > 0.0 {
            let t = (body.mass / (k * dash)).sqrt();
            if t < best.0 {
                best = (t, Some(j));
            }
        }
    }
    best
}

/// Density scaling: raises each ball's inertial mass and inertia so that its own critical timestep is
/// at least `dt_target` [s]; gravitational mass stays unchanged.
pub fn scale_density(s: &mut State, dt_target: f64) {
    let (kt, kr) = stiffness_sums(s);
    let b = &mut s.balls;
    let d2 = dt_target * dt_target;
    for i in 0..b.len() {
        b.inertial_mass[i] = b.mass[i].max(kt[i] * d2);
        b.inertial_inertia[i] = b.inertia[i].max(kr[i] * d2);
    }
}
