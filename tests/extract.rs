//! Hazard maps. A synthetic particle field of known depth and velocity on the
//! Merewether DEM's grid comes out of `runup extract` as GeoTIFFs equal to the analytic field
//! within the lattice's d/2, in the DEM's CRS; a still basin's depth map is water level −
//! ground within d/2; the dam break's maps pass `gdalinfo -stats`.

mod common;

use common::ok as runup;
use gdal::Dataset;
use runup::hazard::surface::Stencil;
use runup::hazard::{column_sums, Accumulators, HazardGrid};
use runup::io::hazard_h5::{write_hazard, MapMeta};
use runup::sph::kernel::{Kernel, KernelKind};
use std::path::Path;
use std::process::Command;

const DEM: &str = "data-samples/merewether/merewether_dem_1m.tif";

/// (values north-up, geotransform, nodata) of band 1.
fn read_tif(path: &Path) -> (Vec<f64>, [f64; 6], Option<f64>) {
    let (v, _, gt, nodata) = common::read_tif(path);
    (v, gt, nodata)
}

fn gdalinfo(path: &Path) -> String {
    let o = Command::new("gdalinfo")
        .arg("-stats")
        .arg(path)
        .output()
        .unwrap();
    assert!(o.status.success(), "gdalinfo {}", path.display());
    String::from_utf8_lossy(&o.stdout).into()
}

/// h = 1 + 0.5 sin(2πx/40) cos(2πy/30) m, u = (0.5 + 0.02 x, 0.3 y / 30) m/s over 40 × 30 m.
fn depth(x: f64, y: f64) -> f64 {
    1.0 + 0.5 * (std::f64::consts::TAU * x / 40.0).sin() * (std::f64::consts::TAU * y / 30.0).cos()
}
fn vel(x: f64, y: f64) -> (f64, f64) {
    (0.5 + 0.02 * x, 0.3 * y / 30.0)
}

