//! `soildem`: the command-line interface of the soildem DEM laboratory.
//!
//! - `soildem run SCENE.toml`: runs a scene file (see `docs/scene-files.md`);
//! - `soildem bench --pack PACK.csv ...`: the speed benchmark.
//!
//! Every error is printed to stderr as one message (with its causes) and gives a non-zero exit.

mod bench;
mod convert;
mod output;
mod run;
mod scene;
mod validate;
mod vtk;

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

/// soildem: a 3D discrete element laboratory for bonded-particle models of agricultural soil.
#[derive(Debug, Parser)]
#[command(name = "soildem", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run a scene file and write its outputs (history, bonds, cracks, energy, walls, run.json, VTK).
    ///
    /// The scene format is documented in docs/scene-files.md. Outputs go to `[output] directory`
    /// (relative to the working directory), or to --out. CSV files are written as NAME.csv.part and
    /// renamed when the run ends successfully; run.json is written last.
    Run {
        /// Scene file (TOML).
        scene: PathBuf,
        /// Output directory (overrides `[output] directory`).
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Worker threads (overrides `simulation.threads`; results do not depend on it).
        #[arg(long, value_name = "N")]
        threads: Option<usize>,
        /// Write DIR/checkpoint.bin (and checkpoint.json) every STEPS steps.
        #[arg(long, value_name = "STEPS")]
        checkpoint_every: Option<u64>,
        /// Continue from a checkpoint to the scene's end; the CSVs restart from the checkpoint's step.
        #[arg(long, value_name = "CHECKPOINT")]
        resume: Option<PathBuf>,
        /// Print nothing but errors.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Speed benchmark on a settled pack (mirrors bench/peers/*.in); not a test.
    ///
    /// Loads the pack (CSV id,x,y,z,radius; R = 3 mm, 2600 kg/m3) into a box of six planes at
    /// x = 0, LX; y = 0, LY; z = 0, H. Linear contacts kn = 2e4 N/m, ks = 1e4 N/m, mu = 0.6 for balls
    /// and walls; viscous dashpots (normal and shear ratio for restitution e = 0.5), no local damping;
    /// gravity (0, 0, -9.81) m/s2; dt = 1e-5 s; energy tracking off. --bonded installs parallel bonds
    /// on pairs within 0.1 mm (kn = 2e6 Pa/m, ks = 1e6 Pa/m, unbreakable). Runs W warm-up steps, then
    /// times S steps and prints
    ///
    ///   RESULT n=<N> threads=<T> bonded=<bool> steps=<S> seconds=<s> psps=<N*S/s>
    ///          contacts=<active ball-ball contacts> bytes_per_ball=<approx. model memory per ball>
    ///
    /// followed by a human-readable line.
    Bench {
        /// Pack CSV (header id,x,y,z,radius), e.g. bench/packs/settled2000.csv.
        #[arg(long, value_name = "PACK.csv")]
        pack: PathBuf,
        /// Box size along x [m].
        #[arg(long, value_name = "LX")]
        lx: f64,
        /// Box size along y [m].
        #[arg(long, value_name = "LY")]
        ly: f64,
        /// Box height along z [m].
        #[arg(long, value_name = "H")]
        h: f64,
        /// Timed steps.
        #[arg(long, value_name = "S")]
        steps: u64,
        /// Worker threads.
        #[arg(long, value_name = "T", default_value_t = 1)]
        threads: usize,
        /// Install parallel bonds between touching balls.
        #[arg(long)]
        bonded: bool,
        /// Untimed warm-up steps.
        #[arg(long, value_name = "W", default_value_t = 20)]
        warmup: u64,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run {
            scene,
            out,
            threads,
            checkpoint_every,
            resume,
            quiet,
        } => run::run(&run::RunOptions {
            scene,
            out,
            threads,
            checkpoint_every,
            resume,
            quiet,
        })
        .map(|_| ()),
        Command::Bench {
            pack,
            lx,
            ly,
            h,
            steps,
            threads,
            bonded,
            warmup,
        } => bench::bench(&bench::BenchOptions {
            pack,
            lx,
            ly,
            h,
            steps,
            threads,
            bonded,
            warmup,
        }),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
