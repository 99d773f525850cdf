//! The stabilized explicit incompressible SPH step (spec §3): the shared predictor, the relaxed
//! source, Neumann wall pressures, one (or `sweeps`) explicit Jacobi sweep(s)
//! P_i = (B_i + Σ A_ij P_j^n)/Σ A_ij, then the shared corrector.

use super::boundary::SolidGeometry;
use super::core::{SphCore, StepReport};
use super::halo::HaloSync;
use crate::math::{dot, sub};
use crate::neighbour::CellGrid;
use crate::particles::ParticleSet;
use rayon::prelude::*;

/// EISPH: the shared core plus the source and diagonal of the sweep.
#[derive(Debug)]
pub struct Eisph<const D: usize> {
    /// Shared state.
    pub core: SphCore<D>,
    src: Vec<f64>,
    diag: Vec<f64>,
}

impl<const D: usize> Eisph<D> {
    /// Builds the scheme around a core.
    pub fn new(core: SphCore<D>) -> Self {
        Self {
            core,
            src: Vec::new(),
            diag: Vec::new(),
        }
    }

    /// Bytes of scratch held by the scheme.
    pub fn heap_bytes(&self) -> usize {
        self.core.heap_bytes() + (self.src.capacity() + self.diag.capacity()) * 8
    }

    /// Advances the particles by one step of length `dt` (s). `grid` must be sorted on `ps`.
    pub fn step(
        &mut self,
        ps: &mut ParticleSet<D>,
        grid: &CellGrid<D>,
        geom: &SolidGeometry<D>,
        dt: f64,
        halo: &mut dyn HaloSync<D>,
    ) -> StepReport {
        self.core.prepare(ps, grid);
        self.core.sync_density(ps, halo);
        self.src.resize(ps.len(), 0.0);
        self.diag.resize(ps.len(), 0.0);
        self.core.predict(ps, grid, dt);
        halo.vectors(&mut self.core.u_star);
        for sweep in 0..self.core.params.sweeps {
            self.core.extrapolate_walls(ps, grid);
            halo.scalars(&mut ps.p);
            self.sweep(ps, grid, dt, sweep == 0);
            halo.scalars(&mut ps.p);
        }
        self.core.extrapolate_walls(ps, grid);
        halo.scalars(&mut ps.p);
        let (u_max, a_max) = self.core.correct(ps, grid, dt);
        self.core.finish(ps, geom, u_max, a_max)
    }

    /// Explicit pressure sweep (step 5). On the first sweep the source B_i and D_i are computed
    /// and kept; later sweeps reuse them. Reads P from `ps.p` (walls already extrapolated) and
    /// leaves the new iterate in `ps.p`.
    fn sweep(&mut self, ps: &mut ParticleSet<D>, grid: &CellGrid<D>, dt: f64, first: bool) {
        let (pos, kind, rho, p) = (&ps.pos, &ps.kind, &ps.rho, &ps.p);
        let mut p_new = std::mem::take(&mut self.core.p_tmp);
        let c = &self.core;
        let k = c.kernel;
        let vol = c.mass / c.params.rho0;
        let eta2 = (c.params.eta_over_h * k.h).powi(2);
        let clamp = c.params.clamp_negative;
        let diag_min = c.diag_min();
        let (u_star, flags) = (&c.u_star, &c.flags);
        p_new
            .par_iter_mut()
            .zip(self.src.par_iter_mut())
            .zip(self.diag.par_iter_mut())
            .enumerate()
            .for_each(|(i, ((pn, b), dg))| {
                if kind[i].is_solid() || c.is_ghost(i) {
                    *pn = p[i];
                    return;
                }
                if flags[i] != 0 {
                    *pn = 0.0;
                    return;
                }
                let (mut q, mut dsum, mut div) = (0.0, 0.0, 0.0);
                grid.for_each_neighbour(pos, i, |j, r, r2| {
                    if r2 > 0.0 {
                        let rr = r2.sqrt();
                        let dw = k.dw(rr);
                        let a = -2.0 * vol * rr * dw / (r2 + eta2);
                        q += a * p[j];
                        if first {
                            dsum += a;
                            let du = sub(&u_star[j], &u_star[i]);
                            div += vol * dw / rr * dot(&du, r);
                        }
                    }
                });
                if first {
                    *b = c.source(div, rho[i], dt);
                    *dg = dsum;
                }
                let mut pi = if *dg > diag_min { (*b + q) / *dg } else { 0.0 };
                if clamp && pi < 0.0 {
                    pi = 0.0;
                }
                *pn = pi;
            });
        std::mem::swap(&mut ps.p, &mut p_new);
        self.core.p_tmp = p_new;
    }
}
