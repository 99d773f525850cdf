//! A checkpoint's particles and the name a head gives each part of a decomposed run's
//! checkpoint ([`super::parts`]).

use crate::particles::{ParticleKind, ParticleSet};
use serde::{Deserialize, Serialize};

/// Particles of a checkpoint in id order, vectors flattened (D per particle), with the
/// surface/thin flags of the last density pass (the monitor's interior density and the
/// hydrostatic probes read them, so a rollback evaluates as recorded).
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Part {
    pos: Vec<f64>,
    vel: Vec<f64>,
    p: Vec<f64>,
    rho: Vec<f64>,
    kind: Vec<ParticleKind>,
    id: Vec<u32>,
    pub(super) flags: Vec<u8>,
    /// The hazard cells the rank owned: (cell, [h0, h, s, hss, arrival time, time of h max]).
    pub(super) cells: Vec<(u32, [f64; 6])>,
}

impl Part {
    /// The particles of `ps` (in its order) with their flags.
    pub fn of<const D: usize>(ps: &ParticleSet<D>, flags: Vec<u8>) -> Self {
        Self {
            pos: ps.pos.iter().flatten().copied().collect(),
            vel: ps.vel.iter().flatten().copied().collect(),
            p: ps.p.clone(),
            rho: ps.rho.clone(),
            kind: ps.kind.clone(),
            id: ps.id.clone(),
            flags,
            cells: Vec::new(),
        }
    }

    /// The particles `order` names over `parts` taken one after the other, in that order,
    /// with the flag `flag(i)` of particle i of the first set (0 for the others): the part
    /// [`Part::of`] makes of the same particles sorted, without the sorted copy.
    pub fn gathered<const D: usize>(
        parts: &[&ParticleSet<D>],
        order: &[u32],
        flag: impl Fn(usize) -> u8,
    ) -> Self {
        let n0 = parts[0].len();
        let at = |g: u32| match (g as usize).checked_sub(n0) {
            None => (parts[0], g as usize),
            Some(i) => (parts[1], i),
        };
        let mut pos = Vec::with_capacity(D * order.len());
        let mut vel = Vec::with_capacity(D * order.len());
        for &g in order {
            let (p, i) = at(g);
            pos.extend_from_slice(&p.pos[i]);
            vel.extend_from_slice(&p.vel[i]);
        }
        let take = |f: &dyn Fn(&ParticleSet<D>, usize) -> f64| -> Vec<f64> {
            order
                .iter()
                .map(|&g| {
                    let (p, i) = at(g);
                    f(p, i)
                })
                .collect()
        };
        Self {
            pos,
            vel,
            p: take(&|p, i| p.p[i]),
            rho: take(&|p, i| p.rho[i]),
            kind: order
                .iter()
                .map(|&g| {
                    let (p, i) = at(g);
                    p.kind[i]
                })
                .collect(),
            id: order
                .iter()
                .map(|&g| {
                    let (p, i) = at(g);
                    p.id[i]
                })
                .collect(),
            flags: order
                .iter()
                .map(|&g| {
                    if (g as usize) < n0 {
                        flag(g as usize)
                    } else {
                        0
                    }
                })
                .collect(),
            cells: Vec::new(),
        }
    }

    /// As a particle set (the flags left out).
    pub fn into_set<const D: usize>(self) -> ParticleSet<D> {
        let unflat = |v: &[f64]| -> Vec<[f64; D]> {
            v.chunks_exact(D)
                .map(|c| std::array::from_fn(|k| c[k]))
                .collect()
        };
        ParticleSet {
            pos: unflat(&self.pos),
            vel: unflat(&self.vel),
            p: self.p,
            rho: self.rho,
            kind: self.kind,
            id: self.id,
        }
    }

    /// The hazard cells it carries ([`crate::parallel::columns::set_fields`]).
    pub fn cells(&self) -> &[(u32, [f64; 6])] {
        &self.cells
    }

    /// Particles held.
    pub fn len(&self) -> usize {
        self.id.len()
    }

