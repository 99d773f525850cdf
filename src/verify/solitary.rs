//! `solitary-wave-2d`: Goring's piston paddle generates a solitary wave of H/d = 0.2 on a flat
//! channel 0.2 m deep; three gauges (5, 10 and 15 depths from the paddle) measure it. The crest
//! height is compared with the target H and the crest speed between the first and the last
//! gauge with the solitary-wave celerity c = √(g (d + H)) (Boussinesq/KdV, first order in H/d).

use super::plot_series::{panels, Panel};
use super::{record, Case, CaseReport, Error, VerifyOptions};
use crate::scene::{BoxSpec, ProbeSpec, Scene, WaveKind, WavemakerSpec};
use crate::solve::run_scene;
use crate::sph::params::SchemeParams;
use std::collections::BTreeMap;

/// Still-water depth, m.
pub const DEPTH: f64 = 0.2;
/// Target wave height over depth.
pub const H_OVER_D: f64 = 0.2;
/// Gauge positions, m from the tank's left wall.
pub const GAUGES: [f64; 3] = [1.0, 2.0, 3.0];
const LENGTH: f64 = 4.5;
/// Height probes per gauge.
const SPREAD: usize = 5;

/// The scene at spacing `d` (m), run to `end_time` (s).
pub fn scene(d: f64, end_time: f64) -> Scene {
    let b = |lo: [f64; 3], hi: [f64; 3]| BoxSpec { lo, hi };
    let paddle_w = 3.0 * d;
    Scene {
        dim: 2,
        spacing: d,
        end_time,
        output_interval: 0.0,
        probe_interval: Some(0.01),
        wall_layers: None,
        tank: b([0.0; 3], [LENGTH, 0.0, 2.0 * DEPTH]),
        water: vec![b([paddle_w, 0.0, 0.0], [LENGTH, 0.0, DEPTH])],
        wavemaker: Some(WavemakerSpec {
            paddle: b([0.0; 3], [paddle_w, 0.0, 2.0 * DEPTH]),
            wave: WaveKind::Solitary,
            height: H_OVER_D * DEPTH,
            depth: DEPTH,
            series: None,
            loaded: None,
        }),
        scheme: SchemeParams::default(),
        // Each gauge averages 5 height probes d apart (a 4 d window, ≪ the wave length).
        probe: GAUGES
            .iter()
            .enumerate()
            .flat_map(|(i, &x)| {
                (0..SPREAD).map(move |j| ProbeSpec::Height {
                    name: format!("g{}_{j}", i + 1),
                    at: [x + (j as f64 - 2.0) * d, 0.0, 0.0],
                })
            })
            .collect(),
        ..Scene::default()
    }
}

