//! HDF5 snapshot writer (hdf5-metno over Debian's libhdf5).

use super::error::OutputError;
use crate::particles::ParticleSet;
use std::path::Path;

fn h5err(path: &Path) -> impl Fn(hdf5::Error) -> OutputError + '_ {
    move |e| OutputError::Hdf5 {
        path: path.into(),
        message: e.to_string(),
    }
}

/// Particles per write of a snapshot dataset: the buffers stay this small whatever the run.
const CHUNK: usize = 1 << 16;

/// Writes one snapshot: datasets position/velocity (N×3, f64, z up), pressure, density (f64),
/// kind (u8: 0 fluid, 1 wall, 2 dummy), id (u32); attributes time (s), step, dim. The rows are
/// those of `parts` one after the other (a solve's arrays and the solids it holds out of
/// them); row k holds particle `order[k]` of that sequence (or k without an order, every
/// particle of the parts), written CHUNK rows at a time, so that a snapshot adds about 4 B per
/// particle (the order) to the solve's memory, not a copy of the particles.
pub fn write_snapshot<const D: usize>(
    path: &Path,
    parts: &[&ParticleSet<D>],
    order: Option<&[u32]>,
    t: f64,
    step: u64,
) -> Result<(), OutputError> {
    let e = h5err(path);
    let f = hdf5::File::create(path).map_err(&e)?;
    let n = order.map_or_else(|| parts.iter().map(|p| p.len()).sum(), <[u32]>::len);
    let rows = Rows { parts };
    let at = |k: usize| rows.at(order.map_or(k, |o| o[k] as usize));
    let vector = |name: &str,
                  v: &dyn Fn(&ParticleSet<D>) -> &[crate::math::Vector<D>]|
     -> hdf5::Result<()> {
        let ds = f.new_dataset::<f64>().shape((n, 3)).create(name)?;
        let mut buf = Vec::with_capacity(3 * CHUNK.min(n));
        for a in (0..n).step_by(CHUNK) {
            let b = (a + CHUNK).min(n);
            buf.clear();
            buf.extend((a..b).flat_map(|k| {
                let (p, i) = at(k);
                crate::math::to_xyz(&v(p)[i])
            }));
            let view = ndarray::ArrayView2::from_shape((b - a, 3), &buf)
                .map_err(|x| hdf5::Error::from(x.to_string().as_str()))?;
            ds.write_slice(view, (a..b, ..))?;
        }
        Ok(())
    };
    vector("position", &|p| &p.pos).map_err(&e)?;
    vector("velocity", &|p| &p.vel).map_err(&e)?;
    fn scalar<T: hdf5::H5Type + Copy>(
        f: &hdf5::File,
        name: &str,
        n: usize,
        get: impl Fn(usize) -> T,
    ) -> hdf5::Result<()> {
        let ds = f.new_dataset::<T>().shape(n).create(name)?;
        let mut buf = Vec::with_capacity(CHUNK.min(n));
        for a in (0..n).step_by(CHUNK) {
            let b = (a + CHUNK).min(n);
            buf.clear();
            buf.extend((a..b).map(&get));
            ds.write_slice(&buf[..], a..b)?;
        }
        Ok(())
    }
    let get = |k: usize| at(k);
    scalar(&f, "pressure", n, |k| get(k).0.p[get(k).1]).map_err(&e)?;
    scalar(&f, "density", n, |k| get(k).0.rho[get(k).1]).map_err(&e)?;
    scalar(&f, "kind", n, |k| get(k).0.kind[get(k).1] as u8).map_err(&e)?;
    scalar(&f, "id", n, |k| get(k).0.id[get(k).1]).map_err(&e)?;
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

/// Particles of several sets as one sequence.
struct Rows<'a, const D: usize> {
    parts: &'a [&'a ParticleSet<D>],
}

impl<'a, const D: usize> Rows<'a, D> {
    /// The set and index of particle `g` of the sequence.
    fn at(&self, mut g: usize) -> (&'a ParticleSet<D>, usize) {
        for p in self.parts {
            if g < p.len() {
                return (p, g);
            }
            g -= p.len();
        }
        (self.parts[self.parts.len() - 1], g)
    }
}

/// Reads one snapshot file back (rows as written).
pub fn read_snapshot(path: &Path) -> Result<SnapshotData, OutputError> {
    let e = h5err(path);
    let f = hdf5::File::open(path).map_err(&e)?;
    let vector = |name: &str| -> hdf5::Result<Vec<[f64; 3]>> {
        let v = f.dataset(name)?.read_raw::<f64>()?;
        Ok(v.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect())
    };
    Ok(SnapshotData {
        position: vector("position").map_err(&e)?,
        velocity: vector("velocity").map_err(&e)?,
        pressure: f
            .dataset("pressure")
            .and_then(|d| d.read_raw())
            .map_err(&e)?,
        density: f
            .dataset("density")
            .and_then(|d| d.read_raw())
            .map_err(&e)?,
        kind: f.dataset("kind").and_then(|d| d.read_raw()).map_err(&e)?,
        id: f.dataset("id").and_then(|d| d.read_raw()).map_err(&e)?,
        time: f.attr("time").and_then(|a| a.read_scalar()).map_err(&e)?,
    })
}

/// A snapshot read back whole: every part, rows in id order (the same arrays whatever the
/// rank count that wrote it; vectors as x, y, z).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SnapshotData {
    /// Positions, m.
    pub position: Vec<[f64; 3]>,
    /// Velocities, m/s.
    pub velocity: Vec<[f64; 3]>,
    /// Pressures, Pa.
    pub pressure: Vec<f64>,
    /// Densities, kg/m³.
    pub density: Vec<f64>,
    /// Kinds (0 fluid, 1 wall, 2 dummy).
    pub kind: Vec<u8>,
    /// Identifiers.
    pub id: Vec<u32>,
    /// Simulated time, s.
    pub time: f64,
}
