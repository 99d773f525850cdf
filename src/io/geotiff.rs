//! GeoTIFF writer of the hazard maps (GDAL): Float32, nodata, CRS and geotransform of the
//! DEM; cloud-optimised (the COG driver, DEFLATE) where the GDAL build has it, else a tiled
//! GTiff.

use gdal::raster::Buffer;
use gdal::{DriverManager, Metadata};
use std::path::Path;

/// Nodata value of the maps.
pub const NODATA: f32 = -9999.0;

/// One map: rows × cols north-up values (NaN → nodata), GDAL geotransform, CRS as WKT
/// (empty: none), a description (field and unit).
pub struct MapRaster<'a> {
    /// Values, row 0 = north.
    pub values: &'a [f64],
    /// Columns, rows.
    pub size: (usize, usize),
    /// GDAL geotransform.
    pub geotransform: [f64; 6],
    /// CRS WKT.
    pub crs_wkt: &'a str,
    /// "h: maximum flow depth (m)" and so on.
    pub description: &'a str,
}

/// Writes `m` to `path`; returns the driver used ("COG" or "GTiff").
pub fn write_map(path: &Path, m: &MapRaster) -> Result<&'static str, String> {
    let err = |e: gdal::errors::GdalError| format!("cannot write {}: {e}", path.display());
    let (w, h) = m.size;
    let mem = DriverManager::get_driver_by_name("MEM").map_err(err)?;
    let mut ds = mem
        .create_with_band_type::<f32, _>("", w, h, 1)
        .map_err(err)?;
    ds.set_geo_transform(&m.geotransform).map_err(err)?;
    if !m.crs_wkt.is_empty() {
        ds.set_projection(m.crs_wkt).map_err(err)?;
    }
    {
        let mut b = ds.rasterband(1).map_err(err)?;
        b.set_no_data_value(Some(NODATA as f64)).map_err(err)?;
        b.set_description(m.description).map_err(err)?;
        let data: Vec<f32> = m
            .values
            .iter()
            .map(|v| if v.is_finite() { *v as f32 } else { NODATA })
            .collect();
        b.write((0, 0), (w, h), &mut Buffer::new((w, h), data))
            .map_err(err)?;
    }
    let (driver, name, opts): (_, &'static str, &[(&str, &str)]) =
        match DriverManager::get_driver_by_name("COG") {
            Ok(d) => (d, "COG", &[("COMPRESS", "DEFLATE")]),
            Err(_) => (
                DriverManager::get_driver_by_name("GTiff").map_err(err)?,
                "GTiff",
                &[("COMPRESS", "DEFLATE"), ("TILED", "YES")],
            ),
        };
    let mut o = gdal::raster::RasterCreationOptions::new();
    for (k, v) in opts {
        o.add_name_value(k, v).map_err(err)?;
    }
    ds.create_copy(&driver, path, &o).map_err(err)?;
    Ok(name)
}
