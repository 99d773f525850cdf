//! Outflow: fluid particles that enter an outlet box leave the simulation at the start of the
//! next step and are counted, so that the mass budget (in the domain + out through outlets =
//! at the start + in through inflows) closes exactly.

use crate::particles::ParticleSet;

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
    ps.split_off_where(|_, i| !keep[i]);
}

/// Keeps the entries of a per-particle array of the last step where `keep` is true, when it is
/// as long as the particle set was (shorter arrays hold nothing for the removed ones).
pub fn retain_per_particle<T: Copy>(v: &mut Vec<T>, keep: &[bool]) {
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
