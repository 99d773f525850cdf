//! HDF5 snapshot writer (hdf5-metno over Debian's libhdf5).

use super::OutputError;
use crate::particles::ParticleSet;
use std::path::Path;

fn h5err(path: &Path) -> impl Fn(hdf5::Error) -> OutputError + '_ {
    move |e| OutputError::Hdf5 {
        path: path.into(),
        message: e.to_string(),
    }
}

/// Writes one snapshot: datasets position/velocity (N×3, f64, z up), pressure, density (f64),
/// kind (u8: 0 fluid, 1 wall, 2 dummy), id (u32); attributes time (s), step, dim.
pub fn write_snapshot<const D: usize>(
    path: &Path,
    ps: &ParticleSet<D>,
    pos: &[[f64; 3]],
    vel: &[[f64; 3]],
    t: f64,
    step: u64,
) -> Result<(), OutputError> {
    let e = h5err(path);
    let f = hdf5::File::create(path).map_err(&e)?;
    let n = ps.len();
    let flat = |v: &[[f64; 3]]| v.iter().flatten().copied().collect::<Vec<f64>>();
    f.new_dataset::<f64>()
        .shape((n, 3))
        .create("position")
        .and_then(|d| d.write_raw(&flat(pos)))
        .map_err(&e)?;
    f.new_dataset::<f64>()
        .shape((n, 3))
        .create("velocity")
        .and_then(|d| d.write_raw(&flat(vel)))
        .map_err(&e)?;
    f.new_dataset_builder()
        .with_data(&ps.p)
        .create("pressure")
        .map_err(&e)?;
    f.new_dataset_builder()
        .with_data(&ps.rho)
        .create("density")
        .map_err(&e)?;
    let kind: Vec<u8> = ps.kind.iter().map(|k| *k as u8).collect();
    f.new_dataset_builder()
        .with_data(&kind)
        .create("kind")
        .map_err(&e)?;
    f.new_dataset_builder()
        .with_data(&ps.id)
        .create("id")
        .map_err(&e)?;
    f.new_attr::<f64>()
        .create("time")
        .and_then(|a| a.write_scalar(&t))
        .map_err(&e)?;
    f.new_attr::<u64>()
        .create("step")
        .and_then(|a| a.write_scalar(&step))
        .map_err(&e)?;
    f.new_attr::<u32>()
        .create("dim")
        .and_then(|a| a.write_scalar(&(D as u32)))
        .map_err(&e)?;
    Ok(())
}
