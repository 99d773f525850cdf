//! `runup-synolakis-2d`: Synolakis' (1987) solitary wave H/d = 0.0185 on a 1:19.85 plane
//! beach (scene `pipeline/lab/synolakis-2d.toml`). The maximum run-up is compared with the
//! run-up law R/d = 2.831 √(cot β) (H/d)^(5/4); the water level at x/d = 9.95 from the
//! shoreline is plotted against the benchmark's analytic solution (H/d = 0.019, scaled to
//! 0.0185 in proportion to H).
//!
//! The run-up reading is the elevation of the highest wetted point of the beach (the surface
//! point under the highest connected fluid particle near it). At rest that reads about one
//! spacing below the still level (the last particle of the thin wedge); the run-up is the rise
//! of the reading over its mean before the wave reaches the beach (t < 15 τ).

use super::plot_series::{panels, Panel};
use super::{record, Case, CaseReport, Error, VerifyOptions};
use crate::scene::{ProbeSpec, Scene};
use crate::solve::run_scene;
use std::collections::BTreeMap;
use std::path::Path;

/// Still depth of the scene, m.
pub const DEPTH: f64 = 0.3;
/// Wave height over depth.
pub const H_OVER_D: f64 = 0.0185;
/// Beach slope cot β.
pub const COT: f64 = 19.85;

/// The run-up law's R/d for H/d (Synolakis 1987, non-breaking waves).
pub fn law(h_over_d: f64) -> f64 {
    2.831 * COT.sqrt() * h_over_d.powf(1.25)
}

/// The scene file.
pub fn scene_path() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("pipeline/lab/synolakis-2d.toml")
}

/// Loads the scene at spacing `d` (m), run to `end_time` (s).
pub fn scene(d: f64) -> Result<Scene, Error> {
    let mut s = Scene::load(&scene_path())?;
    s.spacing = d;
    s.output_interval = 0.0;
    s.validate()?;
    Ok(s)
}

/// Runs the case at spacing `d` (m; default depth/10, the coarsest spacing within 15 % of the
/// run-up law with the mirror free surface: +48 % at depth/6, +28 % at depth/8, +7 % at
/// depth/10).
pub fn run(d: f64, opts: &VerifyOptions) -> Result<CaseReport, Error> {
    let mut sc = scene(d)?;
    sc.scheme.method = opts.scheme;
    if let Some(g) = opts.dt_gravity_number {
        sc.scheme.dt.gravity_number = g;
        sc.scheme.dt.gravity_law = crate::sph::timestep::GravityLaw::Fixed;
    }
    if let Some(s) = opts.sweeps {
        sc.scheme.sweeps = s;
    }
    let tau = (DEPTH / sc.scheme.gravity).sqrt();
    let r = run_scene::<2>(&sc, &opts.run_options())?;
    let col = |name: &str| sc.probe.iter().position(|p| p.name() == name);
    let ir = col("runup").ok_or("scene has no `runup` probe")?;
    if !matches!(sc.probe[ir], ProbeSpec::Runup { .. }) {
        return Err("probe `runup` is not a run-up probe".into());
    }
    let reading: Vec<(f64, f64)> = r.samples.iter().map(|s| (s.t, s.probes[ir])).collect();
    let base = still_base(&reading, tau);
    let (t_max, top) =
        reading.iter().copied().fold(
            (f64::NAN, f64::NEG_INFINITY),
            |a, b| if b.1 > a.1 { b } else { a },
        );
    let runup = (top - base) / DEPTH;
    let expected = law(H_OVER_D);
    let metrics = BTreeMap::from([
        ("runup_over_depth".into(), runup),
        ("runup_law_over_depth".into(), expected),
        ("runup_rel_error".into(), (runup / expected - 1.0).abs()),
        ("time_of_max_runup_over_tau".into(), t_max / tau),
        ("still_shoreline_reading_m".into(), base),
        ("particles_inside_wall".into(), r.sim.max_inside as f64),
    ]);
    let tolerances = BTreeMap::from([("runup_rel_error".into(), 0.15)]);
    if let Some(dir) = &opts.out_dir {
        let rise: Vec<(f64, f64)> = reading
            .iter()
            .map(|&(t, z)| (t / tau, (z - base) / DEPTH))
            .collect();
        let law_line = vec![(0.0, expected), (r.sim.time / tau, expected)];
        let mut list = vec![Panel {
            title: "rise of the shoreline / d against t/τ (red: run-up law)".into(),
            y_desc: "R / d",
            sim: &rise,
            data: &law_line,
        }];
        let gauge: Vec<(f64, f64)>;
        let analytic: Vec<(f64, f64)>;
        if let Some(ig) = col("eta_9.95d") {
            // Relative to its own still reading: over the slope the lattice holds fewer
            // particles than depth/d (none within d/2 of the beach), so the reading sits low.
            let still: Vec<f64> = r
                .samples
                .iter()
                .filter(|s| s.t < 15.0 * tau)
                .map(|s| s.probes[ig])
                .collect();
            let zero = still.iter().sum::<f64>() / still.len().max(1) as f64;
            gauge = r
                .samples
                .iter()
                .map(|s| (s.t / tau, (s.probes[ig] - zero) / DEPTH))
                .collect();
            analytic = canonical_gauge(&opts.data_dir.join("synolakis/BP01_canonical_ts.txt"))
                .unwrap_or_default();
            list.push(Panel {
                title: "water level at x/d = 9.95 less its still reading (red: BP1 analytic, H/d 0.019 scaled)"
                    .into(),
                y_desc: "η / d",
                sim: &gauge,
                data: &analytic,
            });
        }
        panels(
            &dir.join(format!("{}.png", Case::RunupSynolakis2d.name())),
            "Solitary wave H/d = 0.0185 on a 1:19.85 beach (t / τ)",
            sc.scheme.method.name(),
            r.sim.time / tau,
            &list,
        )?;
    }
    Ok(record(Case::RunupSynolakis2d, d, &r, metrics, tolerances))
}

/// The run-up reading's mean before the wave reaches the beach (t < 15 τ, `tau` in s): the
/// still shoreline the run-up is measured from, m.
pub(super) fn still_base(reading: &[(f64, f64)], tau: f64) -> f64 {
    let still: Vec<f64> = reading
        .iter()
        .filter(|p| p.0 < 15.0 * tau && p.1.is_finite())
        .map(|p| p.1)
        .collect();
    still.iter().sum::<f64>() / still.len().max(1) as f64
}

/// The analytic water level at x/d = 9.95 of NTHMP BP1 (t/τ, η/d), scaled from H/d = 0.019
/// to 0.0185.
pub fn canonical_gauge(path: &Path) -> Result<Vec<(f64, f64)>, Error> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let scale = H_OVER_D / 0.019;
    Ok(text
        .split(['\r', '\n'])
        .filter_map(|line| {
            let v: Vec<f64> = line
                .split_whitespace()
                .map(str::parse::<f64>)
                .collect::<Result<_, _>>()
                .ok()?;
            (v.len() == 4 && v[3].is_finite()).then(|| (v[2], v[3] * scale))
        })
        .collect())
}
