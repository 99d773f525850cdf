//! `runup sweep runs/<site> --res "4 2 1" -o DIR`: the resolution sweep's table (particles,
//! wall time, memory, map-wide and gauge hazard values per level), the observed order and the
//! grid-convergence index where three levels exist (Roache; Celik et al. 2008), and a PNG of
//! the map metrics and the run time against the spacing.

use crate::Error;
use plotters::prelude::*;
use serde_json::Value;
use std::path::Path;
use std::process::ExitCode;

/// One level of the sweep.
#[derive(Debug, serde::Serialize)]
struct Level {
    spacing: f64,
    particles: f64,
    wall_s: f64,
    peak_rss_bytes: f64,
    /// Median particles across the flow depth over the wet cells (summary.json
    /// `depth_in_particles.p50`): below 3 the level does not resolve its flow.
    depth_in_particles: f64,
    /// Map metric name → value.
    metrics: Vec<(String, f64)>,
}

/// Observed order and GCI of one metric over the three finest levels (d1 < d2 < d3).
#[derive(Debug, serde::Serialize)]
struct Convergence {
    metric: String,
    spacings: [f64; 3],
    values: [f64; 3],
    observed_order: Option<f64>,
    extrapolated: Option<f64>,
    gci_fine: Option<f64>,
    note: String,
}

fn read_json(p: &Path) -> Option<Value> {
    serde_json::from_str(&std::fs::read_to_string(p).ok()?).ok()
}

/// Largest value of each `<gauge>_h` column of gauges.csv (none when the run wrote no gauges).
fn gauge_maxima(p: &Path) -> Vec<(String, f64)> {
    super::compare::gauge_depths(p)
        .unwrap_or_default()
        .into_iter()
        .map(|(g, series)| {
            let m = series
                .iter()
                .map(|x| x.1)
                .filter(|h| h.is_finite())
                .fold(0.0, f64::max);
            (format!("gauge {g}_h max (m)"), m)
        })
        .collect()
}

/// Arrival of each gauge: the first time (s, gauges.csv's `t`, the benchmark's clock) its depth
/// reaches `level` m, interpolated between samples (NaN: never). One depth for every level,
/// so that the arrivals of the levels measure the same thing.
fn gauge_arrivals(p: &Path, level: f64) -> Vec<(String, f64)> {
    super::compare::gauge_series(p, "t")
        .unwrap_or_default()
        .into_iter()
        .map(|(g, series)| {
            let name = format!("gauge {g} arrival (s, h ≥ {level} m)");
            (name, super::compare::crossing(&series, level))
        })
        .collect()
}

/// Observed order p from three levels with ratios r21 = d2/d1, r32 = d3/d2 (fixed-point
/// iteration of Celik et al. 2008, eq. 3), extrapolated value and GCI of the finest level.
fn gci(d: [f64; 3], f: [f64; 3]) -> (Option<f64>, Option<f64>, Option<f64>, String) {
    let (e21, e32) = (f[1] - f[0], f[2] - f[1]);
    if e21 == 0.0 && e32 == 0.0 {
        return (None, Some(f[0]), Some(0.0), "all three levels equal".into());
    }
    if e21 == 0.0 || e32 == 0.0 || (e32 / e21) <= 0.0 {
        return (
            None,
            None,
            None,
            "oscillatory or stalled: no observed order".into(),
        );
    }
    let ratio = (e32 / e21).abs();
    if !(1e-3..=1e3).contains(&ratio) {
        let why = format!("changes {e21:.2e} then {e32:.2e}: one pair of levels stalled");
        return (None, None, None, why);
    }
    let (r21, r32) = (d[1] / d[0], d[2] / d[1]);
    let s = (e32 / e21).signum();
    let mut p = ((e32 / e21).abs().ln() / r21.ln()).abs();
    for _ in 0..50 {
        let q = ((r21.powf(p) - s) / (r32.powf(p) - s)).ln();
        let next = ((e32 / e21).abs().ln() + q).abs() / r21.ln();
        if (next - p).abs() < 1e-10 {
            p = next;
            break;
        }
        p = next;
    }
    let ext = (r21.powf(p) * f[0] - f[1]) / (r21.powf(p) - 1.0);
    let ea = ((f[0] - f[1]) / f[0]).abs();
    let g = 1.25 * ea / (r21.powf(p) - 1.0);
    (Some(p), Some(ext), Some(g), "monotone".into())
}

