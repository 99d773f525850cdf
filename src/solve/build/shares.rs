//! Passes over a terrain scene's rows shared by the ranks: each walks a run of the rows
//! holding about its share of the particles, and rank 0 folds what they found, so that the
//! census's digest and the blocks' loads for the split take one rank a share of the scene,
//! not the whole (docs/decisions.md "Scaling model").

use super::super::dist::DecomposeError;
use crate::parallel::Comm;
use crate::particles::ParticleKind;
use crate::scene::{build_rows_where, RowTable, Scene};
use serde::{de::DeserializeOwned, Serialize};

/// Offers `f` every particle of this rank's run of `table`'s rows ([`RowTable::shares`]),
/// with its identifier in the whole scene; the beaches, which a build of any rows makes
/// whole, on rank 0 alone. Over all ranks each particle of the scene is offered once. On
/// the ground, rank 0 first hands each run the fill's carry into its first row. Collective.
pub(super) fn walk_share<const D: usize>(
    scene: &Scene,
    table: &mut RowTable,
    comm: &dyn Comm,
    f: &mut dyn FnMut(&[f64; D], ParticleKind, u32),
) -> Result<(), DecomposeError> {
    let starts = table.shares(comm.size());
    super::share_carries::<D>(scene, table, &starts, comm)?;
    let r = comm.rank();
    let rows = starts[r]..starts.get(r + 1).copied().unwrap_or(table.rows());
    let beaches = table.beaches();
    build_rows_where::<D>(scene, table, rows, &mut |x, k, id| {
        if r == 0 || !beaches.contains(&id) {
            f(x, k, id);
        }
        false
    });
    Ok(())
}

/// Every rank's `part` (or the error its pass met), folded on rank 0 in rank order by
/// `merge`: the whole on rank 0, none on the others. Collective.
pub(super) fn gather_fold<T: Serialize + DeserializeOwned>(
    comm: &dyn Comm,
    part: Result<T, String>,
    merge: impl Fn(&mut T, T),
) -> Option<Result<T, String>> {
    let bytes = bincode::serialize(&part).unwrap_or_default();
    let all = comm.gather(&bytes)?;
    let mut whole: Option<T> = None;
    for (q, b) in all.iter().enumerate() {
        let p = bincode::deserialize::<Result<T, String>>(b)
            .map_err(|e| format!("rank {q}'s share: {e}"))
            .and_then(|p| p);
        match (p, whole.as_mut()) {
            (Err(e), _) => return Some(Err(e)),
            (Ok(p), Some(w)) => merge(w, p),
            (Ok(p), None) => whole = Some(p),
        }
    }
    Some(whole.ok_or_else(|| "no rank sent its share".to_string()))
}

/// Rank 0's `whole` ([`gather_fold`]; none elsewhere) on every rank: its value, or on every
/// rank the error a rank's pass met. Collective.
pub(super) fn broadcast_result<T: Serialize + DeserializeOwned>(
    comm: &dyn Comm,
    whole: Option<Result<T, String>>,
) -> Result<T, DecomposeError> {
    let mut buf = whole
        .map(|w| bincode::serialize(&w).unwrap_or_default())
        .unwrap_or_default();
    comm.broadcast(&mut buf);
    let w: Result<T, String> = bincode::deserialize(&buf)
        .map_err(|e| DecomposeError::Other(format!("the ranks' shares from rank 0: {e}")))?;
    w.map_err(|e| DecomposeError::Other(format!("the terrain's heights: {e}")))
}
