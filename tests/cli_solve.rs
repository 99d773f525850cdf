//! `runup solve` end to end: HDF5 snapshots, XDMF and probes.csv, checked against hydrostatics;
//! bad input refused by name before compute.

mod common;

use common::runup_command;

/// A still tank 20 particles deep that starts from rest at P = 0 and ρ = ρ0 (not from the
/// hydrostatic state), so that the bottom pressure below is built by the solve.
const TANK: &str = r#"
dim = 2
spacing = 0.01
end_time = 1.5
output_interval = 0.5
probe_interval = 0.01
[tank]
lo = [0.0, 0.0, 0.0]
hi = [0.2, 0.0, 0.25]
[[water]]
lo = [0.0, 0.0, 0.0]
hi = [0.2, 0.0, 0.2]
[scheme]
hydrostatic_init = false
[[probe]]
kind = "pressure"
name = "bottom"
at = [0.1, 0.0, 0.005]
[[probe]]
kind = "height"
name = "h"
at = [0.1, 0.0, 0.0]
"#;

#[test]
fn solve_writes_snapshots_and_hydrostatic_probes() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("tank.toml");
    std::fs::write(&scene, TANK).unwrap();
    let out = dir.path().join("run");
    let o = runup_command()
        .arg("solve")
        .arg(&scene)
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // Off a terminal (stderr is a pipe here, as under make) the progress lines show without
    // `-v`: every tenth of the run, the last at 100 %.
    let log = String::from_utf8_lossy(&o.stderr);
    let lines = log.lines().filter(|l| l.contains("progress")).count();
    assert!(lines >= 10 && log.contains("progress 100 %"), "{log}");
    assert!(!log.contains('\u{1b}'), "colour codes in a log: {log}");
    let xmf = std::fs::read_to_string(out.join("snapshots.xmf")).unwrap();
    // t = 0, 0.5, 1, 1.5.
    assert_eq!(xmf.matches("<Grid Name=\"t").count(), 4, "{xmf}");
    let f = hdf5::File::open(out.join("snap_00003.h5")).unwrap();
    let p: Vec<f64> = f.dataset("pressure").unwrap().read_raw().unwrap();
    let pos = f.dataset("position").unwrap();
    assert_eq!(pos.shape(), vec![p.len(), 3]);
    let kind: Vec<u8> = f.dataset("kind").unwrap().read_raw().unwrap();
    assert_eq!(kind.iter().filter(|&&k| k == 0).count(), 20 * 20);
    assert!(p.iter().all(|v| v.is_finite()));
    let t: f64 = f.attr("time").unwrap().read_scalar().unwrap();
    assert!((t - 1.5).abs() < 1e-9);
    // probes.csv: bottom pressure against ρ0 g (H − d/2) and water height against H, as the
    // mean over the last third of the run (the start from P = 0 rings for about a second).
    let csv = common::csv(&out.join("probes.csv"));
    assert!(csv.0.join(",").starts_with("t,bottom,h,volume"));
    let late: Vec<&Vec<f64>> = csv.1.iter().filter(|r| r[0] >= 1.0).collect();
    let mean = |k: usize| late.iter().map(|r| r[k]).sum::<f64>() / late.len() as f64;
    let last = [0.0, mean(1), mean(2)];
    let p_ref = 1000.0 * 9.81 * (0.2 - 0.005);
    println!(
        "bottom {} Pa against {p_ref}, height {} m",
        last[1], last[2]
    );
    assert!(
        (last[1] / p_ref - 1.0).abs() < 0.05,
        "bottom {} vs {p_ref}",
        last[1]
    );
    assert!((last[2] - 0.2).abs() < 0.01, "height {}", last[2]);
}

#[test]
fn alpha_above_limit_is_refused_before_compute() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("tank.toml");
    std::fs::write(
        &scene,
        TANK.replace("[scheme]\n", "[scheme]\nalpha = 0.05\n"),
    )
    .unwrap();
    let out = dir.path().join("run");
    let o = runup_command()
        .arg("solve")
        .arg(&scene)
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("alpha") && err.contains("alpha_max"), "{err}");
    assert!(
        !out.join("snapshots.xmf").exists(),
        "no output before the refusal"
    );
}

#[test]
fn bad_scene_field_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("tank.toml");
    std::fs::write(&scene, TANK.replace("spacing = 0.01", "spacing = \"fine\"")).unwrap();
    let o = runup_command()
        .arg("solve")
        .arg(&scene)
        .arg("-o")
        .arg(dir.path())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("spacing") && err.contains("tank.toml"),
        "{err}"
    );
}

#[test]
fn verify_writes_json_with_the_required_keys_and_a_png() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("v");
    let o = runup_command()
        .args(["verify", "dambreak-ko-2d", "--res", "0.0073", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("dambreak-ko-2d.json")).unwrap())
            .unwrap();
    for key in [
        "case",
        "scheme",
        "dim",
        "spacing_m",
        "particles",
        "steps",
        "wall_s",
        "metrics",
        "tolerances",
        "pass",
    ] {
        assert!(j.get(key).is_some(), "missing {key}");
    }
    assert_eq!(j["case"], "dambreak-ko-2d");
    assert_eq!(j["dim"], 2);
    assert!(j["metrics"]["front_rms_ko"].as_f64().unwrap() <= 0.35);
    let png = std::fs::read(out.join("dambreak-ko-2d.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
}
