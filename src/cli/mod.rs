//! The `runup` command line: clap arguments turned into validated configurations.

mod checks;
mod parallel;
mod solve;

use crate::sph::scheme::SchemeKind;
use crate::verify::Case;
use clap::{Parser, Subcommand};
use std::ffi::OsString;
use std::path::PathBuf;
use std::process::ExitCode;

/// runup: tsunami run-up simulation with stabilized explicit incompressible SPH.
#[derive(Parser, Debug)]
#[command(name = "runup", version, about)]
pub struct Cli {
    /// More log output (-v info, -vv debug). RUST_LOG overrides.
    #[arg(short, long, action = clap::ArgAction::Count, global = true)]
    verbose: u8,
    /// Rayon threads, ≥ 1 (default: all cores).
    #[arg(long, global = true, value_parser = at_least_one())]
    threads: Option<usize>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run a lab scene (TOML) and write HDF5 snapshots + XDMF and probes.csv.
    Solve(solve::SolveArgs),
    /// The stability matrix: stiff and extreme cases with their outcomes (stability.md/json);
    /// with --map, the stability map over depth and gravity number (stability_map.md/json/png).
    Stability {
        /// Output directory.
        #[arg(long, default_value = "target/stability")]
        out: PathBuf,
        /// Measure the (H/d, G) stability map instead of the matrix.
        #[arg(long)]
        map: bool,
        /// With --map: re-judge and re-draw a stored stability_map.json, measuring only the
        /// cells it lacks.
        #[arg(long, requires = "map")]
        from: Option<PathBuf>,
    },
    /// One site run against a reference run (level folders with run/ and maps/): inundated
    /// area, gauge h_max and arrival, JSON; exit 1 when a bound is missed.
    Compare {
        /// The reference level folder (e.g. runs/seaside/0.1 of a run at the fixed step).
        reference: PathBuf,
        /// The level folder to compare.
        run: PathBuf,
    },
    /// The resolution sweep's report: table, observed order and GCI, PNG (after `make sweep`).
    Sweep {
        /// runs/<site>: one folder per spacing.
        site_runs: PathBuf,
        /// Spacings, m, e.g. "4 2 1".
        #[arg(long)]
        res: String,
        /// Output directory.
        #[arg(short, long)]
        out: PathBuf,
    },
    /// Stage 4: the hazard maps of a finished run (hazard.h5) as GeoTIFFs in the DEM's CRS
    /// (h, s, hss, arrival_time, tmax_h, eta), PNG quicklooks and summary.json.
    Extract {
        /// The run's output directory.
        run: PathBuf,
        /// Directory for the maps.
        #[arg(short, long)]
        out: PathBuf,
        /// Extract settings (TOML: `products`, `quicklooks`). Default: every product.
        #[arg(long)]
        settings: Option<PathBuf>,
    },
    /// Stage 2: split the particle cells of particles.h5 (or of a lab scene) into one part per
    /// rank with METIS; write partition.h5 and print edge cut, imbalance and halo size.
    Partition {
        /// particles.h5 of `rasterize`, or a scene (.toml).
        input: PathBuf,
        /// Parts (MPI ranks), ≥ 1. With 1 the stage does nothing.
        #[arg(long, value_parser = at_least_one())]
        parts: usize,
        /// Output file (default: partition.h5 next to the input).
        #[arg(short, long)]
        out: Option<PathBuf>,
    },
    /// Stage 1: DEM + building footprints of a site (TOML) → wall, dummy and fluid particles in
    /// DIR/particles.h5 (and DIR/rasterize.json).
    Rasterize {
        /// The scene (tank, terrain, water, forcing).
        site: PathBuf,
        /// Particle spacing d, m (default: the site's `spacing`).
        #[arg(long)]
        res: Option<f64>,
        /// Output directory.
        #[arg(short, long, default_value = "runs/rasterize")]
        out: PathBuf,
        /// Print the particle counts per kind and the memory the solve will need; write nothing.
        #[arg(long)]
        dry_run: bool,
    },
    /// Run a verification case and write <case>.json and <case>.png.
    Verify {
        /// Which case.
        #[arg(value_enum)]
        case: Case,
        /// Output directory.
        #[arg(long, default_value = "target/verify")]
        out: PathBuf,
        /// Particle spacing d, m (default per case).
        #[arg(long)]
        res: Option<f64>,
        /// Reference-data directory (default: the repository's data-samples/).
        #[arg(long)]
        data: Option<PathBuf>,
        /// Pressure scheme.
        #[arg(long, value_enum, default_value = "eisph")]
        scheme: SchemeKind,
        /// Run on N ≥ 1 MPI ranks (re-runs this command under mpirun; the JSON is the same).
        #[arg(long, value_parser = at_least_one())]
        ranks: Option<usize>,
    },
    /// Error against run time for the three schemes on the 2-D dam break and SPHERIC Test 2;
    /// writes report.md, report.json and error_vs_time_<case>.png.
    Report {
        /// Output directory.
        #[arg(long, default_value = "target/report")]
        out: PathBuf,
        /// Resolutions as L/d, comma-separated.
        #[arg(long, value_delimiter = ',', default_value = "20,30,50")]
        levels: Vec<f64>,
        /// SPHERIC Test 2 spacings d, m, comma-separated; "none" leaves the case out.
        #[arg(long, value_delimiter = ',', default_value = "0.06,0.05,0.04")]
        spheric_res: Vec<String>,
        /// Schemes, comma-separated.
        #[arg(
            long,
            value_enum,
            value_delimiter = ',',
            default_value = "eisph,wcsph,isph"
        )]
        schemes: Vec<SchemeKind>,
        /// Leave out the EISPH Δt and α sweep.
        #[arg(long)]
        no_sweep: bool,
    },
    /// Measure particle-steps per second and peak bytes per particle; write JSON.
    Bench {
        /// Output JSON file.
        #[arg(long, default_value = "target/bench.json")]
        out: PathBuf,
        /// Fewer steps (for smoke tests).
        #[arg(long)]
        quick: bool,
    },
    /// The rasterize throughput measurement in this process (used by `bench`).
    #[command(hide = true)]
    BenchRaster {
        /// d = 2 m instead of 1 m.
        #[arg(long)]
        quick: bool,
    },
    /// The bench's comparison case (KO dam break at L = 1 m) in this process (used by `bench`).
    #[command(hide = true)]
    BenchKo {
        /// Particle spacing, m.
        #[arg(long, default_value_t = 0.01)]
        res: f64,
        /// Simulated time, s.
        #[arg(long, default_value_t = 1.0)]
        end_time: f64,
        /// Reference data folder (holds dambreak/).
        #[arg(long, default_value = concat!(env!("CARGO_MANIFEST_DIR"), "/data-samples"))]
        data_dir: PathBuf,
    },
    /// One benchmark configuration in this process (used by `bench`).
    #[command(hide = true)]
    BenchOne {
        /// 2 or 3.
        #[arg(long)]
        dim: usize,
        /// Target fluid particle count.
        #[arg(long)]
        particles: usize,
        /// Steps to time.
        #[arg(long)]
        steps: u64,
    },
}

