//! `[[measure]]` entries of a scene: measurement spheres (PFC's `measure`), recorded at every
//! output step in `measurements.csv` with the lab's sphere records
//! ([`soildem_lab::spheres::sphere_records`]): porosity, coordination number, sliding fraction and
//! mean stress.

use crate::output::num;
use crate::scene::three;
use anyhow::{bail, Result};
use serde::{Deserialize, Serialize};
use soildem_engine::{DVec3, Simulation};
use soildem_lab::shear::SlidingRule;
use std::fmt::Write as _;

/// Header of `measurements.csv`: one row per output step per measurement sphere (porosity,
/// coordination number, sliding fraction [-]; the symmetric mean stress, compression positive
/// [Pa]; empty where undefined: no ball or no contact in the sphere).
pub const MEASUREMENTS_HEADER: &str =
    "step,time,id,porosity,coordination_number,sliding_fraction,sxx,syy,szz,sxy,sxz,syz";

/// One `[[measure]]`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MeasureEntry {
    /// Identifier, unique among the spheres.
    pub id: u64,
    /// Centre [m].
    #[serde(deserialize_with = "three")]
    pub center: [f64; 3],
    /// Radius R_S > 0 [m].
    pub radius: f64,
}

/// Checks the `[[measure]]` entries.
pub fn validate(entries: &[MeasureEntry]) -> Result<()> {
    let mut ids = std::collections::HashSet::new();
    for m in entries {
        if !ids.insert(m.id) {
            bail!("measure id {} is used by two [[measure]] entries", m.id);
        }
        if !m.center.iter().all(|x| x.is_finite()) {
            bail!(
                "measure {}: `center` = {:?} (allowed: finite vector)",
                m.id,
                m.center
            );
        }
        if !(m.radius.is_finite() && m.radius > 0.0) {
            bail!(
                "measure {}: `radius` = {:?} (allowed: > 0 m)",
                m.id,
                m.radius
            );
        }
    }
    Ok(())
}

/// The spheres of a scene as the writers take them: id, centre [m], radius [m].
pub type Spheres = Vec<(u64, DVec3, f64)>;

/// The spheres of the entries.
pub fn spheres(entries: &[MeasureEntry]) -> Spheres {
    entries
        .iter()
        .map(|m| (m.id, DVec3::from(m.center), m.radius))
        .collect()
}

/// Appends the rows of `spheres` on `sim` now to `buf`, each after `prefix` (`step,time,`).
pub fn rows(sim: &Simulation, spheres: &Spheres, prefix: &str, buf: &mut String) -> Result<()> {
    if spheres.is_empty() {
        return Ok(());
    }
    let geometry: Vec<(DVec3, f64)> = spheres.iter().map(|&(_, c, r)| (c, r)).collect();
    let records = soildem_lab::spheres::sphere_records(sim, &geometry, SlidingRule::IncludeBonded)
        .map_err(|e| anyhow::anyhow!("measurement spheres at step {}: {e}", sim.step_count()))?;
    for (&(id, _, _), r) in spheres.iter().zip(records) {
        buf.push_str(prefix);
        let _ = write!(buf, "{id},");
        num(buf, r.porosity);
        let mut cell = |v: Option<f64>| {
            buf.push(',');
            if let Some(v) = v {
                num(buf, v);
            }
        };
        cell(r.coordination_number);
        cell(r.sliding_fraction);
        for k in 0..6 {
            cell(r.stress.map(|s| s[k]));
        }
        buf.push('\n');
    }
    Ok(())
}