#[test]
fn synthetic_field_comes_out_as_the_analytic_maps_in_the_dem_crs() {
    let dem = Dataset::open(Path::new(env!("CARGO_MANIFEST_DIR")).join(DEM)).unwrap();
    let gt = dem.geo_transform().unwrap();
    let wkt = dem.spatial_ref().unwrap().to_wkt().unwrap();
    let (_, rows) = dem.raster_size();
    // Local origin: the DEM's south-west corner + 10 cells; the field's 40 × 30 m block there.
    let south = gt[3] + rows as f64 * gt[5];
    // The maps at the DEM's resolution (0.99994 m), the particles 4 per cell edge.
    let px = gt[1];
    let offset = [gt[0] + 10.0 * px, south + 10.0 * px];
    let (d, cell) = (0.25 * px, px);
    let align = Some(([-10.0 * px, -10.0 * px], [px, -gt[5]]));
    let grid = HazardGrid::covering([0.0, 0.0], [40.0 * px, 30.0 * px], cell, align, 3);
    assert_eq!((grid.nx, grid.ny), (40, 30));
    let mut fluid = Vec::new();
    for i in 0..160 {
        for j in 0..120 {
            let (x, y) = ((i as f64 + 0.5) * d, (j as f64 + 0.5) * d);
            let n = (depth(x, y) / d).round() as usize;
            let (u, v) = vel(x, y);
            fluid.extend(std::iter::repeat_n((x, y, u, v), n));
        }
    }
    let flat = vec![0.0; grid.len()];
    let mut a = Accumulators::new(grid.clone(), d, 3, None, flat.clone(), flat);
    // The 3-D kernel (Wendland C2, h = 1.5 d) reaches 3 d < the 4 d cell: each cell reads
    // its own column.
    let st = Stencil::new(&Kernel::new(KernelKind::WendlandC2, 1.5 * d, 3), cell, 3);
    assert_eq!(st.taps.len(), 1);
    a.update(0.0, &column_sums(&grid, std::iter::empty()), &st, None);
    a.update(2.0, &column_sums(&grid, fluid.into_iter()), &st, None);
    let tmp = tempfile::tempdir().unwrap();
    let run = tmp.path().join("run");
    std::fs::create_dir_all(&run).unwrap();
    let meta = MapMeta {
        offset,
        crs_wkt: wkt,
        buildings: vec![],
        dim: 3,
    };
    write_hazard(&run.join("hazard.h5"), &a, &meta).unwrap();
    let maps = tmp.path().join("maps");
    runup(&[
        "extract",
        run.to_str().unwrap(),
        "-o",
        maps.to_str().unwrap(),
    ]);

    let (h, mgt, nodata) = read_tif(&maps.join("h.tif"));
    let (s, _, _) = read_tif(&maps.join("s.tif"));
    let (hss, _, _) = read_tif(&maps.join("hss.tif"));
    let (arr, _, _) = read_tif(&maps.join("arrival_time.tif"));
    assert_eq!(nodata, Some(-9999.0));
    // On the DEM's grid: the origin an integer number of DEM cells from the DEM's.
    for (k, step) in [(0, gt[1]), (3, gt[5])] {
        let n = (mgt[k] - gt[k]) / step;
        assert!(
            (n - n.round()).abs() < 1e-6,
            "origin off the DEM grid: {mgt:?} vs {gt:?}"
        );
    }
    assert_eq!((mgt[1], mgt[5]), (px, -px));
    let (mut worst_h, mut worst_s) = (0.0f64, 0.0f64);
    for r in 0..30 {
        for c in 0..40 {
            let k = r * 40 + c;
            // Cell centre in local coordinates (row 0 = north).
            let (x, y) = ((c as f64 + 0.5) * px, (30.0 - r as f64 - 0.5) * px);
            // Cell mean of the analytic depth (4 × 4 particle columns).
            let mut mean = 0.0;
            for p in 0..4 {
                for q in 0..4 {
                    let (dx, dy) = ((p as f64 - 1.5) * d, (q as f64 - 1.5) * d);
                    mean += depth(x + dx, y + dy) / 16.0;
                }
            }
            worst_h = worst_h.max((h[k] - mean).abs());
            let (u, v) = vel(x, y);
            let speed = (u * u + v * v).sqrt();
            worst_s = worst_s.max((s[k] - speed).abs());
            let tol = 2.0 * speed * 0.5 * d + speed * speed * 0.5 * d;
            assert!(
                (hss[k] - h[k] * s[k] * s[k]).abs() < 1e-3 * hss[k].max(1.0),
                "hss ≠ h s²"
            );
            assert!(
                (hss[k] - mean * speed * speed).abs() < tol * mean + 0.01,
                "hss at {x},{y}"
            );
            assert_eq!(arr[k], 2.0);
        }
    }
    println!("max |h − analytic| {worst_h:.4} m, max |s − analytic| {worst_s:.4} m/s");
    assert!(
        worst_h <= 0.5 * d + 1e-6,
        "depth off by {worst_h} m (> d/2)"
    );
    // The depth weighting of the column mean moves it by ≤ |∇u| d/2 · relative depth change.
    assert!(worst_s < 0.005, "speed off by {worst_s} m/s");
    for f in ["h", "s", "hss", "arrival_time", "tmax_h", "eta"] {
        let info = gdalinfo(&maps.join(format!("{f}.tif")));
        assert!(
            info.contains("UTM zone 56S"),
            "{f}.tif has no DEM CRS:\n{info}"
        );
        assert!(info.contains("NoData Value=-9999"), "{f}.tif: no nodata");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(maps.join("summary.json")).unwrap()).unwrap();
    // Every cell was dry at t = 0 and wet at 2 s: 40 × 30 m inundated, first arrival 2 s.
    let area = summary["inundated_area"].as_f64().unwrap();
    assert!((area - 1200.0 * px * px).abs() < 1e-6, "area {area}");
    assert_eq!(summary["first_arrival_onshore"].as_f64(), Some(2.0));
    let hmax = summary["h_max"]["value"].as_f64().unwrap();
    assert!((hmax - 1.5).abs() <= 0.5 * d + 0.05, "h_max {hmax}");
    for png in ["h.png", "s.png", "hss.png", "arrival_time.png"] {
        assert!(
            std::fs::metadata(maps.join(png)).unwrap().len() > 5000,
            "{png}"
        );
    }
}