fn init_logging(verbose: u8) {
    // Off a terminal (make, CI, a log file) the progress bar is hidden, so the long stages'
    // periodic progress lines (target `runup::progress`) are shown without `-v`.
    let quiet = if std::io::IsTerminal::is_terminal(&std::io::stderr()) {
        "warn"
    } else {
        "warn,runup::progress=info"
    };
    let level = match verbose {
        0 => quiet,
        1 => "info",
        _ => "debug",
    };
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new(level));
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .try_init();
}

/// Runs the CLI with the given arguments; returns the process exit code.
pub fn run<I: IntoIterator<Item = OsString>>(args: I) -> ExitCode {
    let cli = match Cli::try_parse_from(args) {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() {
                ExitCode::from(2)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    init_logging(cli.verbose);
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(n) = cli.threads {
        builder = builder.num_threads(n);
    }
    let pool = match builder.build() {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: cannot start {:?} threads: {e}", cli.threads);
            return ExitCode::from(2);
        }
    };
    match pool.install(|| dispatch(cli.command)) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}

use crate::Error;

/// A count that must be at least 1 (threads, ranks, parts): 0 is refused by name.
pub(crate) fn at_least_one() -> clap::builder::RangedU64ValueParser<usize> {
    clap::builder::RangedU64ValueParser::<usize>::new().range(1..)
}

fn dispatch(cmd: Command) -> Result<ExitCode, Error> {
    match cmd {
        Command::Solve(solve::SolveArgs { ranks: Some(n), .. })
        | Command::Verify { ranks: Some(n), .. }
            if n > 1 && crate::parallel::launched_ranks().is_none() =>
        {
            parallel::respawn(n)
        }
        Command::Partition { input, parts, out } => {
            let out = out.unwrap_or_else(|| crate::partition::default_out(&input));
            crate::partition::partition(&input, parts, &out)
        }
        Command::Solve(args) => solve::solve(args),
        Command::Compare { reference, run } => crate::extract::compare::run(&reference, &run),
        Command::Stability { out, map, from } => checks::stability(&out, map, from.as_deref()),
        Command::Sweep {
            site_runs,
            res,
            out,
        } => crate::extract::sweep::sweep(&site_runs, &res, &out),
        Command::Extract { run, out, settings } => {
            crate::extract::extract(&run, &out, settings.as_deref())
        }
        Command::Rasterize {
            site,
            res,
            out,
            dry_run,
        } => {
            let s = crate::rasterize::rasterize(&site, res, &out, dry_run)?;
            println!("{}", serde_json::to_string_pretty(&s)?);
            Ok(ExitCode::SUCCESS)
        }
        Command::Verify {
            case,
            out,
            res,
            data,
            scheme,
            ..
        } => checks::verify(case, &out, res, data, scheme),
        Command::Report {
            out,
            levels,
            schemes,
            no_sweep,
            spheric_res,
        } => checks::report(&out, levels, schemes, no_sweep, &spheric_res),
        Command::Bench { out, quick } => {
            crate::bench::run_all(&out, quick)?;
            Ok(ExitCode::SUCCESS)
        }
        Command::BenchRaster { quick } => {
            println!(
                "{}",
                serde_json::to_string(&crate::bench::raster::run(quick))?
            );
            Ok(ExitCode::SUCCESS)
        }
        Command::BenchKo {
            res,
            end_time,
            data_dir,
        } => {
            let r = crate::bench::ko::run(&data_dir, res, end_time)?;
            println!("{}", serde_json::to_string(&r)?);
            Ok(ExitCode::SUCCESS)
        }
        Command::BenchOne {
            dim,
            particles,
            steps,
        } => {
            let ranks = parallel::world()?;
            let root = ranks.as_ref().is_none_or(|r| r.0.rank() == 0);
            let r = crate::bench::run_one(dim, particles, steps, ranks)?;
            if root {
                println!("{}", serde_json::to_string(&r)?);
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}
