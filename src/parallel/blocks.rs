//! The map from space to ranks: a dense grid of cubic blocks over the simulation window, each
//! owned by one rank. A particle belongs to the rank of the block holding its position
//! (clamped into the window, as the cell grid clamps it), and is a ghost on every other rank
//! whose blocks come within the halo width of it.

use crate::math::Vector;

/// Blocks of edge `edge` over the box `origin + [0, dims·edge]`.
#[derive(Clone, Debug, PartialEq)]
pub struct BlockMap<const D: usize> {
    /// Lower corner of block (0, …, 0), m.
    pub origin: Vector<D>,
    /// Block edge, m (at least the halo width, so that a halo box spans ≤ 3 blocks per axis).
    pub edge: f64,
    /// Blocks per axis.
    pub dims: [usize; D],
    /// Owning rank of each block, x fastest.
    pub owner: Vec<u32>,
}

impl<const D: usize> BlockMap<D> {
    /// An all-rank-0 map of blocks of `edge` (m) covering the box [lo, hi].
    pub fn covering(lo: Vector<D>, hi: Vector<D>, edge: f64) -> Self {
        let mut dims = [1usize; D];
        for k in 0..D {
            dims[k] = (((hi[k] - lo[k]) / edge).floor() as usize + 1).max(1);
        }
        let n = dims.iter().product();
        Self {
            origin: lo,
            edge,
            dims,
            owner: vec![0; n],
        }
    }

    /// Number of blocks.
    pub fn len(&self) -> usize {
        self.owner.len()
    }

    /// True for a map without blocks (never built by [`BlockMap::covering`]).
    pub fn is_empty(&self) -> bool {
        self.owner.is_empty()
    }

    /// Block coordinates of a point, clamped into the map.
    #[inline]
    pub fn coords(&self, x: &Vector<D>) -> [usize; D] {
        let mut c = [0; D];
        for k in 0..D {
            let v = crate::math::floor_fast((x[k] - self.origin[k]) / self.edge);
            c[k] = if v.is_nan() || v <= 0.0 {
                0
            } else {
                (v as usize).min(self.dims[k] - 1)
            };
        }
        c
    }

    /// Linear index of block coordinates (x fastest).
    #[inline]
    pub fn linear(&self, c: &[usize; D]) -> usize {
        let mut idx = 0;
        for k in (0..D).rev() {
            idx = idx * self.dims[k] + c[k];
        }
        idx
    }

    /// Block coordinates of a linear index.
    pub fn unlinear(&self, mut idx: usize) -> [usize; D] {
        let mut c = [0; D];
        for k in 0..D {
            c[k] = idx % self.dims[k];
            idx /= self.dims[k];
        }
        c
    }

    /// Linear block index of a point.
    #[inline]
    pub fn block_of(&self, x: &Vector<D>) -> usize {
        self.linear(&self.coords(x))
    }

    /// Owning rank of a point.
    #[inline]
    pub fn owner_of(&self, x: &Vector<D>) -> u32 {
        self.owner[self.block_of(x)]
    }

    /// The interval along `axis` (m) of the blocks `me` owns, open to ±∞ where they reach the
    /// map's border (points beyond it belong to the border's blocks); none if it owns none.
    pub fn span_of(&self, me: u32, axis: usize) -> Option<(f64, f64)> {
        let (mut a, mut b) = (usize::MAX, 0);
        for (k, _) in self.owner.iter().enumerate().filter(|(_, &o)| o == me) {
            let c = self.unlinear(k)[axis];
            (a, b) = (a.min(c), b.max(c));
        }
        (a <= b).then(|| {
            let at = |c: usize| self.origin[axis] + c as f64 * self.edge;
            let lo = if a == 0 { f64::NEG_INFINITY } else { at(a) };
            let hi = if b + 1 >= self.dims[axis] {
                f64::INFINITY
            } else {
                at(b + 1)
            };
            (lo, hi)
        })
    }

    /// Per block: true when it and every block touching it belong to `me`. With a halo width
    /// ≤ the edge, no particle of such a block is near another rank, so the lookup of
    /// [`BlockMap::ranks_near`] can be skipped for it.
    pub fn inner_blocks(&self, me: u32) -> Vec<bool> {
        (0..self.len())
            .map(|b| {
                let c = self.unlinear(b);
                let (mut lo, mut hi) = (c, c);
                for k in 0..D {
                    lo[k] = c[k].saturating_sub(1);
                    hi[k] = (c[k] + 1).min(self.dims[k] - 1);
                }
                let mut q = lo;
                loop {
                    if self.owner[self.linear(&q)] != me {
                        return false;
                    }
                    let mut k = 0;
                    loop {
                        if k == D {
                            return true;
                        }
                        if q[k] < hi[k] {
                            q[k] += 1;
                            break;
                        }
                        q[k] = lo[k];
                        k += 1;
                    }
                }
            })
            .collect()
    }

