//! Specimen files: `NAME.csv` holds the packing in the engine's `id,x,y,z,radius` format (so a scene
//! can load it with `[packing] file`), `NAME.json` the box, the density and the generation report.
//! Both are written to temporary names and renamed, CSV first, so a crash never leaves a JSON that
//! points to a missing or partial packing.

use crate::error::LabError;
use crate::specimen::Specimen;
use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

#[derive(Serialize, Deserialize)]
struct Meta {
    format: String,
    size: [f64; 3],
    density: f64,
    packing: String,
    report: crate::specimen::SpecimenReport,
}

fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), LabError> {
    soildem_engine::checkpoint::write_atomic(path, bytes).map_err(|e| LabError::io(path, e))
}

/// The packing CSV and the metadata JSON of the specimen stem `stem`: `STEM.csv` and `STEM.json`
/// (a dot in the stem stays: `ds.v2` gives `ds.v2.csv`; a stem given as `ds.csv` or `ds.json`
/// names the same pair as `ds`).
pub fn specimen_paths(stem: &Path) -> (PathBuf, PathBuf) {
    let base = match stem.extension().and_then(|e| e.to_str()) {
        Some("csv" | "json") => stem.with_extension(""),
        _ => stem.to_path_buf(),
    };
    let with = |ext: &str| {
        let mut s = base.clone().into_os_string();
        s.push(ext);
        PathBuf::from(s)
    };
    (with(".csv"), with(".json"))
}

/// Writes the packing CSV at `STEM.csv` and the metadata at `STEM.json` ([`specimen_paths`]);
/// returns both paths.
pub fn save(spec: &Specimen, stem: &Path) -> Result<(PathBuf, PathBuf), LabError> {
    let (csv, json) = specimen_paths(stem);
    let text = soildem_engine::packing::packing_csv(&spec.ids, &spec.positions, &spec.radii);
    write_atomic(&csv, text.as_bytes())?;
    let meta = Meta {
        format: "soildem-specimen-1".into(),
        size: spec.size.to_array(),
        density: spec.density,
        packing: csv.file_name().unwrap().to_string_lossy().into_owned(),
        report: spec.report.clone(),
    };
    let j = serde_json::to_string_pretty(&meta).map_err(|e| LabError::io(&json, e))?;
    write_atomic(&json, j.as_bytes())?;
    Ok((csv, json))
}

/// A packing read from CSV: ball ids, centres [m], radii [m].
pub type Packing = (Vec<u64>, Vec<DVec3>, Vec<f64>);

/// Reads a packing CSV (`id,x,y,z,radius` header, SI units): (ids, positions, radii).
pub fn read_packing(path: &Path) -> Result<Packing, LabError> {
    let text = std::fs::read_to_string(path).map_err(|e| LabError::io(path, e))?;
    let rows = soildem_engine::packing::parse_packing(&text).map_err(|e| LabError::io(path, e))?;
    Ok((
        rows.iter().map(|r| r.id).collect(),
        rows.iter().map(|r| r.position).collect(),
        rows.iter().map(|r| r.radius).collect(),
    ))
}

/// Loads a specimen from `stem.json` (and the packing it names).
pub fn load(json: &Path) -> Result<Specimen, LabError> {
    if json.extension().is_some_and(|e| e == "csv") {
        return Err(LabError::io(
            json,
            "this is a packing; pass the specimen's .json (its report, which names the packing)",
        ));
    }
    let text = std::fs::read_to_string(json).map_err(|e| LabError::io(json, e))?;
    let meta: Meta = serde_json::from_str(&text).map_err(|e| LabError::io(json, e))?;
    if meta.format != "soildem-specimen-1" {
        return Err(LabError::io(
            json,
            format!("unknown format `{}`", meta.format),
        ));
    }
    let csv = json.parent().unwrap_or(Path::new(".")).join(&meta.packing);
    let (ids, positions, radii) = read_packing(&csv)?;
    if ids.len() != meta.report.balls {
        return Err(LabError::io(
            &csv,
            format!(
                "holds {} balls, but its specimen report {} says {}: the files do not belong together \
                 (or one is damaged)",
                ids.len(),
                json.display(),
                meta.report.balls
            ),
        ));
    }
    let size = DVec3::from_array(meta.size);
    if !(size.is_finite() && size.min_element() > 0.0) {
        return Err(LabError::io(
            json,
            format!("box size {:?} (allowed: three lengths > 0 m)", meta.size),
        ));
    }
    if !(meta.density.is_finite() && meta.density > 0.0) {
        return Err(LabError::io(
            json,
            format!("density {} (allowed: > 0 kg/m³)", meta.density),
        ));
    }
    // A specimen's balls lie in its box [0, L_x] × [0, L_y] × [0, H] (centres inside; a ball may
    // press into a wall by a small overlap).
    if let Some(i) = (0..ids.len()).find(|&i| {
        let p = positions[i];
        !(p.cmpge(DVec3::ZERO).all() && p.cmple(size).all())
    }) {
        let p = positions[i];
        return Err(LabError::io(
            &csv,
            format!(
                "ball {} at [{}, {}, {}] m lies outside the specimen box [0, {}] × [0, {}] × [0, {}] m",
                ids[i], p.x, p.y, p.z, size.x, size.y, size.z
            ),
        ));
    }
    Ok(Specimen {
        size,
        density: meta.density,
        ids,
        positions,
        radii,
        report: meta.report,
    })
}
