//! The scene's `[terrain]`: a raster as the tank floor, with building footprints standing on it.

use crate::terrain::HeightField;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use std::sync::Arc;

/// A raster (any GDAL format) as the tank floor: heights in metres on the scene's z axis,
/// x and y in the scene's metres.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TerrainSpec {
    /// The raster file, relative to the scene file's folder.
    pub raster: PathBuf,
    /// The values are nodes at the cell corners' lattice (x = x0 + i·dx), not cell centres:
    /// shift by half a cell. Default false.
    #[serde(default)]
    pub nodes: bool,
    /// What to do with nodata cells under the tank: `"error"` (default: refused, with their
    /// count) or `"fill"` (from the nearest valid heights).
    #[serde(default = "nodata_error")]
    pub nodata: NodataPolicy,
    /// The height field, read by the io layer before the run.
    #[serde(skip)]
    pub field: Option<Arc<HeightField>>,
    /// The raster's CRS as WKT (empty: none), read with the field.
    #[serde(skip)]
    pub crs_wkt: Option<String>,
    /// Building footprints standing on the terrain (any OGR vector, reprojected to the
    /// raster's CRS; height rules as in site files). Default: none (no footprint work).
    #[serde(default)]
    pub buildings: Option<Buildings>,
    /// The footprints, read by the io layer and shifted to local coordinates.
    #[serde(skip)]
    pub footprints: Option<Arc<Vec<crate::terrain::Building>>>,
}

impl PartialEq for TerrainSpec {
    fn eq(&self, o: &Self) -> bool {
        self.raster == o.raster && self.nodes == o.nodes && self.nodata == o.nodata
    }
}

pub use crate::terrain::NodataPolicy;

/// A scene's terrain refuses nodata under the tank unless told to fill it.
fn nodata_error() -> NodataPolicy {
    NodataPolicy::Error
}

/// Building footprint layer and height rules: `height_attribute` (m), else
/// `levels_attribute` × `storey_height`, else `default_height`.
#[derive(Clone, Debug, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct Buildings {
    /// Any OGR vector (GeoJSON, Shapefile, GeoPackage), path relative to the site file.
    pub path: PathBuf,
    /// Layer name. Default: the first layer.
    pub layer: Option<String>,
    /// Field with the height in m. Default: none.
    pub height_attribute: Option<String>,
    /// Field with the number of storeys (OSM `building:levels`, also found inside OSM's
    /// `other_tags`). Default: none.
    pub levels_attribute: Option<String>,
    /// Storey height, m. Default 3 m.
    #[serde(default = "default_storey")]
    pub storey_height: f64,
    /// Height of buildings without a usable attribute, m; none = such buildings are skipped
    /// with a warning. Default none.
    pub default_height: Option<f64>,
}

fn default_storey() -> f64 {
    3.0
}
