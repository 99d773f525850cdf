//! What numbering some rows of a terrain scene needs, besides those rows ([`RowTable`]), and
//! the builds it allows: a rank builds the rows under its own blocks alone, with the
//! identifiers of the whole walk, from a table one census made ([`terrain_table`]) and
//! broadcast (docs/decisions.md "Scaling model").

use super::build::{finish, BuiltScene};
use super::rows::{count, lattice_rows, number, over};
use super::shore::Shore;
use super::sink::{Keep, Sink};
use super::walk::Walk;
use crate::scene::terrain::{raster_params, scene_footprints};
use crate::scene::Scene;
use crate::terrain::{Runs, TerrainPlan, TerrainSurface};
use serde::{Deserialize, Serialize};
use std::ops::Range;

/// The first pass of a terrain scene's walk over its whole lattice, as the second needs it
/// for any run of rows: where each (level, row) segment and each row's terrain solids start,
/// and what the column pass made from the whole field (the roofs, the connected still water,
/// the fill's carry at some rows). A few bytes per (level, row): 8 MB for 100 levels of
/// 20,000 rows.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RowTable {
    levels: usize,
    /// First identifier of each (level, row) segment, level-major.
    start: Vec<u32>,
    /// First identifier of each row's terrain solids.
    solid: Vec<u32>,
    /// Particles of the lattice walk: the beaches' first identifier.
    walked: u32,
    /// Particles of the scene (the inflow buffer's not included).
    total: u32,
    /// Each building's roof, m.
    roofs: Vec<f64>,
    /// The still water connected to the plan's edge, per plan row.
    connected: Option<Runs>,
    /// On the ground, the fill's carry into some plan rows ([`add_fill_carries`]).
    carries: Vec<(usize, Vec<f64>)>,
    /// The y of the first lattice row's points, m, and the spacing, m.
    y0: f64,
    d: f64,
    /// The terrain stands on the ground ([`TerrainSurface::Ground`]): a run of rows needs
    /// the fill's carry at its first.
    ground: bool,
}

impl RowTable {
    pub(super) fn new(
        levels: usize,
        start: Vec<u32>,
        solid: Vec<u32>,
        walked: u32,
        total: u32,
        plan: &TerrainPlan,
    ) -> Self {
        Self {
            levels,
            start,
            solid,
            walked,
            total,
            roofs: plan.roofs().to_vec(),
            connected: plan.connected().cloned(),
            carries: Vec::new(),
            y0: 0.0,
            d: 1.0,
            ground: false,
        }
    }

    /// Lattice rows of the walk (one in 2-D).
    pub fn rows(&self) -> usize {
        self.solid.len()
    }

    /// Each building's roof, m, as the plan over the whole field made it.
    pub fn roofs(&self) -> &[f64] {
        &self.roofs
    }

    /// The y of row `r`'s lattice points, m.
    pub fn y_of(&self, r: usize) -> f64 {
        self.y0 + r as f64 * self.d
    }

    /// Lattice levels of the walk.
    pub fn levels(&self) -> usize {
        self.levels
    }

    /// Particles of the scene, the inflow buffer's not included.
    pub fn total(&self) -> u32 {
        self.total
    }

    pub(super) fn start(&self, level: usize, row: usize) -> u32 {
        self.start[level * self.rows() + row]
    }

    pub(super) fn solid(&self, row: usize) -> u32 {
        self.solid[row]
    }

    pub(super) fn walked(&self) -> u32 {
        self.walked
    }

    /// Plan rows whose fill carry the table holds.
    pub fn carries_held(&self) -> usize {
        self.carries.len()
    }

    /// True when a run of rows needs the fill's carry at its first ([`add_fill_carries`]).
    pub fn on_ground(&self) -> bool {
        self.ground
    }

    /// The fill's carries the table holds: (plan row, carry into it per column).
    pub fn carries(&self) -> &[(usize, Vec<f64>)] {
        &self.carries
    }

    /// Puts in the carries another table's [`RowTable::carries`] gave.
    pub fn set_carries(&mut self, carries: Vec<(usize, Vec<f64>)>) {
        self.carries = carries;
    }

    /// The fill's carry into plan row `j`, if the table holds it (row 0 needs none).
    pub(super) fn carry(&self, j: usize) -> Option<Vec<f64>> {
        self.carries
            .iter()
            .find(|(r, _)| *r == j)
            .map(|(_, c)| c.clone())
    }

