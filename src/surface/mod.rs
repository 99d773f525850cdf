//! Stage 5 (`runup surface RUN -o DIR`): the flood in 3-D. Per snapshot of a finished run,
//! the water surface as a closed mesh (`reconstruct.rs`) with the depth and speed at each
//! vertex, written as binary glTF (`surface_NNNNN.glb`, the browser viewer's) and VTK
//! (`surface_NNNNN.vtk`, ParaView's); the town (`town.rs`: the terrain and the buildings) as
//! `town.glb`; and `surfaces.json`, the index of both with each mesh's checks.

pub mod reconstruct;
mod run;
pub mod town;

pub use run::{surface_run, SurfaceSettings};
