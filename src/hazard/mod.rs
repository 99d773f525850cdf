//! Hazard accumulators on a raster (GeoClaw fgmax vocabulary): maximum flow depth `h`, maximum
//! speed `s`, maximum momentum flux `hss` = h·s², `arrival_time`, time of the maximum depth
//! `tmax_h`, and the maximum surface elevation `eta` = ground + h. Free of GDAL/HDF5/MPI: the
//! run loop feeds it column sums, the io layer writes it.
//!
//! Depth of a cell = surface η − bed, the surface from the SPH field ([`surface`]: the colour
//! function integrated along the column, weighted over the cells around it with the projected
//! kernel), the bed the terrain raster's where one is given. Speed = |volume-weighted mean
//! velocity| around the column (the depth-averaged speed).

pub mod summary;
pub mod sums;
pub mod surface;
mod window;

pub use window::Window;

pub use sums::{column_sums, exact_column_sums, exact_window_sums, ColumnSums, ExactSums};

use serde::{Deserialize, Serialize};

/// A north-up raster in the run's local coordinates: cell (i, j) covers
/// x0 + i·cell … x0 + (i+1)·cell and y0 + j·cell …, row j = 0 at the south edge.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HazardGrid {
    /// West edge, m (local).
    pub x0: f64,
    /// South edge, m (local; 0 in 2-D).
    pub y0: f64,
    /// Cell edge, m.
    pub cell: f64,
    /// Columns.
    pub nx: usize,
    /// Rows (1 in 2-D).
    pub ny: usize,
}

impl HazardGrid {
    /// The grid covering x0..x1, y0..y1 (m) at `cell` (m); `align` (x, y) snaps the south-west
    /// corner down onto the lines x = align.0 + k·step.0 (the DEM's grid).
    pub fn covering(
        lo: [f64; 2],
        hi: [f64; 2],
        cell: f64,
        align: Option<([f64; 2], [f64; 2])>,
        dim: usize,
    ) -> Self {
        let mut o = lo;
        if let Some((a, step)) = align {
            for k in 0..2 {
                o[k] = a[k] + ((lo[k] - a[k]) / step[k] + 1e-9).floor() * step[k];
            }
        }
        let n = |k: usize| (((hi[k] - o[k]) / cell) - 1e-9).ceil().max(1.0) as usize;
        Self {
            x0: o[0],
            y0: if dim == 2 { 0.0 } else { o[1] },
            cell,
            nx: n(0),
            ny: if dim == 2 { 1 } else { n(1) },
        }
    }

    /// Cells.
    pub fn len(&self) -> usize {
        self.nx * self.ny
    }

    /// True for an empty grid.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The cell holding (x, y), row-major from the south row; `None` outside.
    #[inline]
    pub fn index(&self, x: f64, y: f64) -> Option<usize> {
        let i = ((x - self.x0) / self.cell).floor();
        let j = if self.ny == 1 {
            0.0
        } else {
            ((y - self.y0) / self.cell).floor()
        };
        if i < 0.0 || j < 0.0 || i >= self.nx as f64 || j >= self.ny as f64 {
            return None;
        }
        Some(j as usize * self.nx + i as usize)
    }

    /// Centre of cell k, m (local).
    pub fn centre(&self, k: usize) -> [f64; 2] {
        let (i, j) = (k % self.nx, k / self.nx);
        [
            self.x0 + (i as f64 + 0.5) * self.cell,
            self.y0 + (j as f64 + 0.5) * self.cell,
        ]
    }
}

