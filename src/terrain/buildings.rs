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
    /// the roofs `roofs` (m, one per building, as a plan with the ground made them). The
    /// ground is read row by row from the south (a pass over bands of the raster reads each
    /// once); each footprint's sum runs over its rows from the south and each row from the
    /// west, whatever the other footprints.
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
        let nb = buildings.len();
        let boxes: Vec<Option<[usize; 4]>> = buildings
            .iter()
            .map(|b| {
                let r = geo::BoundingRect::bounding_rect(&b.polygon)?;
                let i_lo = (((r.min().x - x0) / d - 0.5).floor().max(0.0)) as usize;
                let j_lo = (((r.min().y - y0) / d - 0.5).floor().max(0.0)) as usize;
                let i_hi = (((r.max().x - x0) / d).ceil().max(0.0) as usize).min(nx);
                let j_hi = (((r.max().y - y0) / d).ceil().max(0.0) as usize).min(ny);
                Some([i_lo, i_hi, j_lo, j_hi])
            })
            .collect();
        // A footprint narrower than the spacing still stands: the column under its centroid.
        let centroid: Vec<Option<(usize, usize)>> = buildings
            .iter()
            .zip(&boxes)
            .map(|(b, bx)| {
                bx.as_ref()?;
                let c = geo::Centroid::centroid(&b.polygon)?;
                let (fi, fj) = ((c.x() - x0) / d, (c.y() - y0) / d);
                let inside = fi >= 0.0 && fj >= 0.0 && fi < nx as f64 && fj < ny as f64;
                inside.then_some((fi as usize, fj as usize))
            })
            .collect();
        let (mut sum, mut n) = (vec![0.0; nb], vec![0usize; nb]);
        let mut at_centroid = vec![f64::NAN; nb];
        let mut by_lo: Vec<usize> = (0..nb).filter(|&b| boxes[b].is_some()).collect();
        by_lo.sort_by_key(|&b| boxes[b].map_or(0, |x| x[2]));
        let mut by_centroid: Vec<usize> = (0..nb).filter(|&b| centroid[b].is_some()).collect();
        by_centroid.sort_by_key(|&b| centroid[b].map_or(0, |c| c.1));
        let (mut next, mut next_c, mut open) = (0, 0, Vec::new());
        for j in 0..ny {
            while let Some(&b) = by_lo
                .get(next)
                .filter(|&&b| boxes[b].is_some_and(|x| x[2] <= j))
            {
                open.push(b);
                next += 1;
            }
            open.retain(|&b| boxes[b].is_some_and(|x| x[3] > j));
            for &b in &open {
                let [i_lo, i_hi, ..] = boxes[b].unwrap_or_default();
                for i in i_lo..i_hi {
                    if buildings[b].polygon.contains(&centre(i, j)) {
                        if roofs.is_none() {
                            sum[b] += ground(i, j);
                        }
                        n[b] += 1;
                    }
                }
            }
            while let Some(&b) = by_centroid.get(next_c) {
                match centroid[b] {
                    Some((i, jc)) if jc == j => {
                        if roofs.is_none() {
                            at_centroid[b] = ground(i, j);
                        }
                        next_c += 1;
                    }
                    _ => break,
                }
            }
            if open.is_empty() && next == by_lo.len() && next_c == by_centroid.len() {
                break;
            }
        }
        let mut roof = vec![f64::NEG_INFINITY; nb];
        let mut spans = vec![Span::Empty; nb];
        for b in 0..nb {
            let (s, k) = match (boxes[b], centroid[b]) {
                (Some(bx), _) if n[b] > 0 => {
                    spans[b] = Span::Cover(bx);
                    (sum[b], n[b])
                }
                (_, Some((i, j))) => {
                    spans[b] = Span::Centroid(i, j);
                    (at_centroid[b], 1)
                }
                _ => continue,
            };
            roof[b] = match roofs {
                Some(r) => r[b],
                None => s / k as f64 + buildings[b].height,
            };
        }
        let mut by_row: Vec<usize> = (0..nb)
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
