//! Reading a DEM's band through GDAL: the geotransform, nodata, a window of its cells, and
//! the checks on the heights read.

use crate::io::error::InputError;
use crate::terrain::HeightField;
use gdal::Dataset;
use std::path::Path;

pub(super) fn unreadable(path: &Path, e: impl std::fmt::Display) -> InputError {
    InputError::Unreadable {
        what: "DEM",
        path: path.into(),
        message: e.to_string(),
    }
}

/// Reads band 1 of any GDAL raster as a height field in its own units, without a CRS (a lab
/// tank's bathymetry).
pub fn read_heightfield(path: &Path) -> Result<HeightField, InputError> {
    Ok(grid(path, &open(path)?, None)?.0)
}

pub(super) fn open(path: &Path) -> Result<Dataset, InputError> {
    if !path.exists() {
        return Err(InputError::Missing {
            what: "DEM",
            path: path.into(),
        });
    }
    let ds = Dataset::open(path).map_err(|e| unreadable(path, e))?;
    if ds.raster_count() == 0 {
        return Err(unreadable(path, "no raster band"));
    }
    Ok(ds)
}

/// Cells read beyond a window on each side, besides its margin: a bilinear sample at the
/// window's edge takes the next cell, and a cell's neighbours fill a hole.
const WINDOW_PAD: usize = 2;

/// Band 1 of `ds` as a height field: the whole raster, or only the cells over `window`
/// (xmin, ymin, xmax, ymax in the raster's own coordinates) plus [`WINDOW_PAD`] cells, read
/// through GDAL's windowed RasterIO. Returns it with the whole raster's extent (same
/// coordinates).
fn grid(
    path: &Path,
    ds: &Dataset,
    window: Option<[f64; 4]>,
) -> Result<(HeightField, [f64; 4]), InputError> {
    let w = Window::of(path, ds, window)?;
    Ok((w.read(path, ds, 0..w.rows.1 - w.rows.0, None)?, w.whole))
}

/// The cells of a raster a window covers.
struct Window {
    gt: [f64; 6],
    /// The raster's columns and rows.
    size: (usize, usize),
    /// The window's columns [c0, c1) from the west and rows [r0, r1) from the south.
    cols: (usize, usize),
    rows: (usize, usize),
    /// The raster's south edge, its own coordinates.
    y0: f64,
    /// The raster's extent, its own coordinates.
    whole: [f64; 4],
}

impl Window {
    fn of(path: &Path, ds: &Dataset, window: Option<[f64; 4]>) -> Result<Self, InputError> {
        let gt = ds
            .geo_transform()
            .map_err(|e| unreadable(path, format!("no geotransform ({e})")))?;
        if gt[2] != 0.0 || gt[4] != 0.0 {
            return Err(InputError::Rotated {
                path: path.into(),
                gt,
            });
        }
        let band = ds.rasterband(1).map_err(|e| unreadable(path, e))?;
        let (nx, ny) = band.size();
        let (dx, dy) = (gt[1], gt[5].abs());
        let y0 = if gt[5] < 0.0 {
            gt[3] - ny as f64 * dy
        } else {
            gt[3]
        };
        let whole = [gt[0], y0, gt[0] + nx as f64 * dx, y0 + ny as f64 * dy];
        let span = |lo: f64, hi: f64, o: f64, d: f64, n: usize| {
            let a = ((lo - o) / d).floor() - WINDOW_PAD as f64;
            let b = ((hi - o) / d).ceil() + WINDOW_PAD as f64;
            let (a, b) = (a.clamp(0.0, n as f64), b.clamp(0.0, n as f64));
            (a as usize, (b as usize).max(a as usize))
        };
        let (cols, rows) = match window {
            Some(w) => (
                span(w[0], w[2], gt[0], dx, nx),
                span(w[1], w[3], y0, dy, ny),
            ),
            None => ((0, nx), (0, ny)),
        };
        Ok(Self {
            gt,
            size: (nx, ny),
            cols,
            rows,
            y0,
            whole,
        })
    }

