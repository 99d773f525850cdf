//! A regular height field (the DEM in its own CRS), sampled bilinearly; nodata holes are
//! filled from their neighbours or reported.

/// A north-up raster of ground heights. Cell (i, j) has its centre at
/// (x0 + (i + ½) dx, y0 + (j + ½) dy), j counted from the south edge.
#[derive(Clone, Debug)]
pub struct HeightField {
    /// West edge, CRS units (m).
    pub x0: f64,
    /// South edge, CRS units (m).
    pub y0: f64,
    /// Cell width, m.
    pub dx: f64,
    /// Cell height, m.
    pub dy: f64,
    /// Columns.
    pub nx: usize,
    /// Rows.
    pub ny: usize,
    /// Heights, m, row-major from the south row; NaN = nodata.
    pub z: Vec<f64>,
}

/// How nodata cells are handled.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Deserialize, serde::Serialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum NodataPolicy {
    /// Fill each hole by repeated averaging of its valid 4-neighbours (default).
    #[default]
    Fill,
    /// Refuse the DEM, naming the number of nodata cells.
    Error,
}

impl HeightField {
    /// Extent [xmin, ymin, xmax, ymax], CRS units.
    pub fn extent(&self) -> [f64; 4] {
        [
            self.x0,
            self.y0,
            self.x0 + self.nx as f64 * self.dx,
            self.y0 + self.ny as f64 * self.dy,
        ]
    }

    /// Nodata cells.
    pub fn holes(&self) -> usize {
        self.z.iter().filter(|v| !v.is_finite()).count()
    }

    /// Fills nodata cells from the outside in: each pass gives every hole with valid
    /// 4-neighbours their mean, until none is left. Returns the cells filled; none when the
    /// raster holds no valid cell at all.
    pub fn fill_holes(&mut self) -> Option<usize> {
        let total = self.holes();
        if total == self.z.len() {
            return None;
        }
        let (nx, ny) = (self.nx, self.ny);
        while self.holes() > 0 {
            let prev = self.z.clone();
            for j in 0..ny {
                for i in 0..nx {
                    if prev[j * nx + i].is_finite() {
                        continue;
                    }
                    let (mut s, mut n) = (0.0, 0);
                    let mut add = |ii: usize, jj: usize| {
                        let v = prev[jj * nx + ii];
                        if v.is_finite() {
                            s += v;
                            n += 1;
                        }
                    };
                    if i > 0 {
                        add(i - 1, j);
                    }
                    if i + 1 < nx {
                        add(i + 1, j);
                    }
                    if j > 0 {
                        add(i, j - 1);
                    }
                    if j + 1 < ny {
                        add(i, j + 1);
                    }
                    if n > 0 {
                        self.z[j * nx + i] = s / n as f64;
                    }
                }
            }
        }
        Some(total)
    }

    /// Bilinear height at (x, y), CRS units; clamped to the outermost cell centres.
    pub fn sample(&self, x: f64, y: f64) -> f64 {
        let fx = ((x - self.x0) / self.dx - 0.5).clamp(0.0, (self.nx - 1) as f64);
        let fy = ((y - self.y0) / self.dy - 0.5).clamp(0.0, (self.ny - 1) as f64);
        let (i, j) = (
            (fx as usize).min(self.nx.saturating_sub(2)),
            (fy as usize).min(self.ny.saturating_sub(2)),
        );
        let (tx, ty) = (fx - i as f64, fy - j as f64);
        let at = |ii: usize, jj: usize| self.z[jj.min(self.ny - 1) * self.nx + ii.min(self.nx - 1)];
        let a = at(i, j) * (1.0 - tx) + at(i + 1, j) * tx;
        let b = at(i, j + 1) * (1.0 - tx) + at(i + 1, j + 1) * tx;
        a * (1.0 - ty) + b * ty
    }

    /// Smallest and largest height.
    pub fn range(&self) -> (f64, f64) {
        self.z
            .iter()
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plane() -> HeightField {
        let (nx, ny) = (5, 4);
        let mut z = Vec::new();
        for j in 0..ny {
            for i in 0..nx {
                z.push(2.0 * (i as f64 + 0.5) + 3.0 * (j as f64 + 0.5));
            }
        }
        HeightField {
            x0: 0.0,
            y0: 0.0,
            dx: 1.0,
            dy: 1.0,
            nx,
            ny,
            z,
        }
    }

    #[test]
    fn bilinear_is_exact_on_a_plane() {
        let h = plane();
        for (x, y) in [(0.5, 0.5), (1.7, 2.2), (4.5, 3.5), (3.1, 0.9)] {
            assert!(
                (h.sample(x, y) - (2.0 * x + 3.0 * y)).abs() < 1e-12,
                "{x} {y}"
            );
        }
    }

    #[test]
    fn holes_filled_from_neighbours_of_a_plane_stay_close() {
        let mut h = plane();
        h.z[7] = f64::NAN;
        h.z[8] = f64::NAN;
        assert_eq!(h.fill_holes(), Some(2));
        assert_eq!(h.holes(), 0);
        // Each filled value is a mean of neighbours one cell away: within one cell of slope (3).
        assert!((h.z[7] - plane().z[7]).abs() < 3.0);
        assert!((h.z[8] - plane().z[8]).abs() < 3.0);
        let mut empty = plane();
        empty.z.iter_mut().for_each(|v| *v = f64::NAN);
        assert_eq!(empty.fill_holes(), None);
    }
}
