//! The schemes' options: which pressure scheme, its parameters and the particle-shifting
//! settings, apart from the schemes themselves so that `params.rs` can hold them without
//! depending on the code that uses them (docs/numerics.md "Pressure schemes").

use serde::{Deserialize, Serialize};

/// ρ_i/ρ0 from which a particle counts as fully supported: below it the mirror free surface
/// adds the missing support, the α relaxation is off and shifting moves only along the
/// surface (docs/numerics.md "Free surface, walls, non-penetration").
pub const FULL_SUPPORT: f64 = 0.99;

/// Which pressure scheme.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize, Hash)]
#[serde(rename_all = "kebab-case")]
pub enum SchemeKind {
    /// Stabilized explicit incompressible SPH: one (or `sweeps`) Jacobi sweep per step.
    #[default]
    Eisph,
    /// Semi-implicit stabilized ISPH: the same source, PPE solved by Jacobi-preconditioned CG.
    Isph,
    /// Weakly compressible SPH: Tait EOS, δ-SPH, artificial viscosity (DualSPHysics-like).
    Wcsph,
}

impl SchemeKind {
    /// Name as written in scene files and JSON.
    pub fn name(self) -> &'static str {
        match self {
            SchemeKind::Eisph => "eisph",
            SchemeKind::Isph => "isph",
            SchemeKind::Wcsph => "wcsph",
        }
    }
}

/// Particle-shifting law.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum ShiftingLaw {
    /// No shifting: particles move with their velocity only. The default.
    #[default]
    Off,
    /// Fickian shifting δr_i = −A h |u_i| Δt ∇C_i, with the concentration gradient
    /// ∇C_i = Σ_j V_j (1 + R (W_ij/W(d))⁴) ∇_iW_ij over fluid and solid neighbours; near the
    /// free surface only the part along the surface is kept.
    Fickian,
}

/// Particle-shifting settings. Every field has its unit and default.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ShiftingParams {
    /// Shifting law. Default: off (in the still tank it did not help, see the
    /// module note).
    pub law: ShiftingLaw,
    /// A in the diffusion coefficient D = A h |u_i| Δt, dimensionless. Default 2 (Skillen et
    /// al. 2013 use 1–6).
    pub coefficient: f64,
    /// R of the anti-clumping term 1 + R (W_ij/W(d))⁴, dimensionless. Default 0.2 (Lind et al.
    /// 2012).
    pub tensile: f64,
    /// Largest shift per step as a fraction of the spacing d, dimensionless. Default 0.1.
    pub max_fraction: f64,
    /// A particle with ρ_i/ρ0 below this (or flagged free surface) is near the surface and is
    /// shifted only along it: the normal part is removed with the normal −Σ V_j ∇W_ij,
    /// dimensionless. Default 0.99.
    pub full_support_density: f64,
}

impl Default for ShiftingParams {
    fn default() -> Self {
        Self {
            law: ShiftingLaw::Off,
            coefficient: 2.0,
            tensile: 0.2,
            max_fraction: 0.1,
            full_support_density: FULL_SUPPORT,
        }
    }
}

impl ShiftingParams {
    /// The first out-of-range field: (name, value, expected range).
    pub fn out_of_range(&self) -> Option<(&'static str, f64, &'static str)> {
        let checks = [
            (
                "shifting.coefficient",
                self.coefficient,
                (0.0..=10.0).contains(&self.coefficient),
                "0 ..= 10",
            ),
            (
                "shifting.tensile",
                self.tensile,
                (0.0..=1.0).contains(&self.tensile),
                "0 ..= 1",
            ),
            (
                "shifting.max_fraction",
                self.max_fraction,
                self.max_fraction > 0.0 && self.max_fraction <= 0.5,
                "0 < max_fraction <= 0.5",
            ),
            (
                "shifting.full_support_density",
                self.full_support_density,
                self.full_support_density > 0.0 && self.full_support_density <= 1.0,
                "0 < full_support_density <= 1",
            ),
        ];
        checks
            .into_iter()
            .find(|c| !c.2 || !c.1.is_finite())
            .map(|(n, v, _, e)| (n, v, e))
    }
}

/// Semi-implicit ISPH settings (docs/numerics.md "Pressure schemes").
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct IsphParams {
    /// Relative residual ‖r‖/‖b‖ at which CG stops, dimensionless. Default 1e-6.
    pub tolerance: f64,
    /// Most CG iterations per solve. Default 5000.
    pub max_iterations: usize,
    /// Outer passes (wall extrapolation, then CG) per step. Default 2.
    pub outer: usize,
}

impl Default for IsphParams {
    fn default() -> Self {
        Self {
            tolerance: 1e-6,
            max_iterations: 5000,
            outer: 2,
        }
    }
}

/// WCSPH settings (DualSPHysics-like: Domínguez et al. 2022).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WcsphParams {
    /// Sound speed c0 as a multiple of √(g H_max), dimensionless. Default 10 (DualSPHysics
    /// "coefsound"); H_max is the deepest water of the scene.
    pub sound_speed_factor: f64,
    /// Tait exponent γ. Default 7.
    pub gamma: f64,
    /// δ-SPH density-diffusion coefficient (Molteni–Colagrossi). Default 0.1.
    pub delta: f64,
    /// Artificial-viscosity coefficient α_av (Monaghan). Default 0.01.
    pub artificial_viscosity: f64,
    /// Acoustic Courant number in Δt ≤ C h/(c0 + h max|∇·u|). Default 0.2.
    pub cfl_acoustic: f64,
}

impl Default for WcsphParams {
    fn default() -> Self {
        Self {
            sound_speed_factor: 10.0,
            gamma: 7.0,
            delta: 0.1,
            artificial_viscosity: 0.01,
            cfl_acoustic: 0.2,
        }
    }
}
