//! `runup rasterize`: site file → DEM and footprints (GDAL/OGR) → lattice particles →
//! particles.h5, with a memory estimate checked before any particle is made.

use super::site_file::SiteFile;
use crate::io::error::InputError;
use crate::io::footprints::{read_buildings, FootprintStats};
use crate::io::{dem::read_dem, particles_h5, sha256_file};
use crate::terrain::{self, NodataPolicy, RasterParams};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Solve memory per particle, bytes: the 3-D EISPH state measured by `runup bench` (113 B
/// peak since issue 10) plus the snapshot's gather and conversion buffers, rounded up.
pub const SOLVE_BYTES_PER_PARTICLE: f64 = 200.0;
/// Column-pass memory per lattice column, bytes (grids of ground, building, three levels,
/// water, and two sliding-minimum buffers).
const COLUMN_BYTES: f64 = 76.0;

/// How to run the stage.
#[derive(Clone, Debug, Default)]
pub struct RasterizeOptions {
    /// Spacing d, m; overrides the site's `spacing`.
    pub spacing: Option<f64>,
    /// Output directory (particles.h5, rasterize.json).
    pub out_dir: PathBuf,
    /// Count and estimate only; write nothing.
    pub dry_run: bool,
    /// Show a progress bar.
    pub progress: bool,
    /// Memory available to the solve, bytes. Default: MemAvailable of /proc/meminfo.
    pub mem_available: Option<f64>,
}

/// What the stage did (also written as rasterize.json).
#[derive(Clone, Debug, serde::Serialize)]
pub struct RasterizeSummary {
    /// Site name.
    pub site: String,
    /// Spacing d, m.
    pub spacing: f64,
    /// Particles per kind.
    pub fluid: usize,
    /// Wall particles.
    pub wall: usize,
    /// Dummy particles.
    pub dummy: usize,
    /// Lattice columns.
    pub columns: usize,
    /// Nodata cells filled.
    pub nodata_filled: usize,
    /// Footprint reading, when there are buildings.
    pub footprints: Option<FootprintStats>,
    /// Fluid volume count × d³, m³.
    pub fluid_volume_m3: f64,
    /// Memory the solve needs, bytes (particles × SOLVE_BYTES_PER_PARTICLE).
    pub solve_memory_bytes: f64,
    /// Memory available, bytes.
    pub available_memory_bytes: f64,
    /// Wall time of the stage, s.
    pub wall_s: f64,
    /// Particles made per second of wall time.
    pub particles_per_s: f64,
    /// particles.h5, unless a dry run.
    pub output: Option<PathBuf>,
}

/// MemAvailable of /proc/meminfo, bytes (∞ where unknown).
pub fn mem_available() -> f64 {
    std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("MemAvailable:"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse::<f64>().ok())
        })
        .map_or(f64::INFINITY, |kib| kib * 1024.0)
}

fn intersect(a: [f64; 4], b: [f64; 4]) -> Option<[f64; 4]> {
    let r = [
        a[0].max(b[0]),
        a[1].max(b[1]),
        a[2].min(b[2]),
        a[3].min(b[3]),
    ];
    (r[2] > r[0] && r[3] > r[1]).then_some(r)
}

/// Particles the site will make, estimated from the DEM cells (before the lattice exists):
/// water depth / d per column plus the solid layers, plus building shells.
fn estimate(hf: &terrain::HeightField, p: &RasterParams, buildings: &[terrain::Building]) -> f64 {
    let d = p.spacing;
    let [x0, y0, x1, y1] = p.roi;
    let columns = ((x1 - x0) / d).floor().max(1.0) * ((y1 - y0) / d).floor().max(1.0);
    let mut wet = 0.0;
    for j in 0..hf.ny {
        for i in 0..hf.nx {
            let (x, y) = (
                hf.x0 + (i as f64 + 0.5) * hf.dx,
                hf.y0 + (j as f64 + 0.5) * hf.dy,
            );
            if x < x0 || x > x1 || y < y0 || y > y1 {
                continue;
            }
            let z = hf.z[j * hf.nx + i];
            let mut level = p.still_water.unwrap_or(f64::NEG_INFINITY);
            for w in &p.water {
                if x >= w.bbox[0] && x <= w.bbox[2] && y >= w.bbox[1] && y <= w.bbox[3] {
                    level = level.max(w.level);
                }
            }
            wet += (level - z).max(0.0) * hf.dx * hf.dy;
        }
    }
    let shells: f64 = buildings
        .iter()
        .map(|b| {
            use geo::{Area, Euclidean, Length};
            let perim: f64 = b
                .polygon
                .0
                .iter()
                .map(|q| Euclidean.length(q.exterior()))
                .sum();
            (b.polygon.unsigned_area() + perim * b.height) / (d * d) * p.layers as f64
        })
        .sum();
    wet / d.powi(3) + columns * p.layers as f64 * 1.2 + shells
}

