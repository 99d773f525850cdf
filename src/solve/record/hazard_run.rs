//! Hazard accumulators and gauges during a run: column sums over the fluid each rank owns;
//! serially the update of the whole raster, on ranks each rank's update of its own rectangle
//! of cells over its window ([`crate::parallel::columns`]).

use crate::hazard::surface::Stencil;
use crate::hazard::{Accumulators, ColumnSums, HazardGrid};
use crate::particles::ParticleKind;
use crate::scene::Scene;
use crate::solve::Simulation;

pub use super::map_meta::scene_maps;

/// The raster of a scene: the tank's plan at the hazard cell, snapped onto the terrain
/// raster's grid when the scene has one.
pub fn grid_of(scene: &Scene) -> HazardGrid {
    let align = scene
        .terrain
        .as_ref()
        .and_then(|t| {
            let g = t.field.as_ref().map(|f| [f.x0, f.y0, f.dx, f.dy]);
            g.or_else(|| t.read.grid())
        })
        .map(|g| ([g[0], g[1]], [g[2], g[3]]));
    HazardGrid::covering(
        [scene.tank.lo[0], scene.tank.lo[1]],
        [scene.tank.hi[0], scene.tank.hi[1]],
        snap_cell(scene.hazard_cell(), align.map(|a| a.1[0])),
        align,
        scene.dim,
    )
}

/// A cell within 1 % of a whole multiple (or fraction) of the raster's pixel becomes exactly
/// that, so that every map line falls on a DEM line (Merewether: 2 m → 2 × 0.99994 m).
fn snap_cell(cell: f64, pixel: Option<f64>) -> f64 {
    let Some(px) = pixel else {
        return cell;
    };
    let (k, f) = ((cell / px).round(), (px / cell).round());
    if k >= 1.0 && (cell - k * px).abs() < 0.01 * cell {
        k * px
    } else if f >= 1.0 && (cell - px / f).abs() < 0.01 * cell {
        px / f
    } else {
        cell
    }
}

/// (x, y) of a position (y = 0 in 2-D) and its horizontal velocity.
#[inline]
fn plan<const D: usize>(p: &[f64; D]) -> (f64, f64) {
    (p[0], if D == 3 { p[1] } else { 0.0 })
}

impl<const D: usize> Simulation<D> {
    /// Empty accumulators for `scene`, the solids' tops from this (still serial, or built by
    /// block) state, the bed from the terrain raster where the solid there is its ground
    /// rounded to the lattice (top within ½ d of the raster; a building or obstacle stands
    /// higher); `None` when the scene turns them off. Where the ranks own columns
    /// ([`Simulation::own_columns`]) they cover this rank's window only (collective).
    pub fn hazard_accumulators(&self, scene: &Scene) -> Option<Accumulators> {
        if scene.hazard.every == 0 {
            return None;
        }
        let whole = grid_of(scene);
        let half = 0.5 * scene.spacing;
        let all = self.all_particles();
        let solids = (0..all.len())
            .filter(|&i| all.kind[i].is_solid())
            .filter_map(|i| {
                let (x, y) = plan(&all.pos[i]);
                Some((whole.index(x, y)?, all.pos[i][D - 1] + half))
            })
            .collect::<Vec<(usize, f64)>>();
        drop(all);
        let cols = self
            .dist
            .as_ref()
            .and_then(|d| Some((d, d.columns.as_ref()?)));
        let (grid, window, mut top) = match cols {
            Some((d, c)) => {
                // Built by block, a rank holds only its solids: the highest of every rank's
                // over the cells of its window, point to point.
                let (at, g) = crate::hazard::Window::covering(&whole, solids.iter().map(|s| s.0));
                let mut local = vec![f64::NAN; g.len()];
                for &(k, z) in &solids {
                    if let Some(l) = at
                        .local(&g, k)
                        .filter(|&l| local[l].is_nan() || local[l] < z)
                    {
                        local[l] = z;
                    }
                }
                let top = c.complete_max(d.comm(), &at, &g, &local);
                let (w, wg) = c.window();
                (wg.clone(), Some(w.clone()), top)
            }
            None => {
                let mut top = vec![f64::NAN; whole.len()];
                for &(k, z) in &solids {
                    if top[k].is_nan() || top[k] < z {
                        top[k] = z;
                    }
                }
                if self.dist.is_some() {
                    // Ranks without columns yet: the highest over the ranks, whole.
                    top.iter_mut()
                        .for_each(|z| *z = if z.is_nan() { f64::NEG_INFINITY } else { *z });
                    self.max_all_in(&mut top);
                    top.iter_mut()
                        .for_each(|z| *z = if z.is_finite() { *z } else { f64::NAN });
                }
                (whole.clone(), None, top)
            }
        };
        let global = |k: usize| window.as_ref().map_or(k, |w| w.global(&grid, k));
        // The ground a row at a time from the south: over bands, each read once.
        let field = scene.terrain.as_ref().and_then(|t| t.ground());
        let ground = (0..grid.len())
            .map(|k| {
                let c = whole.centre(global(k));
                match field {
                    Some(f) if top[k].is_finite() => {
                        let z = f.sample(c[0], if D == 3 { c[1] } else { 0.0 });
                        if z.is_finite() && top[k] - z < half * (1.0 + 1e-9) {
                            z
                        } else {
                            top[k]
                        }
                    }
                    _ => top[k],
                }
            })
            .collect();
        if let Some((d, c)) = cols {
            // Cells without a solid stand at the lowest top of the whole raster: the lowest
            // of every rank's own cells (each cell is owned once, its top complete there).
            let low = (0..grid.len())
                .filter(|&k| c.owned()[k] && top[k].is_finite())
                .map(|k| top[k])
                .fold(f64::INFINITY, f64::min);
            let mut m = [-low];
            d.comm().max_f64(&mut m);
            let low = if m[0].is_finite() { -m[0] } else { 0.0 };
            top.iter_mut().filter(|z| z.is_nan()).for_each(|z| *z = low);
        }
        let mut a = Accumulators::new(
            grid,
            scene.spacing,
            D,
            scene.hazard.arrival_depth,
            top,
            ground,
        );
        a.window = window;
        Some(a)
    }

