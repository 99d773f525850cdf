//! Where the scene builder's particles go ([`Sink`]).

use crate::math::Vector;
use crate::particles::{ParticleKind, ParticleSet};

/// Where the builder's particles go: every particle gets the next identifier (its index in
/// the whole scene), and is kept when `keep` says so (a rank's own blocks), so that a rank can
/// build its part without the whole scene, and a census can count without keeping any. A
/// walk that visits the lattice out of the identifiers' order sets the next one itself
/// ([`Sink::set_next`]).
pub struct Sink<'a, const D: usize> {
    /// The kept particles.
    pub ps: ParticleSet<D>,
    next: u32,
    keep: &'a mut dyn FnMut(&Vector<D>, ParticleKind, u32) -> bool,
}

impl<'a, const D: usize> Sink<'a, D> {
    /// A sink that keeps what `keep` accepts.
    pub fn new(keep: &'a mut dyn FnMut(&Vector<D>, ParticleKind, u32) -> bool) -> Self {
        Self {
            ps: ParticleSet::default(),
            next: 0,
            keep,
        }
    }

    /// Offers one particle at rest (density `rho0`, kg/m³, pressure `p`, Pa); returns its
    /// local index when kept.
    pub fn push(&mut self, x: Vector<D>, kind: ParticleKind, rho0: f64, p: f64) -> Option<usize> {
        let id = self.next;
        self.next += 1;
        if !(self.keep)(&x, kind, id) {
            return None;
        }
        self.ps.push_with_id(x, kind, rho0, p, id);
        Some(self.ps.len() - 1)
    }

    /// Numbers the next particle offered `id`.
    pub fn set_next(&mut self, id: u32) {
        self.next = id;
    }

    /// The identifier the next particle offered gets (after a walk in order: the particles
    /// offered so far, kept or not).
    pub fn offered(&self) -> u32 {
        self.next
    }
}
