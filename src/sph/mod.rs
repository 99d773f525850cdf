//! SPH numerics: kernels, lattice constants, parameters, Δt limits, walls and the EISPH step.
//! Free of GDAL, HDF5 and MPI so that they test and benchmark alone.

pub mod boundary;
pub mod core;
pub mod corrector;
pub mod eisph;
pub mod halo;
pub mod isph;
pub mod kernel;
pub mod lattice;
pub mod params;
pub mod phases;
pub mod scheme;
pub mod timestep;
pub mod wcsph;
