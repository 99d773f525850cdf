//! The kernel terms of a particle's neighbours in vector lanes (docs/decisions.md
//! "Performance", pair terms in lanes). A pass takes its neighbours [`BLOCK`] at a time: the
//! separations r_ij are copied into structure-of-arrays columns, then r², r and the kernel
//! terms the pass asks for ([`TermSet`]) are computed for the whole block (32 neighbours) in
//! one loop without branches (vector square roots and divisions: 8 f64 lanes with AVX-512, 4
//! with AVX2, 2 otherwise), and the pass then sums them one pair at a time in the order of the
//! search.
//!
//! Every term comes from the one formula in [`Kernel`] ([`Kernel::w`], [`Kernel::pair`],
//! [`Kernel::dw_over_r_inside`]), evaluated lane by lane with the same operations in the same
//! order as for one pair (IEEE-754 square root and division are correctly rounded in every
//! lane, and Rust never fuses a multiply and an add on its own), and the sums keep their order:
//! a step gives the same bits as with the terms taken one pair at a time.

use crate::math::Vector;
use crate::neighbour::{CellGrid, Cursor, Lanes, Scratch};
use crate::sph::kernel::{Kernel, KernelKind};

/// Neighbours per block: four AVX-512 vectors of f64. A 2-D particle's ~20 neighbours fit in
/// one; 16 a block were 0–28 % slower in 3-D and 8–29 % in 2-D, 8 a block slower still
/// (interleaved `bench-one` runs, 2026-12-20).
pub const BLOCK: usize = 32;

/// Entries computed together: one AVX-512 vector of f64 (two AVX2 vectors); `BLOCK` is 4 of them.
const CHUNK: usize = 8;

/// The kernel terms a pass needs per pair.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TermSet {
    /// W(r) only (wall pressures; density without eddy viscosity).
    Weight,
    /// W(r) and F = W'(r)/r from [`Kernel::dw_over_r_inside`] (density with eddy viscosity;
    /// corrector with shifting).
    WeightGradient,
    /// F only (corrector).
    Gradient,
    /// F and the Laplacian weight A_ij, both from [`Kernel::pair`] (predictor, sweep).
    Laplacian,
}

/// The kernel and the constants of a pass's pair terms.
#[derive(Clone, Copy, Debug)]
pub struct PairKernel {
    /// Kernel.
    pub kernel: Kernel,
    /// Terms to compute.
    pub terms: TermSet,
    /// −2 V_j of [`Kernel::pair`], m³ (used by [`TermSet::Laplacian`] only).
    pub minus_2v: f64,
    /// η² of [`Kernel::pair`], m² (used by [`TermSet::Laplacian`] only).
    pub eta2: f64,
}

impl PairKernel {
    /// The terms `terms` of `kernel` (no Laplacian constants).
    pub fn new(kernel: Kernel, terms: TermSet) -> Self {
        Self {
            kernel,
            terms,
            minus_2v: 0.0,
            eta2: 0.0,
        }
    }

    /// [`TermSet::Laplacian`] with −2 V_j = `minus_2v` (m³) and η² = `eta2` (m²).
    pub fn laplacian(kernel: Kernel, minus_2v: f64, eta2: f64) -> Self {
        Self {
            kernel,
            terms: TermSet::Laplacian,
            minus_2v,
            eta2,
        }
    }
}

/// Up to [`BLOCK`] neighbours of one particle and their terms; entries `n..` are stale.
pub struct Block<const D: usize> {
    /// Neighbours in this block.
    pub n: usize,
    /// Their indices, `j[..n]`, in the search's order.
    pub j: [u32; BLOCK],
    /// r_ij = x_i − x_j per axis, m.
    pub r: [[f64; BLOCK]; D],
    /// r², m² (the same bits as `norm2(r_ij)`).
    pub r2: [f64; BLOCK],
    /// W(r), 1/m^D ([`TermSet::Weight`], [`TermSet::WeightGradient`]).
    pub w: [f64; BLOCK],
    /// F = W'(r)/r, 1/m^(D+2) (all but [`TermSet::Weight`]; for the self pair, r = 0, it is
    /// not a number a pass may use).
    pub f: [f64; BLOCK],
    /// A_ij ([`TermSet::Laplacian`]; not for the self pair).
    pub lap: [f64; BLOCK],
}

