//! Helpers shared by the integration tests: the binary, with and without a time bound, and a
//! GeoTIFF writer (GDAL) for DEMs made in a test, scenes on such a DEM and their rasterize.
#![allow(dead_code)]

pub mod browser;
pub mod kill;
pub mod ranks;

use gdal::raster::Buffer;
use gdal::spatial_ref::{AxisMappingStrategy, CoordTransform, SpatialRef};
use gdal::vector::LayerAccess;
use gdal::DriverManager;
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// A command for the `runup` binary of this build.
pub fn runup_command() -> Command {
    Command::new(env!("CARGO_BIN_EXE_runup"))
}

/// Runs the `runup` binary with `args` to its end.
pub fn runup(args: &[&str]) -> Output {
    runup_command().args(args).output().unwrap()
}

/// Runs the binary with `args`, asserts that it succeeded and returns its standard output.
pub fn ok(args: &[&str]) -> String {
    let o = runup(args);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into()
}

/// `runup solve SCENE -o OUT EXTRA…`, asserting that it succeeded.
pub fn solve(scene: &Path, out: &Path, extra: &[&str]) {
    let o = runup_command()
        .arg("solve")
        .arg(scene)
        .arg("-o")
        .arg(out)
        .args(extra)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// A CSV file of numbers with a header line (probes.csv, gauges.csv): (names, rows).
pub fn csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let head = lines
        .next()
        .unwrap_or_default()
        .split(',')
        .map(String::from)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (head, rows)
}

/// The index of column `name` of a CSV header.
pub fn col(head: &[String], name: &str) -> usize {
    head.iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {head:?}"))
}

