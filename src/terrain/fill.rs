//! Whole layers of water per column from depths that are not whole numbers of spacings.

/// Floyd & Steinberg's (1976) weights of the remainder handed on: east, then the row to the
/// north (j + 1): west, same column, east.
const WEIGHTS: [f64; 4] = [7.0 / 16.0, 3.0 / 16.0, 5.0 / 16.0, 1.0 / 16.0];

/// Fluid layers per column of an `nx` × `ny` plan (row-major, j from the south) holding
/// `depth` spacings of water (≤ 0 or NaN: dry). Each wet column takes its depth plus the
/// remainders handed to it, rounded to whole layers; its own remainder goes on to the wet
/// neighbours not yet visited with Floyd & Steinberg's weights (renormalised over the wet
/// ones). So over level ground the layers sum to the depth's volume, where rounding alone is
/// off by the same fraction in every column (ground 0.04 m under still water at 0.30 m,
/// d = 0.1 m: 3 layers for 2.6, +15 %), and over any ground a region holds its depth within
/// half a layer at its edge. A column less than one layer deep rounds alone (none under half
/// a layer, one above), taking and handing on no remainder: otherwise a shoal of 0.2 layers
/// would hold one whole particle in every fifth column, a particle a spacing high standing
/// where the water is a fifth of it (Monai's gauges, in 0.06–0.24 d of still water, read
/// 5 cm of water from the first second on). Rounding alone is unbiased where a shore slopes
/// through the band; over a level shoal under one layer it is not (Monai at 5 cm: −2.9 %).
pub fn fill_layers(depth: &[f64], nx: usize, ny: usize) -> Vec<u32> {
    assert_eq!(depth.len(), nx * ny, "depth per column");
    let mut out = Vec::with_capacity(nx * ny);
    let mut s = FillStream::new(nx);
    for row in depth.chunks(nx.max(1)).take(ny) {
        out.extend(s.push(row.to_vec()).unwrap_or_default());
    }
    out.extend(s.finish().unwrap_or_default());
    out
}

/// [`fill_layers`] fed one row at a time, from the south (a plan too large to hold whole):
/// a row's layers are settled when the row north of it is known, since its remainder goes
/// only to wet neighbours. The carry is two rows; the same additions in the same order as
/// over the whole plan, so the same layers to the bit.
pub struct FillStream {
    nx: usize,
    /// The depths of the row not yet settled.
    pending: Option<Vec<f64>>,
    /// The remainders handed to it so far, and to the row north of it.
    carry: Vec<f64>,
    carry_north: Vec<f64>,
}

impl FillStream {
    /// A stream over rows of `nx` columns.
    pub fn new(nx: usize) -> Self {
        Self {
            nx,
            pending: None,
            carry: vec![0.0; nx],
            carry_north: vec![0.0; nx],
        }
    }

    /// Takes the depths of the next row (spacings; ≤ 0 or NaN: dry); returns the layers of
    /// the row before it (none for the first).
    pub fn push(&mut self, depth: Vec<f64>) -> Option<Vec<u32>> {
        assert_eq!(depth.len(), self.nx, "depth per column");
        let done = self
            .pending
            .take()
            .map(|row| self.settle(&row, Some(&depth)));
        self.pending = Some(depth);
        done
    }

    /// What the rows settled so far hand on to the row pushed last (it is settled next).
    pub fn carry(&self) -> &[f64] {
        &self.carry
    }

    /// Starts a stream at a row that the rows south of it hand `carry` on to
    /// ([`FillStream::carry`] of a stream over them); push that row first.
    pub fn set_carry(&mut self, carry: Vec<f64>) {
        assert_eq!(carry.len(), self.nx, "carry per column");
        self.carry = carry;
    }

    /// The layers of the last row pushed (the northern edge).
    pub fn finish(&mut self) -> Option<Vec<u32>> {
        let row = self.pending.take()?;
        Some(self.settle(&row, None))
    }

