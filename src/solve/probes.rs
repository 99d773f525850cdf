//! Probes (pressure at a point, water height, surge front) and volume diagnostics.

use crate::math::{from_xyz, Vector};
use crate::neighbour::CellGrid;
use crate::particles::{ParticleKind, ParticleSet};
use crate::scene::ProbeSpec;
use crate::sph::core::SphCore;
use crate::sph::kernel::Kernel;

/// Samples one probe on the current state.
pub fn sample<const D: usize>(
    spec: &ProbeSpec,
    ps: &ParticleSet<D>,
    grid: &CellGrid<D>,
    scheme: &SphCore<D>,
) -> f64 {
    match spec {
        ProbeSpec::Pressure { at, .. } => {
            shepard_pressure(ps, grid, &scheme.kernel, &from_xyz(*at))
        }
        ProbeSpec::Height { at, .. } => water_height(ps, &from_xyz::<D>(*at), scheme.spacing),
        ProbeSpec::Front { .. } => surge_front(ps, scheme),
    }
}

/// Shepard-interpolated fluid pressure at `x`, Pa (0 where no fluid is within the support).
pub fn shepard_pressure<const D: usize>(
    ps: &ParticleSet<D>,
    grid: &CellGrid<D>,
    kernel: &Kernel,
    x: &Vector<D>,
) -> f64 {
    let (mut sp, mut sw) = (0.0, 0.0);
    grid.for_each_near(&ps.pos, x, |j, _, r2| {
        if ps.kind[j] == ParticleKind::Fluid {
            let w = kernel.w(r2.sqrt());
            sp += w * ps.p[j];
            sw += w;
        }
    });
    if sw > 0.0 {
        sp / sw
    } else {
        0.0
    }
}

/// Water depth at horizontal position `x` (m): the fluid volume over the probe per unit plan
/// area, Σ d^D Π_a max(0, 1 − |x_a − x_i,a|/d) / d^(D−1). The tent weights sum to one on
/// the lattice, so a settled column of n particles reads n·d; a detached splash adds only its
/// own volume instead of lifting the reading to its height (as a top-of-highest-particle
/// reading would). 0 when dry.
pub fn water_height<const D: usize>(ps: &ParticleSet<D>, x: &Vector<D>, d: f64) -> f64 {
    let mut sum = 0.0;
    for (p, k) in ps.pos.iter().zip(&ps.kind) {
        if *k != ParticleKind::Fluid {
            continue;
        }
        let mut w = 1.0;
        for a in 0..D - 1 {
            w *= (1.0 - (p[a] - x[a]).abs() / d).max(0.0);
        }
        sum += w;
    }
    sum * d
}

/// Surge front: the largest x of a fluid particle that is not isolated (has at least the
/// scheme's minimum neighbour count), m.
pub fn surge_front<const D: usize>(ps: &ParticleSet<D>, scheme: &SphCore<D>) -> f64 {
    let nmin = (0.3 * scheme.lattice_neighbours() as f64) as u16;
    let mut x = f64::NEG_INFINITY;
    for i in 0..ps.len() {
        if ps.kind[i] == ParticleKind::Fluid && scheme.neighbours.get(i).is_none_or(|&n| n >= nmin)
        {
            x = x.max(ps.pos[i][0]);
        }
    }
    x
}

/// Volume and density diagnostics of the fluid.
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct VolumeStats {
    /// Fluid volume Σ m/ρ_i over interior particles + m/ρ0 over surface particles, m^D.
    pub volume: f64,
    /// Mean ρ/ρ0 over interior (non-surface) fluid.
    pub mean_interior_density: f64,
    /// Kinetic energy ½ Σ m |u|², J (per unit length in 2-D).
    pub kinetic_energy: f64,
}

/// Computes the volume diagnostics from the last density pass.
pub fn volume_stats<const D: usize>(ps: &ParticleSet<D>, scheme: &SphCore<D>) -> VolumeStats {
    let rho0 = scheme.params.rho0;
    let m = scheme.mass;
    let (mut v, mut sr, mut n, mut ke) = (0.0, 0.0, 0usize, 0.0);
    for i in 0..ps.len() {
        if ps.kind[i] != ParticleKind::Fluid {
            continue;
        }
        let interior = scheme.flags.get(i).is_some_and(|&f| f == 0);
        if interior {
            v += m / ps.rho[i];
            sr += ps.rho[i] / rho0;
            n += 1;
        } else {
            v += m / rho0;
        }
        ke += 0.5 * m * crate::math::norm2(&ps.vel[i]);
    }
    VolumeStats {
        volume: v,
        mean_interior_density: if n > 0 { sr / n as f64 } else { 1.0 },
        kinetic_energy: ke,
    }
}
