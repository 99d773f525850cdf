//! `runup report`: error against run time for the three schemes (docs/numerics.md "Pressure
//! schemes"). The 2-D dam break runs each scheme at several resolutions plus an EISPH sweep over
//! the lag limit (Δt) and α; SPHERIC Test 2 runs each scheme at its own (coarse, 3-D) spacings.
//! Writes `report.json`, `report.md`, one `error_vs_time_<case>.png` per case and, per run, the
//! case JSON and plot under `runs/`.

mod chart;
mod md;
mod row;

use super::{run_case, Case, Error, VerifyOptions};
use crate::sph::scheme::SchemeKind;
use std::path::{Path, PathBuf};

use row::machine;
pub use row::{error_metric, ReportRow};

/// What to run.
#[derive(Clone, Debug)]
pub struct ReportOptions {
    /// Dam-break resolutions as L/d (column widths per spacing). Default 20, 30, 50.
    pub levels: Vec<f64>,
    /// SPHERIC Test 2 spacings, m; empty = case left out. Default 0.06, 0.05, 0.04 (ISPH at
    /// the coarsest only).
    pub spheric_spacings: Vec<f64>,
    /// Schemes. Default all three.
    pub schemes: Vec<SchemeKind>,
    /// Include the EISPH Δt and α sweep at the middle dam-break level.
    pub sweep: bool,
    /// Output directory.
    pub out_dir: PathBuf,
}

/// Whether a row is on its case's Pareto front (no other row of the case is both faster and
/// more accurate).
pub fn pareto(rows: &[ReportRow]) -> Vec<bool> {
    let key = |r: &ReportRow| (r.record.wall_s, r.record.metrics[error_metric(&r.case)]);
    rows.iter()
        .map(|a| {
            let (ta, ea) = key(a);
            !rows.iter().filter(|b| b.case == a.case).any(|b| {
                let (tb, eb) = key(b);
                tb <= ta && eb <= ea && (tb < ta || eb < ea)
            })
        })
        .collect()
}

fn run_one(
    case: Case,
    (scheme, variant): (SchemeKind, &str),
    level: f64,
    patch: impl Fn(&mut VerifyOptions),
    out: &Path,
) -> Result<ReportRow, Error> {
    let spacing = match case {
        Case::Spheric2_3d => level / 1000.0,
        _ => super::cases::KO_L / level,
    };
    let run_dir = format!(
        "runs/{}-{}-{}-{}",
        case.name(),
        scheme.name(),
        variant,
        level
    );
    let mut opts = VerifyOptions {
        spacing: Some(spacing),
        scheme,
        out_dir: Some(out.join(&run_dir)),
        ..Default::default()
    };
    patch(&mut opts);
    tracing::info!(
        case = case.name(),
        scheme = scheme.name(),
        variant,
        level,
        "report run"
    );
    let record = run_case(case, &opts)?;
    Ok(ReportRow {
        case: case.name().into(),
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
    let dam = Case::DambreakKo2d;
    let mut rows = Vec::new();
    for &s in &o.schemes {
        for &l in &o.levels {
            rows.push(run_one(dam, (s, "default"), l, |_| {}, &runs)?);
        }
    }
    if o.sweep && o.schemes.contains(&SchemeKind::Eisph) && !o.levels.is_empty() {
        let mid = o.levels[o.levels.len() / 2];
        for ma in [0.075, 0.3] {
            let v = format!("ma_eff={ma}");
            let patch = |x: &mut VerifyOptions| x.dt_ma_eff = Some(ma);
            rows.push(run_one(dam, (SchemeKind::Eisph, &v), mid, patch, &runs)?);
        }
        for frac in [0.25, 0.5] {
            let v = format!("alpha={frac}limit");
            let patch = |x: &mut VerifyOptions| x.alpha_fraction = Some(frac);
            rows.push(run_one(dam, (SchemeKind::Eisph, &v), mid, patch, &runs)?);
        }
    }
    let coarsest = o.spheric_spacings.iter().copied().fold(f64::NAN, f64::max);
    for &s in &o.schemes {
        for &d in &o.spheric_spacings {
            // ISPH's CG solve makes 3-D runs several times dearer: coarsest spacing only.
            if s == SchemeKind::Isph && d != coarsest {
                continue;
            }
            let mm = (d * 1000.0 * 10.0).round() / 10.0;
            rows.push(run_one(
                Case::Spheric2_3d,
                (s, "default"),
                mm,
                |_| {},
                &runs,
            )?);
        }
    }
    let front = pareto(&rows);
    std::fs::write(
        o.out_dir.join("report.json"),
        serde_json::to_string_pretty(&serde_json::json!({
            "machine": machine(),
            "errors": {
                "dambreak-ko-2d": error_metric("dambreak-ko-2d"),
                "spheric2-3d": error_metric("spheric2-3d"),
            },
            "rows": rows,
            "pareto": front,
        }))?,
    )?;
    std::fs::write(o.out_dir.join("report.md"), md::markdown(&rows, &front))?;
    for case in [dam, Case::Spheric2_3d] {
        let (r, f): (Vec<ReportRow>, Vec<bool>) = rows
            .iter()
            .zip(&front)
            .filter(|(r, _)| r.case == case.name())
            .map(|(r, f)| (r.clone(), *f))
            .unzip();
        if !r.is_empty() {
            let path = o.out_dir.join(format!("error_vs_time_{}.png", case.name()));
            chart::error_vs_time(&path, &r, &f)?;
        }
    }
    Ok(rows)
}
