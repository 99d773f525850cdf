//! Sums over a perfect lattice around one interior particle: the reference values of
//! docs/numerics.md "Kernels and operators" and the constants the Δt and α limits need (D_i h²,
//! lattice neighbour count).

use super::kernel::Kernel;

/// Lattice sums for an interior particle of a perfect square/cubic lattice.
#[derive(Clone, Copy, Debug)]
pub struct LatticeStats {
    /// D_i h² = h² Σ_j A_ij (dimensionless).
    pub diag_h2: f64,
    /// ⟨∇²x²⟩ (exact 2).
    pub laplacian_x2: f64,
    /// ⟨∂x/∂x⟩ by the difference-form divergence (exact 1).
    pub grad_x: f64,
    /// Σ_j V_j W_ij including self (exact 1): ρ/ρ0 of an interior lattice particle.
    pub density: f64,
    /// Neighbours within the support, self included.
    pub neighbours: usize,
    /// Gain of the mirror free surface, 2 z̄/d: for the top row of a lattice half-space (the
    /// surface d/2 above it), z̄ = Σ A_ij z_j / Σ A_ij over the missing (air) neighbours, and
    /// ghosts extrapolated linearly through the surface, P_j = −P_i (z_j − d/2)/(d/2), add
    /// (2 z̄/d) (D_lattice − D_i) to the sweep's denominator (docs/numerics.md "Free surface").
    pub mirror_gain: f64,
}

/// Computes the lattice sums for spacing `d` (m), Laplacian regulariser `eta` (m) and `dim`.
pub fn lattice_stats(kernel: &Kernel, d: f64, eta: f64, dim: usize) -> LatticeStats {
    let n = (kernel.support() / d).ceil() as i64 + 1;
    let vol = d.powi(dim as i32);
    let zr = if dim == 3 { n } else { 0 };
    let mut s = LatticeStats {
        diag_h2: 0.0,
        laplacian_x2: 0.0,
        grad_x: 0.0,
        density: 0.0,
        neighbours: 0,
        mirror_gain: 0.0,
    };
    // Σ A z and Σ A over the neighbours above the particle (x_j vertical > 0).
    let (mut az, mut a_up) = (0.0, 0.0);
    for a in -n..=n {
        for b in -n..=n {
            for c in -zr..=zr {
                // r_ij = x_i − x_j with x_i = 0, so x_j = −r_ij.
                let r = [a as f64 * d, b as f64 * d, c as f64 * d];
                let r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
                let rr = r2.sqrt();
                if rr >= kernel.support() {
                    continue;
                }
                s.neighbours += 1;
                s.density += vol * kernel.w(rr);
                if r2 == 0.0 {
                    continue;
                }
                // The weight of `Kernel::pair`, rounded as it was before the schemes shared
                // that function: its own rounding moves D_lattice (and so every EISPH run)
                // in the last bit, so it changes with the next numerics change, not alone.
                let f = rr * kernel.dw(rr) / (r2 + eta * eta);
                let a_ij = -2.0 * vol * f;
                s.diag_h2 += a_ij;
                let xj = -r[0];
                s.laplacian_x2 += a_ij * xj * xj;
                let zj = -r[dim - 1];
                if zj > 0.0 {
                    az += a_ij * zj;
                    a_up += a_ij;
                }
                // ⟨∇·u⟩ = Σ V_j (u_j − u_i)·∇_i W with u = (x, 0, 0).
                s.grad_x += vol * xj * kernel.dw_over_r(rr) * r[0];
            }
        }
    }
    s.diag_h2 *= kernel.h * kernel.h;
    s.mirror_gain = if a_up > 0.0 {
        2.0 * az / (a_up * d)
    } else {
        2.0
    };
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sph::kernel::KernelKind;

    /// Spec §2 table: (kernel, dim, h/d, ⟨∇²x²⟩, ⟨∂x/∂x⟩, D h²).
    const TABLE: [(KernelKind, usize, f64, f64, f64, f64); 5] = [
        (KernelKind::CubicSpline, 2, 1.2, 1.9814, 0.9908, 4.091),
        (KernelKind::CubicSpline, 2, 1.5, 2.0132, 1.0067, 4.680),
        (KernelKind::CubicSpline, 3, 1.2, 1.9632, 0.9817, 5.036),
        (KernelKind::CubicSpline, 3, 1.5, 2.0201, 1.0101, 5.552),
        (KernelKind::WendlandC2, 3, 1.5, 2.0010, 1.0006, 6.093),
    ];

    #[test]
    fn lattice_values_match_spec_table() {
        for (kind, dim, hd, lap, grad, diag) in TABLE {
            let d = 0.01;
            let k = Kernel::new(kind, hd * d, dim);
            let s = lattice_stats(&k, d, 0.0, dim);
            let tol = 5e-4;
            assert!(
                (s.laplacian_x2 - lap).abs() < tol,
                "{kind:?} {dim} {hd}: {s:?}"
            );
            assert!((s.grad_x - grad).abs() < tol, "{kind:?} {dim} {hd}: {s:?}");
            assert!(
                (s.diag_h2 - diag).abs() < 5e-3,
                "{kind:?} {dim} {hd}: {s:?}"
            );
        }
    }

    #[test]
    fn lattice_density_is_near_rest_density() {
        for dim in [2, 3] {
            let k = Kernel::new(KernelKind::CubicSpline, 0.012, dim);
            let s = lattice_stats(&k, 0.01, 0.0012, dim);
            assert!(
                (s.density - 1.0).abs() < 0.02,
                "{dim}-D lattice density {}",
                s.density
            );
        }
    }

    /// The mirror gain 2 z̄/d against an independent sum over the same lattices (NumPy, this
    /// session: 2-D cubic h = 1.2 d 2.063, 3-D Wendland h = 1.5 d 2.181, 3-D cubic h = 1.2 d
    /// 2.045).
    #[test]
    fn mirror_gain_matches_the_half_space_lattice_sum() {
        for (kind, dim, hd, gain) in [
            (KernelKind::CubicSpline, 2, 1.2, 2.063),
            (KernelKind::WendlandC2, 3, 1.5, 2.181),
            (KernelKind::CubicSpline, 3, 1.2, 2.045),
        ] {
            let d = 0.01;
            let k = Kernel::new(kind, hd * d, dim);
            let g = lattice_stats(&k, d, 0.1 * k.h, dim).mirror_gain;
            assert!((g - gain).abs() < 2e-3, "{kind:?} {dim}-D: {g} vs {gain}");
        }
    }
}
