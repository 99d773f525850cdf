//! Buildings that a raster already holds as raised blocks (the Seaside basin's town model):
//! the ground is the raster's morphological opening over a square of `max_width` (a minimum
//! then a maximum filter, each separable and O(1) per cell with a monotone queue), a cell
//! standing `min_height` or more above it is a building cell, and each 4-connected set of
//! such cells is one building, if it fits in `max_width` both ways and fills at least half of
//! its bounding box. Its plan is the convex hull of its cells' corners (the town model's
//! blocks are rectangles), its base the lowest ground under it. The heights stay the
//! raster's: these buildings only name the solids for the loads and the maps.

use super::HeightField;
use std::collections::VecDeque;

/// One raised block.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RaisedBlock {
    /// Name: `block k` (1-based, in order of the first cell from the south-west).
    pub label: String,
    /// Plan: the convex hull of the cells' corners, local m, anticlockwise.
    pub ring: Vec<[f64; 2]>,
    /// Lowest ground under the block, m.
    pub base: f64,
    /// Highest rise above the ground, m.
    pub height: f64,
}

/// The raised blocks of a height field and the block of each cell.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RaisedBlocks {
    /// The blocks; block id k (1-based) is `blocks[k − 1]`.
    pub blocks: Vec<RaisedBlock>,
    /// Per row of the field's window (from the south), the runs [i0, i1) of its cells under
    /// one block and the block's id (cells of none: ground). Runs, not a grid of the
    /// window, so that rank 0 can send them to every rank that reads the heights by bands.
    pub runs: Vec<Vec<(u32, u32, u32)>>,
    /// The field's grid: x0, y0, dx, dy (local m: the whole raster's origin) and the window's
    /// nx, ny.
    pub grid: ([f64; 4], [usize; 2]),
    /// The window's first column and row in the raster ([`HeightField::col0`], `row0`).
    pub offset: [usize; 2],
}

impl RaisedBlocks {
    /// The block under (x, y), local m (0: none).
    pub fn at(&self, x: f64, y: f64) -> u32 {
        let ([x0, y0, dx, dy], [nx, ny]) = self.grid;
        let [c0, r0] = self.offset;
        let (i, j) = ((x - x0) / dx, (y - y0) / dy);
        if i < c0 as f64 || j < r0 as f64 || i as usize >= c0 + nx || j as usize >= r0 + ny {
            return 0;
        }
        let (i, row) = ((i as usize - c0) as u32, &self.runs[j as usize - r0]);
        let k = row.partition_point(|r| r.1 <= i);
        row.get(k).filter(|r| r.0 <= i).map_or(0, |r| r.2)
    }
}

/// Sliding minimum (`max` false) or maximum over windows of `w` cells centred on each
/// element of `v` (clipped at the ends).
fn slide(v: &[f64], w: usize, max: bool, out: &mut [f64]) {
    let half = w / 2;
    let better = |a: f64, b: f64| if max { a >= b } else { a <= b };
    let mut q: VecDeque<usize> = VecDeque::new();
    let n = v.len();
    let mut next = 0;
    for (i, o) in out.iter_mut().enumerate() {
        while next < n && next <= i + half {
            while q.back().is_some_and(|&b| better(v[next], v[b])) {
                q.pop_back();
            }
            q.push_back(next);
            next += 1;
        }
        while q.front().is_some_and(|&f| f + half < i) {
            q.pop_front();
        }
        *o = v[q[0]];
    }
}

/// A square filter of `w` cells: rows, then columns.
fn filter2(z: &[f64], nx: usize, ny: usize, w: usize, max: bool) -> Vec<f64> {
    let mut rows = vec![0.0; z.len()];
    for j in 0..ny {
        slide(
            &z[j * nx..(j + 1) * nx],
            w,
            max,
            &mut rows[j * nx..(j + 1) * nx],
        );
    }
    let (mut col, mut out_col) = (vec![0.0; ny], vec![0.0; ny]);
    let mut out = vec![0.0; z.len()];
    for i in 0..nx {
        (0..ny).for_each(|j| col[j] = rows[j * nx + i]);
        slide(&col, w, max, &mut out_col);
        (0..ny).for_each(|j| out[j * nx + i] = out_col[j]);
    }
    out
}

