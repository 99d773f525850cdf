//! What a run is given ([`RunOptions`]) and what it gives back ([`RunResult`]).

use super::checkpoint::CheckpointPolicy;
use super::sample::Sample;
use super::Simulation;
use std::path::PathBuf;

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
    /// When to write `checkpoint.bin` into the output directory.
    pub checkpoint: CheckpointPolicy,
    /// Continue from this checkpoint file (written by a run of the same scene).
    pub resume: Option<PathBuf>,
    /// Stop on a monitor violation, or go back and halve Δt.
    pub on_instability: super::monitor::OnInstability,
    /// Keep every particle in the arrays (default false: static solids with no fluid near
    /// them are held out, docs/decisions.md "Active set"; the results are the same).
    pub all_particles: bool,
    /// Memory the step's neighbour lists may take where fluid is more than an eighth of the
    /// particles, MiB (default: none given, 64 MiB; 0: list only under the eighth rule). The
    /// lists change the time of a step, never its results (docs/decisions.md "Active set").
    pub pair_list_mib: Option<usize>,
    /// Instruction set of the candidate test (default: none given, the widest this CPU runs).
    /// The results are the same bits on every set (docs/decisions.md "Performance").
    pub lanes: Option<crate::neighbour::Lanes>,
    /// Leave each rank its share at the end (default false: rank 0 gathers the final state
    /// into the result's simulation). `runup solve` keeps the shares: it reads only the
    /// run's figures, and no rank need hold the whole scene.
    pub keep_shares: bool,
    /// On ranks, how each reads a terrain's heights by bands once the blocks are split
    /// (default none: the scene's heights as loaded, whole on every rank).
    pub bands: Option<BandReader>,
    /// On ranks, the census the command already made of this scene on rank 0, so that the
    /// run does not walk the scene again for it (default none: the run makes it).
    pub census: Option<Prepared>,
}

/// A census made before the run of the same scene: `(Census<D>, Option<RowTable>)` of the
/// run's dimension, as [`super::build::Census::shared`] returns it.
#[derive(Clone)]
pub struct Prepared(pub std::sync::Arc<dyn std::any::Any + Send + Sync>);

impl std::fmt::Debug for Prepared {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Prepared")
    }
}

/// Reads the heights of a scene's terrain by bands, as a pass needs them and as the whole
/// window holds them (the io layer's `read_bands`): a rank then holds one band of them.
#[derive(Clone)]
#[allow(clippy::type_complexity)]
pub struct BandReader(
    pub  std::sync::Arc<
        dyn Fn(&crate::scene::Scene) -> Result<std::sync::Arc<crate::terrain::Bands>, String>
            + Send
            + Sync,
    >,
);

impl std::fmt::Debug for BandReader {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("BandReader")
    }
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
    /// Solids the active set held out of the arrays at the end, over all ranks.
    pub held_out: u64,
    /// The maximum run-up line (y, x, z), m, when the scene asks for it; else empty.
    pub runup_line: Vec<(f64, f64, f64)>,
    /// Hazard fields (on rank 0), unless the scene turns them off.
    pub hazard: Option<crate::hazard::Accumulators>,
    /// Gauge rows [t, then h, η, u, v, hss per gauge] (rank 0).
    pub gauges: Vec<Vec<f64>>,
    /// Each loaded body's mean force and moment per probe window (rank 0; forces.csv).
    pub forces: Vec<crate::loads::ForceRow>,
    /// The bodies the rows name (id k is `bodies[k − 1]`).
    pub bodies: Vec<crate::loads::Body>,
    /// The `--on-instability halve-dt` rollbacks, in order (empty: none).
    pub halvings: Vec<super::monitor::Halving>,
    /// The largest peak resident memory (VmHWM) of any rank at the end of the run, bytes
    /// (0 where unknown).
    pub peak_rss_max_bytes: u64,
}

impl<const D: usize> RunResult<D> {
    /// Total particles.
    pub fn particles(&self) -> usize {
        self.counts.iter().sum()
    }
}