    fn settle(&mut self, row: &[f64], north: Option<&[f64]>) -> Vec<u32> {
        let nx = self.nx;
        // Columns that take and hand on remainders; NaN is neither.
        let wet = |v: f64| v >= 1.0;
        let mut layers: Vec<u32> = row
            .iter()
            .map(|&v| {
                if v > 0.0 && v < 1.0 {
                    v.round() as u32
                } else {
                    0
                }
            })
            .collect();
        for i in 0..nx {
            if !wet(row[i]) {
                continue;
            }
            let t = row[i] + self.carry[i];
            let k = t.round().max(0.0);
            layers[i] = k as u32;
            let rest = t - k;
            // East, then north-west, north and north-east: (is it wet, which row, column).
            let n = |m: usize| north.is_some_and(|r| wet(r[m]));
            let targets = [
                (i + 1 < nx && wet(row[i + 1])).then_some((false, i + 1)),
                (i > 0 && n(i - 1)).then(|| (true, i - 1)),
                n(i).then_some((true, i)),
                (i + 1 < nx && n(i + 1)).then(|| (true, i + 1)),
            ];
            let total: f64 = targets
                .iter()
                .zip(WEIGHTS)
                .filter(|(t, _)| t.is_some())
                .map(|(_, w)| w)
                .sum();
            if total > 0.0 {
                for (t, w) in targets.iter().zip(WEIGHTS) {
                    match t {
                        Some((false, m)) => self.carry[*m] += rest * w / total,
                        Some((true, m)) => self.carry_north[*m] += rest * w / total,
                        None => {}
                    }
                }
            }
        }
        std::mem::swap(&mut self.carry, &mut self.carry_north);
        self.carry_north.iter_mut().for_each(|c| *c = 0.0);
        layers
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The diffusion over the whole plan at once, as it was written before the rows: the
    /// stream must give its layers to the bit.
    #[allow(clippy::needless_range_loop)]
    fn reference_fill(depth: &[f64], nx: usize, ny: usize) -> Vec<u32> {
        assert_eq!(depth.len(), nx * ny, "depth per column");
        // Columns that take and hand on remainders; NaN is neither.
        let wet = |c: usize| depth[c] >= 1.0;
        let mut layers: Vec<u32> = depth
            .iter()
            .map(|&v| {
                if v > 0.0 && v < 1.0 {
                    v.round() as u32
                } else {
                    0
                }
            })
            .collect();
        let mut carry = vec![0.0; nx * ny];
        for j in 0..ny {
            for i in 0..nx {
                let c = j * nx + i;
                if !wet(c) {
                    continue;
                }
                let t = depth[c] + carry[c];
                let k = t.round().max(0.0);
                layers[c] = k as u32;
                let rest = t - k;
                let north = j + 1 < ny;
                let targets = [
                    (i + 1 < nx).then(|| c + 1),
                    (north && i > 0).then(|| c + nx - 1),
                    north.then(|| c + nx),
                    (north && i + 1 < nx).then(|| c + nx + 1),
                ];
                let total: f64 = targets
                    .iter()
                    .zip(WEIGHTS)
                    .filter(|(t, _)| t.is_some_and(wet))
                    .map(|(_, w)| w)
                    .sum();
                if total > 0.0 {
                    for (t, w) in targets.iter().zip(WEIGHTS) {
                        if let Some(n) = t.filter(|&n| wet(n)) {
                            carry[n] += rest * w / total;
                        }
                    }
                }
            }
        }
        layers
    }

    #[test]
    fn the_stream_gives_the_whole_plans_layers() {
        let (nx, ny) = (37, 23);
        // Depths from 0 to 3.2 spacings with dry holes, shoals under one layer and NaN.
        let depth: Vec<f64> = (0..nx * ny)
            .map(|c| {
                let (i, j) = ((c % nx) as f64, (c / nx) as f64);
                let v = 1.6 + 1.6 * (0.37 * i).sin() * (0.23 * j + 0.5).cos();
                match c % 29 {
                    0 => f64::NAN,
                    7 => -1.0,
                    _ => v,
                }
            })
            .collect();
        assert_eq!(fill_layers(&depth, nx, ny), reference_fill(&depth, nx, ny));
        let row: Vec<f64> = depth[..nx].to_vec();
        assert_eq!(fill_layers(&row, nx, 1), reference_fill(&row, nx, 1));
    }

    /// Level ground 2.6 spacings under the water: 60 % of the columns hold 3 layers, the rest
    /// 2, and the whole holds the depth's volume within half a layer.
    #[test]
    fn level_ground_holds_its_fractional_depth() {
        let (nx, ny) = (40, 30);
        let n = fill_layers(&vec![2.6; nx * ny], nx, ny);
        let sum: u32 = n.iter().sum();
        assert!((sum as f64 - 2.6 * (nx * ny) as f64).abs() <= 0.5, "{sum}");
        assert!(n.iter().all(|&k| k == 2 || k == 3));
        // 2-D: one row.
        let n = fill_layers(&[1.3; 100], 100, 1);
        let sum: u32 = n.iter().sum();
        assert!((sum as f64 - 130.0).abs() <= 0.5, "{sum}");
    }

    /// A whole number of spacings is kept in every column; dry columns stay empty and take
    /// no remainder; a ramp of depths keeps its volume.
    #[test]
    fn whole_depths_dry_columns_and_a_ramp() {
        assert!(fill_layers(&[3.0; 12], 4, 3).iter().all(|&k| k == 3));
        let d = [1.4, f64::NAN, -2.0, 0.0, 1.4, 1.4];
        let n = fill_layers(&d, 3, 2);
        assert_eq!((n[1], n[2], n[3]), (0, 0, 0));
        // A shoal under one layer rounds alone, whatever its neighbours hand on.
        let n = fill_layers(&[1.45, 0.3, 1.45, 0.7, 1.45, 0.3], 6, 1);
        assert_eq!((n[1], n[3], n[5]), (0, 1, 0));
        let (nx, ny) = (50, 20);
        let ramp: Vec<f64> = (0..nx * ny)
            .map(|c| 1.0 + 0.037 * (c % nx) as f64)
            .collect();
        let want: f64 = ramp.iter().sum();
        let got: u32 = fill_layers(&ramp, nx, ny).iter().sum();
        assert!(
            (got as f64 - want).abs() <= 0.5 * ny as f64,
            "{got} vs {want}"
        );
    }
}
