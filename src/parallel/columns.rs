//! Hazard columns owned by ranks: each cell of the hazard raster belongs to the rank that owned
//! its column's foot (the block under the cell centre at the bottom of the window) when the
//! run was decomposed, and only that rank keeps the cell's maxima. The column sums a cell's
//! surface is read from ([`crate::hazard::surface::read`]: the cell and its neighbours within
//! the projected kernel's reach) travel point to point, from the ranks whose particles fill
//! them to the owners of the cells that read them, instead of a sum of the whole raster over
//! every rank. The maxima come together on rank 0 only when a checkpoint or the end of the
//! run writes them.

use super::wire::{Reader, Writer};
use super::{BlockMap, Comm};
use crate::hazard::{Accumulators, ExactSums, HazardGrid};

/// Which rank owns each hazard cell, and the ranks a column-sum exchange talks to.
#[derive(Clone, Debug)]
pub struct ColumnOwners {
    /// Owning rank of each cell (x fastest).
    pub owner: Vec<u32>,
    grid: HazardGrid,
    nx: usize,
    ny: usize,
    /// Reach of a cell's reading in cells (x, y).
    reach: [usize; 2],
    me: u32,
    peers: Vec<u32>,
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
        let owner = (0..grid.len())
            .map(|k| {
                let c = grid.centre(k);
                let mut x = map.origin;
                x[0] = c[0];
                if D == 3 {
                    x[1] = c[1];
                }
                map.owner_of(&x)
            })
            .collect::<Vec<u32>>();
        let owned = owner.iter().map(|&o| o == me).collect();
        let mut s = Self {
            owned,
            owner,
            grid: grid.clone(),
            nx: grid.nx,
            ny: grid.ny,
            reach,
            me,
            peers: Vec::new(),
            lost: Default::default(),
        };
        s.remap(map);
        s
    }

    /// [`ColumnOwners::new`] with the cells' owners given (a checkpoint's: the owners stay
    /// those of the run's first split).
    pub fn with_owners<const D: usize>(
        grid: &HazardGrid,
        map: &BlockMap<D>,
        reach: [usize; 2],
        me: u32,
        owner: Vec<u32>,
    ) -> Self {
        let mut s = Self::new(grid, map, reach, me);
        if owner.len() == s.owner.len() {
            s.owned = owner.iter().map(|&o| o == me).collect();
            s.owner = owner;
            s.remap(map);
        }
        s
    }

    /// The fields of the cells owned here: (cell, [h0, h, s, hss, arrival time, time of
    /// h max]).
    pub fn owned_fields(&self, acc: &Accumulators) -> Vec<(u32, [f64; 6])> {
        (0..self.owner.len())
            .filter(|&k| self.owned[k])
            .map(|k| (k as u32, fields(acc, k)))
            .collect()
    }

    /// The peers under a new block map (the cells keep their owners).
    pub fn remap<const D: usize>(&mut self, map: &BlockMap<D>) {
        let n = map.owner.iter().map(|&o| o as usize + 1).max().unwrap_or(1);
        let mut near = vec![vec![false; n.max(self.me as usize + 1)]; 2];
        for b in 0..map.len() {
            let r = map.owner[b];
            let (ia, ib, ja, jb) = self.footprint(map, b);
            for j in ja..=jb {
                for i in ia..=ib {
                    let o = self.owner[j * self.nx + i];
                    // r's particles fill cells that o reads, or the other way round.
                    if r == self.me && o != self.me {
                        near[0][o as usize] = true;
                    }
                    if o == self.me && r != self.me {
                        near[1][r as usize] = true;
                    }
                }
            }
        }
        self.peers = (0..near[0].len() as u32)
            .filter(|&r| near[0][r as usize] || near[1][r as usize])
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

    /// Per cell: owned here.
    pub fn owned(&self) -> &[bool] {
        &self.owned
    }

    /// The column sums of every cell that a cell owned here reads, from this rank's own sums
    /// `local` and its peers' (collective over the peers); exact, so the same as one process's.
    pub fn complete(&self, comm: &dyn Comm, local: &ExactSums) -> ExactSums {
        let mut out: Vec<Writer> = self.peers.iter().map(|_| Writer::default()).collect();
        let mut dest = Vec::new();
        let (mi, mj) = (self.reach[0], self.reach[1]);
        for k in (0..self.owner.len()).filter(|&k| local.q[3 * k] > 0) {
            let (i, j) = (k % self.nx, k / self.nx);
            dest.clear();
            for b in j.saturating_sub(mj)..=(j + mj).min(self.ny - 1) {
                for a in i.saturating_sub(mi)..=(i + mi).min(self.nx - 1) {
                    let o = self.owner[b * self.nx + a];
                    if o != self.me && !dest.contains(&o) {
                        dest.push(o);
                    }
                }
            }
            for &o in &dest {
                match self.peers.binary_search(&o) {
                    Ok(p) => {
                        let w = &mut out[p];
                        w.u32(k as u32);
                        local.cell(k).iter().for_each(|&q| w.i128(q));
                    }
                    Err(_) => self.lost.set(self.lost.get() + 1),
                }
            }
        }
        let bufs: Vec<Vec<u8>> = out.into_iter().map(|w| w.0).collect();
        let got = comm.exchange_peers(&self.peers, &bufs);
        let mut total = local.clone();
        for buf in &got {
            let mut r = Reader::new(buf);
            while !r.done() {
                let k = r.u32() as usize;
                let c: [i128; 3] = std::array::from_fn(|_| r.i128());
                total.add_cell(k, c);
            }
        }
        total
    }

    /// Brings the maxima of the cells every rank owns onto rank 0's `acc` (collective).
    pub fn gather_owned(&self, comm: &dyn Comm, acc: &mut Accumulators) {
        let mut w = Writer::default();
        for (k, v) in self.owned_fields(acc) {
            w.u32(k);
            v.iter().for_each(|&x| w.f64(x));
        }
        let Some(parts) = comm.gather(&w.0) else {
            return;
        };
        let mut cells = Vec::new();
        for buf in &parts {
            let mut r = Reader::new(buf);
            while !r.done() {
                let k = r.u32();
                cells.push((k, std::array::from_fn(|_| r.f64())));
            }
        }
        set_fields(acc, &cells);
    }
}

