//! Checkpoints of a running test, so that a test stopped by an interrupt (or a crash after its
//! last checkpoint) resumes where it was saved and ends bit for bit as an uninterrupted one.
//!
//! A test offers its observer a checkpoint at fixed points of its procedure (every servo check of
//! the consolidation, every record of the shearing or loading). The observer answers with a
//! [`CheckpointRequest`]; when asked to, the test encodes its own progress (phase, records so far,
//! counters) together with the engine's full state into one framed file (magic `SOILDEML`, format
//! version, length, postcard body, CRC-32; see `soildem_engine::checkpoint`) and hands the bytes to
//! [`Observer::save_checkpoint`](crate::observer::Observer::save_checkpoint).
//!
//! Every checkpoint carries the [`TestIdentity`] of its test: the configuration (less the thread
//! counts and the list of stresses, which change no single test's result), the test's stress and a
//! hash of the specimen. A checkpoint is resumed only by the same test of the same specimen; any
//! other is refused with the first key that differs.

use crate::error::LabError;
use crate::specimen::Specimen;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use soildem_engine::checkpoint::{frame, unframe};
use soildem_engine::Simulation;
use std::path::Path;

/// Magic bytes of a lab test checkpoint.
pub const MAGIC: &[u8; 8] = b"SOILDEML";
/// Format version written by this build.
pub const VERSION: u32 = 4;

/// What a running test is asked to do at a point where it can be saved.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CheckpointRequest {
    /// Go on without saving.
    Continue,
    /// Save a checkpoint and go on.
    Save,
    /// Save a checkpoint and stop with [`LabError::Interrupted`].
    SaveAndStop,
}

/// What must be the same for a checkpoint (or a finished result) to belong to a test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TestIdentity {
    /// The kind of test: `direct_shear` or `triaxial`.
    pub test: String,
    /// The test's configuration as JSON, without any `threads` key and without the list of the
    /// envelope's stresses.
    pub config: String,
    /// The test's stress (σ_n or σ₃) [Pa].
    pub stress: f64,
    /// FNV-1a hash of the specimen (ids, positions, radii and box, bit for bit), in hexadecimal.
    pub specimen: String,
}

/// Keys left out of a [`TestIdentity`]'s configuration: they change no single test's result.
const NEUTRAL_KEYS: [&str; 3] = ["threads", "normal_stresses", "confining_stresses"];

fn strip(v: &mut serde_json::Value) {
    if let serde_json::Value::Object(map) = v {
        for k in NEUTRAL_KEYS {
            map.remove(k);
        }
        map.values_mut().for_each(strip);
    }
}

/// FNV-1a 64-bit hash of the specimen's balls and box, bit for bit.
pub fn specimen_hash(s: &Specimen) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |bytes: &[u8]| {
        for &b in bytes {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    };
    for i in 0..s.ids.len() {
        eat(&s.ids[i].to_le_bytes());
        for c in s.positions[i].to_array() {
            eat(&c.to_bits().to_le_bytes());
        }
        eat(&s.radii[i].to_bits().to_le_bytes());
    }
    for c in s.size.to_array() {
        eat(&c.to_bits().to_le_bytes());
    }
    format!("{h:016x}")
}

/// A configuration as JSON for an identity: without any `threads` key and without the list of an
/// envelope's stresses (they change no single test's result).
pub fn identity_config<C: Serialize>(cfg: &C) -> String {
    let mut v = serde_json::to_value(cfg).unwrap_or(serde_json::Value::Null);
    strip(&mut v);
    v.to_string()
}

/// The first difference between two configurations of [`identity_config`], `now` (asked for) and
/// `saved`, in words (`` `key` is X now, Y in the saved test ``), or `None`.
pub fn config_difference(now: &str, saved: &str) -> Option<String> {
    let parse = |s: &str| serde_json::from_str::<serde_json::Value>(s).ok();
    match (parse(now), parse(saved)) {
        (Some(a), Some(b)) => first_difference("", &a, &b)
            .map(|(key, now, then)| format!("`{key}` is {now} now, {then} in the saved test")),
        _ => (now != saved).then(|| "its configuration cannot be read".to_string()),
    }
}

impl TestIdentity {
    /// The identity of test `test` at stress `stress` [Pa] with configuration `cfg` on `specimen`.
    pub fn new<C: Serialize>(test: &str, cfg: &C, stress: f64, specimen: &Specimen) -> Self {
        Self {
            test: test.to_string(),
            config: identity_config(cfg),
            stress,
            specimen: specimen_hash(specimen),
        }
    }

    /// The first difference of `self` (what is asked now) from `saved`, in words, or `None`.
    pub fn difference(&self, saved: &TestIdentity) -> Option<String> {
        if self.test != saved.test {
            return Some(format!(
                "it was saved by a {} run, this is a {} run",
                saved.test, self.test
            ));
        }
        if self.stress.to_bits() != saved.stress.to_bits() {
            return Some(format!(
                "it is the test at {} Pa, not at {} Pa",
                saved.stress, self.stress
            ));
        }
        if self.specimen != saved.specimen {
            return Some(format!(
                "it was made on another specimen (hash {}, this one {})",
                saved.specimen, self.specimen
            ));
        }
        config_difference(&self.config, &saved.config)
    }
}

