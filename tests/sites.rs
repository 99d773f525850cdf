//! Every shipped site runs its four stages to its end time at a coarse spacing
//! (Monai's coarse run is `make verify`'s, with every site at its default spacing): the run finishes at the scene's end time,
//! the mass budget closes exactly at every sample (in domain + out through outlets − in through
//! the inflow = the start), and the gauges see the flood. The site files and inputs are the
//! repository's own (pipeline/sites, data-samples): nothing outside it is read.

mod common;

use common::{csv, runup, s};
use std::path::Path;

const REPO: &str = env!("CARGO_MANIFEST_DIR");

/// Runs rasterize, solve and extract of `scene` at `res` into a temporary folder; checks the
/// end time and the budget and returns the run folder's probes and gauges (name → max).
fn site(scene: &str, res: &str, end: f64) -> (tempfile::TempDir, Vec<(String, f64)>) {
    site_with(scene, res, end, &[])
}

/// [`site`] with extra `runup solve` arguments; the level folder is `lvl` in the returned one.
fn site_with(
    scene: &str,
    res: &str,
    end: f64,
    extra: &[&str],
) -> (tempfile::TempDir, Vec<(String, f64)>) {
    let tmp = tempfile::tempdir().unwrap();
    let scene = Path::new(REPO).join(scene);
    let (lvl, run) = (tmp.path().join("lvl"), tmp.path().join("lvl/run"));
    let ok = |args: &[&str]| {
        let o = runup(args);
        assert!(
            o.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    };
    ok(&["rasterize", &s(&scene), "--res", res, "-o", &s(&lvl)]);
    let p = lvl.join("particles.h5");
    let (scene_s, p_s, run_s) = (s(&scene), s(&p), s(&run));
    let mut args = vec![
        "solve",
        &scene_s,
        "--res",
        res,
        "--particles",
        &p_s,
        "-o",
        &run_s,
    ];
    args.extend_from_slice(extra);
    ok(&args);
    ok(&["extract", &s(&run), "-o", &s(&lvl.join("maps"))]);
    let info: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("solve.json")).unwrap()).unwrap();
    let t = info["end_time_s"].as_f64().unwrap();
    assert!(
        (t - end).abs() < 1e-9 * end,
        "{scene:?} ended at {t} s, not {end} s"
    );
    let (head, rows) = csv(&run.join("probes.csv"));
    let col = |n: &str| head.iter().position(|h| h == n).unwrap();
    let (f, o, i) = (col("fluid_kg"), col("outflow_kg"), col("inflow_kg"));
    let m0 = rows[0][f];
    for r in &rows {
        // A scene that starts dry (a source brings all its water) is measured by the inflow.
        let err = (r[f] + r[o] - r[i] - m0).abs() / m0.max(r[i]).max(f64::MIN_POSITIVE);
        assert!(
            err < 1e-9,
            "{scene:?}: budget off by {err} at t = {} s",
            r[0]
        );
    }
    // Gauge maxima of h (gauges.csv: t, t_run, then h, η, u, v, hss per gauge) and probe maxima.
    let mut maxima = Vec::new();
    if run.join("gauges.csv").exists() {
        let (gh, gr) = csv(&run.join("gauges.csv"));
        for (k, name) in gh.iter().enumerate().filter(|(_, n)| n.ends_with("_h")) {
            maxima.push((name.clone(), gr.iter().map(|r| r[k]).fold(0.0, f64::max)));
        }
    }
    for (k, name) in head.iter().enumerate().skip(1).take(col("volume") - 1) {
        let (lo, hi) = rows
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), r| (a.min(r[k]), b.max(r[k])));
        maxima.push((format!("probe {name} range"), hi - lo));
    }
    println!("{scene:?} at {res}: {maxima:?}");
    (tmp, maxima)
}

/// The largest value among the entries whose name starts with `prefix` and ends with `suffix`.
fn max_of(m: &[(String, f64)], prefix: &str, suffix: &str) -> f64 {
    m.iter()
        .filter(|(n, _)| n.starts_with(prefix) && n.ends_with(suffix))
        .map(|x| x.1)
        .fold(0.0, f64::max)
}

