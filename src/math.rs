//! Small fixed-size vector helpers shared by 2-D and 3-D code.
//!
//! All geometry is written once against `Vector<D>` (`[f64; D]`) and monomorphised for `D = 2`
//! and `D = 3`, so a 2-D lab case runs 2-D kernels and 2-D neighbour cells, not a thin 3-D slab.

/// A point or vector in `D` dimensions, metres (or m/s, m/s², by context).
pub type Vector<const D: usize> = [f64; D];

/// The zero vector.
#[inline(always)]
pub fn zero<const D: usize>() -> Vector<D> {
    [0.0; D]
}

/// `a - b`.
#[inline(always)]
pub fn sub<const D: usize>(a: &Vector<D>, b: &Vector<D>) -> Vector<D> {
    let mut r = [0.0; D];
    for k in 0..D {
        r[k] = a[k] - b[k];
    }
    r
}

/// `a + s * b`.
#[inline(always)]
pub fn axpy<const D: usize>(a: &Vector<D>, s: f64, b: &Vector<D>) -> Vector<D> {
    let mut r = *a;
    for k in 0..D {
        r[k] += s * b[k];
    }
    r
}

/// `a += s * b` in place.
#[inline(always)]
pub fn add_scaled<const D: usize>(a: &mut Vector<D>, s: f64, b: &Vector<D>) {
    for k in 0..D {
        a[k] += s * b[k];
    }
}

/// Dot product.
#[inline(always)]
pub fn dot<const D: usize>(a: &Vector<D>, b: &Vector<D>) -> f64 {
    let mut s = 0.0;
    for k in 0..D {
        s += a[k] * b[k];
    }
    s
}

/// Squared Euclidean norm.
#[inline(always)]
pub fn norm2<const D: usize>(a: &Vector<D>) -> f64 {
    dot(a, a)
}

/// Euclidean norm.
#[inline(always)]
pub fn norm<const D: usize>(a: &Vector<D>) -> f64 {
    norm2(a).sqrt()
}

/// Gravity vector for a dimension: `(0, -g)` in 2-D, `(0, 0, -g)` in 3-D (the last axis is up).
pub fn gravity<const D: usize>(g: f64) -> Vector<D> {
    let mut v = [0.0; D];
    v[D - 1] = -g;
    v
}

/// Converts a 3-component array to `D` components, dropping the middle (y) axis in 2-D so
/// that scene files are always written as (x, y, z) with z up.
pub fn from_xyz<const D: usize>(p: [f64; 3]) -> Vector<D> {
    let mut v = [0.0; D];
    if D == 2 {
        v[0] = p[0];
        v[1] = p[2];
    } else {
        v.copy_from_slice(&p[..D]);
    }
    v
}

/// Pads a `D`-vector to (x, y, z) with z up (2-D: (x, 0, z)), for output files.
pub fn to_xyz<const D: usize>(v: &Vector<D>) -> [f64; 3] {
    if D == 2 {
        [v[0], 0.0, v[1]]
    } else {
        [v[0], v[1], v[2]]
    }
}

/// ⌊t⌋ without a libm call (the baseline x86-64 target has no rounding instruction, so
/// `f64::floor` is a function call): the same value as `f64::floor` for every finite t below
/// 2⁶³ in magnitude and for NaN; beyond ±2⁶³ it gives ±2⁶³ (a cell index clamps either way).
#[inline(always)]
pub fn floor_fast(t: f64) -> f64 {
    if t.is_nan() {
        return t;
    }
    let f = t as i64 as f64;
    if f > t {
        f - 1.0
    } else {
        f
    }
}

#[cfg(test)]
mod floor_tests {
    use super::floor_fast;

    /// The same as `f64::floor` on fractions, integers, halves, signed zeros, values beyond
    /// 2⁵³ and NaN.
    #[test]
    fn floor_fast_is_floor() {
        let mut v = vec![
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.0,
            -1.0,
            1e-300,
            -1e-300,
            2.0f64.powi(53) + 2.0,
        ];
        v.extend([
            -(2.0f64.powi(60)),
            123456.789,
            -123456.789,
            0.999999999999,
            -7.0000001,
        ]);
        for i in -2000..2000 {
            v.push(i as f64 * 0.37);
        }
        for t in v {
            assert_eq!(floor_fast(t), t.floor(), "{t}");
        }
        assert!(floor_fast(f64::NAN).is_nan());
    }
}
