//! summary.json of a run's hazard fields: inundated area, maxima and where they occur, and
//! per-building maxima over the cells around each footprint.

use super::Accumulators;
use serde::Serialize;

/// A building footprint: one outer ring (local m, closed or not) and a name.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct Footprint {
    /// Name or index of the building.
    pub name: String,
    /// Outer ring (x, y), m (local).
    pub ring: Vec<[f64; 2]>,
}

impl Footprint {
    /// The footprint moved by `by` (m): local ↔ map coordinates.
    pub fn shifted(&self, by: [f64; 2]) -> Self {
        Self {
            name: self.name.clone(),
            ring: self
                .ring
                .iter()
                .map(|p| [p[0] + by[0], p[1] + by[1]])
                .collect(),
        }
    }
}

/// A maximum and where it is.
#[derive(Clone, Debug, Serialize)]
pub struct Peak {
    /// The value (unit of the field).
    pub value: f64,
    /// Cell centre (x, y) in the maps' CRS, m.
    pub at: [f64; 2],
}

/// Maxima next to one building (cells within 1.5 cells of its footprint, outside it).
#[derive(Clone, Debug, Serialize)]
pub struct BuildingMaxima {
    /// Building name.
    pub name: String,
    /// Maximum flow depth, m.
    pub h: f64,
    /// Maximum speed, m/s.
    pub s: f64,
    /// Maximum momentum flux, m³/s².
    pub hss: f64,
    /// Earliest arrival, s (null: never reached).
    pub arrival_time: Option<f64>,
}

/// How many particles span the flow depth: the maximum depth h over the cells that were wet,
/// in particle spacings d.
#[derive(Clone, Debug, Serialize)]
pub struct DepthInParticles {
    /// Particle spacing d, m.
    pub spacing: f64,
    /// Median of h / d over the wet cells.
    pub p50: f64,
    /// 90th percentile of h / d.
    pub p90: f64,
    /// Largest h / d.
    pub max: f64,
    /// Share of the wet cells where h < 3 d (fewer than the 3 particles across the depth that
    /// SPH needs to resolve a flow).
    pub below_3: f64,
    /// Cells per bin of h / d: bin k holds 0.1 k ≤ h / d < 0.1 (k + 1); the last, h ≥ 10 d
    /// (a quantised depth shows as spikes at whole multiples).
    pub histogram: Vec<usize>,
}

/// The run's summary.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    /// Particles across the flow depth (null: never wet).
    pub depth_in_particles: Option<DepthInParticles>,
    /// Area that was dry at the start and wet later, m² (m in 2-D: a length).
    pub inundated_area: f64,
    /// Cells of that area.
    pub inundated_cells: usize,
    /// Maximum depth over the initially dry cells, m.
    pub h_max_onshore: Option<Peak>,
    /// Maximum depth anywhere, m.
    pub h_max: Option<Peak>,
    /// Maximum speed, m/s.
    pub s_max: Option<Peak>,
    /// Maximum momentum flux, m³/s².
    pub hss_max: Option<Peak>,
    /// Earliest arrival on initially dry cells, s.
    pub first_arrival_onshore: Option<f64>,
    /// Per-building maxima.
    pub buildings: Vec<BuildingMaxima>,
    /// Raster cell, m.
    pub cell: f64,
    /// Accumulator updates over the run.
    pub updates: u64,
}

fn peak(a: &Accumulators, f: &[f64], keep: impl Fn(usize) -> bool, off: [f64; 2]) -> Option<Peak> {
    let k = (0..f.len())
        .filter(|&k| keep(k) && f[k] > 0.0)
        .max_by(|&i, &j| f[i].total_cmp(&f[j]))?;
    let c = a.grid.centre(k);
    Some(Peak {
        value: f[k],
        at: [c[0] + off[0], c[1] + off[1]],
    })
}

