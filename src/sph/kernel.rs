//! SPH kernels (support radius 2h), one source for 2-D and 3-D (docs/numerics.md "Kernels and
//! operators").

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Kernel function.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum KernelKind {
    /// Cubic B-spline (M4), support 2h. The default.
    CubicSpline,
    /// Wendland C2, support 2h.
    WendlandC2,
}

/// What [`Kernel::pair`] gives for one neighbour.
#[derive(Clone, Copy, Debug)]
pub struct PairTerms {
    /// Distance r, m.
    pub r: f64,
    /// F = W'(r)/r, 1/m^(dim+2): ∇_i W_ij = F r_ij.
    pub f: f64,
    /// Laplacian weight −2 V_j r² F / (r² + η²) (1/m², times V_j's m³ per m³).
    pub lap: f64,
}

/// A kernel of a given kind, smoothing length and dimension.
#[derive(Clone, Copy, Debug)]
pub struct Kernel {
    /// Which kernel.
    pub kind: KernelKind,
    /// Smoothing length h, m.
    pub h: f64,
    inv_h: f64,
    sigma: f64,
}

impl Kernel {
    /// Builds a kernel for `dim` = 2 or 3 with smoothing length `h` (m).
    pub fn new(kind: KernelKind, h: f64, dim: usize) -> Self {
        assert!(dim == 2 || dim == 3, "dimension must be 2 or 3");
        assert!(h > 0.0, "smoothing length must be positive");
        let sigma = match (kind, dim) {
            (KernelKind::CubicSpline, 2) => 10.0 / (7.0 * PI * h * h),
            (KernelKind::CubicSpline, _) => 1.0 / (PI * h * h * h),
            (KernelKind::WendlandC2, 2) => 7.0 / (4.0 * PI * h * h),
            (KernelKind::WendlandC2, _) => 21.0 / (16.0 * PI * h * h * h),
        };
        Self {
            kind,
            h,
            inv_h: 1.0 / h,
            sigma,
        }
    }

    /// Support radius 2h, m.
    #[inline(always)]
    pub fn support(&self) -> f64 {
        2.0 * self.h
    }

    /// W(r), 1/m^dim.
    #[inline(always)]
    pub fn w(&self, r: f64) -> f64 {
        let q = r * self.inv_h;
        match self.kind {
            KernelKind::CubicSpline => {
                // Both branches, then a select: q < 1 is a coin toss over a support, and a
                // mispredicted branch costs more than the few multiplications (same values).
                let inner = self.sigma * (1.0 - 1.5 * q * q + 0.75 * q * q * q);
                let t = 2.0 - q;
                let outer = self.sigma * 0.25 * t * t * t;
                let v = if q < 1.0 { inner } else { outer };
                if q < 2.0 {
                    v
                } else {
                    0.0
                }
            }
            KernelKind::WendlandC2 => {
                if q < 2.0 {
                    let t = 1.0 - 0.5 * q;
                    let t2 = t * t;
                    self.sigma * t2 * t2 * (2.0 * q + 1.0)
                } else {
                    0.0
                }
            }
        }
    }

    /// dW/dr, 1/m^(dim+1) (≤ 0). The gradient is ∇_i W_ij = W'(r) r_ij / r.
    #[inline(always)]
    pub fn dw(&self, r: f64) -> f64 {
        let q = r * self.inv_h;
        let s = self.sigma * self.inv_h;
        match self.kind {
            KernelKind::CubicSpline => {
                if q < 1.0 {
                    s * (-3.0 * q + 2.25 * q * q)
                } else if q < 2.0 {
                    let t = 2.0 - q;
                    -s * 0.75 * t * t
                } else {
                    0.0
                }
            }
            KernelKind::WendlandC2 => {
                if q < 2.0 {
                    let t = 1.0 - 0.5 * q;
                    -5.0 * s * q * t * t * t
                } else {
                    0.0
                }
            }
        }
    }

    /// W'(r)/r, 1/m^(dim+2), for 0 < r < 2h (a neighbour inside the support), without
    /// a division where the kernel allows: Wendland C2 F = −5σ/h² (1 − q/2)³; the cubic
    /// spline's inner branch σ/h² (−3 + 9q/4). The inner loops multiply by it instead of
    /// dividing W' by r (one division per pair fewer in every pass).
    #[inline(always)]
    pub fn dw_over_r_inside(&self, r: f64) -> f64 {
        self.f_with(r, || 1.0 / r)
    }

    /// [`Kernel::dw_over_r_inside`] given 1/r as well (a pass that needs 1/r for another term
    /// anyway): no division at all.
    #[inline(always)]
    pub fn dw_over_r_inside_with_inv(&self, r: f64, inv_r: f64) -> f64 {
        self.f_with(r, || inv_r)
    }

