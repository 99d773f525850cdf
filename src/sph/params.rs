//! Scheme parameters with units and defaults, and the α limit of docs/numerics.md "Source term and
//! α".

use super::kernel::{Kernel, KernelKind};
use super::lattice::{lattice_stats, LatticeStats};
use serde::{Deserialize, Serialize};

pub use super::options::{IsphParams, ShiftingLaw, ShiftingParams, WcsphParams};
pub use super::timestep::DtParams;

/// What to do when α exceeds the stability limit for the water depth (docs/numerics.md "Source term
/// and α").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum AlphaPolicy {
    /// Refuse to start with a named error. The default.
    #[default]
    Refuse,
    /// Start anyway and log a warning naming α, the limit and the depth.
    Warn,
}

/// Free-surface pressure condition of the EISPH sweep (docs/numerics.md "Free surface, walls,
/// non-penetration").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum FreeSurface {
    /// P = 0 on surface particles, and the missing (air) part of the support of every other
    /// particle with ρ_i < 0.99 ρ0 counts as neighbours at −P_i: D_i + 2 (D_lattice − D_i)⁺ in the
    /// sweep's denominator, so P falls to 0 half a spacing above the last row. The default: a still
    /// tank stays below 0.5 % of √(gH) over 3 s where `zero` reaches 4.7 % by 1 s and 18 % by 3 s.
    #[default]
    Mirror,
    /// P = 0 on surface particles only (the textbook condition).
    Zero,
}

/// Turbulence closure added to the molecular viscosity.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum EddyViscosity {
    /// Molecular viscosity only.
    None,
    /// Smagorinsky sub-particle-scale eddy viscosity ν_t = (C_s d)² |S| (Gotoh et al. 2001;
    /// Asai et al. 2012 use an eddy viscosity in their dam breaks). The default.
    #[default]
    Smagorinsky,
}

