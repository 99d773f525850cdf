//! What the builder makes of a scene, counted without keeping a particle, and broadcast
//! ([`Census`]).

use super::super::dist::DecomposeError;
use crate::forcing::inflow::Inflow;
use crate::parallel::plan::Digester;
use crate::parallel::Comm;
use crate::particles::{ParticleKind, ParticleSet};
use crate::scene::{build_particles_where, RowTable, Scene};

/// What the bands keep of the whole window's heights (the heights the window's fill gave its
/// nodata cells each rank holds already: `cli/parallel.rs` sends them before the census).
pub type Heights = crate::scene::WindowFacts;

/// What the builder would make of a scene, counted without keeping a particle.
#[derive(Clone)]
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
    /// The scene's deepest water, m ([`Scene::max_depth`]: it sets α).
    pub max_depth: f64,
    /// What the bands keep of the terrain's heights (their range and digest), as rank 0
    /// read them ([`Census::shared`]; none from [`Census::of`]).
    pub heights: Option<Heights>,
}

impl<const D: usize> Census<D> {
    /// The census and, for a terrain scene, the table of its rows, the same on every rank of
    /// `comm`. Rank 0 makes the plan of the table over the whole window (roofs, connected
    /// water: no particle) and broadcasts it; every rank counts an even run of the rows,
    /// tallying the box and the counts as it goes, and rank 0 puts the runs together and
    /// broadcasts the table ([`count_table`]). A digest asked for is summed by every rank
    /// over its share of the rows ([`super::shares`]). A scene without a terrain is tallied
    /// by every rank over a slab of its lattice, or by rank 0 in one pass when the digest is
    /// asked for (a slab does not know its particles' identifiers). Collective.
    pub fn shared(
        scene: &Scene,
        digest: bool,
        comm: &dyn Comm,
    ) -> Result<(Self, Option<RowTable>), DecomposeError> {
        let (mut buf, mut failed) = (Vec::new(), None);
        if comm.rank() == 0 {
            let plan = crate::scene::terrain_table_plan::<D>(scene);
            // Without a terrain and a digest, every rank tallies a slab of the lattice.
            let slabs = !digest && comm.size() > 1 && scene.terrain.is_none();
            let whole = match plan {
                None if !slabs => Some(Tally::walked::<D>(scene, digest)),
                _ => None,
            };
            let heights = scene.terrain.as_ref().and_then(|t| t.window_facts());
            let wire = Wire {
                whole,
                max_depth: scene.max_depth(),
                heights,
                plan,
            };
            // A band of the heights that could not be read ends every rank (the others
            // read an empty census).
            failed = bands_error(scene);
            if failed.is_none() {
                buf =
                    bincode::serialize(&wire).map_err(|e| DecomposeError::Other(e.to_string()))?;
            }
        }
        comm.broadcast(&mut buf);
        if let Some(e) = failed {
            return Err(DecomposeError::Other(format!("the terrain's heights: {e}")));
        }
        let w: Wire = bincode::deserialize(&buf)
            .map_err(|e| DecomposeError::Other(format!("the census from rank 0: {e}")))?;
        let (mut tally, mut table) = match (w.whole, w.plan) {
            (Some(t), _) => (t, None),
            (None, Some(plan)) => {
                let (t, table) = count_table::<D>(scene, plan, comm)?;
                (t, Some(table))
            }
            (None, None) => (slab_tally::<D>(scene, comm)?, None),
        };
        if let Some(t) = table.as_mut().filter(|_| digest) {
            let mut dg = Digester::new::<D>();
            super::shares::walk_share::<D>(scene, t, comm, &mut |x, k, id| dg.add(id, x, k))?;
            let part = bands_error(scene).map_or(Ok(dg), Err);
            let whole = super::shares::gather_fold(comm, part, |a, b| a.merge(&b));
            tally.dg = Some(super::shares::broadcast_result(comm, whole)?);
        }
        let mut c = tally.finish::<D>(scene, w.max_depth);
        c.heights = w.heights;
        Ok((c, table))
    }

