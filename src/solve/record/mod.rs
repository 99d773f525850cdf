//! What a run records as it goes: probes and their CSV, the run-up line, the gauges and
//! hazard fields, the loads on bodies (`forces.rs`), the samples of the budget, snapshots and
//! checkpoints on their schedule (`recorder.rs`), and the progress log.

pub mod forces;
pub mod hazard_run;
mod map_meta;
pub mod probe_csv;
pub mod probes;
pub(crate) mod progress;
pub(crate) mod recorder;
pub mod runup_line;
pub(crate) mod sample;