    /// The rows `rows` of the window (from its south row), of its columns `cols` (from its
    /// west column; all if none), as a height field, read in bands of about 8 MiB: GDAL's
    /// buffer holds one band, not a second copy of the window (a window of 10 M cells held
    /// 164 MB for its 82 MB of heights).
    fn read(
        &self,
        path: &Path,
        ds: &Dataset,
        rows: std::ops::Range<usize>,
        cols: Option<std::ops::Range<usize>>,
    ) -> Result<HeightField, InputError> {
        let band = ds.rasterband(1).map_err(|e| unreadable(path, e))?;
        let nodata = band.no_data_value();
        let north_up = self.gt[5] < 0.0;
        let cols = cols.unwrap_or(0..self.cols.1 - self.cols.0);
        let c0 = (self.cols.0 + cols.start).min(self.cols.1);
        let wx = (self.cols.0 + cols.end).clamp(c0, self.cols.1) - c0;
        let r0 = (self.rows.0 + rows.start).min(self.rows.1);
        let r1 = (self.rows.0 + rows.end).clamp(r0, self.rows.1);
        let wy = r1 - r0;
        // GDAL counts rows from the top line of the file.
        let top = if north_up { self.size.1 - r1 } else { r0 };
        let mut z = vec![f64::NAN; wx * wy];
        let band_rows = ((8 << 20) / (8 * wx.max(1))).clamp(1, wy.max(1));
        let mut done = 0;
        while wx > 0 && done < wy {
            let n = band_rows.min(wy - done);
            let buf = band
                .read_as::<f64>((c0 as isize, (top + done) as isize), (wx, n), (wx, n), None)
                .map_err(|e| unreadable(path, e))?;
            let data = buf.data();
            for r in 0..n {
                // Row `done + r` of the read from the file's top line.
                let j = if north_up {
                    wy - 1 - done - r
                } else {
                    done + r
                };
                for i in 0..wx {
                    let v = data[r * wx + i];
                    let hole = !v.is_finite() || nodata.is_some_and(|nd| v == nd);
                    z[j * wx + i] = if hole { f64::NAN } else { v };
                }
            }
            done += n;
        }
        Ok(HeightField {
            x0: self.gt[0],
            y0: self.y0,
            col0: c0,
            row0: r0,
            dx: self.gt[1],
            dy: self.gt[5].abs(),
            nx: wx,
            ny: wy,
            z,
        })
    }
}

/// The heights of `t`'s raster (opened as `ds`) over the window `w` (local m): checked,
/// node-registered values moved half a cell, in local coordinates (`o`, the scene's origin,
/// subtracted); with the raster's whole extent (local m).
pub(super) fn heights(
    t: &crate::scene::TerrainSpec,
    ds: &Dataset,
    o: [f64; 2],
    w: [f64; 4],
) -> Result<(HeightField, [f64; 4]), InputError> {
    heights_rows(t, ds, o, w, None, None).map(|(hf, whole, _)| (hf, whole))
}

/// [`heights`] of the rows `rows` of the window only (from its south row; all if none) and
/// of its columns `cols` (from its west column; all if none), with the count of the
/// window's rows.
pub(super) fn heights_rows(
    t: &crate::scene::TerrainSpec,
    ds: &Dataset,
    o: [f64; 2],
    w: [f64; 4],
    rows: Option<std::ops::Range<usize>>,
    cols: Option<std::ops::Range<usize>>,
) -> Result<(HeightField, [f64; 4], usize), InputError> {
    // Only the cells the scene samples are read: a city's DEM tile may be many times the
    // tank (local window → the raster's coordinates, node-registered values half a cell on).
    let half = if t.nodes { 0.5 } else { 0.0 };
    let gt = ds
        .geo_transform()
        .unwrap_or([0.0, 1.0, 0.0, 0.0, 0.0, -1.0]);
    let (sx, sy) = (half * gt[1], half * gt[5].abs());
    let window = [
        w[0] + o[0] + sx,
        w[1] + o[1] + sy,
        w[2] + o[0] + sx,
        w[3] + o[1] + sy,
    ];
    let win = Window::of(&t.raster, ds, Some(window))?;
    let n = win.rows.1 - win.rows.0;
    let mut hf = win.read(&t.raster, ds, rows.unwrap_or(0..n), cols)?;
    let whole = win.whole;
    let whole = [
        whole[0] - sx - o[0],
        whole[1] - sy - o[1],
        whole[2] - sx - o[0],
        whole[3] - sy - o[1],
    ];
    check_heights(&t.raster, &hf)?;
    if t.nodes {
        hf.x0 -= 0.5 * hf.dx;
        hf.y0 -= 0.5 * hf.dy;
    }
    // Local coordinates: the scene's origin subtracted.
    hf.x0 -= o[0];
    hf.y0 -= o[1];
    Ok((hf, whole, n))
}

/// Largest |height| taken as terrain, m: deeper than any ocean trench, higher than any
/// mountain (a ±1e30 block is a nodata value GDAL was not told of).
pub const MAX_ABS_HEIGHT: f64 = 12_000.0;

