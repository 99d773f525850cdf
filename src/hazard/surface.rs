//! The water surface η over a hazard cell from the SPH field, not from the particle count
//! (docs/decisions.md "Depth from the SPH field").
//!
//! The fluid volume fraction (colour function) C(x, z) = Σ_j V_j W(x − x_j) integrated along a
//! column is Σ_j V_j W̄(x − x_j), W̄ the kernel projected onto the plan (W integrated over z):
//! the column's volume per area, exact for a full column whatever the kernel, and a splash
//! adds its volume instead of lifting the surface to its height. (A threshold on C along the
//! line, as DualSPHysics' gauges use, needs a full kernel of water below the crossing: one
//! layer of Wendland C2 particles at h = 1.5 d peaks at C = 0.50 exactly, so a one-particle
//! sheet reads as d/2 or as dry by round-off.) Binned on the hazard cells, that integral is each
//! column's surface s_c = top_c + n_c·unit (top of its solid, n_c particles of depth `unit`
//! each). The surface of cell c is the W̄-weighted mean of the column surfaces of the cells
//! around it that are open at c's level — every cell whose solid top lies at or below c's own
//! surface — so that a wall, a building
//! or the land above the waterline neither drains the surface (as a plain kernel sum would,
//! by half at a wall) nor is wetted by it. A cell without fluid of its own is wet when at
//! least half of the weight around it holds fluid (C ≥ ½ on the plan: inside the footprint
//! of the flow, not a kernel's reach beyond its edge), or when it lies below a neighbour's
//! surface (the shore of still water that the lattice holds no particle over).
//!
//! The column counts stay integers (exact in any order of the sum over ranks, so an MPI run
//! keeps the serial depth and surface bit for bit; the velocity sums, as before, agree to
//! round-off); the weighting is done on rank 0.

use super::{ColumnSums, HazardGrid};
use crate::sph::kernel::Kernel;

/// The projected kernel at the distances between a cell's centre and its neighbours' centres.
#[derive(Clone, Debug)]
pub struct Stencil {
    /// (Δi, Δj, weight W̄(r)) for every cell centre closer than the support; (0, 0) first.
    pub taps: Vec<(i64, i64, f64)>,
}

/// W̄(r) = ∫ W(√(r² + z²)) dz over the support (composite Simpson, 256 intervals), 1/m^(D−1).
pub fn projected(kernel: &Kernel, r: f64) -> f64 {
    let s = kernel.support();
    if r >= s {
        return 0.0;
    }
    let zmax = (s * s - r * r).sqrt();
    let n = 256;
    let dz = 2.0 * zmax / n as f64;
    let mut sum = 0.0;
    for k in 0..=n {
        let z = -zmax + k as f64 * dz;
        let c = if k == 0 || k == n {
            1.0
        } else if k % 2 == 1 {
            4.0
        } else {
            2.0
        };
        sum += c * kernel.w((r * r + z * z).sqrt());
    }
    sum * dz / 3.0
}

impl Stencil {
    /// The taps of `kernel` (the run's, `dim` dimensions) on cells of edge `cell` (m). A cell
    /// wider than the support has only its own tap: the surface is its column's.
    pub fn new(kernel: &Kernel, cell: f64, dim: usize) -> Self {
        let m = (kernel.support() / cell).floor() as i64;
        let mj = if dim == 2 { 0 } else { m };
        let mut taps = vec![(0, 0, projected(kernel, 0.0))];
        for dj in -mj..=mj {
            for di in -m..=m {
                let r = cell * ((di * di + dj * dj) as f64).sqrt();
                if (di, dj) != (0, 0) && r < kernel.support() {
                    taps.push((di, dj, projected(kernel, r)));
                }
            }
        }
        Self { taps }
    }

    /// How many cells (x, y) a reading reaches from its own.
    pub fn reach(&self) -> [usize; 2] {
        let m = |f: fn(&(i64, i64, f64)) -> i64| {
            self.taps
                .iter()
                .map(|t| f(t).unsigned_abs())
                .max()
                .unwrap_or(0) as usize
        };
        [m(|t| t.0), m(|t| t.1)]
    }

