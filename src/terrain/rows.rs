//! The column pass a row at a time ([`ColumnStream`]): what [`super::columns`] gives for the
//! whole plan, row by row from the south, holding a few rows, the buildings' roofs and the
//! runs of still water connected to the plan's edge, never a grid of the plan
//! (docs/decisions.md "Scaling model").

use super::buildings::{BuildingPlan, BuildingRows};
use super::fill::FillStream;
use super::{Building, HeightField, RasterParams, TerrainSurface};
use geo::{Contains, Point};
use std::collections::VecDeque;

/// One row of the column pass (row `j`, from the south): the fields of [`super::Columns`]
/// over its `nx` columns, and `still`, the water that [`ColumnStream::new`]'s `over` adds.
#[derive(Clone, Debug, Default)]
pub struct ColumnRow {
    /// The row, from the south.
    pub j: usize,
    /// Ground height at each column's centre, m.
    pub ground: Vec<f64>,
    /// Inside the region of interest.
    pub active: Vec<bool>,
    /// Building (1-based id) on the column; 0 = none.
    pub building: Vec<u32>,
    /// Highest solid level.
    pub top: Vec<i64>,
    /// Lowest wall level.
    pub wall_low: Vec<i64>,
    /// Lowest solid level kept.
    pub low: Vec<i64>,
    /// Still-water surface, m (NEG_INFINITY: dry).
    pub water: Vec<f64>,
    /// The water with what `over` adds (the scene's water blocks), m.
    pub still: Vec<f64>,
    /// Vertical shift of the column's particles off the lattice levels, m.
    pub shift: Vec<f64>,
    /// Fluid layers of `still` on [`TerrainSurface::Ground`] (0 on the lattice).
    pub fill: Vec<u32>,
}

/// What every row of a pass shares, made once per plan: the buildings' roofs and the runs of
/// still water connected to the edge (one pass over the plan's rows).
pub struct TerrainPlan<'a> {
    hf: &'a HeightField,
    buildings: &'a [Building],
    p: RasterParams,
    z0: f64,
    nx: usize,
    ny: usize,
    plan: BuildingPlan,
    /// Per row, the runs [i0, i1) of wet columns connected to the edge (`p.connected`).
    connected: Option<Vec<Vec<(usize, usize)>>>,
}

impl<'a> TerrainPlan<'a> {
    /// The plan of the column pass over `p.roi` on vertical origin `z0` (m).
    pub fn new(hf: &'a HeightField, buildings: &'a [Building], p: RasterParams, z0: f64) -> Self {
        let d = p.spacing;
        let [x0, y0, x1, y1] = p.roi;
        let nx = ((x1 - x0) / d).floor().max(1.0) as usize;
        let ny = ((y1 - y0) / d).floor().max(1.0) as usize;
        let ground =
            |i: usize, j: usize| hf.sample(x0 + (i as f64 + 0.5) * d, y0 + (j as f64 + 0.5) * d);
        let plan = BuildingPlan::new(nx, ny, [x0, y0], d, buildings, ground);
        let connected = match (p.still_water, p.connected) {
            (Some(eta), true) => {
                let mut rows = plan.rows(buildings);
                Some(connected_runs(nx, ny, |j| {
                    let building = rows.next_row();
                    (0..nx)
                        .map(|i| building[i] == 0 && ground(i, j) < eta)
                        .collect()
                }))
            }
            _ => None,
        };
        Self {
            hf,
            buildings,
            p,
            z0,
            nx,
            ny,
            plan,
            connected,
        }
    }

    /// Columns in x and in y.
    pub fn size(&self) -> (usize, usize) {
        (self.nx, self.ny)
    }

    /// Each building's roof height, m (index id − 1).
    pub fn roofs(&self) -> &[f64] {
        &self.plan.roof
    }

    /// The rows of the pass; `over(x, y, water)` (the column's centre, m, and its still
    /// water) gives the water a column without a building holds besides (f64::max of both).
    pub fn rows<'b>(&'b self, over: &'b dyn Fn(f64, f64, f64) -> f64) -> ColumnStream<'b> {
        ColumnStream {
            t: self,
            over,
            buildings: self.plan.rows(self.buildings),
            base: VecDeque::new(),
            next_base: 0,
            next_row: 0,
            fill: (self.p.surface == TerrainSurface::Ground).then(|| FillStream::new(self.nx)),
            pending: VecDeque::new(),
            finished: false,
        }
    }
}

/// A row's own fields and its minima of `top` along the row (reach 1 and the wall layers).
struct Base {
    row: ColumnRow,
    min1: Vec<i64>,
    min_nw: Vec<i64>,
}

