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

/// A multi-column table with named columns.
#[derive(Clone, Debug)]
pub struct Table {
    /// Column names from the header line.
    pub names: Vec<String>,
    /// Rows, each as long as `names`.
    pub rows: Vec<Vec<f64>>,
}

impl Table {
    /// The series (first column, column `name`); a named error when the column is missing.
    pub fn series(&self, name: &str) -> Result<RefSeries, String> {
        let k = self.names.iter().position(|n| n == name).ok_or_else(|| {
            format!(
                "reference table has no column {name:?} (has {:?})",
                self.names
            )
        })?;
        Ok(self.rows.iter().map(|r| (r[0], r[k])).collect())
    }
}

/// Reads a whitespace-separated table: `#` comments, one header line of names, then rows of
/// as many numbers as there are names.
pub fn load_table(path: &Path) -> Result<Table, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read reference data {}: {e}", path.display()))?;
    let mut names: Option<Vec<String>> = None;
    let mut rows = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let Some(names) = &names else {
            names = Some(line.split_whitespace().map(String::from).collect());
            continue;
        };
        let row: Vec<f64> = line
            .split_whitespace()
            .map(str::parse)
            .collect::<Result<_, _>>()
            .map_err(|e| format!("{}:{}: expected numbers: {e}", path.display(), n + 1))?;
        if row.len() != names.len() {
            return Err(format!(
                "{}:{}: expected {} columns, found {}",
                path.display(),
                n + 1,
                names.len(),
                row.len()
            ));
        }
        rows.push(row);
    }
    let names = names.ok_or_else(|| format!("{}: no header line", path.display()))?;
    Ok(Table { names, rows })
}