/// Runs `runup sweep`; `arrival_depth` (m) is the depth at which a gauge counts as reached
/// (default: half the finest spacing).
pub fn sweep(
    site_runs: &Path,
    res: &str,
    out: &Path,
    arrival_depth: Option<f64>,
) -> Result<ExitCode, Error> {
    let mut spacings: Vec<f64> = res
        .split_whitespace()
        .map(|s| {
            s.parse::<f64>()
                .map_err(|_| format!("--res: `{s}` is not a spacing"))
        })
        .collect::<Result<_, _>>()?;
    spacings.sort_by(|a, b| b.total_cmp(a));
    let finest = spacings.last().copied().ok_or("--res: no spacing given")?;
    let level = arrival_depth.unwrap_or(0.5 * finest);
    if !(level.is_finite() && level > 0.0) {
        return Err(format!("--arrival-depth: {level} m; expected a depth > 0 m").into());
    }
    let mut levels = Vec::new();
    let mut missing = Vec::new();
    for &d in &spacings {
        let dir = site_runs.join(format!("{d}"));
        let (Some(r), Some(s), Some(m)) = (
            read_json(&dir.join("rasterize.json")),
            read_json(&dir.join("run/solve.json")),
            read_json(&dir.join("maps/summary.json")),
        ) else {
            missing.push(d);
            continue;
        };
        let num = |v: &Value| v.as_f64().unwrap_or(f64::NAN);
        let mut metrics = vec![
            ("inundated area (m²)".to_string(), num(&m["inundated_area"])),
            (
                "max depth onshore (m)".into(),
                num(&m["h_max_onshore"]["value"]),
            ),
            ("max speed (m/s)".into(), num(&m["s_max"]["value"])),
            (
                "max momentum flux (m³/s²)".into(),
                num(&m["hss_max"]["value"]),
            ),
        ];
        metrics.extend(gauge_maxima(&dir.join("run/gauges.csv")));
        metrics.extend(gauge_arrivals(&dir.join("run/gauges.csv"), level));
        levels.push(Level {
            spacing: d,
            particles: num(&r["particles"]),
            wall_s: num(&s["wall_s"]),
            peak_rss_bytes: num(&s["peak_rss_bytes"]),
            depth_in_particles: num(&m["depth_in_particles"]["p50"]),
            metrics,
        });
    }
    if levels.is_empty() {
        return Err(format!("{}: no finished level among {res}", site_runs.display()).into());
    }
    let mut conv = Vec::new();
    if levels.len() >= 3 {
        let l = &levels[levels.len() - 3..];
        for (k, (name, _)) in l[2].metrics.iter().enumerate() {
            let d = [l[2].spacing, l[1].spacing, l[0].spacing];
            let f = [l[2].metrics[k].1, l[1].metrics[k].1, l[0].metrics[k].1];
            let (p, ext, g, note) = gci(d, f);
            conv.push(Convergence {
                metric: name.clone(),
                spacings: d,
                values: f,
                observed_order: p,
                extrapolated: ext,
                gci_fine: g,
                note,
            });
        }
    }
    std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let mut md = String::from(
        "| d (m) | particles | wall (s) | peak RSS (MB) | particles across depth (median) |",
    );
    for (n, _) in &levels[0].metrics {
        md += &format!(" {n} |");
    }
    md += "\n|---|---|---|---|---|";
    md += &"---|".repeat(levels[0].metrics.len());
    md.push('\n');
    for l in &levels {
        md += &format!(
            "| {} | {:.0} | {:.1} | {:.0} | {:.2} |",
            l.spacing,
            l.particles,
            l.wall_s,
            l.peak_rss_bytes / 1e6,
            l.depth_in_particles
        )
        .replace("NaN", "–");
        for (n, v) in &l.metrics {
            md += &cell(n, *v);
        }
        md.push('\n');
    }
    if !missing.is_empty() {
        md += &format!("\nNot run or not finished (refused by the memory check, see dry-run-<d>.log): {missing:?}\n");
    }
    if !conv.is_empty() {
        md += "\n| metric | values (fine → coarse) | observed order p | extrapolated | GCI fine |\n|---|---|---|---|---|\n";
        for c in &conv {
            let o = |x: Option<f64>| x.map_or("–".to_string(), |v| format!("{v:.3}"));
            md += &format!(
                "| {} | {:.4}, {:.4}, {:.4} | {} | {} | {} ({}) |\n",
                c.metric,
                c.values[0],
                c.values[1],
                c.values[2],
                o(c.observed_order),
                o(c.extrapolated),
                c.gci_fine
                    .map_or("–".into(), |g| format!("{:.1} %", 100.0 * g)),
                c.note
            );
        }
    }
    std::fs::write(out.join("sweep.md"), &md)?;
    let json = serde_json::json!({"levels": levels, "convergence": conv, "missing": missing});
    std::fs::write(out.join("sweep.json"), serde_json::to_string_pretty(&json)?)?;
    plot(&out.join("sweep.png"), &levels)?;
    print!("{md}");
    println!("\n{}", out.join("sweep.png").display());
    Ok(ExitCode::SUCCESS)
}

/// One metric's table cell: an arrival that never came reads "not reached", any other
/// missing value "–" (never `NaN`).
fn cell(name: &str, v: f64) -> String {
    if v.is_finite() {
        format!(" {v:.4} |")
    } else if name.contains(" arrival ") {
        " not reached |".into()
    } else {
        " – |".into()
    }
}

fn e<E: std::fmt::Display>(x: E) -> Error {
    x.to_string().into()
}

