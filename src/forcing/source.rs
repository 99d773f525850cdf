//! Volume sources (ARCHITECTURE.md "Volume sources"): water added at a rate Q into a plan
//! circle, as a flood model's inlet adds its hydrograph's volume to the cells of a region
//! (ANUGA's `Inlet_operator`). The circle holds the points of the spacing's lattice within
//! it (slots). The volume owed, Q Δt summed, is paid in whole particles of d^D. Each new
//! particle stands one spacing above the highest particle, fluid or solid, over its slot.
//! It is thus one more lattice layer on the column, and starts at rest at P = 0. Slots are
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
}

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
        if scene.source.is_empty() {
            return None;
        }
        let d = scene.spacing;
        let circles = scene
            .source
            .iter()
            .map(|s| {
                let r = s.radius;
                let reach = (r / d).floor() as i64;
                let yr = if D == 3 { reach } else { 0 };
                let mut slots = Vec::new();
                for j in -yr..=yr {
                    for i in -reach..=reach {
                        let (dx, dy) = (i as f64 * d, j as f64 * d);
                        if dx * dx + dy * dy <= r * r {
                            let y = if D == 3 { s.centre[1] + dy } else { 0.0 };
                            slots.push([s.centre[0] + dx, y]);
                        }
                    }
                }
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
                }
            })
            .collect::<Vec<_>>();
        Some(Self {
            owed: vec![0.0; circles.len()],
            next_slot: vec![0; circles.len()],
            circles,
            next_id: ps.id.iter().map(|&i| i + 1).max().unwrap_or(0),
            added: 0,
            d,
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
    /// carry the new particles and stay in the arrays (ARCHITECTURE.md "Active set").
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

    /// Highest particle z over each slot (−∞: none) among the local particles: those within
    /// half a spacing of the slot in the plan.
    pub fn tops(&self, ps: &ParticleSet<D>) -> Vec<f64> {
        let slots: Vec<[f64; 2]> = self.slots().collect();
        let mut top = vec![f64::NEG_INFINITY; slots.len()];
        let h = 0.5 * self.d;
        for c in self.circles.iter().scan(0, |k, c| {
            let first = *k;
            *k += c.slots.len();
            Some((first, c))
        }) {
            let (first, circle) = c;
            let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
            for s in &circle.slots {
                for a in 0..2 {
                    lo[a] = lo[a].min(s[a] - h);
                    hi[a] = hi[a].max(s[a] + h);
                }
            }
            for i in 0..ps.len() {
                let p = &ps.pos[i];
                let y = if D == 3 { p[1] } else { 0.0 };
                if p[0] < lo[0] || p[0] > hi[0] || (D == 3 && (y < lo[1] || y > hi[1])) {
                    continue;
                }
                for (k, s) in circle.slots.iter().enumerate() {
                    if (p[0] - s[0]).abs() <= h && (D == 2 || (y - s[1]).abs() <= h) {
                        top[first + k] = top[first + k].max(p[D - 1]);
                    }
                }
            }
        }
        top
    }

    /// After a step that ended at `t_end` (s) and took `dt`: the particles owed, placed on
    /// the `tops` (max over ranks); appends those that `keep` accepts and returns how many
    /// were created (all ranks) and appended here.
    pub fn place(
        &mut self,
        t_end: f64,
        dt: f64,
        mut tops: Vec<f64>,
        ps: &mut ParticleSet<D>,
        keep: impl Fn(&Vector<D>) -> bool,
    ) -> (u64, usize) {
        let vol = self.d.powi(D as i32);
        let (mut created, mut appended) = (0u64, 0usize);
        let mut first = 0;
        for (c, circle) in self.circles.iter().enumerate() {
            let on = (t_end - circle.start).clamp(0.0, dt);
            self.owed[c] += circle.rate * on;
            let n = circle.slots.len();
            while self.owed[c] >= vol && n > 0 {
                self.owed[c] -= vol;
                let k = self.next_slot[c];
                self.next_slot[c] = (k + circle.stride) % n;
                let s = circle.slots[k];
                let top = &mut tops[first + k];
                // A slot over nothing (outside every solid's plan) starts at its first layer.
                let z = if top.is_finite() { *top + self.d } else { 0.5 * self.d };
                *top = z;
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
