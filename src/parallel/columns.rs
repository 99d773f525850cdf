//! Hazard columns owned by ranks: each cell of the hazard raster belongs to the rank that owned
//! its column's foot (the block under the cell centre at the bottom of the window) when the
//! run was decomposed, and only that rank keeps the cell's maxima. A rank allocates nothing
//! of the whole raster: its accumulators cover its window ([`crate::hazard::Window`]: the box
//! of its own cells widened by a reading's reach), the owners are looked up in the table of
//! foot blocks, and its particles' column sums cover the box they fill. The sums a cell's
//! surface is read from ([`crate::hazard::surface::read`]: the cell and its neighbours within
//! the projected kernel's reach) travel point to point, from the ranks whose particles fill
//! them to the owners of the cells that read them ([`super::column_routes`]). The maxima come
//! together on rank 0 only where a caller asks for the whole raster (`runup verify`).

use super::BlockMap;
use crate::hazard::{Accumulators, HazardGrid, Window};

/// The owner of each foot block (the bottom layer of the block map), x fastest.
#[derive(Clone, Debug)]
pub(super) struct Foot {
    origin: [f64; 2],
    edge: f64,
    dims: [usize; 2],
    pub(super) owner: Vec<u32>,
}

impl Foot {
    /// The foot of `map`.
    fn of<const D: usize>(map: &BlockMap<D>) -> Self {
        let dims = [map.dims[0], if D == 3 { map.dims[1] } else { 1 }];
        let owner = (0..dims[0] * dims[1])
            .map(|f| {
                let mut c = [0usize; D];
                c[0] = f % dims[0];
                if D == 3 {
                    c[1] = f / dims[0];
                }
                map.owner[map.linear(&c)]
            })
            .collect();
        let origin = [map.origin[0], if D == 3 { map.origin[1] } else { 0.0 }];
        Self {
            origin,
            edge: map.edge,
            dims,
            owner,
        }
    }

    /// The foot block column under (x, y), clamped into the map as [`BlockMap::coords`] does.
    #[inline]
    fn column(&self, x: f64, y: f64) -> usize {
        let c = |k: usize, v: f64| {
            let v = crate::math::floor_fast((v - self.origin[k]) / self.edge);
            if v.is_nan() || v <= 0.0 {
                0
            } else {
                (v as usize).min(self.dims[k] - 1)
            }
        };
        c(0, x) + self.dims[0] * c(1, y)
    }
}

/// Which rank owns each hazard cell, this rank's window, and the ranks a column-sum exchange
/// talks to.
#[derive(Clone, Debug)]
pub struct ColumnOwners {
    /// The whole raster.
    pub(super) grid: HazardGrid,
    pub(super) foot: Foot,
    /// Reach of a cell's reading in cells (x, y).
    pub(super) reach: [usize; 2],
    pub(super) me: u32,
    pub(super) peers: Vec<u32>,
    /// This rank's window and its raster.
    window: Window,
    win: HazardGrid,
    /// Per cell of the window: owned here.
    owned: Vec<bool>,
    /// Contributions that had no peer to go to (a particle far outside its rank's blocks).
    pub lost: std::cell::Cell<u64>,
}

impl ColumnOwners {
    /// Owners of `grid`'s cells under `map` (fixed from now on), readings reaching `reach`
    /// cells (x, y), seen from rank `me`.
    pub fn new<const D: usize>(
        grid: &HazardGrid,
        map: &BlockMap<D>,
        reach: [usize; 2],
        me: u32,
    ) -> Self {
        Self::with_foot(grid, Foot::of(map), map, reach, me)
    }

    /// [`ColumnOwners::new`] with the foot blocks' owners given (a checkpoint's,
    /// [`ColumnOwners::foot_owners`]: the cells stay those of the run's first split); a table
    /// of another map is not taken (the cells go by `map` then).
    pub fn with_owners<const D: usize>(
        grid: &HazardGrid,
        map: &BlockMap<D>,
        reach: [usize; 2],
        me: u32,
        owner: Vec<u32>,
    ) -> Self {
        let mut foot = Foot::of(map);
        if owner.len() == foot.owner.len() {
            foot.owner = owner;
        }
        Self::with_foot(grid, foot, map, reach, me)
    }