/// Map metrics normalised by their finest value, and the run time, against the spacing.
fn plot(path: &Path, levels: &[Level]) -> Result<(), Error> {
    crate::io::chart::register_font()?;
    let root = BitMapBackend::new(path, (1100, 480)).into_drawing_area();
    root.fill(&WHITE).map_err(e)?;
    let (a, b) = root.split_horizontally(560);
    let dmax = levels.iter().map(|l| l.spacing).fold(0.0, f64::max);
    let (x0, x1) = (0.0, dmax * 1.15);
    let finest = levels.last().ok_or("no level")?;
    let colours = [BLUE, RED, GREEN, MAGENTA, CYAN, BLACK];
    let mut c = ChartBuilder::on(&a)
        .caption("Map metrics / finest level", ("sans-serif", 20))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(55)
        .build_cartesian_2d(x0..x1, 0.0..2.0)
        .map_err(e)?;
    c.configure_mesh()
        .x_desc("particle spacing d (m)")
        .y_desc("value / value at the finest d")
        .draw()
        .map_err(e)?;
    for (k, (name, _)) in finest.metrics.iter().enumerate().take(4) {
        let f0 = finest.metrics[k].1;
        let pts: Vec<(f64, f64)> = levels
            .iter()
            .map(|l| (l.spacing, l.metrics[k].1 / f0))
            .filter(|p| p.1.is_finite())
            .collect();
        let col = colours[k % colours.len()];
        c.draw_series(LineSeries::new(pts.clone(), col.stroke_width(2)))
            .map_err(e)?
            .label(name.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], col));
        c.draw_series(pts.iter().map(|p| Circle::new(*p, 4, col.filled())))
            .map_err(e)?;
    }
    c.configure_series_labels()
        .position(SeriesLabelPosition::LowerLeft)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(e)?;
    let tmax = levels.iter().map(|l| l.wall_s).fold(1.0, f64::max);
    let mut t = ChartBuilder::on(&b)
        .caption("Solve wall time", ("sans-serif", 20))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(55)
        .build_cartesian_2d(x0..x1, 0.0..tmax * 1.15)
        .map_err(e)?;
    t.configure_mesh()
        .x_desc("particle spacing d (m)")
        .y_desc("wall time (s)")
        .draw()
        .map_err(e)?;
    let pts: Vec<(f64, f64)> = levels.iter().map(|l| (l.spacing, l.wall_s)).collect();
    t.draw_series(LineSeries::new(pts.clone(), BLACK.stroke_width(2)))
        .map_err(e)?;
    t.draw_series(pts.iter().map(|p| Circle::new(*p, 4, BLACK.filled())))
        .map_err(e)?;
    root.present().map_err(e)
}

#[cfg(test)]
mod tests {
    use super::{cell, gauge_arrivals, gci};

    /// A gauge whose depth rises linearly 0 → 0.1 m over t = 20 … 21 s (benchmark clock; the
    /// run's clock starts at 0) reaches 0.025 m at t = 20.25 s; one that stays dry, never.
    #[test]
    fn arrival_is_read_in_the_benchmark_clock_at_the_given_depth() {
        let dir = std::env::temp_dir().join(format!("runup-sweep-arrival-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("gauges.csv");
        let mut csv = String::from("t,t_run,A_h,A_eta,B_h\n");
        for k in 0..=10 {
            let t = 20.0 + 0.1 * k as f64;
            csv += &format!("{t},{},{},0,0\n", t - 20.0, 0.01 * k as f64);
        }
        std::fs::write(&p, csv).unwrap();
        let a = gauge_arrivals(&p, 0.025);
        std::fs::remove_dir_all(&dir).ok();
        assert_eq!(a.len(), 2);
        assert!(a[0].0.starts_with("gauge A arrival"), "{}", a[0].0);
        assert!((a[0].1 - 20.25).abs() < 1e-9, "{}", a[0].1);
        assert!(a[1].1.is_nan());
        assert_eq!(cell(&a[1].0, a[1].1), " not reached |");
        assert_eq!(cell("max speed (m/s)", f64::NAN), " – |");
        assert_eq!(cell(&a[0].0, a[0].1), " 20.2500 |");
    }

    /// f = 1 + d²: order 2, extrapolated 1, from d = 1, 2, 4.
    #[test]
    fn gci_recovers_a_second_order_sequence() {
        let (p, ext, g, _) = gci([1.0, 2.0, 4.0], [2.0, 5.0, 17.0]);
        assert!((p.unwrap() - 2.0).abs() < 1e-9);
        assert!((ext.unwrap() - 1.0).abs() < 1e-9);
        // GCI = 1.25 |(2 − 5)/2| / (2² − 1) = 0.625.
        assert!((g.unwrap() - 0.625).abs() < 1e-9);
        // Non-uniform ratios: d = 1, 1.5, 3 with f = 1 + d².
        let (p, ext, _, _) = gci([1.0, 1.5, 3.0], [2.0, 3.25, 10.0]);
        assert!((p.unwrap() - 2.0).abs() < 1e-6, "{p:?}");
        assert!((ext.unwrap() - 1.0).abs() < 1e-6);
    }
}
