//! Error metrics of the verification cases.

use crate::particles::ParticleKind;
use crate::solve::RunResult;

/// Hydrostatic-tank errors (docs/numerics.md "Verification").
#[derive(Clone, Copy, Debug)]
pub struct HydroErrors {
    /// L2 of (P − ρ0 g (H − z))/(ρ0 g H) over non-surface fluid, mean over the last 20 % of
    /// samples (the field still rings by ±0.3 % of L2 at t = 1 s: a single snapshot reads
    /// the phase of that ringing).
    pub l2: f64,
    /// The same at the last step alone.
    pub l2_end: f64,
    /// L∞ of the same.
    pub linf: f64,
    /// Bottom probe over ρ0 g (H − d/2), mean over the last 20 % of samples.
    pub bottom_ratio: f64,
    /// |V_end / V_0 − 1|.
    pub volume_drift: f64,
    /// Mean interior ρ/ρ0 − 1 at the end.
    pub density_drift: f64,
    /// Largest fluid speed over the second half of the run, over √(gH).
    pub spurious_speed: f64,
}

/// Computes the hydrostatic errors for water `depth` (m).
pub fn hydrostatic_errors<const D: usize>(r: &RunResult<D>, depth: f64) -> HydroErrors {
    let p = &r.sim.scheme.core().params;
    let (rho0, g) = (p.rho0, p.gravity);
    let scale = rho0 * g * depth;
    let ps = &r.sim.ps;
    let (mut e2, mut einf, mut n) = (0.0, 0.0f64, 0usize);
    for i in 0..ps.len() {
        if ps.kind[i] == ParticleKind::Fluid && r.sim.scheme.core().flags[i] == 0 {
            let e = (ps.p[i] - rho0 * g * (depth - ps.pos[i][D - 1])) / scale;
            e2 += e * e;
            einf = einf.max(e.abs());
            n += 1;
        }
    }
    let s = &r.samples;
    let tail = &s[s.len() * 4 / 5..];
    let d = r.sim.scheme.core().spacing;
    let bottom = tail.iter().map(|x| x.probes[0]).sum::<f64>() / tail.len() as f64;
    let l2_end = (e2 / n.max(1) as f64).sqrt();
    let l2 = if s[0].probes.len() > 1 {
        tail.iter().map(|x| x.probes[1]).sum::<f64>() / tail.len() as f64
    } else {
        l2_end
    };
    let t_end = s.last().map_or(0.0, |x| x.t);
    HydroErrors {
        l2,
        l2_end,
        linf: einf,
        bottom_ratio: bottom / (rho0 * g * (depth - 0.5 * d)),
        volume_drift: (s.last().map_or(0.0, |x| x.volume.volume) / s[0].volume.volume - 1.0).abs(),
        density_drift: s
            .last()
            .map_or(0.0, |x| x.volume.mean_interior_density - 1.0),
        spurious_speed: s
            .iter()
            .filter(|x| x.t >= 0.5 * t_end)
            .map(|x| x.u_max)
            .fold(0.0, f64::max)
            / (g * depth).sqrt(),
    }
}

/// Surge-front errors against a reference series.
#[derive(Clone, Copy, Debug)]
pub struct FrontErrors {
    /// RMS of Z_sim − Z_ref over the reference points with T ≤ t_max.
    pub rms: f64,
    /// Largest relative lead (Z_sim − Z_ref)/Z_ref.
    pub max_lead: f64,
    /// Reference points used.
    pub points: usize,
}

/// Linear interpolation of a sorted series at `x` (clamped at the ends).
pub fn interp(series: &[(f64, f64)], x: f64) -> f64 {
    match series.iter().position(|p| p.0 >= x) {
        Some(0) => series[0].1,
        Some(k) => {
            let (a, b) = (series[k - 1], series[k]);
            a.1 + (b.1 - a.1) * (x - a.0) / (b.0 - a.0)
        }
        None => series.last().map_or(f64::NAN, |p| p.1),
    }
}

/// Compares a simulated (T, Z) series with reference points up to `t_max`.
pub fn front_errors(sim: &[(f64, f64)], reference: &[(f64, f64)], t_max: f64) -> FrontErrors {
    let (mut s2, mut lead, mut n) = (0.0, f64::NEG_INFINITY, 0);
    for &(t, z) in reference.iter().filter(|p| p.0 <= t_max) {
        let e = interp(sim, t) - z;
        s2 += e * e;
        lead = lead.max(e / z);
        n += 1;
    }
    FrontErrors {
        rms: (s2 / n.max(1) as f64).sqrt(),
        max_lead: lead,
        points: n,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn front_errors_of_a_shifted_series() {
        let reference = [(0.0, 1.0), (1.0, 2.0), (2.0, 4.0), (3.5, 9.0)];
        let sim: Vec<(f64, f64)> = (0..=40)
            .map(|k| (k as f64 * 0.1, 1.5 + k as f64 * 0.1))
            .collect();
        let e = front_errors(&sim, &reference, 3.0);
        assert_eq!(e.points, 3);
        // Errors 0.5, 0.5, −0.5.
        assert!((e.rms - 0.5).abs() < 1e-12);
        assert!((e.max_lead - 0.5).abs() < 1e-12);
    }
}
