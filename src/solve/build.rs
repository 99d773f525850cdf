//! A simulation from a scene: built whole (one process, or every rank alike before the split),
//! or by block, where no rank holds the whole scene (ARCHITECTURE.md, "Parallel").
//!
//! By block, the builder runs three times on every rank and keeps nothing but what it needs
//! each time: a census (the bounding box, hence the cell-grid window, and the counts), the
//! load of every block (rank 0, for the METIS split it broadcasts), and the particles of the
//! rank's own blocks, each with the identifier it has in the whole scene. A rank's memory is
//! then its share plus the per-block figures; the particles, their order and so the run are
//! those of the whole build, bit for bit.

use super::dist::DecomposeError;
use super::Simulation;
use crate::forcing::inflow::Inflow;
use crate::parallel::graph::{particle_weight, split};
use crate::parallel::{BlockMap, Comm};
use crate::particles::{ParticleKind, ParticleSet};
use crate::scene::{build_particles_where, Scene};
use crate::sph::params::ParamError;
use std::rc::Rc;

impl<const D: usize> Simulation<D> {
    /// Resolves α for the scene's deepest water, builds its particles and the simulation.
    /// Returns the simulation and the counts (fluid, wall, dummy).
    pub fn from_scene(scene: &Scene) -> Result<(Self, [usize; 3]), ParamError> {
        let alpha = scene
            .scheme
            .resolve_alpha(scene.spacing, D, scene.max_depth())?;
        let (built, forcing) = crate::forcing::build_forcing::<D>(scene);
        let counts = kind_counts(&built.particles);
        let mut sim = Self::new(
            built.particles,
            built.geometry,
            scene.scheme.clone(),
            scene.spacing,
            alpha,
            scene.max_depth(),
        );
        sim.forcing = forcing;
        Ok((sim, counts))
    }

    /// True when `scene` can be built by block: its forcing needs no whole particle set
    /// ([`crate::forcing::needs_whole_scene`]).
    pub fn builds_by_block(scene: &Scene) -> bool {
        !crate::forcing::needs_whole_scene(scene)
    }

    /// This rank's share of `scene` over the ranks of `comm`, built by block (the module's
    /// doc), decomposed by a METIS split of the blocks' load and particles, or by the block
    /// map of the `partition` file (checked against the census's digest). Returns the
    /// simulation and the whole scene's counts (fluid, wall, dummy). Collective.
    pub fn from_scene_by_block(
        scene: &Scene,
        comm: Rc<dyn Comm>,
        partition: Option<&std::path::Path>,
    ) -> Result<(Self, [usize; 3]), DecomposeError> {
        let split = partition.map_or(Split::Metis, Split::File);
        Self::from_scene_split(scene, comm, split)
    }

    /// [`Simulation::from_scene_by_block`] by the block map `split` gives.
    pub fn from_scene_split(
        scene: &Scene,
        comm: Rc<dyn Comm>,
        split: Split<'_>,
    ) -> Result<(Self, [usize; 3]), DecomposeError> {
        let partition = match &split {
            Split::File(p) => Some(*p),
            _ => None,
        };
        let alpha = scene
            .scheme
            .resolve_alpha(scene.spacing, D, scene.max_depth())
            .map_err(|e| DecomposeError::Other(e.to_string()))?;
        let grid = scene.scheme.cell_grid::<D>(scene.spacing);
        let c = Census::<D>::of(scene, partition.is_some());
        let (mut counts, mut total, floor) = (c.counts, c.total, c.floor);
        let (lo, hi) = (c.lo, c.hi);
        let window = crate::parallel::plan::grown_window(lo, hi, grid.cell_size());
        let map = match (split, c.digest) {
            (Split::File(path), Some(ours)) => {
                super::dist::partition_map::<D>(path, comm.size(), grid.halo_width(), ours)?
            }
            (Split::Map(owner, edge), _) => super::dist::checkpoint_map(window, owner, edge)?,
            _ => split_blocks(scene, &*comm, window, grid.halo_width())?,
        };
        let me = comm.rank() as u32;
        let clamp = |x: &[f64; D]| -> [f64; D] {
            std::array::from_fn(|a| x[a].clamp(window.0[a], window.1[a]))
        };
        let mine = |x: &[f64; D]| map.owner_of(&clamp(x)) == me;
        let mut built = build_particles_where::<D>(scene, &mut |x, _, _| mine(x));
        // The inflow buffer's particles, numbered after the scene's, each kept by its owner.
        let inflow = Inflow::build_on(scene, &mut built.particles, floor, total as u32, mine);
        if let Some(i) = &inflow {
            let buffer = i.next_id as usize - total;
            counts[2] += buffer;
            total += buffer;
        }
        let mut sim = Self::new_in(
            built.particles,
            built.geometry,
            scene.scheme.clone(),
            scene.spacing,
            alpha,
            scene.max_depth(),
            Some(window),
        );
        sim.forcing = crate::forcing::scene_forcing(scene);
        sim.forcing.inflow = inflow;
        sim.forcing.sources = crate::forcing::source::Sources::numbered(scene, total as u32);
        sim.distribute_as(comm, map, Some(total as u64))
            .map_err(DecomposeError::Other)?;
        if let Some(d) = sim.dist.as_mut() {
            // The ghosts arrived with their owners' densities of the partial build; the
            // owners have summed them over whole neighbourhoods since.
            crate::sph::halo::HaloSync::scalars(d, &mut sim.ps.rho);
        }
        Ok((sim, counts))
    }
}