    fn with_foot<const D: usize>(
        grid: &HazardGrid,
        foot: Foot,
        map: &BlockMap<D>,
        reach: [usize; 2],
        me: u32,
    ) -> Self {
        let mut s = Self {
            grid: grid.clone(),
            foot,
            reach,
            me,
            peers: Vec::new(),
            window: Window {
                at: [0, 0],
                whole: grid.clone(),
            },
            win: grid.window([0, 0], [0, 0]),
            owned: Vec::new(),
            lost: Default::default(),
        };
        s.place_window();
        s.remap(map);
        s
    }

    /// The owner of the whole raster's cell `g`.
    #[inline]
    pub fn owner(&self, g: usize) -> u32 {
        let c = self.grid.centre(g);
        self.foot.owner[self.foot.column(c[0], c[1])]
    }

    /// The owners of the foot blocks (what a checkpoint keeps of the cells' owners).
    pub fn foot_owners(&self) -> &[u32] {
        &self.foot.owner
    }

    /// The cell range (first, last) along axis `k` whose centres may lie over foot blocks
    /// `lo..=hi` (one cell wider each way than the exact lookup).
    fn cells_over(&self, k: usize, lo: usize, hi: usize) -> (usize, usize) {
        let (x0, n) = if k == 0 {
            (self.grid.x0, self.grid.nx)
        } else {
            (self.grid.y0, self.grid.ny)
        };
        let f = &self.foot;
        let first = if lo == 0 {
            0.0
        } else {
            ((f.origin[k] + lo as f64 * f.edge - x0) / self.grid.cell - 1.5).floor()
        };
        let last = if hi + 1 >= f.dims[k] {
            n as f64
        } else {
            ((f.origin[k] + (hi + 1) as f64 * f.edge - x0) / self.grid.cell + 0.5).ceil()
        };
        let clamp = |v: f64| (v.max(0.0) as usize).min(n - 1);
        (clamp(first), clamp(last))
    }

    /// The window: the box of the cells owned here, widened by the reach and clipped to the
    /// raster (empty where this rank owns no cell).
    fn place_window(&mut self) {
        let f = &self.foot;
        let (mut lo, mut hi) = ([usize::MAX; 2], [0usize; 2]);
        for (c, _) in f.owner.iter().enumerate().filter(|(_, &o)| o == self.me) {
            let b = [c % f.dims[0], c / f.dims[0]];
            for k in 0..2 {
                lo[k] = lo[k].min(b[k]);
                hi[k] = hi[k].max(b[k]);
            }
        }
        let n = [self.grid.nx, self.grid.ny];
        let (mut a, mut z) = ([usize::MAX; 2], [0usize; 2]);
        if lo[0] <= hi[0] {
            let (ia, ib) = self.cells_over(0, lo[0], hi[0]);
            let (ja, jb) = self.cells_over(1, lo[1], hi[1]);
            for j in ja..=jb {
                for i in ia..=ib {
                    if self.owner(j * n[0] + i) == self.me {
                        a = [a[0].min(i), a[1].min(j)];
                        z = [z[0].max(i), z[1].max(j)];
                    }
                }
            }
        }
        let (at, size) = if a[0] > z[0] {
            ([0, 0], [0, 0])
        } else {
            let at = [0, 1].map(|k| a[k].saturating_sub(self.reach[k]));
            let end = [0, 1].map(|k| (z[k] + self.reach[k]).min(n[k] - 1));
            (at, [0, 1].map(|k| end[k] + 1 - at[k]))
        };
        self.win = self.grid.window(at, size);
        self.window = Window {
            at,
            whole: self.grid.clone(),
        };
        self.owned = (0..self.win.len())
            .map(|k| self.owner(self.window.global(&self.win, k)) == self.me)
            .collect();
    }

    /// This rank's window and its raster.
    pub fn window(&self) -> (&Window, &HazardGrid) {
        (&self.window, &self.win)
    }

    /// Per cell of the window: owned here.
    pub fn owned(&self) -> &[bool] {
        &self.owned
    }

    /// True when the whole raster's cell `g` is owned here.
    pub fn owns(&self, g: usize) -> bool {
        self.window
            .local(&self.win, g)
            .is_some_and(|k| self.owned[k])
    }

