//! `runup compare REF RUN`: one site run against a reference run of the same site (another
//! step law, spacing or code version): inundated area, and per gauge the largest depth and the
//! arrival time, each against the bound the step-law acceptance states (docs/decisions.md "Step
//! limit by depth"): area within 5 %, h_max within 10 % or one depth quantum (the spacing d,
//! +1 % for compression; whichever is larger), arrival within 2 %.

use std::path::Path;

use crate::Error;

/// Largest relative change of the inundated area.
pub const AREA_TOL: f64 = 0.05;
/// Largest relative change of a gauge's h_max (or one spacing d, whichever is larger).
pub const H_MAX_TOL: f64 = 0.10;
/// Largest relative change of a gauge's arrival time.
pub const ARRIVAL_TOL: f64 = 0.02;

/// One gauge of the comparison.
#[derive(Debug, serde::Serialize)]
pub struct GaugeDiff {
    /// Gauge name.
    pub name: String,
    /// h_max of the reference and of the run, m.
    pub h_max: (f64, f64),
    /// Arrival time (first h ≥ d/2, linear between the two samples around the crossing) of
    /// the reference and of the run, s (NaN: never).
    pub arrival: (f64, f64),
    /// Both within their bounds.
    pub pass: bool,
}

/// The comparison.
#[derive(Debug, serde::Serialize)]
pub struct Comparison {
    /// Inundated area of the reference and of the run, m².
    pub inundated_area: (f64, f64),
    /// Spacing d of the run (the depth quantum), m.
    pub spacing: f64,
    /// Per gauge.
    pub gauges: Vec<GaugeDiff>,
    /// Steps and wall time of the reference and of the run.
    pub steps: (u64, u64),
    /// Wall time of the reference and of the run, s.
    pub wall_s: (f64, f64),
    /// Every bound held.
    pub pass: bool,
}

fn read(path: &Path) -> Result<String, Error> {
    std::fs::read_to_string(path).map_err(|e| format!("cannot read {}: {e}", path.display()).into())
}

fn json(path: &Path) -> Result<serde_json::Value, Error> {
    serde_json::from_str(&read(path)?)
        .map_err(|e| format!("{}: not JSON ({e})", path.display()).into())
}

/// A gauge's name and its (t, h) series.
type Series = (String, Vec<(f64, f64)>);

/// Gauge name → (t, h) series from a run's gauges.csv (an unreadable value reads NaN), in the
/// run's own clock (`t_run`; files before it have `t` only).
pub(super) fn gauge_depths(path: &Path) -> Result<Vec<Series>, Error> {
    gauge_series(path, "t_run")
}

