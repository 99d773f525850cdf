//! Volume sources (docs/decisions.md "Volume sources"): water added at a rate Q into a plan
//! circle, as a flood model's inlet adds its hydrograph's volume to the cells of a region
//! (ANUGA's `Inlet_operator`). The circle holds the points of the spacing's lattice within
//! it (slots). The volume owed, Q Δt summed, is paid in whole particles of d^D. Each new
//! particle stands over its slot at the lowest height where it is at least one spacing from
//! every particle, fluid or solid: on a still column that is one more lattice layer. It
//! starts at rest at P = 0. Slots are
//! taken in a fixed stride order that spreads consecutive particles over the circle. Every
//! rank computes the same slots, tops (a max over ranks) and ids, and keeps the particles it
//! owns.

use crate::math::Vector;
use crate::particles::{ParticleKind, ParticleSet};
use crate::scene::Scene;

/// One circle.
#[derive(Clone, Debug)]
struct Circle {
    /// Plan points (x, y) of the slots, m (y = 0 in 2-D).
    slots: Vec<[f64; 2]>,
    /// Volume rate, m³/s (2-D: m²/s).
    rate: f64,
    /// Start time, s.
    start: f64,
    /// Stride of the slot order (coprime with the slot count).
    stride: usize,
    /// Centre (x, y) and radius, m.
    centre: [f64; 2],
    radius: f64,
    /// The plan cells of width d around the slots' lattice points: the corner (x, y) of cell
    /// (0, 0), m, the cell counts, and each cell's slot (`NO_SLOT`: outside the circle).
    cells_lo: [f64; 2],
    cells_n: [usize; 2],
    cell_slot: Vec<u32>,
}

/// A plan cell outside the circle.
const NO_SLOT: u32 = u32::MAX;

/// The sources of a scene, with their moving state.
#[derive(Clone, Debug)]
pub struct Sources<const D: usize> {
    circles: Vec<Circle>,
    /// Volume owed per circle, m³ (2-D: m²).
    pub(crate) owed: Vec<f64>,
    /// Next slot per circle.
    pub(crate) next_slot: Vec<usize>,
    /// Next particle id (on every rank alike).
    pub(crate) next_id: u32,
    /// Fluid particles added so far (all ranks).
    pub added: u64,
    d: f64,
    /// The tank's floor z, m.
    floor: f64,
    rho0: f64,
}

/// The moving part, for checkpoints.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct SourcesState {
    owed: Vec<f64>,
    next_slot: Vec<usize>,
    next_id: u32,
    added: u64,
}