/// A 3-D basin over two ground levels (floor 0, a step 5 cm high over half of it), water at
/// 0.15 m, still for 0.1 s: the depth map reads 0.15 and 0.10 m within d/2.
#[test]
fn still_basin_depth_map_is_level_minus_ground() {
    let d = 0.02;
    let scene = format!(
        "dim = 3\nspacing = {d}\nend_time = 0.1\n\
         [tank]\nlo = [0.0, 0.0, 0.0]\nhi = [0.4, 0.2, 0.25]\n\
         [[obstacle]]\nlo = [0.2, 0.0, 0.0]\nhi = [0.4, 0.2, 0.05]\n\
         [[water]]\nlo = [0.0, 0.0, 0.0]\nhi = [0.4, 0.2, 0.15]\n\
         [hazard]\ngauges = \"gauges.csv\"\nclock_offset = 5.0\n\
         [[gauge]]\nname = \"deep\"\nat = [0.1, 0.1]\n"
    );
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("basin.toml");
    std::fs::write(&path, scene).unwrap();
    std::fs::write(tmp.path().join("gauges.csv"), "name,x,y\nstep,0.31,0.09\n").unwrap();
    let run = tmp.path().join("run");
    let maps = tmp.path().join("maps");
    runup(&["solve", path.to_str().unwrap(), "-o", run.to_str().unwrap()]);
    runup(&[
        "extract",
        run.to_str().unwrap(),
        "-o",
        maps.to_str().unwrap(),
    ]);
    let (h, gt, _) = read_tif(&maps.join("h.tif"));
    let nx = 20;
    let mut worst: f64 = 0.0;
    for (k, v) in h.iter().enumerate() {
        let x = gt[0] + ((k % nx) as f64 + 0.5) * gt[1];
        let ground = if x > 0.2 { 0.05 } else { 0.0 };
        worst = worst.max((v - (0.15 - ground)).abs());
    }
    println!("still basin: max |h − (level − ground)| = {worst:.4} m (d = {d})");
    assert!(worst <= 0.5 * d + 1e-9, "depth off by {worst} m");
    // Gauges (one from the scene, one from the CSV file): h = level − ground, η = level, at rest.
    let csv = std::fs::read_to_string(run.join("gauges.csv")).unwrap();
    let head: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let last: Vec<f64> = csv
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    let col = |n: &str| last[head.iter().position(|h| *h == n).unwrap()];
    // The experiment's clock: t = t_run + clock_offset; the last sample at the end time.
    assert!((col("t") - col("t_run") - 5.0).abs() < 1e-12 && (col("t_run") - 0.1).abs() < 0.01);
    for (g, ground) in [("deep", 0.0), ("step", 0.05)] {
        let (h, eta) = (col(&format!("{g}_h")), col(&format!("{g}_eta")));
        assert!((h - (0.15 - ground)).abs() <= 0.5 * d + 1e-9, "{g}: h {h}");
        assert!((eta - 0.15).abs() <= 0.5 * d + 1e-9, "{g}: eta {eta}");
        assert!(col(&format!("{g}_u")).abs() < 0.02 && col(&format!("{g}_hss")) < 1e-4);
    }
}

