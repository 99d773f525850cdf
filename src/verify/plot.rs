//! PNG plots of verification results (plotters, bitmap backend, DejaVu Sans from Debian's
//! fonts-dejavu-core).

use crate::particles::ParticleKind;
use crate::solve::RunResult;
use plotters::prelude::*;
use std::path::Path;

type Error = Box<dyn std::error::Error + Send + Sync>;

pub(super) use crate::io::chart::{e, legend, register_font};

/// Surge front Z = x/L against T = t√(2g/L), with KO 1996 and MM 1952 points.
pub fn front(
    path: &Path,
    sim: &[(f64, f64)],
    ko: &[(f64, f64)],
    mm: &[(f64, f64)],
    d_over_l: f64,
    scheme: &str,
) -> Result<(), Error> {
    register_font()?;
    let root = BitMapBackend::new(path, (900, 640)).into_drawing_area();
    root.fill(&WHITE).map_err(e)?;
    let mut c = ChartBuilder::on(&root)
        .caption(
            format!("Dam break surge front, d = L/{:.0}", 1.0 / d_over_l),
            ("sans-serif", 26),
        )
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..3.2, 0.8..4.2)
        .map_err(e)?;
    c.configure_mesh()
        .x_desc("T = t sqrt(2g/L)")
        .y_desc("Z = x_front / L")
        .label_style(("sans-serif", 16))
        .draw()
        .map_err(e)?;
    c.draw_series(LineSeries::new(sim.iter().copied(), BLUE.stroke_width(3)))
        .map_err(e)?
        .label(format!("runup {}", scheme.to_uppercase()))
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE.stroke_width(3)));
    c.draw_series(ko.iter().map(|&p| Circle::new(p, 6, RED.filled())))
        .map_err(e)?
        .label("Koshizuka & Oka 1996 (experiment)")
        .legend(|(x, y)| Circle::new((x + 10, y), 6, RED.filled()));
    c.draw_series(
        mm.iter()
            .map(|&p| TriangleMarker::new(p, 7, BLACK.filled())),
    )
    .map_err(e)?
    .label("Martin & Moyce 1952 (a = 1.125 in)")
    .legend(|(x, y)| TriangleMarker::new((x + 10, y), 7, BLACK.filled()));
    legend(&mut c, SeriesLabelPosition::UpperLeft)?;
    root.present().map_err(e)?;
    Ok(())
}

/// Fluid pressure against depth at the end of the run, with ρ0 g (H − z).
pub fn hydrostatic<const D: usize>(path: &Path, r: &RunResult<D>, depth: f64) -> Result<(), Error> {
    register_font()?;
    let p = &r.sim.scheme.core().params;
    let scale = p.rho0 * p.gravity * depth;
    let root = BitMapBackend::new(path, (800, 640)).into_drawing_area();
    root.fill(&WHITE).map_err(e)?;
    let mut c = ChartBuilder::on(&root)
        .caption(
            format!("Hydrostatic tank {D}-D, H = {depth} m"),
            ("sans-serif", 26),
        )
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(60)
        .build_cartesian_2d(-0.05..1.1, 0.0..1.05)
        .map_err(e)?;
    c.configure_mesh()
        .x_desc("P / (rho0 g H)")
        .y_desc("z / H")
        .label_style(("sans-serif", 16))
        .draw()
        .map_err(e)?;
    let ps = &r.sim.ps;
    let pts: Vec<(f64, f64)> = (0..ps.len())
        .filter(|&i| ps.kind[i] == ParticleKind::Fluid)
        .map(|i| (ps.p[i] / scale, ps.pos[i][D - 1] / depth))
        .collect();
    c.draw_series(pts.iter().map(|&q| Circle::new(q, 2, BLUE.filled())))
        .map_err(e)?
        .label(format!(
            "runup {} (fluid particles)",
            r.sim.scheme.kind().name().to_uppercase()
        ))
        .legend(|(x, y)| Circle::new((x + 10, y), 4, BLUE.filled()));
    c.draw_series(LineSeries::new(
        vec![(1.0, 0.0), (0.0, 1.0)],
        RED.stroke_width(2),
    ))
    .map_err(e)?
    .label("rho0 g (H - z)")
    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED.stroke_width(2)));
    legend(&mut c, SeriesLabelPosition::UpperRight)?;
    root.present().map_err(e)?;
    Ok(())
}

/// Wall pressure P/(ρ0 g H) against t√(g/H), with the experimental series.
pub fn pressure(
    path: &Path,
    sim: &[(f64, f64)],
    data: &[(f64, f64)],
    d_over_h: f64,
    scheme: &str,
) -> Result<(), Error> {
    register_font()?;
    let root = BitMapBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(e)?;
    let mut c = ChartBuilder::on(&root)
        .caption(
            format!(
                "Dam break on a wall, sensor P1, d = H/{:.0}",
                1.0 / d_over_h
            ),
            ("sans-serif", 26),
        )
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..7.2, -0.2..1.5)
        .map_err(e)?;
    c.configure_mesh()
        .x_desc("t sqrt(g/H)")
        .y_desc("P / (rho0 g H)")
        .label_style(("sans-serif", 16))
        .draw()
        .map_err(e)?;
    c.draw_series(LineSeries::new(sim.iter().copied(), BLUE.stroke_width(2)))
        .map_err(e)?
        .label(format!("runup {}", scheme.to_uppercase()))
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE.stroke_width(2)));
    c.draw_series(LineSeries::new(data.iter().copied(), RED.stroke_width(2)))
        .map_err(e)?
        .label("Buchner 2002 (experiment)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED.stroke_width(2)));
    legend(&mut c, SeriesLabelPosition::UpperLeft)?;
    root.present().map_err(e)?;
    Ok(())
}
