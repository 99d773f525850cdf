//! Manning bed friction (docs/decisions.md "Bed friction"). The plan is cut into bins of one
//! spacing (x in 2-D, x–y in 3-D). Each step, the owned fluid of every bin is summed: count,
//! momentum, lowest particle. A bin's depth and depth-averaged velocity are taken over the
//! bins within the kernel's support, with Wendland C2 weights:
//! h = d Σ w N / Σ w, U = Σ w M / Σ w N.
//! Where the lowest fluid particle of a bin rests on a solid (the highest solid below it is
//! within 2 d), the bed stress τ_b = ρ g n² |U| U / h^(1/3) of the column acts on its fluid.
//! It is shared by volume: a = −g n² |U| u / h^(4/3). It is applied semi-implicitly,
//! u_h ← u_h / (1 + Δt g n² |U| / h^(4/3)), which is stable at any Δt.
//! The sums are integers (momentum in fixed point), so their rank and thread order does not
//! change a bit.

use crate::math::Vector;
use crate::particles::{ParticleKind, ParticleSet};
use crate::scene::Scene;
use geo::Contains;

/// Fixed-point unit of a momentum sum, 1/(m/s): 2^32 (2.3e-10 m/s resolution).
const FIX: f64 = 4_294_967_296.0;

/// Bed contact: the lowest fluid particle of a bin at most this many spacings above the
/// highest solid below it.
const CONTACT: f64 = 2.0;

/// Smallest depth in the friction law, in spacings: a bin with a sliver of water is damped
/// as one a tenth of a particle deep.
const MIN_DEPTH: f64 = 0.1;

/// The friction of a scene: the bins and their n.
#[derive(Clone, Debug)]
pub struct Friction<const D: usize> {
    /// Plan origin of bin (0, 0), m.
    x0: [f64; 2],
    /// Bin size (the spacing d), m.
    d: f64,
    /// Bins along x and y (1 in 2-D).
    nx: usize,
    ny: usize,
    /// g n² per bin, m^(1/3) (g in m/s², n in s/m^(1/3)).
    gn2: Vec<f64>,
    /// Stencil: bin offsets and their normalised weights (Σ = 1).
    stencil: Vec<([i64; 2], f64)>,
}

/// One step's sums over a window of bins (all ranks' once summed).
#[derive(Clone, Debug, Default)]
pub struct ColumnSums {
    /// First bin (ix, iy) of the window and its size.
    pub lo: [usize; 2],
    /// Window size (bins).
    pub n: [usize; 2],
    /// Owned fluid particles per bin.
    pub count: Vec<u64>,
    /// Σ u_x, Σ u_y of the owned fluid per bin, fixed point (two's complement in u64, so the
    /// sum over ranks is a plain wrapping u64 sum).
    pub mom: Vec<[u64; 2]>,
    /// −(lowest fluid z) per bin (−∞: no fluid), so that a max over ranks gives the lowest.
    pub neg_low: Vec<f64>,
    /// Highest solid z below the bin's lowest fluid (−∞: none).
    pub bed: Vec<f64>,
}

