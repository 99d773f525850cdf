//! The row table of a terrain scene's walk ([`RowTable`]): what numbering a run of its
//! lattice rows needs besides those rows.

use crate::terrain::{Runs, TerrainPlan};
use serde::{Deserialize, Serialize};
use std::ops::Range;

/// The first pass of a terrain scene's walk over its whole lattice, as the second needs it
/// for any run of rows: where each (level, row) segment and each row's terrain solids start,
/// and what the column pass made from the whole field (the roofs, the connected still water,
/// the fill's carry at some rows). A few bytes per (level, row): 8 MB for 100 levels of
/// 20,000 rows.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RowTable {
    /// Lattice levels of the walk.
    levels: usize,
    /// First identifier of each (level, row) segment, level-major.
    start: Vec<u32>,
    /// First identifier of each row's terrain solids.
    solid: Vec<u32>,
    /// Particles of the lattice walk: the beaches' first identifier.
    walked: u32,
    /// Particles of the scene (the inflow buffer's not included).
    total: u32,
    /// Each building's roof, m.
    roofs: Vec<f64>,
    /// The still water connected to the plan's edge, per plan row.
    pub(super) connected: Option<Runs>,
    /// On the ground, the fill's carry into some plan rows ([`super::add_fill_carries`]).
    pub(super) carries: Vec<(usize, Vec<f64>)>,
    /// The y of the first lattice row's points, m.
    pub(super) y0: f64,
    /// The spacing, m.
    pub(super) d: f64,
    /// The terrain stands on the ground ([`crate::terrain::TerrainSurface::Ground`]): a run
    /// of rows needs the fill's carry at its first.
    pub(super) ground: bool,
}

impl RowTable {
    pub(super) fn new(
        levels: usize,
        start: Vec<u32>,
        solid: Vec<u32>,
        walked: u32,
        total: u32,
        plan: &TerrainPlan,
    ) -> Self {
        Self {
            levels,
            start,
            solid,
            walked,
            total,
            roofs: plan.roofs().to_vec(),
            connected: plan.connected().cloned(),
            carries: Vec::new(),
            y0: 0.0,
            d: 1.0,
            ground: false,
        }
    }

    /// This table with the first identifiers its counts give: `seg`, the particles of each
    /// (level, row) segment (level-major), then the beaches' `beaches`, then `solid`, each
    /// row's terrain solids: the walk's order.
    pub(super) fn with_counts(
        mut self,
        mut seg: Vec<u32>,
        mut solid: Vec<u32>,
        beaches: u32,
    ) -> Self {
        let mut next = 0u32;
        for s in seg.iter_mut() {
            let n = *s;
            *s = next;
            next += n;
        }
        let walked = next;
        // The terrain's solids after the beaches, row by row.
        let mut next = walked + beaches;
        for s in solid.iter_mut() {
            let n = *s;
            *s = next;
            next += n;
        }
        (self.start, self.solid, self.walked, self.total) = (seg, solid, walked, next);
        self
    }

    /// Lattice rows of the walk (one in 2-D).
    pub fn rows(&self) -> usize {
        self.solid.len()
    }

    /// Each building's roof, m, as the plan over the whole field made it.
    pub fn roofs(&self) -> &[f64] {
        &self.roofs
    }

    /// Lattice levels of the walk.
    pub fn levels(&self) -> usize {
        self.levels
    }

    /// Particles of the scene, the inflow buffer's not included.
    pub fn total(&self) -> u32 {
        self.total
    }

    pub(super) fn start(&self, level: usize, row: usize) -> u32 {
        self.start[level * self.rows() + row]
    }

    pub(super) fn solid(&self, row: usize) -> u32 {
        self.solid[row]
    }

    pub(super) fn walked(&self) -> u32 {
        self.walked
    }

    /// Plan rows whose fill carry the table holds.
    pub fn carries_held(&self) -> usize {
        self.carries.len()
    }

    /// True when a run of rows needs the fill's carry at its first ([`super::add_fill_carries`]).
    pub fn on_ground(&self) -> bool {
        self.ground
    }

    /// The fill's carries the table holds: (plan row, carry into it per column).
    pub fn carries(&self) -> &[(usize, Vec<f64>)] {
        &self.carries
    }

    /// Puts in the carries another table's [`RowTable::carries`] gave.
    pub fn set_carries(&mut self, carries: Vec<(usize, Vec<f64>)>) {
        self.carries = carries;
    }

    /// The fill's carry into plan row `j`, if the table holds it (row 0 needs none).
    pub(super) fn carry(&self, j: usize) -> Option<Vec<f64>> {
        self.carries
            .iter()
            .find(|(r, _)| *r == j)
            .map(|(_, c)| c.clone())
    }

    /// The identifiers of the beaches' particles, which every build of some rows makes
    /// whole ([`super::build_rows_where`]).
    pub fn beaches(&self) -> Range<u32> {
        self.walked..self.solid.first().copied().unwrap_or(self.total)
    }

    /// The particles the walk makes in each row (its segments and its terrain solids; the
    /// beaches not included).
    pub fn row_particles(&self) -> Vec<u64> {
        let (nr, seg) = (self.rows(), |k: usize| {
            let end = self.start.get(k + 1).copied().unwrap_or(self.walked);
            u64::from(end - self.start[k])
        });
        (0..nr)
            .map(|r| {
                let solids = self.solid.get(r + 1).copied().unwrap_or(self.total);
                (0..self.levels).map(|l| seg(l * nr + r)).sum::<u64>()
                    + u64::from(solids - self.solid[r])
            })
            .collect()
    }

    /// The first row of each of `n` runs of rows that together cover the table, in order,
    /// each holding about a share `1/n` of the particles ([`RowTable::row_particles`]); the
    /// first starts at row 0. A run may be empty.
    pub fn shares(&self, n: usize) -> Vec<usize> {
        let per = self.row_particles();
        let all: u64 = per.iter().sum();
        let n = n.max(1) as u64;
        let mut starts = vec![0];
        let mut seen = 0u64;
        for (r, p) in per.iter().enumerate() {
            // The run k begins at the first row whose particles before it reach k/n of all.
            while (starts.len() as u64) < n && seen * n >= all * starts.len() as u64 && r > 0 {
                starts.push(r);
            }
            seen += p;
        }
        while (starts.len() as u64) < n {
            starts.push(self.rows());
        }
        starts
    }

    /// The rows whose lattice points lie at y within `[y.0, y.1]` (m); every row in 2-D.
    pub fn rows_within(&self, y: (f64, f64)) -> Range<usize> {
        if self.rows() <= 1 {
            return 0..self.rows();
        }
        let n = self.rows() as f64;
        let a = ((y.0 - self.y0) / self.d).ceil().clamp(0.0, n);
        let b = ((y.1 - self.y0) / self.d).floor().clamp(-1.0, n - 1.0) + 1.0;
        a as usize..(b as usize).max(a as usize)
    }
}
