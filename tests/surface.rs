//! `runup surface`: the water surface of every snapshot closes around the particles' volume,
//! reads back as valid glTF with the depth of the water at its top, and the town mesh stands
//! where the scene's solids are; a run it cannot mesh is refused by name.

mod common;
use runup::io::mesh::glb::read_glb;
use std::path::Path;

/// A 3-D basin over two ground levels (floor 0, a box 5 cm high over half of it), water at
/// 0.15 m, still for 0.05 s, at d = 0.01 m (40 × 20 × 15 particles: a block too small has more of its volume in its skin than the reconstruction keeps).
fn still_basin(dir: &Path) -> std::path::PathBuf {
    let scene = "dim = 3\nspacing = 0.01\nend_time = 0.05\n\
         [tank]\nlo = [0.0, 0.0, 0.0]\nhi = [0.4, 0.2, 0.25]\n\
         [[obstacle]]\nlo = [0.2, 0.0, 0.0]\nhi = [0.4, 0.2, 0.05]\n\
         [[water]]\nlo = [0.0, 0.0, 0.0]\nhi = [0.4, 0.2, 0.15]\n";
    let path = dir.join("basin.toml");
    std::fs::write(&path, scene).unwrap();
    let run = dir.join("run");
    common::solve(&path, &run, &[]);
    run
}

#[test]
fn still_water_meshes_are_closed_hold_the_particles_volume_and_read_back() {
    let tmp = tempfile::tempdir().unwrap();
    let run = still_basin(tmp.path());
    let out = tmp.path().join("surface");
    common::ok(&[
        "surface",
        run.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("surfaces.json")).unwrap()).unwrap();
    let rows = doc["snapshots"].as_array().unwrap();
    assert!(rows.len() >= 2, "one mesh per snapshot: {}", rows.len());
    for r in rows {
        let err = r["volume_error"].as_f64().unwrap();
        println!(
            "t = {} s: {} triangles, volume error {:+.2} %",
            r["time_s"],
            r["triangles"],
            100.0 * err
        );
        assert_eq!(r["watertight"], true, "{r}");
        assert!(err.abs() < 0.05, "volume off by {:.1} %", 100.0 * err);
        let (gl, meshes) = read_glb(&out.join(r["glb"].as_str().unwrap())).unwrap();
        assert_eq!(gl["asset"]["version"], "2.0");
        let (name, m) = &meshes[0];
        assert_eq!(name, "water");
        assert_eq!(m.triangles.len() as u64, r["triangles"].as_u64().unwrap());
        // The frame is the run's (z up, read back from glTF's y up): inside the tank, and the
        // depth at the top of the water is the still level over the ground, within d.
        let depth = &m.fields.iter().find(|f| f.0 == "depth").unwrap().1;
        for (p, h) in m.positions.iter().zip(depth) {
            assert!(
                p[0] > -0.03 && p[0] < 0.43 && p[2] > -0.03 && p[2] < 0.18,
                "vertex {p:?}"
            );
            if p[2] > 0.14 && p[0] < 0.18 {
                assert!((h - 0.15).abs() < 0.01, "depth {h} at {p:?}");
            }
        }
        assert!(
            std::fs::metadata(out.join(r["vtk"].as_str().unwrap()))
                .unwrap()
                .len()
                > 1000
        );
    }
    // The town: the tank's floor and the step as a box from 0 to 5 cm over x 0.2 … 0.4.
    let (_, town) = read_glb(&out.join("town.glb")).unwrap();
    let names: Vec<&str> = town.iter().map(|t| t.0.as_str()).collect();
    assert_eq!(names, ["terrain", "buildings"]);
    let b = &town[1].1;
    let lo = b
        .positions
        .iter()
        .fold([f32::MAX; 3], |a, p| [0, 1, 2].map(|k| a[k].min(p[k])));
    let hi = b
        .positions
        .iter()
        .fold([f32::MIN; 3], |a, p| [0, 1, 2].map(|k| a[k].max(p[k])));
    assert_eq!((lo, hi), ([0.2, 0.0, 0.0], [0.4, 0.2, 0.05]));
}

#[test]
fn a_run_without_a_surface_is_refused_by_name() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("surface");
    let o = common::runup_command()
        .args([
            "surface",
            tmp.path().to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("run.json"), "{err}");
    assert!(!out.exists(), "nothing written for a refused run");
    // Settings out of range are named before anything is read.
    let bad_settings = tmp.path().join("surface.toml");
    std::fs::write(&bad_settings, "[reconstruction]\niso = 1.5\n").unwrap();
    let o = common::runup_command()
        .args([
            "surface",
            tmp.path().to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ])
        .arg("--settings")
        .arg(&bad_settings)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("reconstruction.iso = 1.5"),
        "{err}"
    );
    assert!(!out.exists());
    // A damaged glTF is named as such.
    let bad = tmp.path().join("bad.glb");
    std::fs::write(&bad, b"glTF\x02\0\0\0\x10\0\0\0").unwrap();
    let e = read_glb(&bad).unwrap_err().to_string();
    assert!(e.contains("bad.glb") && e.contains("glTF"), "{e}");
}
