//! Runs a scene to its end time: a loop of named parts, the recorder (probes, snapshots,
//! gauges: `recorder.rs`), the rollback (`rollback.rs`), the hazard fields, the checkpoint and
//! the progress (`progress.rs`).

use super::checkpoint::LoopState;
use super::progress::{last_good_state, Progress};
use super::recorder::Recorder;
use super::rollback::Rollback;
use super::{Simulation, SolveError};
use crate::scene::Scene;
use std::time::Instant;

pub use super::outcome::{BandReader, Prepared, RunOptions, RunResult};
pub use super::sample::Sample;

/// Builds and runs a validated scene in `D` dimensions.
pub fn run_scene<const D: usize>(
    scene: &Scene,
    opts: &RunOptions,
) -> Result<RunResult<D>, Box<dyn std::error::Error + Send + Sync>> {
    run_scene_owned(scene.clone(), opts)
}

/// [`run_scene`] of a scene it may drop: a rank that reads the terrain's heights by bands
/// (`opts.bands`) runs on with the scene its build made for them.
pub fn run_scene_owned<const D: usize>(
    whole: Scene,
    opts: &RunOptions,
) -> Result<RunResult<D>, Box<dyn std::error::Error + Send + Sync>> {
    let scene = &whole;
    let nranks = opts.ranks.as_ref().map_or(1, |r| r.0.size());
    let identity = super::checkpoint::RunIdentity::of(scene, nranks);
    let mut head = match &opts.resume {
        Some(path) => Some(read_head::<D>(scene, path, &identity)?),
        None => None,
    };
    // A decomposed run builds by block (no rank holds the whole scene; a partition file is
    // checked against the census's digest) and resumes from its share of the checkpoint's
    // parts; a forcing set up from the whole set, or a checkpoint of one file, builds the
    // whole scene on every rank first.
    let by_block = Simulation::<D>::builds_by_block(scene)
        && head.as_ref().is_none_or(|(cp, _)| !cp.parts.is_empty());
    let mut local = None;
    let (mut sim, counts) = match opts.ranks.as_ref().filter(|r| r.0.size() > 1 && by_block) {
        Some(r) => {
            let split = match &head {
                None => opts
                    .partition
                    .as_deref()
                    .map_or(super::build::Split::Metis, super::build::Split::File),
                Some((cp, _)) => match cp.run.blocks.clone().filter(|b| b.2 == nranks) {
                    Some((owner, edge, _)) => super::build::Split::Map(owner, edge),
                    None => super::build::Split::Metis,
                },
            };
            let bands = opts.bands.as_ref();
            let census = opts.census.as_ref().filter(|_| head.is_none());
            let (sim, counts, banded) =
                Simulation::<D>::from_scene_bands(scene, r.0.clone(), split, bands, census)?;
            local = banded;
            (sim, counts)
        }
        None => Simulation::<D>::from_scene(scene)?,
    };
    // A rank that reads the heights by bands runs on with them (the maps' ground, the
    // loads' bases); its identity is the whole window's, as every rank's.
    let scene = match local {
        Some(banded) => {
            drop(whole);
            banded
        }
        None => whole,
    };
    let scene = &scene;
    let identity = super::checkpoint::RunIdentity::of(scene, nranks);
    crate::rasterize::no_fluid_check(scene, counts[0])?;
    sim.enable_loads(scene);
    if sim.dist.is_some() && opts.out_dir.is_some() && scene.hazard.every > 0 {
        // Built by block: the hazard cells' owners first (on as many ranks as a checkpoint's,
        // its own), so that each rank's accumulators cover its window only.
        sim.own_columns(&super::hazard_run::grid_of(scene));
    }
    let mut st = LoopState {
        next_log: 0.1,
        hazard: opts
            .out_dir
            .as_ref()
            .and_then(|_| sim.hazard_accumulators(scene)),
        ..Default::default()
    };
    // The maps' ground came through the bands: a band that could not be read ends the run.
    if let Some(e) = scene
        .terrain
        .as_ref()
        .and_then(|t| t.bands.as_ref()?.error())
    {
        return Err(format!("the terrain's heights: {e}").into());
    }
    if let Some((mut cp, path)) = head.take() {
        let dir = path.parent().unwrap_or(std::path::Path::new("."));
        // A decomposed run's head keeps the accumulators' scalars and its parts the cells:
        // this process's go into fresh accumulators.
        let mut fresh = if cp.parts.is_empty() {
            None
        } else {
            st.hazard.take().map(|mut a| {
                if let Some(h) = &cp.run.hazard {
                    a.updates = h.updates;
                    a.cost_s = h.cost_s;
                    if h.updates > 0 {
                        a.h0 = vec![0.0; a.grid.len()];
                    }
                }
                a
            })
        };
        if sim.dist.is_some() {
            let part = super::restart::parts::share(&sim, dir, &cp);
            // Every rank learns whether all read theirs, so that none waits for one that
            // stopped.
            let failed = sim.max_all(if part.is_err() { 1.0 } else { 0.0 }) > 0.0;
            let part = part?;
            if failed {
                return Err(format!(
                    "--resume {}: another rank could not read its part of the checkpoint",
                    path.display()
                )
                .into());
            }
            let total = cp.parts.iter().map(|r| r.particles).sum();
            if let Some(a) = fresh.as_mut() {
                crate::parallel::columns::set_fields(a, part.cells());
            }
            sim.restore_share(cp.sim, part, total);
        } else {
            cp.sim.particles = super::restart::parts::whole(dir, &mut cp, D, fresh.as_mut())?;
            sim.restore(cp.sim);
        }
        if fresh.is_some() {
            cp.run.hazard = fresh;
        }
        st = cp.run;
        tracing::info!(t = sim.time, step = sim.step, file = %path.display(), "resumed");
    }
    if let Some(r) = opts.ranks.as_ref().filter(|_| sim.dist.is_none()) {
        match st.blocks.take().filter(|b| b.2 == r.0.size()) {
            Some((owner, edge, _)) => {
                super::dist::decompose_as(&mut sim, r.0.clone(), owner, edge)?
            }
            None => super::dist::decompose(&mut sim, r.0.clone(), opts.partition.as_deref())?,
        }
    }
    if let Some(d) = sim.dist.as_mut() {
        d.policy = opts.rebalance;
        if opts.resume.is_some() {
            // The load checks keep the uninterrupted run's schedule: one per sort, the split's
            // first, then each step's (`parallel/rebalance.rs`).
            d.traffic.checks = sim.step + 1;
        }
    }
    sim.loads_on_root_only();
    if let (Some(a), true) = (
        &st.hazard,
        sim.dist.is_some() && sim.owned_cells().is_none(),
    ) {
        // Decomposed after it was built whole: the cells' owners now, the accumulators cut
        // to this rank's window.
        let grid = a.grid.clone();
        sim.own_columns(&grid);
        st.hazard = st.hazard.take().map(|a| sim.window_hazard(a));
    }
    if !opts.all_particles {
        sim.enable_active_set();
    }
    if let Some(mib) = opts.pair_list_mib {
        sim.set_pair_list_budget(mib.saturating_mul(1 << 20));
    }
    if let Some(lanes) = opts.lanes {
        sim.set_lanes(lanes);
    }
    let root = sim.is_root();
    tracing::info!(
        fluid = counts[0],
        wall = counts[1],
        dummy = counts[2],
        alpha = sim.scheme.core().alpha,
        scheme = sim.scheme.kind().name(),
        dim = D,
        lanes = sim.grid.lanes().name(),
        "scene built"
    );
    let mut rec = Recorder::open(scene, opts.out_dir.as_deref(), &sim, &mut st)?;
    let progress = Progress::start(opts.progress && root, &sim, scene.end_time);
    let mut last_cp = Instant::now();
    let every = scene.hazard.every.max(1);
    if st.hazard.as_ref().is_some_and(|a| a.updates == 0) {
        super::hazard_run::hazard_update(&sim, &mut st, root);
    }
    let mut monitor = super::monitor::Monitor::new(scene);
    let mut rollback = Rollback::new(opts.on_instability, &sim);
    // A step taken since the start or the last checkpoint (none is written of a state that
    // was just read from one).
    let mut stepped = false;
    loop {
        // The probes, checked by the monitor; the state kept for a rollback.
        let mut failed = None;
        if rec.sample_due(&sim, &st) {
            let s = rec.sample(&sim);
            let (ke, rho) = (s.volume.kinetic_energy, s.volume.mean_interior_density);
            match monitor.check(&sim, ke, rho) {
                Err(e) => failed = Some(e),
                Ok(used) => {
                    rollback.keep(&sim, used, || rec.keep(&st));
                    rec.record(&sim, &mut st, s)?;
                    rec.record_loads(&mut sim, &mut st)?;
                }
            }
        }
        // Snapshots at the output times and at the end.
        let done = failed.is_none() && rec.at_end(&sim);
        if failed.is_none() && rec.output_due(&sim, &st, done) {
            rec.output(&sim, &mut st)?;
        }
        if done {
            break;
        }
        // The checkpoint, after the sample and the snapshot of this state are on record: a
        // resume then starts with the step, from the particles in any order (the step sorts
        // them first), and takes no sample of a state the run had sampled already (a sum in
        // id order differs from the step's order in its last bit).
        if failed.is_none()
            && stepped
            && opts.out_dir.is_some()
            && super::checkpoint::due(&sim, &opts.checkpoint, &last_cp, root)
        {
            // A decomposed run's parts carry each rank's hazard cells: nothing is gathered.
            super::restart::parts::write(
                &sim,
                &mut st,
                &rec.line,
                rec.snaps.as_ref(),
                opts.out_dir.as_deref(),
                &identity,
            )?;
            last_cp = Instant::now();
            stepped = false;
        }
        // The step, and the way back when it fails.
        if failed.is_none() {
            failed = sim.advance(rec.step_cap(&sim, &st)).err();
            stepped = true;
        }
        rollback.note_step(&sim, &failed);
        if let Some(e) = failed {
            match rollback.recover(&mut sim, e) {
                Ok(ls) => {
                    st = ls;
                    rec.reopen(&mut st)?;
                    continue;
                }
                Err(mut e) => {
                    if let SolveError::NonFinite { last_good, .. }
                    | SolveError::Unstable { last_good, .. } = &mut e
                    {
                        *last_good = last_good_state(opts.out_dir.as_deref(), rec.snaps.as_ref());
                    }
                    progress.abandon();
                    return Err(Box::new(e));
                }
            }
        }
        // Hazard fields, progress.
        if st.hazard.is_some() && sim.step.is_multiple_of(every) {
            super::hazard_run::hazard_update(&sim, &mut st, root);
        }
        progress.update(&sim, &mut st);
    }
    let wall_s = progress.finish();
    if let Some(d) = &sim.dist {
        let (t, c) = (d.traffic, d.comm().counters());
        let steps = t.rounds.max(1);
        tracing::info!(
            rank = d.comm().rank(),
            peers = d.peers().len(),
            ghosts = t.ghosts,
            migrated = t.migrated,
            messages_per_step = c.messages / steps,
            bytes_per_step = c.bytes / steps,
            collectives_per_step = c.collectives / steps,
            repartitions = t.repartitions,
            "exchange"
        );
    }
    // Collective: before the state is gathered.
    let budget = sim.mass_budget();
    tracing::info!(
        in_domain_kg = budget.in_domain,
        outflow_kg = budget.outflow,
        inflow_kg = budget.inflow,
        "mass budget"
    );
    // Each rank writes the tile of its own hazard cells where it keeps its share; else rank 0
    // gathers them for the result (`runup verify`) and writes hazard.h5.
    let tiles = opts.keep_shares && sim.owned_cells().is_some();
    if let (Some(a), false) = (st.hazard.as_mut(), tiles) {
        sim.gather_hazard(a);
    }
    let runup_line = rec.finish(&sim, &st, wall_s, tiles)?;
    // Each rank's own peak, its snapshots', checkpoints' and maps' writes included; the
    // largest over ranks (collective).
    let rss = crate::io::proc_kib("/proc/self/status", "VmHWM:").unwrap_or(0.0);
    let peak_rss_max = sim.max_all(rss);
    if let Some(d) = &sim.dist {
        tracing::info!(
            rank = d.comm().rank(),
            owned = d.owned(),
            peak_rss_mb = rss / 1e6,
            "rank memory"
        );
    }
    if let (Some(l), Some(p), true) = (&sim.loads, &sim.scheme.core().loads, root) {
        let cost = l.cost_s + p.seconds;
        tracing::info!(
            bodies = l.bodies.list.len(),
            pass_s = p.seconds,
            sums_s = l.cost_s,
            rows = st.forces.len(),
            cost_s = cost,
            share_of_solve = cost / wall_s.max(1e-9),
            "loads on bodies"
        );
    }
    let ranks = sim.dist.as_ref().map_or(1, |d| d.comm().size());
    // Collective: the work of every rank's steps, before the decomposition ends.
    let mut w = [
        sim.work.fluid_particle_steps as f64,
        sim.work.array_particle_steps as f64,
        sim.dormant() as f64,
    ];
    sim.sum_all(&mut w);
    sim.work = super::StepWork {
        fluid_particle_steps: w[0] as u64,
        array_particle_steps: w[1] as u64,
    };
    if !opts.keep_shares {
        sim.collect();
    }
    tracing::info!(
        steps = sim.step,
        wall_s,
        limits = ?sim.limit_counts,
        "run finished"
    );
    let bodies = sim
        .loads
        .as_ref()
        .map_or(Vec::new(), |l| l.bodies.list.clone());
    Ok(RunResult {
        sim,
        samples: st.samples,
        wall_s,
        counts,
        ranks,
        held_out: w[2] as u64,
        runup_line,
        hazard: st.hazard.filter(|_| root),
        gauges: st.gauges,
        forces: st.forces,
        bodies,
        halvings: rollback.halvings,
        peak_rss_max_bytes: peak_rss_max as u64,
    })
}

/// The checkpoint head at `path`, checked against this run's `identity` and end time.
fn read_head<const D: usize>(
    scene: &Scene,
    path: &std::path::Path,
    identity: &super::checkpoint::RunIdentity,
) -> Result<
    (super::checkpoint::Checkpoint, std::path::PathBuf),
    Box<dyn std::error::Error + Send + Sync>,
> {
    let cp = super::checkpoint::load(path, D)?;
    identity.check(&cp.identity, path)?;
    if scene.end_time < cp.sim.time {
        return Err(format!(
            "--resume {}: end time {} s is before the checkpoint's t = {} s (a resume never \
             shortens the record; give an end time ≥ {} s)",
            path.display(),
            scene.end_time,
            cp.sim.time,
            cp.sim.time
        )
        .into());
    }
    Ok((cp, path.to_path_buf()))
}