/// The blocks of `hf` rising `min_height` m or more above its opening over `max_width` m, of
/// the cells whose centre lies in `window` (xmin, ymin, xmax, ymax; local m: the tank's plan);
/// blocks of fewer than 4 cells are noise and stay ground.
pub fn raised_blocks(
    hf: &HeightField,
    min_height: f64,
    max_width: f64,
    window: [f64; 4],
) -> RaisedBlocks {
    let (nx, ny) = (hf.nx, hf.ny);
    let w = ((max_width / hf.dx.min(hf.dy)).ceil() as usize).max(1) | 1;
    let ground = filter2(&filter2(&hf.z, nx, ny, w, false), nx, ny, w, true);
    let inside = |k: usize| {
        let (x, y) = (hf.centre_x(k % nx), hf.centre_y(k / nx));
        x >= window[0] && x <= window[2] && y >= window[1] && y <= window[3]
    };
    let raised: Vec<bool> = (0..nx * ny)
        .map(|k| inside(k) && hf.z[k] - ground[k] >= min_height)
        .collect();
    let mut cell = vec![0u32; nx * ny];
    let mut blocks = Vec::new();
    let mut stack = Vec::new();
    for start in 0..nx * ny {
        if !raised[start] || cell[start] != 0 {
            continue;
        }
        let id = blocks.len() as u32 + 1;
        let mut members = Vec::new();
        cell[start] = id;
        stack.push(start);
        while let Some(k) = stack.pop() {
            members.push(k);
            for n in super::neighbours4(k, nx, ny) {
                if raised[n] && cell[n] == 0 {
                    cell[n] = id;
                    stack.push(n);
                }
            }
        }
        // A building fits in `max_width` both ways and fills half its box: a longer raised
        // strip (a seawall, a kerb, a ridge the opening leaves) or a cluster joined at the
        // corners is not one.
        let span = |f: &dyn Fn(usize) -> usize, step: f64| {
            let (a, b) = members
                .iter()
                .fold((usize::MAX, 0), |(a, b), &k| (a.min(f(k)), b.max(f(k))));
            ((b - a + 1) as f64 * step, b - a + 1)
        };
        let ((wx, nxs), (wy, nys)) = (span(&|k| k % nx, hf.dx), span(&|k| k / nx, hf.dy));
        let full = members.len() as f64 / (nxs * nys) as f64;
        if members.len() < 4 || wx > max_width || wy > max_width || full < 0.5 {
            members.iter().for_each(|&k| cell[k] = u32::MAX);
            continue;
        }
        let corners: Vec<geo::Coord<f64>> = members
            .iter()
            .flat_map(|&k| {
                let (x, y) = (hf.edge_x(k % nx), hf.edge_y(k / nx));
                [
                    (x, y),
                    (x + hf.dx, y),
                    (x, y + hf.dy),
                    (x + hf.dx, y + hf.dy),
                ]
                .map(|(x, y)| geo::coord! { x: x, y: y })
            })
            .collect();
        let hull = geo::ConvexHull::convex_hull(&geo::MultiPoint::from(corners));
        let mut ring: Vec<[f64; 2]> = hull.exterior().points().map(|p| [p.x(), p.y()]).collect();
        ring.pop();
        blocks.push(RaisedBlock {
            label: format!("block {id}"),
            ring,
            base: members
                .iter()
                .map(|&k| ground[k])
                .fold(f64::INFINITY, f64::min),
            height: members
                .iter()
                .map(|&k| hf.z[k] - ground[k])
                .fold(0.0, f64::max),
        });
    }
    // Noise cells back to ground; ids stay dense because noise never took a block's place.
    cell.iter_mut()
        .filter(|c| **c == u32::MAX)
        .for_each(|c| *c = 0);
    let runs = cell
        .chunks(nx.max(1))
        .map(|row| {
            let mut out = Vec::new();
            let mut i = 0;
            while i < row.len() {
                let (id, a) = (row[i], i);
                while i < row.len() && row[i] == id {
                    i += 1;
                }
                if id != 0 {
                    out.push((a as u32, i as u32, id));
                }
            }
            out
        })
        .collect();
    RaisedBlocks {
        blocks,
        runs,
        grid: ([hf.x0, hf.y0, hf.dx, hf.dy], [nx, ny]),
        offset: [hf.col0, hf.row0],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_blocks_on_a_slope_are_found_and_the_slope_is_not() {
        // A 1:20 slope, 0.02 m cells, with a 0.2 × 0.1 m block 0.08 m high and a 0.1 m cube.
        let (nx, ny, d) = (100, 60, 0.02);
        let mut z: Vec<f64> = (0..nx * ny).map(|k| 0.05 * (k % nx) as f64 * d).collect();
        let mut raise = |i0: usize, j0: usize, wi: usize, wj: usize, h: f64| {
            for j in j0..j0 + wj {
                for i in i0..i0 + wi {
                    z[j * nx + i] += h;
                }
            }
        };
        raise(10, 10, 10, 5, 0.08);
        raise(60, 30, 5, 5, 0.1);
        // One raised cell is noise; a strip 0.8 m long (longer than the widest building) and
        // an L (half its box) are not buildings either.
        raise(40, 50, 1, 1, 0.2);
        raise(5, 45, 40, 2, 0.1);
        raise(80, 5, 12, 2, 0.1);
        raise(80, 7, 2, 10, 0.1);
        let hf = HeightField::whole(0.0, 0.0, d, d, nx, ny, z);
        let r = raised_blocks(&hf, 0.03, 0.5, [0.0, 0.0, 2.0, 1.2]);
        assert_eq!(r.blocks.len(), 2, "{:?}", r.blocks);
        assert_eq!(r.at(0.25, 0.25), 1);
        assert_eq!(r.at(1.25, 0.65), 2);
        assert_eq!(r.at(0.81, 1.01), 0);
        let b = &r.blocks[0];
        assert!((b.height - 0.08).abs() < 1e-9, "{b:?}");
        // The hull of the cells: the block's own rectangle, 0.2 × 0.1 m from (0.2, 0.2).
        let xs: Vec<f64> = b.ring.iter().map(|p| p[0]).collect();
        let ys: Vec<f64> = b.ring.iter().map(|p| p[1]).collect();
        let span = |v: &[f64]| {
            v.iter().cloned().fold(f64::MIN, f64::max) - v.iter().cloned().fold(f64::MAX, f64::min)
        };
        assert!(
            (span(&xs) - 0.2).abs() < 1e-9 && (span(&ys) - 0.1).abs() < 1e-9,
            "{b:?}"
        );
        // Its base: the slope's height at its west edge.
        assert!((b.base - 0.05 * 0.2).abs() < 0.05 * 0.02 + 1e-9, "{b:?}");
    }
}
