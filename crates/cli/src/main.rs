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

// Units are written in brackets, `[m]`, throughout the workspace; rustdoc would read them as links.
#![allow(rustdoc::broken_intra_doc_links)]
// The command docs are the `--help` texts, with placeholders such as DIR/<test>/ written as users read them.
#![allow(rustdoc::invalid_html_tags)]

mod bench;
mod bench_pack;
mod bench_suite;
mod bond_rules;
mod clumps;
mod commented;
mod config_cmd;
mod config_docs;
mod convert;
mod generate;
mod groups;
mod interrupt;
mod labout;
mod labrun;
mod measurements;
mod output;
mod part_file;
mod plots;
mod progress;
mod run;
mod run_end;
mod scene;
mod scene_walls;
mod shear_cmd;
mod specimen_cmd;
mod stage_cell;
mod stage_plan;
mod staged;
mod stages;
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
        #[arg(long = "normal-stress", value_name = "PA", num_args = 1.., allow_negative_numbers = true)]
        normal_stresses: Vec<f64>,
        /// Tests run side by side (default: the machine's cores).
        #[arg(long, value_name = "N", value_parser = thread_count, allow_negative_numbers = true)]
        threads: Option<usize>,
        /// Use a specimen made by `soildem specimen shear` (its .json) instead of generating one.
        #[arg(long, value_name = "FILE.json")]
        specimen: Option<PathBuf>,
        /// Write VTK snapshots (ParaView) of every test.
        #[arg(long)]
        vtk: bool,
        /// With --vtk: write every N-th output record as a frame (the first and the last always).
        #[arg(long, value_name = "N", default_value_t = 10, value_parser = clap::value_parser!(u64).range(1..), allow_negative_numbers = true)]
        vtk_every: u64,
        /// Print nothing but errors and the result line.
        #[arg(long, short)]
        quiet: bool,
        /// Continue the envelope an interrupted run left in --out (same options): finished tests
        /// are kept, saved tests go on from their checkpoints, the others start.
        #[arg(long)]
        resume: bool,
        /// Save each running test's checkpoint (DIR/<test>/checkpoint.bin) every this many seconds
        /// of wall time; 0: only at Ctrl-C or SIGTERM.
        #[arg(long, value_name = "S", default_value_t = 600.0, value_parser = seconds, allow_negative_numbers = true)]
        checkpoint_every: f64,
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
        #[arg(long = "confining-stress", value_name = "PA", num_args = 1.., allow_negative_numbers = true)]
        confining_stresses: Vec<f64>,
        /// Tests run side by side (default: the machine's cores).
        #[arg(long, value_name = "N", value_parser = thread_count, allow_negative_numbers = true)]
        threads: Option<usize>,
        /// Use a specimen made by `soildem specimen triaxial` (its .json).
        #[arg(long, value_name = "FILE.json")]
        specimen: Option<PathBuf>,
        /// Write VTK snapshots (ParaView) of every test.
        #[arg(long)]
        vtk: bool,
        /// With --vtk: write every N-th output record as a frame (the first and the last always).
        #[arg(long, value_name = "N", default_value_t = 10, value_parser = clap::value_parser!(u64).range(1..), allow_negative_numbers = true)]
        vtk_every: u64,
        /// Print nothing but errors and the result line.
        #[arg(long, short)]
        quiet: bool,
        /// Continue the envelope an interrupted run left in --out (same options): finished tests
        /// are kept, saved tests go on from their checkpoints, the others start.
        #[arg(long)]
        resume: bool,
        /// Save each running test's checkpoint (DIR/<test>/checkpoint.bin) every this many seconds
        /// of wall time; 0: only at Ctrl-C or SIGTERM.
        #[arg(long, value_name = "S", default_value_t = 600.0, value_parser = seconds, allow_negative_numbers = true)]
        checkpoint_every: f64,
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
        /// Continue the generation an interrupted run saved in STEM.checkpoint (a fresh start if
        /// there is none).
        #[arg(long)]
        resume: bool,
        /// Save the generation's checkpoint (STEM.checkpoint) every this many seconds of wall
        /// time; 0: only at Ctrl-C or SIGTERM.
        #[arg(long, value_name = "S", default_value_t = 600.0, value_parser = seconds, allow_negative_numbers = true)]
        checkpoint_every: f64,
    },
    /// Run a scene file and write its outputs (history, bonds, cracks, energy, walls, removed balls, the final packing, run.json, VTK).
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
        #[arg(long, value_name = "N", value_parser = thread_count, allow_negative_numbers = true)]
        threads: Option<usize>,
        /// Write DIR/checkpoint.bin (and checkpoint.json) every STEPS steps.
        #[arg(long, value_name = "STEPS", allow_negative_numbers = true)]
        checkpoint_every: Option<u64>,
        /// Continue from a checkpoint to the scene's end. Into the checkpoint's own directory the
        /// output files go on from its step (ending as an uninterrupted run's); elsewhere new files
        /// start at that step.
        #[arg(long, value_name = "CHECKPOINT")]
        resume: Option<PathBuf>,
        /// Check the scene without running it: build the model (packing, walls, bonds) with every
        /// check of a run, the timestep against the critical one included, print what it holds,
        /// and print the scene with every default filled in as TOML on standard output (save it
        /// and it runs as the original). Writes nothing.
        #[arg(long, conflicts_with_all = ["resume", "checkpoint_every"])]
        check: bool,
        /// Print nothing but errors.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Speed benchmark on settled packs (mirrors bench/peers/*.in); not a test.
    ///
    /// Without --pack: the standard suite, the packs of bench/packs (N = 2,000, 20,000 and
    /// 200,000; the last is made and saved there when settled200000.csv is absent, as --lattice
    /// makes it, in minutes), unbonded and bonded, on 1 and 2 threads, then a summary table. With
    /// --pack: that pack alone (then --lx, --ly, --h and --steps are required). With --settle: a
    /// pack (--pack or --lattice) settled and written to --write-pack, not timed.
    ///
    /// Each pack lies in a box of six planes at x = 0, LX; y = 0, LY; z = 0, H (CSV id,x,y,z,radius;
    /// R = 3 mm, 2600 kg/m3). Linear contacts kn = 2e4 N/m, ks = 1e4 N/m, mu = 0.6 for balls and
    /// walls; viscous dashpots (normal and shear ratio for restitution e = 0.5), no local damping;
    /// gravity (0, 0, -9.81) m/s2; dt = 1e-5 s; energy tracking off. Bonded runs install parallel
    /// bonds on pairs within --bond-gap (kn = 2e6 Pa/m, ks = 1e6 Pa/m, unbreakable), once for each
    /// gap of its list. Each run takes W warm-up steps, then times S steps and prints
    ///
    ///   RESULT n=<N> threads=<T> bonded=<bool> steps=<S> seconds=<s> psps=<N*S/s>
    ///          contacts=<active ball-ball contacts> bytes_per_ball=<approx. model memory per ball>
    ///          lanes=<contacts the laws evaluate at a time: 8, 4 or 1> [bond_gap=<m>, bonded runs]
    ///          [rolling_friction=<mu_r>, runs with --rolling-friction]
    ///          [hertz_shear_modulus=<G>, runs with --hertz-shear-modulus]
    ///          [periodic=xy, runs with --periodic]
    ///
    /// followed by a human-readable line.
    Bench {
        /// One pack CSV (header id,x,y,z,radius), e.g. bench/packs/settled2000.csv; without it the
        /// standard suite runs.
        #[arg(long, value_name = "PACK.csv")]
        pack: Option<PathBuf>,
        /// Box size along x [m] (with --pack).
        #[arg(long, value_name = "LX", allow_negative_numbers = true)]
        lx: Option<f64>,
        /// Box size along y [m] (with --pack).
        #[arg(long, value_name = "LY", allow_negative_numbers = true)]
        ly: Option<f64>,
        /// Box height along z [m] (with --pack).
        #[arg(long, value_name = "H", allow_negative_numbers = true)]
        h: Option<f64>,
        /// Timed steps (with --pack; the suite takes --ps / N).
        #[arg(long, value_name = "S", allow_negative_numbers = true)]
        steps: Option<u64>,
        /// Worker threads, a comma-separated list [default: 1 with --pack, 1,2 for the suite].
        #[arg(long, value_name = "T", value_delimiter = ',', value_parser = thread_count, allow_negative_numbers = true)]
        threads: Option<Vec<usize>>,
        /// Bonded runs only (with --pack: install parallel bonds on the pairs within --bond-gap).
        #[arg(long)]
        bonded: bool,
        /// Bond installation gaps of the bonded runs [m], comma-separated, a bonded run for each:
        /// pairs whose gap is at most this are bonded (0: the touching pairs alone, every contact
        /// of the pack bonded). The default is the lab's default material's.
        #[arg(
            long,
            value_name = "M",
            value_delimiter = ',',
            default_value = "0.0001",
            allow_negative_numbers = true
        )]
        bond_gap: Vec<f64>,
        /// Unbonded runs only (the suite).
        #[arg(long, conflicts_with = "bonded")]
        unbonded: bool,
        /// Rolling friction coefficient μ_r of every ball–ball and ball–wall contact (with --pack;
        /// 0: none, the peers' model): what rolling resistance costs.
        #[arg(
            long,
            value_name = "MU",
            default_value_t = 0.0,
            allow_negative_numbers = true
        )]
        rolling_friction: f64,
        /// Shear modulus G [Pa] of the Hertz–Mindlin law on every contact instead of the
        /// linear springs (with --pack; ν = 0.3; 0: the linear law, the peers' model): what the
        /// Hertz law costs. G = 5e7 keeps the benchmark's dt = 1e-5 s below the critical step
        /// (judged at overlaps of 2 % of R).
        #[arg(
            long,
            value_name = "G",
            default_value_t = 0.0,
            allow_negative_numbers = true
        )]
        hertz_shear_modulus: f64,
        /// Periodic boundaries on x and y over the box instead of its four side walls (the floor
        /// and the lid stay; with --pack, or with --settle to settle a periodic pack): what
        /// periodic boundaries cost.
        #[arg(long)]
        periodic: bool,
        /// Untimed warm-up steps.
        #[arg(
            long,
            value_name = "W",
            default_value_t = 20,
            allow_negative_numbers = true
        )]
        warmup: u64,
        /// Folder of the standard packs (the suite).
        #[arg(long, value_name = "DIR", default_value = "bench/packs", conflicts_with_all = ["pack", "lattice"])]
        packs: PathBuf,
        /// Standard pack sizes to run, comma-separated (the suite).
        #[arg(
            long,
            value_name = "N",
            value_delimiter = ',',
            default_value = "2000,20000,200000",
            conflicts_with_all = ["pack", "lattice"],
            allow_negative_numbers = true
        )]
        sizes: Vec<usize>,
        /// Particle-steps per timed run of the suite (steps = this / N, at least 20).
        #[arg(long, value_name = "X", default_value_t = 2e7, conflicts_with_all = ["pack", "lattice"], allow_negative_numbers = true)]
        ps: f64,
        /// Runs of each configuration of the suite, taking turns; the fastest counts.
        #[arg(long, value_name = "R", default_value_t = 3, conflicts_with_all = ["pack", "lattice"], allow_negative_numbers = true)]
        reps: usize,
        /// Also write the suite's results (the fastest run of each configuration) to this CSV file.
        #[arg(long, value_name = "FILE", conflicts_with_all = ["pack", "lattice"])]
        csv: Option<PathBuf>,
        /// Start from N balls (R = 3 mm) on a loose jittered lattice filling the box of --lx, --ly,
        /// --h, instead of --pack (with --settle).
        #[arg(
            long,
            value_name = "N",
            conflicts_with = "pack",
            requires = "settle",
            allow_negative_numbers = true
        )]
        lattice: Option<usize>,
        /// Settle the pack (--pack or --lattice) instead of timing it, and write it to
        /// --write-pack: half the steps falling with friction 0.2 and no local damping, half
        /// damped (local damping 0.7) with the benchmark's friction; the balls are written at
        /// rest, numbered by columns. `--lattice 200000 --lx 0.7875 --ly 0.315 --h 0.2079 --settle
        /// 30000` makes bench/packs/settled200000.csv (bench/README.md).
        #[arg(
            long,
            value_name = "STEPS",
            requires = "write_pack",
            conflicts_with_all = ["steps", "bonded", "unbonded"],
            allow_negative_numbers = true
        )]
        settle: Option<u64>,
        /// The settled pack's CSV (with --settle), written atomically.
        #[arg(
            long,
            value_name = "OUT.csv",
            requires = "settle",
            allow_negative_numbers = true
        )]
        write_pack: Option<PathBuf>,
    },
}

