//! Inflow boundary: a buffer of lattice columns between the tank's −x wall and the inflow
//! plane, filled up to the water level η(t) and moving with the prescribed velocity u(t)
//! (constant, from a time series, or from a long-wave relation given η only), each row of the
//! buffer in y (a lane) with its own η(t) and u(t) when the line has stations ([`super::drive`]).
//!
//! Buffer particles are solids for the numerics (velocity prescribed, pressure by the Neumann
//! extrapolation, hydrostatic in still water). The columns of a lane move together: column a
//! sits at x_first + X(t) + a·d, X = ∫u dt, so every rank places them identically. A column past the
//! plane turns fluid (counted in); when the buffer has moved one spacing away from the wall a
//! new column enters there; when u < 0 the wall column leaves and a new column appears at the
//! plane, and fluid more than d behind the plane leaves the domain (counted out). Rows are
//! added or removed so that each lane holds round((level − floor) / d) layers.

use super::drive::Drive;
use crate::math::Vector;
use crate::particles::{ParticleKind, ParticleSet};
use crate::scene::Scene;
use serde::{Deserialize, Serialize};

/// Column index of a particle that is not in the buffer.
pub(crate) const NONE: i32 = i32::MIN;

/// One row of the buffer in y (a lane; the one lane in 2-D): its columns move with its own
/// u(t) and it holds its own level's layers.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct Lane {
    /// Displacement ∫u dt, m.
    pub(crate) shift: f64,
    /// Columns present: a_min..=a_max.
    pub(crate) a_min: i64,
    pub(crate) a_max: i64,
    /// Rows present.
    pub(crate) rows: usize,
    /// Velocity now, m/s.
    pub(crate) u_now: f64,
}

/// The inflow buffer of a scene.
#[derive(Clone, Debug)]
pub struct Inflow<const D: usize> {
    /// Inflow plane x, m.
    pub(crate) plane: f64,
    /// Level and velocity of each lane.
    pub(crate) drive: Drive,
    /// Tank floor z, m.
    pub(crate) floor: f64,
    /// y of the lanes (one 0 in 2-D), m.
    pub(crate) ys: Vec<f64>,
    /// y of the tank's −y wall (lane j spans y0 + j d .. y0 + (j + 1) d), m.
    y0: f64,
    /// x of column 0 at rest (half a spacing from the wall), m.
    pub(crate) x_first: f64,
    /// The lanes.
    pub(crate) lanes: Vec<Lane>,
    /// Column of each buffer particle by id (NONE: not in the buffer).
    pub(crate) col: Vec<i32>,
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
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct InflowState {
    lanes: Vec<Lane>,
    col: Vec<i32>,
    next_id: u32,
    entered: u64,
    returned: u64,
}

impl<const D: usize> Inflow<D> {
    /// The moving part, for a checkpoint.
    pub fn state(&self) -> InflowState {
        InflowState {
            lanes: self.lanes.clone(),
            col: self.col.clone(),
            next_id: self.next_id,
            entered: self.entered,
            returned: self.returned,
        }
    }

    /// Takes the moving part back from a checkpoint.
    pub fn set_state(&mut self, s: InflowState) {
        self.lanes = s.lanes;
        self.col = s.col;
        self.next_id = s.next_id;
        self.entered = s.entered;
        self.returned = s.returned;
    }

    /// Builds the buffer of `scene` and appends its particles to `ps` (ids after the last).
    pub fn build(scene: &Scene, ps: &mut ParticleSet<D>) -> Option<Self> {
        scene.inflow.as_ref()?;
        let floor = (0..ps.len())
            .filter_map(|i| Self::floor_top(scene, &ps.pos[i], ps.kind[i]))
            .fold(scene.tank.lo[2], f64::max);
        let next_id = ps.id.iter().map(|&i| i + 1).max().unwrap_or(0);
        Self::build_on(scene, ps, floor, next_id, |_| true)
    }

    /// The top of a particle (at `p`, of `kind`) that the buffer may stand on: a solid under
    /// the buffer (a terrain floor); the buffer stands on the highest, else on the tank's floor.
    pub fn floor_top(scene: &Scene, p: &Vector<D>, kind: ParticleKind) -> Option<f64> {
        let spec = scene.inflow.as_ref()?;
        let (lo, hi) = (scene.tank.lo, scene.tank.hi);
        let lateral = D == 2 || (p[1] > lo[1] && p[1] < hi[1]);
        (kind.is_solid() && lateral && p[0] > lo[0] && p[0] < spec.x && p[D - 1] > lo[2])
            .then(|| p[D - 1] + 0.5 * scene.spacing)
    }