    /// The run's kernel projected on the cells of `grid`.
    pub fn stencil(&self, grid: &HazardGrid) -> Stencil {
        Stencil::new(&self.scheme.core().kernel, grid.cell, D)
    }

    /// Column sums of the fluid over all ranks on `acc`'s cells (collective): complete for
    /// every cell of this rank's window that its cells read when the ranks own columns
    /// ([`Simulation::own_columns`]), else summed over the whole raster.
    pub fn column_sums(&self, acc: &Accumulators) -> ColumnSums {
        match self
            .dist
            .as_ref()
            .and_then(|d| Some((d, d.columns.as_ref()?)))
        {
            Some((d, c)) => {
                let whole = acc.whole_grid();
                let filled = self
                    .owned_fluid()
                    .filter_map(|(x, y, _, _)| whole.index(x, y));
                let (at, g) = crate::hazard::Window::covering(whole, filled);
                let local = crate::hazard::exact_window_sums(&at, &g, self.owned_fluid());
                c.complete(d.comm(), &at, &g, &local).to_sums()
            }
            None => {
                let local = crate::hazard::exact_column_sums(&acc.grid, self.owned_fluid());
                let mut s = local.to_sums();
                self.sum_all(&mut s.v);
                s
            }
        }
    }

    /// Gives each rank a rectangle of the whole raster `grid`'s cells: each keeps their maxima
    /// over its window, and column sums go to the ranks that read them instead of over the
    /// whole raster. A no-op in a serial run.
    pub fn own_columns(&mut self, grid: &HazardGrid) {
        let reach = self.stencil(grid).reach();
        if let Some(d) = self.dist.as_mut() {
            d.own_columns(grid, reach);
        }
        self.log_window();
    }

    /// This rank's cells, window and peers of the hazard raster (debug log).
    fn log_window(&self) {
        if let Some((d, c)) = self
            .dist
            .as_ref()
            .and_then(|d| Some((d, d.columns.as_ref()?)))
        {
            tracing::debug!(
                rank = d.comm().rank(),
                owned = c.owned().iter().filter(|&&o| o).count(),
                window = c.window().1.len(),
                raster = c.window().0.whole.len(),
                peers = c.peers().len(),
                "hazard cells"
            );
        }
    }

    /// The fields of the hazard cells this rank owns (none in a serial run).
    pub fn owned_hazard(&self, acc: &Accumulators) -> Vec<(u32, [f64; 6])> {
        self.dist
            .as_ref()
            .and_then(|d| d.columns.as_ref())
            .map_or(Vec::new(), |c| c.owned_fields(acc))
    }

    /// Per cell of this rank's window, whether it keeps the cell's maxima (`None`: all of the
    /// whole raster's).
    pub fn owned_cells(&self) -> Option<&[bool]> {
        self.dist.as_ref()?.columns.as_ref().map(|c| c.owned())
    }

    /// True when this process keeps the maxima of the whole raster's cell `g`.
    pub fn owns_cell(&self, g: usize) -> bool {
        self.dist
            .as_ref()
            .and_then(|d| d.columns.as_ref())
            .is_none_or(|c| c.owns(g))
    }

