//! Adaptive time step (spec §6): the minimum of the CFL, viscous, force, EISPH-lag and gravity
//! number limits, with the binding limit named.

use serde::{Deserialize, Serialize};

/// Time-step limits of spec §6. The step is the minimum of all of them.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DtParams {
    /// CFL number C_u in Δt ≤ C_u h / U_max, dimensionless. Default 0.2.
    pub cfl: f64,
    /// Viscous number in Δt ≤ C h²/ν, dimensionless. Default 0.125.
    pub viscous: f64,
    /// Force number in Δt ≤ C √(h/|a|max), dimensionless. Default 0.25.
    pub force: f64,
    /// Largest effective Mach number of the EISPH pressure lag, Ma_eff = U_max Δt √D_i,
    /// dimensionless. Default 0.15.
    pub ma_eff: f64,
    /// Largest gravity number G = g Δt²/d, dimensionless. Default 9e-5: spec §6.3 gives
    /// 1e-4 as the deep-water working limit; in the 40-d tank the pressure L2 (mean over
    /// 0.8–1 s) is 0.99 % at 8e-5, 1.09 % at 9e-5, 1.43 % at 9.6e-5 and 2.10 % at 1e-4.
    pub gravity_number: f64,
    /// Upper bound on Δt, s. Default: none.
    pub max: Option<f64>,
    /// Multiplier of the limited step, dimensionless: above 1 the run steps past the limits
    /// (stability tests: the monitor must catch it). Default 1.
    pub factor: f64,
}

impl Default for DtParams {
    fn default() -> Self {
        Self {
            cfl: 0.2,
            viscous: 0.125,
            force: 0.25,
            ma_eff: 0.15,
            gravity_number: 9e-5,
            max: None,
            factor: 1.0,
        }
    }
}

/// Which limit bound the step.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Hash)]
#[serde(rename_all = "kebab-case")]
pub enum DtLimit {
    /// Δt ≤ C_u h / U_max.
    Cfl,
    /// Δt ≤ C h² / ν.
    Viscous,
    /// Δt ≤ C √(h / |a|max).
    Force,
    /// EISPH pressure lag: Δt ≤ Ma_eff / (U_max √D).
    Lag,
    /// Gravity number: Δt ≤ √(G d / g).
    GravityNumber,
    /// The user's upper bound.
    Max,
    /// WCSPH sound speed: Δt ≤ C h / (c0 + U_max).
    Acoustic,
    /// Shortened to land on an output time.
    Output,
}

/// A time step and the limit that set it.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
pub struct Dt {
    /// Step length, s.
    pub value: f64,
    /// The binding limit.
    pub limited_by: DtLimit,
}

/// Inputs of the limits.
#[derive(Clone, Copy, Debug)]
pub struct DtInputs {
    /// Smoothing length h, m.
    pub h: f64,
    /// Particle spacing d, m.
    pub spacing: f64,
    /// Kinematic viscosity ν, m²/s.
    pub viscosity: f64,
    /// Gravity magnitude, m/s².
    pub gravity: f64,
    /// Lattice value of D_i = Σ A_ij, 1/m².
    pub diag: f64,
    /// Largest fluid speed, m/s.
    pub u_max: f64,
    /// Largest fluid acceleration magnitude (gravity included), m/s².
    pub a_max: f64,
}

/// Computes the step from the limits.
pub fn compute_dt(p: &DtParams, x: &DtInputs) -> Dt {
    let tiny = 1e-30;
    let mut cands = vec![
        (p.cfl * x.h / x.u_max.max(tiny), DtLimit::Cfl),
        (
            p.force * (x.h / x.a_max.max(x.gravity).max(tiny)).sqrt(),
            DtLimit::Force,
        ),
        (p.ma_eff / (x.u_max.max(tiny) * x.diag.sqrt()), DtLimit::Lag),
    ];
    if x.viscosity > 0.0 {
        cands.push((p.viscous * x.h * x.h / x.viscosity, DtLimit::Viscous));
    }
    if x.gravity > 0.0 {
        cands.push((
            (p.gravity_number * x.spacing / x.gravity).sqrt(),
            DtLimit::GravityNumber,
        ));
    }
    if let Some(m) = p.max {
        cands.push((m, DtLimit::Max));
    }
    let (value, limited_by) =
        cands.into_iter().fold(
            (f64::INFINITY, DtLimit::Max),
            |a, b| if b.0 < a.0 { b } else { a },
        );
    Dt { value, limited_by }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seed_dam_break_is_lag_or_gravity_limited() {
        // Spec §6: h = 0.012 m, D h² = 4.09: c_eff = 1/(Δt√D); at U = 5 m/s, Ma_eff 0.15
        // gives Δt = 0.15 h /(U √4.09) ≈ 1.78e-4 s.
        let x = DtInputs {
            h: 0.012,
            spacing: 0.01,
            viscosity: 1e-6,
            gravity: 9.81,
            diag: 4.091 / (0.012f64 * 0.012),
            u_max: 5.0,
            a_max: 9.81,
        };
        let dt = compute_dt(&DtParams::default(), &x);
        assert_eq!(dt.limited_by, DtLimit::Lag);
        assert!((dt.value - 0.15 * 0.012 / (5.0 * 4.091f64.sqrt())).abs() < 1e-9);
        let still = compute_dt(&DtParams::default(), &DtInputs { u_max: 0.0, ..x });
        assert_eq!(still.limited_by, DtLimit::GravityNumber);
        let g_max = DtParams::default().gravity_number;
        assert!((still.value - (g_max * 0.01 / 9.81f64).sqrt()).abs() < 1e-12);
    }
}