/// Parameters of the EISPH scheme. Every field has its unit and default.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SchemeParams {
    /// Pressure scheme. Default: EISPH.
    pub method: super::options::SchemeKind,
    /// ISPH (reference scheme) settings.
    pub isph: IsphParams,
    /// WCSPH (reference scheme) settings.
    pub wcsph: WcsphParams,
    /// Kernel function. Default: cubic B-spline in 2-D, Wendland C2 in 3-D (in 3-D the cubic
    /// spline at h = 1.2 d let a 20-deep tank develop spurious convection of 0.1 √(gH)).
    pub kernel: Option<KernelKind>,
    /// Smoothing length over particle spacing h/d, dimensionless. Default 1.2 for the cubic
    /// spline (support 2.4 d), 1.5 for Wendland C2 (support 3 d).
    pub h_over_d: Option<f64>,
    /// Rest density ρ0, kg/m³. Default 1000.
    pub rho0: f64,
    /// Kinematic viscosity ν, m²/s. Default 1e-6 (water).
    pub viscosity: f64,
    /// Turbulence closure. Default: Smagorinsky.
    pub eddy_viscosity: EddyViscosity,
    /// Smagorinsky constant C_s, dimensionless. Default 0.12.
    pub smagorinsky_cs: f64,
    /// Gravity magnitude g, m/s², acting along −z. Default 9.81.
    pub gravity: f64,
    /// Gravity's component along +x, m/s²: a flat floor then stands for a bed falling
    /// towards +x at the slope S = gravity_x / gravity (the inclined channel's frame, S ≪ 1).
    /// Default 0.
    pub gravity_x: f64,
    /// Laplacian regulariser η/h, dimensionless. Default 0.1.
    pub eta_over_h: f64,
    /// Free-surface threshold β on ρ_i/ρ0: below it a particle is a surface particle with
    /// P = 0, dimensionless. Default: 0.7 for EISPH with the mirror free surface (the mirror
    /// term already takes P to 0 above the last row; at 0.95 it would never act), 0.95
    /// otherwise (docs/numerics.md "Free surface, walls, non-penetration").
    pub beta: Option<f64>,
    /// How the EISPH sweep imposes P = 0 at the free surface. Default: mirror.
    pub free_surface: FreeSurface,
    /// Gain g of the mirror free surface: D_i + g (D_lattice − D_i)⁺ in the sweep,
    /// dimensionless. Default: none = 2 z̄/d from the lattice (the top row of a half-space
    /// whose surface lies d/2 above it: 2.06 for the 2-D cubic spline at h = 1.2 d, 2.18 for
    /// the 3-D Wendland C2 at h = 1.5 d); 2 is Shao and Lo's plain mirror (ghosts at −P_i).
    pub mirror_gain: Option<f64>,
    /// Density-relaxation coefficient α, dimensionless. Default: none = automatic,
    /// `alpha_auto_fraction` × the stability limit for the deepest water (docs/numerics.md "Source
    /// term and α").
    pub alpha: Option<f64>,
    /// Fraction of the α limit taken when `alpha` is not given, dimensionless. Default 0: in
    /// the hydrostatic and dam-break cases α = ¼ limit gave equal or larger volume drift than
    /// α = 0 in 3 of 4 measurements (docs/decisions.md).
    pub alpha_auto_fraction: f64,
    /// The α term applies only to particles with ρ_i/ρ0 at least this (full support),
    /// dimensionless. Default 0.99 (docs/numerics.md "Source term and α").
    pub alpha_min_density: f64,
    /// What to do when α is above the limit for the depth. Default: refuse.
    pub alpha_policy: AlphaPolicy,
    /// Jacobi sweeps of the pressure equation per step m_sw. Default 1 (EISPH).
    pub sweeps: usize,
    /// Clamp negative fluid pressures to 0. Default false.
    pub clamp_negative: bool,
    /// Clamp extrapolated wall/dummy pressures to ≥ 0, so that wall particles above the free
    /// surface do not suck fluid onto the wall (PySPH SISPH does the same). Default true.
    pub clamp_wall_pressure: bool,
    /// A particle with fewer neighbours than this fraction of the lattice count gets P = 0
    /// (isolated splash guard), dimensionless. Default 0.3.
    pub isolated_fraction: f64,
    /// Non-penetration distance from the solid surface as a fraction of d. Default 0.5.
    pub wall_gap: f64,
    /// Initialise fluid pressure hydrostatically. Default true (docs/numerics.md "Time step
    /// limits").
    pub hydrostatic_init: bool,
    /// Neighbour-grid cells per kernel support (1: cells of 2h and a 3-cell stencil per axis;
    /// 2: cells of h and a 5-cell stencil, fewer candidate pairs). Default: by dimension.
    pub cell_reach: Option<usize>,
    /// Particle shifting (`[scheme.shifting]`, docs/numerics.md "One EISPH step", 8).
    pub shifting: ShiftingParams,
    /// Time-step limits.
    pub dt: DtParams,
}

impl Default for SchemeParams {
    fn default() -> Self {
        Self {
            method: super::options::SchemeKind::Eisph,
            isph: IsphParams::default(),
            wcsph: WcsphParams::default(),
            kernel: None,
            h_over_d: None,
            rho0: 1000.0,
            viscosity: 1e-6,
            eddy_viscosity: EddyViscosity::Smagorinsky,
            smagorinsky_cs: 0.12,
            gravity: 9.81,
            gravity_x: 0.0,
            eta_over_h: 0.1,
            beta: None,
            free_surface: FreeSurface::Mirror,
            mirror_gain: None,
            alpha: None,
            alpha_auto_fraction: 0.0,
            alpha_min_density: super::options::FULL_SUPPORT,
            alpha_policy: AlphaPolicy::Refuse,
            sweeps: 1,
            clamp_negative: false,
            clamp_wall_pressure: true,
            isolated_fraction: 0.3,
            wall_gap: 0.5,
            hydrostatic_init: true,
            cell_reach: None,
            shifting: ShiftingParams::default(),
            dt: DtParams::default(),
        }
    }
}

