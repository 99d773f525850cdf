//! Site scene files (TOML `[site]` table): the DEM, optional building footprints and their
//! height rules, CRS override, region of interest, still-water level, initial water and
//! inflow regions, spacing. Validated with named errors before any file is opened.

use crate::io::error::InputError;
use crate::scene::Buildings;
use crate::terrain::{NodataPolicy, WaterRegion};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// A site scene file.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SiteFile {
    /// The site.
    pub site: Site,
}

/// One city site.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Site {
    /// Site name, for logs and file attributes.
    pub name: String,
    /// DEM: any GDAL raster (GeoTIFF, ESRI ASCII grid, …), path relative to the site file.
    pub dem: PathBuf,
    /// CRS of the DEM as any GDAL definition ("EPSG:32756", WKT, PROJ), for rasters without
    /// one; overrides the file's own. Default: the file's.
    pub crs: Option<String>,
    /// Nodata cells: "fill" (default) or "error".
    #[serde(default)]
    pub nodata: NodataPolicy,
    /// Region of interest [xmin, ymin, xmax, ymax] in the DEM's CRS, m. Default: whole DEM.
    pub roi: Option<[f64; 4]>,
    /// Region of interest as a polygon [[x, y], …] in the DEM's CRS, m (at least 3 vertices);
    /// columns outside it get no particles. Default: none (the bbox `roi`).
    pub roi_polygon: Option<Vec<[f64; 2]>>,
    /// Still-water level, m in the DEM's vertical datum. Default: no sea.
    pub still_water_level: Option<f64>,
    /// Fill only the wet area connected to the region's edge. Default true.
    #[serde(default = "yes")]
    pub connected_water: bool,
    /// Particle spacing d, m. Default 2 m; `--res` overrides.
    #[serde(default = "default_spacing")]
    pub spacing: f64,
    /// Solid layers (wall + dummies). Default 3 (Wendland, h = 1.5 d: support 3 d).
    #[serde(default = "default_layers")]
    pub wall_layers: usize,
    /// Building footprints; none = no footprint work.
    pub buildings: Option<Buildings>,
    /// Initial water regions.
    #[serde(default)]
    pub water: Vec<WaterRegion>,
    /// Inflow region (used by the forcing stage), stored in particles.h5.
    pub inflow: Option<Inflow>,
}

/// A plan region where the forcing stage injects water.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Inflow {
    /// [xmin, ymin, xmax, ymax] in the DEM's CRS, m.
    pub bbox: [f64; 4],
}

fn yes() -> bool {
    true
}
fn default_spacing() -> f64 {
    2.0
}
fn default_layers() -> usize {
    3
}

fn bbox_ok(b: &[f64; 4]) -> bool {
    b.iter().all(|v| v.is_finite()) && b[2] > b[0] && b[3] > b[1]
}

impl SiteFile {
    /// Reads and validates a site file; relative paths are resolved against its directory.
    pub fn load(path: &Path) -> Result<Self, InputError> {
        let text = std::fs::read_to_string(path).map_err(|source| InputError::Read {
            path: path.into(),
            source,
        })?;
        let mut f: SiteFile = toml::from_str(&text).map_err(|e| InputError::Parse {
            path: path.into(),
            message: e.to_string(),
        })?;
        let base = path.parent().unwrap_or(Path::new("."));
        let s = &mut f.site;
        s.dem = base.join(&s.dem);
        if let Some(b) = &mut s.buildings {
            b.path = base.join(&b.path);
        }
        f.validate(path)?;
        Ok(f)
    }

    fn validate(&self, path: &Path) -> Result<(), InputError> {
        let s = &self.site;
        let bad = |field: &str, value: String, expected: &str| InputError::Field {
            path: path.into(),
            field: field.into(),
            value,
            expected: expected.into(),
        };
        if !(s.spacing > 0.0 && s.spacing.is_finite()) {
            return Err(bad(
                "site.spacing",
                s.spacing.to_string(),
                "a spacing > 0 m",
            ));
        }
        if s.wall_layers == 0 {
            return Err(bad("site.wall_layers", "0".into(), ">= 1"));
        }
        if let Some(r) = &s.roi {
            if !bbox_ok(r) {
                return Err(bad(
                    "site.roi",
                    format!("{r:?}"),
                    "[xmin, ymin, xmax, ymax], xmax > xmin, ymax > ymin",
                ));
            }
        }
        if let Some(p) = &s.roi_polygon {
            if p.len() < 3 || p.iter().flatten().any(|v| !v.is_finite()) {
                return Err(bad(
                    "site.roi_polygon",
                    format!("{p:?}"),
                    "at least 3 finite [x, y] vertices",
                ));
            }
        }
        if let Some(l) = s.still_water_level {
            if !l.is_finite() {
                return Err(bad(
                    "site.still_water_level",
                    l.to_string(),
                    "a finite level, m",
                ));
            }
        }
        for (k, w) in s.water.iter().enumerate() {
            if !bbox_ok(&w.bbox) || !w.level.is_finite() {
                return Err(bad(
                    &format!("site.water[{k}]"),
                    format!("{w:?}"),
                    "a valid bbox and a finite level",
                ));
            }
        }
        if let Some(i) = &s.inflow {
            if !bbox_ok(&i.bbox) {
                return Err(bad(
                    "site.inflow.bbox",
                    format!("{:?}", i.bbox),
                    "[xmin, ymin, xmax, ymax]",
                ));
            }
        }
        if let Some(b) = &s.buildings {
            if !(b.storey_height > 0.0 && b.storey_height.is_finite()) {
                return Err(bad(
                    "site.buildings.storey_height",
                    b.storey_height.to_string(),
                    "> 0 m",
                ));
            }
            if let Some(h) = b.default_height {
                if !(h > 0.0 && h.is_finite()) {
                    return Err(bad("site.buildings.default_height", h.to_string(), "> 0 m"));
                }
            }
        }
        Ok(())
    }
}