/// The fgmax fields of a run. Times in s, depths in m, speeds in m/s, hss in m³/s².
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Accumulators {
    /// The raster.
    pub grid: HazardGrid,
    /// Depth one fluid particle adds to its cell: d^D / cell^(D−1), m.
    pub unit: f64,
    /// Rise of the depth over its first value that counts as arrival, m.
    pub arrival_depth: f64,
    /// Depth at the first update, m.
    pub h0: Vec<f64>,
    /// Maximum depth, m.
    pub h: Vec<f64>,
    /// Maximum speed, m/s.
    pub s: Vec<f64>,
    /// Maximum momentum flux h·s², m³/s².
    pub hss: Vec<f64>,
    /// First time the depth rose `arrival_depth` above h0, s; NaN = never.
    pub arrival_time: Vec<f64>,
    /// Time of the maximum depth, s; NaN = always dry.
    pub tmax_h: Vec<f64>,
    /// Bed the depth is measured from, m: the terrain raster at the cell centre where the
    /// solid there is the raster's ground rounded to the lattice, else the top of the highest
    /// solid particle in the cell at the start; NaN = no solid.
    pub ground: Vec<f64>,
    /// Top of the highest solid particle in the cell at the start, m (cells without a solid:
    /// the lowest top of the grid): the base of the column surfaces.
    pub top: Vec<f64>,
    /// Updates so far.
    pub updates: u64,
    /// Wall-clock time spent in updates, s.
    pub cost_s: f64,
    /// Where `grid` lies in the whole raster when these are one rank's cells (its own and
    /// those its readings reach, [`crate::parallel::columns`]); `None`: the whole raster.
    #[serde(default)]
    pub window: Option<Window>,
}

impl Accumulators {
    /// Empty fields on `grid` for particles of spacing `d` (m) in `dim` dimensions; `arrival`
    /// (m) default: half of one particle's depth; `top` the solids' top per cell (NaN: none),
    /// `ground` the bed (NaN: none).
    pub fn new(
        grid: HazardGrid,
        d: f64,
        dim: usize,
        arrival: Option<f64>,
        top: Vec<f64>,
        ground: Vec<f64>,
    ) -> Self {
        let n = grid.len();
        let unit = d.powi(dim as i32) / grid.cell.powi(dim as i32 - 1);
        let low = top
            .iter()
            .copied()
            .filter(|t| t.is_finite())
            .fold(f64::INFINITY, f64::min);
        let low = if low.is_finite() { low } else { 0.0 };
        let top: Vec<f64> = top
            .iter()
            .map(|&t| if t.is_finite() { t } else { low })
            .collect();
        Self {
            top,
            unit,
            arrival_depth: arrival.unwrap_or(0.5 * unit),
            h0: Vec::new(),
            h: vec![0.0; n],
            s: vec![0.0; n],
            hss: vec![0.0; n],
            arrival_time: vec![f64::NAN; n],
            tmax_h: vec![f64::NAN; n],
            ground,
            grid,
            updates: 0,
            cost_s: 0.0,
            window: None,
        }
    }

    /// The particle spacing d, m, from the depth of one particle (unit = d^D / cell^(D−1)),
    /// to 12 significant digits (the root leaves round-off: 0.1 → 0.10000000000000003).
    pub fn spacing(&self, dim: usize) -> f64 {
        let d = (self.unit * self.grid.cell.powi(dim as i32 - 1)).powf(1.0 / dim as f64);
        if d > 0.0 && d.is_finite() {
            let p = 10f64.powi(11 - d.log10().floor() as i32);
            (d * p).round() / p
        } else {
            d
        }
    }

    /// The bed per cell for the depth, m (the solid top where the cell has no bed).
    pub fn beds(&self) -> Vec<f64> {
        self.ground
            .iter()
            .zip(&self.top)
            .map(|(&g, &t)| if g.is_finite() { g } else { t })
            .collect()
    }

