//! `dambreak-buchner-2d`: wall pressure sensor P1 against Buchner (2002), in t* = t√(g/H) and
//! P* = P/(ρ0 g H): arrival time, first peak, impulse of the first impact, plateau level and the
//! RMS of the whole series (docs/numerics.md "Verification").

use super::metrics::interp;
use super::{cases, load_series, plot, record, CaseReport, Error, VerifyOptions};
use crate::solve::run_scene;
use std::collections::BTreeMap;

const H: f64 = 0.6;

/// Sensor metrics of one (t*, P*) series.
#[derive(Clone, Copy, Debug)]
pub struct SensorMetrics {
    /// First t* with P* ≥ 0.15.
    pub arrival: f64,
    /// Largest P* within 0.6 of the arrival.
    pub first_peak: f64,
    /// ∫ P* dt* over t* ∈ [2.2, 3.3].
    pub impulse: f64,
    /// Mean P* over t* ∈ [3.3, 5.3].
    pub plateau: f64,
}

/// Computes the sensor metrics by trapezoidal integration and windowed maxima.
pub fn sensor_metrics(s: &[(f64, f64)]) -> SensorMetrics {
    let arrival = s.iter().find(|p| p.1 >= 0.15).map_or(f64::NAN, |p| p.0);
    let first_peak = s
        .iter()
        .filter(|p| p.0 >= arrival && p.0 <= arrival + 0.6)
        .map(|p| p.1)
        .fold(f64::NEG_INFINITY, f64::max);
    let integral = |a: f64, b: f64| {
        let n = 400;
        let h = (b - a) / n as f64;
        (0..n)
            .map(|k| 0.5 * h * (interp(s, a + k as f64 * h) + interp(s, a + (k + 1) as f64 * h)))
            .sum::<f64>()
    };
    SensorMetrics {
        arrival,
        first_peak,
        impulse: integral(2.2, 3.3),
        plateau: integral(3.3, 5.3) / 2.0,
    }
}

/// Runs the case.
pub fn run(opts: &VerifyOptions) -> Result<CaseReport, Error> {
    let d = opts.spacing.unwrap_or(H / 40.0);
    let data = load_series(&opts.data_dir.join("dambreak/buchner2002_P1.csv"))?;
    let mut scene = cases::dambreak_buchner(d, 7.0);
    scene.scheme.method = opts.scheme;
    let r = run_scene::<2>(&scene, &opts.run_options())?;
    let (tscale, pscale) = ((9.81 / H).sqrt(), scene.scheme.rho0 * 9.81 * H);
    let sim: Vec<(f64, f64)> = r
        .samples
        .iter()
        .map(|s| (s.t * tscale, s.probes.iter().sum::<f64>() / 3.0 / pscale))
        .collect();
    let (ms, md) = (sensor_metrics(&sim), sensor_metrics(&data));
    let window: Vec<&(f64, f64)> = data.iter().filter(|p| p.0 >= 2.0 && p.0 <= 7.0).collect();
    let rms = (window
        .iter()
        .map(|p| (interp(&sim, p.0) - p.1).powi(2))
        .sum::<f64>()
        / window.len().max(1) as f64)
        .sqrt();
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
    let metrics = BTreeMap::from([
        ("p1_arrival_t_star".into(), ms.arrival),
        (
            "p1_arrival_error_t_star".into(),
            (ms.arrival - md.arrival).abs(),
        ),
        ("p1_first_peak".into(), ms.first_peak),
        (
            "p1_first_peak_rel_error".into(),
            rel(ms.first_peak, md.first_peak),
        ),
        ("p1_impulse_rel_error".into(), rel(ms.impulse, md.impulse)),
        ("p1_plateau".into(), ms.plateau),
        ("p1_plateau_rel_error".into(), rel(ms.plateau, md.plateau)),
        ("p1_series_rms".into(), rms),
        ("data_first_peak".into(), md.first_peak),
        ("data_arrival_t_star".into(), md.arrival),
        ("data_plateau".into(), md.plateau),
        ("particles_inside_wall".into(), r.sim.max_inside as f64),
    ]);
    // Point pressures at the wall are noisy (EISPH spikes reach 6 ρgH at impact); the arrival
    // and the plateau level are asserted, the peak, impulse and RMS are reported.
    let tolerances = BTreeMap::from([
        ("p1_arrival_error_t_star".into(), 0.3),
        ("p1_plateau_rel_error".into(), 0.25),
    ]);
    if let Some(dir) = &opts.out_dir {
        plot::pressure(
            &dir.join("dambreak-buchner-2d.png"),
            &sim,
            &data,
            d / H,
            opts.scheme.name(),
        )?;
    }
    Ok(record(
        super::Case::DambreakBuchner2d,
        d,
        &r,
        metrics,
        tolerances,
    ))
}
