//! Adaptive time step (docs/numerics.md "Time step limits"): the minimum of the CFL, viscous, force,
//! EISPH-lag and gravity number limits, with the binding limit named.

use serde::{Deserialize, Serialize};

/// Time-step limits (docs/numerics.md "Time step limits"). The step is the minimum of all of them.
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
    /// Largest gravity number G = g Δt²/d in deep water (from 20 particles on under
    /// [`GravityLaw::Depth`], everywhere under [`GravityLaw::Fixed`]; the floor of the depth
    /// law), dimensionless.
    /// Default 9e-5: in the 40-d tank the pressure L2 (mean over 0.8–1 s) is 0.99 % at 8e-5,
    /// 1.09 % at 9e-5, 1.43 % at 9.6e-5 and 2.10 % at 1e-4.
    pub gravity_number: f64,
    /// How the gravity-number limit follows the water depth. Default
    /// [`GravityLaw::Depth`].
    pub gravity_law: GravityLaw,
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
            gravity_law: GravityLaw::Depth,
            max: None,
            factor: 1.0,
        }
    }
}

/// How the gravity-number limit depends on the water the scene holds (docs/decisions.md "Step
/// limit by depth", from the stability map of `runup stability --map`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum GravityLaw {
    /// G = `gravity_number` at every depth (the deep-water limit everywhere).
    Fixed,
    /// G from [`DEPTH_LAW`] for the deepest water column n in particles (from the largest
    /// fluid pressure, n = P_max / (ρ0 g d) + ½), never below `gravity_number`.
    #[default]
    Depth,
}

/// Jacobi sweeps per step of the depth law's columns ([`DEPTH_LAW`]).
pub const LAW_SWEEPS: [usize; 3] = [1, 2, 4];

/// Cost of one more Jacobi sweep per step as a share of a one-sweep EISPH step,
/// dimensionless: a sweep and the wall extrapolation before it, 775 + 176 ms of the 3,290 ms
/// step of the 3-D bench at 1M particles (docs/decisions.md "Performance"). A step of s sweeps costs
/// 1 + 0.29 (s − 1).
pub const SWEEP_COST: f64 = 0.29;

/// The depth law: (n = water depth in particles, largest G = g Δt²/d at that depth for each
/// count of [`LAW_SWEEPS`]), from the stability map (`runup stability --map`, docs/decisions.md
/// "Step limit by depth"): at each depth and sweep count the largest G at which the 2-D tank,
/// the 3-D tank, (n = 1, 2, 4) the bore over a dry bed and (n = 10) the Synolakis run-up are
/// stable, as are all smaller G. Between two depths of the table the lower G of the pair
/// holds; below the first, the first; from the last depth on (deep water), the scene's
/// `gravity_number` at its own `sweeps`, the values the deep verification tanks were tuned at.
/// No value is ever below `gravity_number`.
pub const DEPTH_LAW: [(f64, [f64; 3]); 10] = [
    (1.0, [1e-4, 1e-4, 1e-4]),
    (2.0, [1e-2, 1e-2, 6e-3]),
    (3.0, [3e-3, 1e-2, 1e-2]),
    (4.0, [1e-3, 1e-3, 3e-3]),
    (5.0, [1e-3, 1e-3, 6e-3]),
    (7.0, [3e-4, 3e-4, 1e-2]),
    (10.0, [3e-4, 1e-3, 1e-3]),
    (14.0, [3e-4, 1e-2, 1e-2]),
    (20.0, [3e-4, 1e-3, 1e-2]),
    (40.0, [0.0, 0.0, 0.0]),
];

/// Largest ratio of a step to the one before under [`GravityLaw::Depth`], dimensionless (a
/// shorter step is taken at once). The law's bands differ by up to 100× in G at a whole-particle
/// depth, and a still column sits on such a boundary: a 2-D tank 20 d deep read n just under
/// and over 20 and alternated between the [14, 20) band (1e-2, 4 sweeps) and the deep 9e-5
/// (Δt × 10 and back) until its interior density passed the monitor's 5 % at 1.79 s
/// (tests/outflow.rs `still_inflow_keeps_a_tank_still`); with steps growing by at most 20 %
/// it stays still. The usual bound on step growth in adaptive integrators.
pub const LAW_GROWTH: f64 = 1.2;

/// What the depth law gives a step: its gravity-number limit and its Jacobi sweeps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepPlan {
    /// Largest gravity number G = g Δt²/d, dimensionless.
    pub gravity_number: f64,
    /// Jacobi sweeps of the pressure equation.
    pub sweeps: usize,
}

impl DtParams {
    /// The gravity-number limit for water `depth_layers` particles deep at one sweep
    /// (infinite or NaN: unknown, `gravity_number`).
    pub fn gravity_number_at(&self, depth_layers: f64) -> f64 {
        self.plan_at(depth_layers, 1, false).gravity_number
    }

