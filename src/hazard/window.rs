//! A rank's window of the hazard raster: the cells it keeps the maxima of and those its
//! readings reach ([`crate::parallel::columns`]), indexed in the whole raster's lines.

use super::{Accumulators, HazardGrid};
use serde::{Deserialize, Serialize};

impl HazardGrid {
    /// The sub-raster of `n` (columns, rows) cells from column and row `at` (the same cell
    /// lines).
    pub fn window(&self, at: [usize; 2], n: [usize; 2]) -> Self {
        Self {
            x0: self.x0 + at[0] as f64 * self.cell,
            y0: if self.ny == 1 {
                self.y0
            } else {
                self.y0 + at[1] as f64 * self.cell
            },
            cell: self.cell,
            nx: n[0],
            ny: n[1],
        }
    }
}

/// A rank's part of the hazard raster: the cells from column `at[0]`, row `at[1]` of `whole`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Window {
    /// First column and row in the whole raster.
    pub at: [usize; 2],
    /// The whole raster.
    pub whole: HazardGrid,
}

impl Window {
    /// The whole raster's index of the window's cell `k` (of `grid`, the window's raster).
    #[inline]
    pub fn global(&self, grid: &HazardGrid, k: usize) -> usize {
        (self.at[1] + k / grid.nx) * self.whole.nx + self.at[0] + k % grid.nx
    }

    /// The window's index of the whole raster's cell `g`; `None` outside it.
    #[inline]
    pub fn local(&self, grid: &HazardGrid, g: usize) -> Option<usize> {
        let (i, j) = (g % self.whole.nx, g / self.whole.nx);
        let (a, b) = (i.checked_sub(self.at[0])?, j.checked_sub(self.at[1])?);
        (a < grid.nx && b < grid.ny).then_some(b * grid.nx + a)
    }

    /// The box of `whole` holding the cells `cells` (its indices) and the box's raster
    /// (empty without cells).
    pub fn covering(whole: &HazardGrid, cells: impl Iterator<Item = usize>) -> (Self, HazardGrid) {
        let (mut lo, mut hi) = ([usize::MAX; 2], [0usize; 2]);
        for g in cells {
            let c = [g % whole.nx, g / whole.nx];
            for k in 0..2 {
                lo[k] = lo[k].min(c[k]);
                hi[k] = hi[k].max(c[k]);
            }
        }
        let (at, n) = if lo[0] > hi[0] {
            ([0, 0], [0, 0])
        } else {
            (lo, [hi[0] + 1 - lo[0], hi[1] + 1 - lo[1]])
        };
        (
            Self {
                at,
                whole: whole.clone(),
            },
            whole.window(at, n),
        )
    }
}

impl Accumulators {
    /// The whole raster (the grid itself unless these are a rank's window).
    pub fn whole_grid(&self) -> &HazardGrid {
        self.window.as_ref().map_or(&self.grid, |w| &w.whole)
    }

    /// The whole raster's index of cell `k` of `grid`.
    #[inline]
    pub fn global(&self, k: usize) -> usize {
        self.window.as_ref().map_or(k, |w| w.global(&self.grid, k))
    }

    /// The index in `grid` of the whole raster's cell `g`; `None` outside the window.
    #[inline]
    pub fn local(&self, g: usize) -> Option<usize> {
        match &self.window {
            None => (g < self.grid.len()).then_some(g),
            Some(w) => w.local(&self.grid, g),
        }
    }

    /// The scalars of these accumulators with no cell (what a checkpoint's head keeps of a
    /// decomposed run's: each rank's cells are in its part).
    pub fn header(&self) -> Self {
        Self {
            grid: self.grid.clone(),
            unit: self.unit,
            arrival_depth: self.arrival_depth,
            h0: Vec::new(),
            h: Vec::new(),
            s: Vec::new(),
            hss: Vec::new(),
            arrival_time: Vec::new(),
            tmax_h: Vec::new(),
            ground: Vec::new(),
            top: Vec::new(),
            updates: self.updates,
            cost_s: self.cost_s,
            window: None,
        }
    }

    /// The cells of the box `at`, `n` (columns, rows) of these fields' raster.
    pub fn cut(&self, at: [usize; 2], n: [usize; 2]) -> Self {
        let grid = self.grid.window(at, n);
        let w = Window {
            at,
            whole: self.grid.clone(),
        };
        let pick = |v: &[f64]| -> Vec<f64> {
            if v.is_empty() {
                return Vec::new();
            }
            (0..grid.len()).map(|k| v[w.global(&grid, k)]).collect()
        };
        Self {
            h0: pick(&self.h0),
            h: pick(&self.h),
            s: pick(&self.s),
            hss: pick(&self.hss),
            arrival_time: pick(&self.arrival_time),
            tmax_h: pick(&self.tmax_h),
            ground: pick(&self.ground),
            top: pick(&self.top),
            unit: self.unit,
            arrival_depth: self.arrival_depth,
            updates: self.updates,
            cost_s: self.cost_s,
            window: Some(w),
            grid,
        }
    }
}
