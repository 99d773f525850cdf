//! Stability monitor, checked at every probe sample (docs/numerics.md "Source term and α", "Time
//! step limits"): mechanical energy must not grow in an unforced scene (gravity and viscosity only
//! take energy out), the mean interior density must stay near ρ0, and no more than 1 % of the fluid
//! may be found inside a solid in one step (before the non-penetration pass projects it out).
//! Non-finite values are caught every step by the step itself.
//!
//! `--on-instability halve-dt` keeps the state of the last sample that passed and, on a
//! violation, goes back to it with half the step (at most [`MAX_RETRIES`] times, one rank).

use super::{Simulation, SolveError};
use crate::particles::ParticleKind;
use crate::scene::Scene;

/// Halvings before a run gives up.
pub const MAX_RETRIES: u32 = 4;

/// What a run does when the monitor trips.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum OnInstability {
    /// Stop with a named error (default).
    #[default]
    Stop,
    /// Go back to the last good sample and halve Δt.
    HalveDt,
}

/// The monitor's bounds and reference.
#[derive(Clone, Debug)]
pub struct Monitor {
    /// Energy may grow by this share of M g H over its start value (unforced scenes). 0.05.
    pub energy_tol: f64,
    /// |mean interior ρ/ρ0 − 1| limit. 0.05.
    pub density_tol: f64,
    /// Share of the fluid found inside solids in one step. 0.01.
    pub penetration_tol: f64,
    /// The scene adds energy (inflow, wavemaker, sources): no energy bound.
    forced: bool,
    /// (E0, M g H) at the first sample, J.
    reference: Option<(f64, f64)>,
    depth: f64,
    gravity: f64,
}

impl Monitor {
    /// The monitor of `scene`.
    pub fn new(scene: &Scene) -> Self {
        Self {
            energy_tol: 0.05,
            density_tol: 0.05,
            penetration_tol: 0.01,
            forced: scene.inflow.is_some() || scene.wavemaker.is_some() || !scene.source.is_empty(),
            reference: None,
            depth: scene.max_depth().max(scene.spacing),
            gravity: scene.scheme.gravity,
        }
    }

    /// Checks the state of `sim` at a sample with kinetic energy `ke` (J) and mean interior
    /// density `rho_ratio` (collective: every rank calls it). Returns the largest share of a
    /// limit used (a state below ½ is kept as the one to go back to).
    pub fn check<const D: usize>(
        &mut self,
        sim: &Simulation<D>,
        ke: f64,
        rho_ratio: f64,
    ) -> Result<f64, SolveError> {
        let core = sim.scheme.core();
        let (m, g) = (core.mass, self.gravity);
        let mut s = [0.0, 0.0];
        for i in 0..sim.ps.len() {
            if sim.ps.kind[i] == ParticleKind::Fluid && !core.is_ghost(i) {
                s[0] += m * g * sim.ps.pos[i][D - 1];
                s[1] += m;
            }
        }
        sim.sum_all(&mut s);
        let e = ke + s[0];
        let (e0, scale) = *self
            .reference
            .get_or_insert((e, (s[1] * g * self.depth).max(f64::MIN_POSITIVE)));
        let fail = |quantity, value, limit, remedy| {
            let dt = sim.last_dt.map_or(0.0, |d| d.value);
            Err(SolveError::Unstable {
                step: sim.step,
                time: sim.time,
                quantity,
                value,
                limit,
                dt,
                g_number: g * dt * dt / core.spacing,
                ma_eff: sim.report.u_max * dt * core.lattice_diag.sqrt(),
                remedy,
                last_good: String::new(),
            })
        };
        if !self.forced && (e - e0) / scale > self.energy_tol {
            return fail(
                "mechanical energy growth (E − E0)/(M g H)",
                (e - e0) / scale,
                self.energy_tol,
                "lower Δt (scheme.dt.factor, dt.ma_eff, dt.gravity_number with dt.gravity_law = \"fixed\") or alpha",
            );
        }
        let growth = if self.forced { 0.0 } else { (e - e0) / scale };
        let used = (growth / self.energy_tol).max((rho_ratio - 1.0).abs() / self.density_tol);
        // Particles found inside a solid in the last step (before they were projected out).
        let inside = sim.report.penetration.inside as f64 / s[1].max(m) * m;
        if inside > self.penetration_tol {
            return fail(
                "share of the fluid found inside solids in one step",
                inside,
                self.penetration_tol,
                "lower Δt (dt.cfl, dt.ma_eff); check fluid placed inside solids",
            );
        }
        if (rho_ratio - 1.0).abs() > self.density_tol {
            log_density_extremes(sim);
            return fail(
                "mean interior density deviation |ρ/ρ0 − 1|",
                (rho_ratio - 1.0).abs(),
                self.density_tol,
                "lower Δt or raise scheme sweeps; check fluid placed inside solids",
            );
        }
        Ok(used)
    }
}

