//! What drives an inflow line: the level η and the velocity u at each row of the buffer
//! (a lane, one lattice row in y), from a constant, one series uniform along the line, or
//! named stations interpolated linearly in y (the outermost station's record beyond it).

use crate::scene::{InflowSpec, InflowVelocity, TimeSeries};
use std::sync::Arc;

/// One record of the line.
#[derive(Clone, Debug)]
struct Record {
    series: Arc<TimeSeries>,
    /// Value column of η.
    eta: usize,
    /// Value column of u, if the record has one.
    u: Option<usize>,
}

/// The level and velocity of every lane of an inflow line.
#[derive(Clone, Debug)]
pub struct Drive {
    /// Still level, m.
    pub(crate) datum: f64,
    /// Constant velocity part, m/s.
    u0: f64,
    pub(crate) rule: InflowVelocity,
    records: Vec<Record>,
    /// Per lane: the two records around it and the weight of the second.
    weights: Vec<(usize, usize, f64)>,
    /// Series time at t = 0, s.
    pub(crate) offset: f64,
    /// Still depth at the plane h, m.
    depth: f64,
    /// Gravity, m/s².
    g: f64,
}

impl Drive {
    /// The drive of `spec` for lanes centred at `ys` (m), over still depth `depth` (m).
    pub fn new(spec: &InflowSpec, ys: &[f64], depth: f64, g: f64) -> Self {
        let records: Vec<Record> = spec
            .records()
            .into_iter()
            .map(|(_, series, eta, u)| Record { series, eta, u })
            .collect();
        let at: Vec<f64> = if spec.stations.is_empty() {
            vec![0.0]
        } else {
            spec.stations.iter().map(|s| s.y).collect()
        };
        let weights = ys.iter().map(|&y| interpolation(&at, y)).collect();
        Self {
            datum: spec.eta,
            u0: spec.u,
            rule: spec.velocity_rule(),
            records,
            weights,
            offset: spec.time_offset,
            depth,
            g,
        }
    }

    /// The line's value of record column `col` at lane `lane`, series time `ts` (s).
    fn blend(&self, lane: usize, ts: f64, col: impl Fn(&Record) -> Option<usize>) -> f64 {
        let (a, b, w) = self.weights[lane];
        let value = |k: usize| {
            let r = &self.records[k];
            col(r).map_or(0.0, |c| r.series.at(c, ts))
        };
        // w = 0 (one station, or beyond the outermost) reads the record exactly.
        if w == 0.0 {
            return value(a);
        }
        (1.0 - w) * value(a) + w * value(b)
    }

    /// η above the still level at lane `lane`, time t (s), m.
    pub fn eta(&self, lane: usize, t: f64) -> f64 {
        if self.records.is_empty() {
            return 0.0;
        }
        self.blend(lane, t + self.offset, |r| Some(r.eta))
    }

    /// Water level at lane `lane`, time t (s), m.
    pub fn level(&self, lane: usize, t: f64) -> f64 {
        self.datum + self.eta(lane, t)
    }

    /// Prescribed velocity along +x at lane `lane`, time t (s), m/s.
    pub fn velocity(&self, lane: usize, t: f64) -> f64 {
        let h = self.depth;
        match self.rule {
            InflowVelocity::Constant => self.u0,
            // (level − datum), not η: the arithmetic of the buffer before it had lanes.
            InflowVelocity::Linear => {
                self.u0 + (self.level(lane, t) - self.datum) * (self.g / h).sqrt()
            }
            InflowVelocity::SimpleWave => {
                let total = (h + self.eta(lane, t)).max(0.0);
                self.u0 + 2.0 * ((self.g * total).sqrt() - (self.g * h).sqrt())
            }
            InflowVelocity::Series => {
                if self.records.is_empty() {
                    return self.u0;
                }
                self.u0 + self.blend(lane, t + self.offset, |r| r.u)
            }
        }
    }
}

/// The two stations around `y` among stations at `at` (increasing) and the weight of the
/// second: linear between them, the outermost's alone beyond it.
pub(crate) fn interpolation(at: &[f64], y: f64) -> (usize, usize, f64) {
    let n = at.len();
    if n == 1 || y <= at[0] {
        return (0, 0, 0.0);
    }
    if y >= at[n - 1] {
        return (n - 1, n - 1, 0.0);
    }
    let k = at.partition_point(|&s| s <= y) - 1;
    (k, k + 1, (y - at[k]) / (at[k + 1] - at[k]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::StationSpec;

    fn spec(stations: &[(f64, &str)]) -> InflowSpec {
        let mut s: InflowSpec = toml::from_str("x = 1.0\neta = 0.5\n").unwrap();
        for (k, (y, text)) in stations.iter().enumerate() {
            s.stations.push(StationSpec {
                name: format!("s{k}"),
                y: *y,
                series: "x".into(),
                eta_column: 1,
                u_column: None,
                loaded: Some(Arc::new(TimeSeries::parse(text, 1).unwrap())),
            });
        }
        s
    }

    #[test]
    fn stations_interpolate_in_y_and_hold_beyond_the_ends() {
        assert_eq!(interpolation(&[0.0, 2.0], -1.0), (0, 0, 0.0));
        assert_eq!(interpolation(&[0.0, 2.0], 0.5), (0, 1, 0.25));
        assert_eq!(interpolation(&[0.0, 2.0], 3.0), (1, 1, 0.0));
        assert_eq!(interpolation(&[0.0, 1.0, 3.0], 2.0), (1, 2, 0.5));
        let s = spec(&[(0.0, "0 0.1\n10 0.1\n"), (2.0, "0 0.3\n10 0.5\n")]);
        let d = Drive::new(&s, &[-0.5, 0.5, 1.5, 2.5], 0.4, 9.81);
        let eta: Vec<f64> = (0..4).map(|j| d.eta(j, 5.0)).collect();
        let want = [0.1, 0.1 + 0.25 * 0.3, 0.1 + 0.75 * 0.3, 0.4];
        for (g, w) in eta.iter().zip(want) {
            assert!((g - w).abs() < 1e-12, "{eta:?} against {want:?}");
        }
        assert!((d.level(0, 5.0) - 0.6).abs() < 1e-12);
    }

    #[test]
    fn the_long_wave_rules_give_a_right_going_wave() {
        let s = spec(&[(0.0, "0 0.2\n10 0.2\n")]);
        let mut d = Drive::new(&s, &[0.0], 0.4, 9.81);
        assert_eq!(d.rule, InflowVelocity::SimpleWave);
        d.rule = InflowVelocity::Linear;
        let lin = d.velocity(0, 1.0);
        assert!((lin - 0.2 * (9.81f64 / 0.4).sqrt()).abs() < 1e-12);
        d.rule = InflowVelocity::SimpleWave;
        let simple = d.velocity(0, 1.0);
        let want = 2.0 * ((9.81f64 * 0.6).sqrt() - (9.81f64 * 0.4).sqrt());
        assert!((simple - want).abs() < 1e-12);
        // For small η both agree (u ≈ η √(g/h)); at η/h = 0.5 the simple wave is 10 % slower.
        assert!(
            simple < lin && simple > 0.85 * lin,
            "{simple} against {lin}"
        );
    }
}
