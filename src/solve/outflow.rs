//! Outflow: fluid particles that enter an outlet box leave the simulation at the start of the
//! next step and are counted, so that the mass budget (in the domain + out through outlets =
//! at the start + in through inflows) closes exactly.

use super::Simulation;
use crate::math::Vector;
use crate::particles::{ParticleKind, ParticleSet};

/// Mass budget of the fluid, kg (per unit length in 2-D).
#[derive(Clone, Copy, Debug, Default, serde::Serialize, serde::Deserialize, PartialEq)]
pub struct MassBudget {
    /// Fluid in the domain now.
    pub in_domain: f64,
    /// Removed through outlets so far.
    pub outflow: f64,
    /// Added through the inflow boundary so far.
    pub inflow: f64,
}

impl MassBudget {
    /// in_domain + outflow − inflow, which stays the initial fluid mass.
    pub fn total(&self) -> f64 {
        self.in_domain + self.outflow - self.inflow
    }
}

/// Keeps the particles with `keep[i]`, in order.
pub fn retain<const D: usize>(ps: &mut ParticleSet<D>, keep: &[bool]) {
    let mut n = 0;
    for i in 0..ps.len() {
        if keep[i] {
            ps.pos[n] = ps.pos[i];
            ps.vel[n] = ps.vel[i];
            ps.p[n] = ps.p[i];
            ps.rho[n] = ps.rho[i];
            ps.kind[n] = ps.kind[i];
            ps.id[n] = ps.id[i];
            n += 1;
        }
    }
    ps.pos.truncate(n);
    ps.vel.truncate(n);
    ps.p.truncate(n);
    ps.rho.truncate(n);
    ps.kind.truncate(n);
    ps.id.truncate(n);
}

/// Keeps the entries of a per-particle array of the last step where `keep` is true, when it is
/// as long as the particle set was (shorter arrays hold nothing for the removed ones).
fn retain_per_particle<T: Copy>(v: &mut Vec<T>, keep: &[bool]) {
    if v.len() != keep.len() {
        return;
    }
    let mut n = 0;
    for i in 0..keep.len() {
        if keep[i] {
            v[n] = v[i];
            n += 1;
        }
    }
    v.truncate(n);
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
        if self.outlets.is_empty() {
            return 0;
        }
        let inside = |x: &Vector<D>, (lo, hi): &(Vector<D>, Vector<D>)| {
            (0..D).all(|k| x[k] >= lo[k] && x[k] <= hi[k])
        };
        let keep: Vec<bool> = (0..self.ps.len())
            .map(|i| {
                !(self.ps.kind[i] == ParticleKind::Fluid
                    && self.owns(i)
                    && self.outlets.iter().any(|b| inside(&self.ps.pos[i], b)))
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
