//! The forcing's step on the simulation: the inflow buffer after each step (columns in and
//! out, rows to the level), the sponges' damping, the outlets' removal and the mass budget.
//! The forcing's state and its construction live in [`crate::forcing`].

use super::Simulation;
use crate::forcing::inflow::{Inflow, NONE};
use crate::forcing::outlet::{retain, retain_per_particle, MassBudget};
use crate::math::Vector;
use crate::particles::ParticleKind;

impl<const D: usize> Simulation<D> {
    /// The forcing before a step of `dt` (s) on the sorted particles: the inflow buffer's
    /// velocity, the paddle moved to its next position (its solid too). Returns the paddle's
    /// displacement, m, for [`Self::forcing_after_step`].
    pub(super) fn forcing_before_step(&mut self, dt: f64) -> f64 {
        if let Some(inf) = &self.forcing.inflow {
            inf.before_step(&mut self.ps);
        }
        match &self.forcing.paddle {
            Some(p) => p.before_step(
                &mut self.ps,
                &mut self.geom,
                &mut self.scheme.core_mut().solid_acc,
                self.time,
                dt,
            ),
            None => 0.0,
        }
    }

    /// The forcing after a step of `dt` (s): the paddle's particles placed on it, the sponges'
    /// damping, the bed friction, the inflow buffer's columns and rows, the sources' new
    /// particles.
    pub(super) fn forcing_after_step(&mut self, dt: f64, paddle_dx: f64) {
        if let Some(p) = &self.forcing.paddle {
            p.after_step(&mut self.ps, paddle_dx);
        }
        self.damp(dt);
        self.bed_friction(dt);
        self.inflow_after_step(dt);
        self.source_after_step(dt);
    }

    /// After a step of `dt` (s) that ended at `self.time + dt`: moves each lane of the buffer,
    /// turns the columns past the plane into fluid, removes fluid that went back behind it,
    /// lets columns in and out at the wall and the plane, and adds or removes rows to follow
    /// each lane's level.
    fn inflow_after_step(&mut self, dt: f64) {
        let Some(mut inf) = self.forcing.inflow.take() else {
            return;
        };
        let d = inf.spacing;
        let t_end = self.time + dt;
        let wall_gone =
            |inf: &Inflow<D>, j: usize, a: i64| inf.column_x(j, a) < inf.x_first - 1e-9 * d;
        let nl = inf.lanes.len();
        let (mut target, mut back) = (vec![0usize; nl], vec![0.0f64; nl]);
        for j in 0..nl {
            inf.lanes[j].shift += inf.lanes[j].u_now * dt;
            // Columns that leave: past the plane (turn fluid) or behind the wall.
            while inf.lanes[j].a_max >= inf.lanes[j].a_min
                && inf.column_x(j, inf.lanes[j].a_max) > inf.plane
            {
                inf.lanes[j].a_max -= 1;
            }
            while inf.lanes[j].a_min <= inf.lanes[j].a_max && wall_gone(&inf, j, inf.lanes[j].a_min)
            {
                inf.lanes[j].a_min += 1;
            }
            target[j] = inf.target_rows(j, t_end);
            // Fluid that flowed back into the slab of the lane's last column (as it stands
            // after this step's new columns, centred ≤ the plane) returns into the buffer: a
            // column that comes in at the plane (u < 0) is placed where the fluid drifting back
            // with it is, and both would overlap (Monai stopped at t = 4.9 s with ρ = 1.43 ρ0
            // at the plane).
            let a_top = ((inf.plane - inf.x_first - inf.lanes[j].shift) / d).floor() as i64;
            back[j] = inf.column_x(j, a_top) + 0.5 * d;
        }
        let (mut entered, mut returned) = (0u64, 0u64);
        let mut keep = vec![true; self.ps.len()];
        let mut any_removed = false;
        for i in 0..self.ps.len() {
            let (id, kind) = (self.ps.id[i], self.ps.kind[i]);
            let j = inf.lane_of(&self.ps.pos[i]);
            match inf.column_of(id, kind) {
                Some(a) if a > inf.lanes[j].a_max => {
                    self.ps.pos[i][0] = inf.column_x(j, a);
                    self.ps.kind[i] = ParticleKind::Fluid;
                    inf.col[id as usize] = NONE;
                    entered += u64::from(self.owns(i));
                }
                Some(a) => {
                    self.ps.pos[i][0] = inf.column_x(j, a);
                    let row = ((self.ps.pos[i][D - 1] - inf.floor) / d).floor() as usize;
                    if a < inf.lanes[j].a_min || row >= target[j] {
                        inf.col[id as usize] = NONE;
                        keep[i] = !self.owns(i);
                        any_removed |= !keep[i];
                    }
                }
                None if kind == ParticleKind::Fluid
                    && self.owns(i)
                    && self.ps.pos[i][0] < back[j] =>
                {
                    keep[i] = false;
                    any_removed = true;
                    returned += 1;
                }
                None => {}
            }
        }
        let removed_here = keep.iter().filter(|k| !**k).count() as u64;
        let mut n = [entered, returned, removed_here];
        if let Some(dd) = &self.dist {
            dd.comm().sum_u64(&mut n);
        }
        if let Some(dd) = self.dist.as_mut() {
            // The expected total drops on every rank, whichever removed the particles.
            dd.total -= n[2];
            if any_removed {
                dd.retain(&keep);
            }
        }
        if any_removed {
            self.retain_particles(&keep);
        }
        inf.entered += n[0];
        inf.returned += n[1];
        // Columns that come in: at the wall (u > 0) and at the plane (u < 0), then the rows.
        let mut new_cols = vec![Vec::new(); nl];
        for (j, cols) in new_cols.iter_mut().enumerate() {
            while !wall_gone(&inf, j, inf.lanes[j].a_min - 1) {
                inf.lanes[j].a_min -= 1;
                cols.push(inf.lanes[j].a_min);
            }
            while inf.column_x(j, inf.lanes[j].a_max + 1) <= inf.plane {
                inf.lanes[j].a_max += 1;
                cols.push(inf.lanes[j].a_max);
            }
            inf.lanes[j].rows = inf.lanes[j].rows.min(target[j]);
        }
        // Lanes in the same state take their new points together, row by row across the
        // lanes (a line driven uniformly is one group, as a buffer of one lane was).
        let mut added = 0;
        for group in inf.groups(|l, j| (l.clone(), new_cols[j].clone(), target[j])) {
            let (rows, top) = (inf.lanes[group[0]].rows, target[group[0]]);
            for &a in &new_cols[group[0]] {
                added += self.push_inflow(&mut inf, &group, a, 0..rows);
            }
            if top > rows {
                let l = &inf.lanes[group[0]];
                for a in l.a_min..=l.a_max {
                    added += self.push_inflow(&mut inf, &group, a, rows..top);
                }
                for &j in &group {
                    inf.lanes[j].rows = top;
                }
            }
        }
        if let Some(dd) = self.dist.as_mut() {
            dd.adopt(added);
        }
        for j in 0..nl {
            inf.lanes[j].u_now = inf.drive.velocity(j, t_end);
        }
        self.forcing.inflow = Some(inf);
    }