fn main() -> ExitCode {
    // Output piped into a reader that stops early (`soildem config shear | head`) ends the process
    // quietly, as other Unix tools do, instead of a panic on the failed write to stdout. Files
    // being written at that moment keep their `.part` names: nothing half-written looks complete.
    #[cfg(unix)]
    // SAFETY: restores the default disposition of one signal before any thread is started.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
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
            resume,
            checkpoint_every,
        } => shear_cmd::shear(&labrun::EnvelopeOptions {
            config,
            out,
            stresses: normal_stresses,
            threads,
            specimen,
            vtk,
            vtk_every: vtk_every as usize,
            quiet,
            resume,
            checkpoint_every,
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
            resume,
            checkpoint_every,
        } => triaxial_cmd::triaxial(&labrun::EnvelopeOptions {
            config,
            out,
            stresses: confining_stresses,
            threads,
            specimen,
            vtk,
            vtk_every: vtk_every as usize,
            quiet,
            resume,
            checkpoint_every,
        }),
        Command::Config { test } => config_cmd::print(matches!(test, TestKind::Shear)),
        Command::Specimen {
            test,
            config,
            out,
            quiet,
            resume,
            checkpoint_every,
        } => specimen_cmd::specimen(&specimen_cmd::SpecimenOptions {
            shear: matches!(test, TestKind::Shear),
            config,
            stem: out,
            quiet,
            resume,
            checkpoint_every,
        }),
        Command::Run {
            scene,
            out,
            threads,
            checkpoint_every,
            resume,
            check,
            quiet,
        } => run::run(&run::RunOptions {
            scene,
            out,
            threads,
            checkpoint_every,
            resume,
            check,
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
            unbonded,
            bond_gap,
            rolling_friction,
            hertz_shear_modulus,
            periodic,
            warmup,
            packs,
            sizes,
            ps,
            reps,
            csv,
            lattice,
            settle,
            write_pack,
        } => match (pack, settle, write_pack) {
            (pack, Some(steps), Some(out)) => {
                settle_pack((pack, lattice, periodic), (lx, ly, h), steps, threads, out)
            }
            (Some(pack), _, _) => bench_one_pack(
                pack,
                (lx, ly, h),
                steps,
                threads,
                (bonded, bond_gap),
                (rolling_friction, hertz_shear_modulus, periodic),
                warmup,
            ),
            (None, _, _) => only_with_pack(&[
                ("--rolling-friction", rolling_friction != 0.0),
                ("--hertz-shear-modulus", hertz_shear_modulus != 0.0),
                ("--periodic", periodic),
                ("--lx", lx.is_some()),
                ("--ly", ly.is_some()),
                ("--h", h.is_some()),
                ("--steps", steps.is_some()),
            ])
            .and_then(|_| {
                bench_suite::suite(&bench_suite::SuiteOptions {
                    packs,
                    sizes,
                    threads: threads.unwrap_or_else(|| vec![1, 2]),
                    unbonded: !bonded,
                    bonded: !unbonded,
                    bond_gaps: bond_gap,
                    particle_steps: ps,
                    warmup,
                    reps,
                    csv,
                })
            })
            .map(|_| ()),
        },
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            if e.downcast_ref::<interrupt::Interrupted>().is_some() {
                // 128 + SIGINT, as a shell reports a process stopped by Ctrl-C.
                ExitCode::from(130)
            } else {
                ExitCode::FAILURE
            }
        }
    }
}

