//! Named errors of the input readers (DEM, footprints, gauges): which file, which field,
//! what was expected.

use std::path::PathBuf;

/// Why an input file cannot be used. Every variant is raised before particles are generated.
#[derive(Debug, thiserror::Error)]
pub enum InputError {
    /// A field with an invalid value.
    #[error("{path}: `{field}` = {value}: expected {expected}")]
    Field {
        /// The file.
        path: PathBuf,
        /// Field, e.g. `terrain.nodata`.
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
    /// The DEM has no CRS and the scene gives none, while footprints need one.
    #[error("DEM {path} has no coordinate reference system: set `crs` in [terrain] (e.g. \"EPSG:32756\")")]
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
    /// The height attribute named in [terrain.buildings] does not exist in the layer.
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
}

/// Output failure, naming the file.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// Filesystem error.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// HDF5 error.
    #[error("cannot write HDF5 file {path}: {message}")]
    Hdf5 {
        /// The file.
        path: PathBuf,
        /// Library message.
        message: String,
    },
    /// An HDF5 file that cannot be read back (missing, damaged, not runup's).
    #[error("cannot read HDF5 file {path}: {message}")]
    Read {
        /// The file.
        path: PathBuf,
        /// Library message or what is wrong.
        message: String,
    },
    /// A mesh file that is not valid glTF 2.0 (or not readable).
    #[error("{path}: not a valid glTF 2.0 binary: {why}")]
    Mesh {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        why: String,
    },
    /// Built without the hdf5 feature.
    #[error("snapshots need HDF5: rebuild with `--features hdf5` (the default)")]
    NoHdf5,
}
