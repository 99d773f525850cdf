//! The block graph and its split: occupied blocks are vertices weighted by their particle
//! load, blocks that touch (faces, edges, corners: the halo reaches all of them) are joined by
//! an edge, and METIS k-way splits the graph into one part per rank. Blocks without particles
//! go to the part of the nearest occupied block, so that water moving into them has an owner.

use super::BlockMap;
use crate::math::Vector;
use crate::particles::ParticleKind;
use std::collections::VecDeque;

/// Load weight of one particle: a fluid particle runs four neighbour passes (density,
/// predictor, sweep, corrector), a wall or dummy particle at most the two wall extrapolations
/// and none at all away from the water (most solids of a dry tank or city). Fluid 8 : solid 1
/// was measured best (3-D bench scene, 1 → 2 ranks: efficiency 82 % at 4 : 1, 88 % at 6,
/// 90–91 % at 8, 90 % at 10 and 16; after the block-edge margin 89–90 % at 8, 90 % at 10,
/// 91 % at 12: within the ±2 % the split itself moves).
#[inline]
pub fn particle_weight(kind: ParticleKind) -> u64 {
    match kind {
        ParticleKind::Fluid => 8,
        ParticleKind::Wall | ParticleKind::Dummy => 1,
    }
}

/// The two balance constraints of a block: its load ([`particle_weight`] summed: the step's
/// work) and its particles (the rank's memory). METIS balances both (multi-constraint k-way,
/// Karypis & Kumar 1998), so that a rank of mostly dry solids is not handed three times the
/// mean particle count for the same work.
pub type BlockWeight = [u64; 2];

/// A partition that could not be made.
#[derive(Debug, thiserror::Error)]
pub enum PartitionError {
    /// Fewer occupied blocks than parts.
    #[error("{blocks} occupied blocks cannot be split into {parts} parts: use fewer ranks")]
    TooFewBlocks {
        /// Occupied blocks.
        blocks: usize,
        /// Parts asked for.
        parts: usize,
    },
    /// METIS refused the graph.
    #[error("METIS: {0}")]
    Metis(String),
    /// This binary was built without the `metis` feature.
    #[error("this runup was built without METIS (cargo feature `metis`)")]
    NoMetis,
}

/// Load and particles per occupied block, sorted by block index.
pub fn block_weights<const D: usize>(
    map: &BlockMap<D>,
    pos: &[Vector<D>],
    kind: &[ParticleKind],
) -> Vec<(usize, BlockWeight)> {
    merge_weights(
        pos.iter()
            .zip(kind)
            .map(|(x, k)| (map.block_of(x), [particle_weight(*k), 1])),
    )
}

/// Adds up per-block weights from several ranks (same block → summed), sorted by block.
pub fn merge_weights(
    lists: impl IntoIterator<Item = (usize, BlockWeight)>,
) -> Vec<(usize, BlockWeight)> {
    let mut w = std::collections::BTreeMap::<usize, BlockWeight>::new();
    for (b, x) in lists {
        let e = w.entry(b).or_default();
        e[0] += x[0];
        e[1] += x[1];
    }
    w.into_iter().collect()
}

/// Splits the occupied blocks into `parts` parts with METIS k-way (two vertex weights: load
/// and particles, [`BlockWeight`]; unit edge weights) and writes the owners into `map`, empty blocks included. Returns the edge cut.
pub fn split<const D: usize>(
    map: &mut BlockMap<D>,
    weights: &[(usize, BlockWeight)],
    parts: usize,
) -> Result<u64, PartitionError> {
    map.owner.iter_mut().for_each(|o| *o = u32::MAX);
    let mut part = vec![0u32; weights.len()];
    let mut cut = 0;
    if parts > 1 {
        if weights.len() < parts {
            return Err(PartitionError::TooFewBlocks {
                blocks: weights.len(),
                parts,
            });
        }
        let (xadj, adjncy) = adjacency(map, weights);
        let vwgt: Vec<i64> = weights
            .iter()
            .flat_map(|w| [w.1[0].max(1) as i64, w.1[1].max(1) as i64])
            .collect();
        cut = metis_kway(&xadj, &adjncy, &vwgt, parts, &mut part)?;
    }
    for (&(b, _), &p) in weights.iter().zip(&part) {
        map.owner[b] = p;
    }
    fill_empty(map);
    Ok(cut)
}

/// CSR adjacency of the occupied blocks (vertex `v` is `weights[v].0`).
fn adjacency<const D: usize>(
    map: &BlockMap<D>,
    weights: &[(usize, BlockWeight)],
) -> (Vec<i64>, Vec<i64>) {
    let mut vertex = vec![-1i64; map.len()];
    for (v, &(b, _)) in weights.iter().enumerate() {
        vertex[b] = v as i64;
    }
    let mut xadj = Vec::with_capacity(weights.len() + 1);
    let mut adjncy = Vec::new();
    xadj.push(0);
    let n_off = 3usize.pow(D as u32);
    for &(b, _) in weights {
        let c = map.unlinear(b);
        'off: for code in 0..n_off {
            let mut q = c;
            let mut rest = code;
            let mut centre = true;
            for k in 0..D {
                let o = (rest % 3) as isize - 1;
                rest /= 3;
                centre &= o == 0;
                let v = c[k] as isize + o;
                if v < 0 || v >= map.dims[k] as isize {
                    continue 'off;
                }
                q[k] = v as usize;
            }
            if centre {
                continue;
            }
            let u = vertex[map.linear(&q)];
            if u >= 0 {
                adjncy.push(u);
            }
        }
        xadj.push(adjncy.len() as i64);
    }
    (xadj, adjncy)
}

