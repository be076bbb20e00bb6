//! The contacts' constants of a built model (physics.md §2.2, §1.3): friction and stiffnesses set
//! again from the balls' own values, the dashpots' coefficients, and the one shared set the step
//! reads when every contact has the same.

use crate::contacts::Coefficients;
use crate::error::EngineError;
use crate::sim::Simulation;

impl Simulation {
    /// Dashpot coefficients of every ball–ball contact from the current inertial masses (a clump
    /// member's its clump's, kept for the ball–wall dashpots), and the note of whether all
    /// contacts share one set of constants.
    pub(crate) fn update_dashpots(&mut self) {
        let s = &mut self.state;
        self.dashpot_masses = None;
        if let Some(dp) = s.config.dashpot {
            self.dashpot_masses = s.dashpot_masses(&s.balls.inertial_mass);
            let m = self
                .dashpot_masses
                .as_deref()
                .unwrap_or(&s.balls.inertial_mass);
            for (c, q) in s.contacts.iter().zip(&mut s.coefficients) {
                let (ma, mb) = (m[c.a as usize], m[c.b as usize]);
                (q.cn, q.cs) = dp.coefficients(ma * mb / (ma + mb), q.kn, q.ks);
            }
        }
        self.shared = Coefficients::shared(&s.coefficients).filter(|_| self.shared_allowed);
    }

    /// Sets the friction coefficient of every existing contact again from the balls' own
    /// coefficients ([`Balls::friction`], changed by hand since the contacts formed) and the
    /// model's: μ = the smaller of the two balls' on a ball–ball contact, and under `ball_series`
    /// the smaller of the ball's and the wall's on a ball–wall contact (new contacts take them
    /// so anyway).
    pub fn refresh_friction(&mut self) -> Result<(), EngineError> {
        self.validate_balls()?;
        let s = &mut self.state;
        let (model, mu) = (s.config.contact.friction, &s.balls.friction);
        for (c, q) in s.contacts.iter().zip(&mut s.coefficients) {
            q.mu = crate::balls::contact_friction(model, mu[c.a as usize], mu[c.b as usize]);
        }
        if let crate::law::linear::StiffnessConvention::BallSeries { .. } =
            s.config.contact.stiffness
        {
            for c in &mut s.wall_contacts {
                let wall = s.walls[c.wall as usize].friction;
                c.mu = wall.min(crate::balls::ball_friction(model, mu[c.ball as usize]));
            }
        }
        self.update_dashpots();
        Ok(())
    }

    /// Sets the stiffnesses k_n, k_s of every existing contact again from the convention and the
    /// balls' own stiffnesses or moduli ([`Balls::kn`], [`Balls::ks`], [`Balls::emod`], changed
    /// by hand since the contacts formed; new contacts take them so anyway), then the dashpots
    /// and the timestep: an automatic one follows the new stiffnesses, a fixed one must stay below
    /// the critical one.
    ///
    /// The normal force follows at once (F_n = k_nU); the shear force keeps its value and grows
    /// from there at the new k_s. A loaded contact's strain energy changes with its stiffness,
    /// and the energy balance's residual shows that change.
    pub fn refresh_stiffness(&mut self) -> Result<(), EngineError> {
        self.validate_balls()?;
        let s = &mut self.state;
        let model = s.config.contact.stiffness;
        for (c, q) in s.contacts.iter().zip(&mut s.coefficients) {
            let (a, b) = (
                s.balls.stiffness(c.a as usize),
                s.balls.stiffness(c.b as usize),
            );
            (q.kn, q.ks) = model.ball_ball(a, b);
        }
        for c in &mut s.wall_contacts {
            let w = &s.walls[c.wall as usize];
            let ball = s.balls.stiffness(c.ball as usize);
            (c.kn, c.ks) = model.ball_wall(ball, w.kn, w.ks, w.modulus_stiffness);
        }
        self.update_dashpots();
        self.choose_timestep(true)
    }

    pub(crate) fn validate_balls(&self) -> Result<(), EngineError> {
        let s = &self.state;
        crate::validate::validate_balls(&s.balls, &s.config.contact.stiffness)
    }

    /// Lets the step read one shared set of contact constants when every ball–ball contact has the
    /// same (`true`, the default), or makes it read each contact's own from the arena (`false`).
    /// Results are bit-identical either way; the switch exists to show that.
    pub fn set_shared_coefficients(&mut self, allowed: bool) {
        self.shared_allowed = allowed;
        self.update_dashpots();
    }

    /// True when the step reads one shared set of contact constants.
    pub fn uses_shared_coefficients(&self) -> bool {
        self.shared.is_some()
    }
}
