//! The scene's `[friction]` (Manning bed friction, n per region) and `[[source]]` (a volume
//! inflow into a plan circle, as a hydrograph enters a flood model): docs/decisions.md "Bed
//! friction" and "Volume sources".

use super::{field, SceneError};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use std::sync::Arc;

/// Largest Manning n accepted, s/m^(1/3): above the densest floodplain vegetation (Chow 1959,
/// "Open-Channel Hydraulics", ch. 5, the table of n: at most 0.16, heavy timber with the flood
/// stage in the branches).
pub const MAX_MANNING_N: f64 = 0.2;

/// Manning bed friction on the fluid that rests on a solid bed (docs/decisions.md "Bed
/// friction"): τ_b = ρ g n² |U| U / h^(1/3) on each column, U and h the column's depth-averaged
/// velocity and depth.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FrictionSpec {
    /// Manning n outside every region, s/m^(1/3). Default 0.03 (short grass, Chow 1959).
    #[serde(default = "default_n")]
    pub n: f64,
    /// Regions of their own n, first match wins. Default: none.
    #[serde(default)]
    pub region: Vec<FrictionRegion>,
}

fn default_n() -> f64 {
    0.03
}

/// Polygons (any OGR vector layer, reprojected to the terrain raster's CRS) with their n.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FrictionRegion {
    /// The vector file, relative to the scene file's folder.
    pub path: PathBuf,
    /// Layer name. Default: the first layer.
    #[serde(default)]
    pub layer: Option<String>,
    /// Manning n inside the polygons, s/m^(1/3).
    pub n: f64,
    /// The polygons in local coordinates (map − origin), read when the scene's terrain is
    /// loaded.
    #[serde(skip)]
    pub loaded: Option<Arc<geo::MultiPolygon<f64>>>,
}

/// A volume source: water added at `rate` into the plan circle of `radius` around `centre`,
/// on top of what stands there (docs/decisions.md "Volume sources").
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SourceSpec {
    /// Centre (x, y) of the circle, m (local; 2-D: y ignored).
    pub centre: [f64; 2],
    /// Radius of the circle, m (2-D: half the width of the inflow segment).
    pub radius: f64,
    /// Volume rate, m³/s (2-D: m²/s).
    pub rate: f64,
    /// Time the inflow starts, s. Default 0.
    #[serde(default)]
    pub start: f64,
}

impl super::Scene {
    /// Validates `[friction]` and `[[source]]`.
    pub(super) fn validate_bed(&self) -> Result<(), SceneError> {
        let n_ok = |n: f64| n.is_finite() && (0.0..=MAX_MANNING_N).contains(&n);
        if let Some(f) = &self.friction {
            if !n_ok(f.n) {
                return Err(field("friction.n", f.n, "0 ..= 0.2 s/m^(1/3)"));
            }
            for (i, r) in f.region.iter().enumerate() {
                if !n_ok(r.n) {
                    return Err(field(
                        format!("friction.region[{i}].n"),
                        r.n,
                        "0 ..= 0.2 s/m^(1/3)",
                    ));
                }
            }
        }
        let (lo, hi) = (self.tank.lo, self.tank.hi);
        if !self.source.is_empty() && self.inflow.is_some() {
            return Err(field(
                "source",
                "[[source]] beside an [inflow]",
                "one of the two (they number their new particles from the same ids)",
            ));
        }
        for (i, s) in self.source.iter().enumerate() {
            if !(s.rate > 0.0 && s.rate.is_finite()) {
                return Err(field(
                    format!("source[{i}].rate"),
                    s.rate,
                    "a rate > 0 m³/s",
                ));
            }
            if !(s.radius >= self.spacing && s.radius.is_finite()) {
                return Err(field(
                    format!("source[{i}].radius"),
                    s.radius,
                    "a radius of at least one spacing (m)",
                ));
            }
            let axes: &[usize] = if self.dim == 2 { &[0] } else { &[0, 1] };
            for &k in axes {
                let c = s.centre[k];
                if !(c - s.radius >= lo[k] && c + s.radius <= hi[k]) {
                    return Err(field(
                        format!("source[{i}].centre"),
                        s.centre,
                        "a circle inside the tank's plan (m)",
                    ));
                }
            }
            if !(s.start >= 0.0 && s.start < self.end_time) {
                return Err(field(
                    format!("source[{i}].start"),
                    s.start,
                    "0 ≤ start < end_time (s)",
                ));
            }
        }
        Ok(())
    }

    /// Resolves the regions' relative paths against `base`.
    pub(super) fn resolve_bed_paths(&mut self, base: &std::path::Path) {
        if let Some(f) = self.friction.as_mut() {
            for r in &mut f.region {
                r.path = base.join(&r.path);
            }
        }
    }
}
