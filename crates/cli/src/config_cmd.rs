//! `soildem config shear|triaxial`: the full default configuration, every key commented.

use crate::commented::commented_toml;
use crate::config_docs::{SHEAR_DOCS, TRIAXIAL_DOCS};
use anyhow::Result;
use soildem_lab::shear::ShearConfig;
use soildem_lab::triaxial::TriaxialConfig;

/// The commented default configuration of the direct shear (`true`) or triaxial test, and the keys
/// that lack a comment.
pub fn text(shear: bool) -> Result<(String, Vec<String>)> {
    let mut missing = Vec::new();
    let (title, body) = if shear {
        (
            "Direct shear box (paper Table 1, \"Shear box (DEM)\"). Pass an edited copy with `soildem shear --config FILE`;\n# any subset of keys may be given, the rest keep these defaults.",
            commented_toml(&ShearConfig::default(), SHEAR_DOCS, &mut missing)?,
        )
    } else {
        (
            "Triaxial test (paper Table 1, \"Triaxial (DEM)\"). Pass an edited copy with `soildem triaxial --config FILE`;\n# any subset of keys may be given, the rest keep these defaults.",
            commented_toml(&TriaxialConfig::default(), TRIAXIAL_DOCS, &mut missing)?,
        )
    };
    Ok((
        format!("# {title}\n# Units: SI (m, kg, s, N, Pa).\n\n{body}"),
        missing,
    ))
}

/// Prints it.
pub fn print(shear: bool) -> Result<()> {
    let (t, _) = text(shear)?;
    print!("{t}");
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_config_key_is_documented() {
        for shear in [true, false] {
            let (t, missing) = text(shear).unwrap();
            assert!(
                missing.is_empty(),
                "undocumented keys: {missing:?} (run scripts/gen_config_docs.py)"
            );
            // The printed defaults parse back to the defaults.
            let body: String = t
                .lines()
                .filter(|l| !l.starts_with('#'))
                .collect::<Vec<_>>()
                .join("\n");
            if shear {
                let back: ShearConfig = toml::from_str(&body).unwrap();
                assert_eq!(back, ShearConfig::default());
            } else {
                let back: TriaxialConfig = toml::from_str(&body).unwrap();
                assert_eq!(back, TriaxialConfig::default());
            }
        }
    }
}
