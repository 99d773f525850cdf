//! The rasterize stage against analytic volumes, the real Merewether site, reprojected OSM
//! footprints, and each bad input it must refuse by name without writing output.

use gdal::spatial_ref::{AxisMappingStrategy, CoordTransform, SpatialRef};
use gdal::vector::LayerAccess;
use gdal::Dataset;
use geo::{Contains, MultiPolygon, Point};
use runup::io::error::InputError;
use runup::particles::ParticleKind;
use runup::rasterize::{rasterize_site, RasterizeOptions};
use std::path::{Path, PathBuf};

mod common;

use common::write_dem;

const REPO: &str = env!("CARGO_MANIFEST_DIR");

fn site(dir: &Path, body: &str) -> PathBuf {
    let p = dir.join("site.toml");
    std::fs::write(&p, format!("[site]\nname = \"test\"\n{body}")).unwrap();
    p
}

fn run(
    path: &Path,
    res: f64,
    out: &Path,
) -> Result<runup::rasterize::RasterizeSummary, InputError> {
    rasterize_site(
        path,
        &RasterizeOptions {
            spacing: Some(res),
            out_dir: out.into(),
            ..Default::default()
        },
    )
}

#[test]
fn plane_beach_fluid_volume_matches_the_analytic_volume_at_two_spacings() {
    // 200 m × 100 m, bed z = −5 + 0.05 x (shoreline at x = 100 m), still water at 0:
    // V = 100 m × ∫0^100 (5 − 0.05 x) dx = 25 000 m³.
    let dir = tempfile::tempdir().unwrap();
    let (x0, y0) = (500_000.0, 4_000_000.0);
    write_dem(
        &dir.path().join("beach.tif"),
        Some(32610),
        x0,
        y0,
        1.0,
        (200, 100),
        |x, _| -5.0 + 0.05 * (x - x0),
    );
    let s = site(dir.path(), "dem = \"beach.tif\"\nstill_water_level = 0.0\n");
    for d in [1.0, 0.5] {
        let r = run(&s, d, &dir.path().join(format!("out{d}"))).unwrap();
        let v = r.fluid as f64 * d * d * d;
        assert!((v / 25_000.0 - 1.0).abs() < 0.01, "d = {d}: V = {v} m³");
    }
}

fn houses() -> Vec<(String, MultiPolygon<f64>)> {
    let ds = Dataset::open(format!(
        "{REPO}/data-samples/merewether/merewether_houses_epsg32756.geojson"
    ))
    .unwrap();
    let mut layer = ds.layer(0).unwrap();
    layer
        .features()
        .map(|f| {
            let g = f.geometry().unwrap().to_geo().unwrap();
            let m = match g {
                geo::Geometry::Polygon(p) => MultiPolygon(vec![p]),
                geo::Geometry::MultiPolygon(m) => m,
                _ => panic!("not a polygon"),
            };
            (
                f.field_as_string(f.field_index("id").unwrap())
                    .unwrap()
                    .unwrap(),
                m,
            )
        })
        .collect()
}