/// Runs the case at spacing `d` (m; default depth/10).
pub fn run(d: f64, opts: &VerifyOptions) -> Result<CaseReport, Error> {
    let (g, h) = (9.81, H_OVER_D * DEPTH);
    let c = (g * (DEPTH + h)).sqrt();
    let k = (3.0 * h / (4.0 * DEPTH.powi(3))).sqrt();
    // Until the crest has passed the last gauge (≈ 3.2 s), before the reflection from the far
    // wall comes back to it (≈ 5.2 s).
    let mut sc = scene(d, 4.0);
    sc.scheme.method = opts.scheme;
    sc.scheme.gravity = g;
    let r = run_scene::<2>(&sc, &opts.run_options())?;
    let series = |i: usize| -> Vec<(f64, f64)> {
        r.samples
            .iter()
            .map(|s| {
                let h: f64 = s.probes[i * SPREAD..(i + 1) * SPREAD].iter().sum();
                (s.t, h / SPREAD as f64 - DEPTH)
            })
            .collect()
    };
    // The gauge reads the fluid volume over ±d: particle disorder adds noise of about d/4.
    // The crest is taken from the series smoothed over 0.1 s (a sixth of the wave's half-height
    // duration 1.76/(kc) = 0.59 s, which lowers a sech² peak by < 1 %): its height is the
    // smoothed maximum, its time the centroid of η over the part above half that maximum.
    // The crest is looked for within ±0.6 s of its expected passage T0 + x/c (T0: the time the
    // paddle pushes the crest, so that later waves — the paddle's stop, reflections — stay out).
    let t0 = (1.0 / 0.002f64).sqrt().acosh() / (k * c);
    let crest = |i: usize| -> (f64, f64) {
        let t_exp = t0 + GAUGES[i] / c;
        let s: Vec<(f64, f64)> = smooth(&series(i), 0.1)
            .into_iter()
            .filter(|p| (p.0 - t_exp).abs() <= 0.6)
            .collect();
        let Some(im) = (0..s.len()).max_by(|&a, &b| s[a].1.total_cmp(&s[b].1)) else {
            return (f64::NAN, f64::NAN);
        };
        let top = s[im].1;
        // The contiguous hump around the maximum (trailing waves stay out).
        let (mut a, mut b) = (im, im);
        while a > 0 && s[a - 1].1 > 0.5 * top {
            a -= 1;
        }
        while b + 1 < s.len() && s[b + 1].1 > 0.5 * top {
            b += 1;
        }
        let (w, wt) = s[a..=b]
            .iter()
            .fold((0.0, 0.0), |acc, &(t, eta)| (acc.0 + eta, acc.1 + eta * t));
        (wt / w.max(1e-30), top)
    };
    let crests: Vec<(f64, f64)> = (0..GAUGES.len()).map(crest).collect();
    let speed = (GAUGES[2] - GAUGES[0]) / (crests[2].0 - crests[0].0);
    let mut metrics = BTreeMap::new();
    for (i, (t, eta)) in crests.iter().enumerate() {
        metrics.insert(format!("g{}_crest_over_h", i + 1), eta / h);
        metrics.insert(format!("g{}_crest_time_s", i + 1), *t);
    }
    let height_error = crests
        .iter()
        .map(|(_, eta)| (eta / h - 1.0).abs())
        .fold(0.0, f64::max);
    metrics.insert("crest_height_rel_error_max".into(), height_error);
    metrics.insert("crest_speed_m_s".into(), speed);
    metrics.insert("celerity_theory_m_s".into(), c);
    metrics.insert("crest_speed_rel_error".into(), (speed / c - 1.0).abs());
    metrics.insert(
        "paddle_stroke_m".into(),
        r.sim
            .forcing
            .paddle
            .as_ref()
            .map_or(0.0, |p| p.motion.stroke()),
    );
    metrics.insert("particles_inside_wall".into(), r.sim.max_inside as f64);
    let tolerances = BTreeMap::from([
        ("crest_height_rel_error_max".into(), 0.15),
        ("crest_speed_rel_error".into(), 0.05),
        ("particles_inside_wall".into(), 0.0),
    ]);
    if let Some(dir) = &opts.out_dir {
        // Theory: the solitary profile moving at c through each gauge's measured crest time.
        let sim: Vec<Vec<(f64, f64)>> = (0..GAUGES.len()).map(series).collect();
        let theory: Vec<Vec<(f64, f64)>> = crests
            .iter()
            .map(|&(tc, _)| {
                (0..=400)
                    .map(|j| {
                        let t = j as f64 * 0.01;
                        let s = 1.0 / (k * c * (t - tc)).cosh();
                        (t, h * s * s)
                    })
                    .collect()
            })
            .collect();
        let list: Vec<Panel> = (0..GAUGES.len())
            .map(|i| Panel {
                title: format!(
                    "gauge {} at x = {} m (theory: H sech² at c)",
                    i + 1,
                    GAUGES[i]
                ),
                y_desc: "η (m)",
                sim: &sim[i],
                data: &theory[i],
            })
            .collect();
        panels(
            &dir.join(format!("{}.png", Case::SolitaryWave2d.name())),
            "Solitary wave H/d = 0.2 from Goring's paddle",
            sc.scheme.method.name(),
            4.0,
            &list,
        )?;
    }
    Ok(record(Case::SolitaryWave2d, d, &r, metrics, tolerances))
}

/// Centred moving average of a sampled series over a window of `width` (s).
pub(super) fn smooth(s: &[(f64, f64)], width: f64) -> Vec<(f64, f64)> {
    s.iter()
        .map(|&(t, _)| {
            let (mut sum, mut n) = (0.0, 0usize);
            for &(u, v) in s {
                if (u - t).abs() <= 0.5 * width {
                    sum += v;
                    n += 1;
                }
            }
            (t, sum / n.max(1) as f64)
        })
        .collect()
}
