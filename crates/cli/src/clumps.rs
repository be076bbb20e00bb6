//! `[[clump]]` entries of a scene: rigid bodies made of balls (PFC's clumps, EDEM's and LIGGGHTS's
//! multi-sphere particles; the engine's [`soildem_engine::clump`]), and their rows in
//! `clumps.csv`.
//!
//! A clump names its balls by id: `[[ball]]` entries or balls of the packing, as the model stands
//! after the scene's groups. The balls become one rigid body before the bonds are installed, so
//! bonds form only between balls of different clumps or free balls. The members may overlap one
//! another as far as they like (a dumbbell of two overlapping balls): they make no contact among
//! themselves, and `simulation.max_overlap_ratio` applies to the model's other overlaps only. The
//! clump's `velocity` and `angular_velocity` replace its members' own (from their `[[ball]]`
//! entries or a group). The members stay ordinary balls in every other output.

use crate::groups::GroupEntry;
use crate::output::num;
use crate::scene::{three, Scene};
use anyhow::{bail, Result};
use serde::{Deserialize, Serialize};
use soildem_engine::{
    Balls, ClumpSpec, DVec3, EngineConfig, Simulation, Wall, CLUMP_MEMBER, FIX_ROTATION,
    FIX_TRANSLATION,
};
use std::collections::HashMap;
use std::fmt::Write as _;

/// Header of `clumps.csv`: one row per output step per clump (centre of mass [m], velocity
/// [m/s], angular velocity [rad/s], orientation quaternion body → world, summed contact force
/// on the members [N] and their moment about the centre of mass [N·m]).
pub const CLUMPS_HEADER: &str =
    "step,time,id,x,y,z,vx,vy,vz,wx,wy,wz,qw,qx,qy,qz,fx,fy,fz,mx,my,mz";

/// One `[[clump]]`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ClumpEntry {
    /// Identifier, unique among the clumps [-].
    pub id: u64,
    /// The ids of its balls (at least one; each ball in one clump at most).
    pub balls: Vec<u64>,
    /// Initial velocity of the centre of mass [m/s] (default 0); replaces the members' own.
    #[serde(deserialize_with = "three", default)]
    pub velocity: [f64; 3],
    /// Initial angular velocity [rad/s], world frame (default 0).
    #[serde(deserialize_with = "three", default)]
    pub angular_velocity: [f64; 3],
    /// Hold the velocity and the angular velocity at their given values (default false).
    #[serde(default)]
    pub fixed: bool,
}

/// Checks the scene's `[[clump]]` entries as far as the file alone tells (ids, lists, values);
/// the balls they name are looked up when the model is built ([`new_model`]).
pub fn validate(scene: &Scene) -> Result<()> {
    let clumps = &scene.clumps;
    if clumps.is_empty() {
        return Ok(());
    }
    let mut ids = std::collections::HashSet::new();
    // Each ball's clump, to find a ball listed twice.
    let mut owner: HashMap<u64, u64> = HashMap::new();
    for c in clumps {
        let key = |k: &str| format!("clump {}: `{k}`", c.id);
        if !ids.insert(c.id) {
            bail!("clump id {} is used by two [[clump]] entries", c.id);
        }
        if c.balls.is_empty() {
            bail!(
                "{} = [] (allowed: a list of one ball id or more)",
                key("balls")
            );
        }
        for &b in &c.balls {
            if let Some(other) = owner.insert(b, c.id) {
                if other == c.id {
                    bail!(
                        "{} lists ball {b} twice (allowed: each ball once)",
                        key("balls")
                    );
                }
                bail!(
                    "{} lists ball {b}, which is already in clump {other} (allowed: each ball \
                     in one clump at most)",
                    key("balls")
                );
            }
        }
        for (k, v) in [
            ("velocity", c.velocity),
            ("angular_velocity", c.angular_velocity),
        ] {
            if !v.iter().all(|x| x.is_finite()) {
                bail!("{} = {v:?} (allowed: finite vector)", key(k));
            }
        }
    }
    Ok(())
}

fn v3(a: [f64; 3]) -> DVec3 {
    DVec3::from_array(a)
}