    /// W'(r)/r inside the support, taking 1/r from `inv_r` only where the kernel needs it (the
    /// cubic outer branch).
    #[inline(always)]
    fn f_with(&self, r: f64, inv_r: impl Fn() -> f64) -> f64 {
        let q = r * self.inv_h;
        let s2 = self.sigma * self.inv_h * self.inv_h;
        match self.kind {
            KernelKind::WendlandC2 => {
                let t = 1.0 - 0.5 * q;
                -5.0 * s2 * t * t * t
            }
            KernelKind::CubicSpline => {
                // Both branches and a select, as in [`Kernel::w`].
                let inner = s2 * (-3.0 + 2.25 * q);
                let t = 2.0 - q;
                let outer = -0.75 * self.sigma * self.inv_h * t * t * inv_r();
                if q < 1.0 {
                    inner
                } else {
                    outer
                }
            }
        }
    }

    /// The pair terms of a neighbour at squared distance `r2` (0 < r < 2h, m²), written once
    /// for every scheme (docs/numerics.md "Kernels and operators"): r, F = W'(r)/r and the
    /// Laplacian weight A_ij = −2 V_j r² F / (r² + η²) (Morris, Fox & Zhu 1997, eq. 30;
    /// Cummins & Rudman 1999) with `minus_2v` = −2 V_j (m³; −2 for the weight per unit
    /// volume) and `eta2` = η² (m²). One division per pair: 1/(r (r² + η²)) gives both 1/r
    /// (for the cubic spline's outer F) and 1/(r² + η²).
    #[inline(always)]
    pub fn pair(&self, minus_2v: f64, r2: f64, eta2: f64) -> PairTerms {
        let rr = r2.sqrt();
        let l = r2 + eta2;
        let inv = 1.0 / (rr * l);
        let f = self.dw_over_r_inside_with_inv(rr, l * inv);
        PairTerms {
            r: rr,
            f,
            lap: minus_2v * r2 * f * (rr * inv),
        }
    }

    /// W'(r)/r, the factor with ∇_i W_ij = (W'/r) r_ij; finite at r → 0 for both kernels.
    #[inline(always)]
    pub fn dw_over_r(&self, r: f64) -> f64 {
        if r > 1e-12 * self.h {
            self.dw(r) / r
        } else {
            0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ∫ W dV by midpoint quadrature over a fine radial grid.
    fn integral(k: &Kernel, dim: usize) -> f64 {
        let n = 20000;
        let dr = k.support() / n as f64;
        (0..n)
            .map(|i| {
                let r = (i as f64 + 0.5) * dr;
                let shell = if dim == 2 {
                    2.0 * PI * r
                } else {
                    4.0 * PI * r * r
                };
                k.w(r) * shell * dr
            })
            .sum()
    }

    #[test]
    fn kernels_are_normalised_positive_and_compact() {
        for kind in [KernelKind::CubicSpline, KernelKind::WendlandC2] {
            for dim in [2, 3] {
                let k = Kernel::new(kind, 0.012, dim);
                let i = integral(&k, dim);
                assert!((i - 1.0).abs() < 1e-6, "{kind:?} {dim}-D integral {i}");
                for s in 0..200 {
                    let r = s as f64 * k.support() / 199.0;
                    assert!(k.w(r) >= 0.0 && k.dw(r) <= 0.0);
                }
                assert_eq!(k.w(k.support()), 0.0);
                assert_eq!(k.dw(k.support() * 1.0001), 0.0);
            }
        }
    }

    #[test]
    fn division_free_gradient_factor_matches_dw_over_r() {
        for kind in [KernelKind::CubicSpline, KernelKind::WendlandC2] {
            for dim in [2, 3] {
                let k = Kernel::new(kind, 0.7, dim);
                for s in 1..400 {
                    let r = s as f64 * k.support() / 400.0;
                    let (a, b) = (k.dw_over_r_inside(r), k.dw(r) / r);
                    assert!((a - b).abs() <= 1e-12 * b.abs().max(1e-300), "{kind:?} {r}");
                    let c = k.dw_over_r_inside_with_inv(r, 1.0 / r);
                    assert!((c - b).abs() <= 1e-12 * b.abs().max(1e-300), "{kind:?} {r}");
                }
            }
        }
    }

    #[test]
    fn derivative_matches_finite_difference() {
        for kind in [KernelKind::CubicSpline, KernelKind::WendlandC2] {
            let k = Kernel::new(kind, 1.0, 3);
            for s in 1..40 {
                let r = s as f64 * 0.05;
                let fd = (k.w(r + 1e-6) - k.w(r - 1e-6)) / 2e-6;
                assert!(
                    (fd - k.dw(r)).abs() < 1e-6,
                    "{kind:?} r={r}: {fd} vs {}",
                    k.dw(r)
                );
            }
        }
    }
}
