//! Critical timestep and density scaling (physics.md §1.4).

use crate::balls::FIX_TRANSLATION;
use crate::contacts::ACTIVE;
use crate::law::hertz;
use crate::law::rolling::{effective_radius, rolling_stiffness};
use crate::sim::State;
use glam::{DMat3, DVec3};

/// How the timestep judges a contact: the stiffnesses it counts and those its dashpot is
/// judged on.
#[derive(Debug, Clone, Copy)]
struct Judged {
    /// Normal stiffness counted [N/m]: the contact's k_n, or a Hertz contact's tangent
    /// (3/2)h_n √U.
    kn: f64,
    /// Shear stiffness counted [N/m]: k_s, or h_s √U.
    ks: f64,
    /// Normal stiffness the dashpot is judged on [N/m]: k_n, or the secant h_n √U.
    kn_secant: f64,
    /// Factor of the contact's dashpot coefficients [-]: 1, or U^{1/4}.
    damp: f64,
}

/// How the timestep judges a contact of constants `kn`, `ks` at the gap `gap` [m]: as they are,
/// or with `hertz` at the overlap U of [`hertz::judged_overlap`] from the contact's R̃ `r_tilde`
/// [m] and its `impact` m* v² [J] (twice the kinetic energy of its approach).
fn judged(kn: f64, ks: f64, r_tilde: f64, gap: f64, impact: f64, hertz: bool) -> Judged {
    if hertz {
        let u = hertz::judged_overlap(kn, r_tilde, -gap, impact);
        Judged {
            kn: hertz::tangent_normal(kn, u),
            ks: hertz::stiffness_at(ks, u),
            kn_secant: hertz::stiffness_at(kn, u),
            damp: u.sqrt().sqrt(),
        }
    } else {
        Judged {
            kn,
            ks,
            kn_secant: kn,
            damp: 1.0,
        }
    }
}

/// Translational and rotational effective stiffnesses K_tran, K_rot of every ball, such that
/// √(m/K_tran) and √(I/K_rot) are its critical timesteps (physics.md §1.4, recommended rule; K_rot
/// with the rolling springs k_s R̄² where the model has them). Contacts count when overlapping or
/// bonded. A ball without any such contact is given one hypothetical contact with a ball like
/// itself (or the stiffest wall), so that it stays stable when it first touches. With dashpots,
/// the sums are raised so that the timestep also bounds the damping ([`damped_timestep`]).
pub fn stiffness_sums(s: &State) -> (Vec<f64>, Vec<f64>) {
    let b = &s.balls;
    let (kt, kr, _) = stiffness_sums_for(s, &b.inertial_mass, &b.inertial_inertia);
    (kt, kr)
}

/// Where the contacts of each clump member push ([`crate::clump::critical`]): over its counted
/// contacts of translational stiffness t (k_n + k_s, bond included) and unit direction n from
/// its centre to the contact, Σt n [N/m] and Σt n nᵀ [N/m], scaled as K_tran is for dashpots;
/// a member without contacts, judged on a hypothetical one, has no directions (`undirected`).
#[derive(Debug, Clone, Default)]
pub struct Directions {
    /// Σ t n of each ball [N/m] (members only; zero for the other balls).
    pub first: Vec<DVec3>,
    /// Σ t n nᵀ of each ball [N/m].
    pub second: Vec<DMat3>,
    /// Whether the ball's K_tran comes from a hypothetical contact of unknown direction.
    pub undirected: Vec<bool>,
}

impl Directions {
    fn new(n: usize) -> Self {
        Self {
            first: vec![DVec3::ZERO; n],
            second: vec![DMat3::ZERO; n],
            undirected: vec![false; n],
        }
    }

    fn add(&mut self, i: usize, t: f64, n: DVec3) {
        self.first[i] += t * n;
        self.second[i] += crate::clump::outer(n, n) * t;
    }
}

