//! The check that a solve's particles are those of the particles.h5 it is given.

use super::Simulation;
use crate::Error;
use std::path::Path;

/// Refuses a particles.h5 that is not this scene's at this spacing (positions and kinds, in id
/// order, against the particles the scene builds).
pub fn check_particles<const D: usize>(sim: &Simulation<D>, file: &Path) -> Result<(), Error> {
    let (r, meta) = crate::io::particles_h5::read(file)
        .map_err(|e| format!("particle file {}: {e}", file.display()))?;
    let (ps, _) = sim.gather_by_id().ok_or("gather")?;
    let stale = |why: String| -> Error {
        format!(
            "particle file {} does not belong to this scene at d = {} m ({why}): re-run rasterize",
            file.display(),
            sim.scheme.core().spacing
        )
        .into()
    };
    if (meta.spacing - sim.scheme.core().spacing).abs() > 1e-12 * meta.spacing {
        return Err(stale(format!("its spacing is {} m", meta.spacing)));
    }
    if r.pos.len() != ps.len() {
        return Err(stale(format!(
            "{} particles, the scene has {}",
            r.pos.len(),
            ps.len()
        )));
    }
    for i in 0..ps.len() {
        let p = crate::math::to_xyz(&ps.pos[i]);
        let off = (0..3).any(|k| (p[k] - r.pos[i][k]).abs() > 1e-9);
        if off || ps.kind[i] != r.kind[i] {
            return Err(stale(format!("particle {i} differs")));
        }
    }
    Ok(())
}
