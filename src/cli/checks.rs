//! The checking subcommands: `verify` (one case against its reference), `report` (error against
//! run time), `stability` (the matrix, or with `--map` the stability map).

use crate::sph::scheme::SchemeKind;
use crate::verify::{run_case, Case, VerifyOptions};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

type Error = Box<dyn std::error::Error + Send + Sync>;

/// `runup stability [--map [--from FILE]]`: exit 1 when a matrix case ends any other way than
/// stable, stopped by name or recovered.
pub(super) fn stability(out: &Path, map: bool, from: Option<&Path>) -> Result<ExitCode, Error> {
    if map {
        crate::verify::stability_map_md::run(out, from)?;
        print!("{}", std::fs::read_to_string(out.join("stability_map.md"))?);
        return Ok(ExitCode::SUCCESS);
    }
    let res = crate::verify::stability::run(out)?;
    print!("{}", std::fs::read_to_string(out.join("stability.md"))?);
    let bad = res.iter().filter(|o| o.outcome == "FAILED").count();
    Ok(if bad == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// `runup verify CASE`: the JSON on stdout (rank 0), exit 1 when a metric misses its tolerance.
pub(super) fn verify(
    case: Case,
    out: &Path,
    res: Option<f64>,
    data: Option<PathBuf>,
    scheme: SchemeKind,
) -> Result<ExitCode, Error> {
    let ranks = super::parallel::world()?;
    let root = ranks.as_ref().is_none_or(|r| r.0.rank() == 0);
    let mut opts = VerifyOptions {
        spacing: res,
        scheme,
        out_dir: Some(out.to_path_buf()).filter(|_| root),
        progress: true,
        ranks,
        ..Default::default()
    };
    if let Some(d) = data {
        opts.data_dir = d;
    }
    let r = run_case(case, &opts)?;
    if !root {
        return Ok(ExitCode::SUCCESS);
    }
    println!("{}", serde_json::to_string_pretty(&r)?);
    if r.pass {
        Ok(ExitCode::SUCCESS)
    } else {
        eprintln!("{}: a metric is outside its tolerance", r.case);
        Ok(ExitCode::from(1))
    }
}

/// `runup report`: levels as L/d ≥ 2, SPHERIC spacings or `none`.
pub(super) fn report(
    out: &Path,
    levels: Vec<f64>,
    schemes: Vec<SchemeKind>,
    no_sweep: bool,
    spheric_res: &[String],
) -> Result<ExitCode, Error> {
    let spheric_spacings = parse_spacings(spheric_res)?;
    if levels.is_empty() || levels.iter().any(|l| l.is_nan() || *l < 2.0) {
        return Err(format!("--levels must be L/d values >= 2, got {levels:?}").into());
    }
    let rows = crate::verify::report::run_report(&crate::verify::report::ReportOptions {
        levels,
        spheric_spacings,
        schemes,
        sweep: !no_sweep,
        out_dir: out.to_path_buf(),
    })?;
    println!(
        "{} runs; report in {}",
        rows.len(),
        out.join("report.md").display()
    );
    Ok(ExitCode::SUCCESS)
}

/// `--spheric-res` values: spacings > 0 m, or the single word `none`.
fn parse_spacings(v: &[String]) -> Result<Vec<f64>, Error> {
    if v.len() == 1 && v[0] == "none" {
        return Ok(Vec::new());
    }
    v.iter()
        .map(|s| match s.trim().parse::<f64>() {
            Ok(d) if d > 0.0 && d.is_finite() => Ok(d),
            _ => Err(format!("--spheric-res expects spacings > 0 m or `none`, got {s:?}").into()),
        })
        .collect()
}