#[cfg(feature = "metis")]
fn metis_kway(
    xadj: &[i64],
    adjncy: &[i64],
    vwgt: &[i64],
    parts: usize,
    part: &mut [u32],
) -> Result<u64, PartitionError> {
    use metis::Idx;
    let cv = |v: &[i64]| -> Vec<Idx> { v.iter().map(|&x| x as Idx).collect() };
    let (xadj, adjncy, vwgt) = (cv(xadj), cv(adjncy), cv(vwgt));
    let mut p = vec![0 as Idx; part.len()];
    let g = metis::Graph::new(2, parts as Idx, &xadj, &adjncy)
        .map_err(|e| PartitionError::Metis(e.to_string()))?
        .set_vwgt(&vwgt);
    let cut = g
        .part_kway(&mut p)
        .map_err(|e| PartitionError::Metis(e.to_string()))?;
    for (o, &q) in part.iter_mut().zip(&p) {
        *o = q as u32;
    }
    Ok(cut as u64)
}

#[cfg(not(feature = "metis"))]
fn metis_kway(
    _: &[i64],
    _: &[i64],
    _: &[i64],
    _: usize,
    _: &mut [u32],
) -> Result<u64, PartitionError> {
    Err(PartitionError::NoMetis)
}

/// Gives every unowned block (`u32::MAX`) the owner of the nearest owned block (breadth-first
/// over faces from all owned blocks at once, in index order: deterministic).
fn fill_empty<const D: usize>(map: &mut BlockMap<D>) {
    let mut queue: VecDeque<usize> = (0..map.len())
        .filter(|&b| map.owner[b] != u32::MAX)
        .collect();
    if queue.is_empty() {
        map.owner.iter_mut().for_each(|o| *o = 0);
        return;
    }
    while let Some(b) = queue.pop_front() {
        let c = map.unlinear(b);
        for k in 0..D {
            for s in [-1isize, 1] {
                let v = c[k] as isize + s;
                if v < 0 || v >= map.dims[k] as isize {
                    continue;
                }
                let mut q = c;
                q[k] = v as usize;
                let n = map.linear(&q);
                if map.owner[n] == u32::MAX {
                    map.owner[n] = map.owner[b];
                    queue.push_back(n);
                }
            }
        }
    }
}

/// Load per part and the imbalance max/mean (1 = perfect).
pub fn part_loads<const D: usize>(
    map: &BlockMap<D>,
    weights: &[(usize, BlockWeight)],
    parts: usize,
) -> (Vec<u64>, f64) {
    let mut load = vec![0u64; parts];
    for &(b, w) in weights {
        load[map.owner[b] as usize] += w[0];
    }
    let mean = load.iter().sum::<u64>() as f64 / parts as f64;
    let max = load.iter().copied().max().unwrap_or(0) as f64;
    (load, if mean > 0.0 { max / mean } else { 1.0 })
}

/// Ghost copies the map implies: Σ over particles of the ranks (other than the owner) whose
/// blocks come within `width` (m) of it.
pub fn ghost_count<const D: usize>(map: &BlockMap<D>, pos: &[Vector<D>], width: f64) -> u64 {
    let mut out = Vec::new();
    pos.iter()
        .map(|x| {
            map.ranks_near(x, width, map.owner_of(x), &mut out);
            out.len() as u64
        })
        .sum()
}

#[cfg(all(test, feature = "metis"))]
mod tests {
    use super::*;

    #[test]
    fn two_parts_of_a_slab_balance_and_cut_across_the_long_axis() {
        let pos: Vec<Vector<2>> = (0..4000)
            .map(|i| [(i % 200) as f64 * 0.01, (i / 200) as f64 * 0.01])
            .collect();
        let kind = vec![ParticleKind::Fluid; pos.len()];
        let mut map = BlockMap::covering([-0.5, -0.5], [2.5, 0.7], 0.05);
        let w = block_weights(&map, &pos, &kind);
        let cut = split(&mut map, &w, 2).unwrap();
        let (load, imb) = part_loads(&map, &w, 2);
        assert_eq!(load.iter().sum::<u64>(), 32000);
        assert!(w.iter().map(|x| x.1[1]).sum::<u64>() == 4000);
        assert!(imb < 1.1, "imbalance {imb}");
        // A straight cut across 4 block rows costs about 3·4 − 2 = 10 edges.
        assert!(cut <= 20, "edge cut {cut}");
        assert!(map.owner.iter().all(|&o| o < 2));
        let ghosts = ghost_count(&map, &pos, 0.04);
        assert!(ghosts > 0 && ghosts < 400, "ghosts {ghosts}");
    }
}
