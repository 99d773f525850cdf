//! Column sums of the fluid on the hazard grid: per cell the particle count and Σu, Σv, in
//! float for one process and in exact fixed point where ranks add theirs (ARCHITECTURE.md,
//! "Parallel").

use super::HazardGrid;

/// Per-cell sums over the fluid of one moment: particles, Σu, Σv (m/s).
#[derive(Clone, Debug)]
pub struct ColumnSums {
    /// [count, Σu, Σv] per cell, flattened.
    pub v: Vec<f64>,
}

impl ColumnSums {
    /// Zeros for `n` cells.
    pub fn zeros(n: usize) -> Self {
        Self {
            v: vec![0.0; 3 * n],
        }
    }

    /// Adds one fluid particle at cell k with horizontal velocity (u, v).
    #[inline]
    pub fn add(&mut self, k: usize, u: f64, v: f64) {
        self.v[3 * k] += 1.0;
        self.v[3 * k + 1] += u;
        self.v[3 * k + 2] += v;
    }
}

/// Fixed-point unit of [`ExactSums`]' velocity sums: 2⁻⁶⁴ m/s.
const FIX: f64 = 18446744073709551616.0;

/// Column sums in fixed point: per cell the count and Σu, Σv in units of 2⁻⁶⁴ m/s (i128), so
/// that no order of addition (the particles' on a rank, the ranks' in a decomposed run)
/// changes a bit of a map. Each velocity is rounded to 2⁻⁶⁴ m/s once, the sums are exact.
#[derive(Clone, Debug)]
pub struct ExactSums {
    /// [count, Σu, Σv] per cell, flattened.
    pub q: Vec<i128>,
}

impl ExactSums {
    /// Zeros for `n` cells.
    pub fn zeros(n: usize) -> Self {
        Self { q: vec![0; 3 * n] }
    }

    /// Adds one fluid particle at cell k with horizontal velocity (u, v) (m/s).
    #[inline]
    pub fn add(&mut self, k: usize, u: f64, v: f64) {
        self.q[3 * k] += 1;
        self.q[3 * k + 1] += (u * FIX).round() as i128;
        self.q[3 * k + 2] += (v * FIX).round() as i128;
    }

    /// Adds another process's sums of cell k.
    #[inline]
    pub fn add_cell(&mut self, k: usize, c: [i128; 3]) {
        (0..3).for_each(|i| self.q[3 * k + i] += c[i]);
    }

    /// The sums of cell k.
    #[inline]
    pub fn cell(&self, k: usize) -> [i128; 3] {
        [self.q[3 * k], self.q[3 * k + 1], self.q[3 * k + 2]]
    }

    /// Cells.
    pub fn len(&self) -> usize {
        self.q.len() / 3
    }

    /// True without cells.
    pub fn is_empty(&self) -> bool {
        self.q.is_empty()
    }

    /// The sums as floats (count, m/s), each rounded once.
    pub fn to_sums(&self) -> ColumnSums {
        ColumnSums {
            v: self
                .q
                .chunks_exact(3)
                .flat_map(|c| [c[0] as f64, c[1] as f64 / FIX, c[2] as f64 / FIX])
                .collect(),
        }
    }
}

/// Exact column sums on `grid` of fluid particles given as (x, y, u, v) (m, m/s).
pub fn exact_column_sums(
    grid: &HazardGrid,
    fluid: impl Iterator<Item = (f64, f64, f64, f64)>,
) -> ExactSums {
    let mut s = ExactSums::zeros(grid.len());
    for (x, y, u, v) in fluid {
        if let Some(k) = grid.index(x, y) {
            s.add(k, u, v);
        }
    }
    s
}

/// Exact column sums of fluid particles given as (x, y, u, v) (m, m/s) over the box `at` of
/// the whole raster (`grid` its raster), each in the whole raster's cell (so that no box moves
/// a particle across a cell line by round-off); particles outside the box are left out.
pub fn exact_window_sums(
    at: &super::Window,
    grid: &HazardGrid,
    fluid: impl Iterator<Item = (f64, f64, f64, f64)>,
) -> ExactSums {
    let mut s = ExactSums::zeros(grid.len());
    for (x, y, u, v) in fluid {
        if let Some(k) = at.whole.index(x, y).and_then(|g| at.local(grid, g)) {
            s.add(k, u, v);
        }
    }
    s
}

/// Column sums on `grid` of fluid particles given as (x, y, u, v) (m, m/s), in any order
/// the same ([`ExactSums`]).
pub fn column_sums(
    grid: &HazardGrid,
    fluid: impl Iterator<Item = (f64, f64, f64, f64)>,
) -> ColumnSums {
    exact_column_sums(grid, fluid).to_sums()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid() -> HazardGrid {
        HazardGrid {
            x0: 0.0,
            y0: 0.0,
            cell: 1.0,
            nx: 4,
            ny: 3,
        }
    }

    /// The same particles in reversed order, or split over three "ranks" whose sums are added
    /// in any order, give the same bits; each sum is within one unit 2⁻⁶⁴ m/s per particle of
    /// the exact one.
    #[test]
    fn exact_sums_do_not_depend_on_order_or_split() {
        let g = grid();
        let p: Vec<(f64, f64, f64, f64)> = (0..3000)
            .map(|i| {
                let f = i as f64;
                (
                    (f * 0.37) % 4.0,
                    (f * 0.71) % 3.0,
                    (f * 0.1).sin() * 7.3,
                    1e-9 * f - 1.0,
                )
            })
            .collect();
        let a = exact_column_sums(&g, p.iter().copied());
        let b = exact_column_sums(&g, p.iter().rev().copied());
        assert_eq!(a.q, b.q);
        let mut parts: Vec<ExactSums> = p
            .chunks(1000)
            .map(|c| exact_column_sums(&g, c.iter().copied()))
            .collect();
        parts.reverse();
        let mut c = ExactSums::zeros(g.len());
        for s in &parts {
            (0..g.len()).for_each(|k| c.add_cell(k, s.cell(k)));
        }
        assert_eq!(a.q, c.q);
        let f = a.to_sums();
        let mut naive = ColumnSums::zeros(g.len());
        for &(x, y, u, v) in &p {
            naive.add(g.index(x, y).unwrap(), u, v);
        }
        for (e, n) in f.v.iter().zip(&naive.v) {
            assert!((e - n).abs() < 1e-9, "{e} vs {n}");
        }
        assert_eq!(f.v.iter().step_by(3).sum::<f64>(), 3000.0);
    }
}
