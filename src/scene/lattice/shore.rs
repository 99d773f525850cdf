//! The shore parts of a lab scene's lattice: plane beaches (wall and dummy layers laid on the
//! slope, off the lattice, so that a mild slope is a plane and not a staircase), a terrain floor
//! (the rasterizer's column pass on the tank's lattice) and an initial solitary wave.

use crate::math::Vector;
use crate::particles::ParticleKind;
use crate::scene::{InitialWave, Scene};
use crate::sph::boundary::Solid;
use crate::terrain::{ColumnRow, TerrainSurface};

/// Fluid lattice points closer than this (× d) to a slope's surface are left out: the guard's
/// gap, so that no particle is moved on the first step. (0.4 d, which keeps more of the thin
/// wedge, gave a run-up 28 % lower at depth/6 and 22 % lower at depth/10 on Synolakis' beach:
/// the particles moved by the guard start the run with a kick.)
const SLOPE_CLEARANCE: f64 = 0.5;

/// A plane beach in the x–z plane.
struct Beach {
    toe: f64,
    floor: f64,
    /// Unit tangent up the slope (cos β, sin β) and normal into the fluid (−sin β, cos β).
    t: [f64; 2],
    n: [f64; 2],
}

impl Beach {
    /// Signed distance of (x, z) above the plane, m.
    fn phi(&self, x: f64, z: f64) -> f64 {
        (x - self.toe) * self.n[0] + (z - self.floor) * self.n[1]
    }
}

/// The shore of a scene, for [`super::build_particles`].
pub(super) struct Shore<const D: usize> {
    d: f64,
    layers: usize,
    lo: [f64; 3],
    hi: [f64; 3],
    counts: [usize; 2],
    beaches: Vec<Beach>,
    wave: Option<InitialWave>,
    /// The scene has a terrain floor (its rows come from [`super::rows`]).
    terrain: bool,
    /// Where the columns stand.
    surface: TerrainSurface,
    /// The row of terrain columns the walk is on ([`Self::set_row`]); none off the terrain.
    row: Option<TerrainRow>,
}

/// A row of the terrain's columns as the walk reads it: the column pass's row and, on
/// [`TerrainSurface::Ground`], the water's level over each column (m; the still water, the
/// `[[water]]` blocks over its centre and the initial wave's rise; NEG_INFINITY: dry) and
/// the fluid layers it holds (the diffused layers of the still water, plus the wave's).
struct TerrainRow {
    cols: ColumnRow,
    level: Vec<f64>,
}

impl<const D: usize> Shore<D> {
    pub(super) fn new(scene: &Scene) -> Self {
        let d = scene.spacing;
        let (lo, hi) = (scene.tank.lo, scene.tank.hi);
        let n_of = |k: usize| ((hi[k] - lo[k]) / d + 1e-6).floor() as usize;
        let counts = [n_of(0), if D == 3 { n_of(1) } else { 1 }];
        let beaches = scene
            .slope
            .iter()
            .map(|s| {
                let r = (1.0 + s.cot * s.cot).sqrt();
                let (c, sn) = (s.cot / r, 1.0 / r);
                Beach {
                    toe: s.toe,
                    floor: lo[2],
                    t: [c, sn],
                    n: [-sn, c],
                }
            })
            .collect();
        let spec = scene.terrain.as_ref().filter(|t| t.ground().is_some());
        Self {
            d,
            layers: scene.wall_layers(),
            lo,
            hi,
            counts,
            beaches,
            wave: scene.initial_wave,
            terrain: spec.is_some(),
            surface: spec.map_or(TerrainSurface::Lattice, |t| t.surface),
            row: None,
        }
    }

    /// The walk goes on to a lattice row of the tank: the terrain columns of that row, or
    /// none (a row of the side walls). On the ground, the initial wave's rise adds the
    /// layers whose centres lie under it, as on the tank's floor (the wave over a DEM is
    /// then the same wave as over the floor; at 2 particles deep the diffused rise ran 3 %
    /// faster than the floor's, docs/decisions.md "Terrain at its true height").
    pub(super) fn set_row(&mut self, row: Option<ColumnRow>) {
        self.row = row.map(|mut cols| {
            let mut level = cols.still.clone();
            if self.surface == TerrainSurface::Ground {
                for (i, l) in level.iter_mut().enumerate() {
                    let mut x = [0.0; D];
                    x[0] = self.lo[0] + (i as f64 + 0.5) * self.d;
                    if D == 3 {
                        x[1] = self.lo[1] + (cols.j as f64 + 0.5) * self.d;
                    }
                    let rise = self.rise(&x);
                    if cols.fill[i] > 0 && rise > 0.0 {
                        cols.fill[i] += (rise / self.d).round() as u32;
                    }
                    *l += rise;
                }
            }
            TerrainRow { cols, level }
        });
    }

