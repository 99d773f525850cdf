//! One row of `runup report` (a case at a scheme, variant and level), the metric each case is
//! ranked by, and the machine the report ran on.

use crate::verify::{Case, CaseReport};
use serde::Serialize;

/// One run of the report.
#[derive(Clone, Debug, Serialize)]
pub struct ReportRow {
    /// Case name.
    pub case: String,
    /// Scheme name.
    pub scheme: String,
    /// Variant label ("default", "ma_eff=0.3", "alpha=¼ limit", …).
    pub variant: String,
    /// Resolution label: L/d for the dam break, d in mm for SPHERIC Test 2.
    pub level: f64,
    /// Directory of this run's case JSON and plot, relative to the report directory.
    pub run_dir: String,
    /// The full case record.
    pub record: CaseReport,
}

/// The error metric a case is ranked by.
pub fn error_metric(case: &str) -> &'static str {
    if case == Case::Spheric2_3d.name() {
        "h24_rms_m"
    } else {
        "front_rms_ko"
    }
}

/// The machine a report ran on: cores, threads and the date.
pub(super) fn machine() -> serde_json::Value {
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
