//! The bed friction's and the volume sources' step on the simulation (after each step; their
//! state and numerics live in [`crate::forcing::friction`] and [`crate::forcing::source`]).
//! In a decomposed run the column sums and the sources' tops are combined over ranks by exact
//! reductions (integer sums, maxima), so every rank takes the same factors and places the
//! same particles, and the run stays the serial run bit for bit.

use super::Simulation;

impl<const D: usize> Simulation<D> {
    /// Manning friction on the fluid resting on a bed, for a step of `dt` (s).
    pub(super) fn bed_friction(&mut self, dt: f64) {
        let Some(f) = self.forcing.friction.take() else {
            return;
        };
        let owns = |i: usize| self.owns(i);
        let mut w = f
            .fluid_window(&self.ps, owns)
            .unwrap_or([f64::NEG_INFINITY; 4]);
        if let Some(d) = &self.dist {
            d.comm().max_f64(&mut w);
        }
        if w[1] >= 0.0 {
            let mut s = f.sums(w);
            f.add_fluid(&mut s, &self.ps, |i| self.owns(i));
            if let Some(d) = &self.dist {
                d.comm().sum_u64(&mut s.count);
                let mut mom: Vec<u64> = s.mom.iter().flatten().copied().collect();
                d.comm().sum_u64(&mut mom);
                for (k, m) in mom.chunks_exact(2).enumerate() {
                    s.mom[k] = [m[0], m[1]];
                }
                d.comm().max_f64(&mut s.neg_low);
            }
            f.add_bed(&mut s, &self.ps);
            if let Some(d) = &self.dist {
                d.comm().max_f64(&mut s.bed);
            }
            let factors = f.factors(&s, dt);
            f.apply(&s, &factors, &mut self.ps);
        }
        self.forcing.friction = Some(f);
    }

    /// The volume sources after a step of `dt` (s) that ended at `self.time + dt`.
    pub(super) fn source_after_step(&mut self, dt: f64) {
        let Some(mut src) = self.forcing.sources.take() else {
            return;
        };
        // Most steps place nothing (at 2 m, 19.7 m³/s is a particle every ~90 steps): the
        // tops and the reductions only for one that does.
        if src.owe(self.time + dt, dt) {
            let mut tops = src.tops(&self.ps, |i| self.owns(i));
            if let Some(d) = &self.dist {
                d.comm().max_f64(&mut tops);
            }
            let appended = match &self.dist {
                Some(dd) => src.place(tops, &mut self.ps, |p| dd.owns_point(p)).1,
                None => src.place(tops, &mut self.ps, |_| true).1,
            };
            if let Some(dd) = self.dist.as_mut() {
                dd.adopt(appended);
            }
        }
        self.forcing.sources = Some(src);
    }
}
