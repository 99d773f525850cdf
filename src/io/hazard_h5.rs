//! hazard.h5: the fgmax fields of a run for `runup extract`.
//!
//! Datasets h, s, hss, arrival_time, tmax_h, eta, ground, h0 (f64, rows × cols, row 0 = north,
//! NaN = no value), `crs_wkt` and `buildings_json` (u8 bytes), attributes `geotransform`
//! (GDAL order, map coordinates), `dim`, `unit`, `arrival_depth`, `updates` (no timings: two equal runs write the same bytes;
//! the updates' wall time is in the log and solve.json).

use super::error::OutputError;
use crate::hazard::summary::Footprint;
use crate::hazard::{Accumulators, HazardGrid};
use std::path::Path;

/// Where the maps lie and what stands on them.
#[derive(Clone, Debug, Default)]
pub struct MapMeta {
    /// Map coordinates = local + offset, m.
    pub offset: [f64; 2],
    /// CRS as WKT (empty: none).
    pub crs_wkt: String,
    /// Building footprints (local coordinates).
    pub buildings: Vec<Footprint>,
    /// Dimension of the run.
    pub dim: usize,
}

/// The names of the fields, in file order.
pub const FIELDS: [&str; 8] = [
    "h",
    "s",
    "hss",
    "arrival_time",
    "tmax_h",
    "eta",
    "ground",
    "h0",
];

/// A hazard file read back: the fields north-up, the grid, the metadata.
#[derive(Clone, Debug)]
pub struct HazardMaps {
    /// Rows, columns.
    pub shape: (usize, usize),
    /// GDAL geotransform in map coordinates.
    pub geotransform: [f64; 6],
    /// (name, values rows × cols north-up).
    pub fields: Vec<(String, Vec<f64>)>,
    /// CRS, buildings (map coordinates), dimension.
    pub meta: MapMeta,
    /// The accumulators' grid in local coordinates and their bookkeeping.
    pub grid: HazardGrid,
    /// Depth of one particle in a cell, d^D / cell^(D−1), m.
    pub unit: f64,
    /// Accumulator updates over the run.
    pub updates: u64,
}

/// GDAL geotransform of `g` shifted by `offset` (north-up).
pub fn geotransform(g: &HazardGrid, offset: [f64; 2]) -> [f64; 6] {
    let top = g.y0 + g.ny as f64 * g.cell + offset[1];
    [g.x0 + offset[0], g.cell, 0.0, top, 0.0, -g.cell]
}

/// A south-up field as north-up rows.
pub fn north_up(g: &HazardGrid, f: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(f.len());
    for j in (0..g.ny).rev() {
        out.extend_from_slice(&f[j * g.nx..(j + 1) * g.nx]);
    }
    out
}

/// Writes hazard.h5.
#[cfg(feature = "hdf5")]
pub fn write_hazard(path: &Path, a: &Accumulators, meta: &MapMeta) -> Result<(), OutputError> {
    let e = |e: hdf5::Error| OutputError::Hdf5 {
        path: path.into(),
        message: e.to_string(),
    };
    let g = &a.grid;
    let f = hdf5::File::create(path).map_err(e)?;
    let eta = a.eta();
    let h0 = if a.h0.is_empty() {
        vec![0.0; g.len()]
    } else {
        a.h0.clone()
    };
    let fields: [&[f64]; 8] = [
        &a.h,
        &a.s,
        &a.hss,
        &a.arrival_time,
        &a.tmax_h,
        &eta,
        &a.ground,
        &h0,
    ];
    for (name, v) in FIELDS.iter().zip(fields) {
        f.new_dataset::<f64>()
            .shape((g.ny, g.nx))
            .create(*name)
            .and_then(|d| d.write_raw(&north_up(g, v)))
            .map_err(e)?;
    }
    let shifted: Vec<Footprint> = meta
        .buildings
        .iter()
        .map(|b| b.shifted(meta.offset))
        .collect();
    let bjson = serde_json::to_vec(&shifted).unwrap_or_default();
    let gjson = serde_json::to_vec(g).unwrap_or_default();
    for (name, bytes) in [
        ("crs_wkt", meta.crs_wkt.as_bytes()),
        ("buildings_json", &bjson[..]),
        ("grid_json", &gjson[..]),
    ] {
        f.new_dataset_builder()
            .with_data(bytes)
            .create(name)
            .map_err(e)?;
    }
    let gt = geotransform(g, meta.offset);
    f.new_attr::<f64>()
        .shape(6)
        .create("geotransform")
        .and_then(|x| x.write_raw(&gt))
        .map_err(e)?;
    for (name, v) in [
        ("unit", a.unit),
        ("arrival_depth", a.arrival_depth),
        ("offset_x", meta.offset[0]),
        ("offset_y", meta.offset[1]),
    ] {
        f.new_attr::<f64>()
            .create(name)
            .and_then(|x| x.write_scalar(&v))
            .map_err(e)?;
    }
    for (name, v) in [("updates", a.updates), ("dim", meta.dim as u64)] {
        f.new_attr::<u64>()
            .create(name)
            .and_then(|x| x.write_scalar(&v))
            .map_err(e)?;
    }
    Ok(())
}

/// Reads hazard.h5 back.
#[cfg(feature = "hdf5")]
pub fn read_hazard(path: &Path) -> Result<HazardMaps, OutputError> {
    let e = |e: hdf5::Error| OutputError::Read {
        path: path.into(),
        message: e.to_string(),
    };
    let f = hdf5::File::open(path).map_err(e)?;
    let bytes = |name: &str| -> Result<Vec<u8>, OutputError> {
        f.dataset(name).and_then(|d| d.read_raw::<u8>()).map_err(e)
    };
    let bad = |what: &str| OutputError::Read {
        path: path.into(),
        message: format!("{what} unreadable: not a runup hazard file"),
    };
    let grid: HazardGrid =
        serde_json::from_slice(&bytes("grid_json")?).map_err(|_| bad("grid_json"))?;
    let buildings: Vec<Footprint> =
        serde_json::from_slice(&bytes("buildings_json")?).map_err(|_| bad("buildings_json"))?;
    let crs_wkt = String::from_utf8(bytes("crs_wkt")?).map_err(|_| bad("crs_wkt"))?;
    let mut fields = Vec::new();
    for name in FIELDS {
        let v = f
            .dataset(name)
            .and_then(|d| d.read_raw::<f64>())
            .map_err(e)?;
        if v.len() != grid.len() {
            return Err(bad(name));
        }
        fields.push((name.to_string(), v));
    }
    let gt: Vec<f64> = f
        .attr("geotransform")
        .and_then(|a| a.read_raw::<f64>())
        .map_err(e)?;
    let scalar = |n: &str| f.attr(n).and_then(|a| a.read_scalar::<f64>()).map_err(e);
    let int = |n: &str| f.attr(n).and_then(|a| a.read_scalar::<u64>()).map_err(e);
    let offset = [scalar("offset_x")?, scalar("offset_y")?];
    Ok(HazardMaps {
        shape: (grid.ny, grid.nx),
        geotransform: std::array::from_fn(|k| gt.get(k).copied().unwrap_or(0.0)),
        fields,
        meta: MapMeta {
            offset,
            crs_wkt,
            buildings,
            dim: int("dim")? as usize,
        },
        unit: scalar("unit")?,
        updates: int("updates")?,
        grid,
    })
}

/// Without HDF5 there is no hazard file.
#[cfg(not(feature = "hdf5"))]
pub fn write_hazard(_: &Path, _: &Accumulators, _: &MapMeta) -> Result<(), OutputError> {
    Err(OutputError::NoHdf5)
}