/// Named validation failure of scheme parameters.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ParamError {
    /// A parameter outside its admissible range.
    #[error("scheme parameter `{name}` = {value} is out of range: expected {expected}")]
    OutOfRange {
        /// Field name as written in the scene file.
        name: &'static str,
        /// The value given.
        value: f64,
        /// The admissible range, in words.
        expected: &'static str,
    },
    /// α above the EISPH stability limit for the water depth (docs/numerics.md "Source term and α").
    #[error(
        "alpha = {alpha:e} exceeds the EISPH stability limit alpha_max = {limit:e} for water {depth} m \
         deep (h = {h} m, {sweeps} sweep(s)); lower alpha, raise `sweeps`, or set \
         alpha_policy = \"warn\" to run anyway"
    )]
    AlphaAboveLimit {
        /// Requested α.
        alpha: f64,
        /// The limit m_sw π²/(4 D h²) (h/H)².
        limit: f64,
        /// Water depth H, m.
        depth: f64,
        /// Smoothing length h, m.
        h: f64,
        /// Sweeps per step.
        sweeps: usize,
    },
}

impl SchemeParams {
    /// Checks ranges; returns the first violation by name.
    pub fn validate(&self) -> Result<(), ParamError> {
        let gain = self.mirror_gain.unwrap_or(2.0);
        let checks: [(&'static str, f64, bool, &'static str); 11] = [
            (
                "mirror_gain",
                gain,
                (1.0..=4.0).contains(&gain),
                "1 ..= 4 (2: ghosts at −P_i)",
            ),
            (
                "h_over_d",
                self.h_over_d.unwrap_or(1.2),
                (1.0..=2.0).contains(&self.h_over_d.unwrap_or(1.2)),
                "1.0 ..= 2.0",
            ),
            ("rho0", self.rho0, self.rho0 > 0.0, "> 0 kg/m³"),
            (
                "viscosity",
                self.viscosity,
                self.viscosity >= 0.0,
                ">= 0 m²/s",
            ),
            ("gravity", self.gravity, self.gravity >= 0.0, ">= 0 m/s²"),
            (
                "gravity_x",
                self.gravity_x,
                self.gravity_x.abs() <= 0.2 * self.gravity,
                "|gravity_x| <= 0.2 gravity (a slope of at most 1 : 5)",
            ),
            (
                "beta",
                self.beta(),
                self.beta() > 0.0 && self.beta() < 1.0,
                "0 < beta < 1",
            ),
            ("sweeps", self.sweeps as f64, self.sweeps >= 1, ">= 1"),
            (
                "dt.cfl",
                self.dt.cfl,
                self.dt.cfl > 0.0 && self.dt.cfl <= 1.0,
                "0 < cfl <= 1",
            ),
            ("dt.ma_eff", self.dt.ma_eff, self.dt.ma_eff > 0.0, "> 0"),
            (
                "wall_gap",
                self.wall_gap,
                (0.0..1.0).contains(&self.wall_gap),
                "0 ..< 1",
            ),
        ];
        for (name, value, ok, expected) in checks {
            if !ok || !value.is_finite() {
                return Err(ParamError::OutOfRange {
                    name,
                    value,
                    expected,
                });
            }
        }
        if !(0.0..=1.0).contains(&self.alpha_auto_fraction) {
            return Err(ParamError::OutOfRange {
                name: "alpha_auto_fraction",
                value: self.alpha_auto_fraction,
                expected: "0 ..= 1",
            });
        }
        if let Some((name, value, expected)) = self.shifting.out_of_range() {
            return Err(ParamError::OutOfRange {
                name,
                value,
                expected,
            });
        }
        if let Some(a) = self.alpha {
            if !(0.0..2.0).contains(&a) {
                return Err(ParamError::OutOfRange {
                    name: "alpha",
                    value: a,
                    expected: "0 <= alpha < 2",
                });
            }
        }
        Ok(())
    }

