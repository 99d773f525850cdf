//! The inflow buffer's step ([`Inflow`]): after the scheme's step each lane moves by its
//! velocity, buffer columns past the plane turn fluid, columns behind the wall and rows above
//! the level leave, fluid drifting back behind the plane leaves, and new columns and rows come
//! in. The collectives over ranks (counts, the removal's bookkeeping) are the solve's
//! (`solve/forcing_step.rs`); this file touches only the particles and the buffer.

use super::inflow::{Inflow, NONE};
use crate::math::Vector;
use crate::particles::{ParticleKind, ParticleSet};

/// What the buffer did to this rank's particles in one step.
pub struct InflowStep {
    /// Per particle: false where it leaves the run (or the buffer, on its owner).
    pub keep: Vec<bool>,
    /// Buffer particles owned here that turned fluid.
    pub entered: u64,
    /// Fluid particles owned here that went back behind the plane.
    pub returned: u64,
    /// Rows each lane holds after the step.
    target: Vec<usize>,
}

impl InflowStep {
    /// Particles this rank removes.
    pub fn removed(&self) -> u64 {
        self.keep.iter().filter(|k| !**k).count() as u64
    }
}

impl<const D: usize> Inflow<D> {
    /// Whether column `a` of lane `j` has fallen behind the tank's wall.
    fn behind_wall(&self, j: usize, a: i64) -> bool {
        self.column_x(j, a) < self.x_first - 1e-9 * self.spacing
    }

    /// After a step of `dt` (s) that ended at `t_end` (s): moves each lane, places the buffer's
    /// particles on their columns, turns those past the plane into fluid and marks what leaves.
    /// `owns(i)`: this rank owns particle i (it counts and removes only its own).
    pub fn after_step(
        &mut self,
        ps: &mut ParticleSet<D>,
        dt: f64,
        t_end: f64,
        owns: impl Fn(usize) -> bool,
    ) -> InflowStep {
        let d = self.spacing;
        let nl = self.lanes.len();
        let (mut target, mut back) = (vec![0usize; nl], vec![0.0f64; nl]);
        for j in 0..nl {
            self.lanes[j].shift += self.lanes[j].u_now * dt;
            // Columns that leave: past the plane (turn fluid) or behind the wall.
            while self.lanes[j].a_max >= self.lanes[j].a_min
                && self.column_x(j, self.lanes[j].a_max) > self.plane
            {
                self.lanes[j].a_max -= 1;
            }
            while self.lanes[j].a_min <= self.lanes[j].a_max
                && self.behind_wall(j, self.lanes[j].a_min)
            {
                self.lanes[j].a_min += 1;
            }
            target[j] = self.target_rows(j, t_end);
            // Fluid that flowed back into the slab of the lane's last column (as it stands
            // after this step's new columns, centred ≤ the plane) returns into the buffer: a
            // column that comes in at the plane (u < 0) is placed where the fluid drifting back
            // with it is, and both would overlap (Monai stopped at t = 4.9 s with ρ = 1.43 ρ0
            // at the plane).
            let a_top = ((self.plane - self.x_first - self.lanes[j].shift) / d).floor() as i64;
            back[j] = self.column_x(j, a_top) + 0.5 * d;
        }
        let mut step = InflowStep {
            keep: vec![true; ps.len()],
            entered: 0,
            returned: 0,
            target,
        };
        for i in 0..ps.len() {
            let (id, kind) = (ps.id[i], ps.kind[i]);
            let j = self.lane_of(&ps.pos[i]);
            match self.column_of(id, kind) {
                Some(a) if a > self.lanes[j].a_max => {
                    ps.pos[i][0] = self.column_x(j, a);
                    ps.kind[i] = ParticleKind::Fluid;
                    self.col[id as usize] = NONE;
                    step.entered += u64::from(owns(i));
                }
                Some(a) => {
                    ps.pos[i][0] = self.column_x(j, a);
                    let row = ((ps.pos[i][D - 1] - self.floor) / d).floor() as usize;
                    if a < self.lanes[j].a_min || row >= step.target[j] {
                        self.col[id as usize] = NONE;
                        step.keep[i] = !owns(i);
                    }
                }
                None if kind == ParticleKind::Fluid && owns(i) && ps.pos[i][0] < back[j] => {
                    step.keep[i] = false;
                    step.returned += 1;
                }
                None => {}
            }
        }
        step
    }

    /// After [`Self::after_step`]'s removals: the columns that come in (at the wall when
    /// u > 0, at the plane when u < 0) and the rows up to each lane's level, the points
    /// `keep_point` accepts appended to `ps`; then each lane's velocity for the next step.
    /// Returns how many points were appended.
    pub fn refill(
        &mut self,
        ps: &mut ParticleSet<D>,
        step: &InflowStep,
        t_end: f64,
        keep_point: impl Fn(&Vector<D>) -> bool,
    ) -> usize {
        let nl = self.lanes.len();
        let target = &step.target;
        let mut new_cols = vec![Vec::new(); nl];
        for (j, cols) in new_cols.iter_mut().enumerate() {
            while !self.behind_wall(j, self.lanes[j].a_min - 1) {
                self.lanes[j].a_min -= 1;
                cols.push(self.lanes[j].a_min);
            }
            while self.column_x(j, self.lanes[j].a_max + 1) <= self.plane {
                self.lanes[j].a_max += 1;
                cols.push(self.lanes[j].a_max);
            }
            self.lanes[j].rows = self.lanes[j].rows.min(target[j]);
        }
        // Lanes in the same state take their new points together, row by row across the
        // lanes (a line driven uniformly is one group, as a buffer of one lane was).
        let mut added = 0;
        for group in self.groups(|l, j| (l.clone(), new_cols[j].clone(), target[j])) {
            let (rows, top) = (self.lanes[group[0]].rows, target[group[0]]);
            for &a in &new_cols[group[0]] {
                added += self.push_points(ps, &group, a, 0..rows, &keep_point);
            }
            if top > rows {
                let (lo, hi) = (self.lanes[group[0]].a_min, self.lanes[group[0]].a_max);
                for a in lo..=hi {
                    added += self.push_points(ps, &group, a, rows..top, &keep_point);
                }
                for &j in &group {
                    self.lanes[j].rows = top;
                }
            }
        }
        for j in 0..nl {
            self.lanes[j].u_now = self.drive.velocity(j, t_end);
        }
        added
    }
}
