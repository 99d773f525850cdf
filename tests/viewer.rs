//! The browser viewer in a real browser (`common::browser`): a 3-D dam break solved, meshed
//! (its glTF files through the Khronos validator) and assembled; the plan view of its first and last frames shows the town and the water, the
//! water where the run's hazard map says the depth was ever above zero, and the first frame's
//! water where the dam's column stood. (The default site's view is checked in tests/sites.rs,
//! on its coarse run.)

mod common;
use common::browser::{drawn, over_wet, plan_of};
use std::path::Path;

/// A 3-D dam break: a column 0.1 m long, 0.12 m high in a tank 0.4 × 0.1 m, for 0.2 s.
fn dam_break(dir: &Path) -> std::path::PathBuf {
    let scene = "dim = 3\nspacing = 0.01\nend_time = 0.2\noutput_interval = 0.1\n\
         [tank]\nlo = [0.0, 0.0, 0.0]\nhi = [0.4, 0.1, 0.2]\n\
         [[obstacle]]\nlo = [0.3, 0.0, 0.0]\nhi = [0.34, 0.04, 0.05]\n\
         [[water]]\nlo = [0.0, 0.0, 0.0]\nhi = [0.1, 0.1, 0.12]\n";
    let path = dir.join("dam.toml");
    std::fs::write(&path, scene).unwrap();
    let run = dir.join("run");
    common::solve(&path, &run, &[]);
    run
}

#[test]
fn the_viewer_draws_the_dam_breaks_water_where_the_maps_say_it_went() {
    let tmp = tempfile::tempdir().unwrap();
    let run = dam_break(tmp.path());
    let (_, plans) = plan_of(tmp.path(), &[0, usize::MAX]);
    // Every mesh passes the Khronos glTF validator (vendored beside three.js by build.sh).
    let mut glbs: Vec<_> = std::fs::read_dir(tmp.path().join("surface"))
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "glb"))
        .collect();
    glbs.sort();
    assert!(glbs.len() >= 4, "{glbs:?}");
    let v = std::process::Command::new("node")
        .arg("pipeline/viewer/validate.js")
        .args(&glbs)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&v.stdout);
    println!("{text}");
    assert!(
        v.status.success() && text.contains(" 0 warnings"),
        "glTF validator: {text}"
    );
    for (k, p) in plans.iter().enumerate() {
        drawn(p, &format!("dam break, frame {k}"));
        let share = over_wet(&run, p);
        let column = p.water.iter().filter(|w| w.0 < 0.13).count() as f64 / p.water.len() as f64;
        println!(
            "  {:.1} % over wet cells, {:.1} % in the column",
            100.0 * share,
            100.0 * column
        );
        assert!(share > 0.95, "water drawn over cells the maps call dry");
        if k == 0 {
            assert!(
                column > 0.9,
                "the first frame's water is not the dam's column"
            );
        }
    }
}
