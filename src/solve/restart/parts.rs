//! A decomposed run's checkpoint in parts (ARCHITECTURE.md "Parallel runs at scale"): every
//! rank writes its own particles, in id order, to `checkpoint.{a,b}.pKKKK.bin`, and rank 0
//! writes the head, `checkpoint.bin`, which names the parts with their digests. The parts
//! alternate between two generations, so the head always names a whole set: a kill while the
//! parts are written leaves the last head and its generation intact, and the other
//! generation is removed once a new head is in place. A resume on the ranks and block map
//! that wrote it reads only its own part; on another count (or after a split moved blocks)
//! every rank reads the parts one after another and keeps what falls in its blocks, so no
//! rank holds more than its share and one part.

use super::checkpoint::{Checkpoint, LoopState, RunIdentity, SimState};
use super::framed::hex;
use super::identity::CheckpointError;
use super::part::{Part, PartRef};
use crate::particles::ParticleSet;
use crate::solve::Simulation;
use std::path::Path;

const MAGIC: &[u8; 8] = b"RUNUPPT1";

fn part_name(generation: u64, rank: usize) -> String {
    let g = if generation == 0 { 'a' } else { 'b' };
    format!("checkpoint.{g}.p{rank:04}.bin")
}

/// Writes this rank's part of generation `generation` into `dir` (collective): the parts of
/// every rank named on rank 0, `None` on the others. A rank that cannot write still joins
/// the gather, so the others never wait on it, and every rank then fails by name.
pub(super) fn write_share<const D: usize>(
    sim: &Simulation<D>,
    dir: &Path,
    generation: u64,
    hazard: Option<&crate::hazard::Accumulators>,
) -> Result<Option<Vec<PartRef>>, CheckpointError> {
    let Some(d) = sim.dist.as_ref() else {
        return Ok(None);
    };
    let mut part = sim.share_part();
    part.cells = hazard.map_or(Vec::new(), |a| sim.owned_hazard(a));
    let file = part_name(generation, d.comm().rank());
    let saved = super::framed::save(&dir.join(&file), MAGIC, &part);
    let me = saved.as_ref().ok().map(|sum| PartRef {
        file,
        sha256: hex(sum),
        particles: part.len() as u64,
    });
    // Every rank learns whether all wrote theirs, so that none goes on to wait for one
    // that stopped.
    let failed = sim.max_all(if saved.is_err() { 1.0 } else { 0.0 }) > 0.0;
    saved?;
    if failed {
        return Err(CheckpointError::Format {
            path: dir.join(super::checkpoint::FILE),
            why: "another rank could not write its part; the last checkpoint stays".into(),
        });
    }
    let all = d
        .comm()
        .gather(&me.map_or(Vec::new(), |r| serde_json::to_vec(&r).unwrap_or_default()));
    let Some(all) = all else { return Ok(None) };
    let refs: Vec<PartRef> = all
        .iter()
        .filter_map(|b| serde_json::from_slice(b).ok())
        .collect();
    Ok(Some(refs))
}

/// Removes the parts of generation `generation` (after a head that names the other one is
/// in place; a file that cannot go stays, unnamed by any head).
pub(super) fn remove_generation(dir: &Path, generation: u64) {
    let prefix = &part_name(generation, 0)[..13];
    if let Ok(entries) = std::fs::read_dir(dir) {
        for e in entries.flatten() {
            let name = e.file_name();
            let name = name.to_string_lossy();
            if name.starts_with(prefix) && name.ends_with(".bin") {
                let _ = std::fs::remove_file(e.path());
            }
        }
    }
}

/// Reads part `r` of the checkpoint in `dir`, checked against the digest its head names.
pub fn load_part(dir: &Path, r: &PartRef, dim: usize) -> Result<Part, CheckpointError> {
    let path = dir.join(&r.file);
    let (part, sum): (Part, _) = super::framed::load(&path, MAGIC, "checkpoint part")?;
    let fmt = |why: String| CheckpointError::Format {
        path: path.clone(),
        why,
    };
    if hex(&sum) != r.sha256 {
        return Err(fmt(
            "is not the part its checkpoint.bin names (its digest differs)".into(),
        ));
    }
    part.check(dim).map_err(fmt)?;
    if part.len() as u64 != r.particles {
        return Err(fmt(format!(
            "holds {} particles, its checkpoint.bin says {}",
            part.len(),
            r.particles
        )));
    }
    Ok(part)
}

/// Every particle of `cp` in id order: its own, or its parts' read from `dir` (a resume that
/// builds the whole scene), their hazard cells put into `hazard`.
pub fn whole(
    dir: &Path,
    cp: &mut Checkpoint,
    dim: usize,
    mut hazard: Option<&mut crate::hazard::Accumulators>,
) -> Result<Part, CheckpointError> {
    if cp.parts.is_empty() {
        return Ok(std::mem::take(&mut cp.sim.particles));
    }
    let mut all = Part::default();
    for r in &cp.parts {
        let mut p = load_part(dir, r, dim)?;
        if let Some(a) = hazard.as_deref_mut() {
            crate::parallel::columns::set_fields(a, &p.cells);
        }
        p.cells.clear();
        all.take_from(p, dim, |_| true);
    }
    Ok(all.by_id(dim))
}