    /// Per cell of `grid`, whether any cell within the stencil's reach (the box of its taps)
    /// holds fluid in `sums`. Where none does, [`read`] finds no fluid under any tap and
    /// gives `None`, so a caller may skip it there: the same result without the taps (most of
    /// a town's cells are dry). Two passes of a running count along x, then along y.
    pub fn near_fluid(&self, grid: &HazardGrid, sums: &ColumnSums) -> Vec<bool> {
        let reach = |f: fn(&(i64, i64, f64)) -> i64| {
            self.taps
                .iter()
                .map(|t| f(t).unsigned_abs())
                .max()
                .unwrap_or(0) as usize
        };
        let (mi, mj) = (reach(|t| t.0), reach(|t| t.1));
        let (nx, ny) = (grid.nx, grid.ny);
        let wet = |k: usize| sums.v[3 * k] > 0.0;
        // Along x: the row's wet cells within mi of each cell.
        let mut row = vec![false; nx * ny];
        for j in 0..ny {
            let mut count = 0usize;
            // The window of cell i is i − mi ..= i + mi; it slides by one cell each step.
            for i in 0..nx + mi {
                if i < nx && wet(j * nx + i) {
                    count += 1;
                }
                if i > 2 * mi && wet(j * nx + i - 2 * mi - 1) {
                    count -= 1;
                }
                if i >= mi {
                    row[j * nx + i - mi] = count > 0;
                }
            }
        }
        // Along y, over the rows' flags.
        let mut near = vec![false; nx * ny];
        for i in 0..nx {
            let mut count = 0usize;
            for j in 0..ny + mj {
                if j < ny && row[j * nx + i] {
                    count += 1;
                }
                if j > 2 * mj && row[(j - 2 * mj - 1) * nx + i] {
                    count -= 1;
                }
                if j >= mj {
                    near[(j - mj) * nx + i] = count > 0;
                }
            }
        }
        near
    }
}

/// What the field says over one cell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reading {
    /// Water surface, m.
    pub eta: f64,
    /// Depth over the bed, η − ground, m (> 0).
    pub h: f64,
    /// Volume-weighted mean horizontal velocity, m/s.
    pub u: f64,
    /// Its y component, m/s (0 in 2-D).
    pub v: f64,
}

