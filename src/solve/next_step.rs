//! The next step's length and Jacobi sweeps: the Δt limits (docs/numerics.md "Time step limits")
//! with the depth law's plan (docs/decisions.md "Step limit by depth").

use super::Simulation;
use crate::sph::timestep::{Dt, DtInputs, DtLimit, GravityLaw, LAW_GROWTH};

impl<const D: usize> Simulation<D> {
    /// Largest eddy viscosity of the last density pass, m²/s (over all ranks).
    pub fn nu_t_max(&self) -> f64 {
        use rayon::prelude::*;
        let m = self
            .scheme
            .core()
            .nu_t
            .par_iter()
            .map(|&v| v as f64)
            .reduce(|| 0.0, f64::max);
        self.max_all(m)
    }

    /// The next step from the Δt limits, capped at `cap` (s).
    pub fn next_dt(&self, cap: f64) -> Dt {
        self.next_step(cap).0
    }

    /// The next step from the Δt limits, capped at `cap` (s), and its Jacobi sweeps (the
    /// depth law's plan, docs/decisions.md "Step limit by depth").
    pub fn next_step(&self, cap: f64) -> (Dt, usize) {
        let core = self.scheme.core();
        let params = &core.params;
        let adapt_sweeps = self.scheme.kind() == crate::sph::scheme::SchemeKind::Eisph;
        let x = DtInputs {
            h: core.kernel.h,
            spacing: core.spacing,
            viscosity: params.viscosity + self.nu_t_max(),
            gravity: params.gravity,
            diag: core.lattice_diag,
            u_max: self.report.u_max,
            a_max: self.report.a_max,
            depth_layers: self.depth_layers(),
            sweeps: params.sweeps,
            adapt_sweeps,
        };
        let sweeps = params
            .dt
            .plan_at(x.depth_layers, x.sweeps, adapt_sweeps)
            .sweeps;
        let mut dt = self.scheme.max_dt(&x);
        dt.value *= params.dt.factor * self.dt_scale;
        // Under the depth law a step grows by at most LAW_GROWTH over the one before
        // (`sph/timestep.rs`): the law's bands jump by up to 100× in G.
        if params.dt.gravity_law == GravityLaw::Depth {
            if let Some(last) = self.last_dt {
                let most = LAW_GROWTH * last.value;
                if dt.value > most {
                    dt = Dt {
                        value: most,
                        limited_by: DtLimit::Growth,
                    };
                }
            }
        }
        let dt = if cap < dt.value {
            Dt {
                value: cap,
                limited_by: DtLimit::Output,
            }
        } else if !cap.is_finite() {
            dt
        } else {
            // Spread the approach to an output time over equal steps instead of ending on a
            // sliver: n = ⌈cap/Δt⌉ steps of cap/n ≤ Δt, still bound by the physical limit.
            let n = (cap / dt.value).ceil();
            Dt {
                value: cap / n,
                limited_by: dt.limited_by,
            }
        };
        (dt, sweeps)
    }
}