    /// The rows whose lattice points lie at y within `[y.0, y.1]` (m); every row in 2-D.
    pub fn rows_within(&self, y: (f64, f64)) -> Range<usize> {
        if self.rows() <= 1 {
            return 0..self.rows();
        }
        let n = self.rows() as f64;
        let a = ((y.0 - self.y0) / self.d).ceil().clamp(0.0, n);
        let b = ((y.1 - self.y0) / self.d).floor().clamp(-1.0, n - 1.0) + 1.0;
        a as usize..(b as usize).max(a as usize)
    }
}

/// The table of a terrain scene in `D` dimensions (none for a scene without a raster): one
/// pass of the builder, keeping no particle.
pub fn terrain_table<const D: usize>(scene: &Scene) -> Option<RowTable> {
    let walk = Walk::<D>::new(scene);
    let mut shore = Shore::<D>::new(scene);
    if !shore.replaces_floor() {
        return None;
    }
    let (hf, p) = raster_params(scene, D)?;
    let ground = D == 3 && p.surface == TerrainSurface::Ground;
    let plan = TerrainPlan::new(hf, scene_footprints(scene), p, scene.tank.lo[2]);
    let (y0, d) = y_of_rows(&walk, scene);
    let mut t = count(&walk, &mut shore, &plan, &over::<D>(scene));
    (t.y0, t.d, t.ground) = (y0, d, ground);
    Some(t)
}

fn y_of_rows<const D: usize>(walk: &Walk<D>, scene: &Scene) -> (f64, f64) {
    let d = scene.spacing;
    let j = lattice_rows(walk)[0];
    (scene.tank.lo[1] + (j as f64 + 0.5) * d, d)
}

/// The particles of the rows `rows` of a terrain scene (indices of the lattice's rows from
/// the south, [`RowTable::rows_within`]) that `keep` accepts, each with its identifier in the
/// whole scene, then the beaches' ([`crate::scene::build_particles_where`] over those rows).
pub fn build_rows_where<const D: usize>(
    scene: &Scene,
    table: &RowTable,
    rows: Range<usize>,
    keep: Keep<'_, D>,
) -> BuiltScene<D> {
    let walk = Walk::<D>::new(scene);
    let mut shore = Shore::<D>::new(scene);
    let mut ps = Sink::new(keep);
    if let Some((hf, p)) = raster_params(scene, D).filter(|_| shore.replaces_floor()) {
        let foot = scene_footprints(scene);
        let z0 = scene.tank.lo[2];
        let plan = TerrainPlan::given(hf, foot, p, z0, &table.roofs, table.connected.clone());
        let rows = rows.start.min(table.rows())..rows.end.min(table.rows());
        number(
            &walk,
            &mut shore,
            &plan,
            &over::<D>(scene),
            table,
            rows,
            &mut ps,
        );
    }
    finish(ps.ps, walk.tlo, walk.thi, walk.obstacles, shore.solids())
}

/// On [`TerrainSurface::Ground`], puts in `table` the fill's carry into the first plan row
/// of each run of rows that starts at a lattice row of `starts`, so that a build of that run
/// makes no row south of it ([`build_rows_where`]); nothing on the lattice.
pub fn add_fill_carries<const D: usize>(scene: &Scene, table: &mut RowTable, starts: &[usize]) {
    let Some((hf, p)) = raster_params(scene, D) else {
        return;
    };
    if p.surface != TerrainSurface::Ground || D == 2 {
        return;
    }
    let walk = Walk::<D>::new(scene);
    let all = lattice_rows(&walk);
    let mut want: Vec<usize> = starts
        .iter()
        .filter_map(|&r| all.get(r))
        .filter(|&&j| j > 0)
        .map(|&j| j as usize)
        .collect();
    want.sort_unstable();
    want.dedup();
    let Some(&last) = want.last() else {
        return;
    };
    let (foot, z0) = (scene_footprints(scene), scene.tank.lo[2]);
    let plan = TerrainPlan::given(hf, foot, p, z0, &table.roofs, table.connected.clone());
    let over = over::<D>(scene);
    let mut stream = plan.rows(&over);
    // After the stream yields row j − 1, its fill holds what row j is handed.
    while let Some(row) = stream.next() {
        if row.j + 1 > last {
            break;
        }
        if want.binary_search(&(row.j + 1)).is_ok() {
            if let Some(c) = stream.fill_carry() {
                table.carries.push((row.j + 1, c));
            }
        }
    }
}