/// A CSV gauge file with a CRS in a scene that has none is refused by name before compute.
#[test]
fn gauge_file_with_a_crs_needs_a_scene_crs() {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("tank.toml");
    std::fs::write(
        &path,
        "dim = 3\nspacing = 0.02\nend_time = 0.1\n[tank]\nlo = [0.0, 0.0, 0.0]\n\
         hi = [0.4, 0.2, 0.25]\n[[water]]\nlo = [0.0, 0.0, 0.0]\nhi = [0.4, 0.2, 0.15]\n\
         [hazard]\ngauges = \"g.csv\"\ngauge_crs = \"EPSG:4326\"\n",
    )
    .unwrap();
    std::fs::write(tmp.path().join("g.csv"), "name,x,y\na,151.7,-32.9\n").unwrap();
    let o = common::runup_command()
        .args(["solve", path.to_str().unwrap(), "-o"])
        .arg(tmp.path().join("run"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("g.csv") && err.contains("has a CRS"),
        "{err}"
    );
    assert!(
        !tmp.path().join("run").join("probes.csv").exists(),
        "computed anyway"
    );
}

/// The 2-D dam break's maps: GeoTIFFs that gdalinfo reads with statistics, the depth peak
/// no more than the initial column (2L = 0.292 m) plus a splash layer.
#[test]
fn dam_break_maps_pass_gdalinfo_stats() {
    let tmp = tempfile::tempdir().unwrap();
    let run = tmp.path().join("run");
    let maps = tmp.path().join("maps");
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("pipeline/dambreak-2d.toml");
    runup(&[
        "solve",
        scene.to_str().unwrap(),
        "-o",
        run.to_str().unwrap(),
        "--res",
        "0.0073",
    ]);
    runup(&[
        "extract",
        run.to_str().unwrap(),
        "-o",
        maps.to_str().unwrap(),
    ]);
    let info = gdalinfo(&maps.join("h.tif"));
    let max: f64 = info
        .lines()
        .find_map(|l| l.trim().strip_prefix("STATISTICS_MAXIMUM="))
        .unwrap()
        .parse()
        .unwrap();
    assert!(
        (0.292 - 0.0073..0.292 + 4.0 * 0.0073).contains(&max),
        "h max {max}"
    );
    assert!(info.contains("LAYOUT=COG"), "{info}");
    for f in ["s", "hss", "arrival_time"] {
        gdalinfo(&maps.join(format!("{f}.tif")));
    }
}

/// The default sample site (Merewether: real DEM, 60 houses) at a coarse 4 m for 3 s: its maps
/// open with `gdalinfo -stats` in the DEM's CRS (UTM 56 S), on the DEM's grid, with water on
/// them and the houses in summary.json.
#[test]
fn sample_site_maps_are_in_the_dem_crs_and_grid() {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    let scene = repo.join("pipeline/sites/merewether/scene.toml");
    let tmp = tempfile::tempdir().unwrap();
    let (run, maps) = (tmp.path().join("run"), tmp.path().join("maps"));
    // The site's scene with another gauge file: a GeoJSON point in WGS 84 lon/lat at the
    // reservoir (UTM 56 S 382330, 6354330), reprojected to the DEM's CRS by the io layer.
    let text = std::fs::read_to_string(&scene).unwrap();
    let dir = scene.parent().unwrap().display().to_string();
    let text = text
        .replace("\"../../../", &format!("\"{dir}/../../../"))
        .replace("gauges = \"gauges.csv\"", "gauges = \"g.geojson\"")
        .replace("gauge_crs = \"EPSG:32756\"", "");
    let scene = tmp.path().join("merewether.toml");
    std::fs::write(&scene, text).unwrap();
    std::fs::write(
        tmp.path().join("g.geojson"),
        r#"{"type": "FeatureCollection", "features": [{"type": "Feature",
            "properties": {"name": "inlet"},
            "geometry": {"type": "Point", "coordinates": [151.741214069539, -32.9429915297743]}}]}"#,
    )
    .unwrap();
    let s = scene.to_str().unwrap();
    runup(&[
        "solve",
        s,
        "--res",
        "4",
        "--end-time",
        "3",
        "-o",
        run.to_str().unwrap(),
    ]);
    let gauges = std::fs::read_to_string(run.join("gauges.csv")).unwrap();
    let first: Vec<f64> = gauges
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    // inlet_h and inlet_eta at t = 0: inside the reservoir, whose level is 28 m AHD; the
    // site has no experiment clock (t = t_run).
    assert!(gauges.starts_with("t,t_run,inlet_h,inlet_eta"), "{gauges}");
    assert_eq!(first[0], first[1]);
    assert!(
        first[2] > 0.0 && (first[3] - 28.0).abs() <= 6.0,
        "inlet at t = 0: {first:?}"
    );
    runup(&[
        "extract",
        run.to_str().unwrap(),
        "-o",
        maps.to_str().unwrap(),
    ]);
    let dem = Dataset::open(repo.join(DEM)).unwrap();
    let gt = dem.geo_transform().unwrap();
    for f in ["h", "s", "hss", "arrival_time"] {
        let info = gdalinfo(&maps.join(format!("{f}.tif")));
        assert!(info.contains("UTM zone 56S"), "{f}.tif: {info}");
    }
    let (h, mgt, _) = read_tif(&maps.join("h.tif"));
    for (k, step) in [(0, gt[1]), (3, gt[5])] {
        let n = (mgt[k] - gt[k]) / step;
        assert!(
            (n - n.round()).abs() < 1e-6,
            "maps off the DEM grid: {mgt:?} vs {gt:?}"
        );
    }
    // The reservoir (up to 28 m AHD over ground of ~22–25 m) reads several metres deep.
    let hmax = h.iter().copied().fold(0.0, f64::max);
    assert!((2.0..=14.0).contains(&hmax), "h max {hmax}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(maps.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["buildings"].as_array().unwrap().len(), 60);
}
