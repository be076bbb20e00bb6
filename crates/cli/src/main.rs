//! `soildem`: the command-line interface of the soildem DEM laboratory.
//!
//! - `soildem shear`: the direct shear envelope (the paper's Table 1 defaults);
//! - `soildem triaxial`: the triaxial envelope;
//! - `soildem config shear|triaxial`: the full default configuration, commented;
//! - `soildem specimen shear|triaxial`: makes a specimen file;
//! - `soildem run SCENE.toml`: runs a scene file (see `docs/scene-files.md`);
//! - `soildem bench --pack PACK.csv ...`: the speed benchmark.
//!
//! Every error is printed to stderr as one message (with its causes) and gives a non-zero exit.

mod bench;
mod commented;
mod config_cmd;
mod config_docs;
mod convert;
mod labout;
mod labrun;
mod output;
mod run;
mod scene;
mod shear_cmd;
mod specimen_cmd;
mod triaxial_cmd;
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

/// Which virtual test a `config` or `specimen` command is about.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
enum TestKind {
    /// The direct shear box.
    Shear,
    /// The triaxial test.
    Triaxial,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// The direct shear envelope: generates the specimen, shears it at each normal stress (tests run
    /// side by side), fits τ = c + σ tan φ and prints c and φ.
    ///
    /// Defaults reproduce the paper's Table 1 "Shear box (DEM)" column; `soildem config shear`
    /// prints them. Writes DIR/<test>/history.csv, cracks.csv, result.json, DIR/summary.json and
    /// DIR/run.json (the resolved configuration and every assumption).
    Shear {
        /// TOML file overriding any subset of the defaults (unknown keys are errors).
        #[arg(long, value_name = "FILE")]
        config: Option<PathBuf>,
        /// Output directory.
        #[arg(long, value_name = "DIR", default_value = "out/shear")]
        out: PathBuf,
        /// Normal stresses σ_n [Pa] (default 48700 54100 66700 79400).
        #[arg(long = "normal-stress", value_name = "PA", num_args = 1..)]
        normal_stresses: Vec<f64>,
        /// Tests run side by side (default: the machine's cores).
        #[arg(long, value_name = "N")]
        threads: Option<usize>,
        /// Use a specimen made by `soildem specimen shear` (its .json) instead of generating one.
        #[arg(long, value_name = "FILE.json")]
        specimen: Option<PathBuf>,
        /// Write VTK snapshots (ParaView) of every test.
        #[arg(long)]
        vtk: bool,
        /// With --vtk: write every N-th output record as a frame.
        #[arg(long, value_name = "N", default_value_t = 10)]
        vtk_every: usize,
        /// Print nothing but errors and the result line.
        #[arg(long, short)]
        quiet: bool,
    },
    /// The triaxial envelope: one specimen, isotropic consolidation to each σ3, strain-controlled
    /// loading; fits the Mohr–Coulomb envelope (MIT s–t) and prints c and φ.
    ///
    /// Defaults reproduce the paper's Table 1 "Triaxial (DEM)" column; `soildem config triaxial`
    /// prints them.
    Triaxial {
        /// TOML file overriding any subset of the defaults (unknown keys are errors).
        #[arg(long, value_name = "FILE")]
        config: Option<PathBuf>,
        /// Output directory.
        #[arg(long, value_name = "DIR", default_value = "out/triaxial")]
        out: PathBuf,
        /// Confining stresses σ3 [Pa] (default 48700 54100 66700 79400).
        #[arg(long = "confining-stress", value_name = "PA", num_args = 1..)]
        confining_stresses: Vec<f64>,
        /// Tests run side by side (default: the machine's cores).
        #[arg(long, value_name = "N")]
        threads: Option<usize>,
        /// Use a specimen made by `soildem specimen triaxial` (its .json).
        #[arg(long, value_name = "FILE.json")]
        specimen: Option<PathBuf>,
        /// Write VTK snapshots (ParaView) of every test.
        #[arg(long)]
        vtk: bool,
        /// With --vtk: write every N-th output record as a frame.
        #[arg(long, value_name = "N", default_value_t = 10)]
        vtk_every: usize,
        /// Print nothing but errors and the result line.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Prints the full default configuration of a test as TOML, every key commented with its unit
    /// and its symbol in the paper. Save it, edit any subset, and pass it with --config.
    Config {
        /// Which test.
        #[arg(value_enum)]
        test: TestKind,
    },
    /// Makes a specimen (packing CSV + JSON report) once, to test it many times with --specimen.
    Specimen {
        /// For which test (its box and defaults).
        #[arg(value_enum)]
        test: TestKind,
        /// TOML file overriding the test's defaults (its `specimen` and `material` tables matter).
        #[arg(long, value_name = "FILE")]
        config: Option<PathBuf>,
        /// Output stem: writes STEM.csv and STEM.json.
        #[arg(long, value_name = "STEM", default_value = "specimen")]
        out: PathBuf,
        /// Print nothing but errors and the result line.
        #[arg(long, short)]
        quiet: bool,
    },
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
        Command::Shear {
            config,
            out,
            normal_stresses,
            threads,
            specimen,
            vtk,
            vtk_every,
            quiet,
        } => shear_cmd::shear(&labrun::EnvelopeOptions {
            config,
            out,
            stresses: normal_stresses,
            threads,
            specimen,
            vtk,
            vtk_every,
            quiet,
        }),
        Command::Triaxial {
            config,
            out,
            confining_stresses,
            threads,
            specimen,
            vtk,
            vtk_every,
            quiet,
        } => triaxial_cmd::triaxial(&labrun::EnvelopeOptions {
            config,
            out,
            stresses: confining_stresses,
            threads,
            specimen,
            vtk,
            vtk_every,
            quiet,
        }),
        Command::Config { test } => config_cmd::print(matches!(test, TestKind::Shear)),
        Command::Specimen {
            test,
            config,
            out,
            quiet,
        } => specimen_cmd::specimen(
            matches!(test, TestKind::Shear),
            config.as_deref(),
            &out,
            quiet,
        ),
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
