//! Hazard cells owned by ranks: the raster is split into one rectangle of cells per rank by
//! recursive bisection ([`Split`]: the longer side cut in the ratio of the ranks on each side,
//! so every rank owns the same number of cells to within a row), and only a cell's owner keeps
//! its maxima. A rank allocates nothing of the whole raster: its accumulators cover its window
//! ([`crate::hazard::Window`]: its rectangle widened by a reading's reach), and its
//! particles' column sums cover the box they fill. The sums a cell's surface is read from
//! ([`crate::hazard::surface::read`]: the cell and its neighbours within the projected
//! kernel's reach) travel point to point, from the ranks whose particles fill them to the
//! owners of the cells that read them ([`super::column_routes`]). The maxima come together on
//! rank 0 only where a caller asks for the whole raster (`runup verify`).

use super::BlockMap;
use crate::hazard::{Accumulators, HazardGrid, Window};

/// A node of the bisection: a rank's rectangle, or a cut at column (axis 0) or row (axis 1)
/// `at` with the nodes below and above it.
#[derive(Clone, Copy, Debug)]
enum Node {
    Leaf(u32),
    Cut {
        axis: usize,
        at: usize,
        lo: usize,
        hi: usize,
    },
}

/// One rectangle of cells per rank, [i0, i1) × [j0, j1), by recursive bisection of the
/// raster (a function of its size and the rank count alone: a resume on as many ranks finds
/// the same owners).
#[derive(Clone, Debug)]
pub(super) struct Split {
    nodes: Vec<Node>,
    /// Each rank's rectangle [i0, i1, j0, j1] (empty where there are more ranks than cells).
    pub(super) rects: Vec<[usize; 4]>,
}

impl Split {
    /// The split of an `nx` × `ny` raster over `ranks` ranks.
    pub(super) fn new(nx: usize, ny: usize, ranks: usize) -> Self {
        let mut s = Self {
            nodes: Vec::new(),
            rects: vec![[0; 4]; ranks.max(1)],
        };
        s.build([0, nx, 0, ny], 0, ranks.max(1) as u32);
        s
    }

    fn build(&mut self, r: [usize; 4], first: u32, n: u32) -> usize {
        let id = self.nodes.len();
        self.nodes.push(Node::Leaf(first));
        if n == 1 {
            self.rects[first as usize] = r;
            return id;
        }
        let axis = usize::from(r[3] - r[2] > r[1] - r[0]);
        let (a, b) = (r[2 * axis], r[2 * axis + 1]);
        let below = n / 2;
        let at = a + ((b - a) as u64 * u64::from(below) / u64::from(n)) as usize;
        let (mut rl, mut rh) = (r, r);
        rl[2 * axis + 1] = at;
        rh[2 * axis] = at;
        let lo = self.build(rl, first, below);
        let hi = self.build(rh, first + below, n - below);
        self.nodes[id] = Node::Cut { axis, at, lo, hi };
        id
    }

    /// The owner of cell (i, j).
    #[inline]
    pub(super) fn owner(&self, i: usize, j: usize) -> u32 {
        let mut n = 0;
        loop {
            match self.nodes[n] {
                Node::Leaf(r) => return r,
                Node::Cut { axis, at, lo, hi } => {
                    n = if [i, j][axis] < at { lo } else { hi };
                }
            }
        }
    }

    /// Pushes onto `out` the owners of the cells of the box [i0, i1] × [j0, j1] (inclusive),
    /// each once.
    pub(super) fn owners_in(&self, b: [usize; 4], out: &mut Vec<u32>) {
        // A walk of the tree on a stack of its own (at most one node per level and one more:
        // no allocation for a query made for every filled cell).
        let mut stack = [0usize; 66];
        let mut depth = 1;
        while depth > 0 {
            depth -= 1;
            match self.nodes[stack[depth]] {
                Node::Leaf(r) => {
                    if !out.contains(&r) {
                        out.push(r);
                    }
                }
                Node::Cut { axis, at, lo, hi } => {
                    for (take, child) in [(b[2 * axis] < at, lo), (b[2 * axis + 1] >= at, hi)] {
                        if take {
                            stack[depth] = child;
                            depth += 1;
                        }
                    }
                }
            }
        }
    }
}

/// Which rank owns each hazard cell, this rank's window, and the ranks a column-sum exchange
/// talks to.
#[derive(Clone, Debug)]
pub struct ColumnOwners {
    /// The whole raster.
    pub(super) grid: HazardGrid,
    pub(super) split: Split,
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
    /// The owners of `grid`'s cells over `ranks` ranks, readings reaching `reach` cells
    /// (x, y), seen from rank `me`, with the peers under `map`.
    pub fn new<const D: usize>(
        grid: &HazardGrid,
        map: &BlockMap<D>,
        ranks: usize,
        reach: [usize; 2],
        me: u32,
    ) -> Self {
        let split = Split::new(grid.nx, grid.ny, ranks);
        let r = split.rects.get(me as usize).copied().unwrap_or([0; 4]);
        let (at, n) = if r[0] >= r[1] || r[2] >= r[3] {
            ([0, 0], [0, 0])
        } else {
            let at = [r[0].saturating_sub(reach[0]), r[2].saturating_sub(reach[1])];
            let end = [
                (r[1] + reach[0]).min(grid.nx),
                (r[3] + reach[1]).min(grid.ny),
            ];
            (at, [end[0] - at[0], end[1] - at[1]])
        };
        let win = grid.window(at, n);
        let window = Window {
            at,
            whole: grid.clone(),
        };
        let owned = (0..win.len())
            .map(|k| {
                let (i, j) = (at[0] + k % win.nx, at[1] + k / win.nx);
                i >= r[0] && i < r[1] && j >= r[2] && j < r[3]
            })
            .collect();
        let mut s = Self {
            grid: grid.clone(),
            split,
            reach,
            me,
            peers: Vec::new(),
            window,
            win,
            owned,
            lost: Default::default(),
        };
        s.remap(map);
        s
    }

    /// The owner of the whole raster's cell `g`.
    #[inline]
    pub fn owner(&self, g: usize) -> u32 {
        self.split.owner(g % self.grid.nx, g / self.grid.nx)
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
        let mut near = vec![false; n.max(self.split.rects.len())];
        let mine = self.split.rects[self.me as usize];
        let mut owners = Vec::new();
        for b in 0..map.len() {
            let r = map.owner[b];
            let (ia, ib, ja, jb) = self.footprint(map, b);
            if r == self.me {
                owners.clear();
                self.split.owners_in([ia, ib, ja, jb], &mut owners);
                owners.iter().for_each(|&o| near[o as usize] = true);
            } else if ia < mine[1] && ib >= mine[0] && ja < mine[3] && jb >= mine[2] {
                near[r as usize] = true;
            }
        }
        near[self.me as usize] = false;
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
            put_fields(acc, k, &v);
        }
    }
}

/// Sets cell `k`'s h0 (where `acc` has them yet), h, s, hss, arrival time and time of h max.
pub(super) fn put_fields(acc: &mut Accumulators, k: usize, v: &[f64; 6]) {
    if let Some(h0) = acc.h0.get_mut(k) {
        *h0 = v[0];
    }
    acc.h[k] = v[1];
    acc.s[k] = v[2];
    acc.hss[k] = v[3];
    acc.arrival_time[k] = v[4];
    acc.tmax_h[k] = v[5];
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