    /// The free-surface threshold β in use (given, or the default of [`SchemeParams::beta`]).
    pub fn beta(&self) -> f64 {
        let mirror = self.method == super::options::SchemeKind::Eisph
            && self.free_surface == FreeSurface::Mirror;
        self.beta.unwrap_or(if mirror { 0.7 } else { 0.95 })
    }

    /// The kernel kind for a dimension (given, or the dimension's default).
    pub fn kernel_kind(&self, dim: usize) -> KernelKind {
        self.kernel.unwrap_or(if dim == 2 {
            KernelKind::CubicSpline
        } else {
            KernelKind::WendlandC2
        })
    }

    /// h/d for a dimension (given, or the kernel's default).
    pub fn h_over_d(&self, dim: usize) -> f64 {
        self.h_over_d.unwrap_or(match self.kernel_kind(dim) {
            KernelKind::CubicSpline => 1.2,
            KernelKind::WendlandC2 => 1.5,
        })
    }

    /// Smoothing length h = (h/d) d, m.
    pub fn h(&self, spacing: f64, dim: usize) -> f64 {
        self.h_over_d(dim) * spacing
    }

    /// The kernel for spacing `d` (m) and dimension `dim`.
    pub fn kernel(&self, spacing: f64, dim: usize) -> Kernel {
        Kernel::new(self.kernel_kind(dim), self.h(spacing, dim), dim)
    }

    /// The run's (empty) neighbour grid at spacing `spacing` (m): the kernel's support as the
    /// search radius, `cell_reach` cells per support (default by dimension).
    pub fn cell_grid<const D: usize>(&self, spacing: f64) -> crate::neighbour::CellGrid<D> {
        let reach = self
            .cell_reach
            .unwrap_or(crate::neighbour::REACH_DEFAULT[D - 2]);
        crate::neighbour::CellGrid::with_reach(self.kernel(spacing, D).support(), reach)
    }

    /// Lattice constants for spacing `d` (m) and dimension `dim`.
    pub fn lattice(&self, spacing: f64, dim: usize) -> LatticeStats {
        let k = self.kernel(spacing, dim);
        lattice_stats(&k, spacing, self.eta_over_h * k.h, dim)
    }

    /// α limit for water `depth` (m): α_max = m_sw π²/(4 D h²) (h/H)² for EISPH (docs/numerics.md
    /// "Source term and α"); just under 2 for the converged ISPH solve.
    pub fn alpha_limit(&self, spacing: f64, dim: usize, depth: f64) -> f64 {
        if self.method != super::options::SchemeKind::Eisph {
            // The exactly solved PPE is stable for every α < 2 (docs/numerics.md "Source term and
            // α"); WCSPH has no α.
            return 2.0 - 1e-9;
        }
        let h = self.h(spacing, dim);
        let lat = self.lattice(spacing, dim);
        let depth = depth.max(h);
        self.sweeps as f64 * std::f64::consts::PI.powi(2) / (4.0 * lat.diag_h2)
            * (h / depth).powi(2)
    }

    /// Resolves α for the scene's deepest water (m): the given value, checked against the limit
    /// under `alpha_policy`, or `alpha_auto_fraction` of the limit when none is given.
    pub fn resolve_alpha(&self, spacing: f64, dim: usize, depth: f64) -> Result<f64, ParamError> {
        let limit = self.alpha_limit(spacing, dim, depth);
        match self.alpha {
            None => Ok(self.alpha_auto_fraction * limit),
            Some(a) if a <= limit => Ok(a),
            Some(a) => {
                let err = ParamError::AlphaAboveLimit {
                    alpha: a,
                    limit,
                    depth,
                    h: self.h(spacing, dim),
                    sweeps: self.sweeps,
                };
                match self.alpha_policy {
                    AlphaPolicy::Refuse => Err(err),
                    AlphaPolicy::Warn => {
                        tracing::warn!("{err}");
                        Ok(a)
                    }
                }
            }
        }
    }
}

#[cfg(test)]
#[path = "params_tests.rs"]
mod tests;