impl<const D: usize> Friction<D> {
    /// The friction of `scene`, if it has a `[friction]` section.
    pub fn build(scene: &Scene) -> Option<Self> {
        let spec = scene.friction.as_ref()?;
        let d = scene.spacing;
        let (lo, hi) = (scene.tank.lo, scene.tank.hi);
        let count = |k: usize| ((hi[k] - lo[k]) / d).ceil().max(1.0) as usize + 2;
        let (nx, ny) = (count(0), if D == 3 { count(1) } else { 1 });
        let x0 = [lo[0] - d, if D == 3 { lo[1] - d } else { 0.0 }];
        let g = scene.scheme.gravity;
        for r in spec.region.iter().filter(|r| r.loaded.is_none()) {
            // The io layer reads the polygons with the terrain (`load_scene_terrain`); a scene
            // built in code without them keeps the default n there.
            tracing::warn!(path = %r.path.display(), "friction region not loaded: n = {} there", spec.n);
        }
        let mut gn2 = Vec::with_capacity(nx * ny);
        for j in 0..ny {
            for i in 0..nx {
                let c = geo::Point::new(x0[0] + (i as f64 + 0.5) * d, x0[1] + (j as f64 + 0.5) * d);
                let n = spec
                    .region
                    .iter()
                    .find(|r| r.loaded.as_ref().is_some_and(|p| p.contains(&c)))
                    .map_or(spec.n, |r| r.n);
                gn2.push(g * n * n);
            }
        }
        // Wendland C2 in the plan over the kernel's support (radius 2h, h/d from the scheme).
        let radius = 2.0 * scene.scheme.h_over_d(D);
        let reach = radius.floor() as i64;
        let mut stencil = Vec::new();
        let yr = if D == 3 { reach } else { 0 };
        for dj in -yr..=yr {
            for di in -reach..=reach {
                let q = ((di * di + dj * dj) as f64).sqrt() / radius;
                if q < 1.0 {
                    stencil.push(([di, dj], (1.0 - q).powi(4) * (1.0 + 4.0 * q)));
                }
            }
        }
        let sum: f64 = stencil.iter().map(|s| s.1).sum();
        for s in &mut stencil {
            s.1 /= sum;
        }
        Some(Self {
            x0,
            d,
            nx,
            ny,
            gn2,
            stencil,
        })
    }

    /// The bin (ix, iy) of a point, clamped to the grid.
    fn bin(&self, x: &Vector<D>) -> [usize; 2] {
        let b =
            |v: f64, o: f64, n: usize| (((v - o) / self.d).floor().max(0.0) as usize).min(n - 1);
        let iy = if D == 3 {
            b(x[1], self.x0[1], self.ny)
        } else {
            0
        };
        [b(x[0], self.x0[0], self.nx), iy]
    }

    /// The bins (lo, hi inclusive) of the owned fluid, or `None` without any.
    pub fn fluid_window(
        &self,
        ps: &ParticleSet<D>,
        owns: impl Fn(usize) -> bool,
    ) -> Option<[f64; 4]> {
        let mut w = [f64::NEG_INFINITY; 4];
        for i in (0..ps.len()).filter(|&i| ps.kind[i] == ParticleKind::Fluid && owns(i)) {
            let [ix, iy] = self.bin(&ps.pos[i]);
            w[0] = w[0].max(-(ix as f64));
            w[1] = w[1].max(ix as f64);
            w[2] = w[2].max(-(iy as f64));
            w[3] = w[3].max(iy as f64);
        }
        (w[1] >= 0.0).then_some(w)
    }

    /// Empty sums over the window `w` (from [`Self::fluid_window`], maxed over ranks) widened
    /// by the stencil.
    pub fn sums(&self, w: [f64; 4]) -> ColumnSums {
        let reach = self.stencil.iter().map(|s| s.0[0]).max().unwrap_or(0) as usize;
        let yreach = if D == 3 { reach } else { 0 };
        let lo = [(-w[0]) as usize, (-w[2]) as usize];
        let lo = [lo[0].saturating_sub(reach), lo[1].saturating_sub(yreach)];
        let hi = [
            (w[1] as usize + reach).min(self.nx - 1),
            (w[3] as usize + yreach).min(self.ny - 1),
        ];
        let n = [hi[0] + 1 - lo[0], hi[1] + 1 - lo[1]];
        let len = n[0] * n[1];
        ColumnSums {
            lo,
            n,
            count: vec![0; len],
            mom: vec![[0; 2]; len],
            neg_low: vec![f64::NEG_INFINITY; len],
            bed: vec![f64::NEG_INFINITY; len],
        }
    }

    fn slot(&self, s: &ColumnSums, x: &Vector<D>) -> Option<usize> {
        let [ix, iy] = self.bin(x);
        let (i, j) = (ix.checked_sub(s.lo[0])?, iy.checked_sub(s.lo[1])?);
        (i < s.n[0] && j < s.n[1]).then_some(j * s.n[0] + i)
    }