/// The rows of a [`TerrainPlan`] (an iterator, from the south).
pub struct ColumnStream<'b> {
    t: &'b TerrainPlan<'b>,
    over: &'b dyn Fn(f64, f64, f64) -> f64,
    buildings: BuildingRows<'b>,
    /// Rows made, from `next_base − len` on.
    base: VecDeque<Base>,
    next_base: usize,
    next_row: usize,
    fill: Option<FillStream>,
    /// Rows waiting for the row north of them to settle their layers.
    pending: VecDeque<ColumnRow>,
    /// The last row's layers are settled.
    finished: bool,
}

fn level_below(z: f64, z_origin: f64, d: f64) -> i64 {
    // Highest k with z_origin + (k + ½) d < z.
    ((z - z_origin) / d - 0.5).ceil() as i64 - 1
}

/// Minimum over a window of half-width r along a row.
fn row_min(v: &[i64], r: usize) -> Vec<i64> {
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

impl ColumnStream<'_> {
    fn make_base(&mut self, j: usize) -> Base {
        let (t, p) = (self.t, &self.t.p);
        let d = p.spacing;
        let (x0, y0) = (p.roi[0], p.roi[1]);
        let cx = |i: usize| x0 + (i as f64 + 0.5) * d;
        let y = y0 + (j as f64 + 0.5) * d;
        let ground: Vec<f64> = (0..t.nx).map(|i| t.hf.sample(cx(i), y)).collect();
        let building = self.buildings.next_row();
        let roof = &t.plan.roof;
        let surface = |i: usize| match building[i] {
            0 => ground[i],
            id => ground[i].max(roof[id as usize - 1]),
        };
        let top: Vec<i64> = (0..t.nx)
            .map(|i| level_below(surface(i), t.z0, d))
            .collect();
        let active: Vec<bool> = match &p.roi_polygon {
            None => vec![true; t.nx],
            Some(poly) => (0..t.nx)
                .map(|i| poly.contains(&Point::new(cx(i), y)))
                .collect(),
        };
        let mut water = vec![f64::NEG_INFINITY; t.nx];
        if let Some(eta) = p.still_water {
            match &t.connected {
                Some(runs) => {
                    for &(a, b) in &runs[j] {
                        water[a..b].iter_mut().for_each(|w| *w = eta);
                    }
                }
                None => {
                    for i in 0..t.nx {
                        if building[i] == 0 && ground[i] < eta {
                            water[i] = eta;
                        }
                    }
                }
            }
        }
        for r in &p.water {
            for i in 0..t.nx {
                let x = cx(i);
                let inside = x >= r.bbox[0] && x <= r.bbox[2] && y >= r.bbox[1] && y <= r.bbox[3];
                if inside && building[i] == 0 && ground[i] < r.level {
                    water[i] = water[i].max(r.level);
                }
            }
        }
        for (w, a) in water.iter_mut().zip(&active) {
            if !a {
                *w = f64::NEG_INFINITY;
            }
        }
        let still: Vec<f64> = (0..t.nx)
            .map(|i| match building[i] {
                0 => (self.over)(cx(i), y, water[i]),
                _ => water[i],
            })
            .collect();
        let shift = match p.surface {
            TerrainSurface::Lattice => vec![0.0; t.nx],
            TerrainSurface::Ground => (0..t.nx)
                .map(|i| surface(i) - 0.5 * d - (t.z0 + (top[i] as f64 + 0.5) * d))
                .collect(),
        };
        let nw = p.layers.max(1);
        Base {
            min1: row_min(&top, 1),
            min_nw: row_min(&top, nw),
            row: ColumnRow {
                j,
                ground,
                active,
                building,
                top,
                water,
                still,
                shift,
                ..Default::default()
            },
        }
    }

    /// Row j with its wall and dummy levels (the minima of `top` over the rows around it).
    fn settle_levels(&mut self, j: usize) -> ColumnRow {
        let (ny, nw) = (self.t.ny, self.t.p.layers.max(1));
        while self.next_base < ny && self.next_base <= j + nw {
            let b = self.make_base(self.next_base);
            self.base.push_back(b);
            self.next_base += 1;
        }
        while self.next_base - self.base.len() + nw < j {
            self.base.pop_front();
        }
        let first = self.next_base - self.base.len();
        let near = |r: usize, i: usize, pick: fn(&Base) -> &Vec<i64>| {
            (j.saturating_sub(r)..=(j + r).min(ny - 1))
                .map(|jj| pick(&self.base[jj - first])[i])
                .min()
                .unwrap_or(0)
        };
        let me = &self.base[j - first].row;
        let nx = me.top.len();
        let mut wall_low = vec![0; nx];
        let mut low = vec![0; nx];
        for i in 0..nx {
            let top = me.top[i];
            wall_low[i] = near(1, i, |b| &b.min1).min(top);
            low[i] = (near(nw, i, |b| &b.min_nw) + 1 - nw as i64).min(top);
        }
        // The rows after it read only its minima: its fields move out.
        let mut row = std::mem::take(&mut self.base[j - first].row);
        row.wall_low = wall_low;
        row.low = low;
        row
    }
}

