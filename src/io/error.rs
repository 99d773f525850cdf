//! Named errors of the rasterize stage: which file, which field, what was expected.

use std::path::PathBuf;

/// Why a site cannot be rasterized. Every variant is raised before particles are generated.
#[derive(Debug, thiserror::Error)]
pub enum InputError {
    /// The site file could not be read.
    #[error("cannot read site file {path}: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// The TOML does not parse or does not match the schema.
    #[error("site file {path} is not a valid site: {message}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// Parser message (names the field and line).
        message: String,
    },
    /// A field with an invalid value.
    #[error("{path}: `{field}` = {value}: expected {expected}")]
    Field {
        /// The file.
        path: PathBuf,
        /// Field, e.g. `site.spacing`.
        field: String,
        /// The value given.
        value: String,
        /// What was expected.
        expected: String,
    },
    /// An input file does not exist.
    #[error("{what} {path} does not exist")]
    Missing {
        /// "DEM" or "building footprints".
        what: &'static str,
        /// The path.
        path: PathBuf,
    },
    /// GDAL/OGR could not open or read the file.
    #[error("{what} {path} is not readable by GDAL: {message}")]
    Unreadable {
        /// "DEM" or "building footprints".
        what: &'static str,
        /// The path.
        path: PathBuf,
        /// GDAL's message.
        message: String,
    },
    /// The DEM has no CRS and the site gives none.
    #[error("DEM {path} has no coordinate reference system: set `site.crs` (e.g. \"EPSG:32756\")")]
    NoCrs {
        /// The DEM.
        path: PathBuf,
    },
    /// The CRS is geographic (degrees) or otherwise not in metres.
    #[error("DEM {path}: CRS {name} is not projected in metres; reproject the DEM (gdalwarp -t_srs EPSG:<UTM zone>)")]
    NotProjected {
        /// The DEM.
        path: PathBuf,
        /// CRS name.
        name: String,
    },
    /// A rotated raster (geotransform with shear terms).
    #[error("DEM {path} is rotated (geotransform {gt:?}); only north-up rasters are supported")]
    Rotated {
        /// The DEM.
        path: PathBuf,
        /// The geotransform.
        gt: [f64; 6],
    },
    /// Nodata cells with `nodata = "error"`, or a DEM with no valid cell.
    #[error("DEM {path}: {holes} nodata cells ({policy})")]
    Nodata {
        /// The DEM.
        path: PathBuf,
        /// Nodata cells.
        holes: usize,
        /// What was asked for.
        policy: &'static str,
    },
    /// The region of interest lies outside the DEM.
    #[error("site.roi {roi:?} does not overlap the DEM extent {extent:?} ({path})")]
    RoiOutside {
        /// The DEM.
        path: PathBuf,
        /// Requested region.
        roi: [f64; 4],
        /// DEM extent.
        extent: [f64; 4],
    },
    /// The height attribute named in the site does not exist in the layer.
    #[error("building footprints {path}: no field `{field}` (fields: {available})")]
    UnknownAttribute {
        /// The footprint file.
        path: PathBuf,
        /// The field asked for.
        field: String,
        /// The layer's fields.
        available: String,
    },
    /// No footprint overlaps the region of interest.
    #[error("building footprints {path}: none of {features} features overlaps the region {roi:?} of the DEM (after reprojection to its CRS)")]
    FootprintsOutside {
        /// The footprint file.
        path: PathBuf,
        /// Features read.
        features: usize,
        /// Region of interest.
        roi: [f64; 4],
    },
    /// The footprint layer has no CRS and cannot be placed.
    #[error("building footprints {path}: reprojection to the DEM's CRS failed: {message}")]
    Reproject {
        /// The footprint file.
        path: PathBuf,
        /// GDAL's message.
        message: String,
    },
    /// The solve would not fit the machine's memory.
    #[error("at d = {spacing} m the site makes about {particles} particles; the solve needs about {need_gib:.1} GiB but {avail_gib:.1} GiB is available: use a coarser --res or a smaller site.roi")]
    Memory {
        /// Spacing, m.
        spacing: f64,
        /// Estimated particles.
        particles: usize,
        /// Estimated memory, GiB.
        need_gib: f64,
        /// Available memory, GiB.
        avail_gib: f64,
    },
    /// Writing the output failed.
    #[error("cannot write {path}: {message}")]
    Write {
        /// The output file.
        path: PathBuf,
        /// Cause.
        message: String,
    },
}