/// The maximum depth of the wet cells in particle spacings.
fn depth_in_particles(a: &Accumulators, dim: usize) -> Option<DepthInParticles> {
    let d = a.spacing(dim);
    let mut n: Vec<f64> = a.h.iter().filter(|&&h| h > 0.0).map(|h| h / d).collect();
    if n.is_empty() || d.is_nan() || d <= 0.0 {
        return None;
    }
    n.sort_by(f64::total_cmp);
    let q = |p: f64| n[((n.len() - 1) as f64 * p).round() as usize];
    let mut histogram = vec![0usize; 101];
    for v in &n {
        histogram[((v * 10.0 + 1e-9).floor() as usize).min(100)] += 1;
    }
    Some(DepthInParticles {
        spacing: d,
        p50: q(0.5),
        p90: q(0.9),
        max: n[n.len() - 1],
        below_3: n.iter().filter(|&&v| v < 3.0).count() as f64 / n.len() as f64,
        histogram,
    })
}

/// True when p is inside the ring (even-odd rule).
pub fn inside(ring: &[[f64; 2]], p: [f64; 2]) -> bool {
    let mut c = false;
    let n = ring.len();
    for i in 0..n {
        let (a, b) = (ring[i], ring[(i + n - 1) % n]);
        if (a[1] > p[1]) != (b[1] > p[1])
            && p[0] < (b[0] - a[0]) * (p[1] - a[1]) / (b[1] - a[1]) + a[0]
        {
            c = !c;
        }
    }
    c
}

/// Distance from p to the ring's edges, m.
pub fn distance(ring: &[[f64; 2]], p: [f64; 2]) -> f64 {
    let n = ring.len();
    (0..n)
        .map(|i| {
            let (a, b) = (ring[i], ring[(i + 1) % n]);
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            let l2 = dx * dx + dy * dy;
            let t = if l2 > 0.0 {
                (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            ((p[0] - a[0] - t * dx).powi(2) + (p[1] - a[1] - t * dy).powi(2)).sqrt()
        })
        .fold(f64::INFINITY, f64::min)
}

/// The summary of `a`; `offset` turns local into map coordinates, `dim` 2 gives lengths.
pub fn summarize(
    a: &Accumulators,
    buildings: &[Footprint],
    offset: [f64; 2],
    dim: usize,
) -> Summary {
    let dry0 = |k: usize| a.h0.get(k).is_none_or(|&h| h == 0.0);
    let wet_later = |k: usize| dry0(k) && a.h[k] > 0.0;
    let n_inund = (0..a.grid.len()).filter(|&k| wet_later(k)).count();
    let area = a.grid.cell.powi(dim as i32 - 1) * n_inund as f64;
    let first = (0..a.grid.len())
        .filter(|&k| dry0(k))
        .map(|k| a.arrival_time[k])
        .filter(|t| t.is_finite())
        .fold(None, |m: Option<f64>, t| Some(m.map_or(t, |m| m.min(t))));
    let reach = 1.5 * a.grid.cell;
    let per_building = buildings
        .iter()
        .map(|b| {
            let mut m = BuildingMaxima {
                name: b.name.clone(),
                h: 0.0,
                s: 0.0,
                hss: 0.0,
                arrival_time: None,
            };
            for k in 0..a.grid.len() {
                let c = a.grid.centre(k);
                if inside(&b.ring, c) || distance(&b.ring, c) > reach {
                    continue;
                }
                m.h = m.h.max(a.h[k]);
                m.s = m.s.max(a.s[k]);
                m.hss = m.hss.max(a.hss[k]);
                let t = a.arrival_time[k];
                if t.is_finite() {
                    m.arrival_time = Some(m.arrival_time.map_or(t, |x| x.min(t)));
                }
            }
            m
        })
        .collect();
    Summary {
        depth_in_particles: depth_in_particles(a, dim),
        inundated_area: area,
        inundated_cells: n_inund,
        h_max_onshore: peak(a, &a.h, dry0, offset),
        h_max: peak(a, &a.h, |_| true, offset),
        s_max: peak(a, &a.s, |_| true, offset),
        hss_max: peak(a, &a.hss, |_| true, offset),
        first_arrival_onshore: first,
        buildings: per_building,
        cell: a.grid.cell,
        updates: a.updates,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rings_contain_and_measure() {
        let sq = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]];
        assert!(inside(&sq, [1.0, 1.0]));
        assert!(!inside(&sq, [2.5, 1.0]));
        assert!((distance(&sq, [3.0, 1.0]) - 1.0).abs() < 1e-12);
        assert!((distance(&sq, [1.0, 1.5]) - 0.5).abs() < 1e-12);
    }
}