    /// Whole-raster accumulators `acc` cut to this rank's window where the ranks own columns
    /// (a run decomposed after it was built whole).
    pub fn window_hazard(&self, acc: Accumulators) -> Accumulators {
        match self.dist.as_ref().and_then(|d| d.columns.as_ref()) {
            Some(c) if acc.window.is_none() => {
                let (w, g) = c.window();
                acc.cut(w.at, [g.nx, g.ny])
            }
            _ => acc,
        }
    }

    /// Brings every rank's cells onto rank 0's `acc`, the whole raster (collective; before
    /// the maps are written whole).
    pub fn gather_hazard(&self, acc: &mut Accumulators) {
        if let Some(d) = &self.dist {
            if let Some(c) = &d.columns {
                if let Some(whole) = c.gather_whole(d.comm(), acc) {
                    *acc = whole;
                }
                let lost = c.lost.get();
                if lost > 0 {
                    tracing::warn!(
                        lost,
                        "column sums without a rank to go to (runaway particles)"
                    );
                }
            }
        }
    }

    /// (x, y, u, v) of every fluid particle this rank owns (m, m/s; y = v = 0 in 2-D).
    fn owned_fluid(&self) -> impl Iterator<Item = (f64, f64, f64, f64)> + '_ {
        let ghost = &self.scheme.core().ghost;
        (0..self.ps.len())
            .filter(move |&i| {
                self.ps.kind[i] == ParticleKind::Fluid && !ghost.get(i).copied().unwrap_or(false)
            })
            .map(move |i| {
                let (x, y) = plan(&self.ps.pos[i]);
                let w = &self.ps.vel[i];
                (x, y, w[0], if D == 3 { w[1] } else { 0.0 })
            })
    }

    /// Gauge readings [h, η, u, v, h·(u²+v²)] per gauge cell (collective), read from the
    /// field as the maps are ([`crate::hazard::surface`]); a dry gauge reads h = 0, η = its
    /// bed, u = v = 0. `cells` are the gauges' cells of the whole raster (`None`: outside
    /// it, read as NaN).
    pub fn gauge_readings(&self, acc: &Accumulators, cells: &[Option<usize>]) -> Vec<f64> {
        let sums = self.column_sums(acc);
        let st = self.stencil(&acc.grid);
        let beds = acc.beds();
        let owned = self.owned_cells();
        let mut out = Vec::with_capacity(5 * cells.len());
        for c in cells {
            let Some(g) = *c else {
                out.extend([f64::NAN; 5]);
                continue;
            };
            let Some(k) = acc.local(g).filter(|&k| owned.is_none_or(|o| o[k])) else {
                out.extend([0.0; 5]);
                continue;
            };
            match crate::hazard::surface::read(&acc.grid, &st, k, &sums, &acc.top, &beds, acc.unit)
            {
                Some(r) => out.extend([r.h, r.eta, r.u, r.v, r.h * (r.u * r.u + r.v * r.v)]),
                None => out.extend([0.0, beds[k], 0.0, 0.0, 0.0]),
            }
        }
        if owned.is_some() {
            // The owner's reading, plus zeros from every other rank.
            self.sum_all(&mut out);
        }
        out
    }
}

/// One accumulator update (collective sums; rank 0 takes them in, or each rank its own
/// cells when the ranks own columns).
pub fn hazard_update<const D: usize>(
    sim: &Simulation<D>,
    st: &mut crate::solve::checkpoint::LoopState,
    root: bool,
) {
    let Some(a) = st.hazard.as_mut() else {
        return;
    };
    let t = std::time::Instant::now();
    let sums = sim.column_sums(a);
    let owned = sim.owned_cells();
    if root || owned.is_some() {
        a.update(sim.time, &sums, &sim.stencil(&a.grid), owned);
    }
    a.cost_s += t.elapsed().as_secs_f64();
}

/// gauges.csv: `t,t_run,<g>_h,<g>_eta,<g>_u,<g>_v,<g>_hss,…` (s, s, m, m, m/s, m/s, m³/s²):
/// `t` in the experiment's clock (scene time + `clock_offset`, s), `t_run` the scene time.
pub fn write_gauges(
    path: &std::path::Path,
    names: &[String],
    rows: &[Vec<f64>],
    clock_offset: f64,
) -> std::io::Result<()> {
    let mut s = String::from("t,t_run");
    for n in names {
        for q in ["h", "eta", "u", "v", "hss"] {
            s += &format!(",{n}_{q}");
        }
    }
    s.push('\n');
    for r in rows {
        let lab = r.first().map(|t| t + clock_offset);
        let cols: Vec<String> = lab.iter().chain(r).map(|v| format!("{v:e}")).collect();
        s += &cols.join(",");
        s.push('\n');
    }
    std::fs::write(path, s)
}
