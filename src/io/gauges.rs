//! Gauge files: CSV (name, x, y) or OGR point layers in any CRS, reprojected to the scene's
//! CRS (its terrain raster's) and appended to the scene's gauges.

use crate::scene::{GaugeSpec, Scene};
use gdal::spatial_ref::{AxisMappingStrategy, CoordTransform, SpatialRef};
use gdal::vector::LayerAccess;
use gdal::Dataset;
use std::path::Path;

type Error = Box<dyn std::error::Error + Send + Sync>;

/// Gauge rows: name, x, y.
type Rows = Vec<(String, f64, f64)>;

/// (name, x, y) rows of a CSV file with a header naming the columns name, x, y.
fn read_csv(path: &Path) -> Result<Rows, Error> {
    let text =
        std::fs::read_to_string(path).map_err(|e| format!("gauge file {}: {e}", path.display()))?;
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let (_, head) = lines
        .next()
        .ok_or(format!("gauge file {}: empty", path.display()))?;
    let cols: Vec<String> = head.split(',').map(|c| c.trim().to_lowercase()).collect();
    let col = |n: &str| {
        cols.iter().position(|c| c == n).ok_or(format!(
            "gauge file {}: no column `{n}` in the header (found: {})",
            path.display(),
            cols.join(", ")
        ))
    };
    let (cn, cx, cy) = (col("name")?, col("x")?, col("y")?);
    let mut out = Vec::new();
    for (k, l) in lines {
        let v: Vec<&str> = l.split(',').map(str::trim).collect();
        let num = |c: usize, what: &str| -> Result<f64, Error> {
            v.get(c).and_then(|s| s.parse().ok()).ok_or_else(|| {
                format!(
                    "gauge file {} line {}: {what} is not a number",
                    path.display(),
                    k + 1
                )
                .into()
            })
        };
        let name = v.get(cn).map_or(String::new(), |s| s.to_string());
        out.push((name, num(cx, "x")?, num(cy, "y")?));
    }
    Ok(out)
}

/// (name, x, y) of the points of an OGR layer and its CRS.
fn read_vector(path: &Path) -> Result<(Rows, Option<SpatialRef>), Error> {
    let bad = |e: &dyn std::fmt::Display| format!("gauge file {}: {e}", path.display());
    let ds = Dataset::open(path).map_err(|e| bad(&e))?;
    let mut layer = ds.layer(0).map_err(|e| bad(&e))?;
    let srs = layer.spatial_ref();
    let name_idx = layer.defn().fields().position(|f| f.name() == "name");
    let mut out = Vec::new();
    for f in layer.features() {
        let fid = f.fid().unwrap_or(0);
        let g = f
            .geometry()
            .ok_or_else(|| bad(&format!("feature {fid} has no geometry")))?;
        if g.geometry_type() != gdal::vector::OGRwkbGeometryType::wkbPoint {
            return Err(bad(&format!("feature {fid} is not a point")).into());
        }
        let (x, y, _) = g.get_point(0);
        let name = name_idx
            .and_then(|i| f.field_as_string(i).ok().flatten())
            .unwrap_or_else(|| format!("g{fid}"));
        out.push((name, x, y));
    }
    Ok((out, srs))
}

/// Reads the scene's gauge file, if any, into its gauges (local coordinates: a file with a
/// CRS is reprojected to the terrain's and shifted by the scene's origin; one without is taken
/// in local coordinates).
pub fn load_scene_gauges(scene: &mut Scene) -> Result<(), Error> {
    let Some(path) = scene.hazard.gauges.clone() else {
        return Ok(());
    };
    if !path.exists() {
        return Err(format!(
            "gauge file {} (hazard.gauges) does not exist",
            path.display()
        )
        .into());
    }
    let csv = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("csv"));
    let (mut pts, src) = if csv {
        let src = match &scene.hazard.gauge_crs {
            Some(c) => Some(
                SpatialRef::from_definition(c)
                    .map_err(|e| format!("hazard.gauge_crs = {c:?}: not a CRS GDAL knows ({e})"))?,
            ),
            None => None,
        };
        (read_csv(&path)?, src)
    } else {
        read_vector(&path)?
    };
    if let Some(mut src) = src {
        let wkt = scene.terrain.as_ref().and_then(|t| t.crs_wkt.clone());
        let Some(wkt) = wkt.filter(|w| !w.is_empty()) else {
            return Err(format!(
                "gauge file {} has a CRS but the scene has none to reproject to (no terrain \
                 raster with a CRS); give the gauges in scene coordinates",
                path.display()
            )
            .into());
        };
        let mut dst = SpatialRef::from_wkt(&wkt)?;
        src.set_axis_mapping_strategy(AxisMappingStrategy::TraditionalGisOrder);
        dst.set_axis_mapping_strategy(AxisMappingStrategy::TraditionalGisOrder);
        let ct = CoordTransform::new(&src, &dst)
            .map_err(|e| format!("gauge file {}: cannot reproject ({e})", path.display()))?;
        let mut xs: Vec<f64> = pts.iter().map(|p| p.1).collect();
        let mut ys: Vec<f64> = pts.iter().map(|p| p.2).collect();
        ct.transform_coords(&mut xs, &mut ys, &mut [])
            .map_err(|e| format!("gauge file {}: reprojection failed ({e})", path.display()))?;
        // Map coordinates → local: the scene's origin subtracted.
        for (k, p) in pts.iter_mut().enumerate() {
            (p.1, p.2) = (xs[k] - scene.origin[0], ys[k] - scene.origin[1]);
        }
    }
    if pts.is_empty() {
        return Err(format!(
            "gauge file {} (hazard.gauges): no gauges in it (a header and no rows); expected \
             one row per gauge: name, x, y",
            path.display()
        )
        .into());
    }
    for (name, x, y) in pts {
        // A name is a column of gauges.csv: one of its own, without a comma or a quote.
        let bad = if name.trim().is_empty() {
            Some("an empty name")
        } else if name.contains([',', '"', '\n', '\r']) {
            Some("a comma, quote or line break in the name")
        } else if scene.gauge.iter().any(|g| g.name == name) {
            Some("a name given twice")
        } else {
            None
        };
        if let Some(why) = bad {
            return Err(format!(
                "gauge file {} (hazard.gauges): gauge {name:?}: {why}; expected a name of its \
                 own without commas or quotes (it heads columns of gauges.csv)",
                path.display()
            )
            .into());
        }
        scene.gauge.push(GaugeSpec { name, at: [x, y] });
    }
    scene.validate_hazard()?;
    Ok(())
}
