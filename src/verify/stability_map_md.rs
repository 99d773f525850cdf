//! The stability map's table (Markdown), its JSON and its plot: stable and unstable cells in
//! the (H/d, G) plane with the step law of [`crate::sph::timestep::GravityLaw::Depth`] drawn
//! over them.

use super::plot::e;
use super::stability_map::{Cell, CellKind};
use crate::sph::timestep::DtParams;
use plotters::prelude::*;
use std::path::Path;

type Error = Box<dyn std::error::Error + Send + Sync>;

fn f(v: f64, scale: f64, digits: usize) -> String {
    if v.is_nan() {
        "–".into()
    } else {
        format!("{:.*}", digits, v * scale)
    }
}

/// The table: one row per cell.
pub fn table(cells: &[Cell]) -> String {
    let mut md = String::from(
        "| case | dim | H/d | G | steps | G-bound | L2 % | max Δρ % | u/√gH % | inside | \
         ΔE/MgH % | front (bore: /Ritter; run-up: R/R_law) | verdict |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for c in cells {
        let verdict = match (&c.stopped, c.stable) {
            (Some(e), _) => format!("stopped: {}", short(e)),
            (None, true) => "stable".into(),
            (None, false) => "out of bounds".into(),
        };
        md += &format!(
            "| {} | {} | {} | {:.0e} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            match c.kind {
                CellKind::Tank => "tank",
                CellKind::Bore => "bore",
                CellKind::Runup => "run-up",
            },
            c.dim,
            c.depth_layers,
            c.g,
            c.steps,
            f(c.g_bound, 100.0, 0) + if c.g_bound.is_nan() { "" } else { " %" },
            f(c.pressure_l2, 100.0, 2),
            f(c.density_drift, 100.0, 2),
            f(c.spurious_speed, 100.0, 2),
            c.inside,
            f(c.energy_drift, 100.0, 2),
            f(
                if c.kind == CellKind::Runup {
                    c.runup_ratio
                } else {
                    c.front_ratio
                },
                1.0,
                3
            ),
            verdict
        );
    }
    md
}

fn short(e: &str) -> String {
    let s: String = e.chars().take(70).collect();
    s.replace('|', "/")
}

/// Measures the whole map (or re-judges the stored `from` JSON, measuring only the cells it
/// lacks) and writes it into `out`.
pub fn run(out: &Path, from: Option<&Path>) -> Result<(), Error> {
    use super::stability_map as m;
    let cells = match from {
        Some(f) => {
            let text = std::fs::read_to_string(f)
                .map_err(|e| format!("cannot read {}: {e}", f.display()))?;
            let mut c: Vec<Cell> = serde_json::from_str(&text)
                .map_err(|e| format!("{}: not a stability map ({e})", f.display()))?;
            // Measure the cells of the map that the stored one lacks (a map grown since).
            let missing: Vec<_> = m::cells()
                .into_iter()
                .filter(|&(kind, dim, n, g)| {
                    !c.iter()
                        .any(|x| x.kind == kind && x.dim == dim && x.depth_layers == n && x.g == g)
                })
                .collect();
            c.extend(m::measure_cells(&missing));
            m::judge_all(&mut c);
            c
        }
        None => m::measure_cells(&m::cells()),
    };
    write(out, &cells)
}

/// Writes stability_map.md, .json and .png into `out`.
pub fn write(out: &Path, cells: &[Cell]) -> Result<(), Error> {
    std::fs::create_dir_all(out)?;
    std::fs::write(out.join("stability_map.md"), table(cells))?;
    std::fs::write(
        out.join("stability_map.json"),
        serde_json::to_string_pretty(cells)?,
    )?;
    plot(&out.join("stability_map.png"), cells)
}

/// Stable (filled) and unstable (crosses) cells per dimension and kind, with the depth law.
fn plot(path: &Path, cells: &[Cell]) -> Result<(), Error> {
    super::plot::register_font()?;
    let root = BitMapBackend::new(path, (900, 640)).into_drawing_area();
    root.fill(&WHITE).map_err(e)?;
    let mut c = ChartBuilder::on(&root)
        .caption(
            "EISPH stability map: depth in particles against G = gΔt²/d",
            ("sans-serif", 24),
        )
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d((0.8f64..60.0).log_scale(), (5e-5f64..2e-2).log_scale())
        .map_err(e)?;
    c.configure_mesh()
        .x_desc("water depth H/d (particles)")
        .y_desc("gravity number G")
        .x_label_formatter(&|v| format!("{v:.0}"))
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .label_style(("sans-serif", 16))
        .draw()
        .map_err(e)?;
    let groups = [
        (CellKind::Tank, 2, BLUE, 0.97, "tank 2-D"),
        (CellKind::Tank, 3, RED, 1.03, "tank 3-D"),
        (CellKind::Bore, 2, GREEN, 1.0, "bore 2-D"),
        (CellKind::Runup, 2, MAGENTA, 1.06, "Synolakis run-up 2-D"),
    ];
    for (kind, dim, col, nudge, label) in groups {
        let pick = |stable: bool| -> Vec<(f64, f64)> {
            cells
                .iter()
                .filter(|x| x.kind == kind && x.dim == dim && x.stable == stable)
                .map(|x| (x.depth_layers as f64 * nudge, x.g * nudge))
                .collect()
        };
        c.draw_series(
            pick(true)
                .into_iter()
                .map(|p| Circle::new(p, 6, col.filled())),
        )
        .map_err(e)?
        .label(format!("{label} stable (cross: not)"))
        .legend(move |(x, y)| Circle::new((x + 10, y), 5, col.filled()));
        c.draw_series(
            pick(false)
                .into_iter()
                .map(|p| Cross::new(p, 7, col.stroke_width(2))),
        )
        .map_err(e)?;
    }
    let dt = DtParams::default();
    let law: Vec<(f64, f64)> = (0..=100)
        .map(|k| {
            let n = 0.8 * (75.0f64).powf(k as f64 / 100.0);
            (n, dt.gravity_number_at(n))
        })
        .collect();
    c.draw_series(LineSeries::new(law, BLACK.stroke_width(2)))
        .map_err(e)?
        .label("step law G(n) (default)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2)));
    super::plot::legend(&mut c, SeriesLabelPosition::UpperRight)?;
    root.present().map_err(e)?;
    Ok(())
}