/// Runs the binary, killing it after `limit_s` (a hang fails the test that asserts on the
/// time); returns its output and the seconds it ran.
pub fn runup_timed(args: &[&str], limit_s: f64) -> (Output, f64) {
    let t = Instant::now();
    let mut child = Command::new(env!("CARGO_BIN_EXE_runup"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    loop {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        if t.elapsed().as_secs_f64() > limit_s {
            let _ = child.kill();
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let out = child.wait_with_output().unwrap();
    (out, t.elapsed().as_secs_f64())
}

/// Writes a north-up Float64 GeoTIFF of `z(x, y)` (cell centres, CRS units; NaN = nodata,
/// declared as −9999) through GDAL.
pub fn write_dem(
    path: &Path,
    epsg: Option<u32>,
    x0: f64,
    y0: f64,
    cell: f64,
    n: (usize, usize),
    z: impl Fn(f64, f64) -> f64,
) {
    let _ = std::fs::remove_file(path);
    let drv = DriverManager::get_driver_by_name("GTiff").unwrap();
    let mut ds = drv
        .create_with_band_type::<f64, _>(path, n.0, n.1, 1)
        .unwrap();
    let y_top = y0 + n.1 as f64 * cell;
    ds.set_geo_transform(&[x0, cell, 0.0, y_top, 0.0, -cell])
        .unwrap();
    if let Some(e) = epsg {
        ds.set_spatial_ref(&SpatialRef::from_epsg(e).unwrap())
            .unwrap();
    }
    let mut data = Vec::with_capacity(n.0 * n.1);
    for r in 0..n.1 {
        for i in 0..n.0 {
            let v = z(
                x0 + (i as f64 + 0.5) * cell,
                y_top - (r as f64 + 0.5) * cell,
            );
            data.push(if v.is_nan() { -9999.0 } else { v });
        }
    }
    let mut band = ds.rasterband(1).unwrap();
    band.set_no_data_value(Some(-9999.0)).unwrap();
    band.write((0, 0), n, &mut Buffer::new(n, data)).unwrap();
}

/// West Oakland's OSM footprints (WGS 84) on a flat UTM 10 N raster: writes `dem` (2 m high,
/// 1 m cells, 50 m beyond the footprints' box on each side) and returns the layer's path, the
/// WGS 84 → UTM transform, the raster's south-west corner and its cells.
pub fn oakland_on_flat_utm(
    dem: &Path,
) -> (std::path::PathBuf, CoordTransform, [f64; 2], (usize, usize)) {
    let osm = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("data-samples/buildings_osm/west_oakland_buildings.geojson");
    let e = gdal::Dataset::open(&osm)
        .unwrap()
        .layer(0)
        .unwrap()
        .get_extent()
        .unwrap();
    let mut wgs = SpatialRef::from_epsg(4326).unwrap();
    wgs.set_axis_mapping_strategy(AxisMappingStrategy::TraditionalGisOrder);
    let mut utm = SpatialRef::from_epsg(32610).unwrap();
    utm.set_axis_mapping_strategy(AxisMappingStrategy::TraditionalGisOrder);
    let ct = CoordTransform::new(&wgs, &utm).unwrap();
    let b = ct
        .transform_bounds(&[e.MinX, e.MinY, e.MaxX, e.MaxY], 21)
        .unwrap();
    let (x0, y0) = ((b[0] - 50.0).floor(), (b[1] - 50.0).floor());
    let n = (((b[2] - x0) + 50.0) as usize, ((b[3] - y0) + 50.0) as usize);
    write_dem(dem, Some(32610), x0, y0, 1.0, n, |_, _| 2.0);
    (osm, ct, [x0, y0], n)
}

/// A 3-D basin on a terrain raster (no CRS: lab units), 2 cm spacing, 0.02 s.
pub const BASIN: &str = "dim = 3\nspacing = 0.02\nend_time = 0.02\nprobe_interval = 0.005\n\
    [tank]\nlo = [0.0, 0.0, -0.1]\nhi = [0.2, 0.2, 0.1]\n\
    [[water]]\nlo = [0.0, 0.0, -0.1]\nhi = [0.2, 0.2, 0.0]\n";

/// The path as a string argument.
pub fn s(p: &Path) -> String {
    p.to_str().unwrap().to_string()
}

/// Writes `BASIN` with the raster `dem` into `dir` and returns the scene path.
pub fn basin(dir: &Path, extra: &str) -> std::path::PathBuf {
    let p = dir.join("basin.toml");
    std::fs::write(
        &p,
        format!("{BASIN}[terrain]\nraster = \"dem.tif\"\n{extra}"),
    )
    .unwrap();
    p
}

/// A 2-D dam break that checkpoints every 5 steps, to `end` s, into `dir`.
pub fn checkpointed_run(dir: &Path, name: &str, width: &str, end: &str) -> std::path::PathBuf {
    let scene = dir.join(format!("{name}.toml"));
    std::fs::write(
        &scene,
        format!(
            "dim = 2\nspacing = 0.0146\nend_time = {end}\nprobe_interval = 0.005\n\
             [tank]\nlo = [0.0, 0.0, 0.0]\nhi = [0.584, 0.0, 0.438]\n\
             [[water]]\nlo = [0.0, 0.0, 0.0]\nhi = [{width}, 0.0, 0.292]\n"
        ),
    )
    .unwrap();
    let run = dir.join(name);
    let o = runup(&[
        "solve",
        &s(&scene),
        "-o",
        &s(&run),
        "--checkpoint-steps",
        "5",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    run
}

/// A tiny deterministic generator (no dependency).
pub struct Lcg(pub u64);
impl Lcg {
    /// The next 31-bit value.
    pub fn next(&mut self) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        self.0 >> 33
    }
    /// An element of `v`.
    pub fn pick<'a, T>(&mut self, v: &'a [T]) -> &'a T {
        &v[self.next() as usize % v.len()]
    }
}

/// Band 1 of a GeoTIFF through GDAL: values north-up, width, geotransform, nodata.
pub fn read_tif(path: &Path) -> (Vec<f64>, usize, [f64; 6], Option<f64>) {
    let ds = gdal::Dataset::open(path).unwrap();
    let b = ds.rasterband(1).unwrap();
    let (w, h) = ds.raster_size();
    let buf = b.read_as::<f64>((0, 0), (w, h), (w, h), None).unwrap();
    (
        buf.data().to_vec(),
        w,
        ds.geo_transform().unwrap(),
        b.no_data_value(),
    )
}

/// A 3-D scene at map `origin` with the tank (lo, hi) in local metres and `terrain` as the
/// body of its `[terrain]` table (plus `extra` tables after it).
pub fn terrain_scene(
    dir: &Path,
    origin: [f64; 2],
    lo: [f64; 3],
    hi: [f64; 3],
    terrain: &str,
) -> std::path::PathBuf {
    let p = dir.join("scene.toml");
    let text = format!(
        "dim = 3\nspacing = 1.0\nend_time = 1.0\norigin = {origin:?}\n\
         [tank]\nlo = {lo:?}\nhi = {hi:?}\n[terrain]\n{terrain}"
    );
    std::fs::write(&p, text).unwrap();
    p
}

/// Held while a test writes an HDF5 file or starts a process: a process forked while
/// particles.h5 is open for writing inherits its descriptor and HDF5's lock on it, and the
/// test's own read of the file then fails with EAGAIN (`cargo test` runs tests in threads).
pub static FILES: std::sync::Mutex<()> = std::sync::Mutex::new(());

pub fn rasterize_at(
    path: &Path,
    res: f64,
    out: &Path,
) -> Result<runup::rasterize::RasterizeSummary, runup::Error> {
    let _one = FILES.lock().unwrap_or_else(|e| e.into_inner());
    runup::rasterize::rasterize(path, Some(res), out, false)
}

/// Asserts a verification record against its own tolerances (the case's one definition, also
/// in its JSON and docs/results.md's table): every metric with a tolerance within it, except those in
/// `expected_misses`, which must each miss it. An expected miss prints its gap, and the test
/// fails once the case meets that tolerance, so that it is re-labelled as met.
pub fn assert_tolerances(r: &runup::verify::CaseReport, expected_misses: &[&str]) {
    for (k, tol) in &r.tolerances {
        let v = r.metrics[k];
        let met = v <= *tol;
        if expected_misses.contains(&k.as_str()) {
            println!("expected failure: {} {k} = {v} against ≤ {tol}", r.case);
            assert!(
                !met,
                "{} {k} = {v} now meets ≤ {tol}: not an expected failure",
                r.case
            );
        } else {
            assert!(met, "{} {k} = {v}, tolerance ≤ {tol}", r.case);
        }
    }
    for k in expected_misses {
        assert!(
            r.tolerances.contains_key(*k),
            "{}: no tolerance {k}",
            r.case
        );
    }
    assert_eq!(
        r.pass,
        expected_misses.is_empty(),
        "{} pass = {}",
        r.case,
        r.pass
    );
}

/// A 2-D inflow channel (u = 0.1 m/s, η = 0.1 m, d = 1 cm) draining through an outlet, with
/// a gauge, to `end` s with snapshots every `every` s: the state a checkpoint carries holds
/// the inflow buffer, the outflow count, probes, gauges and hazard fields.
pub fn inflow_channel(end: f64, every: f64) -> String {
    format!(
        "dim = 2\nspacing = 0.01\nend_time = {end}\nprobe_interval = 0.02\n\
         output_interval = {every}\n\
         [tank]\nlo = [0.0, 0.0, 0.0]\nhi = [1.0, 0.0, 0.3]\n\
         [[water]]\nlo = [0.05, 0.0, 0.0]\nhi = [1.0, 0.0, 0.1]\n\
         [[outlet]]\nlo = [0.9, 0.0, 0.0]\nhi = [1.0, 0.0, 0.3]\n\
         [inflow]\nx = 0.05\neta = 0.1\nu = 0.1\n\
         [[gauge]]\nname = \"mid\"\nat = [0.5, 0.0]\n"
    )
}

/// The stem (`snap_NNNNN`) of the last snapshot in the run folder `dir`, written as one file
/// or in parts.
pub fn last_snap_stem(dir: &Path) -> String {
    let mut stems: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok()?.file_name().to_str().map(String::from))
        .filter(|n| n.starts_with("snap_") && n.ends_with(".h5") && n.len() >= 10)
        .map(|n| n[..10].to_string())
        .collect();
    stems.sort();
    stems.pop().expect("a snapshot")
}

/// Asserts that snapshot `stem` of the run folders `a` and `b` holds the same particles bit
/// for bit, whatever the ranks that wrote each (parts merged in id order); `what` names the
/// comparison.
pub fn assert_same_snapshot(a: &Path, b: &Path, stem: &str, what: &str) {
    use runup::io::snapshots::read_merged;
    let (x, y) = (read_merged(a, stem).unwrap(), read_merged(b, stem).unwrap());
    assert!(!x.id.is_empty(), "{what}: {stem} holds no particles");
    let bits3 = |v: &[[f64; 3]]| -> Vec<u64> { v.iter().flatten().map(|f| f.to_bits()).collect() };
    let bits = |v: &[f64]| -> Vec<u64> { v.iter().map(|f| f.to_bits()).collect() };
    assert_eq!(x.id, y.id, "{what}: {stem} ids");
    assert_eq!(x.kind, y.kind, "{what}: {stem} kinds");
    assert!(
        bits3(&x.position) == bits3(&y.position),
        "{what}: {stem} positions differ"
    );
    assert!(
        bits3(&x.velocity) == bits3(&y.velocity),
        "{what}: {stem} velocities differ"
    );
    assert!(
        bits(&x.pressure) == bits(&y.pressure),
        "{what}: {stem} pressures differ"
    );
    assert!(
        bits(&x.density) == bits(&y.density),
        "{what}: {stem} densities differ"
    );
    assert_eq!(x.time.to_bits(), y.time.to_bits(), "{what}: {stem} time");
}

/// Whether the run folder `dir` holds hazard maps: hazard.h5, or the ranks' tiles.
pub fn hazard_written(dir: &Path) -> bool {
    runup::io::hazard_h5::read_run_hazard(dir)
        .ok()
        .flatten()
        .is_some()
}

/// Asserts that the run folders `a` and `b` hold the same hazard fields bit for bit, each
/// read as hazard.h5 or as its ranks' tiles put together; `what` names the comparison.
pub fn assert_same_hazard(a: &Path, b: &Path, what: &str) {
    use runup::io::hazard_h5::read_run_hazard;
    let (x, y) = (
        read_run_hazard(a).unwrap().expect("hazard maps").0,
        read_run_hazard(b).unwrap().expect("hazard maps").0,
    );
    assert_eq!(x.shape, y.shape, "{what}: raster");
    assert_eq!(x.grid, y.grid, "{what}: grid");
    assert_eq!(x.updates, y.updates, "{what}: updates");
    for ((n, u), (_, v)) in x.fields.iter().zip(&y.fields) {
        let bits = |f: &[f64]| -> Vec<u64> { f.iter().map(|z| z.to_bits()).collect() };
        assert!(bits(u) == bits(v), "{what}: hazard field {n} differs");
    }
}
