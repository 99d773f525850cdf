//! # runup
//!
//! Tsunami run-up simulation with the stabilized explicit incompressible SPH (EISPH) method.
//!
//! The modules, lowest layer first (ARCHITECTURE.md "Layers"; imports point down):
//!
//! | module | concern |
//! |---|---|
//! | [`math`] | `Vector<D>` helpers, one source for 2-D and 3-D |
//! | [`particles`] | struct-of-arrays particle set, kinds fluid / wall / dummy |
//! | [`neighbour`] | cell-linked list by counting sort, candidate tests in vector lanes, brute-force oracle |
//! | [`sph`] | kernels, lattice constants, parameters, Δt limits, walls, the shared passes, the EISPH, ISPH and WCSPH schemes |
//! | [`terrain`] | height fields, building footprints, the column pass of a DEM |
//! | [`hazard`] | fgmax accumulators (h, s, hss, arrival time) on a raster, the depth from the SPH field, summary.json |
//! | [`scene`] | scene files (TOML) with named validation errors, the lattice builder |
//! | [`forcing`] | wavemaker, inflow line, sources, friction, sponges, outlets, the mass budget |
//! | [`loads`] | the bodies of a scene (tank walls, obstacles, buildings) and their loads in exact fixed point |
//! | [`parallel`] | block map, METIS block graph, MPI ghost exchange behind a `Comm` trait |
//! | [`io`] | every file format: GDAL DEM, OGR footprints, GeoTIFF, HDF5 particles, snapshots and hazard fields |
//! | [`rasterize`] | stage 1: scene → particles.h5 |
//! | [`partition`] | stage 2: particles → partition.h5 |
//! | [`solve`] | stage 3: the time loop, its forcing step, ranks, recording and restart |
//! | [`extract`] | stage 4: hazard.h5 → GeoTIFFs, quicklooks, summary.json; sweeps and comparisons |
//! | [`verify`] | verification cases against analytic and experimental references, the stability matrix and map, the report |
//! | [`bench`] | particle-steps per second, ns per pair and bytes per particle |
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
pub mod loads;
pub mod math;
pub mod neighbour;
pub mod parallel;
pub mod particles;
pub mod partition;
pub mod rasterize;
pub mod scene;
pub mod solve;
pub mod sph;
pub mod surface;
pub mod terrain;
pub mod verify;

/// The error of a stage or command: any error, with its message naming the file, field and value.
pub type Error = Box<dyn std::error::Error + Send + Sync>;