/// Sets the accumulated fields of the cells given ([`ColumnOwners::owned_fields`]).
pub fn set_fields(acc: &mut Accumulators, cells: &[(u32, [f64; 6])]) {
    if acc.h0.is_empty() {
        acc.h0 = vec![0.0; acc.grid.len()];
    }
    for &(k, v) in cells {
        let k = k as usize;
        if k < acc.grid.len() {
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
fn fields(acc: &Accumulators, k: usize) -> [f64; 6] {
    [
        acc.h0.get(k).copied().unwrap_or(0.0),
        acc.h[k],
        acc.s[k],
        acc.hss[k],
        acc.arrival_time[k],
        acc.tmax_h[k],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parallel::SerialComm;

    #[test]
    fn cells_belong_to_the_owner_of_their_foot_and_peers_are_symmetric() {
        // Blocks of 1 m over 4 × 2 m: x < 2 on rank 0, x ≥ 2 on rank 1, then z > 1 on rank 2.
        let mut map = BlockMap::<3>::covering([0.0; 3], [3.5, 1.5, 1.5], 1.0);
        for b in 0..map.len() {
            let c = map.unlinear(b);
            map.owner[b] = if c[2] >= 1 { 2 } else { u32::from(c[0] >= 2) };
        }
        let grid = HazardGrid::covering([0.0, 0.0], [4.0, 2.0], 0.5, None, 3);
        let cols: Vec<_> = (0..3)
            .map(|me| ColumnOwners::new(&grid, &map, [1, 1], me))
            .collect();
        assert_eq!(cols[0].owner[grid.index(1.9, 0.2).unwrap()], 0);
        assert_eq!(cols[0].owner[grid.index(2.1, 0.2).unwrap()], 1);
        for (me, c) in cols.iter().enumerate() {
            for &p in c.peers() {
                assert!(
                    cols[p as usize].peers().contains(&(me as u32)),
                    "{me} → {p}"
                );
            }
        }
        // Rank 2 owns no column but its particles fill every column.
        assert_eq!(cols[2].peers(), &[0, 1]);
        assert!(cols[2].owned().iter().all(|&o| !o));
        // One rank alone: the sums come back as they are.
        let one = BlockMap::<3>::covering([0.0; 3], [3.5, 1.5, 1.5], 1.0);
        let c = ColumnOwners::new(&grid, &one, [1, 1], 0);
        let mut local = ExactSums::zeros(grid.len());
        local.add(5, 0.25, -1.0);
        let total = c.complete(&SerialComm, &local);
        assert_eq!(total.q, local.q);
    }
}