impl<const D: usize> Block<D> {
    /// Neighbours in the block (`n`, known to the compiler to be at most [`BLOCK`]).
    #[inline(always)]
    pub fn len(&self) -> usize {
        self.n.min(BLOCK)
    }

    /// True for a block without neighbours.
    #[inline(always)]
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// r_ij of entry `s`, m.
    #[inline(always)]
    pub fn r_of(&self, s: usize) -> Vector<D> {
        std::array::from_fn(|k| self.r[k][s])
    }
}

/// A pass's per-task buffers: the gather's ([`Scratch`]) and one [`Block`] (4.6 KB in 3-D).
pub struct Pairs<const D: usize> {
    gather: Scratch,
    block: Block<D>,
}

impl<const D: usize> Default for Pairs<D> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const D: usize> Pairs<D> {
    /// Empty buffers (made once per rayon task, `for_each_init`).
    pub fn new() -> Self {
        Self {
            gather: Scratch::new(),
            block: Block {
                n: 0,
                j: [0; BLOCK],
                r: [[0.0; BLOCK]; D],
                r2: [0.0; BLOCK],
                w: [0.0; BLOCK],
                f: [0.0; BLOCK],
                lap: [0.0; BLOCK],
            },
        }
    }

    /// The neighbours of particle `i` (self included) in blocks, in the order of
    /// [`CellGrid::for_each_neighbour`], with their terms `pk.terms`: a pass runs
    /// `while let Some(b) = blocks.next_block() { … }` in its own loop, so that its sums stay in
    /// registers. `pos` must be the sorted positions.
    #[inline(always)]
    pub fn of<'a>(
        &'a mut self,
        grid: &'a CellGrid<D>,
        pos: &'a [Vector<D>],
        i: usize,
        pk: &'a PairKernel,
    ) -> Blocks<'a, D> {
        let list = grid.listed(i);
        Blocks {
            lanes: grid.lanes(),
            xi: pos[i],
            pairs: self,
            grid,
            pos,
            pk,
            list,
            at: 0,
            len: list.len(),
            more: list.is_empty(),
            cursor: Cursor::default(),
        }
    }
}

/// The blocks of one particle's neighbours ([`Pairs::of`]).
pub struct Blocks<'a, const D: usize> {
    pairs: &'a mut Pairs<D>,
    grid: &'a CellGrid<D>,
    pos: &'a [Vector<D>],
    pk: &'a PairKernel,
    lanes: Lanes,
    xi: Vector<D>,
    /// The particle's list, read in place (empty: the neighbours are gathered).
    list: &'a [u32],
    /// Next entry of the list or of the gather buffer, and its length.
    at: usize,
    len: usize,
    /// The gather has more to give (from `cursor` on).
    more: bool,
    cursor: Cursor,
}

impl<const D: usize> Blocks<'_, D> {
    /// The next block, its terms computed; None once every neighbour has been given.
    #[inline(always)]
    pub fn next_block(&mut self) -> Option<&Block<D>> {
        loop {
            if self.at < self.len {
                let Pairs { gather, block } = &mut *self.pairs;
                let src = if self.list.is_empty() {
                    gather.hits()
                } else {
                    self.list
                };
                let end = self.len.min(self.at + BLOCK).min(src.len());
                block.fill(self.lanes, &self.xi, self.pos, &src[self.at..end], self.pk);
                self.at = end;
                return Some(block);
            }
            if !self.more {
                return None;
            }
            let p = &mut *self.pairs;
            self.more = !self
                .grid
                .gather_more(&mut p.gather, self.pos, &self.xi, &mut self.cursor);
            self.at = 0;
            self.len = p.gather.hits().len();
        }
    }
}

