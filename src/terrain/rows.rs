//! The column pass a row at a time ([`ColumnStream`]): what [`super::columns`] gives for the
//! whole plan, row by row from the south, holding a few rows, the buildings' roofs and the
//! runs of still water connected to the plan's edge, never a grid of the plan
//! (docs/decisions.md "Scaling model").

use super::buildings::{BuildingPlan, BuildingRows};
use super::columns::{level_below, row_min};
use super::fill::FillStream;
use super::{connected_runs, Building, Ground, RasterParams, TerrainSurface};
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

/// Per row of a plan, the runs [i0, i1) of its columns that hold still water connected to
/// the plan's edge.
pub type Runs = Vec<Vec<(usize, usize)>>;

/// What every row of a pass shares, made once per plan: the buildings' roofs and the runs of
/// still water connected to the edge (one pass over the plan's rows).
pub struct TerrainPlan<'a> {
    ground: Ground<'a>,
    buildings: &'a [Building],
    p: RasterParams,
    z0: f64,
    nx: usize,
    ny: usize,
    plan: BuildingPlan,
    /// Per row, the runs [i0, i1) of wet columns connected to the edge (`p.connected`).
    connected: Option<Runs>,
}

impl<'a> TerrainPlan<'a> {
    /// The plan of the column pass over `p.roi` on vertical origin `z0` (m).
    pub fn new(
        hf: impl Into<Ground<'a>>,
        buildings: &'a [Building],
        p: RasterParams,
        z0: f64,
    ) -> Self {
        Self::made(hf.into(), buildings, p, z0, None)
    }

    /// The plan with what needs the whole plan's ground given, as [`TerrainPlan::roofs`] and
    /// [`TerrainPlan::connected`] of the plan over the whole field gave them: the roofs (a
    /// footprint's mean ground) and the connected still water. A pass over some rows then
    /// reads the field only around them (docs/decisions.md "Scaling model").
    pub fn given(
        hf: impl Into<Ground<'a>>,
        buildings: &'a [Building],
        p: RasterParams,
        z0: f64,
        roofs: &[f64],
        connected: Option<Runs>,
    ) -> Self {
        Self::made(hf.into(), buildings, p, z0, Some((roofs, connected)))
    }

    fn made(
        g: Ground<'a>,
        buildings: &'a [Building],
        p: RasterParams,
        z0: f64,
        given: Option<(&[f64], Option<Runs>)>,
    ) -> Self {
        let d = p.spacing;
        let [x0, y0, x1, y1] = p.roi;
        let nx = ((x1 - x0) / d).floor().max(1.0) as usize;
        let ny = ((y1 - y0) / d).floor().max(1.0) as usize;
        let (cx, cy) = (
            |i: usize| x0 + (i as f64 + 0.5) * d,
            |j| y0 + (j as f64 + 0.5) * d,
        );
        let ground = |i: usize, j: usize| g.sample(cx(i), cy(j));
        let roofs = given.as_ref().map(|g| g.0);
        let plan = BuildingPlan::new(nx, ny, [x0, y0], d, buildings, roofs, ground);
        let connected = match (given, p.still_water, p.connected) {
            (Some((_, runs)), _, _) => runs,
            (None, Some(eta), true) => {
                let mut rows = plan.rows(buildings, 0);
                Some(connected_runs(nx, ny, |j| {
                    let (building, f) = (rows.next_row(), g.at(cy(j)));
                    (0..nx)
                        .map(|i| building[i] == 0 && f.sample(cx(i), cy(j)) < eta)
                        .collect()
                }))
            }
            _ => None,
        };
        Self {
            ground: g,
            buildings,
            p,
            z0,
            nx,
            ny,
            plan,
            connected,
        }
    }

    /// The runs of still water connected to the plan's edge, per row (none when the scene
    /// fills every column below its level, or has no level).
    pub fn connected(&self) -> Option<&Runs> {
        self.connected.as_ref()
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
        self.rows_from(over, 0, None)
    }

    /// The rows of the pass from row `j0` on, the same as [`TerrainPlan::rows`] gives them.
    /// On [`TerrainSurface::Ground`] the fill needs `carry`, what the rows south of `j0`
    /// hand on to it ([`ColumnStream::fill_carry`]); without it the stream makes those rows
    /// too and yields from `j0`. The field is read from
    /// `layers` rows south of `j0` and one row beyond the last row asked for.
    pub fn rows_from<'b>(
        &'b self,
        over: &'b dyn Fn(f64, f64, f64) -> f64,
        j0: usize,
        carry: Option<Vec<f64>>,
    ) -> ColumnStream<'b> {
        let ground = self.p.surface == TerrainSurface::Ground;
        let j0 = j0.min(self.ny);
        let (start, carry) = match (ground, carry) {
            (true, Some(c)) if c.len() == self.nx => (j0, Some(c)),
            (true, _) => (0, None),
            (false, _) => (j0, None),
        };
        let first = start.saturating_sub(self.p.layers.max(1));
        let mut fill = ground.then(|| FillStream::new(self.nx));
        if let (Some(f), Some(c)) = (fill.as_mut(), carry) {
            f.set_carry(c);
        }
        ColumnStream {
            t: self,
            over,
            buildings: self.plan.rows(self.buildings, first),
            base: VecDeque::new(),
            next_base: first,
            next_row: start,
            fill,
            pending: VecDeque::new(),
            finished: false,
            from: j0,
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
    /// The first row yielded.
    from: usize,
}

impl ColumnStream<'_> {
    fn make_base(&mut self, j: usize) -> Base {
        let (t, p) = (self.t, &self.t.p);
        let d = p.spacing;
        let (x0, y0) = (p.roi[0], p.roi[1]);
        let cx = |i: usize| x0 + (i as f64 + 0.5) * d;
        let y = y0 + (j as f64 + 0.5) * d;
        let f = t.ground.at(y);
        let ground: Vec<f64> = (0..t.nx).map(|i| f.sample(cx(i), y)).collect();
        drop(f);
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

impl ColumnStream<'_> {
    /// On [`TerrainSurface::Ground`], what the rows yielded so far hand on to the next row's
    /// fill (to start a stream there, [`TerrainPlan::rows_from`]); none on the lattice.
    pub fn fill_carry(&self) -> Option<Vec<f64>> {
        self.fill.as_ref().map(|f| f.carry().to_vec())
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
                    if row.j < self.from {
                        continue;
                    }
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