/// Where the block map of a run built by block comes from.
pub enum Split<'a> {
    /// A METIS split of the census made on rank 0.
    Metis,
    /// The partition file at this path (`runup partition`), checked against the census.
    File(&'a std::path::Path),
    /// This owner per block over blocks of this edge (m): a checkpoint's.
    Map(Vec<u32>, f64),
}

/// What the builder would make of a scene, counted without keeping a particle.
pub struct Census<const D: usize> {
    /// Bounding box of the particles (lo, hi), m (zeros without particles).
    pub lo: [f64; D],
    /// Its upper corner, m.
    pub hi: [f64; D],
    /// Particles by kind (fluid, wall, dummy), the inflow buffer's (dummies until they cross its plane) not included.
    pub counts: [usize; 3],
    /// All of them.
    pub total: usize,
    /// The floor an inflow buffer stands on, m ([`Inflow::floor_top`]).
    pub floor: f64,
    /// The digest of the whole particle set, buffer included, when asked for
    /// ([`crate::parallel::plan::digest`]: a partition file is checked against it).
    pub digest: Option<String>,
}

impl<const D: usize> Census<D> {
    /// One pass of the builder over `scene`, with the particles' digest if `digest`.
    pub fn of(scene: &Scene, digest: bool) -> Self {
        let (mut lo, mut hi) = ([f64::INFINITY; D], [f64::NEG_INFINITY; D]);
        let mut counts = [0usize; 3];
        let mut floor = scene.tank.lo[2];
        let mut dg = digest.then(crate::parallel::plan::Digester::new::<D>);
        build_particles_where::<D>(scene, &mut |x, k, id| {
            if let Some(h) = dg.as_mut() {
                h.add(id, x, k);
            }
            for a in 0..D {
                lo[a] = lo[a].min(x[a]);
                hi[a] = hi[a].max(x[a]);
            }
            counts[k as usize] += 1;
            if let Some(top) = Inflow::<D>::floor_top(scene, x, k) {
                floor = floor.max(top);
            }
            false
        });
        let total: usize = counts.iter().sum();
        // The inflow buffer's particles widen the box as they widen the whole build's window.
        // Its particles are numbered from the scene's count in the order they are offered.
        let bx = std::cell::RefCell::new((lo, hi, dg, total as u32));
        let mut none = ParticleSet::<D>::default();
        Inflow::build_on(scene, &mut none, floor, total as u32, |x| {
            let (l, h, dg, id) = &mut *bx.borrow_mut();
            for a in 0..D {
                l[a] = l[a].min(x[a]);
                h[a] = h[a].max(x[a]);
            }
            if let Some(g) = dg.as_mut() {
                g.add(*id, x, ParticleKind::Dummy);
            }
            *id += 1;
            false
        });
        let (mut lo, mut hi, dg, _) = bx.into_inner();
        if !(0..D).all(|a| lo[a] <= hi[a]) {
            (lo, hi) = ([0.0; D], [0.0; D]);
        }
        Self {
            lo,
            hi,
            counts,
            total,
            floor,
            digest: dg.map(|h| h.finish()),
        }
    }

    /// The counts (fluid, wall, dummy) and the total with the inflow buffer's particles, as
    /// [`Simulation::from_scene`] returns them, without building the scene.
    pub fn with_buffer(&self, scene: &Scene) -> ([usize; 3], usize) {
        let mut none = ParticleSet::<D>::default();
        let buffer = Inflow::build_on(scene, &mut none, self.floor, self.total as u32, |_| false)
            .map_or(0, |i| i.next_id as usize - self.total);
        let mut counts = self.counts;
        counts[2] += buffer;
        (counts, self.total + buffer)
    }
}

/// Particles of each kind (fluid, wall, dummy).
fn kind_counts<const D: usize>(ps: &ParticleSet<D>) -> [usize; 3] {
    [
        ps.count(ParticleKind::Fluid),
        ps.count(ParticleKind::Wall),
        ps.count(ParticleKind::Dummy),
    ]
}

/// The blocks of `window` (at least `width` wide) split over the ranks: rank 0 counts the
/// load of every block with one more pass of the builder, splits them with METIS and
/// broadcasts the owners.
fn split_blocks<const D: usize>(
    scene: &Scene,
    comm: &dyn Comm,
    window: ([f64; D], [f64; D]),
    width: f64,
) -> Result<BlockMap<D>, DecomposeError> {
    let mut map = crate::parallel::plan::blocks_for(window, width);
    let mut buf = Vec::new();
    if comm.rank() == 0 {
        let mut load = std::collections::BTreeMap::<usize, [u64; 2]>::new();
        build_particles_where::<D>(scene, &mut |x, k, _| {
            let e = load.entry(map.block_of(x)).or_default();
            e[0] += particle_weight(k);
            e[1] += 1;
            false
        });
        let w: Vec<_> = load.into_iter().collect();
        match split(&mut map, &w, comm.size()) {
            Ok(cut) => {
                tracing::info!(
                    ranks = comm.size(),
                    blocks = w.len(),
                    edge_cut = cut,
                    "METIS split of the block census"
                );
                buf = map.owner.iter().flat_map(|o| o.to_le_bytes()).collect();
            }
            Err(e) => tracing::error!("{e}"),
        }
    }
    comm.broadcast(&mut buf);
    // The owners as little-endian u32, one per block (a map of a million blocks was 4 MB of
    // JSON, and its parse grew the array by doubling).
    if buf.len() != 4 * map.owner.len() {
        return Err(DecomposeError::Other(
            "partitioning failed on rank 0".into(),
        ));
    }
    map.owner = buf
        .chunks_exact(4)
        .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect();
    Ok(map)
}