/// Refuses heights no terrain has (the first one named with its cell).
fn check_heights(path: &Path, hf: &HeightField) -> Result<(), InputError> {
    match hf
        .z
        .iter()
        .position(|v| v.is_finite() && v.abs() > MAX_ABS_HEIGHT)
    {
        Some(k) => Err(InputError::Field {
            path: path.into(),
            field: format!(
                "band 1, cell (column {}, row {} from the south)",
                hf.col0 + k % hf.nx,
                hf.row0 + k / hf.nx
            ),
            value: format!("{:e}", hf.z[k]),
            expected: format!("a height within ±{MAX_ABS_HEIGHT} m (or the raster's nodata value)"),
        }),
        None => Ok(()),
    }
}

/// Refuses a raster whose extent `whole` (local coordinates) does not cover the tank's plan;
/// returns the nodata cells of `hf` under the tank and the cells there.
pub(super) fn covers(
    path: &Path,
    hf: &HeightField,
    whole: [f64; 4],
    lo: [f64; 3],
    hi: [f64; 3],
) -> Result<(usize, usize), InputError> {
    let [wx0, wy0, x1, y1] = whole;
    let tol = 0.5 * hf.dx.max(hf.dy);
    if lo[0] < wx0 - tol || hi[0] > x1 + tol || lo[1] < wy0 - tol || hi[1] > y1 + tol {
        return Err(InputError::Field {
            path: path.into(),
            field: "extent".into(),
            value: format!("x {wx0} .. {x1}, y {wy0} .. {y1} (scene coordinates)"),
            expected: format!(
                "a raster covering the tank's plan x {} .. {}, y {} .. {} (check the scene's \
                 origin and the raster's CRS)",
                lo[0], hi[0], lo[1], hi[1]
            ),
        });
    }
    // The cell of the window holding a coordinate, counted in the whole raster's cells.
    let col = |x: f64, d: f64, x0: f64, first: usize, n: usize| {
        ((((x - x0) / d).floor().max(0.0) as usize).max(first) - first).min(n - 1)
    };
    let (i0, i1) = (
        col(lo[0], hf.dx, hf.x0, hf.col0, hf.nx),
        col(hi[0], hf.dx, hf.x0, hf.col0, hf.nx),
    );
    let (j0, j1) = (
        col(lo[1], hf.dy, hf.y0, hf.row0, hf.ny),
        col(hi[1], hf.dy, hf.y0, hf.row0, hf.ny),
    );
    let mut holes = 0;
    for j in j0..=j1 {
        for i in i0..=i1 {
            holes += usize::from(!hf.z[j * hf.nx + i].is_finite());
        }
    }
    Ok((holes, (i1 - i0 + 1) * (j1 - j0 + 1)))
}

/// Writes a north-up Float32 GeoTIFF (tiled, no CRS) of `z(x, y)` at the cell centres of an
/// `n.0` × `n.1` grid of `cell` m from the south-west corner (`x0`, `y0`): a DEM tile for
/// the terrain-read benchmark.
pub fn write_tile(
    path: &Path,
    x0: f64,
    y0: f64,
    cell: f64,
    n: (usize, usize),
    z: impl Fn(f64, f64) -> f32,
) -> Result<(), String> {
    let err = |e: gdal::errors::GdalError| format!("{}: {e}", path.display());
    let drv = gdal::DriverManager::get_driver_by_name("GTiff").map_err(err)?;
    let opts = gdal::raster::RasterCreationOptions::from_iter(["TILED=YES"]);
    let mut ds = drv
        .create_with_band_type_with_options::<f32, _>(path, n.0, n.1, 1, &opts)
        .map_err(err)?;
    let top = y0 + n.1 as f64 * cell;
    ds.set_geo_transform(&[x0, cell, 0.0, top, 0.0, -cell])
        .map_err(err)?;
    let mut band = ds.rasterband(1).map_err(err)?;
    // Row by row from the north: the tile is never whole in memory.
    for r in 0..n.1 {
        let y = top - (r as f64 + 0.5) * cell;
        let row: Vec<f32> = (0..n.0)
            .map(|i| z(x0 + (i as f64 + 0.5) * cell, y))
            .collect();
        let mut buf = gdal::raster::Buffer::new((n.0, 1), row);
        band.write((0, r as isize), (n.0, 1), &mut buf)
            .map_err(err)?;
    }
    Ok(())
}