    /// Adds the owned fluid to the sums (count, momentum, lowest z).
    pub fn add_fluid(&self, s: &mut ColumnSums, ps: &ParticleSet<D>, owns: impl Fn(usize) -> bool) {
        for i in (0..ps.len()).filter(|&i| ps.kind[i] == ParticleKind::Fluid && owns(i)) {
            let Some(k) = self.slot(s, &ps.pos[i]) else {
                continue;
            };
            s.count[k] += 1;
            let u = ps.vel[i];
            let uy = if D == 3 { u[1] } else { 0.0 };
            s.mom[k][0] = s.mom[k][0].wrapping_add(((u[0] * FIX).round() as i64) as u64);
            s.mom[k][1] = s.mom[k][1].wrapping_add(((uy * FIX).round() as i64) as u64);
            s.neg_low[k] = s.neg_low[k].max(-ps.pos[i][D - 1]);
        }
    }

    /// Adds the solids below each bin's lowest fluid (after the lowest is summed over ranks).
    pub fn add_bed(&self, s: &mut ColumnSums, ps: &ParticleSet<D>) {
        for i in (0..ps.len()).filter(|&i| ps.kind[i].is_solid()) {
            let Some(k) = self.slot(s, &ps.pos[i]) else {
                continue;
            };
            let z = ps.pos[i][D - 1];
            if z < -s.neg_low[k] {
                s.bed[k] = s.bed[k].max(z);
            }
        }
    }

    /// The semi-implicit factor 1 / (1 + Δt g n² |U| / h^(4/3)) of each bin of the summed
    /// window for a step of `dt` (s); 1 where the bin's fluid does not rest on a bed.
    pub fn factors(&self, s: &ColumnSums, dt: f64) -> Vec<f64> {
        let d = self.d;
        let (nx, ny) = (s.n[0] as i64, s.n[1] as i64);
        let mut out = vec![1.0; s.count.len()];
        for j in 0..ny {
            for i in 0..nx {
                let k = (j * nx + i) as usize;
                let touches = s.count[k] > 0 && -s.neg_low[k] - s.bed[k] <= CONTACT * d;
                if !touches {
                    continue;
                }
                let (mut n, mut m) = (0.0, [0.0; 2]);
                for ([di, dj], w) in &self.stencil {
                    let (a, b) = (i + di, j + dj);
                    if a < 0 || b < 0 || a >= nx || b >= ny {
                        continue;
                    }
                    let q = (b * nx + a) as usize;
                    n += w * s.count[q] as f64;
                    m[0] += w * (s.mom[q][0] as i64) as f64 / FIX;
                    m[1] += w * (s.mom[q][1] as i64) as f64 / FIX;
                }
                let h = (n * d).max(MIN_DEPTH * d);
                let speed = (m[0] * m[0] + m[1] * m[1]).sqrt() / n.max(f64::MIN_POSITIVE);
                let gn2 = self.gn2[(s.lo[1] + j as usize) * self.nx + s.lo[0] + i as usize];
                out[k] = 1.0 / (1.0 + dt * gn2 * speed / h.powf(4.0 / 3.0));
            }
        }
        out
    }

