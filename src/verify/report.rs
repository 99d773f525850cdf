//! `runup report`: error against run time for the three schemes (spec §10 protocol) on the 2-D
//! dam break: each scheme at several resolutions, plus an EISPH sweep over the lag limit
//! (Δt) and α. Writes `report.json`, `report.md`, `error_vs_time.png` and, per run, the case
//! JSON and front plot under `runs/`.

use super::{run_case, Case, CaseReport, Error, VerifyOptions};
use crate::sph::scheme::SchemeKind;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// What to run.
#[derive(Clone, Debug)]
pub struct ReportOptions {
    /// Resolutions as L/d (column widths per spacing). Default 20, 30, 50.
    pub levels: Vec<f64>,
    /// Schemes. Default all three.
    pub schemes: Vec<SchemeKind>,
    /// Include the EISPH Δt and α sweep at the middle level.
    pub sweep: bool,
    /// Output directory.
    pub out_dir: PathBuf,
}

/// One run of the report.
#[derive(Clone, Debug, Serialize)]
pub struct ReportRow {
    /// Scheme name.
    pub scheme: String,
    /// Variant label ("default", "ma_eff=0.3", "alpha=¼ limit", …).
    pub variant: String,
    /// L/d.
    pub level: f64,
    /// Directory of this run's case JSON and plot, relative to the report directory.
    pub run_dir: String,
    /// The full case record.
    pub record: CaseReport,
}

/// Whether a row is on the Pareto front (no other row is both faster and more accurate).
pub fn pareto(rows: &[ReportRow]) -> Vec<bool> {
    let key = |r: &ReportRow| (r.record.wall_s, r.record.metrics["front_rms_ko"]);
    rows.iter()
        .map(|a| {
            let (ta, ea) = key(a);
            !rows.iter().any(|b| {
                let (tb, eb) = key(b);
                tb <= ta && eb <= ea && (tb < ta || eb < ea)
            })
        })
        .collect()
}

fn run_one(
    scheme: SchemeKind,
    variant: &str,
    level: f64,
    patch: impl Fn(&mut VerifyOptions),
    out: &Path,
) -> Result<ReportRow, Error> {
    let run_dir = format!("runs/{}-{}-L{}", scheme.name(), variant, level);
    let mut opts = VerifyOptions {
        spacing: Some(super::cases::KO_L / level),
        scheme,
        out_dir: Some(out.join(&run_dir)),
        ..Default::default()
    };
    patch(&mut opts);
    tracing::info!(scheme = scheme.name(), variant, level, "report run");
    let record = run_case(Case::DambreakKo2d, &opts)?;
    Ok(ReportRow {
        scheme: scheme.name().into(),
        variant: variant.into(),
        level,
        run_dir,
        record,
    })
}

/// Runs everything and writes the report files; returns the rows.
pub fn run_report(o: &ReportOptions) -> Result<Vec<ReportRow>, Error> {
    std::fs::create_dir_all(&o.out_dir)?;
    let runs = o.out_dir.clone();
    let mut rows = Vec::new();
    for &s in &o.schemes {
        for &l in &o.levels {
            rows.push(run_one(s, "default", l, |_| {}, &runs)?);
        }
    }
    if o.sweep && o.schemes.contains(&SchemeKind::Eisph) {
        let mid = o.levels[o.levels.len() / 2];
        for ma in [0.075, 0.3] {
            let v = format!("ma_eff={ma}");
            rows.push(run_one(
                SchemeKind::Eisph,
                &v,
                mid,
                |x| x.dt_ma_eff = Some(ma),
                &runs,
            )?);
        }
        for frac in [0.25, 0.5] {
            let v = format!("alpha={frac}limit");
            rows.push(run_one(
                SchemeKind::Eisph,
                &v,
                mid,
                |x| x.alpha_fraction = Some(frac),
                &runs,
            )?);
        }
    }
    let front = pareto(&rows);
    std::fs::write(
        o.out_dir.join("report.json"),
        serde_json::to_string_pretty(&serde_json::json!({
            "machine": machine(),
            "case": "dambreak-ko-2d",
            "error": "front_rms_ko",
            "rows": rows,
            "pareto": front,
        }))?,
    )?;
    std::fs::write(o.out_dir.join("report.md"), markdown(&rows, &front))?;
    super::report_plot::error_vs_time(&o.out_dir.join("error_vs_time.png"), &rows, &front)?;
    Ok(rows)
}

fn machine() -> serde_json::Value {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    serde_json::json!({
        "cores": cores,
        "threads": rayon::current_num_threads(),
        "date_utc": today(),
    })
}

/// Today's date (UTC) as YYYY-MM-DD, from the system clock (civil-from-days).
fn today() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs()) as i64;
    let z = secs.div_euclid(86_400) + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!("{year:04}-{month:02}-{day:02}")
}

fn markdown(rows: &[ReportRow], front: &[bool]) -> String {
    let m = machine();
    let mut s = format!(
        "# Error against run time: 2-D dam break (Koshizuka & Oka geometry)\n\n\
         Machine: {} cores, {} rayon threads; date {} (UTC). Error: RMS of the surge front \
         Z = x/L against Koshizuka & Oka 1996 for T = t√(2g/L) ≤ 3. Wall time: the time loop.\n\n\
         | scheme | variant | L/d | particles | steps | wall s | front RMS (KO) | largest lead | volume drift (end) | Pareto |\n\
         |---|---|---|---|---|---|---|---|---|---|\n",
        m["cores"], m["threads"], m["date_utc"].as_str().unwrap_or("")
    );
    for (r, p) in rows.iter().zip(front) {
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
            if *p { "yes" } else { "" }
        );
    }
    s += "\nPlots: `error_vs_time.png`; per run, the front against the data in `runs/*/dambreak-ko-2d.png`.\n";
    s
}
