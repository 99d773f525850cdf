//! The maximum run-up line: per row of width d across the tank (y), the farthest point
//! towards +x that connected (not isolated) fluid reached over the run, sampled with the
//! probes, and the elevation of the ground there (the particle's z − d/2). Written to
//! `runup_line.csv` at the end of a run of a scene with `runup_line = true`.

use crate::particles::ParticleKind;
use crate::solve::Simulation;
use std::io::Write;
use std::path::Path;

/// The farthest wet point per row.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct RunupLine {
    y0: f64,
    d: f64,
    /// Per row: farthest x (m) and the ground z there (m); −∞ = never wet.
    pub reach: Vec<(f64, f64)>,
}

impl RunupLine {
    /// Rows of width `d` (m) from `y0` to `y1` (m); one row in 2-D.
    pub fn new(y0: f64, y1: f64, d: f64, dim: usize) -> Self {
        let n = if dim == 2 {
            1
        } else {
            ((y1 - y0) / d).ceil().max(1.0) as usize
        };
        Self {
            y0,
            d,
            reach: vec![(f64::NEG_INFINITY, f64::NEG_INFINITY); n],
        }
    }

    /// y of the centre of row j, m.
    pub fn y(&self, j: usize) -> f64 {
        self.y0 + (j as f64 + 0.5) * self.d
    }

    /// Takes in the fluid this rank owns now.
    pub fn sample<const D: usize>(&mut self, sim: &Simulation<D>) {
        let core = sim.scheme.core();
        let nmin = (0.3 * core.lattice_neighbours() as f64) as u16;
        for i in 0..sim.ps.len() {
            if sim.ps.kind[i] != ParticleKind::Fluid
                || core.is_ghost(i)
                || core.neighbours.get(i).is_some_and(|&n| n < nmin)
            {
                continue;
            }
            let p = &sim.ps.pos[i];
            let j = if D == 3 {
                (((p[1] - self.y0) / self.d).floor().max(0.0) as usize).min(self.reach.len() - 1)
            } else {
                0
            };
            if p[0] > self.reach[j].0 {
                self.reach[j] = (p[0], p[D - 1] - 0.5 * self.d);
            }
        }
    }

    /// The line over all ranks (collective in a decomposed run).
    pub fn combine<const D: usize>(&self, sim: &Simulation<D>) -> Vec<(f64, f64)> {
        let mut x: Vec<f64> = self.reach.iter().map(|r| r.0).collect();
        if let Some(dd) = &sim.dist {
            dd.comm().max_f64(&mut x);
        }
        let mut z: Vec<f64> = self
            .reach
            .iter()
            .zip(&x)
            .map(|(r, &xm)| if r.0 == xm { r.1 } else { f64::NEG_INFINITY })
            .collect();
        if let Some(dd) = &sim.dist {
            dd.comm().max_f64(&mut z);
        }
        x.into_iter().zip(z).collect()
    }

    /// Writes `y_m,x_m,z_m` per row that was ever wet.
    pub fn write(&self, path: &Path, line: &[(f64, f64)]) -> std::io::Result<()> {
        let mut f = std::io::BufWriter::new(std::fs::File::create(path)?);
        writeln!(f, "y_m,x_m,z_m")?;
        for (j, &(x, z)) in line.iter().enumerate() {
            if x.is_finite() {
                writeln!(f, "{:e},{x:e},{z:e}", self.y(j))?;
            }
        }
        f.flush()
    }
}
