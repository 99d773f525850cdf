//! Which building stands on each lattice column, and each building's roof, a row of columns
//! at a time: a plan of many rows never holds a grid of them (docs/decisions.md "Scaling
//! model").

use super::Building;
use geo::{Contains, Point};

/// The columns a footprint takes.
#[derive(Clone, Copy, Debug)]
enum Span {
    /// None inside the plan (no bounding box, or a centroid outside it).
    Empty,
    /// The columns of this box (half-open, in columns) whose centre lies inside the footprint.
    Cover([usize; 4]),
    /// A footprint narrower than the spacing: the one column under its centroid (i, j).
    Centroid(usize, usize),
}

impl Span {
    fn rows(&self) -> (usize, usize) {
        match *self {
            Span::Empty => (0, 0),
            Span::Cover([_, _, j0, j1]) => (j0, j1),
            Span::Centroid(_, j) => (j, j + 1),
        }
    }
}

/// Every footprint's columns and flat roof over an `nx` × `ny` plan of spacing `d` whose
/// first column's corner is `origin`: a footprint takes the columns whose centre lies inside
/// it (one narrower than the spacing the column under its centroid), its roof is their mean
/// ground plus its height, and a column inside two footprints takes the building with the
/// higher roof (the first of equal ones). Holds a box and a roof per building, no grid.
#[derive(Clone, Debug)]
pub struct BuildingPlan {
    nx: usize,
    origin: [f64; 2],
    d: f64,
    spans: Vec<Span>,
    /// Roof height of each building, m (index id − 1; NEG_INFINITY: it takes no column).
    pub roof: Vec<f64>,
    /// The buildings by their first row.
    by_row: Vec<usize>,
}

impl BuildingPlan {
    /// The plan of `buildings`, with the ground at column (i, j) from `ground` (m), or with
    /// the roofs `roofs` (m, one per building, as a plan with the ground made them).
    pub fn new(
        nx: usize,
        ny: usize,
        origin: [f64; 2],
        d: f64,
        buildings: &[Building],
        roofs: Option<&[f64]>,
        ground: impl Fn(usize, usize) -> f64,
    ) -> Self {
        let [x0, y0] = origin;
        let centre =
            |i: usize, j: usize| Point::new(x0 + (i as f64 + 0.5) * d, y0 + (j as f64 + 0.5) * d);
        let mut roof = vec![f64::NEG_INFINITY; buildings.len()];
        let mut spans = vec![Span::Empty; buildings.len()];
        for (b_idx, b) in buildings.iter().enumerate() {
            let Some(r) = geo::BoundingRect::bounding_rect(&b.polygon) else {
                continue;
            };
            let i_lo = (((r.min().x - x0) / d - 0.5).floor().max(0.0)) as usize;
            let j_lo = (((r.min().y - y0) / d - 0.5).floor().max(0.0)) as usize;
            let i_hi = (((r.max().x - x0) / d).ceil().max(0.0) as usize).min(nx);
            let j_hi = (((r.max().y - y0) / d).ceil().max(0.0) as usize).min(ny);
            let (mut sum, mut n) = (0.0, 0usize);
            for j in j_lo..j_hi {
                for i in i_lo..i_hi {
                    if b.polygon.contains(&centre(i, j)) {
                        if roofs.is_none() {
                            sum += ground(i, j);
                        }
                        n += 1;
                    }
                }
            }
            if n > 0 {
                spans[b_idx] = Span::Cover([i_lo, i_hi, j_lo, j_hi]);
            } else {
                // A footprint narrower than the spacing still stands: it takes the column
                // under its centroid.
                let Some(c) = geo::Centroid::centroid(&b.polygon) else {
                    continue;
                };
                let (fi, fj) = ((c.x() - x0) / d, (c.y() - y0) / d);
                if fi < 0.0 || fj < 0.0 || fi >= nx as f64 || fj >= ny as f64 {
                    continue;
                }
                let (i, j) = (fi as usize, fj as usize);
                spans[b_idx] = Span::Centroid(i, j);
                if roofs.is_none() {
                    sum = ground(i, j);
                }
                n = 1;
            }
            roof[b_idx] = match roofs {
                Some(r) => r[b_idx],
                None => sum / n as f64 + b.height,
            };
        }
        let mut by_row: Vec<usize> = (0..buildings.len())
            .filter(|&b| !matches!(spans[b], Span::Empty))
            .collect();
        by_row.sort_by_key(|&b| spans[b].rows().0);
        Self {
            nx,
            origin,
            d,
            spans,
            roof,
            by_row,
        }
    }

    /// The rows of the plan's building grid, from row `j0` north.
    pub fn rows<'a>(&'a self, buildings: &'a [Building], j0: usize) -> BuildingRows<'a> {
        BuildingRows {
            plan: self,
            buildings,
            j: j0,
            next: 0,
            open: Vec::new(),
        }
    }
}

/// [`BuildingPlan`]'s grid a row at a time ([`BuildingRows::next_row`]).
pub struct BuildingRows<'a> {
    plan: &'a BuildingPlan,
    buildings: &'a [Building],
    j: usize,
    /// The next building of `by_row` not yet open.
    next: usize,
    /// The buildings whose rows hold the current one, in the list's order.
    open: Vec<usize>,
}

impl BuildingRows<'_> {
    /// The building (1-based id; 0 = none) of each column of the next row.
    pub fn next_row(&mut self) -> Vec<u32> {
        let p = self.plan;
        let j = self.j;
        self.j += 1;
        while let Some(&b) = p.by_row.get(self.next) {
            if p.spans[b].rows().0 > j {
                break;
            }
            let at = self.open.partition_point(|&o| o < b);
            self.open.insert(at, b);
            self.next += 1;
        }
        self.open.retain(|&b| p.spans[b].rows().1 > j);
        let [x0, y0] = p.origin;
        let y = y0 + (j as f64 + 0.5) * p.d;
        let mut row = vec![0u32; p.nx];
        let take = |i: usize, b: usize, row: &mut Vec<u32>| {
            let prev = row[i];
            if prev == 0 || p.roof[prev as usize - 1] < p.roof[b] {
                row[i] = self.buildings[b].id;
            }
        };
        for &b in &self.open {
            match p.spans[b] {
                Span::Cover([i0, i1, _, _]) => {
                    for i in i0..i1 {
                        let x = x0 + (i as f64 + 0.5) * p.d;
                        if self.buildings[b].polygon.contains(&Point::new(x, y)) {
                            take(i, b, &mut row);
                        }
                    }
                }
                Span::Centroid(i, _) => take(i, b, &mut row),
                Span::Empty => {}
            }
        }
        row
    }
}
