//! The bounds of a point set, and the O(N²) oracle the tests check the search against.

use crate::math::{norm2, sub, Vector};
use rayon::prelude::*;

/// Axis-aligned bounds (min, max) of a point set; (0, 0) for an empty set.
pub fn bounds<const D: usize>(pos: &[Vector<D>]) -> (Vector<D>, Vector<D>) {
    if pos.is_empty() {
        return ([0.0; D], [0.0; D]);
    }
    pos.par_iter()
        .fold(
            || ([f64::INFINITY; D], [f64::NEG_INFINITY; D]),
            |(mut lo, mut hi), p| {
                for k in 0..D {
                    lo[k] = lo[k].min(p[k]);
                    hi[k] = hi[k].max(p[k]);
                }
                (lo, hi)
            },
        )
        .reduce(
            || ([f64::INFINITY; D], [f64::NEG_INFINITY; D]),
            |(mut lo, mut hi), (a, b)| {
                for k in 0..D {
                    lo[k] = lo[k].min(a[k]);
                    hi[k] = hi[k].max(b[k]);
                }
                (lo, hi)
            },
        )
}

/// O(N²) oracle: indices `j` with `|x_i − x_j| < radius`, sorted.
pub fn brute_force<const D: usize>(pos: &[Vector<D>], i: usize, radius: f64) -> Vec<usize> {
    (0..pos.len())
        .filter(|&j| norm2(&sub(&pos[i], &pos[j])) < radius * radius)
        .collect()
}