/// Parses a `--checkpoint-every` value: a number of seconds in 0 ..= 1e9.
fn seconds(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if (0.0..=1e9).contains(&v) => Ok(v),
        _ => Err(format!(
            "`{s}` is not a number of seconds in the allowed range (0 to 1e9)"
        )),
    }
}

/// Parses a `--threads` value: a whole number in 1 ..= [`soildem_engine::MAX_THREADS`].
fn thread_count(s: &str) -> Result<usize, String> {
    let max = soildem_engine::MAX_THREADS;
    match s.trim().parse::<usize>() {
        Ok(t) if (1..=max).contains(&t) => Ok(t),
        _ => Err(format!("allowed: a whole number >= 1 and <= {max}")),
    }
}

/// An error naming the first option of `given` that was given (they apply only with `--pack`).
fn only_with_pack(given: &[(&str, bool)]) -> anyhow::Result<()> {
    match given.iter().find(|(_, g)| *g) {
        Some((key, _)) => anyhow::bail!(
            "`{key}` applies only with `--pack` (without `--pack` the standard suite runs on the \
             packs of `--packs`, with their own boxes)"
        ),
        None => Ok(()),
    }
}

/// The box of `--pack`: `--lx`, `--ly`, `--h`, each required.
fn pack_box(lx: Option<f64>, ly: Option<f64>, h: Option<f64>) -> anyhow::Result<(f64, f64, f64)> {
    let need = |key: &str, v: Option<f64>| {
        v.ok_or_else(|| {
            anyhow::anyhow!(
                "missing `{key}`: `--pack` and `--lattice` need the box (--lx, --ly, --h)"
            )
        })
    };
    Ok((need("--lx", lx)?, need("--ly", ly)?, need("--h", h)?))
}

