//! Planning a decomposition: block edge from the halo width, the block map over the cell-grid
//! window, the METIS split, and the figures `runup partition` reports.

use super::graph::{block_weights, ghost_count, part_loads, split, PartitionError};
use super::BlockMap;
use crate::math::Vector;
use crate::particles::ParticleKind;

/// Relative margin of the block edge over the halo width (see `Decomposition::new`).
pub const EDGE_MARGIN: f64 = 1e-6;

/// Most blocks a map may hold (dense owner array of 4 bytes each: 16 MB).
pub const MAX_BLOCKS: usize = 4 << 20;

/// What partition.h5 records besides the map.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct PartitionMeta {
    /// Parts (ranks).
    pub parts: usize,
    /// SHA-256 of the particle set (positions and kinds in id order) it was made for.
    pub particles_digest: String,
    /// The particle file or scene it was made from.
    pub source: String,
    /// Particles.
    pub particles: u64,
    /// Occupied blocks (graph vertices).
    pub blocks: u64,
    /// METIS edge cut (block pairs split between parts).
    pub edge_cut: u64,
    /// Largest part load / mean part load.
    pub imbalance: f64,
    /// Ghost copies the map implies (Σ over particles of the other ranks within the halo).
    pub ghosts: u64,
    /// Halo width the map was built for, m.
    pub halo_width: f64,
}

/// Quality figures of a split.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct SplitStats {
    /// Parts.
    pub parts: usize,
    /// Block edge, m.
    pub block_edge_m: f64,
    /// Occupied blocks (graph vertices).
    pub blocks: usize,
    /// METIS edge cut.
    pub edge_cut: u64,
    /// Load per part (fluid 8, solid 1 per particle).
    pub loads: Vec<u64>,
    /// Largest part load / mean.
    pub imbalance: f64,
    /// Ghost copies implied by the map.
    pub ghosts: u64,
    /// Ghosts / particles.
    pub halo_fraction: f64,
}

/// The cell-grid window of a particle set: its bounding box grown by half its size on every
/// side and at least 10 cells (so that a runaway particle cannot blow up the cell count).
pub fn grid_window<const D: usize>(pos: &[Vector<D>], cell: f64) -> (Vector<D>, Vector<D>) {
    let (lo, hi) = crate::neighbour::bounds(pos);
    grown_window(lo, hi, cell)
}

/// The cell-grid window of a bounding box (lo, hi), m, as [`grid_window`] grows it.
pub fn grown_window<const D: usize>(
    mut lo: Vector<D>,
    mut hi: Vector<D>,
    cell: f64,
) -> (Vector<D>, Vector<D>) {
    for k in 0..D {
        let m = (0.5 * (hi[k] - lo[k])).max(10.0 * cell);
        lo[k] -= m;
        hi[k] += m;
    }
    (lo, hi)
}

/// The block map over the middle half of `window` (along every axis) of blocks at least
/// `width` (m) wide, at most [`MAX_BLOCKS`] of them, every owner unset.
///
/// The middle half holds the particles' own box ([`grown_window`] grows it by half its size
/// per side, or more), so the map costs the box's blocks and not the window's 2^D times as
/// many (a dense map over the window was 2.5 MB on each of 8 ranks of a 2 M-particle tank, a
/// tenth of a rank's particle arrays). A particle beyond it belongs to the border block
/// nearest it ([`BlockMap::coords`] clamps), and the ghost lookup clamps alike, so every
/// neighbour is still found (clamping moves no two points further apart).
pub fn blocks_for<const D: usize>(window: (Vector<D>, Vector<D>), width: f64) -> BlockMap<D> {
    let (lo, hi) = block_box(window);
    let mut edge = width * (1.0 + EDGE_MARGIN);
    let mut map = BlockMap::covering(lo, hi, edge);
    while map.len() > MAX_BLOCKS {
        edge *= 1.25;
        map = BlockMap::covering(lo, hi, edge);
    }
    map
}

/// The box a block map covers: the middle half of the cell-grid `window` along every axis
/// ([`blocks_for`]).
pub fn block_box<const D: usize>(window: (Vector<D>, Vector<D>)) -> (Vector<D>, Vector<D>) {
    let (mut lo, mut hi) = window;
    for k in 0..D {
        let quarter = 0.25 * (hi[k] - lo[k]);
        lo[k] += quarter;
        hi[k] -= quarter;
    }
    (lo, hi)
}

