//! The nodata fill of a window that is scanned by bands and never held whole: the holes are
//! 4-connected components, and [`crate::terrain::HeightField::fill_holes`] fills each one
//! from its own ring of valid cells inward, pass by pass, so a component filled alone in the
//! box around it (one cell wider each way) takes the whole window's fill bit for bit (the
//! other holes in that box are never a neighbour of its cells: they are set to a dummy
//! height there).

use crate::io::error::InputError;
use crate::terrain::HeightField;
use std::ops::Range;

/// Filled cells: (column, row) of the raster and height, m.
pub(super) type Filled = Vec<([usize; 2], f64)>;

/// The heights the whole window's fill gives `holes` ((column, row) of the raster, in row
/// order from the south, each row from the west) of the window with grid `shape`, reading
/// the box around each component with `read(rows, cols)` (the window's rows and columns
/// from its south-west cell). None when those boxes hold more than a quarter of the window:
/// the caller then reads it whole.
pub(super) fn fill_components(
    holes: &[[usize; 2]],
    shape: &HeightField,
    read: impl Fn(Range<usize>, Range<usize>) -> Result<HeightField, InputError>,
) -> Result<Option<Filled>, InputError> {
    let key = |c: &[usize; 2]| (c[1], c[0]);
    let find_at = |c: [usize; 2]| holes.binary_search_by_key(&key(&c), key).ok();
    let mut parent: Vec<usize> = (0..holes.len()).collect();
    fn root(p: &mut [usize], mut a: usize) -> usize {
        while p[a] != a {
            p[a] = p[p[a]];
            a = p[a];
        }
        a
    }
    for (k, &[i, j]) in holes.iter().enumerate() {
        for n in [find_at([i + 1, j]), find_at([i, j + 1])]
            .into_iter()
            .flatten()
        {
            let (a, b) = (root(&mut parent, k), root(&mut parent, n));
            parent[a.max(b)] = a.min(b);
        }
    }
    // Each component's cells (in the holes' order) and box, in cells of the window.
    let label: Vec<usize> = (0..holes.len()).map(|k| root(&mut parent, k)).collect();
    let mut comps: std::collections::BTreeMap<usize, Vec<usize>> = Default::default();
    for (k, &l) in label.iter().enumerate() {
        comps.entry(l).or_default().push(k);
    }
    let (nx, ny) = (shape.nx, shape.ny);
    let boxes: Vec<(Range<usize>, Range<usize>)> = comps
        .values()
        .map(|cells| {
            let at = |k: usize| [holes[k][0] - shape.col0, holes[k][1] - shape.row0];
            let (mut lo, mut hi) = ([usize::MAX; 2], [0; 2]);
            for &k in cells {
                let c = at(k);
                (lo, hi) = (
                    [lo[0].min(c[0]), lo[1].min(c[1])],
                    [hi[0].max(c[0]), hi[1].max(c[1])],
                );
            }
            let span = |a: usize, b: usize, n: usize| a.saturating_sub(1)..(b + 2).min(n);
            (span(lo[1], hi[1], ny), span(lo[0], hi[0], nx))
        })
        .collect();
    let area: usize = boxes.iter().map(|(r, c)| r.len() * c.len()).sum();
    if 4 * area > nx * ny {
        return Ok(None);
    }
    let mut filled = Vec::with_capacity(holes.len());
    for (cells, (rows, cols)) in comps.values().zip(boxes) {
        let mut b = read(rows, cols)?;
        let mine = |c: [usize; 2]| find_at(c).is_some_and(|k| label[k] == label[cells[0]]);
        for jj in 0..b.ny {
            for ii in 0..b.nx {
                let v = &mut b.z[jj * b.nx + ii];
                if !v.is_finite() && !mine([b.col0 + ii, b.row0 + jj]) {
                    *v = 0.0;
                }
            }
        }
        if b.fill_holes().is_none() {
            return Err(InputError::Unreadable {
                what: "DEM",
                path: "<window>".into(),
                message: "no valid height to fill nodata from".into(),
            });
        }
        for &k in cells {
            let [i, j] = holes[k];
            filled.push((holes[k], b.z[(j - b.row0) * b.nx + i - b.col0]));
        }
    }
    filled.sort_by_key(|(c, _)| key(c));
    Ok(Some(filled))
}