impl Iterator for ColumnStream<'_> {
    type Item = ColumnRow;

    fn next(&mut self) -> Option<ColumnRow> {
        let (d, ny) = (self.t.p.spacing, self.t.ny);
        let ground = self.fill.is_some();
        loop {
            // On the ground a row is done once the row north of it is known (or it is the last).
            if !ground || self.finished || self.pending.len() > 1 {
                if let Some(row) = self.pending.pop_front() {
                    return Some(row);
                }
            }
            if self.next_row >= ny {
                if !ground || self.finished {
                    return None;
                }
                self.finished = true;
                let last = self.fill.as_mut().and_then(FillStream::finish);
                if let (Some(f), Some(row)) = (last, self.pending.back_mut()) {
                    row.fill = f;
                }
                continue;
            }
            let mut row = self.settle_levels(self.next_row);
            self.next_row += 1;
            match self.fill.as_mut() {
                None => row.fill = vec![0; row.top.len()],
                Some(f) => {
                    let roof = &self.t.plan.roof;
                    let depth = (0..row.top.len())
                        .map(|i| {
                            let s = match row.building[i] {
                                0 => row.ground[i],
                                id => row.ground[i].max(roof[id as usize - 1]),
                            };
                            (row.still[i] - s) / d
                        })
                        .collect();
                    if let (Some(layers), Some(prev)) = (f.push(depth), self.pending.back_mut()) {
                        prev.fill = layers;
                    }
                }
            }
            self.pending.push_back(row);
        }
    }
}

/// The runs [i0, i1) of each row of an `nx` × `ny` plan whose columns are wet (`wet(j)`, row
/// by row from the south) and 4-connected through wet columns to a column on the plan's
/// edge: the flood fill from the edge, found a row at a time with a union–find of each row's
/// runs (Hoshen & Kopelman 1976), holding the runs and not a grid.
pub fn connected_runs(
    nx: usize,
    ny: usize,
    mut wet: impl FnMut(usize) -> Vec<bool>,
) -> Vec<Vec<(usize, usize)>> {
    let mut parent: Vec<u32> = Vec::new();
    let mut edge: Vec<bool> = Vec::new();
    fn find(parent: &mut [u32], mut a: u32) -> u32 {
        while parent[a as usize] != a {
            let up = parent[parent[a as usize] as usize];
            parent[a as usize] = up;
            a = up;
        }
        a
    }
    let mut rows: Vec<Vec<(usize, usize, u32)>> = Vec::with_capacity(ny);
    for j in 0..ny {
        let w = wet(j);
        let mut runs = Vec::new();
        let mut i = 0;
        while i < nx {
            if !w[i] {
                i += 1;
                continue;
            }
            let a = i;
            while i < nx && w[i] {
                i += 1;
            }
            let label = parent.len() as u32;
            parent.push(label);
            edge.push(j == 0 || j + 1 == ny || a == 0 || i == nx);
            runs.push((a, i, label));
        }
        if let Some(prev) = rows.last() {
            // Runs of the row below that share a column are one region.
            let mut k = 0;
            for &(a, b, l) in &runs {
                while k < prev.len() && prev[k].1 <= a {
                    k += 1;
                }
                let mut m = k;
                while m < prev.len() && prev[m].0 < b {
                    let (ra, rb) = (find(&mut parent, l), find(&mut parent, prev[m].2));
                    if ra != rb {
                        let e = edge[ra as usize] || edge[rb as usize];
                        parent[rb as usize] = ra;
                        edge[ra as usize] = e;
                    }
                    m += 1;
                }
            }
        }
        rows.push(runs);
    }
    rows.into_iter()
        .map(|runs| {
            runs.into_iter()
                .filter(|&(_, _, l)| {
                    let r = find(&mut parent, l);
                    edge[r as usize]
                })
                .map(|(a, b, _)| (a, b))
                .collect()
        })
        .collect()
}