/// [`gauge_depths`] with the time of column `clock` (`t`: the benchmark's clock; the first
/// column where `clock` is not in the file).
pub(super) fn gauge_series(path: &Path, clock: &str) -> Result<Vec<Series>, Error> {
    let text = read(path)?;
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().ok_or("empty gauges.csv")?.split(',').collect();
    let tc = head.iter().position(|h| *h == clock).unwrap_or(0);
    let rows: Vec<Vec<f64>> = lines
        .map(|l| {
            l.split(',')
                .map(|v| v.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    Ok(head
        .iter()
        .enumerate()
        .filter_map(|(k, n)| n.strip_suffix("_h").map(|g| (k, g)))
        .map(|(k, g)| {
            let s = rows
                .iter()
                .map(|r| (r[tc], r.get(k).copied().unwrap_or(f64::NAN)));
            (g.to_string(), s.collect())
        })
        .collect())
}

struct Level {
    area: f64,
    spacing: f64,
    steps: u64,
    wall: f64,
    gauges: Vec<Series>,
}

/// A level folder (`run/` and `maps/` of one spacing, as `make pipeline` writes it).
fn level(dir: &Path) -> Result<Level, Error> {
    let summary = json(&dir.join("maps/summary.json"))?;
    let solve = json(&dir.join("run/solve.json"))?;
    let run = json(&dir.join("run/run.json"))?;
    Ok(Level {
        area: summary["inundated_area"]
            .as_f64()
            .ok_or("summary.json: no inundated_area")?,
        // `--res` when the run was given one, else the hazard cell (the scene's spacing).
        spacing: run["res"]
            .as_f64()
            .or_else(|| summary["cell"].as_f64())
            .ok_or_else(|| {
                format!(
                    "{}: neither run.json `res` nor summary.json `cell`",
                    dir.display()
                )
            })?,
        steps: solve["steps"].as_u64().unwrap_or(0),
        wall: solve["wall_s"].as_f64().unwrap_or(f64::NAN),
        gauges: gauge_depths(&dir.join("run/gauges.csv"))?,
    })
}

/// The first time the series (t, h) reaches `level`, linear between the samples before and at
/// the crossing (the field's depth is continuous; a gauge sampled every 0.5 s would otherwise
/// quantise a 10 s arrival by 5 %); NaN: never.
pub fn crossing(s: &[(f64, f64)], level: f64) -> f64 {
    let Some(k) = s.iter().position(|p| p.1 >= level) else {
        return f64::NAN;
    };
    if k == 0 {
        return s[0].0;
    }
    let ((t0, h0), (t1, h1)) = (s[k - 1], s[k]);
    if !(h0.is_finite() && h1 > h0) {
        return t1;
    }
    t0 + (level - h0) / (h1 - h0) * (t1 - t0)
}

/// Compares run `b` with reference `a` (level folders).
pub fn compare(a: &Path, b: &Path) -> Result<Comparison, Error> {
    let (ra, rb) = (level(a)?, level(b)?);
    let d = rb.spacing;
    let arrival = |s: &[(f64, f64)]| crossing(s, 0.5 * d);
    let h_max = |s: &[(f64, f64)]| s.iter().map(|p| p.1).fold(0.0, f64::max);
    let mut list = Vec::new();
    for (name, sa) in &ra.gauges {
        let sb = &rb
            .gauges
            .iter()
            .find(|g| &g.0 == name)
            .ok_or_else(|| format!("{}: no gauge {name}", b.display()))?
            .1;
        let (ha, hb) = (h_max(sa), h_max(sb));
        let (ta, tb) = (arrival(sa), arrival(sb));
        // One spacing, +1 % for the compression of the particles' volume (a column of two
        // particles reads 2.001 d, not 2 d).
        let h_ok = (hb - ha).abs() <= (H_MAX_TOL * ha).max(1.01 * d);
        let t_ok = (ta.is_nan() && tb.is_nan()) || (tb - ta).abs() <= ARRIVAL_TOL * ta;
        list.push(GaugeDiff {
            name: name.clone(),
            h_max: (ha, hb),
            arrival: (ta, tb),
            pass: h_ok && t_ok,
        });
    }
    let area_ok = (rb.area - ra.area).abs() <= AREA_TOL * ra.area;
    Ok(Comparison {
        inundated_area: (ra.area, rb.area),
        spacing: d,
        pass: area_ok && list.iter().all(|g| g.pass),
        gauges: list,
        steps: (ra.steps, rb.steps),
        wall_s: (ra.wall, rb.wall),
    })
}

/// The CLI: prints the comparison as JSON; exit 1 when a bound is missed.
pub fn run(reference: &Path, run: &Path) -> Result<std::process::ExitCode, Error> {
    let c = compare(reference, run)?;
    println!("{}", serde_json::to_string_pretty(&c)?);
    Ok(if c.pass {
        std::process::ExitCode::SUCCESS
    } else {
        std::process::ExitCode::from(1)
    })
}

#[cfg(test)]
mod tests {
    /// A depth rising 0 → 2 m between 9 and 10 s reaches 0.5 m at 9.25 s; never reached: NaN.
    #[test]
    fn arrival_is_the_interpolated_crossing() {
        let s = [(8.0, 0.0), (9.0, 0.0), (10.0, 2.0), (11.0, 2.0)];
        assert!((super::crossing(&s, 0.5) - 9.25).abs() < 1e-12);
        assert!(super::crossing(&s, 3.0).is_nan());
        assert_eq!(super::crossing(&s[2..], 0.5), 10.0);
    }
}