/// [`stiffness_sums`] with the dashpots judged on the masses `mass` [kg] and moments of inertia
/// `inertia` [kg·m²].
fn stiffness_sums_for(
    s: &State,
    mass: &[f64],
    inertia: &[f64],
) -> (Vec<f64>, Vec<f64>, Option<Directions>) {
    // A clump member's dashpots act on its clump's mass M (and its impacts carry it); its moment
    // of inertia is judged as raised by M/m, so that its rotation sees the damping ratio it had.
    let own = s.dashpot_masses(mass);
    let raised: Option<Vec<f64>> = own.as_ref().map(|m_c| {
        let pairs = inertia.iter().zip(m_c.iter().zip(mass));
        pairs.map(|(i, (m_c, m))| i * (m_c / m)).collect()
    });
    let mass = own.as_deref().unwrap_or(mass);
    let inertia = raised.as_deref().unwrap_or(inertia);
    let n = s.balls.len();
    let mut dirs = (!s.clumps.is_empty()).then(|| Directions::new(n));
    let x = &s.balls.position;
    let mut kt = vec![0.0; n];
    let mut kr = vec![0.0; n];
    // The dashpots' coefficients, summed as the stiffnesses are [N·s/m], [N·m·s].
    let dashpot = s.config.dashpot;
    let mut ct = vec![0.0; if dashpot.is_some() { n } else { 0 }];
    let mut cr = ct.clone();
    let bonds = s.bond_params();
    let rolling = s.config.rolling.is_some();
    let is_hertz = s.config.contact.stiffness.is_hertz();
    let (radius, v) = (&s.balls.radius, &s.balls.velocity);
    // A Hertz contact's m* v² at its relative speed (a free ball's: against a like ball coming
    // at its speed, on its whole mass: a bound for walls too).
    let impact = |m: f64, dv: DVec3| {
        if is_hertz {
            m * dv.length_squared()
        } else {
            0.0
        }
    };
    for ((c, b), q) in s.contacts.iter().zip(&s.bonds).zip(&s.coefficients) {
        let bonded = c.is_bonded();
        // Overlapping pairs count even before their first force update.
        if c.flags & ACTIVE == 0 && c.gap > 0.0 && !bonded {
            continue;
        }
        let (ia, ib) = (c.a as usize, c.b as usize);
        let (ra, rb) = (radius[ia], radius[ib]);
        let r_tilde = hertz::effective_radius(ra, rb);
        let m_star = mass[ia] * mass[ib] / (mass[ia] + mass[ib]);
        let hit = impact(m_star, v[ib] - v[ia]);
        let Judged { kn, ks, damp, .. } = judged(q.kn, q.ks, r_tilde, c.gap, hit, is_hertz);
        let (mut t, mut ks_tot, mut rot) = (kn + ks, ks, 0.0);
        if let (true, Some(m)) = (bonded, bonds.of(c)) {
            let b = c.bond(b, &bonds, &s.balls.radius);
            let a = b.area();
            let i = b.inertia();
            t += (m.kn + m.ks) * a;
            ks_tot += m.ks * a;
            rot += m.kn * i + m.ks * 2.0 * i;
        }
        // The rolling spring k_s R̄² (while the pair overlaps).
        if rolling && (c.flags & ACTIVE != 0 || c.gap <= 0.0) {
            rot += rolling_stiffness(ks, effective_radius(ra, rb));
        }
        let (cn, cs) = (q.cn * damp, q.cs * damp);
        if let Some(d) = dirs.as_mut() {
            let n = (x[ib] - x[ia]).normalize_or_zero();
            d.add(ia, t, n);
            d.add(ib, t, -n);
        }
        for (idx, r) in [(c.a as usize, ra), (c.b as usize, rb)] {
            kt[idx] += t;
            kr[idx] += rot + ks_tot * r * r;
            if dashpot.is_some() {
                ct[idx] += cn + cs;
                cr[idx] += cs * r * r;
            }
        }
    }
    for c in &s.wall_contacts {
        if c.flags & ACTIVE != 0 || c.gap <= 0.0 {
            let i = c.ball as usize;
            let r = s.balls.radius[i];
            let hit = impact(mass[i], v[i] - s.walls[c.wall as usize].velocity);
            let j = judged(c.kn, c.ks, r, c.gap, hit, is_hertz);
            let (kn, ks) = (j.kn, j.ks);
            kt[i] += kn + ks;
            if let Some(d) = dirs.as_mut() {
                d.add(i, kn + ks, c.normal);
            }
            kr[i] += ks * r * r;
            if s.walls[c.wall as usize].rolling_friction > 0.0 {
                kr[i] += rolling_stiffness(ks, r);
            }
            if let Some(dp) = &dashpot {
                // On the ball's mass (against a wall with mass the contact's is less), on the
                // secant stiffnesses of a Hertz contact.
                let (cn, cs) = dp.coefficients(mass[i], j.kn_secant, j.ks);
                ct[i] += cn + cs;
                cr[i] += cs * r * r;
            }
        }
    }
    // The stiffest wall for a ball of radius r [m] (k_n + k_s [N/m]).
    let model = &s.config.contact.stiffness;
    let wall_k = |i: usize| {
        let k = s.walls.iter().map(|w| {
            let ball = s.balls.stiffness(i);
            let (kn, ks) = model.ball_wall(ball, w.kn, w.ks, w.modulus_stiffness);
            let hit = impact(mass[i], v[i] * 2.0);
            let j = judged(kn, ks, ball.radius, f64::INFINITY, hit, is_hertz);
            j.kn + j.ks
        });
        k.fold(0.0, f64::max)
    };
    let ratio = dashpot.map_or(0.0, |d| d.normal_ratio.max(d.shear_ratio));
    for i in 0..n {
        if kt[i] == 0.0 {
            let r = s.balls.radius[i];
            let ball = s.balls.stiffness(i);
            let (kn, ks) = model.ball_ball(ball, ball);
            let hit = impact(mass[i], v[i] * 2.0);
            let j = judged(kn, ks, r, f64::INFINITY, hit, is_hertz);
            let k = (j.kn + j.ks).max(wall_k(i));
            kt[i] = k;
            if let Some(d) = dirs.as_mut() {
                d.undirected[i] = true;
            }
            kr[i] = k * r * r;
            if rolling {
                // The hypothetical contact's rolling spring, R̄ = r/2 (a bound: k ≥ k_s).
                kr[i] += k * 0.25 * r * r;
            }
            if dashpot.is_some() {
                // c_n + c_s ≤ 2β√(2 m_c (k_n + k_s)), m_c ≤ m.
                let c = 2.0 * ratio * (2.0 * mass[i] * k).sqrt();
                ct[i] = c;
                cr[i] = c * r * r;
            }
        }
    }
    if dashpot.is_some() {
        let a = s.config.local_damping;
        for i in 0..n {
            let raw = kt[i];
            kt[i] = effective_stiffness(mass[i], kt[i], ct[i], a);
            kr[i] = effective_stiffness(inertia[i], kr[i], cr[i], a);
            if let Some(d) = dirs.as_mut().filter(|_| raw > 0.0) {
                let f = kt[i] / raw;
                d.first[i] *= f;
                d.second[i] *= f;
            }
        }
    }
    (kt, kr, dirs)
}

