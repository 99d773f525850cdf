//! Restarting a run: the checkpoint file and the identity that ties it to its scene, and the
//! in-memory rollback of `--on-instability halve-dt` (docs/decisions.md "Hazard fields,
//! gauges, checkpoints", "Stability monitor").

pub mod checkpoint;
pub mod identity;
pub(crate) mod rollback;
