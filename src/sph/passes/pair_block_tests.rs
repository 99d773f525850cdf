//! The pair terms in lanes against the one-pair formulas of [`Kernel`]: the same neighbours in
//! the same order as the search, and the same bits of r_ij, r², W, F and A_ij, on every
//! instruction set this CPU runs, for gathered (one or more buffers) and listed neighbours.

use super::*;
use crate::math::Vector;
use crate::sph::kernel::KernelKind;

fn lcg(state: &mut u64) -> f64 {
    *state = state
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    ((*state >> 11) as f64) / ((1u64 << 53) as f64)
}

/// One neighbour's values as bits: j, r_ij, r², then the terms (0 where not asked for).
type Row = (u32, Vec<u64>, u64, u64, u64, u64);

/// The reference: the search's (j, r_ij, r²) and the kernel's one-pair functions.
fn reference<const D: usize>(
    grid: &CellGrid<D>,
    pos: &[Vector<D>],
    i: usize,
    pk: &PairKernel,
) -> Vec<Row> {
    let k = &pk.kernel;
    let mut out = Vec::new();
    grid.for_each_neighbour(pos, i, |j, r, r2| {
        let rr = r2.sqrt();
        let (w, f, lap) = match pk.terms {
            TermSet::Weight => (k.w(rr), 0.0, 0.0),
            TermSet::WeightGradient => (k.w(rr), k.dw_over_r_inside(rr), 0.0),
            TermSet::Gradient => (0.0, k.dw_over_r_inside(rr), 0.0),
            TermSet::Laplacian => {
                let t = k.pair(pk.minus_2v, r2, pk.eta2);
                (0.0, t.f, t.lap)
            }
        };
        // The self pair's F and A_ij are not numbers a pass uses.
        let (f, lap) = if r2 > 0.0 { (f, lap) } else { (0.0, 0.0) };
        let r = r.iter().map(|v| v.to_bits()).collect();
        out.push((
            j as u32,
            r,
            r2.to_bits(),
            w.to_bits(),
            f.to_bits(),
            lap.to_bits(),
        ));
    });
    out
}

/// The same from the blocks of [`Pairs::of`].
fn blocks<const D: usize>(
    pairs: &mut Pairs<D>,
    grid: &CellGrid<D>,
    pos: &[Vector<D>],
    i: usize,
    pk: &PairKernel,
) -> Vec<Row> {
    let mut out = Vec::new();
    let mut it = pairs.of(grid, pos, i, pk);
    while let Some(b) = it.next_block() {
        assert!(!b.is_empty() && b.len() <= BLOCK);
        for s in 0..b.len() {
            let w = if matches!(pk.terms, TermSet::Weight | TermSet::WeightGradient) {
                b.w[s]
            } else {
                0.0
            };
            let (f, lap) = match pk.terms {
                TermSet::Weight => (0.0, 0.0),
                TermSet::WeightGradient | TermSet::Gradient => (b.f[s], 0.0),
                TermSet::Laplacian => (b.f[s], b.lap[s]),
            };
            let (f, lap) = if b.r2[s] > 0.0 { (f, lap) } else { (0.0, 0.0) };
            let r = b.r_of(s).iter().map(|v| v.to_bits()).collect();
            out.push((
                b.j[s],
                r,
                b.r2[s].to_bits(),
                w.to_bits(),
                f.to_bits(),
                lap.to_bits(),
            ));
        }
    }
    out
}

/// A jittered lattice of `n` particles per axis at spacing `d` m, `off` m from the origin.
fn cloud<const D: usize>(n: usize, d: f64, off: f64, seed: u64) -> Vec<Vector<D>> {
    let mut s = seed;
    let total = n.pow(D as u32);
    (0..total)
        .map(|c| {
            let mut rest = c;
            std::array::from_fn(|_| {
                let a = rest % n;
                rest /= n;
                off + (a as f64 + 0.3 * (lcg(&mut s) - 0.5)) * d
            })
        })
        .collect()
}

fn same_terms<const D: usize>(n: usize, ratio: f64, off: f64) {
    let d = 0.37;
    let pos0 = cloud::<D>(n, d, off, 11);
    let kinds = [KernelKind::CubicSpline, KernelKind::WendlandC2];
    for kind in kinds {
        let k = Kernel::new(kind, ratio * d, D);
        let sets = [
            PairKernel::new(k, TermSet::Weight),
            PairKernel::new(k, TermSet::WeightGradient),
            PairKernel::new(k, TermSet::Gradient),
            PairKernel::laplacian(k, -2.0 * d.powi(D as i32), (0.1 * k.h).powi(2)),
        ];
        for lanes in [Lanes::Avx512, Lanes::Avx2, Lanes::Portable] {
            let mut grid = CellGrid::<D>::with_reach(k.support(), 2);
            grid.set_lanes(lanes);
            let perm = grid.sort(&pos0).to_vec();
            let pos: Vec<Vector<D>> = perm.iter().map(|&i| pos0[i as usize]).collect();
            grid.stage(&pos);
            let mut pairs = Pairs::new();
            let mut checked = 0;
            for listed in [false, true] {
                if listed {
                    grid.list_pairs(&pos, |i| i % 3 != 1);
                }
                for pk in &sets {
                    for i in (0..pos.len()).step_by(7) {
                        let want = reference(&grid, &pos, i, pk);
                        let got = blocks(&mut pairs, &grid, &pos, i, pk);
                        assert_eq!(got, want, "{kind:?} {} {:?} i {i}", lanes.name(), pk.terms);
                        checked += got.len();
                    }
                }
            }
            assert!(checked > 1000, "{checked} pairs checked");
        }
    }
}

#[test]
fn lane_terms_are_the_one_pair_formulas_bit_for_bit_2d() {
    // ~21 neighbours (one part-full block) and ~55 (two, the second part-full), 5·10⁵ m off
    // the origin.
    same_terms::<2>(40, 1.3, 5e5);
    same_terms::<2>(40, 2.1, 5e5);
}

#[test]
fn lane_terms_are_the_one_pair_formulas_bit_for_bit_3d() {
    // h = 2.1 d: ~ 4/3 π 4.2³ ≈ 310 neighbours, more than one gather buffer holds.
    same_terms::<3>(14, 2.1, 12.0);
}
