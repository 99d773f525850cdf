//! Time series read from text files (a gauge of an offshore model, a paddle displacement
//! record): columns of numbers separated by blanks, commas or semicolons; header lines before
//! the first row of numbers are skipped (a line that starts with a number is a row, its typos
//! errors); times strictly increasing. Evaluated by linear
//! interpolation, holding the first and last values outside the record.

use std::path::{Path, PathBuf};

/// A sampled series: time (s) and one or more value columns.
#[derive(Clone, Debug, PartialEq)]
pub struct TimeSeries {
    /// Sample times, s, strictly increasing.
    pub t: Vec<f64>,
    /// Value columns (units of the file), each as long as `t`.
    pub cols: Vec<Vec<f64>>,
}

/// A series file that cannot be used, with the file and line named.
#[derive(Debug, thiserror::Error)]
pub enum SeriesError {
    /// The file could not be read.
    #[error("cannot read time series {path}: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// A line is not a row of numbers, or the record is unusable.
    #[error("time series {path}, line {line}: {message}")]
    Bad {
        /// The file.
        path: PathBuf,
        /// 1-based line (0: the file as a whole).
        line: usize,
        /// What is wrong.
        message: String,
    },
}

impl TimeSeries {
    /// Reads a series with at least `min_cols` value columns from `path`.
    pub fn load(path: &Path, min_cols: usize) -> Result<Self, SeriesError> {
        let text = std::fs::read_to_string(path).map_err(|source| SeriesError::Read {
            path: path.into(),
            source,
        })?;
        Self::parse(&text, min_cols).map_err(|(line, message)| SeriesError::Bad {
            path: path.into(),
            line,
            message,
        })
    }

    /// Parses series text; the error is (line, message).
    pub fn parse(text: &str, min_cols: usize) -> Result<Self, (usize, String)> {
        let mut s = TimeSeries {
            t: Vec::new(),
            cols: Vec::new(),
        };
        let mut width = 0;
        for (n, raw) in text.split(['\n', '\r']).enumerate() {
            let line = raw.split('#').next().unwrap_or("").trim();
            if line.is_empty() {
                continue;
            }
            let nums: Result<Vec<f64>, _> = line
                .split([' ', '\t', ',', ';'])
                .filter(|f| !f.is_empty())
                .map(str::parse::<f64>)
                .collect();
            // A header line before the first row is words; a line that starts with a number is
            // a row, and a typo in it (`0 0.1O`) is an error, not a header.
            let starts_numeric = line
                .split([' ', '\t', ',', ';'])
                .find(|f| !f.is_empty())
                .is_some_and(|f| f.parse::<f64>().is_ok());
            let nums = match nums {
                Ok(v) => v,
                Err(_) if s.t.is_empty() && !starts_numeric => continue, // header
                Err(e) => return Err((n + 1, format!("not a row of numbers ({e}): {line:?}"))),
            };
            if s.t.is_empty() {
                width = nums.len();
                if width < 1 + min_cols {
                    return Err((
                        n + 1,
                        format!("{} columns, expected time and {min_cols} value(s)", width),
                    ));
                }
                s.cols = vec![Vec::new(); width - 1];
            } else if nums.len() != width {
                return Err((n + 1, format!("{} columns, expected {width}", nums.len())));
            }
            if let Some(bad) = nums.iter().find(|v| !v.is_finite()) {
                return Err((n + 1, format!("value {bad} is not finite")));
            }
            if s.t.last().is_some_and(|&last| nums[0] <= last) {
                return Err((n + 1, format!("time {} does not increase", nums[0])));
            }
            s.t.push(nums[0]);
            for (c, v) in s.cols.iter_mut().zip(&nums[1..]) {
                c.push(*v);
            }
        }
        if s.t.len() < 2 {
            return Err((0, "fewer than two samples".into()));
        }
        Ok(s)
    }

    /// Column `col` at time `t` (s), linear between samples, held outside the record.
    pub fn at(&self, col: usize, t: f64) -> f64 {
        let v = &self.cols[col];
        let i = self.t.partition_point(|&s| s <= t);
        if i == 0 {
            return v[0];
        }
        if i == self.t.len() {
            return v[v.len() - 1];
        }
        let w = (t - self.t[i - 1]) / (self.t[i] - self.t[i - 1]);
        v[i - 1] + w * (v[i] - v[i - 1])
    }

    /// Number of value columns.
    pub fn width(&self) -> usize {
        self.cols.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_headers_and_interpolates() {
        let s = TimeSeries::parse("time(s) eta(m)\n0.0 0.0\n1.0, 2.0\r\n3.0;4.0\n", 1).unwrap();
        assert_eq!(s.t, vec![0.0, 1.0, 3.0]);
        assert_eq!(s.at(0, 0.5), 1.0);
        assert_eq!(s.at(0, 2.0), 3.0);
        assert_eq!(s.at(0, -1.0), 0.0);
        assert_eq!(s.at(0, 9.0), 4.0);
    }

    #[test]
    fn bad_rows_are_named_by_line() {
        let e = TimeSeries::parse("0 1\n1 2\nx 3\n", 1).unwrap_err();
        assert_eq!(e.0, 3);
        // A typo in the first row is an error too, not a header to skip.
        let e = TimeSeries::parse("time eta\n0 0.1O\n1 0.2\n", 1).unwrap_err();
        assert_eq!(e.0, 2, "{e:?}");
        let e = TimeSeries::parse("0 1\n0 2\n", 1).unwrap_err();
        assert!(e.1.contains("does not increase"), "{e:?}");
        let e = TimeSeries::parse("0 1\n1 2 3\n", 1).unwrap_err();
        assert_eq!(e.0, 2);
        let e = TimeSeries::parse("0\n1\n", 1).unwrap_err();
        assert!(e.1.contains("expected time and 1"), "{e:?}");
        assert!(TimeSeries::parse("0 1\n", 1).is_err());
    }
}
