//! Stacked time-series panels (simulation against experiment), one PNG.

use super::plot::{e, legend, register_font};
use plotters::prelude::*;
use std::path::Path;

type Error = Box<dyn std::error::Error + Send + Sync>;

/// One panel: a simulated and a measured series of the same quantity.
pub struct Panel<'a> {
    /// Panel caption, e.g. "P1, box front z = 0.021 m".
    pub title: String,
    /// Y-axis label with unit.
    pub y_desc: &'a str,
    /// Simulated (t, value).
    pub sim: &'a [(f64, f64)],
    /// Measured (t, value).
    pub data: &'a [(f64, f64)],
}

/// Draws the panels stacked vertically over t ∈ [0, t_max] s; the y range of each panel covers
/// both series.
pub fn panels(
    path: &Path,
    caption: &str,
    scheme: &str,
    t_max: f64,
    list: &[Panel],
) -> Result<(), Error> {
    register_font()?;
    let root = BitMapBackend::new(path, (1000, 330 * list.len() as u32)).into_drawing_area();
    root.fill(&WHITE).map_err(e)?;
    let root = root.titled(caption, ("sans-serif", 26)).map_err(e)?;
    for (area, p) in root.split_evenly((list.len(), 1)).iter().zip(list) {
        let within = |s: &[(f64, f64)]| -> Vec<f64> {
            s.iter().filter(|q| q.0 <= t_max).map(|q| q.1).collect()
        };
        let all: Vec<f64> = within(p.sim).into_iter().chain(within(p.data)).collect();
        let lo = all.iter().copied().fold(0.0, f64::min);
        let hi = all.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let hi = if hi > lo { hi } else { lo + 1.0 };
        let pad = 0.05 * (hi - lo);
        let mut c = ChartBuilder::on(area)
            .caption(&p.title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..t_max, (lo - pad)..(hi + pad))
            .map_err(e)?;
        c.configure_mesh()
            .x_desc("t (s)")
            .y_desc(p.y_desc)
            .label_style(("sans-serif", 15))
            .draw()
            .map_err(e)?;
        let clip = |s: &[(f64, f64)]| -> Vec<(f64, f64)> {
            s.iter().copied().filter(|q| q.0 <= t_max).collect()
        };
        c.draw_series(LineSeries::new(clip(p.data), RED.stroke_width(1)))
            .map_err(e)?
            .label("experiment")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED.stroke_width(2)));
        c.draw_series(LineSeries::new(clip(p.sim), BLUE.stroke_width(2)))
            .map_err(e)?
            .label(format!("runup {}", scheme.to_uppercase()))
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE.stroke_width(2)));
        legend(&mut c, SeriesLabelPosition::UpperRight)?;
    }
    root.present().map_err(e)?;
    Ok(())
}
