//! Wall-clock time per phase of the step, summed over steps (the bench's per-phase breakdown).
//! One `Instant::now()` per phase per step: nanoseconds against milliseconds of work.

use serde::Serialize;
use std::time::{Duration, Instant};

/// A phase of the time step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// Cell binning, counting sort and the reorder of every particle array (and the
    /// neighbour lists of the step where they are kept).
    Sort,
    /// Summation density, surface flags and eddy viscosity (step 1, one neighbour pass).
    Density,
    /// Viscous predictor u* (step 2, one neighbour pass).
    Predict,
    /// Neumann wall/dummy pressures (steps 4 and 6: passes over the solids next to fluid).
    Walls,
    /// The explicit pressure sweep with the source (step 5, one neighbour pass).
    Sweep,
    /// Corrector and position update (steps 7–8, one neighbour pass).
    Correct,
    /// Non-penetration, non-finite check, Δt, forcing and the rest of the step.
    Other,
}

const ALL: [Phase; 7] = [
    Phase::Sort,
    Phase::Density,
    Phase::Predict,
    Phase::Walls,
    Phase::Sweep,
    Phase::Correct,
    Phase::Other,
];

impl Phase {
    /// Name as written in JSON.
    pub fn name(self) -> &'static str {
        match self {
            Phase::Sort => "sort_reorder",
            Phase::Density => "density",
            Phase::Predict => "predictor",
            Phase::Walls => "wall_pressure",
            Phase::Sweep => "sweep",
            Phase::Correct => "corrector",
            Phase::Other => "other",
        }
    }
}

/// Accumulated time per phase.
#[derive(Clone, Debug, Default)]
pub struct PhaseTimes {
    total: [Duration; 7],
}

impl PhaseTimes {
    /// Adds the time since `start` to `phase` and returns now (the next phase's start).
    #[inline]
    pub fn lap(&mut self, phase: Phase, start: Instant) -> Instant {
        let now = Instant::now();
        self.total[phase as usize] += now - start;
        now
    }

    /// Seconds spent in `phase` so far.
    pub fn seconds(&self, phase: Phase) -> f64 {
        self.total[phase as usize].as_secs_f64()
    }

    /// Zeroes every phase.
    pub fn reset(&mut self) {
        self.total = Default::default();
    }

    /// (name, seconds) of every phase.
    pub fn breakdown(&self) -> Vec<PhaseSeconds> {
        ALL.iter()
            .map(|&p| PhaseSeconds {
                phase: p.name(),
                seconds: self.seconds(p),
            })
            .collect()
    }
}

/// Seconds of one phase.
#[derive(Clone, Debug, Serialize)]
pub struct PhaseSeconds {
    /// Phase name ([`Phase::name`]).
    pub phase: &'static str,
    /// Wall-clock seconds.
    pub seconds: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn laps_add_up_per_phase() {
        let mut t = PhaseTimes::default();
        let s = Instant::now();
        std::thread::sleep(Duration::from_millis(5));
        let s = t.lap(Phase::Density, s);
        t.lap(Phase::Sweep, s);
        assert!(t.seconds(Phase::Density) >= 0.005);
        assert!(t.seconds(Phase::Sweep) < t.seconds(Phase::Density));
        assert_eq!(t.breakdown().len(), 7);
        t.reset();
        assert_eq!(t.seconds(Phase::Density), 0.0);
    }
}
