//! The candidate search alone, on each instruction set of `neighbour/simd.rs`: what the lanes
//! buy, apart from the pair arithmetic of the passes (docs/decisions.md "Performance").

use crate::neighbour::{Lanes, Scratch};
use crate::solve::Simulation;
use rayon::prelude::*;
use std::time::Instant;

/// Rounds per instruction set, interleaved; the fastest counts (this VM's neighbours make
/// single runs vary by ±15 %).
const ROUNDS: usize = 3;

/// ns per neighbour pair (j ≠ i) of a pass over the fluid that only counts its neighbours,
/// per instruction set this CPU runs (the rayon pool's threads; × threads for one core's
/// time). The grid is sorted on the present positions first; the run's own set is restored.
pub fn search_ns_per_pair<const D: usize>(sim: &mut Simulation<D>) -> Vec<(String, f64)> {
    sim.sort();
    let own = sim.grid.lanes();
    let sets: Vec<Lanes> = [Lanes::Portable, Lanes::Avx2, Lanes::Avx512]
        .into_iter()
        .filter(|l| l.or_supported() == *l)
        .collect();
    let mut best = vec![f64::INFINITY; sets.len()];
    for _ in 0..ROUNDS {
        for (k, &lanes) in sets.iter().enumerate() {
            sim.grid.set_lanes(lanes);
            sim.grid.stage(&sim.ps.pos);
            let (grid, pos, kind) = (&sim.grid, &sim.ps.pos, &sim.ps.kind);
            let t = Instant::now();
            let pairs: usize = (0..pos.len())
                .into_par_iter()
                .with_max_len(256)
                .map_init(Scratch::new, |buf, i| {
                    let mut c = 0usize;
                    if !kind[i].is_solid() {
                        grid.for_each_neighbour_in(buf, pos, i, |_, _, r2| {
                            c += usize::from(r2 > 0.0)
                        });
                    }
                    c
                })
                .sum();
            let s = t.elapsed().as_secs_f64();
            best[k] = best[k].min(s * 1e9 / pairs.max(1) as f64);
        }
    }
    sim.grid.set_lanes(own);
    sim.grid.forget_pairs();
    sets.iter()
        .map(|l| l.name().to_string())
        .zip(best)
        .collect()
}
