//! The hook through which a domain-decomposed run refreshes its ghost particles between the
//! neighbour passes of a step. The numerics call it; what stands behind it (nothing in a
//! serial run, MPI messages in `parallel`) is not their concern.

use crate::math::Vector;

/// Refreshes the ghost entries of a per-particle array from the ranks that own them. Each
/// call is collective: every rank makes the same calls in the same order.
pub trait HaloSync<const D: usize> {
    /// Ghost entries of a scalar field (pressure, density, eddy viscosity).
    fn scalars(&mut self, v: &mut [f64]);
    /// Ghost entries of a vector field (intermediate velocity).
    fn vectors(&mut self, v: &mut [Vector<D>]);
    /// Ghost entries of a byte field (surface flags).
    fn bytes(&mut self, v: &mut [u8]);
    /// Ghost entries of an f32 scalar field (eddy viscosity).
    fn scalars32(&mut self, v: &mut [f32]);
    /// Ghost entries of an f32 vector field (the predictor increment).
    fn vectors32(&mut self, v: &mut [[f32; D]]);
}

/// A run without ghosts: every call is a no-op.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoHalo;

impl<const D: usize> HaloSync<D> for NoHalo {
    fn scalars(&mut self, _: &mut [f64]) {}
    fn vectors(&mut self, _: &mut [Vector<D>]) {}
    fn bytes(&mut self, _: &mut [u8]) {}
    fn scalars32(&mut self, _: &mut [f32]) {}
    fn vectors32(&mut self, _: &mut [[f32; D]]) {}
}
