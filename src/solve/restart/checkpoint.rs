//! Checkpoints: the whole state of a run in one file, so that `runup solve --resume DIR`
//! continues it bit for bit.
//!
//! The step sorts the particles by (cell, id) before it computes anything and a decomposed run
//! gives the serial result bit for bit, so the state is the particle set in id order plus the
//! scalars that carry from one step to the next (time, step, the last step's speed and
//! acceleration maxima and eddy viscosity for Δt, the inflow buffer, counters) and the run
//! loop's own state (next probe and output times, samples, snapshots, run-up line, hazard
//! accumulators). A serial run writes it all to `checkpoint.bin`; a decomposed run writes
//! each rank's particles to a part of its own and rank 0 the rest to `checkpoint.bin`, which
//! names the parts and their digests ([`super::parts`]). Every file goes through a temporary
//! renamed over the last one, so a kill during the write keeps the previous checkpoint. The
//! frame ([`super::framed`]): the magic `RUNUPCK8`, the SHA-256 of the body, then the bincode
//! encoding of [`Checkpoint`]. A damaged file fails the checksum; a checkpoint of another
//! scene, spacing or dimension fails its [`RunIdentity`].

pub use super::part::{Part, PartRef};
use crate::forcing::inflow::InflowState;
use crate::forcing::source::SourcesState;
use crate::solve::sample::Sample;
use crate::solve::Simulation;
use crate::sph::timestep::Dt;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

pub use crate::solve::identity::{CheckpointError, RunIdentity};

const MAGIC: &[u8; 8] = b"RUNUPCK8";

/// File name of the checkpoint inside a run directory.
pub const FILE: &str = "checkpoint.bin";

/// When a run writes a checkpoint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CheckpointPolicy {
    /// Every this many steps (0: not by steps). Default 0.
    pub every_steps: u64,
    /// Every this many minutes of wall-clock time (0: not by time), min. Default 10.
    pub every_minutes: f64,
}

impl Default for CheckpointPolicy {
    fn default() -> Self {
        Self {
            every_steps: 0,
            every_minutes: 10.0,
        }
    }
}

impl CheckpointPolicy {
    /// No checkpoints.
    pub const NEVER: Self = Self {
        every_steps: 0,
        every_minutes: 0.0,
    };
}

/// The particles and the scalars of a [`Simulation`] that carry over a step.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SimState {
    /// Dimension of the positions.
    pub dim: usize,
    /// Simulated time, s.
    pub time: f64,
    /// Steps taken.
    pub step: u64,
    last_dt: Option<Dt>,
    limit_counts: BTreeMap<String, u64>,
    max_inside: usize,
    corrections: u64,
    removed: u64,
    u_max: f64,
    a_max: f64,
    nu_t_max: f64,
    inflow: Option<InflowState>,
    sources: Option<SourcesState>,
    /// Particles in id order with their flags (empty where a decomposed run wrote them in
    /// parts, [`super::parts`]).
    pub particles: Part,
    /// Fluid particles found inside a solid in the last step (the monitor's penetration share).
    inside: usize,
    /// Δt multiplier left by `--on-instability halve-dt` retries (1: none).
    dt_scale: f64,
    /// The open window of the loads on bodies: its start (s) and its impulse over every rank.
    loads: Option<(f64, crate::loads::Impulses)>,
}

/// The run loop's own state.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct LoopState {
    /// Next probe time, s.
    pub next_probe: f64,
    /// Next output time, s.
    pub next_out: f64,
    /// Next progress log, fraction of the end time.
    pub next_log: f64,
    /// Probe samples so far.
    pub samples: Vec<Sample>,
    /// Snapshots written.
    pub snapshots: Vec<crate::io::snapshots::Snap>,
    /// Run-up line so far.
    pub runup_line: Option<crate::solve::runup_line::RunupLine>,
    /// Hazard accumulators so far.
    pub hazard: Option<crate::hazard::Accumulators>,
    /// Gauge rows so far.
    pub gauges: Vec<Vec<f64>>,
    /// The block map of a decomposed run (owner per block, block edge m, rank count), so that
    /// a resumed run splits the particles as the run did (sums over ranks then add in the
    /// same order).
    pub blocks: Option<(Vec<u32>, f64, usize)>,
    /// The loads' rows so far (rank 0).
    pub forces: Vec<crate::loads::ForceRow>,
    /// Checkpoints written so far (a decomposed run's parts alternate between two
    /// generations by it, [`super::parts`]).
    pub checkpoints: u64,
}

/// Everything a resumed run needs.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Checkpoint {
    /// Which run wrote it.
    pub identity: RunIdentity,
    /// The simulation.
    pub sim: SimState,
    /// The run loop.
    pub run: LoopState,
    /// A decomposed run's parts, one per rank in rank order (empty: the particles are in
    /// `sim`).
    pub parts: Vec<PartRef>,
}

impl<const D: usize> Simulation<D> {
    /// The state, gathered in id order on rank 0 (collective; `None` on other ranks).
    pub fn capture(&self) -> Option<SimState> {
        let (loads, nu_t_max) = self.capture_totals();
        let part = match self.dist {
            // One process: its share is the whole, in one copy.
            None => self.share_part(),
            Some(_) => {
                let (ps, flags) = self.gather_by_id()?;
                Part::of(&ps, flags)
            }
        };
        Some(self.state_with(part, loads, nu_t_max))
    }