    /// Appends the points of column `a` of `lanes` in `rows` that this rank owns.
    fn push_inflow(
        &mut self,
        inf: &mut Inflow<D>,
        lanes: &[usize],
        a: i64,
        rows: std::ops::Range<usize>,
    ) -> usize {
        match &self.dist {
            Some(dd) => inf.push_points(&mut self.ps, lanes, a, rows, |p| dd.owns_point(p)),
            None => inf.push_points(&mut self.ps, lanes, a, rows, |_| true),
        }
    }

    /// Net fluid particles that came in through the inflow and the sources so far (all
    /// ranks).
    pub fn inflow_count(&self) -> i64 {
        let sources = self.forcing.sources.as_ref().map_or(0, |s| s.added as i64);
        sources
            + self
                .forcing
                .inflow
                .as_ref()
                .map_or(0, |i| i.entered as i64 - i.returned as i64)
    }
}

impl<const D: usize> Simulation<D> {
    /// Relaxes the fluid velocity in the damping zones after a step of `dt` (s).
    fn damp(&mut self, dt: f64) {
        if self.forcing.sponges.is_empty() {
            return;
        }
        for i in 0..self.ps.len() {
            if self.ps.kind[i] != ParticleKind::Fluid {
                continue;
            }
            let sigma: f64 = self
                .forcing
                .sponges
                .iter()
                .map(|s| s.sigma(&self.ps.pos[i]))
                .sum();
            if sigma > 0.0 {
                let f = 1.0 / (1.0 + sigma * dt);
                for v in self.ps.vel[i].iter_mut() {
                    *v *= f;
                }
            }
        }
    }
}

impl<const D: usize> Simulation<D> {
    /// Removes particles where `keep` is false from the particle set and from the last step's
    /// per-particle flags, so that a sample taken before the next step (the monitor's interior
    /// density, the hydrostatic probes) reads each particle's own flag.
    pub(super) fn retain_particles(&mut self, keep: &[bool]) {
        retain(&mut self.ps, keep);
        let core = self.scheme.core_mut();
        retain_per_particle(&mut core.flags, keep);
        retain_per_particle(&mut core.neighbours, keep);
        retain_per_particle(&mut core.ghost, keep);
    }

    /// Removes the owned fluid particles inside an outlet; returns how many left over all ranks.
    pub(super) fn remove_outflow(&mut self) -> u64 {
        if self.forcing.outlets.is_empty() {
            return 0;
        }
        let inside = |x: &Vector<D>, (lo, hi): &(Vector<D>, Vector<D>)| {
            (0..D).all(|k| x[k] >= lo[k] && x[k] <= hi[k])
        };
        let keep: Vec<bool> = (0..self.ps.len())
            .map(|i| {
                !(self.ps.kind[i] == ParticleKind::Fluid
                    && self.owns(i)
                    && self
                        .forcing
                        .outlets
                        .iter()
                        .any(|b| inside(&self.ps.pos[i], b)))
            })
            .collect();
        let local = keep.iter().filter(|k| !**k).count() as u64;
        let mut n = [local];
        if let Some(d) = self.dist.as_mut() {
            d.retain(&keep);
            d.comm().sum_u64(&mut n);
            d.total -= n[0];
        }
        if local > 0 {
            self.retain_particles(&keep);
        }
        self.removed += n[0];
        n[0]
    }

    /// The mass budget now (collective in a decomposed run).
    pub fn mass_budget(&self) -> MassBudget {
        let m = self.scheme.core().mass;
        let mut v = [(0..self.ps.len())
            .filter(|&i| self.ps.kind[i] == ParticleKind::Fluid && self.owns(i))
            .count() as f64];
        self.sum_all(&mut v);
        MassBudget {
            in_domain: v[0] * m,
            outflow: self.removed as f64 * m,
            inflow: self.inflow_count() as f64 * m,
        }
    }
}
