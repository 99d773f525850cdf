//! `runup solve`: run a scene, or resume a run from its checkpoint.
//!
//! A run writes `run.json` into its output directory (the scene file's path and digest and the
//! command-line overrides), so that `runup solve --resume DIR` rebuilds the same scene and
//! refuses a scene file that changed since.

use super::figures::{figures, peak_rss};
use super::folder::{fresh_folder, output_fits, own_inputs, write_safely, RunLock};
use super::lanes::LanesArg;
use super::{parallel, Error};
use crate::scene::Scene;
use crate::solve::checkpoint::{CheckpointPolicy, FILE};
use crate::solve::{run_scene_owned, RunOptions};
use crate::sph::scheme::SchemeKind;
use crate::sph::timestep::GravityLaw;
use serde::{Deserialize, Serialize};
use sha2::Digest;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Arguments of `runup solve`.
#[derive(clap::Args, Debug)]
pub struct SolveArgs {
    /// Scene file (not with --resume).
    #[arg(required_unless_present = "resume")]
    pub scene: Option<PathBuf>,
    /// Output directory (with --resume: the run's directory, default the resumed one).
    #[arg(short, long, required_unless_present = "resume")]
    pub out: Option<PathBuf>,
    /// Continue the run in DIR from its last checkpoint (DIR/checkpoint.bin).
    #[arg(long, value_name = "DIR", conflicts_with = "scene")]
    pub resume: Option<PathBuf>,
    /// Pressure scheme (overrides the scene's `[scheme] method`).
    #[arg(long, value_enum)]
    pub scheme: Option<super::SchemeArg>,
    /// Gravity-number step law, `fixed` or `depth` (overrides the scene's
    /// `[scheme.dt] gravity_law`; docs/decisions.md "Step limit by depth").
    #[arg(long, value_parser = parse_gravity_law)]
    pub gravity_law: Option<GravityLaw>,
    /// Block map from `runup partition` for a run under mpirun (default: METIS at start).
    #[arg(long)]
    pub partition: Option<PathBuf>,
    /// Run on N ≥ 1 MPI ranks (re-runs this command under mpirun).
    #[arg(long, value_parser = super::values::at_least_one())]
    pub ranks: Option<usize>,
    /// Steps between load-balance checks of a decomposed run (0: never).
    #[arg(long, default_value_t = 50)]
    pub rebalance_every: u64,
    /// Largest / mean rank load above which the blocks are split again.
    #[arg(long, default_value_t = 1.2, value_parser = super::values::ratio_at_least_one)]
    pub rebalance_threshold: f64,
    /// Particle spacing d, m (overrides the scene's `spacing`).
    #[arg(long)]
    pub res: Option<f64>,
    /// Simulated end time, s (overrides the scene's `end_time`; with --resume: extends it).
    #[arg(long)]
    pub end_time: Option<f64>,
    /// particles.h5 of `runup rasterize SCENE` at this spacing: checked to be this scene's
    /// particles (refused if the scene or the spacing changed since).
    #[arg(long)]
    pub particles: Option<PathBuf>,
    /// On a stability-monitor violation: stop with a named error, or go back to the last good
    /// sample and halve Δt (up to 4 times; one rank).
    #[arg(long, value_enum, default_value_t = crate::solve::monitor::OnInstability::Stop)]
    pub on_instability: crate::solve::monitor::OnInstability,
    /// Keep every particle in the step's arrays: no active set (by default static solids with
    /// no fluid near them are held out; the results are the same, docs/decisions.md "Active
    /// set").
    #[arg(long)]
    pub all_particles: bool,
    /// Memory the step's neighbour lists may take over all ranks, MiB (default 64, each of P
    /// ranks its P-th; 0: only where fluid is at most an eighth of the particles). More lists make a large scene's step faster, never
    /// its results different (docs/decisions.md "Active set").
    #[arg(long)]
    pub pair_list_mib: Option<usize>,
    /// Instruction set of the neighbour search's candidate test: the widest this CPU runs
    /// (auto), or a narrower one. Every set gives the same results to the bit; only the time
    /// differs (docs/decisions.md "Performance").
    #[arg(long, value_enum, default_value_t = LanesArg::Auto)]
    pub lanes: LanesArg,
    /// Checkpoint every N steps (0: not by steps).
    #[arg(long, default_value_t = 0)]
    pub checkpoint_steps: u64,
    /// Checkpoint every M minutes of wall-clock time (0: not by time).
    #[arg(long, default_value_t = 10.0, value_parser = super::values::non_negative)]
    pub checkpoint_minutes: f64,
    /// Replace the files of an earlier run in the output directory (without it a folder that
    /// holds another run's files is refused).
    #[arg(long, conflicts_with = "resume")]
    pub overwrite: bool,
}

