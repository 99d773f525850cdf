//! Repartitioning: tsunami run-up moves most of the water, so a split that balanced the load at
//! the start drifts. Every `every` steps the ranks compare their loads; past `threshold`
//! (largest / mean) rank 0 gathers the load per block, METIS splits again, and the next
//! redistribution migrates the particles to their new owners.

use super::graph::{block_weights, merge_weights, part_loads, split};
use super::wire::{Reader, Writer};
use super::Decomposition;
use crate::particles::ParticleSet;

/// When to repartition.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RebalancePolicy {
    /// Steps between load checks (default 50; 0 = never).
    pub every: u64,
    /// Largest / mean rank load above which the blocks are split again (default 1.2).
    pub threshold: f64,
}

impl Default for RebalancePolicy {
    fn default() -> Self {
        Self {
            every: 50,
            threshold: 1.2,
        }
    }
}

impl<const D: usize> Decomposition<D> {
    /// Load of the particles owned here (fluid 8, solid 1).
    pub fn load(&self, ps: &ParticleSet<D>) -> u64 {
        (0..ps.len())
            .filter(|&i| self.owns(i))
            .map(|i| super::graph::particle_weight(ps.kind[i]))
            .sum()
    }

    /// Checks the load balance (collective, every `policy.every` calls) and splits the blocks
    /// again when it is past the threshold. Returns the imbalance before, when it repartitioned.
    pub fn maybe_rebalance(&mut self, ps: &ParticleSet<D>) -> Option<f64> {
        let p = self.policy;
        self.traffic.checks += 1;
        if p.every == 0 || !self.traffic.checks.is_multiple_of(p.every) {
            return None;
        }
        let n = self.comm().size() as f64;
        let load = self.load(ps) as f64;
        let (mut mx, mut sum) = ([load], [load]);
        self.comm().max_f64(&mut mx);
        self.comm().sum_f64(&mut sum);
        let imbalance = if sum[0] > 0.0 {
            mx[0] * n / sum[0]
        } else {
            1.0
        };
        if imbalance <= p.threshold {
            return None;
        }
        let owned: Vec<usize> = (0..ps.len()).filter(|&i| self.owns(i)).collect();
        let pos: Vec<_> = owned.iter().map(|&i| self.clamped(&ps.pos[i])).collect();
        let kind: Vec<_> = owned.iter().map(|&i| ps.kind[i]).collect();
        let mut w = Writer::default();
        for (b, x) in block_weights(&self.map, &pos, &kind) {
            w.u32(b as u32);
            w.u64(x[0]);
            w.u64(x[1]);
        }
        let mut msg = Vec::new();
        if let Some(parts) = self.comm().gather(&w.0) {
            let all = parts.iter().flat_map(|buf| {
                let mut r = Reader::new(buf);
                let mut v = Vec::new();
                while !r.done() {
                    v.push((r.u32() as usize, [r.u64(), r.u64()]));
                }
                v
            });
            let weights = merge_weights(all);
            let mut map = self.map.clone();
            match split(&mut map, &weights, self.comm().size()) {
                Ok(cut) => {
                    let (_, after) = part_loads(&map, &weights, self.comm().size());
                    tracing::info!(imbalance, after, edge_cut = cut, "repartitioned");
                    let mut w = Writer::default();
                    for o in &map.owner {
                        w.u32(*o);
                    }
                    msg = w.0;
                }
                Err(e) => tracing::warn!("repartition skipped: {e}"),
            }
        }
        self.comm().broadcast(&mut msg);
        if msg.is_empty() {
            return None;
        }
        let mut r = Reader::new(&msg);
        for o in self.map.owner.iter_mut() {
            *o = r.u32();
        }
        self.owners_changed();
        self.traffic.repartitions += 1;
        Some(imbalance)
    }
}
