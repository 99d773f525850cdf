//! The inflow boundary of a scene: a plane across the tank near its −x wall, driven by a
//! constant velocity, one time series uniform along the line, or named stations along the
//! line whose records are interpolated in y (a regional model's boundary series, a basin's
//! offshore gauges). Validated before any compute: levels inside the tank, stations on the
//! line in increasing y, records that cover the run.

use super::series::TimeSeries;
use super::{field, SceneError};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use std::sync::Arc;

/// How the inflow velocity u(t) follows the water level.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum InflowVelocity {
    /// The constant `u`.
    Constant,
    /// Linear long-wave theory for a wave travelling along +x: u + η √(g / h), h the still
    /// depth at the plane.
    Linear,
    /// `u` plus the series' second value column (m/s).
    Series,
    /// The simple (Riemann) wave running along +x over still depth h:
    /// u + 2 (√(g (h + η)) − √(g h)) (Stoker 1957, §10.4: the invariant u − 2c carried from
    /// still water).
    SimpleWave,
}

/// An inflow boundary: a buffer between the tank's −x wall and the plane x, filled on the
/// lattice up to the level `eta` + η(t) and moving with u(t).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct InflowSpec {
    /// Inflow plane, m (at least one spacing from the tank's −x wall; the water starts here).
    pub x: f64,
    /// Still water level in the buffer (z), m.
    pub eta: f64,
    /// Velocity along +x, m/s. Default 0.
    #[serde(default)]
    pub u: f64,
    /// Time series file: time (s), η (m, added to `eta`) and optionally u (m/s). Relative
    /// paths are taken from the scene file's folder. Default: none (constant level).
    #[serde(default)]
    pub series: Option<PathBuf>,
    /// Series time at the simulation's t = 0, s. Default 0.
    #[serde(default)]
    pub time_offset: f64,
    /// How u(t) is set. Default: `series` when the file (or every station) has a velocity
    /// column; η only: `linear` for one `series`, `simple-wave` for stations (measured on the
    /// Seaside record: docs/decisions.md "Inflow along a line"); `constant` without a file.
    #[serde(default)]
    pub velocity: Option<InflowVelocity>,
    /// Beyond the end of its records the line holds their last values; without it a record
    /// that ends before the run does is refused (a record must always start by the run's
    /// start). Default false.
    #[serde(default)]
    pub hold_last: bool,
    /// Stations along the inflow line (`[[inflow.station]]`), instead of `series`: each
    /// row of the buffer takes η (and u) interpolated linearly in y between the two stations
    /// around it, the outermost station's beyond it. Default: none.
    #[serde(default, rename = "station")]
    pub stations: Vec<StationSpec>,
    /// The series, read when the scene is loaded.
    #[serde(skip)]
    pub loaded: Option<Arc<TimeSeries>>,
}

/// A station of an inflow line: a named position and its own record.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StationSpec {
    /// Name (a gauge's), for messages.
    pub name: String,
    /// Position along the line (y), m; stations in increasing y. Default 0 (2-D: the one
    /// station).
    #[serde(default)]
    pub y: f64,
    /// Time series file: time (s) and value columns; relative to the scene file's folder.
    pub series: PathBuf,
    /// Value column of η (m, added to the inflow's `eta`), counted from 1 after the time.
    /// Default 1.
    #[serde(default = "first_column")]
    pub eta_column: usize,
    /// Value column of u (m/s), counted like `eta_column`. Default: none.
    #[serde(default)]
    pub u_column: Option<usize>,
    /// The series, read when the scene is loaded.
    #[serde(skip)]
    pub loaded: Option<Arc<TimeSeries>>,
}

fn first_column() -> usize {
    1
}

impl InflowSpec {
    /// The velocity rule in effect.
    pub fn velocity_rule(&self) -> InflowVelocity {
        if let Some(v) = self.velocity {
            return v;
        }
        if !self.stations.is_empty() {
            return if self.stations.iter().all(|s| s.u_column.is_some()) {
                InflowVelocity::Series
            } else {
                InflowVelocity::SimpleWave
            };
        }
        match &self.loaded {
            Some(s) if s.width() >= 2 => InflowVelocity::Series,
            Some(_) => InflowVelocity::Linear,
            None => InflowVelocity::Constant,
        }
    }

    /// The records that drive the line, each as (name, series, η column, u column)
    /// (0-based value columns): the stations, or the one `series` (η in its first value
    /// column, u in its second when it has one).
    pub fn records(&self) -> Vec<(String, Arc<TimeSeries>, usize, Option<usize>)> {
        if let Some(s) = &self.loaded {
            let u = (s.width() >= 2).then_some(1);
            return vec![("series".into(), s.clone(), 0, u)];
        }
        self.stations
            .iter()
            .filter_map(|st| {
                let s = st.loaded.clone()?;
                Some((
                    st.name.clone(),
                    s,
                    st.eta_column - 1,
                    st.u_column.map(|c| c - 1),
                ))
            })
            .collect()
    }
}

