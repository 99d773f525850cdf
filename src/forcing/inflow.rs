//! Inflow boundary: a buffer of lattice columns between the tank's −x wall and the inflow
//! plane, filled up to the water level η(t) and moving with the prescribed velocity u(t)
//! (constant, from a time series, or from linear long-wave theory given η only).
//!
//! Buffer particles are solids for the numerics (velocity prescribed, pressure by the Neumann
//! extrapolation, hydrostatic in still water). All columns move together: column a sits at
//! x_first + X(t) + a·d, X = ∫u dt, so every rank places them identically. A column past the
//! plane turns fluid (counted in); when the buffer has moved one spacing away from the wall a
//! new column enters there; when u < 0 the wall column leaves and a new column appears at the
//! plane, and fluid more than d behind the plane leaves the domain (counted out). Rows are
//! added or removed so that the buffer holds round((level − floor) / d) layers.

use crate::math::Vector;
use crate::particles::{ParticleKind, ParticleSet};
use crate::scene::{InflowVelocity, Scene, TimeSeries};
use std::sync::Arc;

/// Column index of a particle that is not in the buffer.
pub(crate) const NONE: i32 = i32::MIN;

/// The inflow buffer of a scene.
#[derive(Clone, Debug)]
pub struct Inflow<const D: usize> {
    /// Inflow plane x, m.
    pub(crate) plane: f64,
    /// Still level, m.
    pub(crate) datum: f64,
    /// Constant velocity part, m/s.
    u0: f64,
    pub(crate) rule: InflowVelocity,
    pub(crate) series: Option<Arc<TimeSeries>>,
    /// Series time at t = 0, s.
    pub(crate) offset: f64,
    /// √(g / h) of linear theory, 1/s.
    pub(crate) linear: f64,
    /// Tank floor z, m.
    pub(crate) floor: f64,
    /// y of the points of a row (one 0 in 2-D), m.
    pub(crate) ys: Vec<f64>,
    /// x of column 0 at rest (half a spacing from the wall), m.
    pub(crate) x_first: f64,
    /// Buffer displacement ∫u dt, m.
    pub(crate) shift: f64,
    /// Columns present: a_min..=a_max.
    pub(crate) a_min: i64,
    pub(crate) a_max: i64,
    /// Rows present.
    pub(crate) rows: usize,
    /// Column of each buffer particle by id (NONE: not in the buffer).
    pub(crate) col: Vec<i32>,
    /// Velocity now, m/s.
    pub(crate) u_now: f64,
    pub(crate) next_id: u32,
    /// Buffer particles turned fluid so far (all ranks).
    pub entered: u64,
    /// Fluid particles that left back through the plane so far (all ranks).
    pub returned: u64,
    pub(crate) spacing: f64,
    rho0: f64,
    pub(crate) g: f64,
}

/// The moving part of a buffer, for checkpoints (the rest follows from the scene).
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct InflowState {
    shift: f64,
    a_min: i64,
    a_max: i64,
    rows: usize,
    col: Vec<i32>,
    u_now: f64,
    next_id: u32,
    entered: u64,
    returned: u64,
}

impl<const D: usize> Inflow<D> {
    /// The moving part, for a checkpoint.
    pub fn state(&self) -> InflowState {
        InflowState {
            shift: self.shift,
            a_min: self.a_min,
            a_max: self.a_max,
            rows: self.rows,
            col: self.col.clone(),
            u_now: self.u_now,
            next_id: self.next_id,
            entered: self.entered,
            returned: self.returned,
        }
    }

    /// Takes the moving part back from a checkpoint.
    pub fn set_state(&mut self, s: InflowState) {
        self.shift = s.shift;
        self.a_min = s.a_min;
        self.a_max = s.a_max;
        self.rows = s.rows;
        self.col = s.col;
        self.u_now = s.u_now;
        self.next_id = s.next_id;
        self.entered = s.entered;
        self.returned = s.returned;
    }