/// The critical timestep of a body of mass (or moment of inertia) `m` on springs of summed
/// stiffness `k` and dashpots of summed coefficient `c`, under local damping `alpha` [s].
///
/// The recommended rule √(m/k) (physics.md §1.4) does not bound the dashpots. PFC's rule, which
/// divides each contact's stiffness by (√(1+β²) − β)² for its own damping ratio β, lets a ball's
/// many contacts add up to more damping than the step can follow, and local damping, which
/// raises the forces that oppose the motion by (1 + α), makes it worse: a settling pack with
/// restitution 0.2 and α = 0.7 gained energy without bound at 0.48 of PFC's timestep. So the
/// timestep is the smaller of √(m/k) and the explicit scheme's limit for a damped oscillator,
/// 4/(√(4ω² + λ²) + λ), ω² and λ the largest eigenvalues of K/m and C/m, bounded by
/// ω² ≤ 2(1 + α)k/m and λ ≤ 2(1 + α)c/m (a row of the stiffness or damping matrix, the
/// neighbours' entries included, sums to at most twice the ball's own sum):
/// Δt = min(√(m/k), 2/(√(2a k/m + (a c/m)²) + a c/m)), a = 1 + α. Without dashpots it is √(m/k).
pub fn damped_timestep(m: f64, k: f64, c: f64, alpha: f64) -> f64 {
    let plain = (m / k).sqrt();
    if c.is_nan() || c <= 0.0 {
        return plain;
    }
    let a = 1.0 + alpha;
    let (w2, l) = (2.0 * a * k / m, a * c / m);
    plain.min(2.0 / ((w2 + l * l).sqrt() + l))
}

/// The stiffness k' for which √(m/k') is [`damped_timestep`] [N/m or N·m/rad].
fn effective_stiffness(m: f64, k: f64, c: f64, alpha: f64) -> f64 {
    if !(c > 0.0 && k > 0.0 && m > 0.0) {
        return k;
    }
    let t = damped_timestep(m, k, c, alpha);
    m / (t * t)
}

