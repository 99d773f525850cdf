//! Damping (sponge) zones: after each step the velocity of the fluid inside a zone is relaxed
//! towards zero, u ← u / (1 + σ Δt), σ = rate · s², s ∈ [0, 1] across the zone in its
//! direction, so that waves are absorbed over the zone's length instead of reflected.

use crate::math::{from_xyz, Vector};
use crate::particles::{ParticleKind, ParticleSet};
use crate::scene::{Scene, Toward};

/// One damping zone.
#[derive(Clone, Debug)]
pub struct Sponge<const D: usize> {
    lo: Vector<D>,
    hi: Vector<D>,
    toward: Toward,
    /// Peak rate, 1/s.
    rate: f64,
}

impl<const D: usize> Sponge<D> {
    /// The zones of a scene.
    pub fn from_scene(scene: &Scene) -> Vec<Self> {
        let g = scene.scheme.gravity;
        scene
            .sponge
            .iter()
            .map(|s| {
                let len = s.zone.hi[0] - s.zone.lo[0];
                Sponge {
                    lo: from_xyz::<D>(s.zone.lo),
                    hi: from_xyz::<D>(s.zone.hi),
                    toward: s.toward,
                    rate: s.rate.unwrap_or(10.0 * (g / len).sqrt()),
                }
            })
            .collect()
    }

    /// σ at x, 1/s (0 outside the zone).
    pub fn sigma(&self, x: &Vector<D>) -> f64 {
        if !(0..D).all(|k| x[k] >= self.lo[k] && x[k] <= self.hi[k]) {
            return 0.0;
        }
        let f = (x[0] - self.lo[0]) / (self.hi[0] - self.lo[0]);
        let s = match self.toward {
            Toward::PlusX => f,
            Toward::MinusX => 1.0 - f,
        };
        self.rate * s * s
    }
}

/// Relaxes the fluid velocity in the damping zones `sponges` after a step of `dt` (s):
/// u ← u / (1 + σ Δt), σ the zones' summed rate at the particle (implicit: no overshoot at
/// any Δt).
pub fn damp<const D: usize>(sponges: &[Sponge<D>], ps: &mut ParticleSet<D>, dt: f64) {
    if sponges.is_empty() {
        return;
    }
    for i in 0..ps.len() {
        if ps.kind[i] != ParticleKind::Fluid {
            continue;
        }
        let sigma: f64 = sponges.iter().map(|s| s.sigma(&ps.pos[i])).sum();
        if sigma > 0.0 {
            let f = 1.0 / (1.0 + sigma * dt);
            for v in ps.vel[i].iter_mut() {
                *v *= f;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn damping_grows_across_the_zone() {
        let mut scene = Scene::default();
        scene.sponge.push(crate::scene::SpongeSpec {
            zone: crate::scene::BoxSpec {
                lo: [1.0, 0.0, 0.0],
                hi: [2.0, 1.0, 1.0],
            },
            toward: Toward::PlusX,
            rate: None,
        });
        let s = &Sponge::<3>::from_scene(&scene)[0];
        let peak = 10.0 * 9.81f64.sqrt();
        assert_eq!(s.sigma(&[0.5, 0.5, 0.5]), 0.0);
        assert!((s.sigma(&[1.5, 0.5, 0.5]) - 0.25 * peak).abs() < 1e-12);
        assert!((s.sigma(&[2.0, 0.5, 0.5]) - peak).abs() < 1e-12);
    }
}