    /// Builds the buffer of `scene` and appends its particles to `ps` (ids after the last).
    pub fn build(scene: &Scene, ps: &mut ParticleSet<D>) -> Option<Self> {
        let spec = scene.inflow.as_ref()?;
        let d = scene.spacing;
        let (lo, hi) = (scene.tank.lo, scene.tank.hi);
        let ny = if D == 3 {
            ((hi[1] - lo[1]) / d + 1e-6).floor() as usize
        } else {
            1
        };
        let g = scene.scheme.gravity;
        // The buffer stands on the highest solid under it (a terrain floor), else the tank's.
        let floor = (0..ps.len())
            .filter(|&i| {
                let p = &ps.pos[i];
                let lateral = D == 2 || (p[1] > lo[1] && p[1] < hi[1]);
                ps.kind[i].is_solid()
                    && lateral
                    && p[0] > lo[0]
                    && p[0] < spec.x
                    && p[D - 1] > lo[2]
            })
            .map(|i| ps.pos[i][D - 1] + 0.5 * d)
            .fold(lo[2], f64::max);
        let depth = (spec.eta - floor).max(d);
        let mut me = Self {
            plane: spec.x,
            datum: spec.eta,
            u0: spec.u,
            rule: spec.velocity_rule(),
            series: spec.loaded.clone(),
            offset: spec.time_offset,
            linear: (g / depth).sqrt(),
            floor,
            ys: (0..ny).map(|j| lo[1] + (j as f64 + 0.5) * d).collect(),
            x_first: lo[0] + 0.5 * d,
            shift: 0.0,
            a_min: 0,
            a_max: -1,
            rows: 0,
            col: Vec::new(),
            u_now: 0.0,
            next_id: ps.id.iter().map(|&i| i + 1).max().unwrap_or(0),
            entered: 0,
            returned: 0,
            spacing: d,
            rho0: scene.scheme.rho0,
            g,
        };
        me.rows = me.target_rows(0.0);
        me.u_now = me.velocity(0.0);
        let ncol = ((spec.x - lo[0]) / d + 1e-6).floor() as i64;
        for a in 0..ncol {
            me.push_points(ps, a, 0..me.rows, |_| true);
        }
        me.a_max = ncol - 1;
        Some(me)
    }

    /// Water level at time t (s), m.
    pub fn level(&self, t: f64) -> f64 {
        self.datum
            + self
                .series
                .as_ref()
                .map_or(0.0, |s| s.at(0, t + self.offset))
    }

    /// Prescribed velocity at time t (s), m/s.
    pub fn velocity(&self, t: f64) -> f64 {
        match self.rule {
            InflowVelocity::Constant => self.u0,
            InflowVelocity::Linear => self.u0 + (self.level(t) - self.datum) * self.linear,
            InflowVelocity::Series => {
                self.u0
                    + self
                        .series
                        .as_ref()
                        .map_or(0.0, |s| s.at(1, t + self.offset))
            }
        }
    }

    pub(crate) fn target_rows(&self, t: f64) -> usize {
        ((self.level(t) - self.floor) / self.spacing)
            .round()
            .max(1.0) as usize
    }

    pub(crate) fn column_x(&self, a: i64) -> f64 {
        self.x_first + self.shift + a as f64 * self.spacing
    }

    /// Appends the points of column `a` in `rows` that `keep` accepts; every point takes an id
    /// (on every rank alike). Returns how many were appended.
    pub(crate) fn push_points(
        &mut self,
        ps: &mut ParticleSet<D>,
        a: i64,
        rows: std::ops::Range<usize>,
        keep: impl Fn(&Vector<D>) -> bool,
    ) -> usize {
        let mut n = 0;
        let x = self.column_x(a);
        let level = self.floor + self.rows.max(rows.end) as f64 * self.spacing;
        for k in rows {
            for j in 0..self.ys.len() {
                let mut p = [0.0; D];
                p[0] = x;
                if D == 3 {
                    p[1] = self.ys[j];
                }
                p[D - 1] = self.floor + (k as f64 + 0.5) * self.spacing;
                let id = self.next_id;
                self.next_id += 1;
                if self.col.len() <= id as usize {
                    self.col.resize(id as usize + 1, NONE);
                }
                self.col[id as usize] = a as i32;
                if keep(&p) {
                    ps.pos.push(p);
                    let mut v = [0.0; D];
                    v[0] = self.u_now;
                    ps.vel.push(v);
                    ps.p.push((self.rho0 * self.g * (level - p[D - 1])).max(0.0));
                    ps.rho.push(self.rho0);
                    ps.kind.push(ParticleKind::Dummy);
                    ps.id.push(id);
                    n += 1;
                }
            }
        }
        n
    }

    /// The buffer column of a particle, if it is in the buffer. A rank that held no copy of
    /// a particle when it crossed the plane keeps its id marked, so the kind decides too.
    #[inline]
    pub(crate) fn column_of(&self, id: u32, kind: ParticleKind) -> Option<i64> {
        match self.col.get(id as usize) {
            Some(&a) if a != NONE && kind != ParticleKind::Fluid => Some(a as i64),
            _ => None,
        }
    }

    /// Before a step: the buffer particles carry the prescribed velocity.
    pub fn before_step(&self, ps: &mut ParticleSet<D>) {
        for i in 0..ps.len() {
            if self.column_of(ps.id[i], ps.kind[i]).is_some() {
                ps.vel[i] = [0.0; D];
                ps.vel[i][0] = self.u_now;
            }
        }
    }
}
