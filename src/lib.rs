//! # runup
//!
//! Tsunami run-up simulation with the stabilized explicit incompressible SPH (EISPH) method.
//!
//! | module | concern |
//! |---|---|
//! | [`math`] | `Vector<D>` helpers, one source for 2-D and 3-D |
//! | [`particles`] | struct-of-arrays particle set, kinds fluid / wall / dummy |
//! | [`neighbour`] | cell-linked list by counting sort, brute-force oracle |
//! | [`sph`] | kernels, lattice constants, parameters, Δt limits, walls, the EISPH step |
//! | [`scene`] | lab scene files (TOML) with named validation errors |
//! | [`solve`] | the time loop, probes, snapshots |
//! | [`hazard`] | fgmax accumulators (h, s, hss, arrival time) on a raster, summary.json |
//! | [`output`] | HDF5 + XDMF snapshots, probe CSV |
//! | [`parallel`] | block map, METIS block graph, MPI ghost exchange behind a `Comm` trait |
//! | [`verify`] | verification cases against analytic and experimental references |
//! | [`bench`] | particle-steps per second and bytes per particle |
//! | [`cli`] | the `runup` command line |
//!
//! Features: `hdf5` (default) writes snapshots; without it the numerics build and test alone.
#![deny(missing_docs)]
// Index loops over the D components of fixed-size vectors read like the formulas they implement.
#![allow(clippy::needless_range_loop)]

pub mod bench;
pub mod cli;
pub mod extract;
pub mod forcing;
pub mod hazard;
pub mod io;
pub mod math;
pub mod neighbour;
pub mod parallel;
pub mod particles;
pub mod partition;
pub mod rasterize;
pub mod scene;
pub mod solve;
pub mod sph;
pub mod terrain;
pub mod verify;

/// The error of a stage or command: any error, with its message naming the file, field and value.
pub type Error = Box<dyn std::error::Error + Send + Sync>;
