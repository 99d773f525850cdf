//! DEM reading through GDAL: geotransform, CRS (or the site's override), nodata.

use crate::site::SiteError;
use crate::terrain::HeightField;
use gdal::spatial_ref::{AxisMappingStrategy, SpatialRef};
use gdal::Dataset;
use std::path::Path;

/// A DEM read into memory with its CRS.
pub struct Dem {
    /// Heights (nodata = NaN), north-up, in the CRS below.
    pub field: HeightField,
    /// The CRS.
    pub srs: SpatialRef,
    /// The CRS as WKT.
    pub wkt: String,
}

fn unreadable(path: &Path, e: impl std::fmt::Display) -> SiteError {
    SiteError::Unreadable {
        what: "DEM",
        path: path.into(),
        message: e.to_string(),
    }
}

/// Reads band 1 of any GDAL raster. `crs` overrides (or supplies) the CRS.
pub fn read_dem(path: &Path, crs: Option<&str>) -> Result<Dem, SiteError> {
    let ds = open(path)?;
    let mut srs = match crs {
        Some(def) => SpatialRef::from_definition(def).map_err(|e| SiteError::Field {
            path: path.into(),
            field: "site.crs".into(),
            value: format!("{def:?}"),
            expected: format!("a CRS definition GDAL understands ({e})"),
        })?,
        None => match ds.spatial_ref() {
            Ok(s) if !ds.projection().is_empty() => s,
            _ => return Err(SiteError::NoCrs { path: path.into() }),
        },
    };
    srs.set_axis_mapping_strategy(AxisMappingStrategy::TraditionalGisOrder);
    if !srs.is_projected() || (srs.linear_units() - 1.0).abs() > 1e-9 {
        return Err(SiteError::NotProjected {
            path: path.into(),
            name: srs.name().unwrap_or_else(|| "unnamed".into()),
        });
    }
    let wkt = srs.to_wkt().map_err(|e| unreadable(path, e))?;
    Ok(Dem {
        field: grid(path, &ds)?,
        srs,
        wkt,
    })
}

/// Reads band 1 of any GDAL raster as a height field in its own units, without a CRS (a lab
/// tank's bathymetry).
pub fn read_heightfield(path: &Path) -> Result<HeightField, SiteError> {
    grid(path, &open(path)?)
}

fn open(path: &Path) -> Result<Dataset, SiteError> {
    if !path.exists() {
        return Err(SiteError::Missing {
            what: "DEM",
            path: path.into(),
        });
    }
    let ds = Dataset::open(path).map_err(|e| unreadable(path, e))?;
    if ds.raster_count() == 0 {
        return Err(unreadable(path, "no raster band"));
    }
    Ok(ds)
}

fn grid(path: &Path, ds: &Dataset) -> Result<HeightField, SiteError> {
    let gt = ds
        .geo_transform()
        .map_err(|e| unreadable(path, format!("no geotransform ({e})")))?;
    if gt[2] != 0.0 || gt[4] != 0.0 {
        return Err(SiteError::Rotated {
            path: path.into(),
            gt,
        });
    }
    let band = ds.rasterband(1).map_err(|e| unreadable(path, e))?;
    let nodata = band.no_data_value();
    let (nx, ny) = band.size();
    let buf = band
        .read_band_as::<f64>()
        .map_err(|e| unreadable(path, e))?;
    let data = buf.data();
    let north_up = gt[5] < 0.0;
    let mut z = vec![0.0; nx * ny];
    for r in 0..ny {
        let j = if north_up { ny - 1 - r } else { r };
        for i in 0..nx {
            let v = data[r * nx + i];
            let hole = !v.is_finite() || nodata.is_some_and(|nd| v == nd);
            z[j * nx + i] = if hole { f64::NAN } else { v };
        }
    }
    let dy = gt[5].abs();
    let y0 = if north_up {
        gt[3] - ny as f64 * dy
    } else {
        gt[3]
    };
    Ok(HeightField {
        x0: gt[0],
        y0,
        dx: gt[1],
        dy,
        nx,
        ny,
        z,
    })
}

/// Reads the terrain raster a lab scene names (if any) into the scene; node-registered
/// values are shifted by half a cell, nodata holes filled.
pub fn load_scene_terrain(scene: &mut crate::scene::Scene) -> Result<(), SiteError> {
    let (o, lo, hi) = (scene.origin, scene.tank.lo, scene.tank.hi);
    let Some(t) = scene.terrain.as_mut() else {
        return Ok(());
    };
    let mut hf = read_heightfield(&t.raster)?;
    t.crs_wkt = open(&t.raster)?
        .spatial_ref()
        .ok()
        .and_then(|s| s.to_wkt().ok());
    if t.nodes {
        hf.x0 -= 0.5 * hf.dx;
        hf.y0 -= 0.5 * hf.dy;
    }
    // Local coordinates: the scene's origin subtracted.
    hf.x0 -= o[0];
    hf.y0 -= o[1];
    if let Some(b) = &t.buildings {
        let srs = match &t.crs_wkt {
            Some(w) => gdal::spatial_ref::SpatialRef::from_wkt(w)
                .map_err(|e| unreadable(&t.raster, format!("CRS unreadable ({e})")))?,
            None => {
                return Err(unreadable(
                    &t.raster,
                    "has no CRS: terrain buildings need one to reproject the footprints to",
                ))
            }
        };
        let roi = [lo[0] + o[0], lo[1] + o[1], hi[0] + o[0], hi[1] + o[1]];
        let (mut bs, stats) = super::footprints::read_buildings(b, &srs, roi)?;
        for b in &mut bs {
            use geo::Translate;
            b.polygon.translate_mut(-o[0], -o[1]);
        }
        tracing::info!(buildings = bs.len(), ?stats, "terrain footprints");
        t.footprints = Some(std::sync::Arc::new(bs));
    }
    if hf.holes() > 0 && hf.fill_holes().is_none() {
        return Err(unreadable(&t.raster, "no valid height to fill nodata from"));
    }
    t.field = Some(std::sync::Arc::new(hf));
    Ok(())
}