fn gcd(a: usize, b: usize) -> usize {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

impl<const D: usize> Sources<D> {
    /// The sources of `scene` (`None` without any); new ids follow the largest in `ps`.
    pub fn build(scene: &Scene, ps: &ParticleSet<D>) -> Option<Self> {
        Self::numbered(scene, ps.id.iter().map(|&i| i + 1).max().unwrap_or(0))
    }

    /// The sources of `scene` (`None` without any), their particles numbered from `next_id`.
    pub fn numbered(scene: &Scene, next_id: u32) -> Option<Self> {
        if scene.source.is_empty() {
            return None;
        }
        let d = scene.spacing;
        let circles = scene
            .source
            .iter()
            .map(|s| {
                // The points of the scene's lattice (lo + (k + ½) d) within the circle.
                let r = s.radius;
                let lo = scene.tank.lo;
                let axis = |k: usize| {
                    let first = ((s.centre[k] - r - lo[k]) / d - 0.5).floor() as i64;
                    let last = ((s.centre[k] + r - lo[k]) / d - 0.5).ceil() as i64;
                    (first..=last).map(move |m| lo[k] + (m as f64 + 0.5) * d)
                };
                let xs: Vec<f64> = axis(0).collect();
                let ys: Vec<f64> = if D == 3 { axis(1).collect() } else { vec![0.0] };
                let mut slots = Vec::new();
                let mut cell_slot = Vec::with_capacity(xs.len() * ys.len());
                for &y in &ys {
                    for &x in &xs {
                        let (dx, dy) =
                            (x - s.centre[0], if D == 3 { y - s.centre[1] } else { 0.0 });
                        if dx * dx + dy * dy <= r * r * (1.0 + 1e-9) {
                            cell_slot.push(slots.len() as u32);
                            slots.push([x, y]);
                        } else {
                            cell_slot.push(NO_SLOT);
                        }
                    }
                }
                let cells_lo = [xs[0] - 0.5 * d, ys[0] - if D == 3 { 0.5 * d } else { 0.0 }];
                let cells_n = [xs.len(), ys.len()];
                // A golden-ratio stride, made coprime: consecutive slots lie far apart.
                let n = slots.len().max(1);
                let mut stride = ((n as f64 * 0.618_034) as usize).max(1);
                while gcd(stride, n) != 1 {
                    stride += 1;
                }
                Circle {
                    slots,
                    rate: s.rate,
                    start: s.start,
                    stride,
                    centre: s.centre,
                    radius: r,
                    cells_lo,
                    cells_n,
                    cell_slot,
                }
            })
            .collect::<Vec<_>>();
        Some(Self {
            owed: vec![0.0; circles.len()],
            next_slot: vec![0; circles.len()],
            circles,
            next_id,
            added: 0,
            d,
            floor: scene.tank.lo[2],
            rho0: scene.scheme.rho0,
        })
    }

    /// The moving part, for a checkpoint.
    pub fn state(&self) -> SourcesState {
        SourcesState {
            owed: self.owed.clone(),
            next_slot: self.next_slot.clone(),
            next_id: self.next_id,
            added: self.added,
        }
    }

    /// Restores the moving part of a checkpoint.
    pub fn set_state(&mut self, s: SourcesState) {
        self.owed = s.owed;
        self.next_slot = s.next_slot;
        self.next_id = s.next_id;
        self.added = s.added;
    }

    /// True when `x` lies over a circle or within one spacing of it in the plan: its solids
    /// carry the new particles and stay in the arrays (docs/decisions.md "Active set").
    pub fn covers(&self, x: &Vector<D>) -> bool {
        self.circles.iter().any(|c| {
            let dy = if D == 3 { x[1] - c.centre[1] } else { 0.0 };
            let dx = x[0] - c.centre[0];
            (dx * dx + dy * dy).sqrt() <= c.radius + self.d
        })
    }

    /// Every slot of every circle, in order (for the tops).
    pub fn slots(&self) -> impl Iterator<Item = [f64; 2]> + '_ {
        self.circles.iter().flat_map(|c| c.slots.iter().copied())
    }

    /// The lowest height over each slot at which a new particle is at least one spacing
    /// from every local particle (−∞: no particle within d of it in the plan): the max of
    /// z_j + √(d² − r_j²) over the particles j within d of the slot point in the plan (r_j
    /// their distance there). The plan cells of width d around the slots find them. Only
    /// the particles with `counted(i)` take part: a decomposed run counts its owned ones
    /// (a ghost's position is that of the step's start; the max over ranks covers all).
    pub fn tops(&self, ps: &ParticleSet<D>, counted: impl Fn(usize) -> bool) -> Vec<f64> {
        let mut top = vec![f64::NEG_INFINITY; self.slots().count()];
        let d = self.d;
        let mut first = 0;
        for c in &self.circles {
            let (nx, ny) = (c.cells_n[0] as i64, c.cells_n[1] as i64);
            for i in (0..ps.len()).filter(|&i| counted(i)) {
                let p = &ps.pos[i];
                let y = if D == 3 { p[1] } else { 0.0 };
                let ix = ((p[0] - c.cells_lo[0]) / d).floor();
                let iy = if D == 3 {
                    ((y - c.cells_lo[1]) / d).floor()
                } else {
                    0.0
                };
                if ix < -1.0 || ix > nx as f64 || iy < -1.0 || iy > ny as f64 {
                    continue;
                }
                let (ix, iy) = (ix as i64, iy as i64);
                let yr = if D == 3 { 1 } else { 0 };
                for b in (iy - yr).max(0)..=(iy + yr).min(ny - 1) {
                    for a in (ix - 1).max(0)..=(ix + 1).min(nx - 1) {
                        let k = c.cell_slot[(b * nx + a) as usize];
                        if k == NO_SLOT {
                            continue;
                        }
                        let sl = c.slots[k as usize];
                        let r2 = (p[0] - sl[0]).powi(2) + (y - sl[1]).powi(2);
                        if r2 < d * d {
                            let t = &mut top[first + k as usize];
                            *t = t.max(p[D - 1] + (d * d - r2).sqrt());
                        }
                    }
                }
            }
            first += c.slots.len();
        }
        top
    }

    /// After a step that ended at `t_end` (s) and took `dt`: adds the step's volume to what
    /// each circle owes; true when some circle owes a whole particle (the same answer on
    /// every rank), so that the tops are only taken for a step that places particles.
    pub fn owe(&mut self, t_end: f64, dt: f64) -> bool {
        let vol = self.d.powi(D as i32);
        for (c, circle) in self.circles.iter().enumerate() {
            let on = (t_end - circle.start).clamp(0.0, dt);
            self.owed[c] += circle.rate * on;
        }
        self.owed.iter().any(|&v| v >= vol)
    }

    /// The particles owed ([`Self::owe`]), placed on the `tops` (max over ranks); appends
    /// those that `keep` accepts and returns how many were created (all ranks) and appended
    /// here.
    pub fn place(
        &mut self,
        mut tops: Vec<f64>,
        ps: &mut ParticleSet<D>,
        keep: impl Fn(&Vector<D>) -> bool,
    ) -> (u64, usize) {
        let vol = self.d.powi(D as i32);
        let (mut created, mut appended) = (0u64, 0usize);
        let mut first = 0;
        for (c, circle) in self.circles.iter().enumerate() {
            let n = circle.slots.len();
            while self.owed[c] >= vol && n > 0 {
                self.owed[c] -= vol;
                let k = self.next_slot[c];
                self.next_slot[c] = (k + circle.stride) % n;
                let s = circle.slots[k];
                let top = &mut tops[first + k];
                // A slot over nothing (no solid in the arrays under it) starts on the floor; a
                // second particle on the same slot in one step stands a spacing higher.
                let z = if top.is_finite() {
                    *top
                } else {
                    self.floor + 0.5 * self.d
                };
                *top = z + self.d;
                let mut p = [0.0; D];
                p[0] = s[0];
                if D == 3 {
                    p[1] = s[1];
                }
                p[D - 1] = z;
                let id = self.next_id;
                self.next_id += 1;
                created += 1;
                if keep(&p) {
                    ps.pos.push(p);
                    ps.vel.push([0.0; D]);
                    ps.p.push(0.0);
                    ps.rho.push(self.rho0);
                    ps.kind.push(ParticleKind::Fluid);
                    ps.id.push(id);
                    appended += 1;
                }
            }
            first += n;
        }
        self.added += created;
        (created, appended)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene() -> Scene {
        Scene::parse(
            "spacing = 0.1\nend_time = 10.0\n[tank]\nlo = [0.0, 0.0, 0.0]\nhi = [2.0, 2.0, 1.0]\n\
             [[source]]\ncentre = [1.0, 1.0]\nradius = 0.3\nrate = 0.01\nstart = 0.5\n",
        )
        .unwrap()
    }

    /// The volume owed is paid in whole particles of d³ from the start time on, each on top
    /// of the column over its slot, inside the circle, with fresh ids.
    #[test]
    fn a_source_pays_its_volume_in_particles_on_top_of_the_columns() {
        let sc = scene();
        let mut ps = ParticleSet::<3>::default();
        for j in 0..20 {
            for i in 0..20 {
                let p = [(i as f64 + 0.5) * 0.1, (j as f64 + 0.5) * 0.1, -0.05];
                ps.push(p, ParticleKind::Wall, 1000.0, 0.0);
            }
        }
        let mut src = Sources::build(&sc, &ps).unwrap();
        // The slots: the lattice points (0.05 + 0.1 k) within 0.3 m of (1, 1): 32 of them.
        assert_eq!(src.slots().count(), 32);
        let n0 = ps.len();
        let (mut t, dt) = (0.0, 0.01);
        while t < 2.0 - 1e-9 {
            if src.owe(t + dt, dt) {
                let tops = src.tops(&ps, |_| true);
                src.place(tops, &mut ps, |_| true);
            }
            t += dt;
        }
        // 1.5 s at 0.01 m³/s = 0.015 m³ = 15 particles of 1e-3 m³.
        assert_eq!(src.added, 15);
        assert_eq!(ps.len() - n0, 15);
        let mut ids: Vec<u32> = ps.id[n0..].to_vec();
        ids.dedup();
        assert_eq!(ids.len(), 15);
        for i in n0..ps.len() {
            let p = ps.pos[i];
            let r = ((p[0] - 1.0).powi(2) + (p[1] - 1.0).powi(2)).sqrt();
            assert!(r <= 0.3 + 1e-9, "{p:?}");
            // One layer above the floor's wall particles (15 < 32 slots: no slot twice).
            // (a neighbour slot's particle one spacing away adds √(2 d ε) of round-off)
            assert!((p[2] - 0.05).abs() < 1e-6, "{p:?}");
            assert_eq!(ps.kind[i], ParticleKind::Fluid);
        }
    }
}
