//! particles.h5, the output of the rasterize stage: per particle position (local m), kind and
//! building id; the column ground grid (height field for non-penetration); attributes CRS WKT,
//! local origin, spacing, counts per kind, source files with SHA-256.

use crate::particles::ParticleKind;
use crate::terrain::Rasterized;
use hdf5::types::VarLenUnicode;
use std::path::Path;

/// Attributes of a particles.h5 file.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct ParticlesMeta {
    /// Site name.
    pub site: String,
    /// CRS of the DEM, WKT.
    pub crs_wkt: String,
    /// Local origin in CRS coordinates, m.
    pub origin: [f64; 3],
    /// Spacing d, m.
    pub spacing: f64,
    /// Particles [fluid, wall, dummy].
    pub counts: [u64; 3],
    /// Ground grid columns (nx, ny): cell (i, j) centred at origin + ((i + ½) d, (j + ½) d).
    pub grid: [u64; 2],
    /// Still-water level, m (NaN = none).
    pub still_water_level: f64,
    /// Inflow region [xmin, ymin, xmax, ymax] in local coordinates, m (empty = none).
    pub inflow_local: Vec<f64>,
    /// Source files as JSON `[{"path", "sha256"}]`.
    pub sources_json: String,
    /// Building labels as JSON, index = id − 1.
    pub buildings_json: String,
}

type E = hdf5::Error;

fn str_attr(f: &hdf5::File, name: &str, v: &str) -> Result<(), E> {
    let s: VarLenUnicode = v.parse().map_err(|e| E::from(format!("{e}")))?;
    f.new_attr::<VarLenUnicode>().create(name)?.write_scalar(&s)
}

fn read_str(f: &hdf5::File, name: &str) -> Result<String, E> {
    Ok(f.attr(name)?
        .read_scalar::<VarLenUnicode>()?
        .as_str()
        .to_string())
}

/// Writes the file; `ground` is the column ground grid in local z (row-major from the south).
pub fn write(path: &Path, r: &Rasterized, ground: &[f64], meta: &ParticlesMeta) -> Result<(), E> {
    let f = hdf5::File::create(path)?;
    let n = r.pos.len();
    let flat: Vec<f64> = r.pos.iter().flatten().copied().collect();
    f.new_dataset::<f64>()
        .shape((n, 3))
        .create("position")?
        .write_raw(&flat)?;
    let kind: Vec<u8> = r.kind.iter().map(|k| *k as u8).collect();
    f.new_dataset_builder().with_data(&kind).create("kind")?;
    f.new_dataset_builder()
        .with_data(&r.building)
        .create("building")?;
    let (nx, ny) = (meta.grid[0] as usize, meta.grid[1] as usize);
    f.new_dataset::<f64>()
        .shape((ny, nx))
        .create("ground")?
        .write_raw(ground)?;
    str_attr(&f, "site", &meta.site)?;
    str_attr(&f, "crs_wkt", &meta.crs_wkt)?;
    str_attr(&f, "sources", &meta.sources_json)?;
    str_attr(&f, "buildings", &meta.buildings_json)?;
    f.new_attr::<f64>()
        .shape(3)
        .create("origin")?
        .write_raw(&meta.origin)?;
    f.new_attr::<f64>()
        .create("spacing")?
        .write_scalar(&meta.spacing)?;
    f.new_attr::<u64>()
        .shape(3)
        .create("counts")?
        .write_raw(&meta.counts)?;
    f.new_attr::<u64>()
        .shape(2)
        .create("grid")?
        .write_raw(&meta.grid)?;
    f.new_attr::<f64>()
        .create("still_water_level")?
        .write_scalar(&meta.still_water_level)?;
    f.new_attr::<f64>()
        .shape(meta.inflow_local.len())
        .create("inflow_local")?
        .write_raw(&meta.inflow_local)?;
    Ok(())
}

/// Reads the particles and attributes back.
pub fn read(path: &Path) -> Result<(Rasterized, ParticlesMeta), E> {
    let f = hdf5::File::open(path)?;
    let pos: Vec<f64> = f.dataset("position")?.read_raw()?;
    let kind: Vec<u8> = f.dataset("kind")?.read_raw()?;
    let building: Vec<u32> = f.dataset("building")?.read_raw()?;
    let to_kind = |k: u8| match k {
        0 => Ok(ParticleKind::Fluid),
        1 => Ok(ParticleKind::Wall),
        2 => Ok(ParticleKind::Dummy),
        _ => Err(E::from(format!(
            "{}: kind {k} is not 0, 1 or 2",
            path.display()
        ))),
    };
    let v3 = |name: &str| -> Result<Vec<f64>, E> { f.attr(name)?.read_raw() };
    let o = v3("origin")?;
    let c: Vec<u64> = f.attr("counts")?.read_raw()?;
    let g: Vec<u64> = f.attr("grid")?.read_raw()?;
    let meta = ParticlesMeta {
        site: read_str(&f, "site")?,
        crs_wkt: read_str(&f, "crs_wkt")?,
        origin: [o[0], o[1], o[2]],
        spacing: f.attr("spacing")?.read_scalar()?,
        counts: [c[0], c[1], c[2]],
        grid: [g[0], g[1]],
        still_water_level: f.attr("still_water_level")?.read_scalar()?,
        inflow_local: v3("inflow_local")?,
        sources_json: read_str(&f, "sources")?,
        buildings_json: read_str(&f, "buildings")?,
    };
    let r = Rasterized {
        origin: meta.origin,
        pos: pos.chunks_exact(3).map(|p| [p[0], p[1], p[2]]).collect(),
        kind: kind.into_iter().map(to_kind).collect::<Result<_, _>>()?,
        building,
        counts: [c[0] as usize, c[1] as usize, c[2] as usize],
    };
    Ok((r, meta))
}
