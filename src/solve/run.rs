//! Runs a scene to its end time with probes, snapshots and a progress bar.

use super::probes::{finish, finish_volume, partial, volume_partial, Combine, VolumeStats};
use super::{Simulation, SolveError};
use crate::output::{ProbeCsv, Snapshots};
use crate::particles::ParticleKind;
use crate::scene::Scene;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;
use std::time::Instant;

/// How to run.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Output directory (snapshots, XDMF, probes.csv); none = keep results in memory only.
    /// Only rank 0 writes.
    pub out_dir: Option<PathBuf>,
    /// Show a progress bar on a terminal.
    pub progress: bool,
    /// The ranks to run over (none or one rank: serial, no MPI calls).
    pub ranks: Option<crate::parallel::Ranks>,
    /// Block map from `runup partition` (default: a METIS split made at start).
    pub partition: Option<PathBuf>,
    /// When a decomposed run splits its blocks again.
    pub rebalance: crate::parallel::rebalance::RebalancePolicy,
}

/// One probe sample.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Sample {
    /// Time, s.
    pub t: f64,
    /// Probe values in scene order.
    pub probes: Vec<f64>,
    /// Volume diagnostics.
    pub volume: VolumeStats,
    /// Largest fluid speed, m/s.
    pub u_max: f64,
    /// Fluid mass in the domain, out through outlets, in through inflows, kg.
    pub mass: super::outflow::MassBudget,
}

/// A finished run.
pub struct RunResult<const D: usize> {
    /// Final state.
    pub sim: Simulation<D>,
    /// Probe samples.
    pub samples: Vec<Sample>,
    /// Wall-clock time of the time loop, s.
    pub wall_s: f64,
    /// Particle counts (fluid, wall, dummy).
    pub counts: [usize; 3],
    /// MPI ranks the run was decomposed over (1: serial).
    pub ranks: usize,
    /// The maximum run-up line (y, x, z), m, when the scene asks for it; else empty.
    pub runup_line: Vec<(f64, f64, f64)>,
}

impl<const D: usize> RunResult<D> {
    /// Total particles.
    pub fn particles(&self) -> usize {
        self.counts.iter().sum()
    }
}

/// The ground under each water-level probe (0 for the other probes), m, over all ranks.
fn probe_grounds<const D: usize>(scene: &Scene, sim: &Simulation<D>) -> Vec<f64> {
    scene
        .probe
        .iter()
        .map(|p| match p {
            crate::scene::ProbeSpec::Level { at, .. } => {
                let x = crate::math::from_xyz::<D>(*at);
                let g = super::probes::ground_at(&sim.ps, &x, scene.spacing);
                let g = sim.max_all(g);
                if g.is_finite() {
                    g
                } else {
                    // No solid column under the point: the tank floor.
                    scene.tank.lo[2]
                }
            }
            _ => 0.0,
        })
        .collect()
}

fn take_sample<const D: usize>(scene: &Scene, sim: &Simulation<D>, grounds: &[f64]) -> Sample {
    let core = sim.scheme.core();
    let u_max = sim
        .ps
        .vel
        .iter()
        .zip(&sim.ps.kind)
        .enumerate()
        .filter(|(i, (_, k))| **k == ParticleKind::Fluid && !core.is_ghost(*i))
        .map(|(_, (u, _))| crate::math::norm(u))
        .fold(0.0, f64::max);
    // Partials of every probe, then one sum and one max over ranks for all of them.
    let parts: Vec<([f64; 2], Combine)> = scene
        .probe
        .iter()
        .map(|p| partial(p, &sim.ps, &sim.grid, core, &sim.geom))
        .collect();
    let mut sums: Vec<f64> = parts
        .iter()
        .flat_map(|(v, c)| if *c == Combine::Sum { *v } else { [0.0; 2] })
        .collect();
    sums.extend(volume_partial(&sim.ps, core));
    sim.sum_all(&mut sums);
    let probes = scene
        .probe
        .iter()
        .zip(&parts)
        .enumerate()
        .map(|(k, (spec, (v, c)))| {
            let v = match c {
                Combine::Sum => [sums[2 * k], sums[2 * k + 1]],
                Combine::Max => [sim.max_all(v[0]), 0.0],
            };
            finish(spec, v) + grounds[k]
        })
        .collect();
    let n = sums.len();
    Sample {
        t: sim.time,
        probes,
        volume: finish_volume([sums[n - 4], sums[n - 3], sums[n - 2], sums[n - 1]]),
        u_max: sim.max_all(u_max),
        mass: sim.mass_budget(),
    }
}