/// The surface over cell `k` from the column sums `sums` on `grid`; `top` the solid top per
/// cell (m, finite), `ground` the bed the depth is measured from (m, finite), `unit` the depth
/// of one particle in a cell (m). `None`: dry (no fluid in any open cell around it, or a
/// surface at or below the bed).
pub fn read(
    grid: &HazardGrid,
    st: &Stencil,
    k: usize,
    sums: &ColumnSums,
    top: &[f64],
    ground: &[f64],
    unit: f64,
) -> Option<Reading> {
    let (i, j) = ((k % grid.nx) as i64, (k / grid.nx) as i64);
    let dry = sums.v[3 * k] == 0.0;
    let own = top[k] + sums.v[3 * k] * unit;
    let (mut sw, mut se, mut sn, mut su, mut sv) = (0.0, 0.0, 0.0, 0.0, 0.0);
    // Weight of the open cells holding fluid; whether one lies lower than c's surface.
    let (mut wet_w, mut below) = (0.0, false);
    for &(di, dj, w) in &st.taps {
        let (a, b) = (i + di, j + dj);
        if a < 0 || b < 0 || a >= grid.nx as i64 || b >= grid.ny as i64 {
            continue;
        }
        let c = b as usize * grid.nx + a as usize;
        if top[c] > own {
            continue;
        }
        below |= top[c] < own;
        let n = sums.v[3 * c];
        if n > 0.0 {
            wet_w += w;
        }
        sw += w;
        se += w * (top[c] + n * unit);
        sn += w * n;
        su += w * sums.v[3 * c + 1];
        sv += w * sums.v[3 * c + 2];
    }
    // A dry cell on level ground beyond the flow's edge stays dry; one below a neighbour's
    // surface (open cells lower than it) is read.
    if sn <= 0.0 || (dry && wet_w < 0.5 * sw && !below) {
        return None;
    }
    let eta = se / sw;
    let h = eta - ground[k];
    (h > 0.0).then_some(Reading {
        eta,
        h,
        u: su / sn,
        v: sv / sn,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sph::kernel::KernelKind;

    /// W̄ integrates to 1 over the plan (3-D: 2π ∫ W̄ r dr; 2-D: ∫ W̄ dx) and one layer of
    /// Wendland C2 particles at h = 1.5 d has a colour of 1/2 at its centre (the module's
    /// argument against a threshold).
    #[test]
    fn the_projected_kernel_is_normalised_and_one_layer_peaks_at_one_half() {
        for (kind, dim, hd) in [
            (KernelKind::WendlandC2, 3, 1.5),
            (KernelKind::CubicSpline, 2, 1.2),
        ] {
            let k = Kernel::new(kind, hd, dim);
            let n = 2000;
            let dr = k.support() / n as f64;
            let total: f64 = (0..n)
                .map(|m| {
                    let r = (m as f64 + 0.5) * dr;
                    let w = projected(&k, r);
                    if dim == 3 {
                        2.0 * std::f64::consts::PI * r * w * dr
                    } else {
                        2.0 * w * dr
                    }
                })
                .sum();
            assert!((total - 1.0).abs() < 1e-4, "{kind:?}: ∫W̄ = {total}");
        }
        // One layer (spacing 1, h = 1.5): C(0) = Σ over the plane lattice of W(r).
        let k = Kernel::new(KernelKind::WendlandC2, 1.5, 3);
        let c: f64 = (-4..=4)
            .flat_map(|a| (-4..=4).map(move |b| ((a * a + b * b) as f64).sqrt()))
            .map(|r| k.w(r))
            .sum();
        assert!((c - 0.5).abs() < 0.01, "one layer's colour {c}");
    }

    /// An `nx` × `ny` grid of 1 m cells from the origin and the stencil of Wendland C2 at
    /// h = 1.5 m on it (support 3 cells).
    fn unit_grid(nx: usize, ny: usize) -> (HazardGrid, Stencil) {
        let g = HazardGrid {
            x0: 0.0,
            y0: 0.0,
            cell: 1.0,
            nx,
            ny,
        };
        let k = Kernel::new(KernelKind::WendlandC2, 1.5, 3);
        (g, Stencil::new(&k, 1.0, 3))
    }

    /// A flat pond 3 particles deep against a wall (cells to the right are solid up to 10 m):
    /// every wet cell reads the pond's surface exactly, the wall does not drain it; a pond
    /// with a half-filled edge reads a surface between its neighbours'.
    #[test]
    fn surface_is_exact_in_still_water_and_walls_do_not_drain_it() {
        let (g, st) = unit_grid(8, 8);
        let mut top = vec![0.0; 64];
        let mut sums = ColumnSums::zeros(64);
        for c in 0..64 {
            if c % 8 >= 6 {
                top[c] = 10.0;
            } else {
                for _ in 0..3 {
                    sums.add(c, 0.5, 0.0);
                }
            }
        }
        let ground = top.clone();
        for c in 0..64 {
            let r = read(&g, &st, c, &sums, &top, &ground, 1.0);
            if c % 8 >= 6 {
                assert_eq!(r, None, "the wall cell {c} reads wet");
            } else {
                let r = r.unwrap();
                assert!((r.eta - 3.0).abs() < 1e-12 && (r.u - 0.5).abs() < 1e-12);
            }
        }
        // One column emptied: it reads between its neighbours' 3 m and none (more than half
        // its weight is wet); a dry cell beyond the edge of a sheet on level ground stays dry.
        sums.v[3 * 27] = 0.0;
        let r = read(&g, &st, 27, &sums, &top, &ground, 1.0).unwrap();
        assert!(r.h > 1.5 && r.h < 3.0, "{r:?}");
        let mut sheet = ColumnSums::zeros(64);
        for c in (0..64).filter(|c| c % 8 < 3) {
            sheet.add(c, 0.0, 0.0);
        }
        let flat = vec![0.0; 64];
        assert!(read(&g, &st, 8 * 4 + 2, &sheet, &flat, &flat, 1.0).is_some());
        assert_eq!(read(&g, &st, 8 * 4 + 3, &sheet, &flat, &flat, 1.0), None);
    }

    /// `near_fluid` flags exactly the cells with a wet cell in their taps' box (checked one
    /// cell at a time), and `read` finds no fluid wherever it is false: two puddles, one at a
    /// corner, on a 12 × 9 grid whose cells are a third of the support.
    #[test]
    fn cells_beyond_the_stencil_of_all_fluid_read_dry() {
        let (g, st) = unit_grid(12, 9);
        let mut sums = ColumnSums::zeros(g.len());
        for c in [0, 5 * 12 + 7] {
            sums.add(c, 1.0, 0.0);
        }
        let flat = vec![0.0; g.len()];
        let near = st.near_fluid(&g, &sums);
        let m = st
            .taps
            .iter()
            .map(|t| t.0.abs().max(t.1.abs()))
            .max()
            .unwrap();
        assert_eq!(m, 2, "taps reach 2 cells at a support of 3");
        for c in 0..g.len() {
            let (i, j) = ((c % 12) as i64, (c / 12) as i64);
            let any = (0..g.len()).any(|w| {
                let (a, b) = ((w % 12) as i64, (w / 12) as i64);
                sums.v[3 * w] > 0.0 && (a - i).abs() <= m && (b - j).abs() <= m
            });
            assert_eq!(near[c], any, "cell ({i}, {j})");
            if !near[c] {
                assert_eq!(read(&g, &st, c, &sums, &flat, &flat, 1.0), None);
            }
        }
        assert_eq!(near.iter().filter(|&&x| x).count(), 9 + 25);
    }
}
