//! Runs a scene to its end time with probes, snapshots and a progress bar.

use super::checkpoint::LoopState;
use super::probe_csv::ProbeCsv;
use super::progress::{last_good_state, progress_bar};
use super::sample::{probe_grounds, take_sample};
use super::{Simulation, SolveError};
use crate::io::snapshots::Snapshots;
use crate::scene::Scene;
use std::time::Instant;

pub use super::outcome::{RunOptions, RunResult};
pub use super::sample::Sample;

/// Builds and runs a validated scene in `D` dimensions.
pub fn run_scene<const D: usize>(
    scene: &Scene,
    opts: &RunOptions,
) -> Result<RunResult<D>, Box<dyn std::error::Error + Send + Sync>> {
    let (mut sim, counts) = Simulation::<D>::from_scene(scene)?;
    crate::rasterize::no_fluid_check(scene, counts[0])?;
    let mut st = LoopState {
        next_log: 0.1,
        hazard: opts
            .out_dir
            .as_ref()
            .and_then(|_| sim.hazard_accumulators(scene)),
        ..Default::default()
    };
    let identity =
        super::checkpoint::RunIdentity::of(scene, opts.ranks.as_ref().map_or(1, |r| r.0.size()));
    if let Some(path) = &opts.resume {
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
        sim.restore(cp.sim);
        st = cp.run;
        tracing::info!(t = sim.time, step = sim.step, file = %path.display(), "resumed");
    }
    if let Some(r) = &opts.ranks {
        match st.blocks.take().filter(|b| b.2 == r.0.size()) {
            Some((owner, edge, _)) => {
                super::dist::decompose_as(&mut sim, r.0.clone(), owner, edge)?
            }
            None => super::dist::decompose(&mut sim, r.0.clone(), opts.partition.as_deref())?,
        }
        if let Some(d) = sim.dist.as_mut() {
            d.policy = opts.rebalance;
        }
    }
    let root = sim.is_root();
    tracing::info!(
        fluid = counts[0],
        wall = counts[1],
        dummy = counts[2],
        alpha = sim.scheme.core().alpha,
        scheme = sim.scheme.kind().name(),
        dim = D,
        "scene built"
    );
    let out_dir = opts.out_dir.as_ref().filter(|_| root);
    let mut snaps = match out_dir {
        Some(dir) => Some(Snapshots::resume(dir, st.snapshots.clone())?),
        None => None,
    };
    let mut csv = match out_dir {
        Some(dir) => Some(ProbeCsv::create(&dir.join("probes.csv"), &scene.probe)?),
        None => None,
    };
    if let Some(c) = csv.as_mut() {
        for s in &st.samples {
            c.write(s)?;
        }
    }
    let bar = progress_bar(opts.progress && root, scene.end_time);
    let probe_dt = scene.probe_interval();
    let out_dt = if scene.output_interval > 0.0 {
        scene.output_interval
    } else {
        f64::INFINITY
    };
    let started = Instant::now();
    let (step0, t0, mut last_cp) = (sim.step, sim.time, Instant::now());
    let eps = 1e-12 * scene.end_time;
    let grounds = probe_grounds(scene, &sim);
    let mut line = st.runup_line.take().or_else(|| {
        scene.runup_line.then(|| {
            super::runup_line::RunupLine::new(scene.tank.lo[1], scene.tank.hi[1], scene.spacing, D)
        })
    });
    let gauge_cells: Vec<Option<usize>> = match &st.hazard {
        Some(a) => scene
            .gauge
            .iter()
            .map(|g| a.grid.index(g.at[0], g.at[1]))
            .collect(),
        None => Vec::new(),
    };
    let every = scene.hazard.every.max(1);
    if st.hazard.as_ref().is_some_and(|a| a.updates == 0) {
        super::hazard_run::hazard_update(&sim, &mut st, root);
    }
    let mut monitor = super::monitor::Monitor::new(scene);
    let halve = opts.on_instability == super::monitor::OnInstability::HalveDt && sim.dist.is_none();
    let (mut good, mut retries) = (None, 0u32);
    let mut halvings: Vec<super::monitor::Halving> = Vec::new();
    loop {
        let mut failed = None;
        let mut sample = None;
        if sim.time + eps >= st.next_probe {
            let s = take_sample(scene, &sim, &grounds);
            let (ke, rho) = (s.volume.kinetic_energy, s.volume.mean_interior_density);
            match monitor.check(&sim, ke, rho) {
                Err(e) => failed = Some(e),
                Ok(used) => sample = Some((s, used)),
            }
        }
        if sample.as_ref().is_some_and(|s| s.1 < 0.5) && halve {
            let mut ls = st.clone();
            ls.snapshots = snaps.as_ref().map_or(vec![], |s| s.written().to_vec());
            ls.runup_line = line.clone();
            good = sim.capture().map(|c| (c, ls));
        }
        if let Some((s, _)) = sample {
            if let Some(c) = csv.as_mut() {
                c.write(&s)?;
            }
            st.samples.push(s);
            if let Some(l) = line.as_mut() {
                l.sample(&sim);
            }
            if let (Some(a), false) = (&st.hazard, gauge_cells.is_empty()) {
                let mut row = vec![sim.time];
                row.extend(sim.gauge_readings(a, &gauge_cells));
                st.gauges.push(row);
            }
            // Probes are sampled at the first step at or past each probe time (with the true
            // time): they never shorten the step.
            while st.next_probe <= sim.time + eps {
                st.next_probe += probe_dt;
            }
        }
        let done = failed.is_none() && sim.time + eps >= scene.end_time;
        if failed.is_none() && (sim.time + eps >= st.next_out || done) {
            // Snapshots hold the particles in id order: the same file for any rank count.
            // (The gather is collective: every rank asks, rank 0 writes.)
            if opts.out_dir.is_some() {
                if sim.dist.is_none() {
                    // Serial: rows in id order through a 4 B/particle order, no copy.
                    if let Some(sn) = snaps.as_mut() {
                        sn.write(&sim.ps, Some(&sim.ps.id_order()), sim.time, sim.step)?;
                    }
                } else if let (Some(sn), Some((ps, _))) = (snaps.as_mut(), sim.gather_by_id()) {
                    sn.write(&ps, None, sim.time, sim.step)?;
                }
            }
            if sim.forcing.inflow.is_some() || !sim.forcing.outlets.is_empty() {
                // Collective: every rank adds its share.
                let m = sim.mass_budget();
                if root {
                    tracing::info!(
                        t = sim.time,
                        in_domain_kg = m.in_domain,
                        outflow_kg = m.outflow,
                        inflow_kg = m.inflow,
                        "mass budget"
                    );
                }
            }
            while st.next_out <= sim.time + eps {
                st.next_out += out_dt;
            }
        }
        if done {
            break;
        }
        let cap = (st.next_out.min(scene.end_time) - sim.time).max(eps);
        if failed.is_none() {
            failed = sim.advance(cap).err();
        }
        if let Some(h) = halvings.last_mut().filter(|h| h.dt_after.is_nan()) {
            // The first step not shortened to meet an output time.
            match (&failed, sim.last_dt) {
                (None, Some(d)) if d.limited_by != crate::sph::timestep::DtLimit::Output => {
                    h.dt_after = d.value;
                    tracing::info!(dt = d.value, limit = ?d.limited_by, "first step after the rollback");
                }
                _ => {}
            }
        }
        if let Some(mut e) = failed {
            let failed_time = sim.time;
            let unstable = matches!(
                e,
                SolveError::NonFinite { .. } | SolveError::Unstable { .. }
            );
            if let (true, true, Some((ss, ls))) = (
                unstable,
                retries < super::monitor::MAX_RETRIES,
                good.clone(),
            ) {
                retries += 1;
                sim.restore(ss);
                // The step the restored state takes with the old multiplier, then halved.
                let dt_before = sim.next_dt(f64::INFINITY).value;
                sim.dt_scale *= 0.5;
                tracing::warn!(
                    retry = retries,
                    back_to = sim.time,
                    dt_before,
                    dt_scale = sim.dt_scale,
                    "{}: going back to the state kept in memory at t = {:.6} s with every Δt \
                     limit × {}",
                    super::monitor::in_memory(e, sim.time),
                    sim.time,
                    sim.dt_scale
                );
                halvings.push(super::monitor::Halving {
                    failed_at: failed_time,
                    back_to: sim.time,
                    dt_before,
                    dt_after: f64::NAN,
                    dt_scale: sim.dt_scale,
                });
                st = ls;
                line = st.runup_line.take();
                if let Some(dir) = out_dir {
                    snaps = Some(Snapshots::resume(dir, st.snapshots.clone())?);
                    let mut c = ProbeCsv::create(&dir.join("probes.csv"), &scene.probe)?;
                    for s in &st.samples {
                        c.write(s)?;
                    }
                    csv = Some(c);
                }
                continue;
            }
            if let SolveError::NonFinite { last_good, .. }
            | SolveError::Unstable { last_good, .. } = &mut e
            {
                *last_good = last_good_state(opts.out_dir.as_deref(), snaps.as_ref());
            }
            bar.abandon();
            return Err(Box::new(e));
        }
        if st.hazard.is_some() && sim.step.is_multiple_of(every) {
            super::hazard_run::hazard_update(&sim, &mut st, root);
        }
        if opts.out_dir.is_some() && super::checkpoint::due(&sim, &opts.checkpoint, &last_cp, root)
        {
            super::checkpoint::write(
                &sim,
                &mut st,
                &line,
                snaps.as_ref(),
                opts.out_dir.as_deref(),
                &identity,
            )?;
            last_cp = Instant::now();
        }
        if sim.time >= st.next_log * scene.end_time && root {
            // The bar is hidden off a terminal (CI, mpirun): progress also goes to the log.
            let el = started.elapsed().as_secs_f64();
            let frac = (sim.time - t0) / (scene.end_time - t0).max(eps);
            tracing::info!(
                target: "runup::progress",
                t = sim.time,
                steps = sim.step,
                steps_per_s = (sim.step - step0) as f64 / el.max(1e-9),
                eta_s = el * (1.0 - frac) / frac.max(1e-9),
                dt = sim.last_dt.map_or(0.0, |d| d.value),
                limit = ?sim.last_dt.map(|d| d.limited_by),
                "progress {:.0} %",
                frac * 100.0
            );
            st.next_log += 0.1;
        }
        if sim.step % 50 == 0 {
            let el = started.elapsed().as_secs_f64();
            bar.set_position((sim.time / scene.end_time * 1000.0) as u64);
            bar.set_message(format!(
                "t = {:.4} s, {} steps, {:.0} steps/s, dt {:.2e} ({:?})",
                sim.time,
                sim.step,
                (sim.step - step0) as f64 / el.max(1e-9),
                sim.last_dt.map_or(0.0, |d| d.value),
                sim.last_dt.map(|d| d.limited_by)
            ));
        }
    }
    bar.finish_and_clear();
    let wall_s = started.elapsed().as_secs_f64();
    if let Some(d) = &sim.dist {
        let t = d.traffic;
        tracing::info!(
            rank = d.comm().rank(),
            ghosts = t.ghosts,
            migrated = t.migrated,
            bytes_per_step = t.bytes_sent / t.rounds.max(1),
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
    let mut runup_line = Vec::new();
    if let Some(l) = &line {
        let combined = l.combine(&sim);
        if let Some(dir) = out_dir {
            l.write(&dir.join("runup_line.csv"), &combined)?;
        }
        runup_line = combined
            .iter()
            .enumerate()
            .filter(|(_, r)| r.0.is_finite())
            .map(|(j, r)| (l.y(j), r.0, r.1))
            .collect();
    }
    if let (Some(dir), Some(a)) = (out_dir, &st.hazard) {
        crate::io::hazard_h5::write_hazard(
            &dir.join("hazard.h5"),
            a,
            &super::hazard_run::scene_maps(scene),
        )?;
        tracing::info!(
            updates = a.updates,
            cost_s = a.cost_s,
            share_of_solve = a.cost_s / wall_s.max(1e-9),
            "hazard fields"
        );
        if !scene.gauge.is_empty() {
            let names: Vec<String> = scene.gauge.iter().map(|g| g.name.clone()).collect();
            let path = dir.join("gauges.csv");
            super::hazard_run::write_gauges(&path, &names, &st.gauges, scene.hazard.clock_offset)
                .map_err(|e| SolveError::Output(format!("{}: {e}", path.display())))?;
        }
    }
    let ranks = sim.dist.as_ref().map_or(1, |d| d.comm().size());
    sim.collect();
    tracing::info!(
        steps = sim.step,
        wall_s,
        limits = ?sim.limit_counts,
        "run finished"
    );
    Ok(RunResult {
        sim,
        samples: st.samples,
        wall_s,
        counts,
        ranks,
        runup_line,
        hazard: st.hazard.filter(|_| root),
        gauges: st.gauges,
        halvings,
    })
}
