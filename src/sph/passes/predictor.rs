//! The viscous predictor (docs/numerics.md "One EISPH step", 2): u* = u + Δt (ν⟨∇²u⟩ + g), with
//! the Laplacian of Morris, Fox & Zhu (1997, eq. 30) from [`crate::sph::kernel::Kernel::pair`].

use crate::math::{add_scaled, sub};
use crate::neighbour::CellGrid;
use crate::particles::ParticleSet;
use crate::sph::core::{SphCore, PASS_CHUNK};
use crate::sph::pair_block::{PairKernel, Pairs};
use crate::sph::params::EddyViscosity;
use rayon::prelude::*;

impl<const D: usize> SphCore<D> {
    /// Viscous predictor (step 2): u* = u + Δt (ν⟨∇²u⟩ + g) for fluid, u* = u_w for solids.
    pub fn predict(&mut self, ps: &ParticleSet<D>, grid: &CellGrid<D>, dt: f64) {
        let (pos, vel, kind) = (&ps.pos, &ps.vel, &ps.kind);
        let (k, nu, g) = (self.kernel, self.params.viscosity, self.gvec);
        let nu_t = &self.nu_t;
        let turbulent = self.params.eddy_viscosity != EddyViscosity::None;
        let vol = self.mass / self.params.rho0;
        let eta2 = (self.params.eta_over_h * k.h).powi(2);
        let pk = PairKernel::laplacian(k, -2.0 * vol, eta2);
        let ghost = &self.ghost;
        self.increment
            .par_iter_mut()
            .enumerate()
            .with_max_len(PASS_CHUNK)
            .for_each_init(Pairs::new, |buf, (i, us)| {
                if kind[i].is_solid() || ghost.get(i).copied().unwrap_or(false) {
                    *us = [0.0; D];
                    return;
                }
                let mut lap = [0.0; D];
                if nu > 0.0 || turbulent {
                    let mut blocks = buf.of(grid, pos, i, &pk);
                    while let Some(b) = blocks.next_block() {
                        for s in 0..b.len() {
                            if b.r2[s] > 0.0 {
                                let j = b.j[s] as usize;
                                // Pair viscosity: ν + mean ν_t (the fluid's own ν_t at walls).
                                let nt = if kind[j].is_solid() {
                                    nu_t[i] as f64
                                } else {
                                    0.5 * (nu_t[i] as f64 + nu_t[j] as f64)
                                };
                                let a = b.lap[s] * (nu + nt);
                                let du = sub(&vel[j], &vel[i]);
                                add_scaled(&mut lap, a, &du);
                            }
                        }
                    }
                }
                let mut f = g;
                add_scaled(&mut f, 1.0, &lap);
                for k in 0..D {
                    us[k] = (dt * f[k]) as f32;
                }
            });
    }
}
