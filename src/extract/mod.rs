//! `runup extract DIR/run -o DIR/maps`: one GeoTIFF per hazard field, PNG quicklooks and
//! summary.json from the run's hazard.h5.

pub mod compare;
mod quicklook;
pub mod sweep;

pub use quicklook::{viridis, Look};

use crate::hazard::summary::{summarize, Footprint};
use crate::hazard::Accumulators;
use crate::io::geotiff::{write_map, MapRaster};
use crate::io::hazard_h5::{read_run_hazard, HazardMaps};
use crate::Error;
use std::path::Path;
use std::process::ExitCode;

/// The products: file stem (GeoClaw fgmax names), unit, description, quicklook or not.
const PRODUCTS: [(&str, &str, &str, bool); 6] = [
    ("h", "m", "maximum flow depth", true),
    ("s", "m/s", "maximum speed", true),
    ("hss", "m3/s2", "maximum momentum flux h*s^2", true),
    (
        "arrival_time",
        "s",
        "arrival time (first rise above the arrival depth)",
        true,
    ),
    ("tmax_h", "s", "time of the maximum depth", false),
    ("eta", "m", "maximum surface elevation", false),
];

/// The south-up accumulators of a hazard file (for the summary).
fn accumulators(m: &HazardMaps) -> Accumulators {
    let g = &m.grid;
    let south_up = |name: &str| -> Vec<f64> {
        let v = &m.fields.iter().find(|(n, _)| n == name).expect("field").1;
        crate::io::hazard_h5::north_up(g, v)
    };
    let ground = south_up("ground");
    let mut a = Accumulators::new(g.clone(), 1.0, m.meta.dim, None, ground.clone(), ground);
    a.unit = m.unit;
    a.h0 = south_up("h0");
    a.h = south_up("h");
    a.s = south_up("s");
    a.hss = south_up("hss");
    a.arrival_time = south_up("arrival_time");
    a.tmax_h = south_up("tmax_h");
    a.updates = m.updates;
    a
}

/// Extract settings (`--settings FILE`, TOML).
#[derive(Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct Settings {
    /// GeoTIFFs to write. Default: all six.
    #[serde(default = "all")]
    products: Vec<String>,
    /// PNG quicklooks to draw. Default: h, s, hss, arrival_time.
    #[serde(default = "looks")]
    quicklooks: Vec<String>,
    /// Depth classes of the h quicklook, m (increasing, > 0). Default 0.3, 0.5, 1, 2, 5 (the
    /// classes of flood-hazard guidance at full scale); a lab site gives its own.
    #[serde(default = "depth_classes")]
    depth_classes: Vec<f64>,
    /// What the run is, on the quicklooks' titles (e.g. "reservoir-release scenario").
    /// Default: none. The particles across the depth are added to it.
    #[serde(default)]
    label: String,
}

fn depth_classes() -> Vec<f64> {
    vec![0.3, 0.5, 1.0, 2.0, 5.0]
}

fn all() -> Vec<String> {
    PRODUCTS.iter().map(|p| p.0.to_string()).collect()
}

fn looks() -> Vec<String> {
    PRODUCTS
        .iter()
        .filter(|p| p.3)
        .map(|p| p.0.to_string())
        .collect()
}

fn settings(path: Option<&Path>) -> Result<Settings, Error> {
    let Some(p) = path else {
        return Ok(Settings {
            products: all(),
            quicklooks: looks(),
            depth_classes: depth_classes(),
            label: String::new(),
        });
    };
    let text =
        std::fs::read_to_string(p).map_err(|e| format!("cannot read {}: {e}", p.display()))?;
    let s: Settings =
        toml::from_str(&text).map_err(|e| format!("extract settings {}: {e}", p.display()))?;
    for n in s.products.iter().chain(&s.quicklooks) {
        if !PRODUCTS.iter().any(|p| p.0 == n) {
            return Err(format!(
                "extract settings {}: unknown product `{n}` (expected one of h, s, hss, \
                 arrival_time, tmax_h, eta)",
                p.display()
            )
            .into());
        }
    }
    if let Some(n) = s.quicklooks.iter().find(|n| !s.products.contains(n)) {
        return Err(format!(
            "extract settings {}: quicklook `{n}` is not among the products {:?}; expected a \
             quicklook of a product that is made (add it to `products`)",
            p.display(),
            s.products
        )
        .into());
    }
    let c = &s.depth_classes;
    if c.is_empty()
        || c.iter().any(|v| !(v.is_finite() && *v > 0.0))
        || c.windows(2).any(|w| w[1] <= w[0])
    {
        return Err(format!(
            "extract settings {}: depth_classes = {c:?}: expected increasing depths > 0 m",
            p.display()
        )
        .into());
    }
    Ok(s)
}