    /// One pass of the builder over `scene`, with the particles' digest if `digest`.
    pub fn of(scene: &Scene, digest: bool) -> Self {
        Tally::walked::<D>(scene, digest).finish::<D>(scene, scene.max_depth())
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

/// What a census sums over the particles it is offered, in any order: their box, their
/// counts by kind, the floor an inflow buffer stands on, and their digest if asked for.
#[derive(Clone, serde::Serialize, serde::Deserialize)]
struct Tally {
    /// Lower corner of the box, m (one entry a dimension; +∞ before a particle).
    lo: Vec<f64>,
    /// Upper corner, m.
    hi: Vec<f64>,
    /// Particles by kind (fluid, wall, dummy).
    counts: [usize; 3],
    /// The floor an inflow buffer stands on, m ([`Inflow::floor_top`]).
    floor: f64,
    /// The particles' digest, when asked for.
    dg: Option<Digester>,
}

impl Tally {
    fn new<const D: usize>(scene: &Scene, digest: bool) -> Self {
        Self {
            lo: vec![f64::INFINITY; D],
            hi: vec![f64::NEG_INFINITY; D],
            counts: [0; 3],
            floor: scene.tank.lo[2],
            dg: digest.then(Digester::new::<D>),
        }
    }

    fn add<const D: usize>(&mut self, scene: &Scene, x: &[f64; D], k: ParticleKind, id: u32) {
        if let Some(h) = self.dg.as_mut() {
            h.add(id, x, k);
        }
        for a in 0..D {
            self.lo[a] = self.lo[a].min(x[a]);
            self.hi[a] = self.hi[a].max(x[a]);
        }
        self.counts[k as usize] += 1;
        if let Some(top) = Inflow::<D>::floor_top(scene, x, k) {
            self.floor = self.floor.max(top);
        }
    }

    /// Adds what `other` tallied over other particles.
    fn merge(&mut self, other: Self) {
        for (a, (l, h)) in other.lo.iter().zip(&other.hi).enumerate() {
            self.lo[a] = self.lo[a].min(*l);
            self.hi[a] = self.hi[a].max(*h);
        }
        for (c, o) in self.counts.iter_mut().zip(other.counts) {
            *c += o;
        }
        self.floor = self.floor.max(other.floor);
        match (self.dg.as_mut(), other.dg) {
            (Some(a), Some(b)) => a.merge(&b),
            (None, b) => self.dg = b,
            _ => {}
        }
    }

    /// The tally of one whole pass of the builder over `scene`.
    fn walked<const D: usize>(scene: &Scene, digest: bool) -> Self {
        let mut t = Self::new::<D>(scene, digest);
        build_particles_where::<D>(scene, &mut |x, k, id| {
            t.add::<D>(scene, x, k, id);
            false
        });
        t
    }

    /// The census of the scene's particles tallied, with its inflow buffer's (which widen
    /// the box as they widen the whole build's window, numbered from the scene's count in
    /// the order they are offered) and the scene's deepest water `max_depth` (m).
    fn finish<const D: usize>(self, scene: &Scene, max_depth: f64) -> Census<D> {
        let total: usize = self.counts.iter().sum();
        let arr = |v: &[f64]| -> [f64; D] { std::array::from_fn(|a| v[a]) };
        let bx = std::cell::RefCell::new((arr(&self.lo), arr(&self.hi), self.dg, total as u32));
        let mut none = ParticleSet::<D>::default();
        Inflow::build_on(scene, &mut none, self.floor, total as u32, |x| {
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
        Census {
            lo,
            hi,
            counts: self.counts,
            total,
            floor: self.floor,
            digest: dg.map(|h| h.finish()),
            max_depth,
            heights: None,
        }
    }
}

/// What rank 0 sends of its census.
#[derive(serde::Serialize, serde::Deserialize)]
struct Wire {
    /// The census of a scene without a row table, made whole.
    whole: Option<Tally>,
    max_depth: f64,
    heights: Option<Heights>,
    /// The plan of a terrain scene's row table, to be counted ([`count_table`]).
    plan: Option<RowTable>,
}

/// The tally of a scene without a terrain, each rank walking an even slab of the lattice
/// along x ([`crate::scene::build_share_where`]), folded on rank 0 and broadcast. Collective.
fn slab_tally<const D: usize>(scene: &Scene, comm: &dyn Comm) -> Result<Tally, DecomposeError> {
    let mut t = Tally::new::<D>(scene, false);
    let share = (comm.rank(), comm.size());
    let walked = crate::scene::build_share_where::<D>(scene, share, &mut |x, k, id| {
        t.add::<D>(scene, x, k, id);
        false
    });
    let part = match walked {
        true => Ok(t),
        false => Err("a scene over a terrain has no slabs".to_string()),
    };
    let whole = super::shares::gather_fold(comm, part, |a, b| a.merge(b));
    super::shares::broadcast_result(comm, whole)
}

/// `plan` (a row table without its counts) counted by every rank over an even run of its
/// rows (the fill's carries into each from rank 0), the runs put together on rank 0 and the
/// table broadcast, with the tally of every particle the runs made. Collective.
fn count_table<const D: usize>(
    scene: &Scene,
    mut plan: RowTable,
    comm: &dyn Comm,
) -> Result<(Tally, RowTable), DecomposeError> {
    let runs = crate::scene::even_runs(plan.rows(), comm.size());
    let starts: Vec<usize> = runs.iter().map(|r| r.start).collect();
    super::share_carries::<D>(scene, &mut plan, &starts, comm)?;
    let r = comm.rank();
    let mut tally = Tally::new::<D>(scene, false);
    let counts =
        crate::scene::count_share::<D>(scene, &plan, runs[r].clone(), r == 0, &mut |x, k, id| {
            tally.add::<D>(scene, x, k, id);
            false
        });
    let part = match (bands_error(scene), counts) {
        (Some(e), _) => Err(e),
        (None, None) => Err("the scene's terrain has no rows to count".to_string()),
        (None, Some(c)) => Ok((vec![c], tally)),
    };
    let whole = super::shares::gather_fold(comm, part, |a, b| {
        a.0.extend(b.0);
        a.1.merge(b.1);
    });
    let whole = whole.map(|w| w.and_then(|(parts, t)| Ok((t, plan.counted(parts)?))));
    super::shares::broadcast_result(comm, whole)
}

/// The first band of a terrain's heights that could not be read, when they are read by
/// bands ([`crate::terrain::Bands`]).
pub(super) fn bands_error(scene: &Scene) -> Option<String> {
    scene.terrain.as_ref()?.bands.as_ref()?.error()
}