/// The run at the depth law's step agrees with one at the fixed deep-water step
/// (`runup compare`: inundated area within 5 %, each gauge's h_max within 10 % or one spacing,
/// arrival within 2 %), in fewer steps.
#[test]
fn merewether_runs_to_its_end_and_the_surge_reaches_the_gauges() {
    let scene = "pipeline/sites/merewether/scene.toml";
    let (t_law, m) = site(scene, "4", 20.0);
    // The released reservoir floods the street: deeper than the arrival depth (half a
    // particle, 2 m at 4 m) at one gauge at least.
    assert!(max_of(&m, "", "_h") >= 0.5 * 4.0, "{m:?}");
    let (t_fixed, _) = site_with(scene, "4", 20.0, &["--gravity-law", "fixed"]);
    let (a, b) = (t_fixed.path().join("lvl"), t_law.path().join("lvl"));
    let o = runup(&["compare", &s(&a), &s(&b)]);
    let text = String::from_utf8_lossy(&o.stdout);
    println!("{text}");
    assert!(
        o.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let c: serde_json::Value = serde_json::from_str(&text).unwrap();
    let (fixed, law) = (
        c["steps"][0].as_u64().unwrap(),
        c["steps"][1].as_u64().unwrap(),
    );
    assert!(
        law < fixed,
        "the depth law took {law} steps, the fixed step {fixed}"
    );
}

#[test]
fn seaside_runs_to_its_end_and_the_bore_reaches_the_town() {
    let (t, m) = site("pipeline/sites/seaside/scene.toml", "0.25", 20.0);
    assert!(max_of(&m, "B", "_h") > 0.0, "no B gauge wet: {m:?}");
    // The 3-D view of the default site in headless Chromium, the slider stepped to the last
    // frame: the flood drawn where its maps say the water went.
    let lvl = t.path().join("lvl");
    let (index, plans) = common::browser::plan_of(&lvl, &[usize::MAX]);
    assert!(index["snapshots"].as_array().unwrap().len() >= 5);
    common::browser::drawn(&plans[0], "Seaside at 0.25 m, last frame");
    let share = common::browser::over_wet(&lvl.join("run"), &plans[0]);
    println!("  {:.1} % of the water over wet cells", 100.0 * share);
    assert!(share > 0.95, "water drawn over cells the maps call dry");
    // The raster's raised blocks are buildings: the bore loads some of them, and the maps
    // carry their loads as a layer in the raster's frame.
    let forces = std::fs::read_to_string(lvl.join("run/forces.csv")).unwrap();
    assert!(
        forces.lines().any(|l| l.contains(",block ")),
        "no block in forces.csv"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(lvl.join("maps/summary.json")).unwrap())
            .unwrap();
    let loads = summary["body_loads"].as_array().unwrap();
    assert!(!loads.is_empty(), "no building took a load");
    for l in loads {
        let (f, w) = (
            l["peak_force_n"].as_f64().unwrap(),
            l["face_width_m"].as_f64().unwrap(),
        );
        // A block is at most `max_width` (1 m) wide; touching blocks join into one.
        assert!(f > 0.0 && w > 0.0 && w < 4.0, "{l}");
    }
    let o = std::process::Command::new("ogrinfo")
        .args(["-so", &s(&lvl.join("maps/buildings.gpkg")), "loads"])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{text}");
    for field in [
        "peak_force_n",
        "force_per_metre_n_per_m",
        "peak_hu2_front_m3_s2",
    ] {
        assert!(
            text.contains(field),
            "buildings.gpkg lacks {field}:\n{text}"
        );
    }
    assert!(
        text.contains(&format!("Feature Count: {}", loads.len())),
        "{text}"
    );
}

/// 26,000 steps to 25 s even at 0.1 m: 11 min on 2 shared cores (measured at the fixed
/// gravity-number step; the depth law leaves it nearly so, as the basin is 1.35 particles deep
/// at 0.1 m, the law's n < 2 band), past `make test`'s budget; `make verify` runs it.
#[test]
#[ignore = "11 min on 2 shared cores: run by make verify (cargo test --release --test sites -- --ignored)"]
fn monai_runs_to_its_end_and_the_offshore_gauge_sees_the_wave() {
    let (_t, m) = site("pipeline/lab/monai-3d.toml", "0.1", 25.0);
    // The incident wave's crest is 16 mm over a 2.5 cm trough: the offshore level moves.
    let r = max_of(&m, "probe offshore", "range");
    assert!(r > 0.01, "offshore level range {r} m: {m:?}");
}

/// Merewether as its study runs it (a 19.7 m³/s source, Manning n per region,
/// outflow edges), the first 100 s at 4 m: the budget closes at every sample, and the source
/// has brought 19.7 m³/s to within one particle (64 m³).
#[test]
fn merewether_study_runs_and_its_source_brings_the_study_inflow() {
    let (t, _) = site_with(
        "pipeline/sites/merewether-study/scene.toml",
        "4",
        100.0,
        &["--end-time", "100"],
    );
    let (head, rows) = csv(&t.path().join("lvl/run/probes.csv"));
    let i = head.iter().position(|h| h == "inflow_kg").unwrap();
    for r in &rows {
        let expected = 1000.0 * 19.7 * r[0];
        assert!(
            (r[i] - expected).abs() <= 1000.0 * 64.0,
            "inflow {} kg at t = {} s, expected {expected} kg",
            r[i],
            r[0]
        );
    }
}
