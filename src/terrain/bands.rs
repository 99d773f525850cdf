//! Where a pass of the column builder reads the ground ([`Ground`]): a height field held
//! whole, or the raster's window read a band of rows at a time as the
//! pass goes north ([`Bands`]), so that the process making the census never holds the
//! whole window (docs/decisions.md "Scaling model"). Every pass reads the rows from the
//! south, so a pass reads each band once.

use super::HeightField;
use std::ops::Range;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

/// Reads the rows `rows` (counted from the window's south row) of a raster's window, every
/// column of it, as the whole window's read gives them; or says why it cannot.
pub type RowRead = dyn Fn(Range<usize>) -> Result<HeightField, String> + Send + Sync;

/// The ground a pass samples.
#[derive(Clone, Copy)]
pub enum Ground<'a> {
    /// A field held in memory (the whole window, or a part a pass stays within).
    Field(&'a HeightField),
    /// The window read by bands as the pass needs them.
    Bands(&'a Bands),
}

impl<'a> From<&'a HeightField> for Ground<'a> {
    fn from(f: &'a HeightField) -> Self {
        Ground::Field(f)
    }
}

impl<'a> From<&'a Bands> for Ground<'a> {
    fn from(b: &'a Bands) -> Self {
        Ground::Bands(b)
    }
}

/// A field [`Ground::at`] gives: borrowed, or a band shared with the reader.
pub enum Held<'a> {
    /// The whole field.
    Borrowed(&'a HeightField),
    /// A band of it.
    Band(Arc<HeightField>),
}

impl std::ops::Deref for Held<'_> {
    type Target = HeightField;
    fn deref(&self) -> &HeightField {
        match self {
            Held::Borrowed(f) => f,
            Held::Band(b) => b,
        }
    }
}

impl<'a> Ground<'a> {
    /// A field that samples every point of the row at `y` (m) with the whole window's
    /// bits: the field itself, or the band that holds the cells around `y`.
    pub fn at(&self, y: f64) -> Held<'a> {
        match *self {
            Ground::Field(f) => Held::Borrowed(f),
            Ground::Bands(b) => Held::Band(b.at(y)),
        }
    }

    /// Bilinear height at (x, y), m ([`HeightField::sample`]).
    pub fn sample(&self, x: f64, y: f64) -> f64 {
        self.at(y).sample(x, y)
    }
}

/// A raster's window over the tank, read a band of rows at a time: [`Bands::at`] keeps
/// the band that holds the rows around the last row asked for and reads the next one when a
/// row beyond it is asked for. A read that fails is kept ([`Bands::error`]) and its rows
/// read as nodata (NaN), so that a pass ends and its caller refuses the result.
pub struct Bands {
    /// The window's grid, without heights (its `z` is empty).
    shape: HeightField,
    /// Rows per band (at least four).
    rows: usize,
    read: Arc<RowRead>,
    held: Mutex<Option<Arc<HeightField>>>,
    error: Mutex<Option<String>>,
    reads: AtomicUsize,
}

impl std::fmt::Debug for Bands {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "Bands({} × {} cells, {} rows a band)",
            self.shape.nx, self.shape.ny, self.rows
        )
    }
}

impl Bands {
    /// The window of grid `shape` (its heights are not used), read `rows` rows at a time
    /// (default for a caller: about 8 MiB of heights, `(8 << 20) / (8 · nx)`) by `read`.
    pub fn new(shape: &HeightField, rows: usize, read: Arc<RowRead>) -> Self {
        Self {
            shape: HeightField {
                z: Vec::new(),
                ..shape.clone()
            },
            rows: rows.max(4),
            read,
            held: Mutex::new(None),
            error: Mutex::new(None),
            reads: AtomicUsize::new(0),
        }
    }

    /// The first read that failed, if one did.
    pub fn error(&self) -> Option<String> {
        self.error.lock().ok().and_then(|e| e.clone())
    }

    /// Bands read so far.
    pub fn reads(&self) -> usize {
        self.reads.load(Ordering::Relaxed)
    }