    /// The ranks other than `me` that own a block touching (faces, edges or corners) a block of
    /// `me`, in increasing order: the only ranks a step exchanges with while a particle moves
    /// less than one block per step and the halo is no wider than a block. The relation is
    /// symmetric, so both sides of every message know of it.
    pub fn peers(&self, me: u32) -> Vec<u32> {
        let mut seen = vec![
            false;
            self.owner
                .iter()
                .map(|&o| o as usize + 1)
                .max()
                .unwrap_or(0)
        ];
        for b in (0..self.len()).filter(|&b| self.owner[b] == me) {
            let c = self.unlinear(b);
            let mut lo = [0.0; D];
            for k in 0..D {
                lo[k] = self.origin[k] + (c[k] as f64 + 0.5) * self.edge;
            }
            let mut near = Vec::new();
            self.ranks_near(&lo, self.edge, me, &mut near);
            for r in near {
                seen[r as usize] = true;
            }
        }
        (0..seen.len() as u32)
            .filter(|&r| seen[r as usize])
            .collect()
    }

    /// Calls `f(rank)` once for each rank other than `me` owning a block that meets the box
    /// `x ± width` (ranks in increasing order).
    pub fn ranks_near(&self, x: &Vector<D>, width: f64, me: u32, out: &mut Vec<u32>) {
        out.clear();
        let mut lo = *x;
        let mut hi = *x;
        for k in 0..D {
            lo[k] -= width;
            hi[k] += width;
        }
        let (a, b) = (self.coords(&lo), self.coords(&hi));
        let mut c = a;
        loop {
            let r = self.owner[self.linear(&c)];
            if r != me && !out.contains(&r) {
                out.push(r);
            }
            // Odometer over the index box a..=b.
            let mut k = 0;
            loop {
                if k == D {
                    out.sort_unstable();
                    return;
                }
                if c[k] < b[k] {
                    c[k] += 1;
                    break;
                }
                c[k] = a[k];
                k += 1;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_clamp_into_the_map_and_halo_boxes_find_neighbour_ranks() {
        let mut m = BlockMap::<2>::covering([0.0, 0.0], [3.9, 1.9], 1.0);
        assert_eq!(m.dims, [4, 2]);
        for (i, o) in m.owner.iter_mut().enumerate() {
            *o = u32::from(i % 4 >= 2);
        }
        assert_eq!(m.owner_of(&[0.5, 0.5]), 0);
        assert_eq!(m.owner_of(&[2.5, 0.5]), 1);
        assert_eq!(m.owner_of(&[1e9, -1e9]), 1);
        assert_eq!(m.owner_of(&[f64::NAN, 0.0]), 0);
        let mut out = Vec::new();
        m.ranks_near(&[1.7, 0.5], 0.4, 0, &mut out);
        assert_eq!(out, vec![1]);
        m.ranks_near(&[1.5, 0.5], 0.4, 0, &mut out);
        assert!(out.is_empty());
        m.ranks_near(&[2.1, 1.5], 0.4, 1, &mut out);
        assert_eq!(out, vec![0]);
        // Columns 0 and 3 only touch their own rank; 1 and 2 touch the other.
        let inner = m.inner_blocks(0);
        assert_eq!(
            inner,
            vec![true, false, false, false, true, false, false, false]
        );
        let inner = m.inner_blocks(1);
        assert_eq!(
            inner,
            vec![false, false, false, true, false, false, false, true]
        );
        assert_eq!(m.peers(0), vec![1]);
        assert_eq!(m.peers(1), vec![0]);
    }

    #[test]
    fn peers_are_the_owners_of_touching_blocks_and_symmetric() {
        // A row of 6 blocks owned 0 0 1 2 2 3: rank 0 meets 1 only, 2 meets 1 and 3.
        let mut m = BlockMap::<1>::covering([0.0], [5.5], 1.0);
        m.owner = vec![0, 0, 1, 2, 2, 3];
        assert_eq!(m.peers(0), vec![1]);
        assert_eq!(m.peers(1), vec![0, 2]);
        assert_eq!(m.peers(2), vec![1, 3]);
        assert_eq!(m.peers(3), vec![2]);
        // A 3 × 3 grid with the centre on rank 4; rank 0 meets rank 3 through a corner only.
        let mut m = BlockMap::<2>::covering([0.0; 2], [2.5, 2.5], 1.0);
        m.owner = vec![0, 0, 1, 0, 4, 1, 2, 3, 3];
        for me in 0..5u32 {
            for r in m.peers(me) {
                assert!(m.peers(r).contains(&me), "{me} → {r} not symmetric");
            }
        }
        assert_eq!(m.peers(4), vec![0, 1, 2, 3]);
        assert_eq!(m.peers(0), vec![1, 2, 3, 4]);
    }
}

#[cfg(test)]
mod inner_tests {
    use super::*;

    #[test]
    fn a_point_of_an_inner_block_has_no_near_rank() {
        let mut m = BlockMap::<3>::covering([0.0; 3], [0.99, 0.79, 0.59], 0.1);
        let mut s = 7u64;
        let mut rnd = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        for (b, o) in m.owner.iter_mut().enumerate() {
            *o = u32::from((b % 10) >= 6 || (b / 10) % 8 >= 5);
        }
        let mut out = Vec::new();
        for me in 0..2 {
            let inner = m.inner_blocks(me);
            for _ in 0..20000 {
                let x = [rnd(), 0.8 * rnd(), 0.6 * rnd()];
                if m.owner_of(&x) != me {
                    continue;
                }
                m.ranks_near(&x, 0.1, me, &mut out);
                if inner[m.block_of(&x)] {
                    assert!(out.is_empty(), "{x:?}: {out:?}");
                }
            }
        }
    }
}