    /// On [`TerrainSurface::Ground`], for a tank lattice point in a terrain column: `None`
    /// (the caller's lattice rules apply) off the terrain or on the lattice surface, else
    /// `Some` of the fluid particle that the point stands for, if any — shifted with its
    /// column, within the column's layers, inside the still water or a water block (`waters`,
    /// (lo, hi)) — and the water's level over it (m).
    pub(super) fn ground_fluid(
        &self,
        idx: &[i64; D],
        x: &Vector<D>,
        waters: &[(Vector<D>, Vector<D>)],
    ) -> Option<Option<(Vector<D>, f64)>> {
        if self.surface != TerrainSurface::Ground {
            return None;
        }
        let (r, i) = self.column(idx)?;
        let t = &r.cols;
        let m = idx[D - 1] - t.top[i];
        if m < 1 || m > t.fill[i] as i64 {
            return Some(None);
        }
        let mut p = *x;
        p[D - 1] += t.shift[i];
        let z = p[D - 1];
        let wet = t.water[i].is_finite()
            || waters
                .iter()
                .any(|(a, b)| (0..D - 1).all(|k| p[k] > a[k] && p[k] < b[k]) && z > a[D - 1]);
        Some(wet.then_some((p, r.level[i])))
    }

    /// The terrain's columns take the place of the tank floor.
    pub(super) fn replaces_floor(&self) -> bool {
        self.terrain
    }

    /// The current row and the column of a lattice point in it.
    fn column(&self, idx: &[i64; D]) -> Option<(&TerrainRow, usize)> {
        let r = self.row.as_ref()?;
        let (i, j) = (idx[0], if D == 3 { idx[1] } else { 0 });
        let ok = i >= 0 && j == r.cols.j as i64 && (i as usize) < self.counts[0];
        ok.then_some((r, i as usize))
    }

    /// A tank lattice point at or below the terrain surface (its particles come from
    /// [`Self::push_row_solids`]).
    pub(super) fn is_solid(&self, idx: &[i64; D], _x: &Vector<D>) -> bool {
        self.column(idx)
            .is_some_and(|(r, i)| idx[D - 1] <= r.cols.top[i])
    }

    /// The terrain's still-water surface (m) over a tank lattice point in a column that holds
    /// still water at that level (the levels above the column's top up to the last under the
    /// surface, [`crate::terrain::Columns::fluid_range`]); `None` elsewhere. On the ground
    /// [`Self::ground_fluid`] decides every point of a column first.
    pub(super) fn sea_top(&self, idx: &[i64; D]) -> Option<f64> {
        let (r, i) = self.column(idx)?;
        let (w, top) = (r.cols.water[i], r.cols.top[i]);
        if !w.is_finite() || self.surface == TerrainSurface::Ground {
            return None;
        }
        let hi = ((w - self.lo[2]) / self.d - 0.5).ceil() as i64; // first level at or above w
        ((top + 1)..hi.max(top + 1))
            .contains(&idx[D - 1])
            .then_some(w)
    }

    /// Inside the water block (lo, hi) with the wave's rise, and clear of every beach.
    pub(super) fn in_water(&self, lo: &Vector<D>, hi: &Vector<D>, x: &Vector<D>) -> bool {
        let z = x[D - 1];
        (0..D - 1).all(|k| x[k] > lo[k] && x[k] < hi[k])
            && z > lo[D - 1]
            && z < hi[D - 1] + self.rise(x)
            && self
                .beaches
                .iter()
                .all(|b| b.phi(x[0], z) >= SLOPE_CLEARANCE * self.d)
    }

    /// The initial wave's surface elevation above the still level at x, m.
    pub(super) fn rise(&self, x: &Vector<D>) -> f64 {
        self.wave.map_or(0.0, |w| {
            let s = 1.0 / (gamma(&w) * (x[0] - w.crest) / w.depth).cosh();
            w.height * s * s
        })
    }