/// Critical timestep min_i min(√(m_i/K_tran,i), √(I_i/K_rot,i)) [s] over the balls that are free to
/// move, and the index of the limiting ball. Infinite when nothing constrains it.
pub fn critical(s: &State) -> (f64, Option<usize>) {
    let b = &s.balls;
    let (kt, kr, dirs) = stiffness_sums_for(s, &b.inertial_mass, &b.inertial_inertia);
    let mut best = (f64::INFINITY, None);
    for i in 0..b.len() {
        let fixed = FIX_TRANSLATION | crate::balls::FIX_ROTATION;
        if b.fixity[i] & fixed == fixed || b.fixity[i] & crate::balls::CLUMP_MEMBER != 0 {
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
    let dirs = dirs.unwrap_or_default();
    let clumps = crate::clump::critical(&s.clumps, b, (&kt, &kr), &dirs);
    if clumps.0 < best.0 {
        best = clumps;
    }
    best
}

/// Critical timestep of the walls with mass [s]: [`damped_timestep`] of the wall's mass m_w on
/// K_w, the summed k_n + k_s of the touching contacts of the wall (of all the walls of a body of
/// several), or, touching none, of the stiffest contact a ball could make with it, and on these
/// contacts' dashpots (no local damping acts on a wall); with a spin axis also that of its moment
/// of inertia I_w on Σ(k_n + k_s)d², d = |x − pivot| + R of each touching ball (the farthest
/// point of the wall, touching none); and the index of the limiting wall (a body's first);
/// infinite without walls with mass. Density scaling leaves a wall's mass as given.
pub fn wall_critical(s: &State) -> (f64, Option<usize>) {
    let mut best = (f64::INFINITY, None);
    let model = &s.config.contact.stiffness;
    let is_hertz = model.is_hertz();
    let dashpot = s.config.dashpot;
    let ratio = dashpot.map_or(0.0, |d| d.normal_ratio.max(d.shear_ratio));
    let own = s.dashpot_masses(&s.balls.inertial_mass);
    let masses = own.as_deref().unwrap_or(&s.balls.inertial_mass);
    for r in crate::sim_walls::bodies(&s.walls) {
        let (j, w) = (r.start, &s.walls[r.start]);
        let Some(body) = &w.body else { continue };
        let spins = body.spin_axis.is_some();
        // Translation's k and c, rotation's Σk d² and Σc d².
        let (mut k, mut c, mut kr, mut cr) = (0.0, 0.0, 0.0, 0.0);
        let touching = s
            .wall_contacts
            .iter()
            .filter(|c| r.contains(&(c.wall as usize)) && (c.flags & ACTIVE != 0 || c.gap <= 0.0));
        for wc in touching {
            let b = wc.ball as usize;
            let rb = s.balls.radius[b];
            let mb = masses[b];
            let mc = mb * body.mass / (mb + body.mass);
            let dv = s.balls.velocity[b] - w.velocity;
            let hit = if is_hertz {
                mc * dv.length_squared()
            } else {
                0.0
            };
            let j = judged(wc.kn, wc.ks, rb, wc.gap, hit, is_hertz);
            let (mut ck, mut cc) = (j.kn + j.ks, 0.0);
            if let Some(dp) = &dashpot {
                let (cn, cs) = dp.coefficients(mc, j.kn_secant, j.ks);
                cc = cn + cs;
            }
            (k, c) = (k + ck, c + cc);
            if spins {
                let d = (s.balls.position[b] - w.pivot).length() + s.balls.radius[b];
                ck *= d * d;
                cc *= d * d;
                (kr, cr) = (kr + ck, cr + cc);
            }
        }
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
                        let ball = s.balls.stiffness(i);
                        let (kn, ks) = model.ball_wall(ball, set.0, set.1, set.2);
                        let v = s.balls.velocity[i] * 2.0;
                        let hit = if is_hertz {
                            s.balls.inertial_mass[i] * v.length_squared()
                        } else {
                            0.0
                        };
                        let j = judged(kn, ks, ball.radius, f64::INFINITY, hit, is_hertz);
                        j.kn + j.ks
                    })
                    .fold(k, f64::max);
            }
            // c_n + c_s ≤ 2β√(2 m_c (k_n + k_s)), m_c ≤ m_w.
            c = 2.0 * ratio * (2.0 * body.mass * k).sqrt();
            if spins {
                let far = s.walls[r.clone()]
                    .iter()
                    .map(|m| m.shape.farthest_from(m.pivot).unwrap_or(m.reach))
                    .fold(0.0, f64::max);
                (kr, cr) = (k * far * far, c * far * far);
            }
        }
        let mut t = f64::INFINITY;
        if k > 0.0 && body.freedom != crate::wall_body::Freedom::None {
            t = damped_timestep(body.mass, k, c, 0.0);
        }
        if kr > 0.0 {
            t = t.min(damped_timestep(body.moment_of_inertia, kr, cr, 0.0));
        }
        if t < best.0 {
            best = (t, Some(j));
        }
    }
    best
}

/// Density scaling: raises each ball's inertial mass and inertia so that its own critical timestep is
/// at least `dt_target` [s]; gravitational mass stays unchanged.
pub fn scale_density(s: &mut State, dt_target: f64) {
    // Dashpots judged on the unscaled masses: a heavier ball is damped less, so this errs safe.
    let (kt, kr, dirs) = stiffness_sums_for(s, &s.balls.mass, &s.balls.inertia);
    let dirs = dirs.unwrap_or_default();
    let b = &mut s.balls;
    let d2 = dt_target * dt_target;
    for i in 0..b.len() {
        b.inertial_mass[i] = b.mass[i].max(kt[i] * d2);
        b.inertial_inertia[i] = b.inertia[i].max(kr[i] * d2);
    }
    for c in &mut s.clumps {
        crate::clump::scale_clump(c, &s.balls, (&kt, &kr), &dirs, dt_target);
    }
}