impl<const D: usize> Block<D> {
    /// Copies the separations of the neighbours `js` of the particle at `xi`, then computes
    /// the terms on `lanes`.
    #[inline(always)]
    fn fill(
        &mut self,
        lanes: Lanes,
        xi: &Vector<D>,
        pos: &[Vector<D>],
        js: &[u32],
        pk: &PairKernel,
    ) {
        self.n = js.len();
        for (s, &j) in js.iter().enumerate() {
            self.j[s] = j;
            let xj = &pos[j as usize];
            for k in 0..D {
                self.r[k][s] = xi[k] - xj[k];
            }
        }
        #[cfg(target_arch = "x86_64")]
        match lanes {
            // SAFETY: a grid's `lanes` is a set this CPU runs (`Lanes::or_supported`).
            Lanes::Avx512 => return unsafe { self.terms_avx512(pk) },
            Lanes::Avx2 => return unsafe { self.terms_avx2(pk) },
            Lanes::Portable => {}
        }
        let _ = lanes;
        self.terms(pk);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    unsafe fn terms_avx512(&mut self, pk: &PairKernel) {
        self.terms(pk)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn terms_avx2(&mut self, pk: &PairKernel) {
        self.terms(pk)
    }

    /// The terms of the entries, in 24 or 32 lanes ([`Block::lanes`]; the stale entries in
    /// them too: fixed-length loops vectorise whole).
    #[inline(always)]
    fn terms(&mut self, pk: &PairKernel) {
        match pk.kernel.kind {
            KernelKind::CubicSpline => self.terms_of(KernelKind::CubicSpline, pk),
            KernelKind::WendlandC2 => self.terms_of(KernelKind::WendlandC2, pk),
        }
    }

    /// [`Block::terms`] with the kernel's kind a constant to the compiler (no branch on it
    /// in the lanes).
    #[inline(always)]
    fn terms_of(&mut self, kind: KernelKind, pk: &PairKernel) {
        let mut k = pk.kernel;
        k.kind = kind;
        match pk.terms {
            TermSet::Weight => self.lanes::<true, false, false>(&k, pk),
            TermSet::WeightGradient => self.lanes::<true, true, false>(&k, pk),
            TermSet::Gradient => self.lanes::<false, true, false>(&k, pk),
            TermSet::Laplacian => self.lanes::<false, false, true>(&k, pk),
        }
    }

    /// The terms of the first 3 chunks of [`CHUNK`] (24 entries: a 2-D particle's ~20
    /// neighbours) where the block holds no more, else of all [`BLOCK`]: each a loop of fixed
    /// length, which vectorises whole. (A loop for each of the 4 chunk counts was slower: the
    /// passes' closures were no longer inlined, docs/decisions.md "Performance".)
    #[inline(always)]
    fn lanes<const W: bool, const F: bool, const LAP: bool>(
        &mut self,
        k: &Kernel,
        pk: &PairKernel,
    ) {
        if self.len() <= 3 * CHUNK {
            self.lanes_to::<W, F, LAP, { 3 * CHUNK }>(k, pk)
        } else {
            self.lanes_to::<W, F, LAP, BLOCK>(k, pk)
        }
    }

    /// [`Block::lanes`] for entries `0..N` (N ≤ [`BLOCK`]).
    #[inline(always)]
    fn lanes_to<const W: bool, const F: bool, const LAP: bool, const N: usize>(
        &mut self,
        k: &Kernel,
        pk: &PairKernel,
    ) {
        for s in 0..N {
            // `norm2`'s sum, in its order.
            let mut r2 = 0.0;
            for a in 0..D {
                r2 += self.r[a][s] * self.r[a][s];
            }
            self.r2[s] = r2;
            if LAP {
                let t = k.pair(pk.minus_2v, r2, pk.eta2);
                self.f[s] = t.f;
                self.lap[s] = t.lap;
            } else {
                let rr = r2.sqrt();
                if W {
                    self.w[s] = k.w(rr);
                }
                if F {
                    self.f[s] = k.dw_over_r_inside(rr);
                }
            }
        }
    }
}

#[cfg(test)]
#[path = "pair_block_tests.rs"]
mod tests;
