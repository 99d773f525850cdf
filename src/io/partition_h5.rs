//! partition.h5: the block map of `runup partition` (owner per block, dense over the window)
//! with the digest of the particle set it was made for and its quality figures.

use crate::parallel::plan::PartitionMeta;
use crate::parallel::BlockMap;
use hdf5::types::VarLenUnicode;
use std::path::Path;

type E = Box<dyn std::error::Error + Send + Sync>;

fn str_attr(f: &hdf5::File, name: &str, v: &str) -> Result<(), E> {
    let s: VarLenUnicode = v.parse().map_err(|e| E::from(format!("{e}")))?;
    f.new_attr::<VarLenUnicode>()
        .create(name)?
        .write_scalar(&s)?;
    Ok(())
}

fn u64_attr(f: &hdf5::File, name: &str, v: u64) -> Result<(), E> {
    f.new_attr::<u64>().create(name)?.write_scalar(&v)?;
    Ok(())
}

fn f64_attr(f: &hdf5::File, name: &str, v: f64) -> Result<(), E> {
    f.new_attr::<f64>().create(name)?.write_scalar(&v)?;
    Ok(())
}

/// Writes the map and its record.
pub fn write<const D: usize>(path: &Path, map: &BlockMap<D>, m: &PartitionMeta) -> Result<(), E> {
    let f = hdf5::File::create(path)?;
    f.new_dataset_builder()
        .with_data(&map.owner)
        .create("owner")?;
    f.new_attr::<f64>()
        .shape(D)
        .create("origin")?
        .write_raw(&map.origin)?;
    let dims: Vec<u64> = map.dims.iter().map(|&d| d as u64).collect();
    f.new_attr::<u64>()
        .shape(D)
        .create("dims")?
        .write_raw(&dims)?;
    f64_attr(&f, "edge", map.edge)?;
    u64_attr(&f, "dim", D as u64)?;
    u64_attr(&f, "parts", m.parts as u64)?;
    str_attr(&f, "particles_digest", &m.particles_digest)?;
    str_attr(&f, "source", &m.source)?;
    u64_attr(&f, "particles", m.particles)?;
    u64_attr(&f, "blocks", m.blocks)?;
    u64_attr(&f, "edge_cut", m.edge_cut)?;
    f64_attr(&f, "imbalance", m.imbalance)?;
    u64_attr(&f, "ghosts", m.ghosts)?;
    f64_attr(&f, "halo_width", m.halo_width)?;
    Ok(())
}

/// Reads a map of dimension `D` back (named error if the file is of another dimension).
pub fn read<const D: usize>(path: &Path) -> Result<(BlockMap<D>, PartitionMeta), E> {
    let f = hdf5::File::open(path)?;
    let dim: u64 = f.attr("dim")?.read_scalar()?;
    if dim as usize != D {
        return Err(format!("{}: a {dim}-D partition for a {D}-D run", path.display()).into());
    }
    let s = |n: &str| -> Result<String, E> {
        Ok(f.attr(n)?
            .read_scalar::<VarLenUnicode>()?
            .as_str()
            .to_string())
    };
    let u = |n: &str| -> Result<u64, E> { Ok(f.attr(n)?.read_scalar()?) };
    let x = |n: &str| -> Result<f64, E> { Ok(f.attr(n)?.read_scalar()?) };
    let o: Vec<f64> = f.attr("origin")?.read_raw()?;
    let d: Vec<u64> = f.attr("dims")?.read_raw()?;
    let owner: Vec<u32> = f.dataset("owner")?.read_raw()?;
    let mut map = BlockMap::<D>::covering([0.0; D], [0.0; D], x("edge")?);
    for k in 0..D {
        map.origin[k] = o[k];
        map.dims[k] = d[k] as usize;
    }
    if owner.len() != map.dims.iter().product::<usize>() {
        return Err(format!(
            "{}: owner has {} blocks, dims {:?}",
            path.display(),
            owner.len(),
            map.dims
        )
        .into());
    }
    map.owner = owner;
    let meta = PartitionMeta {
        parts: u("parts")? as usize,
        particles_digest: s("particles_digest")?,
        source: s("source")?,
        particles: u("particles")?,
        blocks: u("blocks")?,
        edge_cut: u("edge_cut")?,
        imbalance: x("imbalance")?,
        ghosts: u("ghosts")?,
        halo_width: x("halo_width")?,
    };
    if map.owner.iter().any(|&o| o as usize >= meta.parts) {
        return Err(format!("{}: an owner ≥ parts = {}", path.display(), meta.parts).into());
    }
    Ok((map, meta))
}
