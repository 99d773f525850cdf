//! The forcing and shore parts of a lab scene (the inflow's in [`super::inflow`]): wavemaker, damping zones, a plane beach, an initial solitary wave and a terrain
//! raster as the tank floor.

use super::series::TimeSeries;
use super::{field, BoxSpec, SceneError};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use std::sync::Arc;

/// What a wavemaker generates.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum WaveKind {
    /// A solitary wave by Goring's paddle motion (needs `height` and `depth`).
    Solitary,
    /// The paddle displacement X(t) from the `series` file (time s, X m).
    Series,
}

/// A piston wavemaker: a solid paddle (built like an obstacle) pushed along +x.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct WavemakerSpec {
    /// The paddle at rest, m (a box inside the tank; the water starts at its +x face).
    pub paddle: BoxSpec,
    /// The wave.
    pub wave: WaveKind,
    /// Target wave height H, m (solitary). Default 0.
    #[serde(default)]
    pub height: f64,
    /// Still-water depth in front of the paddle d, m (solitary). Default 0.
    #[serde(default)]
    pub depth: f64,
    /// Displacement file for `wave = "series"`: time (s), X (m). Default: none.
    #[serde(default)]
    pub series: Option<PathBuf>,
    /// The displacement series, read when the scene is loaded.
    #[serde(skip)]
    pub loaded: Option<Arc<TimeSeries>>,
}

/// Direction in which a damping zone's strength grows.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
pub enum Toward {
    /// Towards +x.
    #[serde(rename = "+x")]
    PlusX,
    /// Towards −x.
    #[serde(rename = "-x")]
    MinusX,
}

/// A damping (sponge) zone: fluid velocity inside the box relaxes towards zero at the rate
/// σ(s) = rate · s², s ∈ [0, 1] the position across the box in the direction `toward`.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SpongeSpec {
    /// The zone, m.
    pub zone: BoxSpec,
    /// Direction of growing damping. Default "+x".
    #[serde(default = "plus_x")]
    pub toward: Toward,
    /// Peak relaxation rate at the far face, 1/s. Default 10 √(g / L), L the zone's length
    /// (a 1 m zone on 0.1 m of water keeps 30 % of a solitary wave's energy where a wall
    /// keeps 100 %: `tests/forcing.rs`).
    #[serde(default)]
    pub rate: Option<f64>,
}

fn plus_x() -> Toward {
    Toward::PlusX
}

/// A plane beach: solid below the plane through (toe, tank floor) rising towards +x with
/// slope 1 : cot, up to the tank's +x wall; wall and dummy particles lie on the slope.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SlopeSpec {
    /// x of the toe on the tank floor, m.
    pub toe: f64,
    /// cot β, horizontal run per unit rise (19.85 for Synolakis' beach).
    pub cot: f64,
}

/// An initial solitary wave on the water blocks (first order, Boussinesq): surface
/// η = H sech²(γ (x − crest) / depth), γ = √(3H / 4 depth), u = η √(g / depth) along +x,
/// w from continuity, hydrostatic pressure under the displaced surface.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct InitialWave {
    /// Wave height H, m.
    pub height: f64,
    /// Still depth, m.
    pub depth: f64,
    /// Crest position x, m.
    pub crest: f64,
}

impl super::Scene {
    /// Validates the forcing and shore sections.
    pub(super) fn validate_forcing(&self) -> Result<(), SceneError> {
        let (lo, hi) = (self.tank.lo, self.tank.hi);
        self.validate_inflow()?;
        for (i, s) in self.sponge.iter().enumerate() {
            if s.rate.is_some_and(|r| !(r > 0.0 && r.is_finite())) {
                return Err(field(
                    format!("sponge[{i}].rate"),
                    s.rate,
                    "a rate > 0 (1/s)",
                ));
            }
            if s.zone.hi[0].partial_cmp(&s.zone.lo[0]) != Some(std::cmp::Ordering::Greater) {
                return Err(field(format!("sponge[{i}].zone"), s.zone, "hi.x > lo.x"));
            }
        }
        for (i, s) in self.slope.iter().enumerate() {
            if !(s.cot > 0.0 && s.cot.is_finite()) {
                return Err(field(format!("slope[{i}].cot"), s.cot, "cot β > 0"));
            }
            if !(s.toe >= lo[0] && s.toe < hi[0]) {
                return Err(field(
                    format!("slope[{i}].toe"),
                    s.toe,
                    "a toe inside the tank (m)",
                ));
            }
        }
        if let Some(w) = &self.initial_wave {
            if !(w.depth > 0.0 && w.height > 0.0 && w.height <= 0.6 * w.depth) {
                return Err(field(
                    "initial_wave.height",
                    w.height,
                    "0 < H ≤ 0.6 depth, depth > 0 (m)",
                ));
            }
            if !w.crest.is_finite() {
                return Err(field("initial_wave.crest", w.crest, "a position (m)"));
            }
        }
        if let Some(w) = &self.wavemaker {
            match w.wave {
                // Solitary waves break at H/d ≈ 0.78; Goring's paddle is first-order in H/d.
                WaveKind::Solitary => {
                    if !(w.depth > 0.0 && w.depth.is_finite()) {
                        return Err(field("wavemaker.depth", w.depth, "a depth > 0 m"));
                    }
                    if !(w.height > 0.0 && w.height <= 0.6 * w.depth) {
                        return Err(field("wavemaker.height", w.height, "0 < H ≤ 0.6 depth (m)"));
                    }
                }
                WaveKind::Series if w.series.is_none() => {
                    return Err(field("wavemaker.series", "none", "a displacement file"));
                }
                WaveKind::Series => {
                    let len = hi[0] - lo[0];
                    let ts = w.loaded.as_ref();
                    if let Some(x) =
                        ts.and_then(|t| t.cols[0].iter().find(|x| x.is_nan() || x.abs() > len))
                    {
                        return Err(field(
                            "wavemaker.series",
                            format!("displacement X = {x} m"),
                            &format!("|X| ≤ the tank's length {len} m"),
                        ));
                    }
                }
            }
        }
        // A 2-D scene's terrain is the raster's profile along its one row of columns; a
        // footprint has no meaning there.
        if self.dim != 3 && self.terrain.as_ref().is_some_and(|t| t.buildings.is_some()) {
            return Err(field(
                "terrain.buildings",
                self.dim,
                "a 3-D scene (dim = 3) for building footprints",
            ));
        }
        Ok(())
    }

    /// Resolves the relative paths of series files against `base` and reads them.
    pub(super) fn load_series(&mut self, base: &std::path::Path) -> Result<(), SceneError> {
        self.load_inflow_series(base)?;
        if let Some(w) = self.wavemaker.as_mut() {
            if let Some(p) = w.series.as_mut() {
                *p = base.join(&*p);
                w.loaded = Some(Arc::new(TimeSeries::load(p, 1)?));
            }
        }
        if let Some(t) = self.terrain.as_mut() {
            t.raster = base.join(&t.raster);
            if let Some(b) = t.buildings.as_mut() {
                b.path = base.join(&b.path);
            }
        }
        if let Some(g) = self.hazard.gauges.as_mut() {
            *g = base.join(&*g);
        }
        self.resolve_bed_paths(base);
        Ok(())
    }
}
