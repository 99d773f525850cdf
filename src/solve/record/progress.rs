//! The run loop's progress: a bar on a terminal, a log line every tenth of the run (target
//! `runup::progress`, shown without `-v` off a terminal), and the path of the last good state.

use crate::io::snapshots::Snapshots;
use crate::solve::checkpoint::LoopState;
use crate::solve::Simulation;
use indicatif::{ProgressBar, ProgressStyle};
use std::time::Instant;

/// The newest state on disk: the checkpoint, else the last snapshot.
pub(in crate::solve) fn last_good_state(
    dir: Option<&std::path::Path>,
    snaps: Option<&Snapshots>,
) -> String {
    let cp = dir
        .map(|d| d.join(crate::solve::checkpoint::FILE))
        .filter(|p| p.exists());
    cp.or_else(|| snaps.and_then(|s| s.last_path()))
        .map(|p| p.display().to_string())
        .unwrap_or_else(|| "none written (no output directory)".into())
}

/// Progress of one run from its first step (or its resume).
pub(in crate::solve) struct Progress {
    bar: ProgressBar,
    started: Instant,
    step0: u64,
    t0: f64,
    end: f64,
    root: bool,
}

impl Progress {
    /// Starts the clock; the bar shows when `show` and stderr is a terminal.
    pub fn start<const D: usize>(show: bool, sim: &Simulation<D>, end: f64) -> Self {
        let bar = if show {
            let bar = ProgressBar::new(1000);
            bar.set_style(
                ProgressStyle::with_template("{bar:30} {percent:>3}% ETA {eta} {msg}")
                    .unwrap_or_else(|_| ProgressStyle::default_bar()),
            );
            tracing::info!(target: "runup::progress", end_time = end, "solving");
            bar
        } else {
            ProgressBar::hidden()
        };
        Self {
            bar,
            started: Instant::now(),
            step0: sim.step,
            t0: sim.time,
            end,
            root: sim.is_root(),
        }
    }

    /// After a step: the log line at each tenth of the run (rank 0), the bar every 50 steps.
    pub fn update<const D: usize>(&self, sim: &Simulation<D>, st: &mut LoopState) {
        let (end, eps) = (self.end, 1e-12 * self.end);
        if sim.time >= st.next_log * end && self.root {
            // The bar is hidden off a terminal (CI, mpirun): progress also goes to the log.
            let el = self.started.elapsed().as_secs_f64();
            let frac = (sim.time - self.t0) / (end - self.t0).max(eps);
            tracing::info!(
                target: "runup::progress",
                t = sim.time,
                steps = sim.step,
                steps_per_s = (sim.step - self.step0) as f64 / el.max(1e-9),
                eta_s = el * (1.0 - frac) / frac.max(1e-9),
                dt = sim.last_dt.map_or(0.0, |d| d.value),
                limit = ?sim.last_dt.map(|d| d.limited_by),
                "progress {:.0} %",
                frac * 100.0
            );
            st.next_log += 0.1;
        }
        if sim.step.is_multiple_of(50) {
            let el = self.started.elapsed().as_secs_f64();
            self.bar.set_position((sim.time / end * 1000.0) as u64);
            self.bar.set_message(format!(
                "t = {:.4} s, {} steps, {:.0} steps/s, dt {:.2e} ({:?})",
                sim.time,
                sim.step,
                (sim.step - self.step0) as f64 / el.max(1e-9),
                sim.last_dt.map_or(0.0, |d| d.value),
                sim.last_dt.map(|d| d.limited_by)
            ));
        }
    }

    /// Leaves the bar as it stands (the run stopped).
    pub fn abandon(&self) {
        self.bar.abandon();
    }

    /// Clears the bar; the wall time of the loop, s.
    pub fn finish(&self) -> f64 {
        self.bar.finish_and_clear();
        self.started.elapsed().as_secs_f64()
    }
}