/// This rank's share of the particles of `cp` under `sim`'s decomposition: its own part where
/// the ranks and the block map are those that wrote it, else what falls in its blocks of
/// every part, read one after another; with the hazard cells it owns.
pub fn share<const D: usize>(
    sim: &Simulation<D>,
    dir: &Path,
    cp: &Checkpoint,
) -> Result<Part, CheckpointError> {
    let Some(d) = sim.dist.as_ref() else {
        return Err(CheckpointError::Format {
            path: dir.join(super::checkpoint::FILE),
            why: "a share of a serial run".into(),
        });
    };
    let same = cp.parts.len() == d.comm().size()
        && cp
            .run
            .blocks
            .as_ref()
            .is_some_and(|b| b.0 == d.map.owner && b.1 == d.map.edge);
    if same {
        return load_part(dir, &cp.parts[d.comm().rank()], D);
    }
    let cols = d.columns.as_ref();
    let mine_cell = |g: u32| cols.is_some_and(|c| c.owns(g as usize));
    let mut mine = Part::default();
    for r in &cp.parts {
        let p = load_part(dir, r, D)?;
        mine.cells
            .extend(p.cells.iter().filter(|c| mine_cell(c.0)).copied());
        mine.take_from(p, D, |x| d.owns_point(&std::array::from_fn(|k| x[k])));
    }
    Ok(mine)
}

impl<const D: usize> Simulation<D> {
    /// The particle sets of this rank's own particles (its arrays, then the solids its active
    /// set holds out) and their order by id over the two, ghosts left out: what a snapshot or a
    /// checkpoint of its share reads, through 4 B a particle instead of a copy of the share.
    pub fn share_rows(&self) -> (Vec<&ParticleSet<D>>, Vec<u32>) {
        let mut parts = vec![&self.ps];
        let n = self.ps.len();
        let mut order: Vec<u32> = (0..n).filter(|&i| self.owns(i)).map(|i| i as u32).collect();
        if let Some(a) = self.active.as_ref().filter(|a| a.dormant() > 0) {
            parts.push(&a.dormant);
            order.extend((0..a.dormant.len()).map(|i| (n + i) as u32));
        }
        let id = |g: u32| match (g as usize).checked_sub(n) {
            None => self.ps.id[g as usize],
            Some(i) => parts[1].id[i],
        };
        order.sort_unstable_by_key(|&g| id(g));
        (parts, order)
    }

    /// This rank's own particles in id order with their surface flags (the held-out solids
    /// 0) as a checkpoint's part, made from [`Simulation::share_rows`] in one copy.
    pub fn share_part(&self) -> Part {
        let (parts, order) = self.share_rows();
        let flags = &self.scheme.core().flags;
        Part::gathered(&parts, &order, |i| flags.get(i).copied().unwrap_or(0))
    }

    /// Takes this rank's `part` of a checkpointed state `s` into a decomposed simulation built
    /// by block from the same scene (before its active set is on), with `total` particles
    /// over all ranks: the particles join the arrays as owned, then migrate, sort and sum
    /// their densities as [`Simulation::distribute`] leaves a split of the whole state.
    pub fn restore_share(&mut self, s: SimState, mut part: Part, total: u64) {
        part.cells = Vec::new();
        if let Some(a) = self.active.as_mut() {
            a.reset();
        }
        self.ps = part.into_set();
        self.restore_scalars(s);
        let n = self.ps.len();
        if let Some(d) = self.dist.as_mut() {
            d.own_all(n, total);
        }
        self.sort();
        self.scheme.core_mut().density(&mut self.ps, &self.grid);
        self.ps.fit(crate::solve::dist::RANK_HEADROOM);
        let n = self.ps.len();
        self.scheme
            .core_mut()
            .fit(n, crate::solve::dist::RANK_HEADROOM);
    }
}

/// Gathers the state and writes `checkpoint.bin` on rank 0 (collective).
pub fn write<const D: usize>(
    sim: &Simulation<D>,
    st: &mut LoopState,
    line: &Option<crate::solve::runup_line::RunupLine>,
    snaps: Option<&crate::io::snapshots::Snapshots>,
    dir: Option<&std::path::Path>,
    identity: &RunIdentity,
) -> Result<(), crate::solve::SolveError> {
    let t = std::time::Instant::now();
    let combined = line.as_ref().map(|l| {
        let mut c = l.clone();
        c.reach = l.combine(sim);
        c
    });
    let Some(dir) = dir else {
        return Ok(());
    };
    let out = |e: CheckpointError| crate::solve::SolveError::Output(e.to_string());
    // A decomposed run: every rank writes its own part, rank 0 the head that names them.
    let generation = st.checkpoints % 2;
    st.checkpoints += 1;
    let (state, parts) = if sim.dist.is_some() {
        let (loads, nu_t_max) = sim.capture_totals();
        let parts = write_share(sim, dir, generation, st.hazard.as_ref()).map_err(out)?;
        match parts {
            Some(p) => (sim.state_with(Part::default(), loads, nu_t_max), p),
            None => return Ok(()),
        }
    } else {
        match sim.capture() {
            Some(s) => (s, Vec::new()),
            None => return Ok(()),
        }
    };
    let Some(sn) = snaps.filter(|_| sim.is_root()) else {
        return Ok(());
    };
    let mut run = st.clone();
    run.blocks = sim
        .dist
        .as_ref()
        .map(|d| (d.map.owner.clone(), d.map.edge, d.comm().size()));
    run.snapshots = sn.written().to_vec();
    if sim.dist.is_some() {
        // Each rank's cells are in its part.
        run.hazard = run.hazard.as_ref().map(|a| a.header());
    }
    run.runup_line = combined;
    let cp = Checkpoint {
        identity: identity.clone(),
        sim: state,
        run,
        parts,
    };
    let path = super::checkpoint::save(dir, &cp).map_err(out)?;
    // The head now names this generation's parts (or none): the others are no checkpoint's.
    remove_generation(dir, 1 - generation);
    if cp.parts.is_empty() {
        remove_generation(dir, generation);
    }
    tracing::info!(
        step = sim.step,
        t = sim.time,
        file = %path.display(),
        write_s = t.elapsed().as_secs_f64(),
        "checkpoint"
    );
    Ok(())
}