/// Builds the model of `config`, `balls` and `walls` with the clumps `clumps` (validated): made
/// before the contacts are detected ([`Simulation::with_clumps`]), so that the members' overlaps
/// among themselves never count (the overlap limit and a fixed timestep's check apply to the
/// rest of the model), then each set moving (or held) as its entry says.
pub fn new_model(
    config: EngineConfig,
    balls: Balls,
    walls: Vec<Wall>,
    clumps: &[ClumpEntry],
) -> Result<Simulation> {
    if clumps.is_empty() {
        return Ok(Simulation::new(config, balls, walls)?);
    }
    let members = member_indices(&balls, clumps)?;
    let specs: Vec<ClumpSpec> = clumps
        .iter()
        .zip(members)
        .map(|(c, members)| ClumpSpec {
            id: c.id,
            members,
            velocity: Some(v3(c.velocity)),
            angular_velocity: Some(v3(c.angular_velocity)),
            fixity: if c.fixed {
                FIX_TRANSLATION | FIX_ROTATION
            } else {
                0
            },
        })
        .collect();
    Ok(Simulation::with_clumps(config, balls, walls, &specs)?)
}

/// The indices of each clump's balls in `balls`; an error names a ball that is not there or is
/// fixed.
fn member_indices(balls: &Balls, clumps: &[ClumpEntry]) -> Result<Vec<Vec<usize>>> {
    let index = balls.index_by_id();
    let b = balls;
    let mut out = Vec::with_capacity(clumps.len());
    for c in clumps {
        let mut m = Vec::with_capacity(c.balls.len());
        for id in &c.balls {
            let Some(&i) = index.get(id) else {
                bail!(
                    "clump {}: `balls` lists ball id {id}, which is not in the model (allowed: \
                     the ids of [[ball]] entries and of the packing's balls, less those a \
                     [[group]] deleted)",
                    c.id
                );
            };
            if b.fixity[i] & (FIX_TRANSLATION | FIX_ROTATION) != 0 {
                bail!(
                    "clump {}: `balls` lists ball {id}, which is fixed (by its [[ball]] entry or \
                     a [[group]]: `fixed`, `fix_translation` or `fix_rotation`); allowed: free \
                     balls (hold the clump with its own `fixed = true`)",
                    c.id
                );
            }
            m.push(i);
        }
        out.push(m);
    }
    Ok(out)
}

/// Checks that a stage's group `g`, which chose the balls `chosen` of `sim`, sets no motion or
/// fixity of a clump's member (a clump's motion is its own: the setting would not hold).
pub fn check_stage_group(sim: &Simulation, g: &GroupEntry, chosen: &[usize]) -> Result<()> {
    if sim.clumps().is_empty() {
        return Ok(());
    }
    let settings = [
        ("velocity", g.velocity.is_some()),
        ("angular_velocity", g.angular_velocity.is_some()),
        ("fixed", g.fixed.is_some()),
        ("fix_translation", g.fix_translation.is_some()),
        ("fix_rotation", g.fix_rotation.is_some()),
        ("radius_factor", g.radius_factor.is_some()),
    ];
    let Some((k, _)) = settings.iter().find(|(_, given)| *given) else {
        return Ok(());
    };
    let b = sim.balls();
    if let Some(&i) = chosen.iter().find(|&&i| b.fixity[i] & CLUMP_MEMBER != 0) {
        let clump = sim
            .clumps()
            .iter()
            .find(|c| c.members.contains(&(i as u32)))
            .map_or(0, |c| c.id);
        bail!(
            "group `{}`: `{k}` is given, and the group holds ball {}, a member of clump {clump}: \
             a clump's members move with it (allowed: groups of free balls)",
            g.name,
            b.id[i]
        );
    }
    Ok(())
}

/// Appends one `clumps.csv` row per clump of `sim` to `buf`, each starting with `prefix`
/// (`step,time,`).
pub fn rows(sim: &Simulation, prefix: &str, buf: &mut String) {
    for c in sim.clumps() {
        buf.push_str(prefix);
        let _ = write!(buf, "{}", c.id);
        let [qx, qy, qz, qw] = c.orientation.to_array();
        for v in c
            .position
            .to_array()
            .into_iter()
            .chain(c.velocity.to_array())
            .chain(c.angular_velocity.to_array())
            .chain([qw, qx, qy, qz])
            .chain(c.force.to_array())
            .chain(c.moment.to_array())
        {
            buf.push(',');
            num(buf, v);
        }
        buf.push('\n');
    }
}

/// Each ball's clump id, or −1 for a free ball (the balls' VTK array `clump`).
pub fn clump_ids(sim: &Simulation) -> Vec<i64> {
    let mut ids = vec![-1; sim.balls().len()];
    for c in sim.clumps() {
        for &i in &c.members {
            ids[i as usize] = c.id as i64;
        }
    }
    ids
}
