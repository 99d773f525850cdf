//! Value parsers of the command line: a value out of its range is refused by clap with the
//! option named, before anything runs.

/// A count that must be at least 1 (threads, ranks, parts): 0 is refused by name.
pub(crate) fn at_least_one() -> clap::builder::RangedU64ValueParser<usize> {
    clap::builder::RangedU64ValueParser::<usize>::new().range(1..)
}

/// A finite number ≥ 0 (minutes between checkpoints): NaN or a negative value is refused.
pub(crate) fn non_negative(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 => Ok(v),
        _ => Err(format!("{s:?}: expected a finite number ≥ 0")),
    }
}

/// A finite ratio ≥ 1 (largest over mean rank load): NaN or a value below 1 is refused.
pub(crate) fn ratio_at_least_one(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 1.0 => Ok(v),
        _ => Err(format!("{s:?}: expected a finite ratio ≥ 1")),
    }
}