    /// Takes the column sums (over all ranks) of time `t` (s); `st` the run's kernel on the
    /// grid.
    /// `owned`: the cells this process keeps (`None`: all; a rank of a decomposed run keeps
    /// the cells of its columns, `crate::parallel::columns`).
    pub fn update(
        &mut self,
        t: f64,
        sums: &ColumnSums,
        st: &surface::Stencil,
        owned: Option<&[bool]>,
    ) {
        let n = self.grid.len();
        let first = self.h0.is_empty();
        if first {
            self.h0 = vec![0.0; n];
        }
        let beds = self.beds();
        let near = st.near_fluid(&self.grid, sums);
        for k in 0..n {
            if owned.is_some_and(|o| !o[k]) {
                continue;
            }
            let r = if near[k] {
                surface::read(&self.grid, st, k, sums, &self.top, &beds, self.unit)
            } else {
                None
            };
            let h = r.map_or(0.0, |r| r.h);
            if first {
                self.h0[k] = h;
            }
            let Some(r) = r else {
                continue;
            };
            let s = r.u.hypot(r.v);
            if h > self.h[k] || self.tmax_h[k].is_nan() {
                self.h[k] = self.h[k].max(h);
                self.tmax_h[k] = t;
            }
            self.s[k] = self.s[k].max(s);
            self.hss[k] = self.hss[k].max(h * s * s);
            if self.arrival_time[k].is_nan() && h - self.h0[k] > self.arrival_depth {
                self.arrival_time[k] = t;
            }
        }
        self.updates += 1;
    }

    /// Maximum surface elevation ground + h where the cell was wet and has a ground, m.
    pub fn eta(&self) -> Vec<f64> {
        (0..self.grid.len())
            .map(|k| {
                if self.h[k] > 0.0 && self.ground[k].is_finite() {
                    self.ground[k] + self.h[k]
                } else {
                    f64::NAN
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_snaps_to_the_dem_lines_and_indexes_cells() {
        let g = HazardGrid::covering(
            [1.3, 2.2],
            [5.0, 4.0],
            0.5,
            Some(([0.0, 0.0], [1.0, 1.0])),
            3,
        );
        assert_eq!((g.x0, g.y0, g.nx, g.ny), (1.0, 2.0, 8, 4));
        assert_eq!(g.index(1.0, 2.0), Some(0));
        assert_eq!(g.index(1.74, 2.6), Some(9));
        assert_eq!(g.index(0.99, 2.5), None);
        assert_eq!(g.centre(9), [1.75, 2.75]);
    }

    /// A uniform layer of 4 particles at spacing 0.1 on 0.1 cells, moving at (3, 4) m/s:
    /// h = 0.4 m, s = 5 m/s, hss = 10 m³/s² in every cell; a later thinner layer does not
    /// lower the maxima; arrival is the first rise above h0 by half a particle.
    #[test]
    fn column_sums_give_depth_speed_and_momentum_flux() {
        let g = HazardGrid::covering([0.0, 0.0], [0.6, 0.6], 0.1, None, 3);
        let n = g.len();
        let st = surface::Stencil::new(
            &crate::sph::kernel::Kernel::new(crate::sph::kernel::KernelKind::WendlandC2, 0.15, 3),
            0.1,
            3,
        );
        let mut a = Accumulators::new(g, 0.1, 3, None, vec![0.0; n], vec![0.0; n]);
        a.update(0.0, &ColumnSums::zeros(n), &st, None);
        let layer = |m: usize, u: f64, v: f64| {
            let mut s = ColumnSums::zeros(n);
            for k in 0..n {
                for _ in 0..m {
                    s.add(k, u, v);
                }
            }
            s
        };
        a.update(1.0, &layer(4, 3.0, 4.0), &st, None);
        a.update(2.0, &layer(1, 1.0, 0.0), &st, None);
        for k in 0..n {
            assert!((a.h[k] - 0.4).abs() < 1e-12, "h {}", a.h[k]);
            assert!((a.s[k] - 5.0).abs() < 1e-12);
            assert!((a.hss[k] - 10.0).abs() < 1e-9);
            assert_eq!(a.arrival_time[k], 1.0);
            assert_eq!(a.tmax_h[k], 1.0);
            assert!((a.eta()[k] - 0.4).abs() < 1e-12);
        }
    }
}
