//! `runup extract DIR/run -o DIR/maps`: one GeoTIFF per hazard field, PNG quicklooks and
//! summary.json from the run's hazard.h5.

use super::Error;
use crate::hazard::summary::{summarize, Footprint};
use crate::hazard::Accumulators;
use crate::io::geotiff::{write_map, MapRaster};
use crate::output::{read_hazard, HazardMaps};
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
        crate::output::north_up(g, v)
    };
    let mut a = Accumulators::new(g.clone(), 1.0, m.meta.dim, None, south_up("ground"));
    a.h0 = south_up("h0");
    a.h = south_up("h");
    a.s = south_up("s");
    a.hss = south_up("hss");
    a.arrival_time = south_up("arrival_time");
    a.tmax_h = south_up("tmax_h");
    a.updates = m.updates;
    a.cost_s = m.cost_s;
    a
}

/// Runs `runup extract`.
pub fn extract(run: &Path, out: &Path) -> Result<ExitCode, Error> {
    let file = run.join("hazard.h5");
    if !file.exists() {
        return Err(format!(
            "{} missing: extract needs a finished run (a scene with [hazard] every = 0 writes none)",
            file.display()
        )
        .into());
    }
    let maps = read_hazard(&file)?;
    std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let (ny, nx) = maps.shape;
    let mut written = Vec::new();
    let mut driver = "";
    for (name, unit, what, look) in PRODUCTS {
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
            crate::output::quicklook(&png, &maps, name, unit)?;
            written.push(png);
        }
    }
    let off = maps.meta.offset;
    let local: Vec<Footprint> = maps
        .meta
        .buildings
        .iter()
        .map(|b| Footprint {
            name: b.name.clone(),
            ring: b
                .ring
                .iter()
                .map(|p| [p[0] - off[0], p[1] - off[1]])
                .collect(),
        })
        .collect();
    let summary = summarize(&accumulators(&maps), &local, off, maps.meta.dim);
    let mut json = serde_json::to_value(&summary)?;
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
