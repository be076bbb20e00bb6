//! `[stage.periodic]`: a stage's changes to the periodic cell (soildem_engine::cell and ::shear):
//! new strain rates, a stress servo on or off, simple shear at a new rate. A periodic test in
//! stages: consolidate under the cell's servo, install bonds, then shear at a constant normal
//! stress.

use anyhow::{bail, Context, Result};
use serde::{Deserialize, Serialize};
use soildem_engine::{Axis, CellServo, CellShear, Periodic};

/// `stage.periodic`.
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StagePeriodic {
    /// New strain rates ε̇ on x, y, z [1/s] (0 on the axes that are not periodic); default: as
    /// before (a servo's axes take theirs from it).
    #[serde(
        deserialize_with = "crate::scene::three_opt",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub strain_rate: Option<[f64; 3]>,
    /// A new stress servo of the cell, in place of any before (`[simulation.periodic]`'s `servo`
    /// keys).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub servo: Option<CellServo>,
    /// True: the servo stops; its axes keep the strain rates it last set, unless `strain_rate`
    /// gives new ones.
    #[serde(default)]
    pub stop_servo: bool,
    /// Simple shear from the stage's start (Lees–Edwards): the axes and the rate γ̇ [1/s]; on the
    /// axes the cell is already sheared on, the offset goes on from where it is; `rate = 0.0`
    /// stops the shear.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shear: Option<StageShear>,
}

/// `stage.periodic.shear`.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StageShear {
    /// Flow axis i ("x", "y" or "z").
    pub flow: Axis,
    /// Gradient axis j ("x", "y" or "z").
    pub gradient: Axis,
    /// Shear rate γ̇ = ∂v_i/∂x_j [1/s]; default 0 (a cell servo's `shear` target sets it every
    /// step).
    #[serde(default)]
    pub rate: f64,
}

impl StagePeriodic {
    /// Makes the changes of stage `stage` on the cell `cell` and checks the cell that results.
    /// The error names the stage and the key.
    pub fn apply_to(&self, cell: &mut Option<Periodic>, stage: &str) -> Result<()> {
        let key = |k: &str| format!("stage `{stage}`: `periodic.{k}`");
        let Some(p) = cell.as_mut() else {
            bail!(
                "stage `{stage}`: `periodic` needs a periodic cell ([simulation.periodic] with the \
                 span of each periodic axis)"
            );
        };
        if self.stop_servo && self.servo.is_some() {
            bail!("{} and `servo` cannot both be given", key("stop_servo"));
        }
        if self.stop_servo && p.servo.is_none() {
            bail!("{}: the cell has no servo to stop", key("stop_servo"));
        }
        if let Some(r) = self.strain_rate {
            p.strain_rate = r;
        }
        if self.stop_servo {
            p.servo = None;
        }
        if let Some(sv) = self.servo {
            p.servo = Some(sv);
        }
        if let Some(sh) = self.shear {
            let offset = match p.shear {
                Some(old) if (old.flow, old.gradient) == (sh.flow, sh.gradient) => old.offset,
                Some(old) if old.offset != 0.0 => bail!(
                    "{}: the cell is sheared on flow {}, gradient {} with an offset of {} m; \
                     a shear on other axes needs that offset to be 0",
                    key("shear"),
                    old.flow.name(),
                    old.gradient.name(),
                    old.offset
                ),
                _ => 0.0,
            };
            p.shear = Some(CellShear {
                flow: sh.flow,
                gradient: sh.gradient,
                rate: sh.rate,
                offset,
            });
        }
        p.validate()
            .with_context(|| format!("stage `{stage}`: the cell its `periodic` changes make"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stage_changes_to_the_cell_and_their_errors() {
        let cube = Periodic {
            x: Some([0.0, 0.01]),
            y: Some([0.0, 0.01]),
            z: Some([0.0, 0.01]),
            servo: Some(CellServo {
                x: Some(5e4),
                y: Some(5e4),
                z: Some(5e4),
                shear: None,
                gain_factor: 0.5,
                max_rate: 10.0,
            }),
            strain_rate: [-1.0; 3],
            ..Default::default()
        };
        let shear = StageShear {
            flow: Axis::X,
            gradient: Axis::Z,
            rate: 2.0,
        };
        let stage: StagePeriodic = toml::from_str(
            "strain_rate = [0.0, 0.0, 0.0]\nservo = { z = 5.0e4, max_rate = 10.0 }\n\
             shear = { flow = \"x\", gradient = \"z\", rate = 2.0 }",
        )
        .unwrap();
        assert_eq!(stage.shear, Some(shear));
        let mut cell = Some(cube);
        stage.apply_to(&mut cell, "shear").unwrap();
        let p = cell.unwrap();
        assert_eq!(p.strain_rate, [0.0; 3]);
        assert_eq!(p.servo.unwrap().targets(), [None, None, Some(5e4)]);
        assert_eq!(p.shear.unwrap().rate, 2.0);
        // The same axes again: the offset goes on; other axes need it to be 0.
        let mut moved = p;
        moved.shear.as_mut().unwrap().offset = 1e-3;
        let mut cell = Some(moved);
        let slower = StagePeriodic {
            shear: Some(StageShear { rate: 0.5, ..shear }),
            ..StagePeriodic::default()
        };
        slower.apply_to(&mut cell, "slower").unwrap();
        assert_eq!(cell.unwrap().shear.unwrap().offset, 1e-3);
        let other = StagePeriodic {
            shear: Some(StageShear {
                flow: Axis::Y,
                ..shear
            }),
            ..StagePeriodic::default()
        };
        let e = other.apply_to(&mut cell, "other").unwrap_err().to_string();
        assert!(e.contains("stage `other`") && e.contains("offset"), "{e}");
        for (bad, want) in [
            (
                StagePeriodic {
                    stop_servo: true,
                    servo: cube.servo,
                    ..StagePeriodic::default()
                },
                "stop_servo",
            ),
            (
                StagePeriodic {
                    strain_rate: Some([f64::NAN, 0.0, 0.0]),
                    ..StagePeriodic::default()
                },
                "simulation.periodic.strain_rate",
            ),
            (
                StagePeriodic {
                    shear: Some(StageShear {
                        gradient: Axis::X,
                        ..shear
                    }),
                    ..StagePeriodic::default()
                },
                "shear.gradient",
            ),
        ] {
            let e = format!("{:#}", bad.apply_to(&mut Some(cube), "s").unwrap_err());
            assert!(e.contains(want) && e.contains("stage `s`"), "{e}");
        }
        // A shear-stress servo: the shear's axes without a rate (the servo sets it); refused on
        // a cell not sheared.
        let servo: StagePeriodic = toml::from_str(
            "servo = { z = 5.0e4, shear = 2.0e4, max_rate = 5.0 }\n\
             shear = { flow = \"x\", gradient = \"z\" }",
        )
        .unwrap();
        let mut cell = Some(cube);
        servo.apply_to(&mut cell, "hold").unwrap();
        let p = cell.unwrap();
        assert_eq!(
            (p.shear.unwrap().rate, p.servo.unwrap().shear),
            (0.0, Some(2e4))
        );
        let unsheared = StagePeriodic {
            shear: None,
            ..servo
        };
        let e = format!(
            "{:#}",
            unsheared.apply_to(&mut Some(cube), "s").unwrap_err()
        );
        assert!(
            e.contains("simulation.periodic.servo.shear") && e.contains("stage `s`"),
            "{e}"
        );
        let e = StagePeriodic::default()
            .apply_to(&mut None, "s")
            .unwrap_err()
            .to_string();
        assert!(e.contains("needs a periodic cell"), "{e}");
    }
}
