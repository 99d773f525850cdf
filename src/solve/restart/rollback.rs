//! The rollback of `on_instability = "halve-dt"` (docs/decisions.md "Stability monitor"): a
//! state kept in memory while the monitor has margin, and on a failed step the way back to
//! it with every Δt limit halved, at most `MAX_RETRIES` times.

use crate::solve::checkpoint::{LoopState, SimState};
use crate::solve::monitor::{in_memory, Halving, OnInstability, MAX_RETRIES};
use crate::solve::{Simulation, SolveError};

/// The kept state and the halvings so far.
pub(in crate::solve) struct Rollback {
    enabled: bool,
    good: Option<(SimState, LoopState)>,
    retries: u32,
    /// Each halving: when it failed, where it went back to, Δt before and after.
    pub halvings: Vec<Halving>,
}

impl Rollback {
    /// Enabled by `halve-dt` on a serial run (a decomposed run stops instead).
    pub fn new<const D: usize>(on: OnInstability, sim: &Simulation<D>) -> Self {
        Self {
            enabled: on == OnInstability::HalveDt && sim.dist.is_none(),
            good: None,
            retries: 0,
            halvings: Vec::new(),
        }
    }

    /// Keeps the state (with `ls`, the loop state to go back to) while the monitor has used
    /// less than half its margin (`used`).
    pub fn keep<const D: usize>(
        &mut self,
        sim: &Simulation<D>,
        used: f64,
        ls: impl FnOnce() -> LoopState,
    ) {
        if used < 0.5 && self.enabled {
            let ls = ls();
            self.good = sim.capture().map(|c| (c, ls));
        }
    }

    /// After a step: the first step after a rollback that was not shortened to meet an
    /// output time gives the halving's Δt after.
    pub fn note_step<const D: usize>(&mut self, sim: &Simulation<D>, failed: &Option<SolveError>) {
        if let Some(h) = self.halvings.last_mut().filter(|h| h.dt_after.is_nan()) {
            match (failed, sim.last_dt) {
                (None, Some(d)) if d.limited_by != crate::sph::timestep::DtLimit::Output => {
                    h.dt_after = d.value;
                    tracing::info!(dt = d.value, limit = ?d.limited_by, "first step after the rollback");
                }
                _ => {}
            }
        }
    }

    /// On an unstable or non-finite step: restores the kept state with every Δt limit halved
    /// and returns its loop state; `None` when there is none to go back to (or too many
    /// retries), and the run stops with `e`.
    pub fn recover<const D: usize>(
        &mut self,
        sim: &mut Simulation<D>,
        e: SolveError,
    ) -> Result<LoopState, SolveError> {
        let failed_time = sim.time;
        let unstable = matches!(
            e,
            SolveError::NonFinite { .. } | SolveError::Unstable { .. }
        );
        let Some((ss, ls)) = self
            .good
            .clone()
            .filter(|_| unstable && self.retries < MAX_RETRIES)
        else {
            return Err(e);
        };
        self.retries += 1;
        sim.restore(ss);
        // The step the restored state takes with the old multiplier, then halved.
        let dt_before = sim.next_dt(f64::INFINITY).value;
        sim.dt_scale *= 0.5;
        tracing::warn!(
            retry = self.retries,
            back_to = sim.time,
            dt_before,
            dt_scale = sim.dt_scale,
            "{}: going back to the state kept in memory at t = {:.6} s with every Δt \
             limit × {}",
            in_memory(e, sim.time),
            sim.time,
            sim.dt_scale
        );
        self.halvings.push(Halving {
            failed_at: failed_time,
            back_to: sim.time,
            dt_before,
            dt_after: f64::NAN,
            dt_scale: sim.dt_scale,
        });
        Ok(ls)
    }
}
