//! The stability map's table (Markdown), its JSON and its plot: stable and unstable cells in
//! the (H/d, G) plane with the step law of [`crate::sph::timestep::GravityLaw::Depth`] drawn
//! over them.

use super::map_cell::{Cell, CellKind};
use crate::sph::timestep::DtParams;
use crate::verify::plot::e;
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
        "| case | dim | H/d | sweeps | G | steps | G-bound | L2 % | max Δρ % | u/√gH % | inside | \
         ΔE/MgH % | front (bore: /Ritter; run-up: R/R_law) | verdict |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for c in cells {
        let verdict = match (&c.stopped, c.stable) {
            (Some(e), _) => format!("stopped: {}", short(e)),
            (None, true) => "stable".into(),
            (None, false) => "out of bounds".into(),
        };
        md += &format!(
            "| {} | {} | {} | {} | {:.0e} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            match c.kind {
                CellKind::Tank => "tank",
                CellKind::Bore => "bore",
                CellKind::Runup => "run-up",
            },
            c.dim,
            c.depth_layers,
            c.sweeps,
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
    use super::map as m;
    let cells = match from {
        Some(f) => {
            let text = std::fs::read_to_string(f)
                .map_err(|e| format!("cannot read {}: {e}", f.display()))?;
            let mut c: Vec<Cell> = serde_json::from_str(&text)
                .map_err(|e| format!("{}: not a stability map ({e})", f.display()))?;
            // Measure the cells of the map that the stored one lacks (a map grown since).
            let missing: Vec<_> = m::cells()
                .into_iter()
                .filter(|at| !c.iter().any(|x| at.is(x)))
                .collect();
            c.extend(m::measure_cells(&missing));
            m::judge_all(&mut c);
            c
        }
        None => m::measure_cells(&m::cells()),
    };
    write(out, &cells)
}

/// The depth law the map implies: for each depth of its cells, the largest G per count of
/// [`crate::sph::timestep::LAW_SWEEPS`] at which every case at that depth and count is stable
/// together with every smaller G (the one-sweep reference at
/// [`super::map::REFERENCE_G`] stands for every count there); 0 where none is.
/// `sph/timestep.rs`'s `DEPTH_LAW` is this table (below 40 d).
pub fn implied_law(cells: &[Cell]) -> Vec<(usize, Vec<f64>)> {
    use crate::sph::timestep::LAW_SWEEPS;
    let mut depths: Vec<usize> = cells.iter().map(|c| c.depth_layers).collect();
    depths.sort_unstable();
    depths.dedup();
    let mut gs: Vec<f64> = cells.iter().map(|c| c.g).collect();
    gs.sort_by(f64::total_cmp);
    gs.dedup();
    depths
        .into_iter()
        .map(|n| {
            let cols = LAW_SWEEPS
                .iter()
                .map(|&s| {
                    let mut best = 0.0;
                    for &g in &gs {
                        let at: Vec<&Cell> = cells
                            .iter()
                            .filter(|c| {
                                c.depth_layers == n
                                    && c.g == g
                                    && (c.sweeps == s
                                        || (c.sweeps == 1 && g == super::map::REFERENCE_G))
                            })
                            .collect();
                        if at.is_empty() || at.iter().any(|c| !c.stable) {
                            break;
                        }
                        best = g;
                    }
                    best
                })
                .collect();
            (n, cols)
        })
        .collect()
}

fn law_table(cells: &[Cell]) -> String {
    use crate::sph::timestep::LAW_SWEEPS;
    let mut md = String::from("\n| H/d |");
    for s in LAW_SWEEPS {
        md += &format!(" largest G, {s} sweep(s) |");
    }
    md += "\n|---|";
    md += &"---|".repeat(LAW_SWEEPS.len());
    md += "\n";
    for (n, cols) in implied_law(cells) {
        md += &format!("| {n} |");
        for g in cols {
            md += &if g > 0.0 {
                format!(" {g:.0e} |")
            } else {
                " none |".into()
            };
        }
        md += "\n";
    }
    md
}

/// Writes stability_map.md, .json and .png into `out`.
pub fn write(out: &Path, cells: &[Cell]) -> Result<(), Error> {
    std::fs::create_dir_all(out)?;
    std::fs::write(
        out.join("stability_map.md"),
        table(cells) + &law_table(cells),
    )?;
    std::fs::write(
        out.join("stability_map.json"),
        serde_json::to_string_pretty(cells)?,
    )?;
    plot(&out.join("stability_map.png"), cells)
}

/// Stable (filled) and unstable (crosses) cells per dimension and kind, with the depth law.
fn plot(path: &Path, cells: &[Cell]) -> Result<(), Error> {
    crate::verify::plot::register_font()?;
    let root = BitMapBackend::new(path, (900, 640)).into_drawing_area();
    root.fill(&WHITE).map_err(e)?;
    let mut c = ChartBuilder::on(&root)
        .caption(
            "EISPH stability map (1 sweep): depth in particles against G = gΔt²/d",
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
                .filter(|x| x.kind == kind && x.dim == dim && x.stable == stable && x.sweeps == 1)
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
            (n, dt.plan_at(n, 1, true).gravity_number)
        })
        .collect();
    c.draw_series(LineSeries::new(law, BLACK.stroke_width(2)))
        .map_err(e)?
        .label("step law G(n), sweeps added where they pay")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2)));
    crate::verify::plot::legend(&mut c, SeriesLabelPosition::UpperRight)?;
    root.present().map_err(e)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cell(n: usize, sweeps: usize, g: f64, stable: bool) -> Cell {
        Cell {
            depth_layers: n,
            sweeps,
            g,
            stable,
            ..Cell::default()
        }
    }

    #[test]
    fn the_implied_law_stops_at_the_first_unstable_step_of_each_sweep_count() {
        let cells = vec![
            cell(5, 1, 1e-4, true),
            cell(5, 1, 3e-4, true),
            cell(5, 1, 1e-3, false),
            cell(5, 1, 3e-3, true), // stable again above: not taken
            cell(5, 2, 3e-4, true),
            cell(5, 2, 1e-3, true),
            cell(5, 2, 3e-3, true),
            cell(5, 4, 3e-4, false),
            cell(5, 4, 1e-3, true),
        ];
        let law = implied_law(&cells);
        assert_eq!(law, vec![(5, vec![3e-4, 3e-3, 1e-4])]);
    }
}