/// What a run directory records of how it was started.
#[derive(Debug, Serialize, Deserialize)]
struct RunRecord {
    scene: PathBuf,
    scene_sha256: String,
    res: Option<f64>,
    end_time: Option<f64>,
    scheme: Option<SchemeKind>,
    #[serde(default)]
    gravity_law: Option<GravityLaw>,
}

fn parse_gravity_law(v: &str) -> Result<GravityLaw, String> {
    match v {
        "fixed" => Ok(GravityLaw::Fixed),
        "depth" => Ok(GravityLaw::Depth),
        _ => Err(format!("`{v}`: expected `fixed` or `depth`")),
    }
}

fn digest(path: &Path) -> Result<String, Error> {
    let text = std::fs::read(path)
        .map_err(|e| format!("cannot read scene file {}: {e}", path.display()))?;
    Ok(format!("{:x}", sha2::Sha256::digest(&text)))
}

/// Runs `runup solve`.
pub fn solve(a: SolveArgs) -> Result<ExitCode, Error> {
    let (record, out, resume) = match &a.resume {
        Some(dir) => {
            // A resume writes only into its own folder.
            if let Some(o) = &a.out {
                let same = o.canonicalize().ok() == dir.canonicalize().ok();
                if !same {
                    return Err(format!(
                        "--resume {} -o {}: a resume continues its run in its own folder; \
                         expected no -o (or -o {})",
                        dir.display(),
                        o.display(),
                        dir.display()
                    )
                    .into());
                }
            }
            let path = dir.join("run.json");
            let text = std::fs::read_to_string(&path)
                .map_err(|e| format!("--resume {}: no run.json ({e})", dir.display()))?;
            let mut r: RunRecord = serde_json::from_str(&text)
                .map_err(|e| format!("{}: not a runup run record ({e})", path.display()))?;
            let now = digest(&r.scene)?;
            if now != r.scene_sha256 {
                return Err(format!(
                    "--resume {}: the scene file {} changed since the run started \
                     (sha256 {} then, {now} now)",
                    dir.display(),
                    r.scene.display(),
                    r.scene_sha256
                )
                .into());
            }
            let cp = dir.join(FILE);
            if !cp.exists() {
                return Err(format!("--resume {}: no {FILE} written yet", dir.display()).into());
            }
            if let Some(t) = a.end_time {
                // A finished run's record ends at solve.json's end time: never cut it short.
                let done = std::fs::read_to_string(dir.join("solve.json"))
                    .ok()
                    .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
                    .and_then(|v| v["end_time_s"].as_f64());
                if let Some(end) = done.filter(|&end| t < end) {
                    return Err(format!(
                        "--resume {} --end-time {t}: the run already reached t = {end} s; a \
                         resume never shortens a finished record (give an end time ≥ {end} s, \
                         or start a new run into another folder)",
                        dir.display()
                    )
                    .into());
                }
                r.end_time = Some(t);
            }
            (r, dir.clone(), Some(cp))
        }
        None => {
            let scene = a.scene.clone().ok_or("a scene file is needed")?;
            let scene = std::fs::canonicalize(&scene)
                .map_err(|e| format!("cannot read scene file {}: {e}", scene.display()))?;
            let r = RunRecord {
                scene_sha256: digest(&scene)?,
                scene,
                res: a.res,
                end_time: a.end_time,
                scheme: a.scheme.map(Into::into),
                gravity_law: a.gravity_law,
            };
            (r, a.out.clone().ok_or("-o DIR is needed")?, None)
        }
    };
    let mut s = Scene::load(&record.scene)?;
    if let Some(d) = record.res {
        s.spacing = d;
    }
    if let Some(t) = record.end_time {
        s.end_time = t;
    }
    s.validate()?;
    crate::rasterize::check_memory(&s, &record.scene)?;
    let ranks = parallel::world()?;
    // A run on ranks (fresh or resumed) reads the terrain's heights by bands on every rank,
    // as the passes need them: no rank holds the window.
    let bands = (a.particles.is_none() || a.partition.is_some())
        && ranks.as_ref().is_some_and(|r| r.0.size() > 1)
        && crate::solve::Simulation::<3>::reads_bands(&s);
    super::parallel::load_terrain(&mut s, bands, ranks.as_ref())?;
    if let Some(k) = record.scheme {
        s.scheme.method = k;
    }
    if let Some(l) = record.gravity_law {
        s.scheme.dt.gravity_law = l;
    }
    crate::io::gauges::load_scene_gauges(&mut s)?;
    // A new run's scene must build (fluid, or a way for it to come in) and match its
    // particles.h5 before anything in the folder is touched: a refused scene leaves the folder
    // (and an earlier run in it) as it was.
    // On ranks, a fresh run from the scene builds by block (no process holds the whole
    // scene): a census counts it (`Census::shared`) and every rank refuses it alike.
    // With a partition file the particle file is checked through it: the partition records
    // the digest of the particles it was made from, and the run refuses one of others.
    let census = resume.is_none()
        && (a.particles.is_none() || a.partition.is_some())
        && ranks.as_ref().is_some_and(|r| r.0.size() > 1);
    let mut prepared = None;
    if census && crate::solve::Simulation::<3>::builds_by_block(&s) {
        // Every rank gets the same figures; the run takes the same census.
        let comm = &*ranks.as_ref().ok_or("no ranks")?.0;
        let digest = a.partition.is_some();
        let ((counts, total), p) = if s.dim == 2 {
            parallel::census::<2>(&s, digest, comm)?
        } else {
            parallel::census::<3>(&s, digest, comm)?
        };
        prepared = Some(p);
        crate::rasterize::no_fluid_check(&s, counts[0])?;
        output_fits(&out, &s, total)?;
    } else if resume.is_none() || a.particles.is_some() {
        if s.dim == 2 {
            let (sim, counts) = crate::solve::Simulation::<2>::from_scene(&s)?;
            crate::rasterize::no_fluid_check(&s, counts[0])?;
            output_fits(&out, &s, sim.ps.len())?;
            if let Some(file) = &a.particles {
                crate::solve::particles_check::check_particles(&sim, file)?;
            }
        } else {
            let (sim, counts) = crate::solve::Simulation::<3>::from_scene(&s)?;
            crate::rasterize::no_fluid_check(&s, counts[0])?;
            output_fits(&out, &s, sim.ps.len())?;
            if let Some(file) = &a.particles {
                crate::solve::particles_check::check_particles(&sim, file)?;
            }
        }
    }
    own_inputs(&out, &s, &record.scene)?;
    let root = ranks.as_ref().is_none_or(|r| r.0.rank() == 0);
    // Rank 0 alone takes the folder and checks the resume; every rank learns how that went,
    // so that a refusal ends every rank with an error instead of leaving the others waiting
    // for rank 0 in the run's first exchange.
    let taken = if root {
        root_takes_folder(&out, &s, &record, resume.as_deref(), a.overwrite, &ranks)
    } else {
        Ok(None)
    };
    let _lock = agree_with_root(&ranks, taken)?;
    let resumed = resume.is_some();
    let opts = RunOptions {
        out_dir: Some(out.clone()),
        progress: true,
        ranks,
        partition: a.partition,
        rebalance: crate::parallel::rebalance::RebalancePolicy {
            every: a.rebalance_every,
            threshold: a.rebalance_threshold,
        },
        checkpoint: CheckpointPolicy {
            every_steps: a.checkpoint_steps,
            every_minutes: a.checkpoint_minutes,
        },
        resume,
        on_instability: a.on_instability,
        all_particles: a.all_particles,
        pair_list_mib: a.pair_list_mib,
        lanes: a.lanes.lanes(),
        keep_shares: true,
        bands: bands.then(super::parallel::bands_reader),
        census: prepared,
    };
    // Steps per binding Δt limit (the whole record) and per count of Jacobi sweeps (this
    // process: a resumed run counts from its checkpoint on).
    let comm = opts.ranks.as_ref().map(|r| r.0.clone());
    let run = if s.dim == 2 {
        run_scene_owned::<2>(s, &opts).map(|r| figures(&r))
    } else {
        run_scene_owned::<3>(s, &opts).map(|r| figures(&r))
    };
    let (steps, wall, t, n, limits, sweeps, cost, rss_max) = match run {
        Ok(f) => f,
        // An error met by some ranks only (a file rank 0 writes) would leave the others
        // waiting for them: name it, then end every rank.
        Err(e) => match comm {
            Some(c) if c.size() > 1 => {
                eprintln!("error (rank {} of {}): {e}", c.rank(), c.size());
                c.abort(1);
                return Err(e);
            }
            _ => return Err(e),
        },
    };
    if root {
        let info = serde_json::json!({
            "particles": n,
            "steps": steps,
            "end_time_s": t,
            "wall_s": wall,
            "particle_steps_per_s": n as f64 * steps as f64 / wall.max(1e-9),
            "peak_rss_bytes": peak_rss(),
            "peak_rss_max_rank_bytes": rss_max,
            "ranks": opts.ranks.as_ref().map_or(1, |r| r.0.size()),
            "threads": rayon::current_num_threads(),
            "dt_limits": limits,
            "steps_by_sweeps": sweeps,
            "step_cost": cost,
        });
        write_safely(
            &out.join("solve.json"),
            &serde_json::to_string_pretty(&info)?,
        )?;
        if resumed {
            write_safely(
                &out.join("run.json"),
                &serde_json::to_string_pretty(&record)?,
            )?;
        }
        println!(
            "solved {} to t = {t:.4} s in {steps} steps, {wall:.1} s; output in {}",
            record.scene.display(),
            out.display()
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// What only rank 0 does before a run: takes the folder's lock (held for the run's life),
/// checks a resume's checkpoint against the scene, or makes sure a new run's folder is free,
/// and records how a new run started.
fn root_takes_folder(
    out: &std::path::Path,
    s: &crate::scene::Scene,
    record: &RunRecord,
    resume: Option<&std::path::Path>,
    overwrite: bool,
    ranks: &Option<crate::parallel::Ranks>,
) -> Result<Option<RunLock>, Error> {
    let lock = RunLock::take(out)?;
    match resume {
        // A refused resume leaves the run's files as they were.
        Some(cp) => {
            let ck = crate::solve::checkpoint::load(cp, s.dim)?;
            let nranks = ranks.as_ref().map_or(1, |r| r.0.size());
            crate::solve::checkpoint::RunIdentity::of(s, nranks).check(&ck.identity, cp)?;
            if s.end_time < ck.sim.time {
                return Err(format!(
                    "--resume: end time {} s is before the checkpoint's t = {} s (a resume \
                     never shortens the record)",
                    s.end_time, ck.sim.time
                )
                .into());
            }
        }
        None => fresh_folder(out, overwrite)?,
    }
    std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    // A new run records how it started now; a resume only once it has reached its new end
    // (a resume killed or out of disk keeps the record it started from).
    if resume.is_none() {
        write_safely(
            &out.join("run.json"),
            &serde_json::to_string_pretty(record)?,
        )?;
    }
    Ok(Some(lock))
}

/// Rank 0's outcome `taken` on every rank (collective on ranks): rank 0 returns its own
/// error, the others one that points at it.
fn agree_with_root<T>(
    ranks: &Option<crate::parallel::Ranks>,
    taken: Result<Option<T>, Error>,
) -> Result<Option<T>, Error> {
    let Some(r) = ranks.as_ref().filter(|r| r.0.size() > 1) else {
        return taken;
    };
    let mut ok = vec![u8::from(taken.is_ok())];
    r.0.broadcast(&mut ok);
    match (r.0.rank(), ok.first()) {
        (0, _) | (_, Some(1)) => taken,
        _ => Err("rank 0 refused the run's folder or its checkpoint (its error above)".into()),
    }
}