    /// The collective figures of a state: the loads' open window over every rank (rank 0)
    /// and the largest eddy viscosity.
    pub(super) fn capture_totals(&self) -> (Option<(f64, crate::loads::Impulses)>, f64) {
        let nu_t_max = self.nu_t_max();
        let loads = self
            .load_totals()
            .zip(self.loads.as_ref())
            .map(|(a, l)| (l.window_start, a));
        (loads, nu_t_max)
    }

    /// The state with `particles` and the collective figures given.
    pub(super) fn state_with(
        &self,
        particles: Part,
        loads: Option<(f64, crate::loads::Impulses)>,
        nu_t_max: f64,
    ) -> SimState {
        SimState {
            dim: D,
            time: self.time,
            step: self.step,
            last_dt: self.last_dt,
            limit_counts: self.limit_counts.clone(),
            max_inside: self.max_inside,
            corrections: self.corrections,
            removed: self.removed,
            u_max: self.report.u_max,
            a_max: self.report.a_max,
            nu_t_max,
            inflow: self.forcing.inflow.as_ref().map(|i| i.state()),
            sources: self.forcing.sources.as_ref().map(|s| s.state()),
            particles,
            inside: self.report.penetration.inside,
            dt_scale: self.dt_scale,
            loads,
        }
    }

    /// Takes a captured state into a simulation built from the same scene, before it is
    /// decomposed. The particles come back sorted by (cell, id) at their positions, with their
    /// flags, so a sample taken now reads what it read then to round-off (the kept state was in
    /// the order of its step's sort, made before that step moved them; the next step's sort
    /// gives both the same order, so the run continues as it would have).
    pub fn restore(&mut self, mut s: SimState) {
        // The state holds every particle: the active set starts again from it.
        if let Some(a) = self.active.as_mut() {
            a.reset();
        }
        let flags = std::mem::take(&mut s.particles.flags);
        self.ps = std::mem::take(&mut s.particles).into_set();
        self.restore_scalars(s);
        let perm = self
            .grid
            .sort_within(&self.ps.pos, Some(&self.ps.id), self.window);
        self.ps.reorder(perm, &mut self.visited);
        let flags = perm
            .iter()
            .map(|&i| flags.get(i as usize).copied().unwrap_or(0))
            .collect();
        self.scheme.core_mut().flags = flags;
    }

    /// The scalars of `s` (its particles aside).
    pub(super) fn restore_scalars(&mut self, s: SimState) {
        self.time = s.time;
        self.step = s.step;
        self.last_dt = s.last_dt;
        self.limit_counts = s.limit_counts;
        self.max_inside = s.max_inside;
        self.corrections = s.corrections;
        self.removed = s.removed;
        self.report.u_max = s.u_max;
        self.report.a_max = s.a_max;
        self.report.penetration.inside = s.inside;
        self.dt_scale = s.dt_scale;
        if let (Some(l), Some((t0, acc))) = (self.loads.as_mut(), s.loads) {
            l.window_start = t0;
            l.acc = acc;
        }
        // Only its maximum carries over (into the next Δt); the step recomputes it.
        let core = self.scheme.core_mut();
        core.ghost.clear();
        core.nu_t.clear();
        core.nu_t.push(s.nu_t_max as f32);
        if let (Some(inf), Some(st)) = (self.forcing.inflow.as_mut(), s.inflow) {
            inf.set_state(st);
        }
        if let (Some(src), Some(st)) = (self.forcing.sources.as_mut(), s.sources) {
            src.set_state(st);
        }
    }
}

/// True when a checkpoint is due (the same answer on every rank).
pub fn due<const D: usize>(
    sim: &Simulation<D>,
    p: &CheckpointPolicy,
    last: &std::time::Instant,
    root: bool,
) -> bool {
    if p.every_steps > 0 && sim.step.is_multiple_of(p.every_steps) {
        return true;
    }
    if p.every_minutes > 0.0 && sim.step.is_multiple_of(10) {
        let late = root && last.elapsed().as_secs_f64() >= 60.0 * p.every_minutes;
        return sim.max_all(if late { 1.0 } else { 0.0 }) > 0.0;
    }
    false
}

/// Writes `cp` to `dir/checkpoint.bin` through a temporary file.
pub fn save(dir: &Path, cp: &Checkpoint) -> Result<PathBuf, CheckpointError> {
    let path = dir.join(FILE);
    super::framed::save(&path, MAGIC, cp)?;
    Ok(path)
}

/// Reads a checkpoint file (the head of a decomposed run's parts) and checks that it holds
/// `dim`-dimensional particles.
pub fn load(path: &Path, dim: usize) -> Result<Checkpoint, CheckpointError> {
    let (cp, _): (Checkpoint, _) = super::framed::load(path, MAGIC, "checkpoint")?;
    let fmt = |why: String| CheckpointError::Format {
        path: path.into(),
        why,
    };
    if cp.sim.dim != dim {
        return Err(fmt(format!(
            "holds a {}-D run, the scene is {dim}-D",
            cp.sim.dim
        )));
    }
    if !(cp.sim.dt_scale > 0.0 && cp.sim.dt_scale <= 1.0) {
        return Err(fmt("inconsistent Δt multiplier".into()));
    }
    cp.sim.particles.check(dim).map_err(fmt)?;
    if !cp.parts.is_empty() && !cp.sim.particles.is_empty() {
        return Err(fmt("holds particles both in itself and in parts".into()));
    }
    if let Some(r) = cp.parts.iter().find(|r| !r.sane()) {
        return Err(fmt(format!("names a part `{}` outside its folder", r.file)));
    }
    Ok(cp)
}