impl super::Scene {
    /// Validates the `[inflow]` section.
    pub(super) fn validate_inflow(&self) -> Result<(), SceneError> {
        let (lo, hi) = (self.tank.lo, self.tank.hi);
        let Some(f) = &self.inflow else {
            return Ok(());
        };
        if !(f.x >= lo[0] + self.spacing && f.x < hi[0]) {
            return Err(field(
                "inflow.x",
                f.x,
                "a plane ≥ one spacing inside the tank (m)",
            ));
        }
        if !(f.eta > lo[2] && f.eta <= hi[2]) {
            return Err(field("inflow.eta", f.eta, "a level inside the tank (m)"));
        }
        if !f.u.is_finite() {
            return Err(field("inflow.u", f.u, "a finite velocity (m/s)"));
        }
        if !f.time_offset.is_finite() {
            return Err(field("inflow.time_offset", f.time_offset, "a time (s)"));
        }
        self.validate_stations(f)?;
        let series_rule = f.velocity == Some(InflowVelocity::Series);
        for (name, ts, eta, u) in f.records() {
            let what = |k: usize| match &f.series {
                Some(p) => format!("{}", p.display()),
                None => format!("station {name} ({})", f.stations[k].series.display()),
            };
            let k = f.stations.iter().position(|s| s.name == name).unwrap_or(0);
            let width = ts.width();
            if eta >= width || u.is_some_and(|c| c >= width) {
                let col = if eta >= width { eta } else { u.unwrap_or(0) };
                return Err(field(
                    format!("inflow.station[{k}]"),
                    format!("column {} of {}", col + 1, what(k)),
                    &format!("a value column 1 ..= {width} of the file"),
                ));
            }
            if series_rule && u.is_none() {
                return Err(field(
                    "inflow.velocity",
                    "series",
                    &format!("a velocity column in {} (time, η, u)", what(k)),
                ));
            }
            // The record must cover the run: a level held past its end is no forcing.
            let (t0, t1) = (f.time_offset, f.time_offset + self.end_time);
            let (first, last) = (ts.t[0], ts.t[ts.t.len() - 1]);
            let slack = 1e-9 * (1.0 + t1.abs());
            if first > t0 + slack || (last < t1 - slack && !f.hold_last) {
                return Err(field(
                    "inflow.time_offset",
                    format!("{}: record {first} .. {last} s", what(k)),
                    &format!(
                        "a record covering the run, series time {t0} .. {t1} s \
                         (time_offset .. time_offset + end_time; `hold_last = true` holds \
                         its last value past its end)"
                    ),
                ));
            }
            // The level the buffer is refilled to must stay inside the tank, the velocity
            // a flow's (|u| ≤ 50 m/s, faster than any tsunami inflow).
            let depth = hi[2] - lo[2];
            for (j, &t) in ts.t.iter().enumerate() {
                let level = f.eta + ts.cols[eta][j];
                if !(level <= hi[2] && level >= lo[2] - depth) {
                    return Err(field(
                        "inflow.series",
                        format!("{}: η = {:e} m at t = {t} s", what(k), ts.cols[eta][j]),
                        &format!(
                            "eta + η within the tank's heights {} .. {} m",
                            lo[2] - depth,
                            hi[2]
                        ),
                    ));
                }
                if let Some(u) = u.map(|c| ts.cols[c][j]) {
                    if u.is_nan() || u.abs() > 50.0 {
                        return Err(field(
                            "inflow.series",
                            format!("{}: u = {u:e} m/s at t = {t} s", what(k)),
                            "|u| ≤ 50 m/s",
                        ));
                    }
                }
            }
        }
        if self.water.iter().any(|w| w.lo[0] < f.x - 1e-9) {
            return Err(field(
                "water",
                "a block behind inflow.x",
                "water at x ≥ inflow.x",
            ));
        }
        Ok(())
    }

    /// The stations: with no `series` beside them, on the line, in increasing y, named once.
    fn validate_stations(&self, f: &InflowSpec) -> Result<(), SceneError> {
        if f.stations.is_empty() {
            return Ok(());
        }
        if f.series.is_some() {
            return Err(field(
                "inflow.series",
                "a series beside [[inflow.station]]",
                "either one series along the whole line or stations",
            ));
        }
        if self.dim == 2 && f.stations.len() > 1 {
            return Err(field(
                "inflow.station",
                format!("{} stations in 2-D", f.stations.len()),
                "one station: a 2-D line is a point",
            ));
        }
        let (ylo, yhi) = (self.tank.lo[1], self.tank.hi[1]);
        for (k, s) in f.stations.iter().enumerate() {
            let at = |what: &str| format!("inflow.station[{k}].{what}");
            if s.name.trim().is_empty() || f.stations[..k].iter().any(|o| o.name == s.name) {
                return Err(field(at("name"), &s.name, "a name of its own, not empty"));
            }
            if self.dim == 3 && !(s.y >= ylo && s.y <= yhi) {
                return Err(field(
                    at("y"),
                    s.y,
                    &format!("a position on the inflow line, {ylo} ..= {yhi} m (the tank's y)"),
                ));
            }
            if k > 0
                && self.dim == 3
                && s.y.partial_cmp(&f.stations[k - 1].y) != Some(std::cmp::Ordering::Greater)
            {
                let why = if s.y == f.stations[k - 1].y {
                    "a y of its own (two stations at one position overlap)"
                } else {
                    "stations listed in increasing y"
                };
                return Err(field(
                    at("y"),
                    s.y,
                    &format!(
                        "{why}; station {} is at {} m",
                        f.stations[k - 1].name,
                        f.stations[k - 1].y
                    ),
                ));
            }
            if s.eta_column == 0 || s.u_column == Some(0) {
                return Err(field(
                    at("eta_column"),
                    s.eta_column,
                    "a value column ≥ 1 (1: the first after the time)",
                ));
            }
        }
        Ok(())
    }

    /// Resolves the inflow's series paths against `base` and reads them.
    pub(super) fn load_inflow_series(&mut self, base: &std::path::Path) -> Result<(), SceneError> {
        let Some(f) = self.inflow.as_mut() else {
            return Ok(());
        };
        if let Some(p) = f.series.as_mut() {
            *p = base.join(&*p);
            f.loaded = Some(Arc::new(TimeSeries::load(p, 1)?));
        }
        for s in &mut f.stations {
            s.series = base.join(&s.series);
            s.loaded = Some(Arc::new(TimeSeries::load(&s.series, 1)?));
        }
        Ok(())
    }
}