/// Runs `runup extract`.
pub fn extract(run: &Path, out: &Path, settings_file: Option<&Path>) -> Result<ExitCode, Error> {
    let set = settings(settings_file)?;
    // A decomposed run leaves one tile per rank instead of hazard.h5: read together here.
    let Some((maps, file)) = read_run_hazard(run)? else {
        return Err(format!(
            "{} missing: extract needs a finished run (a scene with [hazard] every = 0 writes none)",
            run.join("hazard.h5").display()
        )
        .into());
    };
    refuse_other_maps(out, &file)?;
    std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let (ny, nx) = maps.shape;
    let off = maps.meta.offset;
    let local: Vec<Footprint> = maps
        .meta
        .buildings
        .iter()
        .map(|b| b.shifted([-off[0], -off[1]]))
        .collect();
    let acc = accumulators(&maps);
    let summary = summarize(&acc, &local, off, maps.meta.dim);
    let mut written = Vec::new();
    let loads = body_products(run, out, &maps, &acc, &mut written)?;
    let across = summary
        .depth_in_particles
        .as_ref()
        .map_or(String::new(), |p| {
            format!(
                "{:.1} particles across the depth (median; 90 %: {:.1}; d = {} m)",
                p.p50, p.p90, p.spacing
            )
        });
    let outlined = if loads.is_empty() {
        ""
    } else {
        "red outlines: buildings that took a load"
    };
    let note = [set.label.as_str(), across.as_str(), outlined]
        .iter()
        .filter(|s| !s.is_empty())
        .copied()
        .collect::<Vec<_>>()
        .join(", ");
    let mut driver = "";
    for (name, unit, what, _) in PRODUCTS {
        if !set.products.iter().any(|p| p == name) {
            continue;
        }
        let look = set.quicklooks.iter().any(|p| p == name);
        let v = &maps
            .fields
            .iter()
            .find(|(n, _)| n == name)
            .ok_or("field")?
            .1;
        let path = out.join(format!("{name}.tif"));
        driver = write_map(
            &path,
            &MapRaster {
                values: v,
                size: (nx, ny),
                geotransform: maps.geotransform,
                crs_wkt: &maps.meta.crs_wkt,
                description: &format!("{name}: {what} ({unit})"),
            },
        )?;
        written.push(path);
        if look {
            let png = out.join(format!("{name}.png"));
            let look = quicklook::Look {
                classes: (name == "h").then(|| set.depth_classes.clone()),
                note: note.clone(),
                loaded: loads.iter().map(|l| l.name.clone()).collect(),
            };
            quicklook::quicklook(&png, &maps, name, unit, &look)?;
            written.push(png);
        }
    }
    let mut json = serde_json::to_value(&summary)?;
    json["body_loads"] = serde_json::to_value(&loads)?;
    json["crs_wkt"] = maps.meta.crs_wkt.clone().into();
    json["geotiff_driver"] = driver.into();
    json["source"] = file.display().to_string().into();
    let path = out.join("summary.json");
    std::fs::write(&path, serde_json::to_string_pretty(&json)?)
        .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    written.push(path);
    for p in &written {
        println!("{}", p.display());
    }
    Ok(ExitCode::SUCCESS)
}

/// The loads on the run's buildings and obstacles (its forces.csv and bodies.json; none
/// without them): their products, and `buildings.gpkg` (the loaded footprints in the maps'
/// CRS with those products as attributes) added to `written`.
fn body_products(
    run: &Path,
    out: &Path,
    maps: &crate::io::hazard_h5::HazardMaps,
    acc: &crate::hazard::Accumulators,
    written: &mut Vec<std::path::PathBuf>,
) -> Result<Vec<crate::loads::BodyLoad>, Error> {
    let (rows_file, bodies_file) = (run.join("forces.csv"), run.join("bodies.json"));
    if !rows_file.exists() || !bodies_file.exists() {
        return Ok(Vec::new());
    }
    let rows = crate::loads::read_forces(&rows_file)?;
    let text = std::fs::read_to_string(&bodies_file)
        .map_err(|e| format!("{}: {e}", bodies_file.display()))?;
    let bodies: Vec<crate::loads::Body> = serde_json::from_str(&text)
        .map_err(|e| format!("{}: not a list of bodies: {e}", bodies_file.display()))?;
    let loads = crate::loads::body_loads(&rows, &bodies, Some(acc), maps.meta.dim);
    if maps.meta.dim == 3 && !loads.is_empty() {
        let off = maps.meta.offset;
        let features: Vec<crate::io::footprints::PolygonFeature> = loads
            .iter()
            .map(|l| crate::io::footprints::PolygonFeature {
                ring: bodies[l.body as usize - 1]
                    .ring
                    .iter()
                    .map(|p| [p[0] + off[0], p[1] + off[1]])
                    .collect(),
                name: l.name.clone(),
                values: vec![
                    l.peak_force_n,
                    l.peak_time_s,
                    l.peak_direction_deg,
                    l.face_width_m,
                    l.force_per_metre_n_per_m,
                    l.peak_overturning_moment_nm,
                    l.peak_momentum_flux_front.unwrap_or(f64::NAN),
                ],
            })
            .collect();
        let path = out.join("buildings.gpkg");
        crate::io::footprints::write_polygons(
            &path,
            "loads",
            &maps.meta.crs_wkt,
            &LOAD_FIELDS,
            &features,
        )?;
        written.push(path);
    }
    Ok(loads)
}

/// The numeric fields of buildings.gpkg, in `BodyLoad`'s units.
const LOAD_FIELDS: [&str; 7] = [
    "peak_force_n",
    "peak_time_s",
    "peak_direction_deg",
    "face_width_m",
    "force_per_metre_n_per_m",
    "peak_overturning_moment_nm",
    "peak_hu2_front_m3_s2",
];

/// A maps folder holds one run's maps: refuses `out` when its summary.json names another
/// run's hazard.h5 than `file` (re-extracting the same run into it is fine).
fn refuse_other_maps(out: &Path, file: &Path) -> Result<(), Error> {
    let Ok(text) = std::fs::read_to_string(out.join("summary.json")) else {
        return Ok(());
    };
    let source = serde_json::from_str::<serde_json::Value>(&text)
        .ok()
        .and_then(|j| j["source"].as_str().map(std::path::PathBuf::from));
    let same = |a: &Path, b: &Path| match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => a == b,
    };
    match source {
        Some(src) if same(&src, file) => Ok(()),
        other => Err(format!(
            "{} holds the maps of another run ({}); expected a maps folder of its own for {} \
             (remove the folder or give another -o)",
            out.display(),
            other.map_or("unknown".into(), |p| p.display().to_string()),
            file.display()
        )
        .into()),
    }
}