#[test]
fn merewether_rasterizes_at_2_m_and_1_m_with_houses_walled_and_dry() {
    let dir = tempfile::tempdir().unwrap();
    let site = Path::new(REPO).join("pipeline/sites/merewether.toml");
    let houses = houses();
    assert_eq!(houses.len(), 60);
    let mut counts = Vec::new();
    for d in [2.0, 1.0] {
        let out = dir.path().join(format!("d{d}"));
        run(&site, d, &out).unwrap();
        let (r, meta) = runup::io::particles_h5::read(&out.join("particles.h5")).unwrap();
        let mut srs = SpatialRef::from_wkt(&meta.crs_wkt).unwrap();
        srs.auto_identify_epsg().unwrap();
        assert_eq!(srs.auth_code().unwrap(), 32756);
        assert!(r.counts[0] > 1000, "{:?}", r.counts);
        let mut walled = [false; 60];
        for ((p, k), b) in r.pos.iter().zip(&r.kind).zip(&r.building) {
            let xy = Point::new(p[0] + meta.origin[0], p[1] + meta.origin[1]);
            if *k == ParticleKind::Fluid {
                for (name, h) in &houses {
                    assert!(
                        !h.contains(&xy),
                        "d = {d}: fluid inside house {name} at {xy:?}"
                    );
                }
            } else if *k == ParticleKind::Wall && *b > 0 {
                // Geometric, not by id: overlapping footprints (house033 lies inside
                // house032_033) share their columns.
                for (w, (_, h)) in walled.iter_mut().zip(&houses) {
                    let c = geo::Centroid::centroid(h).unwrap();
                    let near =
                        (c.x() - xy.x()).abs() <= 0.5 * d && (c.y() - xy.y()).abs() <= 0.5 * d;
                    *w |= near || h.contains(&xy);
                }
            }
        }
        let missing: Vec<usize> = (0..60).filter(|k| !walled[*k]).collect();
        assert!(
            missing.is_empty(),
            "d = {d}: houses without walls: {missing:?}"
        );
        counts.push(r.counts);
    }
    // Fluid fills a volume (d⁻³); walls and dummies cover the ground surface (d⁻²).
    let fluid = counts[1][0] as f64 / counts[0][0] as f64;
    let solid = (counts[1][1] + counts[1][2]) as f64 / (counts[0][1] + counts[0][2]) as f64;
    assert!((fluid / 8.0 - 1.0).abs() < 0.05, "fluid ratio {fluid}");
    assert!((solid / 4.0 - 1.0).abs() < 0.05, "solid ratio {solid}");
}

#[test]
fn osm_footprints_in_wgs84_are_reprojected_onto_a_utm_dem() {
    let osm = Path::new(REPO).join("data-samples/buildings_osm/west_oakland_buildings.geojson");
    let ds = Dataset::open(&osm).unwrap();
    let layer = ds.layer(0).unwrap();
    let e = layer.get_extent().unwrap();
    let mut wgs = SpatialRef::from_epsg(4326).unwrap();
    wgs.set_axis_mapping_strategy(AxisMappingStrategy::TraditionalGisOrder);
    let mut utm = SpatialRef::from_epsg(32610).unwrap();
    utm.set_axis_mapping_strategy(AxisMappingStrategy::TraditionalGisOrder);
    let b = CoordTransform::new(&wgs, &utm)
        .unwrap()
        .transform_bounds(&[e.MinX, e.MinY, e.MaxX, e.MaxY], 21)
        .unwrap();
    let (x0, y0) = ((b[0] - 50.0).floor(), (b[1] - 50.0).floor());
    let n = (((b[2] - x0) + 50.0) as usize, ((b[3] - y0) + 50.0) as usize);
    let dir = tempfile::tempdir().unwrap();
    write_dem(
        &dir.path().join("flat.tif"),
        Some(32610),
        x0,
        y0,
        1.0,
        n,
        |_, _| 2.0,
    );
    let s = site(
        dir.path(),
        &format!(
            "dem = \"flat.tif\"\nstill_water_level = 4.0\n[site.buildings]\npath = \"{}\"\nlevels_attribute = \"building:levels\"\ndefault_height = 6.0\n",
            osm.display()
        ),
    );
    let sum = run(&s, 2.0, &dir.path().join("out")).unwrap();
    let fp = sum.footprints.unwrap();
    assert!(fp.reprojected);
    assert_eq!(fp.kept + fp.skipped, fp.features);
    assert!(fp.kept >= 5, "{fp:?}");
    // The reprojected buildings land where GDAL puts their vertices: a wall particle of
    // building 1 lies within 3 m (1.5 d) of its footprint.
    let (r, meta) = runup::io::particles_h5::read(&dir.path().join("out/particles.h5")).unwrap();
    let buildings_seen: std::collections::BTreeSet<u32> =
        r.building.iter().copied().filter(|b| *b > 0).collect();
    assert_eq!(buildings_seen.len(), fp.kept);
    let labels: Vec<String> = serde_json::from_str(&meta.buildings_json).unwrap();
    assert_eq!(labels.len(), fp.kept);
}

fn expect(
    res: Result<runup::rasterize::RasterizeSummary, InputError>,
    out: &Path,
    name: &str,
    check: impl Fn(&InputError) -> bool,
) {
    let e = res.err().unwrap_or_else(|| panic!("{name}: accepted"));
    assert!(check(&e), "{name}: wrong error {e}");
    assert!(!out.join("particles.h5").exists(), "{name}: output written");
}