    /// The band holding the rows a bilinear sample at `y` (m) reads, one row beyond each
    /// way: the held one, or the one read from a row below them.
    pub fn at(&self, y: f64) -> Arc<HeightField> {
        let s = &self.shape;
        let ny = s.ny.max(1);
        // The window's row (from its south row) of the sample's lower cell.
        let f = ((y - s.y0) / s.dy - 0.5 - s.row0 as f64).floor();
        let j = if f.is_finite() {
            f.clamp(0.0, (ny - 1) as f64) as usize
        } else {
            0
        };
        let need = j.saturating_sub(1)..(j + 3).min(ny);
        let mut held = self.held.lock().unwrap_or_else(|p| p.into_inner());
        if let Some(b) = held.as_ref() {
            let have = b.row0 - s.row0..b.row0 - s.row0 + b.ny;
            if have.start <= need.start && have.end >= need.end {
                return b.clone();
            }
        }
        let rows = need.start..(need.start + self.rows).min(ny).max(need.end);
        self.reads.fetch_add(1, Ordering::Relaxed);
        let band = match (self.read)(rows.clone()) {
            Ok(b) if b.nx == s.nx && b.row0 == s.row0 + rows.start && b.ny == rows.len() => b,
            Ok(b) => self.failed(
                rows.clone(),
                format!(
                    "a band of {} × {} cells from row {} where {} × {} from row {} was asked for",
                    b.nx,
                    b.ny,
                    b.row0,
                    s.nx,
                    rows.len(),
                    s.row0 + rows.start
                ),
            ),
            Err(e) => self.failed(rows.clone(), e),
        };
        let band = Arc::new(band);
        *held = Some(band.clone());
        band
    }

    /// Keeps the first error and gives the rows as nodata.
    fn failed(&self, rows: Range<usize>, why: String) -> HeightField {
        let mut e = self.error.lock().unwrap_or_else(|p| p.into_inner());
        e.get_or_insert(why);
        HeightField {
            row0: self.shape.row0 + rows.start,
            ny: rows.len(),
            z: vec![f64::NAN; self.shape.nx * rows.len()],
            ..self.shape.clone()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn field(nx: usize, ny: usize) -> HeightField {
        let z = (0..nx * ny)
            .map(|c| ((c % nx) as f64 * 0.37).sin() + (c / nx) as f64 * 0.11)
            .collect();
        HeightField {
            col0: 3,
            row0: 5,
            ..HeightField::whole(-2.0, 1.0, 0.5, 0.25, nx, ny, z)
        }
    }

    fn bands_of(f: &HeightField, rows: usize) -> Bands {
        let w = f.clone();
        let read = Arc::new(move |r: Range<usize>| {
            Ok(HeightField {
                row0: w.row0 + r.start,
                ny: r.len(),
                z: w.z[r.start * w.nx..r.end * w.nx].to_vec(),
                ..w.clone()
            })
        });
        Bands::new(f, rows, read)
    }

    /// Every point sampled through the bands, row by row from the south and across the
    /// window's edges, has the whole field's bits; a pass reads each band once.
    #[test]
    fn bands_sample_as_the_whole_field() {
        let f = field(17, 40);
        let b = bands_of(&f, 6);
        let g = Ground::Bands(&b);
        let [x0, y0, x1, y1] = f.extent();
        for pass in 0..2 {
            for k in 0..=200 {
                let y = y0 - 0.3 + (y1 - y0 + 0.6) * k as f64 / 200.0;
                for m in 0..=20 {
                    let x = x0 - 0.2 + (x1 - x0 + 0.4) * m as f64 / 20.0;
                    assert_eq!(
                        g.sample(x, y).to_bits(),
                        f.sample(x, y).to_bits(),
                        "{x} {y}"
                    );
                }
            }
            // Bands of 6 rows, each new one from a row under the last asked: 40 rows in
            // at most 40 / (6 − 3) bands.
            assert!(b.reads() <= (pass + 1) * 14, "{} reads", b.reads());
        }
        assert!(b.error().is_none());
    }

    /// A read that fails is kept and its rows are nodata.
    #[test]
    fn a_failed_read_is_kept() {
        let f = field(5, 10);
        let read = Arc::new(|_: Range<usize>| Err("gone".to_string()));
        let b = Bands::new(&f, 4, read);
        assert!(Ground::Bands(&b).sample(0.0, 2.0).is_nan());
        assert_eq!(b.error().as_deref(), Some("gone"));
    }
}
