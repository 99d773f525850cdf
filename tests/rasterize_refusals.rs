//! The rasterize stage's refusals: each bad input of a scene's `[terrain]` refused by name
//! without writing output, an old `[site]` file with the conversion, and the CLI's dry run.

use gdal::spatial_ref::SpatialRef;
use runup::io::error::InputError;
use runup::scene::SceneError;

mod common;

use common::{rasterize_at as run, terrain_scene as scene, write_dem, FILES};

const REPO: &str = env!("CARGO_MANIFEST_DIR");

type Check = Box<dyn Fn(&runup::Error) -> bool>;

fn input(check: impl Fn(&InputError) -> bool + 'static) -> Check {
    Box::new(move |e| e.downcast_ref::<InputError>().is_some_and(&check))
}

fn scene_field(name: &'static str) -> Check {
    Box::new(
        move |e| matches!(e.downcast_ref::<SceneError>(), Some(SceneError::Field { field, .. }) if field == name),
    )
}

#[test]
fn bad_inputs_are_refused_by_name_without_output() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path();
    let out = p.join("out");
    let (x0, y0) = (500_000.0, 4_000_000.0);
    write_dem(
        &p.join("ok.tif"),
        Some(32610),
        x0,
        y0,
        1.0,
        (50, 50),
        |x, _| (x - x0) * 1e-3,
    );
    write_dem(&p.join("nocrs.tif"), None, x0, y0, 1.0, (50, 50), |_, _| {
        0.0
    });
    std::fs::write(p.join("garbage.tif"), b"this is not a raster").unwrap();
    let fp = |extra: &str| {
        format!("[terrain.buildings]\npath = \"{REPO}/data-samples/merewether/merewether_houses_epsg32756.geojson\"\n{extra}")
    };
    let wet = "still_water_level = 1.0\n";
    let cases: Vec<(&str, String, f64, Check)> = vec![
        (
            "missing DEM",
            format!("raster = \"nope.tif\"\n{wet}"),
            1.0,
            input(|e| matches!(e, InputError::Missing { what: "DEM", .. })),
        ),
        (
            "unreadable raster",
            format!("raster = \"garbage.tif\"\n{wet}"),
            1.0,
            input(|e| matches!(e, InputError::Unreadable { .. })),
        ),
        (
            "footprints on a raster without CRS",
            format!("raster = \"nocrs.tif\"\n{wet}{}", fp("default_height = 3.0\n")),
            1.0,
            input(|e| matches!(e, InputError::NoCrs { .. })),
        ),
        (
            "a CRS override in degrees",
            format!("raster = \"nocrs.tif\"\ncrs = \"EPSG:4326\"\n{wet}"),
            1.0,
            input(|e| matches!(e, InputError::NotProjected { .. })),
        ),
        (
            "a CRS override GDAL cannot read",
            format!("raster = \"nocrs.tif\"\ncrs = \"EPSG:nonsense\"\n{wet}"),
            1.0,
            input(|e| matches!(e, InputError::Field { field, .. } if field == "terrain.crs")),
        ),
        (
            "missing footprints",
            format!("raster = \"ok.tif\"\n{wet}[terrain.buildings]\npath = \"nope.geojson\"\ndefault_height = 3.0\n"),
            1.0,
            input(|e| {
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
            format!("raster = \"ok.tif\"\n{wet}{}", fp("default_height = 3.0\n")),
            1.0,
            input(|e| matches!(e, InputError::FootprintsOutside { features: 60, .. })),
        ),
        (
            "unknown height attribute",
            format!(
                "raster = \"ok.tif\"\n{wet}{}",
                fp("height_attribute = \"storeys\"\n")
            ),
            1.0,
            input(|e| matches!(e, InputError::UnknownAttribute { field, .. } if field == "storeys")),
        ),
        (
            "still water above the tank",
            "raster = \"ok.tif\"\nstill_water_level = 40.0\n".into(),
            1.0,
            scene_field("terrain.still_water_level"),
        ),
        (
            "a polygon of two vertices",
            format!("raster = \"ok.tif\"\n{wet}roi_polygon = [[{x0}, {y0}], [{}, {y0}]]\n", x0 + 9.0),
            1.0,
            scene_field("terrain.roi_polygon"),
        ),
        (
            "no water at all",
            "raster = \"ok.tif\"\n".into(),
            1.0,
            scene_field("water"),
        ),
        (
            "water under the ground",
            "raster = \"ok.tif\"\nstill_water_level = -1.0\n".into(),
            1.0,
            Box::new(|e| e.to_string().contains("no fluid particle")),
        ),
        ("spacing 0", format!("raster = \"ok.tif\"\n{wet}"), 0.0, scene_field("spacing")),
        ("spacing < 0", format!("raster = \"ok.tif\"\n{wet}"), -1.0, scene_field("spacing")),
        (
            "memory over RAM",
            format!("raster = \"ok.tif\"\n{wet}"),
            0.0005,
            Box::new(|e| e.to_string().contains("refused before building")),
        ),
    ];
    for (name, body, res, check) in cases {
        let s = scene(p, [x0, y0], [0.0, 0.0, -2.0], [50.0, 50.0, 5.0], &body);
        let e = run(&s, res, &out)
            .err()
            .unwrap_or_else(|| panic!("{name}: accepted"));
        assert!(check(&e), "{name}: wrong error {e}");
        assert!(!out.join("particles.h5").exists(), "{name}: output written");
    }
    // The override makes the CRS-less raster usable, in its CRS.
    let s = scene(
        p,
        [x0, y0],
        [0.0, 0.0, -2.0],
        [50.0, 50.0, 5.0],
        &format!("raster = \"nocrs.tif\"\ncrs = \"EPSG:32610\"\n{wet}"),
    );
    run(&s, 1.0, &out).unwrap();
    let (_, meta) = runup::io::particles_h5::read(&out.join("particles.h5")).unwrap();
    let mut srs = SpatialRef::from_wkt(&meta.crs_wkt).unwrap();
    srs.auto_identify_epsg().unwrap();
    assert_eq!(srs.auth_code().unwrap(), 32610);
}

/// A `[site]` file of earlier versions gets a named error that says how to convert it.
#[test]
fn an_old_site_file_is_refused_with_the_conversion() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("site.toml");
    std::fs::write(
        &p,
        "[site]\nname = \"t\"\ndem = \"dem.tif\"\nstill_water_level = 1.0\n",
    )
    .unwrap();
    let e = run(&p, 1.0, &dir.path().join("out"))
        .unwrap_err()
        .to_string();
    for word in [
        "[site]",
        "[tank]",
        "[terrain]",
        "raster",
        "still_water_level",
    ] {
        assert!(e.contains(word), "{word} missing from: {e}");
    }
}

#[test]
fn cli_dry_run_prints_counts_and_memory_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let _one = FILES.lock().unwrap_or_else(|e| e.into_inner());
    let o = common::runup_command()
        .args([
            "rasterize",
            &format!("{REPO}/pipeline/sites/merewether/scene.toml"),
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
    assert!(j["counts"][0].as_u64().unwrap() > 0 && j["counts"][1].as_u64().unwrap() > 0);
    assert_eq!(j["buildings"].as_u64(), Some(60));
    assert!(j["solve_memory_bytes"].as_f64().unwrap() > 0.0);
    assert!(!out.exists());
    let bad = common::runup_command()
        .args(["rasterize", "/nonexistent/scene.toml", "-o"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("/nonexistent/scene.toml"));
}
