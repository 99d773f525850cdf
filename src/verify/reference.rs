//! Reference series files: whitespace- or comma-separated columns, `#` comments.

use std::path::Path;

/// A two-column reference series (x, y).
pub type RefSeries = Vec<(f64, f64)>;

/// Reads a two-column series; a named error for a missing file or a malformed line. A first
/// line without numbers (a CSV header such as `time,P1`) is skipped.
pub fn load_series(path: &Path) -> Result<RefSeries, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read reference data {}: {e}", path.display()))?;
    let mut out = Vec::new();
    let mut header_allowed = true;
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let first = line.split(|c: char| c == ',' || c.is_whitespace()).next();
        if header_allowed && first.is_some_and(|t| t.parse::<f64>().is_err()) {
            header_allowed = false;
            continue;
        }
        header_allowed = false;
        let cols: Vec<f64> = line
            .split(|c: char| c == ',' || c.is_whitespace())
            .filter(|s| !s.is_empty())
            .map(str::parse)
            .collect::<Result<_, _>>()
            .map_err(|e| format!("{}:{}: expected two numbers: {e}", path.display(), n + 1))?;
        if cols.len() < 2 {
            return Err(format!(
                "{}:{}: expected two numbers",
                path.display(),
                n + 1
            ));
        }
        out.push((cols[0], cols[1]));
    }
    Ok(out)
}
