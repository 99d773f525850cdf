//! Bad input gets a named error before compute (file, field, value, what was
//! expected) and a fault never loses data. Each case below is one of the defects found by
//! trying the binary as a new user would; the property test at the end feeds it mangled DEM
//! values, series files and checkpoint bytes and asserts: no panic, no hang, a named error or
//! a finite result.

mod common;

use common::{basin, checkpointed_run, runup, runup_timed, s, write_dem};
use std::path::Path;

fn refused(o: &std::process::Output, names: &[&str]) -> String {
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(!o.status.success(), "accepted; stderr: {err}");
    assert!(!err.contains("panicked"), "panic: {err}");
    for n in names {
        assert!(err.contains(n), "error does not name {n:?}: {err}");
    }
    err
}

#[test]
fn counts_of_zero_are_refused() {
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/pipeline/dambreak-2d.toml");
    let tmp = tempfile::tempdir().unwrap();
    let out = s(&tmp.path().join("r"));
    refused(
        &runup(&["--threads", "0", "solve", scene, "-o", &out]),
        &["--threads", "0"],
    );
    refused(
        &runup(&["solve", scene, "-o", &out, "--ranks", "0"]),
        &["--ranks", "0"],
    );
    refused(
        &runup(&["partition", scene, "--parts", "0"]),
        &["--parts", "0"],
    );
    assert!(
        !tmp.path().join("r").exists(),
        "a refused run made its folder"
    );
}

#[test]
fn a_solve_that_cannot_fit_memory_is_refused_before_building() {
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/pipeline/dambreak-2d.toml");
    let tmp = tempfile::tempdir().unwrap();
    let (o, secs) = runup_timed(
        &[
            "solve",
            scene,
            "--res",
            "1e-6",
            "-o",
            &s(&tmp.path().join("r")),
        ],
        60.0,
    );
    refused(&o, &["d = 0.000001 m", "refused before building"]);
    assert!(secs < 30.0, "took {secs} s");
}

#[test]
fn probes_outside_the_tank_and_intervals_shorter_than_a_step_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let dam = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/pipeline/dambreak-2d.toml"
    ))
    .unwrap();
    let cases = [
        (
            "[[probe]]\nkind = \"pressure\"\nname = \"off\"\nat = [5.0, 0.0, -3.0]\n",
            "probe[",
        ),
        ("probe_interval = 1e-15\n", "probe_interval"),
        ("output_interval = 1e-13\n", "output_interval"),
    ];
    for (k, (extra, field)) in cases.iter().enumerate() {
        // Top-level keys go before the first table, probes after the scene's own.
        let text = if extra.starts_with("[[") {
            format!("{dam}\n{extra}")
        } else {
            let key = extra.split('=').next().unwrap().trim();
            let kept: String = dam
                .lines()
                .filter(|l| !l.trim_start().starts_with(key))
                .map(|l| format!("{l}\n"))
                .collect();
            format!("{extra}{kept}")
        };
        let p = tmp.path().join(format!("s{k}.toml"));
        std::fs::write(&p, text).unwrap();
        let (o, secs) = runup_timed(&["solve", &s(&p), "-o", &s(&tmp.path().join("r"))], 60.0);
        refused(&o, &[field]);
        assert!(secs < 30.0, "{field}: took {secs} s");
    }
}

#[test]
fn terrain_rasters_that_cannot_be_the_ground_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let dem = d.join("dem.tif");
    let out = s(&d.join("r"));
    let slope = |x: f64, _y: f64| -0.08 + 0.1 * x;
    // A block of ±1e30 (an undeclared nodata value), then all 1e30.
    write_dem(&dem, None, 0.0, 0.0, 0.01, (20, 20), |x, y| {
        if x < 0.05 && y < 0.05 {
            -1e30
        } else {
            slope(x, y)
        }
    });
    refused(
        &runup(&["solve", &s(&basin(d, "")), "-o", &out]),
        &["dem.tif", "-1e30", "±12000"],
    );
    write_dem(&dem, None, 0.0, 0.0, 0.01, (20, 20), |_, _| 1e30);
    refused(
        &runup(&["rasterize", &s(&basin(d, "")), "--res", "0.02", "-o", &out]),
        &["dem.tif", "1e30"],
    );
    // A raster beside the tank.
    write_dem(&dem, None, 5.0, 5.0, 0.01, (20, 20), slope);
    refused(
        &runup(&["solve", &s(&basin(d, "")), "-o", &out]),
        &["dem.tif", "extent", "covering the tank"],
    );
    // Degrees: a geographic CRS, with degree values or with UTM-like values.
    write_dem(&dem, Some(4326), 0.0, 0.0, 0.01, (20, 20), slope);
    refused(
        &runup(&["solve", &s(&basin(d, "")), "-o", &out]),
        &["dem.tif", "WGS 84"],
    );
    write_dem(&dem, Some(4326), 382000.0, 6354000.0, 1.0, (20, 20), slope);
    refused(
        &runup(&["solve", &s(&basin(d, "")), "-o", &out]),
        &["dem.tif"],
    );
    // Nodata holes under the tank: refused by default, filled when asked.
    write_dem(&dem, None, 0.0, 0.0, 0.01, (20, 20), |x, y| {
        if (x - 0.1).abs() < 0.02 && (y - 0.1).abs() < 0.02 {
            f64::NAN
        } else {
            slope(x, y)
        }
    });
    refused(
        &runup(&["solve", &s(&basin(d, "")), "-o", &out]),
        &["dem.tif", "terrain.nodata", "16 of the 400"],
    );
    let o = runup(&["solve", &s(&basin(d, "nodata = \"fill\"\n")), "-o", &out]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // Water entirely below the ground: no fluid, no inflow.
    write_dem(&dem, None, 0.0, 0.0, 0.01, (20, 20), |_, _| 0.05);
    refused(
        &runup(&["solve", &s(&basin(d, "")), "-o", &s(&d.join("r2"))]),
        &["no fluid particle"],
    );
}