/// Builds and runs a validated scene in `D` dimensions.
pub fn run_scene<const D: usize>(
    scene: &Scene,
    opts: &RunOptions,
) -> Result<RunResult<D>, Box<dyn std::error::Error + Send + Sync>> {
    let (mut sim, counts) = Simulation::<D>::from_scene(scene)?;
    if let Some(r) = &opts.ranks {
        super::dist::decompose(&mut sim, r.0.clone(), opts.partition.as_deref())?;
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
        Some(dir) => Some(Snapshots::create(dir)?),
        None => None,
    };
    let mut csv = match out_dir {
        Some(dir) => Some(ProbeCsv::create(&dir.join("probes.csv"), &scene.probe)?),
        None => None,
    };
    let bar = progress_bar(opts.progress && root, scene.end_time);
    let probe_dt = scene.probe_interval();
    let out_dt = if scene.output_interval > 0.0 {
        scene.output_interval
    } else {
        f64::INFINITY
    };
    let (mut next_probe, mut next_out) = (0.0, 0.0);
    let mut next_log = 0.1;
    let mut samples = Vec::new();
    let started = Instant::now();
    let eps = 1e-12 * scene.end_time;
    let grounds = probe_grounds(scene, &sim);
    let mut line = scene.runup_line.then(|| {
        super::runup_line::RunupLine::new(scene.tank.lo[1], scene.tank.hi[1], scene.spacing, D)
    });
    loop {
        if sim.time + eps >= next_probe {
            let s = take_sample(scene, &sim, &grounds);
            if let Some(c) = csv.as_mut() {
                c.write(&s)?;
            }
            samples.push(s);
            if let Some(l) = line.as_mut() {
                l.sample(&sim);
            }
            // Probes are sampled at the first step at or past each probe time (with the true
            // time): they never shorten the step.
            while next_probe <= sim.time + eps {
                next_probe += probe_dt;
            }
        }
        let done = sim.time + eps >= scene.end_time;
        if sim.time + eps >= next_out || done {
            // Snapshots hold the particles in id order: the same file for any rank count.
            // (The gather is collective: every rank asks, rank 0 writes.)
            if opts.out_dir.is_some() {
                if let (Some(sn), Some((ps, _))) = (snaps.as_mut(), sim.gather_by_id()) {
                    sn.write(&ps, sim.time, sim.step)?;
                }
            }
            if sim.inflow.is_some() || !sim.outlets.is_empty() {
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
            while next_out <= sim.time + eps {
                next_out += out_dt;
            }
        }
        if done {
            break;
        }
        let cap = (next_out.min(scene.end_time) - sim.time).max(eps);
        if let Err(mut e) = sim.advance(cap) {
            if let SolveError::NonFinite { last_good, .. } = &mut e {
                *last_good = snaps
                    .as_ref()
                    .and_then(|s| s.last_path())
                    .map(|p| p.display().to_string())
                    .unwrap_or_else(|| "none written (no output directory)".into());
            }
            bar.abandon();
            return Err(Box::new(e));
        }
        if sim.time >= next_log * scene.end_time && root {
            // The bar is hidden off a terminal (CI, mpirun): progress also goes to the log.
            let el = started.elapsed().as_secs_f64();
            let frac = sim.time / scene.end_time;
            tracing::info!(
                t = sim.time,
                steps = sim.step,
                steps_per_s = sim.step as f64 / el.max(1e-9),
                eta_s = el * (1.0 - frac) / frac.max(1e-9),
                dt = sim.last_dt.map_or(0.0, |d| d.value),
                limit = ?sim.last_dt.map(|d| d.limited_by),
                "progress {:.0} %",
                frac * 100.0
            );
            next_log += 0.1;
        }
        if sim.step % 50 == 0 {
            let el = started.elapsed().as_secs_f64();
            bar.set_position((sim.time / scene.end_time * 1000.0) as u64);
            bar.set_message(format!(
                "t = {:.4} s, {} steps, {:.0} steps/s, dt {:.2e} ({:?})",
                sim.time,
                sim.step,
                sim.step as f64 / el.max(1e-9),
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
        samples,
        wall_s,
        counts,
        ranks,
        runup_line,
    })
}

fn progress_bar(show: bool, end: f64) -> ProgressBar {
    if !show {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(1000);
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {percent:>3}% ETA {eta} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    tracing::info!(end_time = end, "solving");
    bar
}