/// Runs the stage.
pub fn rasterize_site(path: &Path, o: &RasterizeOptions) -> Result<RasterizeSummary, InputError> {
    let t0 = Instant::now();
    let file = SiteFile::load(path)?;
    let s = &file.site;
    let d = o.spacing.unwrap_or(s.spacing);
    if !(d > 0.0 && d.is_finite()) {
        return Err(InputError::Field {
            path: path.into(),
            field: "--res".into(),
            value: d.to_string(),
            expected: "a spacing > 0 m".into(),
        });
    }
    let mut dem = read_dem(&s.dem, s.crs.as_deref())?;
    let holes = dem.field.holes();
    if holes > 0 {
        let filled = match s.nodata {
            NodataPolicy::Error => None,
            NodataPolicy::Fill => dem.field.fill_holes(),
        };
        if filled.is_none() {
            let policy = if s.nodata == NodataPolicy::Error {
                "site.nodata = \"error\""
            } else {
                "no valid cell to fill from"
            };
            return Err(InputError::Nodata {
                path: s.dem.clone(),
                holes,
                policy,
            });
        }
        tracing::warn!(dem = %s.dem.display(), cells = holes, "nodata cells filled from their neighbours");
    }
    let extent = dem.field.extent();
    let polygon = s.roi_polygon.as_ref().map(|v| {
        geo::Polygon::new(
            v.iter().map(|p| geo::coord! { x: p[0], y: p[1] }).collect(),
            vec![],
        )
    });
    let asked = match (&polygon, s.roi) {
        (Some(p), _) => geo::BoundingRect::bounding_rect(p)
            .map_or(extent, |r| [r.min().x, r.min().y, r.max().x, r.max().y]),
        (None, Some(r)) => r,
        (None, None) => extent,
    };
    let roi = intersect(asked, extent).ok_or_else(|| InputError::RoiOutside {
        path: s.dem.clone(),
        roi: asked,
        extent,
    })?;
    let (buildings, fstats) = match &s.buildings {
        Some(b) => {
            let (v, st) = read_buildings(b, &dem.srs, roi)?;
            tracing::info!(
                kept = st.kept,
                skipped = st.skipped,
                repaired = st.repaired,
                outside = st.outside,
                reprojected = st.reprojected,
                "footprints read"
            );
            (v, Some(st))
        }
        None => (Vec::new(), None),
    };
    let params = RasterParams {
        spacing: d,
        roi,
        roi_polygon: polygon,
        still_water: s.still_water_level,
        connected: s.connected_water,
        water: s.water.clone(),
        layers: s.wall_layers,
    };
    let avail = o.mem_available.unwrap_or_else(mem_available);
    let columns_est = ((roi[2] - roi[0]) / d).floor() * ((roi[3] - roi[1]) / d).floor();
    let check = |particles: f64| -> Result<(), InputError> {
        let need = particles * SOLVE_BYTES_PER_PARTICLE + columns_est * COLUMN_BYTES;
        if need > avail {
            return Err(InputError::Memory {
                spacing: d,
                particles: particles as usize,
                need_gib: need / 1024f64.powi(3),
                avail_gib: avail / 1024f64.powi(3),
            });
        }
        Ok(())
    };
    check(estimate(&dem.field, &params, &buildings))?;
    let z0 = terrain::z_origin(&dem.field, d);
    let cols = terrain::columns(&dem.field, &buildings, &params, z0);
    let counts = terrain::count(&cols, z0, d);
    let asked = s.still_water_level.is_some() || !s.water.is_empty();
    if counts[0] == 0 && asked && s.inflow.is_none() {
        return Err(InputError::Field {
            path: path.into(),
            field: "site.still_water_level / site.water".into(),
            value: format!("no fluid particle at d = {d} m"),
            expected: "water above the ground somewhere in the region (every water level lies \
                       under the DEM, or the water regions miss it)"
                .into(),
        });
    }
    let total: usize = counts.iter().sum();
    check(total as f64)?;
    let mut summary = RasterizeSummary {
        site: s.name.clone(),
        spacing: d,
        fluid: counts[0],
        wall: counts[1],
        dummy: counts[2],
        columns: cols.nx * cols.ny,
        nodata_filled: holes,
        footprints: fstats,
        fluid_volume_m3: counts[0] as f64 * d.powi(3),
        solve_memory_bytes: total as f64 * SOLVE_BYTES_PER_PARTICLE,
        available_memory_bytes: avail,
        wall_s: 0.0,
        particles_per_s: 0.0,
        output: None,
    };
    if o.dry_run {
        summary.wall_s = t0.elapsed().as_secs_f64();
        return Ok(summary);
    }
    let bar = if o.progress {
        ProgressBar::new(cols.ny as u64)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template("rasterize {bar:30} {percent:>3}% ETA {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let t_emit = Instant::now();
    let r = terrain::emit(&cols, &params, z0, &|n| bar.inc(n));
    bar.finish_and_clear();
    let emit_s = t_emit.elapsed().as_secs_f64();
    tracing::info!(
        particles = total,
        seconds = emit_s,
        particles_per_s = total as f64 / emit_s,
        "particles made"
    );
    write_output(path, o, &file, &r, &cols, &dem.wkt, &buildings)?;
    summary.wall_s = t0.elapsed().as_secs_f64();
    summary.particles_per_s = total as f64 / summary.wall_s;
    summary.output = Some(o.out_dir.join("particles.h5"));
    let json = o.out_dir.join("rasterize.json");
    std::fs::write(
        &json,
        serde_json::to_string_pretty(&summary).unwrap_or_default(),
    )
    .map_err(|e| InputError::Write {
        path: json,
        message: e.to_string(),
    })?;
    Ok(summary)
}

fn write_output(
    site_path: &Path,
    o: &RasterizeOptions,
    file: &SiteFile,
    r: &terrain::Rasterized,
    cols: &terrain::Columns,
    wkt: &str,
    buildings: &[terrain::Building],
) -> Result<(), InputError> {
    let s = &file.site;
    let out = o.out_dir.join("particles.h5");
    let werr = |m: String| InputError::Write {
        path: out.clone(),
        message: m,
    };
    std::fs::create_dir_all(&o.out_dir).map_err(|e| werr(e.to_string()))?;
    let mut sources = vec![site_path.to_path_buf(), s.dem.clone()];
    if let Some(b) = &s.buildings {
        sources.push(b.path.clone());
    }
    let sources: Vec<serde_json::Value> = sources
        .iter()
        .map(|p| serde_json::json!({"path": p.display().to_string(), "sha256": sha256_file(p).unwrap_or_default()}))
        .collect();
    let labels: Vec<&str> = buildings.iter().map(|b| b.label.as_str()).collect();
    let ground: Vec<f64> = cols.ground.iter().map(|g| g - r.origin[2]).collect();
    let meta = particles_h5::ParticlesMeta {
        site: s.name.clone(),
        crs_wkt: wkt.into(),
        origin: r.origin,
        spacing: o.spacing.unwrap_or(s.spacing),
        counts: r.counts.map(|c| c as u64),
        grid: [cols.nx as u64, cols.ny as u64],
        still_water_level: s.still_water_level.unwrap_or(f64::NAN),
        inflow_local: s.inflow.map_or(Vec::new(), |i| {
            vec![
                i.bbox[0] - r.origin[0],
                i.bbox[1] - r.origin[1],
                i.bbox[2] - r.origin[0],
                i.bbox[3] - r.origin[1],
            ]
        }),
        sources_json: serde_json::Value::Array(sources).to_string(),
        buildings_json: serde_json::to_string(&labels).unwrap_or_default(),
    };
    particles_h5::write(&out, r, &ground, &meta).map_err(|e| werr(e.to_string()))
}
