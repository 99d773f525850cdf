//! `seaside-offshore-2d`: the Seaside basin's incident wave between its offshore gauges
//! (data-samples/seaside/PROVENANCE.md). A 2-D section along the basin's centreline (the
//! raster's profile: flat to x = 10 m, 1/15 to 17.5 m, then 1/30), still water at 0.97 m, an
//! inflow at WG1 (x = 2.068 m) driven by WG1's observed record, a gauge at WG3 (x = 18.618 m).
//!
//! Checks:
//! - the leading edge (the first rise of 1 cm) takes the linear long-wave time ∫ dx / √(g h)
//!   over the raster's profile from WG1 to WG3, within 5 % (physics: a long wave's front
//!   travels at √(g h));
//! - the peak at WG3 against WG3's own record: height within 5 %, time within 0.1 s. Its
//!   records put the leading edge at WG3 4.24 s after WG1, where the long-wave time is
//!   5.98 s: the two gauges' records cannot both be a wave travelling over this profile
//!   (docs/decisions.md "Inflow along a line"), so the timing fails and the Seaside site is
//!   forced at WG3/WG4's own line.

use super::{record, Case, CaseReport, Error, VerifyOptions};
use crate::scene::Scene;
use crate::solve::run_scene;
use std::collections::BTreeMap;

/// Still-water level of the basin, m.
pub const STILL: f64 = 0.97;
/// x of WG1 (the inflow line) and WG3 (the gauge), m.
pub const WG1_X: f64 = 2.068;
/// x of WG3, m.
pub const WG3_X: f64 = 18.618;
/// Lab time of scene time 0, s (1 s before WG1's record first rises 1 cm).
pub const START: f64 = 11.5;
/// Level rise that marks the leading edge, m.
pub const FRONT: f64 = 0.01;

/// The case's scene at spacing `d` (m), its files read from `data` (data-samples/seaside).
pub fn scene(d: f64, data: &std::path::Path) -> Result<Scene, Error> {
    let text = format!(
        "dim = 2\nspacing = {d}\nend_time = 10.0\nprobe_interval = 0.02\n\
         [tank]\nlo = [1.8, 0.0, -0.1]\nhi = [26.0, 0.0, 1.5]\n\
         [terrain]\nraster = \"seaside_centreline_2cm.tif\"\n\
         [[water]]\nlo = [{WG1_X}, 0.0, -0.1]\nhi = [26.0, 0.0, {STILL}]\n\
         [inflow]\nx = {WG1_X}\neta = {STILL}\ntime_offset = {START}\n\
         [[inflow.station]]\nname = \"WG1\"\nseries = \"wavegauges_observed_wg1-4.txt\"\n\
         eta_column = 1\n\
         [[sponge]]\nzone = {{ lo = [24.0, 0.0, -0.1], hi = [26.0, 0.0, 1.5] }}\n\
         [[probe]]\nname = \"wg3\"\nkind = \"level\"\nat = [{WG3_X}, 0.0, 0.0]\n\
         # A still basin 400 d long and 10–20 d deep is not stable under the step law by\n\
         # depth (measured on 20-d-wide tanks): the deep-water step.\n\
         [scheme.dt]\ngravity_law = \"fixed\"\n"
    );
    let mut s = Scene::parse_in(&text, data)?;
    crate::io::dem::load_scene_terrain(&mut s)?;
    Ok(s)
}

/// The linear long-wave travel time from WG1 to WG3 over `scene`'s terrain profile, s.
pub fn long_wave_time(scene: &Scene, g: f64) -> Result<f64, Error> {
    let hf = scene
        .terrain
        .as_ref()
        .and_then(|t| t.field.clone())
        .ok_or("the offshore scene has no terrain")?;
    let y = 0.5 * scene.spacing;
    let n = ((WG3_X - WG1_X) / 0.01).round() as usize;
    let dx = (WG3_X - WG1_X) / n as f64;
    Ok((0..n)
        .map(|k| {
            let x = WG1_X + (k as f64 + 0.5) * dx;
            dx / (g * (STILL - hf.sample(x, y)).max(1e-6)).sqrt()
        })
        .sum())
}

/// Span after the rise first passes half the record's peak in which the first crest is
/// sought, s (the record's crest comes 0.98 s after that; later the water reflected from the
/// section's end comes back).
pub const CREST_WINDOW: f64 = 1.5;

/// (first time the rise over the first value passes `FRONT`, the first crest's rise, its
/// time), lab s: the crest is the largest rise within `CREST_WINDOW` after the rise first
/// passes `half` (m).
fn reading(series: &[(f64, f64)], half: f64) -> (f64, f64, f64) {
    let still = series.first().map_or(0.0, |s| s.1);
    let first = |level: f64| {
        series
            .iter()
            .find(|s| s.1 - still > level)
            .map_or(f64::NAN, |s| s.0)
    };
    let (front, t_half) = (first(FRONT), first(half));
    let peak = series
        .iter()
        .filter(|s| s.0 >= t_half && s.0 <= t_half + CREST_WINDOW)
        .fold((f64::NAN, f64::MIN), |m, s| if s.1 > m.1 { *s } else { m });
    (front, peak.1 - still, peak.0)
}

/// `seaside-offshore-2d` at spacing `d` (m).
pub fn offshore(d: f64, opts: &VerifyOptions) -> Result<CaseReport, Error> {
    let data = opts.data_dir.join("seaside");
    let mut scene = scene(d, &data)?;
    scene.scheme.method = opts.scheme;
    let g = scene.scheme.gravity;
    let linear = long_wave_time(&scene, g)?;
    let obs = crate::scene::TimeSeries::load(&data.join("wavegauges_observed_wg1-4.txt"), 4)?;
    let col = |c: usize| -> Vec<(f64, f64)> {
        obs.t
            .iter()
            .copied()
            .zip(obs.cols[c].iter().copied())
            .collect()
    };
    let wg3_max = obs.cols[2].iter().fold(f64::MIN, |m, &v| m.max(v));
    let half = 0.5 * wg3_max;
    let (wg1_front, _, _) = reading(&col(0), half);
    let (wg3_front, wg3_peak, wg3_time) = reading(&col(2), half);
    let r = run_scene::<2>(&scene, &opts.run_options())?;
    let model: Vec<(f64, f64)> = r
        .samples
        .iter()
        .map(|s| (s.t + START, s.probes[0]))
        .collect();
    let (front, peak, time) = reading(&model, half);
    let mut metrics = BTreeMap::new();
    metrics.insert("long_wave_time_s".into(), linear);
    metrics.insert("front_travel_s".into(), front - wg1_front);
    metrics.insert("records_front_travel_s".into(), wg3_front - wg1_front);
    metrics.insert(
        "front_travel_error".into(),
        ((front - wg1_front) / linear - 1.0).abs(),
    );
    metrics.insert("wg3_peak_m".into(), peak);
    metrics.insert("wg3_record_peak_m".into(), wg3_peak);
    metrics.insert("wg3_peak_error".into(), (peak / wg3_peak - 1.0).abs());
    metrics.insert("wg3_peak_time_s".into(), time);
    metrics.insert("wg3_record_peak_time_s".into(), wg3_time);
    metrics.insert("wg3_peak_time_error_s".into(), (time - wg3_time).abs());
    let tolerances = BTreeMap::from([
        ("front_travel_error".into(), 0.05),
        ("wg3_peak_error".into(), 0.05),
        ("wg3_peak_time_error_s".into(), 0.1),
    ]);
    Ok(record(Case::SeasideOffshore2d, d, &r, metrics, tolerances))
}