/// `soildem bench (--pack FILE | --lattice N) --settle STEPS --write-pack OUT`: settles the pack
/// and writes it.
fn settle_pack(
    (pack, lattice, periodic): (Option<PathBuf>, Option<usize>, bool),
    (lx, ly, h): (Option<f64>, Option<f64>, Option<f64>),
    steps: u64,
    threads: Option<Vec<usize>>,
    out: PathBuf,
) -> anyhow::Result<()> {
    let (lx, ly, h) = pack_box(lx, ly, h)?;
    let threads = match threads.as_deref() {
        None => 1,
        Some(&[t]) => t,
        Some(_) => anyhow::bail!("`--settle` takes one thread count (`--threads T`)"),
    };
    let o = bench::BenchOptions {
        lx,
        ly,
        h,
        steps,
        threads,
        bonded: false,
        bond_gap: 0.0,
        warmup: 0,
        rolling_friction: 0.0,
        hertz_shear_modulus: 0.0,
        periodic,
    };
    let balls = match (pack, lattice) {
        (Some(p), _) => bench::load(&p)?,
        (None, Some(n)) => bench_pack::lattice(n, 0.003, &o)?,
        (None, None) => anyhow::bail!("`--settle` needs a pack: `--pack FILE` or `--lattice N`"),
    };
    crate::output::check_writable(&out)
        .map_err(|e| anyhow::anyhow!("invalid value for `--write-pack`: {e:#}"))?;
    bench::check_inside(&balls, &o)?;
    let n = balls.len();
    let (balls, s) = bench_pack::settle(balls, &o, steps, &mut progress::steps_bar("settling"))?;
    bench_pack::write_pack(&balls, &out)?;
    println!(
        "settled {n} balls for {steps} steps: active contacts {} after the fall, {} at the end \
         ({:.2} a ball); largest speed {:.3e} m/s, kinetic energy {:.3e} J; wrote {}",
        s.contacts.0,
        s.contacts.1,
        s.contacts.1 as f64 / n as f64,
        s.max_speed,
        s.kinetic,
        out.display()
    );
    Ok(())
}