    /// The step plan for water `depth_layers` particles deep (infinite or NaN: unknown) of a
    /// scheme that takes `sweeps` sweeps (the scene's `sweeps`, never fewer). With
    /// `adapt_sweeps` (EISPH under [`GravityLaw::Depth`]) the law may add sweeps: of the
    /// counts of [`LAW_SWEEPS`] it takes the one with the most physical time per unit of work,
    /// √G / (1 + [`SWEEP_COST`] (s − 1)), the fewer sweeps on a tie.
    pub fn plan_at(&self, depth_layers: f64, sweeps: usize, adapt_sweeps: bool) -> StepPlan {
        let base = StepPlan {
            gravity_number: self.gravity_number,
            sweeps,
        };
        let last = DEPTH_LAW[DEPTH_LAW.len() - 1].0;
        if self.gravity_law == GravityLaw::Fixed
            || !depth_layers.is_finite()
            || depth_layers >= last
        {
            return base;
        }
        let cols = if adapt_sweeps { LAW_SWEEPS.len() } else { 1 };
        let mut best = base;
        let mut best_score = 0.0;
        for k in 0..cols {
            // A count of sweeps below the scene's is not taken; the scene's own count is at
            // least as stable as the largest column at or below it (more sweeps converge
            // further).
            let s = LAW_SWEEPS[k].max(sweeps);
            let col = LAW_SWEEPS.iter().rposition(|&c| c <= s).unwrap_or(0).max(k);
            let g = law_column(depth_layers, col).max(self.gravity_number);
            let score = g.sqrt() / (1.0 + SWEEP_COST * (s as f64 - 1.0));
            if score > best_score * (1.0 + 1e-12) {
                best_score = score;
                best = StepPlan {
                    gravity_number: g,
                    sweeps: s,
                };
            }
        }
        best
    }
}

/// G of column `k` of [`DEPTH_LAW`] at depth `n` (n below the last depth of the table).
fn law_column(n: f64, k: usize) -> f64 {
    let mut g = DEPTH_LAW[0].1[k];
    for w in DEPTH_LAW.windows(2) {
        if n >= w[0].0 {
            g = if n >= w[1].0 {
                w[1].1[k]
            } else {
                w[0].1[k].min(w[1].1[k])
            };
        }
    }
    g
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
    /// Held to [`LAW_GROWTH`] × the step before (the depth law's band changes).
    Growth,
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
    /// Deepest water column in particles (the gravity-number law's n; infinite: unknown).
    pub depth_layers: f64,
    /// Jacobi sweeps per step the scheme takes at least (the scene's `sweeps`).
    pub sweeps: usize,
    /// Whether the depth law may add sweeps (EISPH) or only sets G (ISPH: solved to
    /// convergence; WCSPH: no gravity-number limit).
    pub adapt_sweeps: bool,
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
            (p.plan_at(x.depth_layers, x.sweeps, x.adapt_sweeps)
                .gravity_number
                * x.spacing
                / x.gravity)
                .sqrt(),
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
    fn the_depth_law_holds_the_lower_g_between_table_depths_and_the_deep_value_beyond() {
        let p = DtParams::default();
        for w in DEPTH_LAW.windows(2) {
            let mid = 0.5 * (w[0].0 + w[1].0);
            let g = p.gravity_number_at(mid);
            assert_eq!(
                g,
                w[0].1[0].min(w[1].1[0]).max(p.gravity_number),
                "n = {mid}"
            );
        }
        let last = DEPTH_LAW[DEPTH_LAW.len() - 1].0;
        for n in [last, 40.0, 1e3, f64::INFINITY, f64::NAN] {
            assert_eq!(p.gravity_number_at(n), p.gravity_number, "n = {n}");
            assert_eq!(p.plan_at(n, 1, true).sweeps, 1, "n = {n}");
        }
        assert_eq!(
            p.gravity_number_at(0.0),
            DEPTH_LAW[0].1[0].max(p.gravity_number)
        );
        let fixed = DtParams {
            gravity_law: GravityLaw::Fixed,
            ..DtParams::default()
        };
        assert_eq!(fixed.gravity_number_at(2.0), fixed.gravity_number);
        assert_eq!(fixed.plan_at(10.0, 1, true).sweeps, 1);
    }

    #[test]
    fn the_law_adds_sweeps_only_where_they_buy_more_time_than_they_cost() {
        let p = DtParams::default();
        // The bands (lower G of each pair of rows): 3–4 particles one sweep at 1e-3 (four
        // sweeps would take 3e-3, not enough to pay), 5–7 four sweeps at 6e-3, 14–20 four
        // sweeps at 1e-2.
        assert_eq!(
            p.plan_at(3.5, 1, true),
            StepPlan {
                gravity_number: 1e-3,
                sweeps: 1
            }
        );
        assert_eq!(
            p.plan_at(6.0, 1, true),
            StepPlan {
                gravity_number: 6e-3,
                sweeps: 4
            }
        );
        assert_eq!(
            p.plan_at(15.0, 1, true),
            StepPlan {
                gravity_number: 1e-2,
                sweeps: 4
            }
        );
        for &(n, _) in &DEPTH_LAW[..DEPTH_LAW.len() - 1] {
            let plan = p.plan_at(n, 1, true);
            let g_at = |j: usize| law_column(n, j).max(p.gravity_number);
            let k = LAW_SWEEPS.iter().position(|&s| s == plan.sweeps).unwrap();
            assert_eq!(plan.gravity_number, g_at(k), "n = {n}");
            let rate = |s: usize, g: f64| g.sqrt() / (1.0 + SWEEP_COST * (s as f64 - 1.0));
            for (j, &s) in LAW_SWEEPS.iter().enumerate() {
                assert!(
                    rate(plan.sweeps, plan.gravity_number) >= rate(s, g_at(j)),
                    "n = {n}, s = {s}"
                );
            }
            // Without adaptation (ISPH) or with the law off: the scene's one sweep.
            assert_eq!(p.plan_at(n, 1, false).sweeps, 1);
            assert_eq!(p.plan_at(n, 1, false).gravity_number, g_at(0));
            // A scene that asks for more sweeps keeps them.
            assert!(p.plan_at(n, 3, true).sweeps >= 3);
        }
    }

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
            depth_layers: f64::INFINITY,
            sweeps: 1,
            adapt_sweeps: true,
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