    /// Applies the factors to the horizontal velocity of every fluid particle in the window.
    pub fn apply(&self, s: &ColumnSums, f: &[f64], ps: &mut ParticleSet<D>) {
        for i in (0..ps.len()).filter(|&i| ps.kind[i] == ParticleKind::Fluid) {
            if let Some(k) = self.slot(s, &ps.pos[i]) {
                for c in 0..D - 1 {
                    ps.vel[i][c] *= f[k];
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{FrictionRegion, FrictionSpec};

    /// A 2-D channel floor (x 0..4 m, d = 0.1) under `layers` of fluid over x ∈ [1, 3) moving
    /// at `u`, with an optional blob of 4 particles 1 m above the floor at x ≈ 3.5.
    fn sheet(layers: usize, u: f64, blob: bool) -> ParticleSet<2> {
        let d = 0.1;
        let mut ps = ParticleSet::default();
        for i in 0..40 {
            ps.push(
                [(i as f64 + 0.5) * d, -0.5 * d],
                ParticleKind::Wall,
                1000.0,
                0.0,
            );
        }
        for k in 0..layers {
            for i in 10..30 {
                ps.push(
                    [(i as f64 + 0.5) * d, (k as f64 + 0.5) * d],
                    ParticleKind::Fluid,
                    1000.0,
                    0.0,
                );
                ps.vel.last_mut().unwrap()[0] = u;
            }
        }
        if blob {
            for i in 0..4 {
                ps.push(
                    [3.45 + 0.1 * (i % 2) as f64, 1.0 + 0.1 * (i / 2) as f64],
                    ParticleKind::Fluid,
                    1000.0,
                    0.0,
                );
                ps.vel.last_mut().unwrap()[0] = u;
            }
        }
        ps
    }

    fn friction(n: f64, region: Vec<FrictionRegion>) -> Friction<2> {
        let mut scene = Scene::parse(
            "dim = 2\nspacing = 0.1\nend_time = 1.0\n[tank]\nlo = [0.0, 0.0, 0.0]\n\
             hi = [4.0, 0.0, 1.5]\n[[water]]\nlo = [1.0, 0.0, 0.0]\nhi = [3.0, 0.0, 0.3]\n",
        )
        .unwrap();
        scene.friction = Some(FrictionSpec { n, region });
        Friction::build(&scene).unwrap()
    }

    fn factors(f: &Friction<2>, ps: &ParticleSet<2>, dt: f64) -> (ColumnSums, Vec<f64>) {
        let mut s = f.sums(f.fluid_window(ps, |_| true).unwrap());
        f.add_fluid(&mut s, ps, |_| true);
        f.add_bed(&mut s, ps);
        let k = f.factors(&s, dt);
        (s, k)
    }

    /// Inside a uniform sheet the column reads h = N d and U = u, and the factor is the
    /// semi-implicit Manning law's 1 / (1 + Δt g n² |u| / h^(4/3)).
    #[test]
    fn a_uniform_sheet_takes_the_manning_factor_of_its_depth() {
        let (n, u, dt) = (0.03, 1.5, 0.01);
        let f = friction(n, vec![]);
        let ps = sheet(3, u, false);
        let (s, k) = factors(&f, &ps, dt);
        let mid = f.slot(&s, &[2.0, 0.1]).unwrap();
        let h: f64 = 0.3;
        let expected = 1.0 / (1.0 + dt * 9.81 * n * n * u / h.powf(4.0 / 3.0));
        assert!(
            (k[mid] - expected).abs() < 1e-12,
            "{} vs {expected}",
            k[mid]
        );
        let mut moved = ps.clone();
        f.apply(&s, &k, &mut moved);
        let i = (0..ps.len())
            .find(|&i| ps.kind[i] == ParticleKind::Fluid && (ps.pos[i][0] - 2.05).abs() < 1e-9)
            .unwrap();
        assert!((moved.vel[i][0] - u * expected).abs() < 1e-12);
    }

    /// Water in the air (a blob 1 m over the floor) feels no bed; without n nothing changes.
    #[test]
    fn fluid_off_the_bed_and_a_zero_n_are_left_alone() {
        let f = friction(0.03, vec![]);
        let ps = sheet(2, 1.0, true);
        let (s, k) = factors(&f, &ps, 0.01);
        assert_eq!(k[f.slot(&s, &[3.5, 1.0]).unwrap()], 1.0);
        assert!(k[f.slot(&s, &[2.0, 0.1]).unwrap()] < 1.0);
        let (_, k0) = factors(&friction(0.0, vec![]), &ps, 0.01);
        assert!(k0.iter().all(|&x| x == 1.0));
    }

    /// A region's n holds inside its polygon, the default outside.
    #[test]
    fn a_region_sets_its_own_n() {
        let poly = geo::MultiPolygon(vec![geo::Polygon::new(
            vec![(0.0, -1.0), (2.0, -1.0), (2.0, 1.0), (0.0, 1.0)].into(),
            vec![],
        )]);
        let region = FrictionRegion {
            path: "road.geojson".into(),
            layer: None,
            n: 0.0,
            loaded: Some(std::sync::Arc::new(poly)),
        };
        let f = friction(0.04, vec![region]);
        let ps = sheet(2, 1.0, false);
        let (s, k) = factors(&f, &ps, 0.01);
        assert_eq!(k[f.slot(&s, &[1.55, 0.1]).unwrap()], 1.0);
        assert!(k[f.slot(&s, &[2.55, 0.1]).unwrap()] < 1.0);
    }
}
