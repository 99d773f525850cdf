//! Restarting a run: the checkpoint file and the identity that ties it to its scene, a
//! decomposed run's parts, and the in-memory rollback of `--on-instability halve-dt`
//! (docs/decisions.md "Hazard fields, gauges, checkpoints", "Stability monitor").

pub mod checkpoint;
mod framed;
pub mod identity;
pub mod part;
pub mod parts;
pub(crate) mod rollback;
