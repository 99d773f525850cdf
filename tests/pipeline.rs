//! The stages of a scene-defined site. `rasterize` of a scene writes the particles the
//! solve then checks (a file from another spacing is refused by name), a level that cannot fit
//! in memory is refused before it is built, and `runup sweep` over three levels of the 2-D dam
//! break writes the table, the convergence rows and the plot, with the wetted length against
//! the tank (the front reaches the far wall by T = 3: 4L − L wetted).

use std::path::Path;

mod common;

use common::{ok, runup};

const BASIN: &str = "dim = 3\nspacing = 0.02\nend_time = 0.05\n\
    [tank]\nlo = [0.0, 0.0, 0.0]\nhi = [0.3, 0.2, 0.2]\n\
    [[water]]\nlo = [0.0, 0.0, 0.0]\nhi = [0.3, 0.2, 0.1]\n";

#[test]
fn solve_takes_the_particles_of_its_rasterize_and_refuses_others() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tmp.path().join("basin.toml");
    std::fs::write(&scene, BASIN).unwrap();
    let s = scene.to_str().unwrap();
    let (a, b) = (tmp.path().join("d2"), tmp.path().join("d25"));
    ok(&["rasterize", s, "-o", a.to_str().unwrap()]);
    ok(&["rasterize", s, "--res", "0.025", "-o", b.to_str().unwrap()]);
    let info: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(a.join("rasterize.json")).unwrap()).unwrap();
    // 15 × 10 × 5 fluid particles.
    assert_eq!(info["counts"][0].as_u64(), Some(750));
    let good = a.join("particles.h5");
    let run = tmp.path().join("run");
    ok(&[
        "solve",
        s,
        "--particles",
        good.to_str().unwrap(),
        "-o",
        run.to_str().unwrap(),
    ]);
    assert!(run.join("hazard.h5").exists() && run.join("solve.json").exists());
    let other = b.join("particles.h5");
    let o = runup(&[
        "solve",
        s,
        "--particles",
        other.to_str().unwrap(),
        "-o",
        run.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("does not belong to this scene"),
        "{err}"
    );
    assert!(err.contains("d25"), "the file is not named: {err}");
}

#[test]
fn a_level_that_cannot_fit_is_refused_before_it_is_built() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tmp.path().join("basin.toml");
    std::fs::write(&scene, BASIN).unwrap();
    // 1e-5 m spacing: 3·10^14 lattice points.
    let out = tmp.path().join("x");
    let o = runup(&[
        "rasterize",
        scene.to_str().unwrap(),
        "--res",
        "1e-5",
        "--dry-run",
        "-o",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("refused before building"),
        "{err}"
    );
}

#[test]
fn sweep_of_three_dam_break_levels_writes_table_convergence_and_plot() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("pipeline/dambreak-2d.toml");
    let s = scene.to_str().unwrap();
    let runs = tmp.path().join("runs");
    let levels = ["0.0146", "0.0097", "0.0073"];
    for d in levels {
        let dir = runs.join(d);
        let p = dir.join("particles.h5");
        ok(&["rasterize", s, "--res", d, "-o", dir.to_str().unwrap()]);
        let run = dir.join("run");
        ok(&[
            "solve",
            s,
            "--res",
            d,
            "--particles",
            p.to_str().unwrap(),
            "-o",
            run.to_str().unwrap(),
        ]);
        ok(&[
            "extract",
            run.to_str().unwrap(),
            "-o",
            dir.join("maps").to_str().unwrap(),
        ]);
        let m: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("maps/summary.json")).unwrap())
                .unwrap();
        // Wetted beyond the column: 4L − L = 0.438 m, within a cell at each end.
        let len = m["inundated_area"].as_f64().unwrap();
        let cell: f64 = d.parse().unwrap();
        assert!(
            (len - 0.438).abs() <= 2.0 * cell + 1e-9,
            "d = {d}: wetted {len} m"
        );
    }
    let out = tmp.path().join("sweep");
    ok(&[
        "sweep",
        runs.to_str().unwrap(),
        "--res",
        &levels.join(" "),
        "-o",
        out.to_str().unwrap(),
    ]);
    let md = std::fs::read_to_string(out.join("sweep.md")).unwrap();
    for d in levels {
        assert!(
            md.contains(&format!("| {} |", d.parse::<f64>().unwrap())),
            "{md}"
        );
    }
    assert!(md.contains("observed order p"), "{md}");
    let js: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("sweep.json")).unwrap()).unwrap();
    assert_eq!(js["levels"].as_array().unwrap().len(), 3);
    assert!(js["convergence"].as_array().unwrap().len() >= 4);
    assert!(std::fs::metadata(out.join("sweep.png")).unwrap().len() > 10_000);
}
