//! The cells of the stability map (`verify/stability/map.rs`): where each sits in the
//! (case, H/d, sweeps, G) space and what it measured.

use serde::{Deserialize, Serialize};

/// Where a cell sits in the map.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CellAt {
    /// Tank, bore or run-up.
    pub kind: CellKind,
    /// 2 or 3.
    pub dim: usize,
    /// Water depth in particles H/d.
    pub depth: usize,
    /// Jacobi sweeps per step.
    pub sweeps: usize,
    /// Gravity number G = g Δt²/d.
    pub g: f64,
}

impl CellAt {
    /// A cell at one sweep per step (the EISPH default).
    pub fn new(kind: CellKind, dim: usize, depth: usize, g: f64) -> Self {
        Self {
            kind,
            dim,
            depth,
            sweeps: 1,
            g,
        }
    }

    /// The same cell at `sweeps` sweeps per step.
    pub fn sweeps(self, sweeps: usize) -> Self {
        Self { sweeps, ..self }
    }

    /// Whether `c` measured this cell.
    pub fn is(&self, c: &Cell) -> bool {
        c.kind == self.kind
            && c.dim == self.dim
            && c.depth_layers == self.depth
            && c.sweeps == self.sweeps
            && c.g == self.g
    }
}

/// What a cell runs.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
#[serde(rename_all = "kebab-case")]
pub enum CellKind {
    /// Still water in a closed tank, started hydrostatic.
    Tank,
    /// A water block released over a dry flat bed.
    Bore,
    /// Synolakis' solitary wave running up the plane beach (the `runup-synolakis-2d`
    /// verification case at depth/10: 10 particles deep offshore, thinning to none at the
    /// shoreline), G as the cap over its CFL and lag limits.
    Runup,
}

/// One cell of the map and what it measured.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(default)]
pub struct Cell {
    /// Tank or bore.
    pub kind: CellKind,
    /// 2 or 3.
    pub dim: usize,
    /// Water depth in particles H/d.
    pub depth_layers: usize,
    /// Jacobi sweeps of the pressure equation per step (1 in maps written before they had
    /// more).
    pub sweeps: usize,
    /// Gravity number G = g Δt²/d of the run (the cap on Δt for a bore).
    pub g: f64,
    /// Steps taken.
    pub steps: u64,
    /// Share of the steps G bound (the rest: CFL or lag).
    #[serde(deserialize_with = "nan_if_null")]
    pub g_bound: f64,
    /// Mean Δt over the run, s.
    #[serde(deserialize_with = "nan_if_null")]
    pub mean_dt: f64,
    /// Pressure L2 over non-surface fluid / (ρ0 g H), mean over the last 20 % (NaN: no
    /// non-surface fluid).
    #[serde(deserialize_with = "nan_if_null")]
    pub pressure_l2: f64,
    /// Largest |mean interior ρ/ρ0 − 1| over the samples.
    #[serde(deserialize_with = "nan_if_null")]
    pub density_drift: f64,
    /// Largest fluid speed over the second half of the run / √(gH) (tanks).
    #[serde(deserialize_with = "nan_if_null")]
    pub spurious_speed: f64,
    /// Fluid particles inside a solid before the projection (most in one step).
    pub inside: usize,
    /// (E_end − E_0)/(M g H), E = kinetic + potential energy of the fluid.
    #[serde(deserialize_with = "nan_if_null")]
    pub energy_drift: f64,
    /// Bore: distance the front travelled by the end over Ritter's 2 √(gH) t (shallow-water
    /// dam break on a dry frictionless bed); tanks: NaN.
    #[serde(deserialize_with = "nan_if_null")]
    pub front_ratio: f64,
    /// Run-up cells: the maximum run-up over the run-up law's (Synolakis 1987); else NaN.
    #[serde(deserialize_with = "nan_if_null")]
    pub runup_ratio: f64,
    /// The monitor's (or another) error when the run stopped.
    pub stopped: Option<String>,
    /// The verdict under [`STABLE_L2`] and its siblings.
    pub stable: bool,
    /// Wall time, s.
    pub wall_s: f64,
}

/// JSON writes NaN as null; read it back as NaN.
fn nan_if_null<'de, De: serde::Deserializer<'de>>(d: De) -> Result<f64, De::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

impl Default for Cell {
    fn default() -> Self {
        Self {
            kind: CellKind::Tank,
            dim: 2,
            depth_layers: 0,
            sweeps: 1,
            g: f64::NAN,
            steps: 0,
            g_bound: f64::NAN,
            mean_dt: f64::NAN,
            pressure_l2: f64::NAN,
            density_drift: f64::NAN,
            spurious_speed: f64::NAN,
            inside: 0,
            energy_drift: f64::NAN,
            front_ratio: f64::NAN,
            runup_ratio: f64::NAN,
            stopped: None,
            stable: false,
            wall_s: 0.0,
        }
    }
}