/// Splits `pos`/`kind` into `parts` parts over blocks of at least `width` (m) covering
/// `window`.
pub fn plan<const D: usize>(
    pos: &[Vector<D>],
    kind: &[ParticleKind],
    window: (Vector<D>, Vector<D>),
    width: f64,
    parts: usize,
) -> Result<(BlockMap<D>, SplitStats), PartitionError> {
    let mut map = blocks_for(window, width);
    let edge = map.edge;
    let w = block_weights(&map, pos, kind);
    let cut = split(&mut map, &w, parts)?;
    let (loads, imbalance) = part_loads(&map, &w, parts);
    let ghosts = ghost_count(&map, pos, width);
    let stats = SplitStats {
        parts,
        block_edge_m: edge,
        blocks: w.len(),
        edge_cut: cut,
        loads,
        imbalance,
        ghosts,
        halo_fraction: ghosts as f64 / pos.len().max(1) as f64,
    };
    Ok((map, stats))
}

/// The digest (hex) of a particle set: each particle's identifier (its index here: a set in
/// id order), position (f64 bits) and kind. A partition records it; a solve refuses a
/// partition made for other particles.
pub fn digest<const D: usize>(pos: &[Vector<D>], kind: &[ParticleKind]) -> String {
    let mut h = Digester::new::<D>();
    for (id, (x, k)) in pos.iter().zip(kind).enumerate() {
        h.add(id as u32, x, *k);
    }
    h.finish()
}

/// [`digest`] fed one particle at a time in any order (a census that walks the lattice row by
/// row and keeps none): four 64-bit sums, over the particles, of a hash of each one's
/// identifier, position and kind (the SplitMix64 finaliser, Steele, Lea & Flood 2014, seeded
/// four ways), then SHA-256 of the sums, the count and the dimension. A check against an
/// accidental mismatch (another scene, spacing or input file), not against a forgery. Until
/// 2026-12-24 the digest was SHA-256 of the particles in id order, which a walk by rows cannot
/// feed; a partition file written before is refused as made for other particles (made again
/// by `runup partition`).
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Digester {
    dim: u64,
    count: u64,
    sums: [u64; 4],
}

const SEEDS: [u64; 4] = [
    0x243f_6a88_85a3_08d3,
    0x1319_8a2e_0370_7344,
    0xa409_3822_299f_31d0,
    0x082e_fa98_ec4e_6c89,
];

fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

impl Digester {
    /// The digest of no particles yet, in `D` dimensions.
    pub fn new<const D: usize>() -> Self {
        Self {
            dim: D as u64,
            count: 0,
            sums: [0; 4],
        }
    }

    /// Adds a particle: its identifier, position (m) and kind.
    pub fn add<const D: usize>(&mut self, id: u32, x: &Vector<D>, kind: ParticleKind) {
        let words = std::iter::once(id as u64)
            .chain(x.iter().map(|v| v.to_bits()))
            .chain(std::iter::once(kind as u64));
        let mut h = SEEDS;
        for w in words {
            for l in &mut h {
                *l = mix(*l ^ w.wrapping_mul(0x9e37_79b9_7f4a_7c15));
            }
        }
        for (s, l) in self.sums.iter_mut().zip(h) {
            *s = s.wrapping_add(l);
        }
        self.count += 1;
    }

    /// Adds the particles another digester of the same dimension was fed (the sums are
    /// of any order, so digests of disjoint parts add up to that of their union).
    pub fn merge(&mut self, other: &Self) {
        for (s, o) in self.sums.iter_mut().zip(other.sums) {
            *s = s.wrapping_add(o);
        }
        self.count += other.count;
    }

    /// The hex digest.
    pub fn finish(self) -> String {
        use sha2::Digest;
        let mut h = sha2::Sha256::new();
        h.update(self.dim.to_le_bytes());
        h.update(self.count.to_le_bytes());
        for s in self.sums {
            h.update(s.to_le_bytes());
        }
        h.finalize().iter().map(|b| format!("{b:02x}")).collect()
    }
}
