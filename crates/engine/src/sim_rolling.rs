//! The rolling springs of a model as its rolling resistance comes and goes
//! ([`crate::law::rolling`]): the arena beside the ball–ball contacts fitted to the model, and the
//! springs of the walls without rolling friction dropped. A dropped spring's strain energy is
//! booked as rolling slip (dissipated), so the energy balance holds across the change.

use crate::law::rolling::RollingSpring;
use crate::law::rolling::{effective_radius, rolling_stiffness, rolling_strain_energy};
use crate::sim::State;
use glam::DVec3;

/// Gives every ball–ball contact a rolling spring when the model has rolling resistance (a model
/// that just gained it starts them unloaded) and drops them when it has none.
pub(crate) fn fit_rolling(s: &mut State) {
    if s.config.rolling.is_some() {
        if s.rolling.len() != s.contacts.len() {
            s.rolling.resize(s.contacts.len(), RollingSpring::default());
        }
    } else if !s.rolling.is_empty() {
        let r = &s.balls.radius;
        let hertz = s.config.contact.stiffness.is_hertz();
        let springs = s.contacts.iter().zip(&s.coefficients).zip(&s.rolling);
        for ((c, q), spring) in springs {
            let ks = q.shear_stiffness(c.gap, hertz);
            let kr = rolling_stiffness(ks, effective_radius(r[c.a as usize], r[c.b as usize]));
            s.retired_rolling += spring.slip_energy + rolling_strain_energy(spring.moment, kr);
        }
        s.rolling = Vec::new();
    }
}

/// Unloads the rolling springs of the contacts with walls that have no rolling friction (left
/// loaded when a wall's `rolling_friction` was set to 0), their strain booked as rolling slip.
pub(crate) fn release_wall_rolling(s: &mut State) {
    if s.walls.iter().all(|w| w.rolling_friction > 0.0) {
        return;
    }
    let r = &s.balls.radius;
    let hertz = s.config.contact.stiffness.is_hertz();
    for c in &mut s.wall_contacts {
        if c.rolling != DVec3::ZERO && s.walls[c.wall as usize].rolling_friction <= 0.0 {
            c.rolling_slip += c.rolling_energy(r[c.ball as usize], hertz);
            c.rolling = DVec3::ZERO;
        }
    }
}
