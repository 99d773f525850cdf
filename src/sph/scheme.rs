//! The pressure-scheme interface and the schemes' names: EISPH and the reference schemes share
//! the core (kernel, neighbour search, walls, probes, output) and differ in how the pressure is
//! found. Each scheme implements the trait in its own file; [`super::build_scheme`] picks one.

use super::boundary::SolidGeometry;
use super::core::{SphCore, StepReport};
use super::halo::HaloSync;
pub use super::options::SchemeKind;
use super::timestep::{Dt, DtInputs};
use crate::neighbour::CellGrid;
use crate::particles::ParticleSet;
use serde::Serialize;

/// Per-step solver statistics of a scheme (iterative schemes fill them).
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct SolveStats {
    /// Linear-solver iterations of the last step.
    pub iterations: usize,
    /// Relative residual reached in the last step.
    pub residual: f64,
    /// Largest relative residual over all steps so far.
    pub worst_residual: f64,
    /// Total iterations over all steps.
    pub total_iterations: u64,
}

/// The three accessor methods every scheme implements the same way (`kind`, `core`,
/// `core_mut`) for a scheme struct with a `core: SphCore<D>` field.
macro_rules! core_access {
    ($kind:expr) => {
        fn kind(&self) -> SchemeKind {
            $kind
        }
        fn core(&self) -> &SphCore<D> {
            &self.core
        }
        fn core_mut(&mut self) -> &mut SphCore<D> {
            &mut self.core
        }
    };
}
pub(crate) use core_access;

/// A pressure scheme.
pub trait PressureScheme<const D: usize>: Send + Sync {
    /// Which scheme.
    fn kind(&self) -> SchemeKind;
    /// The shared state.
    fn core(&self) -> &SphCore<D>;
    /// The shared state, mutable.
    fn core_mut(&mut self) -> &mut SphCore<D>;
    /// One step of length `dt` (s); `grid` is sorted on `ps`. `halo` refreshes ghost
    /// particles between passes (a no-op in a serial run).
    fn step(
        &mut self,
        ps: &mut ParticleSet<D>,
        grid: &CellGrid<D>,
        geom: &SolidGeometry<D>,
        dt: f64,
        halo: &mut dyn HaloSync<D>,
    ) -> StepReport;
    /// Whether the scheme runs on a decomposed domain (one exchange per neighbour pass).
    /// A global linear solve (ISPH's CG) does not.
    fn supports_halo(&self) -> bool {
        true
    }
    /// The largest stable step for the current state.
    fn max_dt(&self, x: &DtInputs) -> Dt;
    /// Bytes of scratch held by the scheme (core included).
    fn heap_bytes(&self) -> usize;
    /// Linear-solver statistics (zero for explicit schemes).
    fn stats(&self) -> SolveStats {
        SolveStats::default()
    }
    /// Sets the Jacobi sweeps of the next steps (EISPH; the other schemes have none).
    fn set_sweeps(&mut self, _sweeps: usize) {}
}