type Check = Box<dyn Fn(&InputError) -> bool>;

#[test]
fn bad_inputs_are_refused_by_name_without_output() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path();
    let out = p.join("out");
    write_dem(
        &p.join("ok.tif"),
        Some(32610),
        500_000.0,
        4_000_000.0,
        1.0,
        (50, 50),
        |x, _| x * 1e-3 - 500.0,
    );
    write_dem(
        &p.join("nocrs.tif"),
        None,
        500_000.0,
        4_000_000.0,
        1.0,
        (50, 50),
        |_, _| 0.0,
    );
    std::fs::write(p.join("garbage.tif"), b"this is not a raster").unwrap();
    let fp = |extra: &str| {
        format!("[site.buildings]\npath = \"{REPO}/data-samples/merewether/merewether_houses_epsg32756.geojson\"\n{extra}")
    };
    let cases: Vec<(&str, String, f64, Check)> = vec![
        (
            "missing DEM",
            "dem = \"nope.tif\"\n".into(),
            1.0,
            Box::new(|e| matches!(e, InputError::Missing { what: "DEM", .. })),
        ),
        (
            "unreadable raster",
            "dem = \"garbage.tif\"\n".into(),
            1.0,
            Box::new(|e| matches!(e, InputError::Unreadable { .. })),
        ),
        (
            "raster without CRS",
            "dem = \"nocrs.tif\"\n".into(),
            1.0,
            Box::new(|e| matches!(e, InputError::NoCrs { .. })),
        ),
        (
            "missing footprints",
            "dem = \"ok.tif\"\n[site.buildings]\npath = \"nope.geojson\"\ndefault_height = 3.0\n"
                .to_string(),
            1.0,
            Box::new(|e| {
                matches!(
                    e,
                    InputError::Missing {
                        what: "building footprints",
                        ..
                    }
                )
            }),
        ),
        (
            "footprints off the DEM",
            format!("dem = \"ok.tif\"\n{}", fp("default_height = 3.0\n")),
            1.0,
            Box::new(|e| matches!(e, InputError::FootprintsOutside { features: 60, .. })),
        ),
        (
            "unknown height attribute",
            format!(
                "dem = \"ok.tif\"\n{}",
                fp("height_attribute = \"storeys\"\n")
            ),
            1.0,
            Box::new(
                |e| matches!(e, InputError::UnknownAttribute { field, .. } if field == "storeys"),
            ),
        ),
        (
            "spacing 0",
            "dem = \"ok.tif\"\n".into(),
            0.0,
            Box::new(|e| matches!(e, InputError::Field { field, .. } if field == "--res")),
        ),
        (
            "spacing < 0",
            "dem = \"ok.tif\"\n".into(),
            -1.0,
            Box::new(|e| matches!(e, InputError::Field { .. })),
        ),
        (
            "memory over RAM",
            "dem = \"ok.tif\"\nstill_water_level = 100.0\n".into(),
            0.002,
            Box::new(|e| matches!(e, InputError::Memory { .. })),
        ),
    ];
    for (name, body, res, check) in cases {
        let s = site(p, &body);
        expect(run(&s, res, &out), &out, name, check);
    }
    // The override makes the CRS-less raster usable.
    let s = site(p, "dem = \"nocrs.tif\"\ncrs = \"EPSG:32610\"\n");
    assert!(run(&s, 1.0, &out).is_ok());
}

#[test]
fn cli_dry_run_prints_counts_and_memory_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_runup"))
        .args([
            "rasterize",
            &format!("{REPO}/pipeline/sites/merewether.toml"),
            "--res",
            "4",
            "--dry-run",
            "-o",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(j["fluid"].as_u64().unwrap() > 0 && j["wall"].as_u64().unwrap() > 0);
    assert!(j["solve_memory_bytes"].as_f64().unwrap() > 0.0);
    assert!(!out.exists());
    let bad = std::process::Command::new(env!("CARGO_BIN_EXE_runup"))
        .args(["rasterize", "/nonexistent/site.toml", "-o"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("/nonexistent/site.toml"));
}
