//! The column pass of the rasterizer: ground and roof surface per lattice column, which
//! columns hold buildings and water, and the vertical range of wall, dummy and fluid levels.

use super::buildings::BuildingPlan;
use super::{Building, RasterParams, TerrainSurface};

/// Per-column results, row-major (j from the south), all levels in lattice units.
#[derive(Clone, Debug)]
pub struct Columns {
    /// Columns in x.
    pub nx: usize,
    /// Columns in y.
    pub ny: usize,
    /// Ground height at the column centre, CRS vertical units (m).
    pub ground: Vec<f64>,
    /// Inside the region of interest (its polygon, when one is given).
    pub active: Vec<bool>,
    /// Building (1-based id into the building list) covering the column; 0 = none.
    pub building: Vec<u32>,
    /// Highest solid level (lattice level k has its centre at z_origin + (k + ½) d).
    pub top: Vec<i64>,
    /// Lowest wall level; levels below it down to `low` are dummies.
    pub wall_low: Vec<i64>,
    /// Lowest solid level kept (deeper levels are outside every kernel support).
    pub low: Vec<i64>,
    /// Water surface over the column, m (NEG_INFINITY = dry).
    pub water: Vec<f64>,
    /// Roof height of each building, m (index id − 1).
    pub roof: Vec<f64>,
    /// Vertical shift of the column's particles off the lattice levels, m, in (−d/2, d/2]:
    /// the top wall particle's centre then lies d/2 under the surface (0 everywhere on
    /// [`TerrainSurface::Lattice`]).
    pub shift: Vec<f64>,
    /// Fluid layers of the column's water on [`TerrainSurface::Ground`] ([`fill_layers`]).
    pub fill: Vec<u32>,
    /// Where the columns stand.
    pub mode: TerrainSurface,
}

impl Columns {
    /// The solid surface of column c: its ground, or the roof of the building on it, m.
    pub fn surface(&self, c: usize) -> f64 {
        match self.building[c] {
            0 => self.ground[c],
            id => self.ground[c].max(self.roof[id as usize - 1]),
        }
    }

    /// Fluid levels of column c: top + 1 up to the highest level below the water surface
    /// (on the ground: its `fill` layers; their centres lie `shift` off the levels).
    pub fn fluid_range(&self, c: usize, z_origin: f64, d: f64) -> std::ops::Range<i64> {
        let w = self.water[c];
        if !w.is_finite() {
            return 0..0;
        }
        if self.mode == TerrainSurface::Ground {
            return (self.top[c] + 1)..(self.top[c] + 1 + self.fill[c] as i64);
        }
        let hi = ((w - z_origin) / d - 0.5).ceil() as i64; // first level at or above w
        (self.top[c] + 1)..hi.max(self.top[c] + 1)
    }
}

/// Runs the column pass over the region of interest: the rows of [`super::TerrainPlan`]
/// gathered into one grid.
pub fn columns<'a>(
    hf: impl Into<super::Ground<'a>>,
    buildings: &'a [Building],
    p: &RasterParams,
    z_origin: f64,
) -> Columns {
    let plan = super::TerrainPlan::new(hf, buildings, p.clone(), z_origin);
    let (nx, ny) = plan.size();
    let mut c = Columns {
        nx,
        ny,
        ground: Vec::with_capacity(nx * ny),
        active: Vec::with_capacity(nx * ny),
        building: Vec::with_capacity(nx * ny),
        top: Vec::with_capacity(nx * ny),
        wall_low: Vec::with_capacity(nx * ny),
        low: Vec::with_capacity(nx * ny),
        water: Vec::with_capacity(nx * ny),
        roof: plan.roofs().to_vec(),
        shift: Vec::with_capacity(nx * ny),
        fill: Vec::with_capacity(nx * ny),
        mode: p.surface,
    };
    for r in plan.rows(&|_, _, w| w) {
        c.ground.extend(r.ground);
        c.active.extend(r.active);
        c.building.extend(r.building);
        c.top.extend(r.top);
        c.wall_low.extend(r.wall_low);
        c.low.extend(r.low);
        c.water.extend(r.water);
        c.shift.extend(r.shift);
        c.fill.extend(r.fill);
    }
    c
}

/// The building of every column of an `nx` × `ny` plan whose first column's corner is
/// `origin` (spacing `d`), and each building's roof height (index id − 1), from the ground at
/// a column (`ground(c)`, m), as [`BuildingPlan`] finds them. The column pass's own
/// buildings, for a caller that needs no other part of the pass (the loads' bodies).
pub fn building_grid(
    nx: usize,
    ny: usize,
    origin: [f64; 2],
    d: f64,
    buildings: &[Building],
    ground: impl Fn(usize) -> f64,
) -> (Vec<u32>, Vec<f64>) {
    let plan = BuildingPlan::new(nx, ny, origin, d, buildings, None, |i, j| {
        ground(j * nx + i)
    });
    let mut rows = plan.rows(buildings, 0);
    let building = (0..ny).flat_map(|_| rows.next_row()).collect();
    (building, plan.roof)
}

pub(super) fn level_below(z: f64, z_origin: f64, d: f64) -> i64 {
    // Highest k with z_origin + (k + ½) d < z.
    ((z - z_origin) / d - 0.5).ceil() as i64 - 1
}

/// Minimum over a window of half-width r along a row.
pub(super) fn row_min(v: &[i64], r: usize) -> Vec<i64> {
    let n = v.len();
    (0..n)
        .map(|i| {
            v[i.saturating_sub(r)..=(i + r).min(n - 1)]
                .iter()
                .copied()
                .min()
                .unwrap_or(0)
        })
        .collect()
}