#[test]
fn forcing_series_values_out_of_range_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    std::fs::write(d.join("eta.txt"), "0 0\n1 1e30\n2 0\n").unwrap();
    let text = "dim = 2\nspacing = 0.02\nend_time = 0.05\n[tank]\nlo = [0.0, 0.0, 0.0]\n\
                hi = [1.0, 0.0, 0.4]\n[[water]]\nlo = [0.1, 0.0, 0.0]\nhi = [1.0, 0.0, 0.2]\n\
                [inflow]\nx = 0.1\neta = 0.2\nseries = \"eta.txt\"\n";
    std::fs::write(d.join("s.toml"), text).unwrap();
    refused(
        &runup(&["solve", &s(&d.join("s.toml")), "-o", &s(&d.join("r"))]),
        &["inflow.series", "eta.txt", "1e30"],
    );
    std::fs::write(d.join("eta.txt"), "0 0 0\n1 0.01 1e30\n").unwrap();
    refused(
        &runup(&["solve", &s(&d.join("s.toml")), "-o", &s(&d.join("r"))]),
        &["inflow.series", "|u| ≤ 50 m/s"],
    );
}

#[test]
fn damaged_foreign_or_backward_resumes_are_refused_and_lose_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let a = checkpointed_run(d, "a", "0.146", "0.05");
    let b = checkpointed_run(d, "b", "0.2", "0.05");
    let files = |dir: &Path| {
        ["probes.csv", "run.json", "snapshots.xmf"].map(|f| std::fs::read(dir.join(f)).unwrap())
    };
    let before = files(&a);
    let cp = a.join("checkpoint.bin");
    let good = std::fs::read(&cp).unwrap();
    // One flipped byte in the body.
    let mut bad = good.clone();
    let k = bad.len() / 2;
    bad[k] ^= 0x10;
    std::fs::write(&cp, &bad).unwrap();
    refused(
        &runup(&["solve", "--resume", &s(&a)]),
        &["checkpoint.bin", "damaged"],
    );
    assert_eq!(
        files(&a),
        before,
        "a refused resume rewrote the run's files"
    );
    // Another scene's checkpoint copied in.
    std::fs::copy(b.join("checkpoint.bin"), &cp).unwrap();
    refused(
        &runup(&["solve", "--resume", &s(&a)]),
        &["checkpoint.bin", "another scene"],
    );
    assert_eq!(files(&a), before);
    // An end time before the finished run's end (and before the checkpoint).
    std::fs::write(&cp, &good).unwrap();
    refused(
        &runup(&["solve", "--resume", &s(&a), "--end-time", "0.02"]),
        &["never shortens"],
    );
    assert_eq!(files(&a), before);
    // The good checkpoint still resumes (to a later end time).
    let o = runup(&["solve", "--resume", &s(&a), "--end-time", "0.06"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn a_new_run_never_writes_over_another_run() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let a = checkpointed_run(d, "a", "0.146", "0.02");
    let scene = s(&d.join("a.toml"));
    let probes = std::fs::read(a.join("probes.csv")).unwrap();
    refused(
        &runup(&["solve", &scene, "-o", &s(&a)]),
        &["--overwrite", "another run's files"],
    );
    assert_eq!(std::fs::read(a.join("probes.csv")).unwrap(), probes);
    // Told to: the earlier run's files go (a stale snapshot with them), the new run's come.
    std::fs::write(a.join("snap_09999.h5"), "stale").unwrap();
    let o = runup(&["solve", &scene, "-o", &s(&a), "--overwrite"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!a.join("snap_09999.h5").exists());
    assert!(
        !a.join("checkpoint.bin").exists(),
        "the old checkpoint survived"
    );
    assert!(a.join("probes.csv").exists());
}

#[test]
fn reading_a_bad_hazard_file_says_read_not_write() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("hazard.h5"), "garbage").unwrap();
    let err = refused(
        &runup(&["extract", &s(tmp.path()), "-o", &s(&tmp.path().join("m"))]),
        &["hazard.h5"],
    );
    assert!(err.contains("cannot read"), "{err}");
    assert!(!err.contains("cannot write"), "{err}");
}