    /// Builds the buffer on `floor` (m), its particles numbered from `next_id`, appending to
    /// `ps` those that `keep` accepts (a rank's own, where it builds only its blocks).
    pub fn build_on(
        scene: &Scene,
        ps: &mut ParticleSet<D>,
        floor: f64,
        next_id: u32,
        keep: impl Fn(&Vector<D>) -> bool,
    ) -> Option<Self> {
        let spec = scene.inflow.as_ref()?;
        let d = scene.spacing;
        let (lo, hi) = (scene.tank.lo, scene.tank.hi);
        let ny = if D == 3 {
            ((hi[1] - lo[1]) / d + 1e-6).floor() as usize
        } else {
            1
        };
        let g = scene.scheme.gravity;
        let depth = (spec.eta - floor).max(d);
        let ys: Vec<f64> = (0..ny).map(|j| lo[1] + (j as f64 + 0.5) * d).collect();
        let drive = Drive::new(spec, &ys, depth, g);
        let ncol = ((spec.x - lo[0]) / d + 1e-6).floor() as i64;
        let mut me = Self {
            plane: spec.x,
            drive,
            floor,
            y0: lo[1],
            x_first: lo[0] + 0.5 * d,
            lanes: Vec::new(),
            col: Vec::new(),
            next_id,
            entered: 0,
            returned: 0,
            spacing: d,
            rho0: scene.scheme.rho0,
            g,
            ys,
        };
        me.lanes = (0..ny)
            .map(|j| Lane {
                shift: 0.0,
                a_min: 0,
                a_max: ncol - 1,
                rows: me.target_rows(j, 0.0),
                u_now: 0.0,
            })
            .collect();
        for j in 0..ny {
            me.lanes[j].u_now = me.drive.velocity(j, 0.0);
        }
        for group in me.groups(|l, _| l.rows) {
            let rows = me.lanes[group[0]].rows;
            for a in 0..ncol {
                me.push_points(ps, &group, a, 0..rows, &keep);
            }
        }
        Some(me)
    }

    /// The lanes in groups of equal `key`, each in lane order, the groups in the order of
    /// their first lane (a line driven uniformly is one group).
    pub(crate) fn groups<K: PartialEq>(&self, key: impl Fn(&Lane, usize) -> K) -> Vec<Vec<usize>> {
        let mut out: Vec<(K, Vec<usize>)> = Vec::new();
        for (j, l) in self.lanes.iter().enumerate() {
            let k = key(l, j);
            match out.iter_mut().find(|(g, _)| *g == k) {
                Some((_, v)) => v.push(j),
                None => out.push((k, vec![j])),
            }
        }
        out.into_iter().map(|(_, v)| v).collect()
    }

    /// Water level of lane `lane` at time t (s), m.
    pub fn level(&self, lane: usize, t: f64) -> f64 {
        self.drive.level(lane, t)
    }

    /// The lane of a point (the nearest lane in y; 0 in 2-D).
    #[inline]
    pub(crate) fn lane_of(&self, p: &Vector<D>) -> usize {
        if D == 2 {
            return 0;
        }
        let j = ((p[1] - self.y0) / self.spacing).floor();
        (j.max(0.0) as usize).min(self.lanes.len().saturating_sub(1))
    }

    pub(crate) fn target_rows(&self, lane: usize, t: f64) -> usize {
        ((self.level(lane, t) - self.floor) / self.spacing)
            .round()
            .max(1.0) as usize
    }

    pub(crate) fn column_x(&self, lane: usize, a: i64) -> f64 {
        self.x_first + self.lanes[lane].shift + a as f64 * self.spacing
    }

    /// Appends the points of column `a` of the lanes `lanes` (one shift) in `rows` that `keep`
    /// accepts, row by row; every point takes an id (on every rank alike). Returns how many
    /// were appended.
    pub(crate) fn push_points(
        &mut self,
        ps: &mut ParticleSet<D>,
        lanes: &[usize],
        a: i64,
        rows: std::ops::Range<usize>,
        keep: impl Fn(&Vector<D>) -> bool,
    ) -> usize {
        let mut n = 0;
        for k in rows.clone() {
            for &j in lanes {
                let lane = &self.lanes[j];
                let level = self.floor + lane.rows.max(rows.end) as f64 * self.spacing;
                let mut p = [0.0; D];
                p[0] = self.column_x(j, a);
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
                    v[0] = self.lanes[j].u_now;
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

    /// Before a step: the buffer particles carry their lane's prescribed velocity.
    pub fn before_step(&self, ps: &mut ParticleSet<D>) {
        for i in 0..ps.len() {
            if self.column_of(ps.id[i], ps.kind[i]).is_some() {
                let u = self.lanes[self.lane_of(&ps.pos[i])].u_now;
                ps.vel[i] = [0.0; D];
                ps.vel[i][0] = u;
            }
        }
    }
}