/// The first key path where `a` and `b` differ, with the two values as JSON.
fn first_difference(
    path: &str,
    a: &serde_json::Value,
    b: &serde_json::Value,
) -> Option<(String, String, String)> {
    use serde_json::Value::Object;
    match (a, b) {
        (Object(ma), Object(mb)) => {
            let mut keys: Vec<&String> = ma.keys().chain(mb.keys()).collect();
            keys.sort();
            keys.dedup();
            keys.into_iter().find_map(|k| {
                let p = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                let null = serde_json::Value::Null;
                first_difference(&p, ma.get(k).unwrap_or(&null), mb.get(k).unwrap_or(&null))
            })
        }
        _ if a == b => None,
        _ => Some((path.to_string(), a.to_string(), b.to_string())),
    }
}

#[derive(Serialize, Deserialize)]
struct TestCheckpoint<P> {
    identity: TestIdentity,
    progress: P,
    engine: Vec<u8>,
}

/// The bytes of a checkpoint of the test `identity`: its `progress` and the model `sim`.
pub fn encode<P: Serialize>(
    identity: &TestIdentity,
    progress: &P,
    sim: &Simulation,
) -> Result<Vec<u8>, LabError> {
    let ck = TestCheckpoint {
        identity: identity.clone(),
        progress,
        engine: sim.checkpoint_bytes()?,
    };
    let body = postcard::to_allocvec(&ck)
        .map_err(|e| LabError::Resume(format!("cannot encode the checkpoint: {e}")))?;
    Ok(frame(MAGIC, VERSION, &body))
}

/// The progress and the model saved in `bytes` (read from `path`, named in errors) by the test
/// `identity`, the model running on `threads` engine threads. Refused, with the reason, if the
/// file is damaged or belongs to another test, configuration or specimen.
pub fn decode<P: DeserializeOwned>(
    bytes: &[u8],
    path: &Path,
    identity: &TestIdentity,
    threads: usize,
) -> Result<(P, Simulation), LabError> {
    let refuse = |why: String| refuse(path, why);
    // The identity first: the progress of another kind of test would not even decode.
    if let Some(d) = identity.difference(&saved_identity(bytes, path)?) {
        return Err(refuse(format!(
            "the checkpoint belongs to another test: {d}"
        )));
    }
    let ck: TestCheckpoint<P> = postcard::from_bytes(body(bytes, path)?)
        .map_err(|e| refuse(format!("cannot decode the checkpoint: {e}")))?;
    let sim = Simulation::from_checkpoint_bytes(&ck.engine, Some(threads), path)?;
    Ok((ck.progress, sim))
}

/// The identity of the test that saved the checkpoint `bytes` (read from `path`, named in errors),
/// without decoding the rest: to check a set of checkpoints before resuming any of them.
pub fn saved_identity(bytes: &[u8], path: &Path) -> Result<TestIdentity, LabError> {
    postcard::take_from_bytes::<TestIdentity>(body(bytes, path)?)
        .map(|(id, _)| id)
        .map_err(|e| refuse(path, format!("cannot decode the checkpoint: {e}")))
}

/// A checkpoint from `path` refused for the reason `why`.
fn refuse(path: &Path, why: String) -> LabError {
    LabError::Resume(format!("{}: {why}", path.display()))
}

/// The body of the test checkpoint `bytes` (from `path`), its framing and checksum checked.
fn body<'a>(bytes: &'a [u8], path: &Path) -> Result<&'a [u8], LabError> {
    unframe(bytes, MAGIC, VERSION, "test checkpoint").map_err(|why| refuse(path, why))
}

/// Asks `observer` whether to save at this point and does what it says: saves the checkpoint made
/// by `encode_now`, and stops with [`LabError::Interrupted`] (naming `phase` and the step) if asked.
pub fn offer(
    observer: &mut dyn crate::observer::Observer,
    phase: &str,
    step: u64,
    encode_now: impl FnOnce() -> Result<Vec<u8>, LabError>,
) -> Result<(), LabError> {
    let request = observer.checkpoint_request();
    if request == CheckpointRequest::Continue {
        return Ok(());
    }
    observer.save_checkpoint(&encode_now()?)?;
    if request == CheckpointRequest::SaveAndStop {
        return Err(LabError::Interrupted {
            phase: phase.to_string(),
            step,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identity_names_the_first_differing_key_and_ignores_threads() {
        let spec = Specimen {
            size: glam::DVec3::splat(2.0),
            density: 2650.0,
            ids: vec![1],
            positions: vec![glam::DVec3::ONE],
            radii: vec![0.5],
            report: Default::default(),
        };
        let a = serde_json::json!({"threads": 1, "normal_stresses": [1.0], "material": {"kn": 1.0, "mu": 0.5}});
        let b = serde_json::json!({"threads": 8, "normal_stresses": [2.0], "material": {"kn": 1.0, "mu": 0.6}});
        let ia = TestIdentity::new("direct_shear", &a, 5.0, &spec);
        let ib = TestIdentity::new("direct_shear", &b, 5.0, &spec);
        assert_eq!(
            ib.difference(&ia).as_deref(),
            Some("`material.mu` is 0.6 now, 0.5 in the saved test")
        );
        let c = serde_json::json!({"threads": 2, "material": {"kn": 1.0, "mu": 0.5}});
        assert_eq!(
            TestIdentity::new("direct_shear", &c, 5.0, &spec).difference(&ia),
            None
        );
        let other_stress = TestIdentity::new("direct_shear", &a, 6.0, &spec);
        assert!(other_stress.difference(&ia).unwrap().contains("at 5 Pa"));
        let mut moved = spec.clone();
        moved.positions[0].x = f64::from_bits(1.0f64.to_bits() + 1);
        let im = TestIdentity::new("direct_shear", &a, 5.0, &moved);
        assert!(im.difference(&ia).unwrap().contains("another specimen"));
    }
}