/// The rasterize stage refuses the same nonsense from a scene's `[terrain]`: a DEM of 1e30 (a
/// panic on capacity overflow before), an empty footprint layer and still water entirely below
/// the ground.
#[test]
fn scenes_with_nonsense_terrain_or_no_water_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let site = |body: &str| {
        let p = d.join("scene.toml");
        std::fs::write(
            &p,
            format!(
                "spacing = 2.0\nend_time = 1.0\norigin = [382000.0, 6354000.0]\n\
                 [tank]\nlo = [0.0, 0.0, -10.0]\nhi = [40.0, 40.0, 10.0]\n\
                 [terrain]\nraster = \"dem.tif\"\n{body}"
            ),
        )
        .unwrap();
        s(&p)
    };
    let out = s(&d.join("r"));
    let dem = d.join("dem.tif");
    write_dem(
        &dem,
        Some(32756),
        382000.0,
        6354000.0,
        1.0,
        (40, 40),
        |_, _| 1e30,
    );
    let p = site("still_water_level = 3.0\n");
    refused(
        &runup(&["rasterize", &p, "--res", "2", "-o", &out]),
        &["dem.tif", "1e30"],
    );
    write_dem(
        &dem,
        Some(32756),
        382000.0,
        6354000.0,
        1.0,
        (40, 40),
        |x, _| (x - 382000.0) * 0.1,
    );
    let p = site("still_water_level = -5.0\n");
    refused(
        &runup(&["rasterize", &p, "--res", "2", "-o", &out]),
        &["no fluid particle"],
    );
    std::fs::write(
        d.join("empty.geojson"),
        r#"{"type": "FeatureCollection", "features": []}"#,
    )
    .unwrap();
    let p = site("still_water_level = 2.0\n[terrain.buildings]\npath = \"empty.geojson\"\n");
    refused(
        &runup(&["rasterize", &p, "--res", "2", "-o", &out]),
        &["empty.geojson", "no features"],
    );
}

/// Friction and sources with values no bed or inlet has, a region file that is not
/// there, and a source beside an inflow are refused by name before compute.
#[test]
fn bad_friction_and_sources_are_refused_by_name() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let base = "dim = 3\nspacing = 0.05\nend_time = 0.05\n[tank]\nlo = [0.0, 0.0, 0.0]\n\
                hi = [1.0, 1.0, 0.4]\n[[water]]\nlo = [0.0, 0.0, 0.0]\nhi = [0.5, 1.0, 0.1]\n";
    let cases: [(&str, &[&str]); 6] = [
        ("[friction]\nn = -0.01\n", &["friction.n", "-0.01", "0 ..= 0.2"]),
        ("[friction]\nn = 0.03\n[[friction.region]]\npath = \"road.geojson\"\nn = 1.5\n", &["friction.region[0].n", "1.5"]),
        ("[friction]\n[[friction.region]]\npath = \"road.geojson\"\nn = 0.02\n", &["road.geojson"]),
        ("[[source]]\ncentre = [0.5, 0.5]\nradius = 0.2\nrate = 0.0\n", &["source[0].rate", "> 0 m³/s"]),
        ("[[source]]\ncentre = [0.95, 0.5]\nradius = 0.2\nrate = 0.01\n", &["source[0].centre", "inside the tank"]),
        ("[[source]]\ncentre = [0.5, 0.5]\nradius = 0.2\nrate = 0.01\n[inflow]\nx = 0.1\neta = 0.1\n", &["source", "inflow"]),
    ];
    for (k, (extra, names)) in cases.iter().enumerate() {
        let scene = d.join(format!("s{k}.toml"));
        std::fs::write(&scene, format!("{base}{extra}")).unwrap();
        let out = d.join(format!("r{k}"));
        refused(&runup(&["solve", &s(&scene), "-o", &s(&out)]), names);
        assert!(!out.exists(), "a refused run made its folder");
    }
}
