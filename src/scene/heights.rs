//! What a scene holds of its terrain raster's heights ([`FieldRead`]): the whole window over
//! the tank, or bands read as a pass needs them, and what the bands keep of the whole
//! window ([`WindowFacts`]; docs/decisions.md "Scaling model").

use serde::{Deserialize, Serialize};

/// What the terrain's `field` holds of the raster's window over the tank, and what the
/// bands keep of the whole window (docs/decisions.md "Scaling model").
#[derive(Clone, Debug, Default, PartialEq)]
pub enum FieldRead {
    /// The whole window (or nothing read yet).
    #[default]
    Whole,
    /// Nothing yet: a rank reads the heights by bands once rank 0 tells it their facts.
    Deferred,
    /// None held: the terrain's `bands` reads them a band at a time (every rank of a run on
    /// ranks).
    Bands(WindowFacts),
}

/// What the bands of the heights keep of the whole window over the tank.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct WindowFacts {
    /// The whole window's lowest and highest height, m.
    pub range: (f64, f64),
    /// SHA-256 of the whole window's heights (`TerrainSpec::field_digest`).
    pub digest: String,
    /// Each footprint's roof, m, as the whole window gave it (a footprint's mean ground plus
    /// its height; none before rank 0's census made them).
    pub roofs: Vec<f64>,
    /// The raster's grid: x0, y0 (local m), dx, dy (m) ([`crate::terrain::HeightField`]).
    pub grid: [f64; 4],
}

impl FieldRead {
    /// The raster's grid (x0, y0, dx, dy; local m) the bands keep of the whole window.
    pub fn grid(&self) -> Option<[f64; 4]> {
        self.facts().map(|w| w.grid)
    }

    /// What the bands keep of the whole window.
    pub fn facts(&self) -> Option<&WindowFacts> {
        match self {
            FieldRead::Bands(w) => Some(w),
            _ => None,
        }
    }

    /// The roofs the bands keep of the whole window (none before the census made them).
    pub fn roofs(&self) -> Option<&[f64]> {
        self.facts().map(|w| &w.roofs[..]).filter(|r| !r.is_empty())
    }
}

/// SHA-256 of a window's heights (`TerrainSpec::field_digest`): its grid, then its heights'
/// bits row by row from the south, fed whole or a band of rows at a time.
pub struct HeightDigest(sha2::Sha256);

impl HeightDigest {
    /// A digest of the window with `shape`'s grid (its heights not read).
    pub fn new(shape: &crate::terrain::HeightField) -> Self {
        use sha2::Digest;
        let f = shape;
        let mut h = sha2::Sha256::new();
        for v in [f.x0, f.y0, f.dx, f.dy] {
            h.update(v.to_le_bytes());
        }
        for n in [f.col0, f.row0, f.nx, f.ny] {
            h.update((n as u64).to_le_bytes());
        }
        Self(h)
    }

    /// The next rows' heights.
    pub fn rows(&mut self, z: &[f64]) {
        use sha2::Digest;
        for v in z {
            self.0.update(v.to_le_bytes());
        }
    }

    /// The hex digest.
    pub fn finish(self) -> String {
        use sha2::Digest;
        format!("{:x}", self.0.finalize())
    }
}
