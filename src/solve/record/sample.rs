//! Probe samples of a run: probe values, volume diagnostics, largest speed, mass budget.

use crate::particles::ParticleKind;
use crate::scene::Scene;
use crate::solve::probes::{finish, finish_volume, partial, volume_partial, Combine, VolumeStats};
use crate::solve::Simulation;

/// One probe sample.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Sample {
    /// Time, s.
    pub t: f64,
    /// Probe values in scene order.
    pub probes: Vec<f64>,
    /// Volume diagnostics.
    pub volume: VolumeStats,
    /// Largest fluid speed, m/s.
    pub u_max: f64,
    /// Fluid mass in the domain, out through outlets, in through inflows, kg.
    pub mass: crate::forcing::outlet::MassBudget,
}

/// The ground under each water-level probe (0 for the other probes), m, over all ranks.
pub(in crate::solve) fn probe_grounds<const D: usize>(
    scene: &Scene,
    sim: &Simulation<D>,
) -> Vec<f64> {
    scene
        .probe
        .iter()
        .map(|p| match p {
            crate::scene::ProbeSpec::Level { at, .. } => {
                let x = crate::math::from_xyz::<D>(*at);
                let g = crate::solve::probes::ground_at(&sim.all_particles(), &x, scene.spacing);
                let g = sim.max_all(g);
                if g.is_finite() {
                    g
                } else {
                    // No solid column under the point: the tank floor.
                    scene.tank.lo[2]
                }
            }
            _ => 0.0,
        })
        .collect()
}

pub(in crate::solve) fn take_sample<const D: usize>(
    scene: &Scene,
    sim: &Simulation<D>,
    grounds: &[f64],
) -> Sample {
    let core = sim.scheme.core();
    let u_max = sim
        .ps
        .vel
        .iter()
        .zip(&sim.ps.kind)
        .enumerate()
        .filter(|(i, (_, k))| **k == ParticleKind::Fluid && !core.is_ghost(*i))
        .map(|(_, (u, _))| crate::math::norm(u))
        .fold(0.0, f64::max);
    // Partials of every probe, then one sum and one max over ranks for all of them.
    let parts: Vec<([f64; 2], Combine)> = scene
        .probe
        .iter()
        .map(|p| partial(p, &sim.ps, &sim.grid, core, &sim.geom))
        .collect();
    let mut sums: Vec<f64> = parts
        .iter()
        .flat_map(|(v, c)| if *c == Combine::Sum { *v } else { [0.0; 2] })
        .collect();
    sums.extend(volume_partial(&sim.ps, core));
    sim.sum_all(&mut sums);
    let probes = scene
        .probe
        .iter()
        .zip(&parts)
        .enumerate()
        .map(|(k, (spec, (v, c)))| {
            let v = match c {
                Combine::Sum => [sums[2 * k], sums[2 * k + 1]],
                Combine::Max => [sim.max_all(v[0]), 0.0],
            };
            finish(spec, v) + grounds[k]
        })
        .collect();
    let n = sums.len();
    Sample {
        t: sim.time,
        probes,
        volume: finish_volume([sums[n - 4], sums[n - 3], sums[n - 2], sums[n - 1]]),
        u_max: sim.max_all(u_max),
        mass: sim.mass_budget(),
    }
}