/// Logs where the interior density is furthest from ρ0 (this rank's particles): the count
/// of interior particles and the three most deviating, for the reader of a density stop.
fn log_density_extremes<const D: usize>(sim: &Simulation<D>) {
    let core = sim.scheme.core();
    let rho0 = core.params.rho0;
    let mut v: Vec<(f64, usize)> = (0..sim.ps.len())
        .filter(|&i| {
            sim.ps.kind[i] == ParticleKind::Fluid
                && !core.is_ghost(i)
                && core.flags.get(i).is_some_and(|&f| f == 0)
        })
        .map(|i| ((sim.ps.rho[i] / rho0 - 1.0).abs(), i))
        .collect();
    let n = v.len();
    v.sort_by(|a, b| b.0.total_cmp(&a.0));
    for &(_, i) in v.iter().take(3) {
        tracing::warn!(
            interior = n,
            id = sim.ps.id[i],
            rho_ratio = sim.ps.rho[i] / rho0,
            pos = ?sim.ps.pos[i],
            pressure = sim.ps.p[i],
            "interior density extreme"
        );
    }
}

/// One `--on-instability halve-dt` rollback.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct Halving {
    /// Time at which the monitor (or the non-finite check) tripped, s.
    pub failed_at: f64,
    /// Time of the state gone back to, s.
    pub back_to: f64,
    /// The step that state takes with the multiplier before this halving, s.
    pub dt_before: f64,
    /// The first step taken after the rollback that no output time shortened, s (NaN: none
    /// yet).
    pub dt_after: f64,
    /// The Δt multiplier from now on (½, ¼, …).
    pub dt_scale: f64,
}

/// `e` with its last good state named as the one kept in memory at `t` (s).
pub fn in_memory(mut e: SolveError, t: f64) -> SolveError {
    if let SolveError::NonFinite { last_good, .. } | SolveError::Unstable { last_good, .. } = &mut e
    {
        *last_good = format!("the state kept in memory at t = {t:.6} s");
    }
    e
}

#[cfg(test)]
mod tests {
    use super::super::sample::{probe_grounds, take_sample};
    use super::super::Simulation;
    use crate::scene::Scene;