    /// The peers under a new block map (the cells keep their owners): the ranks whose
    /// particles fill cells that this rank's cells read, and those that read the cells this
    /// rank's particles fill.
    pub fn remap<const D: usize>(&mut self, map: &BlockMap<D>) {
        let n = map.owner.iter().map(|&o| o as usize + 1).max().unwrap_or(1);
        let mut near = vec![false; n.max(self.me as usize + 1)];
        let w = [self.window.at, [self.win.nx, self.win.ny]];
        for b in 0..map.len() {
            let r = map.owner[b];
            let (ia, ib, ja, jb) = self.footprint(map, b);
            // Another rank's block matters only where it fills this rank's window.
            if r != self.me
                && (ib < w[0][0]
                    || ia >= w[0][0] + w[1][0]
                    || jb < w[0][1]
                    || ja >= w[0][1] + w[1][1])
            {
                continue;
            }
            for j in ja..=jb {
                for i in ia..=ib {
                    let o = self.owner(j * self.grid.nx + i);
                    if r == self.me && o != self.me {
                        near[o as usize] = true;
                    }
                    if o == self.me && r != self.me {
                        near[r as usize] = true;
                    }
                }
            }
        }
        self.peers = (0..near.len() as u32)
            .filter(|&r| near[r as usize])
            .collect();
    }

    /// The cell range (i0, i1, j0, j1) that block `b`'s particles fill, widened by the reach
    /// (border blocks reach the raster's edge: they hold the particles clamped into them).
    fn footprint<const D: usize>(
        &self,
        map: &BlockMap<D>,
        b: usize,
    ) -> (usize, usize, usize, usize) {
        let grid = &self.grid;
        let c = map.unlinear(b);
        let axis = |k: usize, lo0: f64, n: usize, reach: usize| -> (usize, usize) {
            let lo = map.origin[k] + c[k] as f64 * map.edge;
            let hi = lo + map.edge;
            let first = if c[k] == 0 {
                0
            } else {
                ((lo - lo0) / grid.cell).floor().max(0.0) as usize
            };
            let last = if c[k] + 1 >= map.dims[k] {
                n - 1
            } else {
                (((hi - lo0) / grid.cell).floor().max(0.0) as usize).min(n - 1)
            };
            (
                first.min(n - 1).saturating_sub(reach),
                (last + reach).min(n - 1),
            )
        };
        let (ia, ib) = axis(0, grid.x0, grid.nx, self.reach[0]);
        let (ja, jb) = if D == 3 {
            axis(1, grid.y0, grid.ny, self.reach[1])
        } else {
            (0, 0)
        };
        (ia, ib, ja, jb)
    }

    /// The ranks a column-sum exchange talks to.
    pub fn peers(&self) -> &[u32] {
        &self.peers
    }

    /// The fields of the cells owned here: (whole raster's cell, [h0, h, s, hss, arrival
    /// time, time of h max]); `acc` on this rank's window.
    pub fn owned_fields(&self, acc: &Accumulators) -> Vec<(u32, [f64; 6])> {
        (0..self.owned.len())
            .filter(|&k| self.owned[k] && k < acc.grid.len())
            .map(|k| (acc.global(k) as u32, fields(acc, k)))
            .collect()
    }
}

/// Sets the accumulated fields of the cells given (whole raster's cells,
/// [`ColumnOwners::owned_fields`]) where they lie in `acc`'s raster.
pub fn set_fields(acc: &mut Accumulators, cells: &[(u32, [f64; 6])]) {
    if acc.h0.is_empty() {
        acc.h0 = vec![0.0; acc.grid.len()];
    }
    for &(g, v) in cells {
        if let Some(k) = acc.local(g as usize) {
            acc.h0[k] = v[0];
            acc.h[k] = v[1];
            acc.s[k] = v[2];
            acc.hss[k] = v[3];
            acc.arrival_time[k] = v[4];
            acc.tmax_h[k] = v[5];
        }
    }
}

/// The accumulated fields of cell `k`: h0, h, s, hss, arrival time, time of h max.
pub(super) fn fields(acc: &Accumulators, k: usize) -> [f64; 6] {
    [
        acc.h0.get(k).copied().unwrap_or(0.0),
        acc.h[k],
        acc.s[k],
        acc.hss[k],
        acc.arrival_time[k],
        acc.tmax_h[k],
    ]
}
