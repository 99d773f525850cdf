//! The struct-of-arrays particle set and particle kinds.

use crate::math::Vector;
use serde::{Deserialize, Serialize};

/// What a particle is.
#[repr(u8)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ParticleKind {
    /// Moving water.
    Fluid = 0,
    /// The layer on the solid surface: its pressure is extrapolated from the fluid (Neumann).
    Wall = 1,
    /// The layers behind the wall layer that complete the kernel support.
    Dummy = 2,
}

impl ParticleKind {
    /// True for wall and dummy particles (everything that is not fluid).
    #[inline(always)]
    pub fn is_solid(self) -> bool {
        !matches!(self, ParticleKind::Fluid)
    }
}

/// Particles as struct-of-arrays. Positions are relative to a local origin (metres), so that
/// UTM-scale sites keep their precision; pressure and density are f64 (spec §11).
#[derive(Clone, Debug, Default)]
pub struct ParticleSet<const D: usize> {
    /// Position relative to the local origin, m.
    pub pos: Vec<Vector<D>>,
    /// Velocity, m/s (solid particles: the prescribed wall velocity u_w).
    pub vel: Vec<Vector<D>>,
    /// Pressure, Pa (gauge: 0 at the free surface).
    pub p: Vec<f64>,
    /// Density, kg/m³ (summation density for fluid; ρ0 for solids).
    pub rho: Vec<f64>,
    /// Particle kind.
    pub kind: Vec<ParticleKind>,
    /// Stable identifier, kept through reordering.
    pub id: Vec<u32>,
}

impl<const D: usize> ParticleSet<D> {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// True when the set holds no particles.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// Appends one particle at rest with density `rho0`, kg/m³, and pressure `p`, Pa.
    pub fn push(&mut self, pos: Vector<D>, kind: ParticleKind, rho0: f64, p: f64) {
        self.id.push(self.pos.len() as u32);
        self.pos.push(pos);
        self.vel.push([0.0; D]);
        self.p.push(p);
        self.rho.push(rho0);
        self.kind.push(kind);
    }

    /// Counts particles of one kind.
    pub fn count(&self, kind: ParticleKind) -> usize {
        self.kind.iter().filter(|&&k| k == kind).count()
    }

    /// Applies a permutation: new index `n` takes the particle that was at `perm[n]`.
    /// `scratch` holds one array of f64 per call to avoid allocation in the step loop.
    pub fn reorder(&mut self, perm: &[u32], tmp: &mut ReorderScratch<D>) {
        gather(&mut self.pos, perm, &mut tmp.v);
        gather(&mut self.vel, perm, &mut tmp.v);
        gather(&mut self.p, perm, &mut tmp.s);
        gather(&mut self.rho, perm, &mut tmp.s);
        gather(&mut self.kind, perm, &mut tmp.k);
        gather(&mut self.id, perm, &mut tmp.u);
    }

    /// Bytes held by the arrays of the set (capacity, not length).
    pub fn heap_bytes(&self) -> usize {
        self.pos.capacity() * std::mem::size_of::<Vector<D>>() * 2
            + self.p.capacity() * 16
            + self.kind.capacity()
            + self.id.capacity() * 4
    }
}

/// Reusable buffers for [`ParticleSet::reorder`].
#[derive(Default, Debug)]
pub struct ReorderScratch<const D: usize> {
    v: Vec<Vector<D>>,
    s: Vec<f64>,
    k: Vec<ParticleKind>,
    u: Vec<u32>,
}

/// Reorders `data` by `perm` through `buf`, then swaps, so no allocation happens once the
/// buffer has grown to size.
pub fn gather<T: Copy + Send + Sync>(data: &mut Vec<T>, perm: &[u32], buf: &mut Vec<T>) {
    use rayon::prelude::*;
    buf.clear();
    buf.reserve(data.len());
    perm.par_iter()
        .map(|&i| data[i as usize])
        .collect_into_vec(buf);
    std::mem::swap(data, buf);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reorder_keeps_ids_with_their_data() {
        let mut ps = ParticleSet::<2>::default();
        for i in 0..5 {
            ps.push([i as f64, 0.0], ParticleKind::Fluid, 1000.0, i as f64);
        }
        let perm = [4u32, 2, 0, 1, 3];
        let mut tmp = ReorderScratch::default();
        ps.reorder(&perm, &mut tmp);
        for n in 0..5 {
            assert_eq!(ps.id[n], perm[n]);
            assert_eq!(ps.pos[n][0], perm[n] as f64);
            assert_eq!(ps.p[n], perm[n] as f64);
        }
    }
}
