//! Installing parallel bonds (physics.md §5.3) and giving bonds parameters of their own.
//!
//! Every bond has the model's parameters ([`crate::config::EngineConfig::bond`]) unless it was
//! given its own: PFC's `contact property ... range`, a layer of a soil bin with stronger bonds,
//! or strengths scattered from bond to bond. Those live in one table,
//! [`State::bond_models`], which each such contact names ([`BallContact::bond_model`]); while
//! the table is empty the step reads no contact's entry.

use crate::contacts::{BallContact, BondModels, HAS_BOND, INTACT, MODEL_BOND};
use crate::error::{invalid, EngineError};
use crate::law::bond::{BondModel, BondSlot};
use crate::sim::{Simulation, State};

impl State {
    /// The parameters of every bond: the model's and the bonds' own.
    pub fn bond_params(&self) -> BondModels<'_> {
        BondModels {
            model: self.config.bond.as_ref(),
            own: &self.bond_models,
        }
    }

    /// The parameters of the bond of contact `c` (`None` without a bond model).
    pub fn bond_model_of(&self, c: &BallContact) -> Option<&BondModel> {
        self.bond_params().of(c)
    }
}

/// The parameters a bond between balls `a` and `b` (indices) gets: its own, or `None` for the
/// model's.
pub type BondParams<'a> = &'a mut dyn FnMut(usize, usize) -> Option<BondModel>;

impl Simulation {
    /// Installs a parallel bond on every ball–ball pair whose gap is at most `gap` [m] and that has no
    /// bond yet (physics.md §5.3); returns the number of new bonds. Needs `config.bond`.
    pub fn install_bonds(&mut self, gap: f64) -> Result<usize, EngineError> {
        self.install_bonds_among(gap, None)
    }

    /// As [`Simulation::install_bonds`], on the pairs whose two balls are both `members` (one
    /// flag a ball, by index; `None`: every ball), as PFC's `bond` command with a `range`: a tool
    /// or a base among the balls stays unbonded from the rest.
    pub fn install_bonds_among(
        &mut self,
        gap: f64,
        members: Option<&[bool]>,
    ) -> Result<usize, EngineError> {
        self.install_bonds_with(gap, members, &mut |_, _| None)
    }

    /// As [`Simulation::install_bonds_among`], each new bond between balls `a` and `b` (indices)
    /// with the parameters `params(a, b)` (`None`: the model's). Each bond's own parameters are
    /// checked as `[bond]`'s are; on an error no bond is installed.
    pub fn install_bonds_with(
        &mut self,
        gap: f64,
        members: Option<&[bool]>,
        params: BondParams,
    ) -> Result<usize, EngineError> {
        self.check_members(members)?;
        self.state.config.bond.ok_or_else(|| {
            invalid(
                "bond",
                "missing",
                "a [bond] model is needed to install bonds",
            )
        })?;
        if !(gap.is_finite() && gap >= 0.0) {
            return Err(invalid("bond.gap", gap, ">= 0 m"));
        }
        crate::validate::check_reach(&self.state.balls.radius, ("bond.gap", gap), None)?;
        self.check_periodic_with(gap.max(self.state.config.detection_margin))?;
        if gap > self.state.config.detection_margin {
            self.state.config.detection_margin = gap;
            self.rebuild();
        }
        let s = &self.state;
        let image = crate::periodic::image_of(&s.config);
        let mut new = Vec::new();
        for (k, c) in s.contacts.iter().enumerate() {
            let (ia, ib) = (c.a as usize, c.b as usize);
            if c.flags & HAS_BOND != 0 || members.is_some_and(|m| !(m[ia] && m[ib])) {
                continue;
            }
            let (ra, rb) = (s.balls.radius[ia], s.balls.radius[ib]);
            let d = s.balls.position[ib] - s.balls.position[ia];
            let g = crate::periodic::nearest_in(image.as_ref(), d).length() - ra - rb;
            if g <= gap {
                new.push((k, self.own_params(params, ia, ib)?));
            }
        }
        let s = &mut self.state;
        for &(k, own) in &new {
            let c = &mut s.contacts[k];
            c.flags |= HAS_BOND | INTACT;
            c.bond_model = table_entry(&mut s.bond_models, own);
            // A new bond carries nothing yet; its state is in the flags, its radius R̄ follows
            // from the balls.
            s.bonds[k] = BondSlot::EMPTY;
        }
        // Bonds stiffen the model: a fixed timestep must still be below the critical one.
        self.choose_timestep(true)?;
        Ok(new.len())
    }

    /// Gives every intact bond whose two balls are both `members` (one flag a ball, by index;
    /// `None`: every bond) the parameters `params(a, b)` (`None`: the model's), as PFC's `contact
    /// property` with a `range`; returns the number of bonds set. The loads the bonds carry stay
    /// (new stiffnesses act on the increments from the next step on); a bond the new strengths no
    /// longer hold breaks at the next step. Each bond's own parameters are checked as `[bond]`'s
    /// are; on an error no bond changes.
    pub fn set_bond_models(
        &mut self,
        members: Option<&[bool]>,
        params: BondParams,
    ) -> Result<usize, EngineError> {
        self.check_members(members)?;
        let s = &self.state;
        let mut set = Vec::new();
        for (k, c) in s.contacts.iter().enumerate() {
            let (ia, ib) = (c.a as usize, c.b as usize);
            if c.is_bonded() && members.is_none_or(|m| m[ia] && m[ib]) {
                set.push((k, self.own_params(params, ia, ib)?));
            }
        }
        let s = &mut self.state;
        for &(k, own) in &set {
            s.contacts[k].bond_model = table_entry(&mut s.bond_models, own);
        }
        compact(s);
        self.choose_timestep(true)?;
        Ok(set.len())
    }

    fn check_members(&self, members: Option<&[bool]>) -> Result<(), EngineError> {
        match members {
            Some(m) if m.len() != self.state.balls.len() => Err(invalid(
                "bond members",
                m.len(),
                &format!("one flag a ball ({} balls)", self.state.balls.len()),
            )),
            _ => Ok(()),
        }
    }

    /// `params(ia, ib)`, checked.
    fn own_params(
        &self,
        params: BondParams,
        ia: usize,
        ib: usize,
    ) -> Result<Option<BondModel>, EngineError> {
        let own = params(ia, ib);
        if let Some(m) = &own {
            let id = &self.state.balls.id;
            m.validate(&format!("bond of balls {} and {}", id[ia], id[ib]))?;
        }
        Ok(own)
    }
}

/// The entry of [`BallContact::bond_model`] for the parameters `own`, added to `table`.
fn table_entry(table: &mut Vec<BondModel>, own: Option<BondModel>) -> u32 {
    match own {
        None => MODEL_BOND,
        Some(m) => {
            table.push(m);
            u32::try_from(table.len() - 1).expect("fewer than 2^32 bonds")
        }
    }
}

/// Drops the table's entries that no contact names any longer (bonds given new parameters,
/// broken ones keep theirs for their record), renumbering the rest in order.
fn compact(s: &mut State) {
    let mut used = vec![u32::MAX; s.bond_models.len()];
    let mut table = Vec::new();
    for c in s.contacts.iter_mut().filter(|c| c.bond_model != MODEL_BOND) {
        let i = c.bond_model as usize;
        if used[i] == u32::MAX {
            used[i] = table.len() as u32;
            table.push(s.bond_models[i]);
        }
        c.bond_model = used[i];
    }
    s.bond_models = table;
}
