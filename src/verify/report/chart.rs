//! The report's error-against-run-time plot (log time axis, one line per scheme, Pareto front).

use super::row::ReportRow;
use plotters::prelude::*;
use std::path::Path;

use crate::verify::plot::e;

type Error = Box<dyn std::error::Error + Send + Sync>;

/// The case's error metric against wall time (log axis), for rows of one case; default-variant
/// runs joined per scheme, sweep runs as crosses, Pareto-optimal runs circled.
pub fn error_vs_time(path: &Path, rows: &[ReportRow], front: &[bool]) -> Result<(), Error> {
    crate::verify::plot::register_font()?;
    let Some(case) = rows.first().map(|r| r.case.clone()) else {
        return Ok(());
    };
    let metric = super::row::error_metric(&case);
    let (title, ylabel) = if metric == "h24_rms_m" {
        ("SPHERIC Test 2", "mean RMS of H2, H4 against record, m")
    } else {
        ("2-D dam break", "front RMS against KO 1996")
    };
    let pts: Vec<(f64, f64)> = rows
        .iter()
        .map(|r| {
            (
                r.record.wall_s.max(1e-3),
                r.record.metrics[metric].max(1e-3),
            )
        })
        .collect();
    let (tmin, tmax) = pts
        .iter()
        .fold((f64::MAX, 0.0f64), |a, p| (a.0.min(p.0), a.1.max(p.0)));
    let emax = pts.iter().fold(0.0f64, |a, p| a.max(p.1));
    let root = BitMapBackend::new(path, (900, 640)).into_drawing_area();
    root.fill(&WHITE).map_err(e)?;
    let mut c = ChartBuilder::on(&root)
        .caption(
            format!("Error against run time, {title}"),
            ("sans-serif", 26),
        )
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d((tmin * 0.7..tmax * 1.4).log_scale(), 0.0..emax * 1.15)
        .map_err(e)?;
    c.configure_mesh()
        .x_desc("wall time of the time loop, s")
        .y_desc(ylabel)
        .label_style(("sans-serif", 16))
        .draw()
        .map_err(e)?;
    let colours = [BLUE, RED, GREEN, MAGENTA];
    let mut schemes: Vec<&str> = Vec::new();
    for r in rows {
        if !schemes.contains(&r.scheme.as_str()) {
            schemes.push(&r.scheme);
        }
    }
    for (k, s) in schemes.iter().enumerate() {
        let col = colours[k % colours.len()];
        let line: Vec<(f64, f64)> = rows
            .iter()
            .zip(&pts)
            .filter(|(r, _)| r.scheme == *s && r.variant == "default")
            .map(|(_, p)| *p)
            .collect();
        c.draw_series(LineSeries::new(line.clone(), col.stroke_width(2)))
            .map_err(e)?
            .label(s.to_string())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(2)));
        c.draw_series(line.iter().map(|&p| Circle::new(p, 4, col.filled())))
            .map_err(e)?;
        let sweep: Vec<(f64, f64)> = rows
            .iter()
            .zip(&pts)
            .filter(|(r, _)| r.scheme == *s && r.variant != "default")
            .map(|(_, p)| *p)
            .collect();
        c.draw_series(sweep.iter().map(|&p| Cross::new(p, 6, col.stroke_width(2))))
            .map_err(e)?;
    }
    c.draw_series(
        pts.iter()
            .zip(front)
            .filter(|(_, f)| **f)
            .map(|(p, _)| Circle::new(*p, 10, BLACK.stroke_width(2))),
    )
    .map_err(e)?
    .label("Pareto front")
    .legend(|(x, y)| Circle::new((x + 10, y), 6, BLACK.stroke_width(2)));
    crate::verify::plot::legend(&mut c, SeriesLabelPosition::UpperRight)?;
    root.present().map_err(e)?;
    Ok(())
}