/// `soildem bench --pack FILE`: that pack, on each thread count of `threads` (default 1).
fn bench_one_pack(
    pack: PathBuf,
    (lx, ly, h): (Option<f64>, Option<f64>, Option<f64>),
    steps: Option<u64>,
    threads: Option<Vec<usize>>,
    (bonded, bond_gaps): (bool, Vec<f64>),
    (rolling_friction, hertz_shear_modulus, periodic): (f64, f64, bool),
    warmup: u64,
) -> anyhow::Result<()> {
    if !(rolling_friction.is_finite() && rolling_friction >= 0.0) {
        anyhow::bail!("invalid value for `--rolling-friction`: {rolling_friction} (allowed: >= 0)");
    }
    if !(hertz_shear_modulus.is_finite() && hertz_shear_modulus >= 0.0) {
        anyhow::bail!(
            "invalid value for `--hertz-shear-modulus`: {hertz_shear_modulus} (allowed: >= 0 Pa; \
             0: the linear law)"
        );
    }
    let (lx, ly, h) = pack_box(lx, ly, h)?;
    let steps = steps.ok_or_else(|| anyhow::anyhow!("missing `--steps` (timed steps, >= 1)"))?;
    let mut o = bench::BenchOptions {
        lx,
        ly,
        h,
        steps,
        threads: 1,
        bonded,
        bond_gap: bench::BOND_GAP,
        warmup,
        rolling_friction,
        hertz_shear_modulus,
        periodic,
    };
    if bond_gaps.is_empty() {
        anyhow::bail!("invalid value for `--bond-gap`: empty (allowed: a list of gaps >= 0 m)");
    }
    // The pack is read once; each thread count runs on a copy.
    let balls = bench::load(&pack)?;
    for threads in threads.unwrap_or_else(|| vec![1]) {
        o.threads = threads;
        if bonded {
            for &gap in &bond_gaps {
                o.bond_gap = gap;
                bench::run_one(balls.clone(), &o)?;
            }
        } else {
            bench::run_one(balls.clone(), &o)?;
        }
    }
    Ok(())
}
