//! `report.md`: one table per case, the numbers taken from the run records.

use super::row::{machine, ReportRow};

fn mark(p: bool) -> &'static str {
    if p {
        "yes"
    } else {
        ""
    }
}

/// The whole report as Markdown.
pub fn markdown(rows: &[ReportRow], front: &[bool]) -> String {
    let m = machine();
    let mut s = format!(
        "# Error against run time\n\n\
         Machine: {} cores, {} rayon threads; date {} (UTC). Wall time: the time loop of each \
         run. Pareto: no other run of the same case is both faster and more accurate.\n",
        m["cores"],
        m["threads"],
        m["date_utc"].as_str().unwrap_or("")
    );
    let dam: Vec<(&ReportRow, bool)> = rows
        .iter()
        .zip(front.iter().copied())
        .filter(|(r, _)| r.case == "dambreak-ko-2d")
        .collect();
    if !dam.is_empty() {
        s += "\n## 2-D dam break (Koshizuka & Oka geometry)\n\n\
              Error: RMS of the surge front Z = x/L against Koshizuka & Oka 1996 for \
              T = t√(2g/L) ≤ 3.\n\n\
              | scheme | variant | L/d | particles | steps | wall s | front RMS (KO) | largest lead | volume drift (end) | Pareto |\n\
              |---|---|---|---|---|---|---|---|---|---|\n";
        for (r, p) in dam {
            let x = &r.record;
            s += &format!(
                "| {} | {} | {} | {} | {} | {:.2} | {:.3} | {:.1} % | {:.2} % | {} |\n",
                r.scheme,
                r.variant,
                r.level,
                x.particles,
                x.steps,
                x.wall_s,
                x.metrics["front_rms_ko"],
                100.0 * x.metrics["front_max_lead_ko"],
                100.0 * x.metrics["volume_drift_end"],
                mark(p)
            );
        }
        s += "\nPlots: `error_vs_time_dambreak-ko-2d.png`; per run, the front against the data \
              in `runs/dambreak-ko-2d-*/dambreak-ko-2d.png`.\n";
    }
    let sp: Vec<(&ReportRow, bool)> = rows
        .iter()
        .zip(front.iter().copied())
        .filter(|(r, _)| r.case == "spheric2-3d")
        .collect();
    if !sp.is_empty() {
        s += "\n## SPHERIC Test 2 (3-D dam break on a box, Kleefsman et al. 2005), to 2 s\n\n\
              Error (ranked): mean of the H2 (x = 0.992 m) and H4 (reservoir) height RMS \
              against the record. P1 peak: largest sample of the 10 ms moving average of \
              both series; arrival: first time P1 ≥ 1 kPa (record: 0.394 s). ISPH runs at the \
              coarsest spacing only (its CG solve makes 3-D runs several times dearer).\n\n\
              | scheme | d mm | particles | steps | wall s | P1 peak kPa (rec.) | P1 peak error | P1 arrival error s | H2 RMS m | H4 RMS m | Pareto |\n\
              |---|---|---|---|---|---|---|---|---|---|---|\n";
        for (r, p) in sp {
            let x = &r.record.metrics;
            s += &format!(
                "| {} | {} | {} | {} | {:.1} | {:.2} ({:.2}) | {:.0} % | {:.3} | {:.3} | {:.3} | {} |\n",
                r.scheme,
                r.level,
                r.record.particles,
                r.record.steps,
                r.record.wall_s,
                x["p1_peak_filtered_pa"] / 1000.0,
                x["p1_peak_filtered_data_pa"] / 1000.0,
                100.0 * x["p1_peak_filtered_rel_error"],
                x["p1_arrival_error_s"],
                x["h2_rms_m"],
                x["h4_rms_m"],
                mark(p)
            );
        }
        s += "\nPlots: `error_vs_time_spheric2-3d.png`; per run, P1, P3, H2 and H4 against the \
              record in `runs/spheric2-3d-*/spheric2-3d.png`.\n";
    }
    s
}