    /// The initial wave's velocity at x under a still surface at `still` (m), gravity g.
    pub(super) fn velocity(&self, x: &Vector<D>, still: f64, g: f64) -> Vector<D> {
        let mut v = [0.0; D];
        if let Some(w) = self.wave {
            let k = gamma(&w) / w.depth;
            let arg = k * (x[0] - w.crest);
            let s = 1.0 / arg.cosh();
            let eta = w.height * s * s;
            let deta_dx = -2.0 * w.height * s * s * arg.tanh() * k;
            let c = (g / w.depth).sqrt();
            let above_bottom = x[D - 1] - (still - w.depth);
            v[0] = c * eta;
            v[D - 1] = -above_bottom * c * deta_dx;
        }
        v
    }

    /// Appends the beaches' particles.
    pub(super) fn push_beaches(&self, ps: &mut super::sink::Sink<D>, rho0: f64) {
        let d = self.d;
        let ys: Vec<f64> = (0..self.counts[1])
            .map(|j| self.lo[1] + (j as f64 + 0.5) * d)
            .collect();
        for b in &self.beaches {
            let len = ((self.hi[0] - b.toe) / b.t[0]).max(0.0);
            let ns = (len / d).ceil() as usize;
            for &y in &ys {
                for m in 0..ns {
                    let s = (m as f64 + 0.5) * d;
                    for l in 0..self.layers {
                        let off = (l as f64 + 0.5) * d;
                        let x = b.toe + s * b.t[0] - off * b.n[0];
                        let z = b.floor + s * b.t[1] - off * b.n[1];
                        if x <= self.lo[0] || x >= self.hi[0] || z < self.lo[2] || z > self.hi[2] {
                            continue;
                        }
                        let mut p = [0.0; D];
                        p[0] = x;
                        if D == 3 {
                            p[1] = y;
                        }
                        p[D - 1] = z;
                        let kind = if l == 0 {
                            ParticleKind::Wall
                        } else {
                            ParticleKind::Dummy
                        };
                        ps.push(p, kind, rho0, 0.0);
                    }
                }
            }
        }
    }

    /// The solid particles of the current row's terrain columns.
    pub(super) fn row_solids(&self) -> usize {
        self.row.as_ref().map_or(0, |r| {
            let t = &r.cols;
            (0..t.top.len().min(self.counts[0]))
                .map(|i| (t.top[i] - t.low[i] + 1).max(0) as usize)
                .sum()
        })
    }

    /// Appends the solid particles of the current row's terrain columns, column by column
    /// from the west, each from its lowest dummy up to its top wall level. The top level's
    /// centre lies within d below the surface; on the ground the column moves by less than d/2
    /// to put it exactly d/2 below.
    pub(super) fn push_row_solids(&self, ps: &mut super::sink::Sink<D>, rho0: f64) {
        let Some(r) = &self.row else {
            return;
        };
        let (d, t) = (self.d, &r.cols);
        for i in 0..t.top.len().min(self.counts[0]) {
            for k in t.low[i]..=t.top[i] {
                let mut p = [0.0; D];
                p[0] = self.lo[0] + (i as f64 + 0.5) * d;
                p[1] = self.lo[1] + (t.j as f64 + 0.5) * d;
                p[D - 1] = self.lo[2] + (k as f64 + 0.5) * d + t.shift[i];
                let kind = if k >= t.wall_low[i] {
                    ParticleKind::Wall
                } else {
                    ParticleKind::Dummy
                };
                ps.push(p, kind, rho0, 0.0);
            }
        }
    }

    /// The beaches as solids for the non-penetration guard (the terrain has none: its wall
    /// pressure keeps the fluid out).
    pub(super) fn solids(&self) -> Vec<Solid<D>> {
        self.beaches
            .iter()
            .map(|b| {
                let (mut point, mut normal) = ([0.0; D], [0.0; D]);
                point[0] = b.toe;
                point[D - 1] = b.floor;
                normal[0] = b.n[0];
                normal[D - 1] = b.n[1];
                Solid::Plane { point, normal }
            })
            .collect()
    }
}

fn gamma(w: &InitialWave) -> f64 {
    (0.75 * w.height / w.depth).sqrt()
}
