//! Inflow boundary: a buffer of particles between the tank's −x wall and the inflow plane,
//! filled on the lattice up to the water level η and moving with the prescribed velocity u.
//! Buffer particles are solids for the numerics (velocity prescribed, pressure by the Neumann
//! extrapolation, which is hydrostatic in still water); one that crosses the plane becomes
//! fluid and is counted as inflow, and a new lattice column enters at the wall each time the
//! buffer has moved one spacing.

use super::Simulation;
use crate::math::Vector;
use crate::particles::{ParticleKind, ParticleSet};
use crate::scene::Scene;

/// The inflow buffer of a scene.
#[derive(Clone, Debug)]
pub struct Inflow<const D: usize> {
    /// Inflow plane x, m.
    plane: f64,
    /// Water level in the buffer, m.
    eta: f64,
    /// Prescribed velocity along +x, m/s.
    u: f64,
    /// Lattice of a new column: its points at x = 0 (shifted to the wall on entry).
    column: Vec<Vector<D>>,
    /// x of the wall-side column centre at rest, m.
    x_first: f64,
    /// Buffer particles by id.
    by_id: Vec<bool>,
    /// Displacement since the last column entered, m.
    fed: f64,
    /// Next free particle id.
    next_id: u32,
    /// Buffer particles turned fluid so far (all ranks).
    pub entered: u64,
    spacing: f64,
    rho0: f64,
    g: f64,
}

impl<const D: usize> Inflow<D> {
    /// Builds the buffer of `scene` and appends its particles to `ps` (ids after the last).
    pub fn build(scene: &Scene, ps: &mut ParticleSet<D>) -> Option<Self> {
        let spec = scene.inflow.as_ref()?;
        let d = scene.spacing;
        let (lo, hi) = (scene.tank.lo, scene.tank.hi);
        let mut column = Vec::new();
        let ny = if D == 3 {
            ((hi[1] - lo[1]) / d + 1e-6).floor() as usize
        } else {
            1
        };
        let nz = ((spec.eta - lo[2]) / d + 1e-6).floor().max(0.0) as usize;
        for j in 0..ny {
            for k in 0..nz {
                let mut x = [0.0; D];
                if D == 3 {
                    x[1] = lo[1] + (j as f64 + 0.5) * d;
                }
                x[D - 1] = lo[2] + (k as f64 + 0.5) * d;
                column.push(x);
            }
        }
        let mut me = Self {
            plane: spec.x,
            eta: spec.eta,
            u: spec.u,
            column,
            x_first: lo[0] + 0.5 * d,
            by_id: Vec::new(),
            fed: 0.0,
            next_id: ps.id.iter().map(|&i| i + 1).max().unwrap_or(0),
            entered: 0,
            spacing: d,
            rho0: scene.scheme.rho0,
            g: scene.scheme.gravity,
        };
        let ncol = ((spec.x - lo[0]) / d + 1e-6).floor() as usize;
        for c in 0..ncol {
            me.push_column(ps, me.x_first + c as f64 * d, |_| true);
        }
        Some(me)
    }

    /// Appends one lattice column at x (m), the points `keep` accepts.
    fn push_column(
        &mut self,
        ps: &mut ParticleSet<D>,
        x: f64,
        keep: impl Fn(&Vector<D>) -> bool,
    ) -> usize {
        let mut n = 0;
        for q in &self.column {
            let mut p = *q;
            p[0] = x;
            let id = self.next_id;
            self.next_id += 1;
            if keep(&p) {
                let pr = self.rho0 * self.g * (self.eta - p[D - 1]);
                ps.pos.push(p);
                let mut v = [0.0; D];
                v[0] = self.u;
                ps.vel.push(v);
                ps.p.push(pr.max(0.0));
                ps.rho.push(self.rho0);
                ps.kind.push(ParticleKind::Dummy);
                ps.id.push(id);
                n += 1;
            }
            if self.by_id.len() <= id as usize {
                self.by_id.resize(id as usize + 1, false);
            }
            self.by_id[id as usize] = true;
        }
        n
    }

    /// True for a particle still in the buffer. A rank that held no copy of a particle when it
    /// crossed the plane keeps its id marked, so the kind decides too.
    #[inline]
    fn is_buffer(&self, id: u32, kind: ParticleKind) -> bool {
        kind != ParticleKind::Fluid && self.by_id.get(id as usize).copied().unwrap_or(false)
    }

    /// Before a step: the buffer particles carry the prescribed velocity.
    pub fn before_step(&self, ps: &mut ParticleSet<D>) {
        for i in 0..ps.len() {
            if self.is_buffer(ps.id[i], ps.kind[i]) {
                ps.vel[i] = [0.0; D];
                ps.vel[i][0] = self.u;
            }
        }
    }
}

impl<const D: usize> Simulation<D> {
    /// After a step of `dt` (s): moves the buffer, turns the particles past the plane into
    /// fluid (counted over ranks), and lets a new column in at the wall per spacing moved.
    pub(super) fn inflow_after_step(&mut self, dt: f64) {
        let Some(mut inf) = self.inflow.take() else {
            return;
        };
        let dx = inf.u * dt;
        let mut entered = 0u64;
        for i in 0..self.ps.len() {
            let id = self.ps.id[i];
            if !inf.is_buffer(id, self.ps.kind[i]) {
                continue;
            }
            self.ps.pos[i][0] += dx;
            if self.ps.pos[i][0] > inf.plane {
                self.ps.kind[i] = ParticleKind::Fluid;
                inf.by_id[id as usize] = false;
                entered += u64::from(self.owns(i));
            }
        }
        let mut n = [entered];
        if let Some(d) = &self.dist {
            d.comm().sum_u64(&mut n);
        }
        inf.entered += n[0];
        inf.fed += dx;
        while inf.fed >= inf.spacing {
            inf.fed -= inf.spacing;
            // Each rank keeps the points of the new column it owns.
            let x = inf.x_first + inf.fed;
            let before = self.ps.len();
            let added = match &mut self.dist {
                Some(d) => {
                    let n = inf.push_column(&mut self.ps, x, |p| d.owns_point(p));
                    d.adopt(n);
                    n
                }
                None => inf.push_column(&mut self.ps, x, |_| true),
            };
            debug_assert_eq!(self.ps.len(), before + added);
        }
        self.inflow = Some(inf);
    }

    /// Fluid particles that came in through the inflow so far (all ranks).
    pub fn inflow_count(&self) -> u64 {
        self.inflow.as_ref().map_or(0, |i| i.entered)
    }
}
