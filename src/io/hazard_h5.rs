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
    let f = hdf5::File::create(path).map_err(e)?;
    write_into(&f, a, meta).map_err(e)
}

#[cfg(feature = "hdf5")]
fn write_into(f: &hdf5::File, a: &Accumulators, meta: &MapMeta) -> hdf5::Result<()> {
    let e = |e: hdf5::Error| e;
    let g = &a.grid;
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
    u64_attrs(f, &[("updates", a.updates), ("dim", meta.dim as u64)])
}

#[cfg(feature = "hdf5")]
fn u64_attrs(f: &hdf5::File, attrs: &[(&str, u64)]) -> hdf5::Result<()> {
    for (name, v) in attrs {
        f.new_attr::<u64>()
            .create(*name)
            .and_then(|x| x.write_scalar(v))?;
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

/// The tile file of rank `rank`'s hazard cells (a decomposed run's, `write_tile`).
pub fn tile_name(rank: usize) -> String {
    format!("hazard.p{rank:04}.h5")
}

/// Writes the tile of the cells `owned` here (per cell of `a.grid`): hazard.h5's datasets
/// over the cells' bounding box, plus `owned` (u8, 1 where the values are this rank's, rows
/// north-up), `full_grid_json` and the attributes `tile_i0`, `tile_j0` (the box's first
/// column and row from the south-west). A rank that owns no cell writes none.
#[cfg(feature = "hdf5")]
pub fn write_tile(
    path: &Path,
    a: &Accumulators,
    meta: &MapMeta,
    owned: &[bool],
) -> Result<(), OutputError> {
    let g = &a.grid;
    let cells = (0..g.len()).filter(|&k| owned.get(k) == Some(&true));
    let (mut lo, mut hi) = ([usize::MAX; 2], [0usize; 2]);
    for k in cells {
        let (i, j) = (k % g.nx, k / g.nx);
        lo = [lo[0].min(i), lo[1].min(j)];
        hi = [hi[0].max(i), hi[1].max(j)];
    }
    if lo[0] > hi[0] {
        return Ok(());
    }
    let (nx, ny) = (hi[0] - lo[0] + 1, hi[1] - lo[1] + 1);
    let mut sub = a.cut(lo, [nx, ny]);
    sub.window = None;
    let sub_grid = sub.grid.clone();
    let index: Vec<usize> = (0..nx * ny)
        .map(|t| (lo[1] + t / nx) * g.nx + lo[0] + t % nx)
        .collect();
    let mask: Vec<f64> = index
        .iter()
        .map(|&k| f64::from(u8::from(owned[k])))
        .collect();
    let mask: Vec<u8> = north_up(&sub_grid, &mask)
        .iter()
        .map(|&m| m as u8)
        .collect();
    let e = |e: hdf5::Error| OutputError::Hdf5 {
        path: path.into(),
        message: e.to_string(),
    };
    let f = hdf5::File::create(path).map_err(e)?;
    write_into(&f, &sub, meta).map_err(e)?;
    f.new_dataset::<u8>()
        .shape((ny, nx))
        .create("owned")
        .and_then(|d| d.write_raw(&mask))
        .map_err(e)?;
    let full = serde_json::to_vec(a.whole_grid()).unwrap_or_default();
    let at = a.window.as_ref().map_or([0, 0], |w| w.at);
    f.new_dataset_builder()
        .with_data(&full[..])
        .create("full_grid_json")
        .map_err(e)?;
    u64_attrs(
        &f,
        &[
            ("tile_i0", (at[0] + lo[0]) as u64),
            ("tile_j0", (at[1] + lo[1]) as u64),
        ],
    )
    .map_err(e)
}

/// The hazard maps of the run folder `run`: its hazard.h5, else the tiles of its ranks
/// (`hazard.pKKKK.h5`) put together on the whole raster (each cell from the tile that owns
/// it: the same values as one process's hazard.h5). Returns the maps and the file they were
/// read from (the first tile for a mosaic); `None` where the run wrote neither.
#[cfg(feature = "hdf5")]
pub fn read_run_hazard(
    run: &Path,
) -> Result<Option<(HazardMaps, std::path::PathBuf)>, OutputError> {
    let one = run.join("hazard.h5");
    if one.exists() {
        return read_hazard(&one).map(|m| Some((m, one)));
    }
    let mut tiles: Vec<std::path::PathBuf> = std::fs::read_dir(run)
        .map(|d| d.flatten().map(|e| e.path()).collect())
        .unwrap_or_default();
    tiles.retain(|p| {
        let n = p
            .file_name()
            .map_or(String::new(), |n| n.to_string_lossy().into());
        n.strip_prefix("hazard.p")
            .and_then(|r| r.strip_suffix(".h5"))
            .is_some_and(|k| !k.is_empty() && k.bytes().all(|b| b.is_ascii_digit()))
    });
    tiles.sort();
    let Some(first) = tiles.first().cloned() else {
        return Ok(None);
    };
    let mut out: Option<HazardMaps> = None;
    for t in &tiles {
        let e = |e: hdf5::Error| OutputError::Read {
            path: t.clone(),
            message: e.to_string(),
        };
        let bad = |what: &str| OutputError::Read {
            path: t.clone(),
            message: format!("{what} unreadable: not a runup hazard tile"),
        };
        let tile = read_hazard(t)?;
        let f = hdf5::File::open(t).map_err(e)?;
        let owned: Vec<u8> = f.dataset("owned").and_then(|d| d.read_raw()).map_err(e)?;
        let at = |n: &str| f.attr(n).and_then(|a| a.read_scalar::<u64>()).map_err(e);
        let (i0, j0) = (at("tile_i0")? as usize, at("tile_j0")? as usize);
        let full_json: Vec<u8> = f
            .dataset("full_grid_json")
            .and_then(|d| d.read_raw())
            .map_err(e)?;
        let full: HazardGrid =
            serde_json::from_slice(&full_json).map_err(|_| bad("full_grid_json"))?;
        let (tg, (nx, ny)) = (&tile.grid, (full.nx, full.ny));
        if owned.len() != tg.len() || i0 + tg.nx > nx || j0 + tg.ny > ny {
            return Err(bad("owned"));
        }
        let m = out.get_or_insert_with(|| HazardMaps {
            shape: (ny, nx),
            geotransform: geotransform(&full, tile.meta.offset),
            fields: FIELDS
                .iter()
                .map(|n| (n.to_string(), vec![f64::NAN; nx * ny]))
                .collect(),
            meta: tile.meta.clone(),
            grid: full.clone(),
            unit: tile.unit,
            updates: tile.updates,
        });
        if m.grid != full {
            return Err(bad("full_grid_json (another run's tile)"));
        }
        for (r, row) in owned.chunks_exact(tg.nx).enumerate() {
            // Row r of the tile, north-up, is row ny − 1 − (j0 + j) of the whole raster.
            let big = ny - 1 - (j0 + tg.ny - 1 - r);
            for (c, _) in row.iter().enumerate().filter(|(_, &o)| o == 1) {
                for ((_, whole), (_, part)) in m.fields.iter_mut().zip(&tile.fields) {
                    whole[big * nx + i0 + c] = part[r * tg.nx + c];
                }
            }
        }
    }
    Ok(out.map(|m| (m, first)))
}

/// Without HDF5 there is no hazard file.
#[cfg(not(feature = "hdf5"))]
pub fn write_hazard(_: &Path, _: &Accumulators, _: &MapMeta) -> Result<(), OutputError> {
    Err(OutputError::NoHdf5)
}

/// Without HDF5 there is no hazard tile.
#[cfg(not(feature = "hdf5"))]
pub fn write_tile(_: &Path, _: &Accumulators, _: &MapMeta, _: &[bool]) -> Result<(), OutputError> {
    Err(OutputError::NoHdf5)
}