    /// True without particles.
    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }

    /// Arrays of one length for `dim`-dimensional particles.
    pub(super) fn check(&self, dim: usize) -> Result<(), String> {
        let n = self.len();
        if self.flags.len() != n || self.kind.len() != n || self.p.len() != n {
            return Err("inconsistent particle arrays".into());
        }
        if self.pos.len() != n * dim || self.vel.len() != n * dim || self.rho.len() != n {
            return Err("particle arrays of different lengths".into());
        }
        Ok(())
    }

    /// Appends the particles of `o` for which `keep(position)`.
    pub(super) fn take_from(&mut self, o: Part, dim: usize, mut keep: impl FnMut(&[f64]) -> bool) {
        for i in 0..o.len() {
            let x = &o.pos[i * dim..(i + 1) * dim];
            if keep(x) {
                self.pos.extend_from_slice(x);
                self.vel.extend_from_slice(&o.vel[i * dim..(i + 1) * dim]);
                self.p.push(o.p[i]);
                self.rho.push(o.rho[i]);
                self.kind.push(o.kind[i]);
                self.id.push(o.id[i]);
                self.flags.push(o.flags[i]);
            }
        }
    }

    /// The same particles in id order.
    pub(super) fn by_id(self, dim: usize) -> Self {
        let mut order: Vec<usize> = (0..self.len()).collect();
        order.sort_unstable_by_key(|&i| self.id[i]);
        let v = |a: &[f64]| -> Vec<f64> {
            order
                .iter()
                .flat_map(|&i| a[i * dim..(i + 1) * dim].iter().copied())
                .collect()
        };
        Self {
            pos: v(&self.pos),
            vel: v(&self.vel),
            p: order.iter().map(|&i| self.p[i]).collect(),
            rho: order.iter().map(|&i| self.rho[i]).collect(),
            kind: order.iter().map(|&i| self.kind[i]).collect(),
            id: order.iter().map(|&i| self.id[i]).collect(),
            flags: order.iter().map(|&i| self.flags[i]).collect(),
            cells: self.cells,
        }
    }
}

/// A part as the head names it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PartRef {
    /// File name in the run folder.
    pub file: String,
    /// SHA-256 of its body, hex.
    pub sha256: String,
    /// Particles in it.
    pub particles: u64,
}

impl PartRef {
    /// A plain file name of the checkpoint's own (never a path out of the folder).
    pub(super) fn sane(&self) -> bool {
        self.file.starts_with("checkpoint.")
            && !self.file.contains(['/', '\\'])
            && !self.file.contains("..")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn set(ids: &[u32]) -> ParticleSet<2> {
        let mut ps = ParticleSet::default();
        for &i in ids {
            ps.push(
                [i as f64, 0.5 * i as f64],
                ParticleKind::Fluid,
                1000.0,
                i as f64,
            );
            let last = ps.len() - 1;
            ps.id[last] = i;
        }
        ps
    }

    #[test]
    fn parts_merge_in_id_order_and_keep_what_is_asked() {
        let (a, b) = (set(&[4, 0, 2]), set(&[3, 1]));
        let mut all = Part::default();
        all.take_from(Part::of(&a, vec![1, 2, 3]), 2, |_| true);
        // Only the particles right of x = 2 m of the second part.
        all.take_from(Part::of(&b, vec![4, 5]), 2, |x| x[0] > 2.0);
        assert!(all.check(2).is_ok());
        let all = all.by_id(2);
        assert_eq!(all.id, vec![0, 2, 3, 4]);
        assert_eq!(all.flags, vec![2, 3, 4, 1]);
        let ps = all.into_set::<2>();
        assert_eq!(ps.pos[2], [3.0, 1.5]);
        assert_eq!(ps.p[3], 4.0);
    }

    #[test]
    fn arrays_of_other_lengths_fail_the_check() {
        let mut p = Part::of(&set(&[0, 1]), vec![0, 0]);
        p.flags.pop();
        assert!(p.check(2).is_err());
        assert!(Part::of(&set(&[0, 1]), vec![0, 0]).check(3).is_err());
    }
}