    /// A rollback restores a state whose monitor quantities (interior density,
    /// volume, kinetic energy, probes, penetration) equal those sampled when it was kept (sums
    /// to round-off, see below).
    #[test]
    fn a_restored_state_samples_as_it_did_when_kept() {
        let text = "dim = 2\nspacing = 0.0146\nend_time = 0.3\nprobe_interval = 0.005\n\
            [tank]\nlo = [0.0, 0.0, 0.0]\nhi = [0.584, 0.0, 0.438]\n\
            [[water]]\nlo = [0.0, 0.0, 0.0]\nhi = [0.146, 0.0, 0.292]\n\
            [[probe]]\nkind = \"front\"\nname = \"front\"\n";
        let dir = tempfile::tempdir().unwrap();
        let scene = Scene::parse_in(text, dir.path()).unwrap();
        scene.validate().unwrap();
        let (mut sim, _) = Simulation::<2>::from_scene(&scene).unwrap();
        for _ in 0..40 {
            sim.advance(f64::INFINITY).unwrap();
        }
        let grounds = probe_grounds(&scene, &sim);
        let kept = take_sample(&scene, &sim, &grounds);
        let inside = sim.report.penetration.inside;
        let dt = sim.next_dt(f64::INFINITY).value;
        let state = sim.capture().unwrap();
        for _ in 0..30 {
            sim.advance(f64::INFINITY).unwrap();
        }
        sim.restore(state);
        let again = take_sample(&scene, &sim, &grounds);
        let v = |s: &super::super::sample::Sample| {
            let mut v = vec![s.t, s.u_max, s.volume.volume, s.volume.kinetic_energy];
            v.push(s.volume.mean_interior_density);
            v.extend(&s.probes);
            v
        };
        // Equal to round-off: the restore sorts the particles by (cell, id) at their present
        // positions, the kept state was in the order of its step's sort (before that step moved
        // them), so the sums of a sample run in another order; maxima, time and probes are
        // exact. (The broken restore read 15.8 % against 0.6 %.)
        for (k, (a, b)) in v(&kept).iter().zip(v(&again)).enumerate() {
            assert!(
                (a - b).abs() <= 1e-12 * a.abs().max(1e-300),
                "quantity {k}: {a} vs {b}"
            );
        }
        assert_eq!(kept.t, again.t);
        assert_eq!(kept.u_max, again.u_max);
        assert_eq!(kept.probes, again.probes);
        assert_eq!(sim.report.penetration.inside, inside);
        assert_eq!(sim.next_dt(f64::INFINITY).value, dt);
    }

    /// Two bugs behind the Monai stops (t = 3.45 s and 4.9 s). An inflow that removes
    /// particles after the step left the surface flags of the step's density pass shifted
    /// against the particles, so the monitor's mean interior density (flags == 0) read thin
    /// particles as interior; and a column that came in at the plane was placed on the fluid
    /// drifting back with it. Every fluid particle's thin flag must agree with its own density
    /// after each step, while the buffer draws water out (u < 0 removes rows and brings columns in
    /// at the plane), and no column comes in on top of fluid that drifted back across the plane.
    #[test]
    fn flags_stay_with_their_particles_when_the_inflow_removes_some() {
        use crate::particles::ParticleKind;
        use crate::sph::core::FLAG_THIN;
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("s.txt"), "0 0\n0.5 -0.02\n").unwrap();
        let text = "dim = 2\nspacing = 0.01\nend_time = 1\nprobe_interval = 0.01\n\
            [tank]\nlo = [0.0, 0.0, 0.0]\nhi = [0.4, 0.0, 0.3]\n\
            [[water]]\nlo = [0.05, 0.0, 0.0]\nhi = [0.4, 0.0, 0.1]\n\
            [inflow]\nx = 0.05\neta = 0.1\nseries = \"s.txt\"\nhold_last = true\n";
        let scene = Scene::parse_in(text, dir.path()).unwrap();
        scene.validate().unwrap();
        let (mut sim, counts) = Simulation::<2>::from_scene(&scene).unwrap();
        let (mut checked, mut removed, mut densest) = (0, false, 0.0f64);
        for _ in 0..1500 {
            let before = sim.ps.len();
            sim.advance(f64::INFINITY).unwrap();
            removed |= sim.ps.len() < before;
            let core = sim.scheme.core();
            let thin = crate::sph::core::THIN_DENSITY * core.params.rho0;
            for i in 0..sim.ps.len().min(core.flags.len()) {
                if sim.ps.kind[i] == ParticleKind::Fluid {
                    densest = densest.max(sim.ps.rho[i] / core.params.rho0);
                    let flagged = core.flags[i] & FLAG_THIN != 0;
                    assert_eq!(
                        flagged,
                        sim.ps.rho[i] < thin,
                        "particle {i} at step {}",
                        sim.step
                    );
                    checked += 1;
                }
            }
        }
        assert!(
            removed,
            "the buffer removed nothing ({} fluid at start)",
            counts[0]
        );
        assert!(checked > 0);
        // Columns that come in at the plane do not land on fluid that drifted back: measured
        // 1.12 ρ0 at most (fluid half a spacing from a new column), 2.16 ρ0 when the column
        // was placed on the returning fluid (before the fix; Monai stopped at 1.43 ρ0).
        assert!(
            densest < 1.3,
            "fluid density up to {densest} ρ0 at the inflow plane"
        );
    }
}
