//! Hazard accumulators and gauges during a run: column sums over the fluid each rank owns,
//! one sum over ranks, the update on rank 0.

use crate::hazard::surface::Stencil;
use crate::hazard::{ground_from_solids, Accumulators, ColumnSums, HazardGrid};
use crate::particles::ParticleKind;
use crate::scene::Scene;
use crate::solve::Simulation;

/// The raster of a scene: the tank's plan at the hazard cell, snapped onto the terrain
/// raster's grid when the scene has one.
pub fn grid_of(scene: &Scene) -> HazardGrid {
    let align = scene
        .terrain
        .as_ref()
        .and_then(|t| t.field.as_ref())
        .map(|f| ([f.x0, f.y0], [f.dx, f.dy]));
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
    /// Empty accumulators for `scene`, the solids' tops from this (still serial) state, the
    /// bed from the terrain raster where the solid there is its ground rounded to the lattice
    /// (top within ½ d of the raster; a building or obstacle stands higher); `None` when the
    /// scene turns them off.
    pub fn hazard_accumulators(&self, scene: &Scene) -> Option<Accumulators> {
        if scene.hazard.every == 0 {
            return None;
        }
        let grid = grid_of(scene);
        let half = 0.5 * scene.spacing;
        let all = self.all_particles();
        let solids = (0..all.len()).filter(|&i| all.kind[i].is_solid()).map(|i| {
            let (x, y) = plan(&all.pos[i]);
            ([x, y, all.pos[i][D - 1]], half)
        });
        let mut top = ground_from_solids(&grid, solids);
        if self.dist.is_some() {
            // Built by block, a rank holds only its solids: the highest over the ranks.
            top.iter_mut()
                .for_each(|z| *z = if z.is_nan() { f64::NEG_INFINITY } else { *z });
            self.max_all_in(&mut top);
            top.iter_mut()
                .for_each(|z| *z = if z.is_finite() { *z } else { f64::NAN });
        }
        let field = scene.terrain.as_ref().and_then(|t| t.field.as_ref());
        let ground = (0..grid.len())
            .map(|k| {
                let c = grid.centre(k);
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
        Some(Accumulators::new(
            grid,
            scene.spacing,
            D,
            scene.hazard.arrival_depth,
            top,
            ground,
        ))
    }

    /// The run's kernel projected on the cells of `grid`.
    pub fn stencil(&self, grid: &HazardGrid) -> Stencil {
        Stencil::new(&self.scheme.core().kernel, grid.cell, D)
    }

    /// Column sums of the fluid over all ranks on `grid` (collective): complete for every
    /// cell that this rank's cells read when the ranks own columns ([`Simulation::own_columns`]),
    /// else summed over the whole raster.
    pub fn column_sums(&self, grid: &HazardGrid) -> ColumnSums {
        let local = crate::hazard::exact_column_sums(grid, self.owned_fluid());
        match self
            .dist
            .as_ref()
            .and_then(|d| Some((d, d.columns.as_ref()?)))
        {
            Some((d, c)) => c.complete(d.comm(), &local).to_sums(),
            None => {
                let mut s = local.to_sums();
                self.sum_all(&mut s.v);
                s
            }
        }
    }

    /// Gives each rank the hazard cells of its columns' feet: each keeps their maxima, and
    /// column sums go to the ranks that read them instead of over the whole raster. A no-op
    /// in a serial run.
    pub fn own_columns(&mut self, acc: &Accumulators) {
        let reach = self.stencil(&acc.grid).reach();
        if let Some(d) = self.dist.as_mut() {
            d.own_columns(&acc.grid, reach);
        }
    }

    /// [`Simulation::own_columns`] with the cells' owners of a checkpoint, `owner` (one per
    /// cell; owners of another raster are not taken: the cells go by this split then).
    pub fn own_columns_as(&mut self, acc: &Accumulators, owner: Vec<u32>) {
        let reach = self.stencil(&acc.grid).reach();
        if let Some(d) = self.dist.as_mut() {
            let me = d.comm().rank() as u32;
            d.columns = Some(crate::parallel::columns::ColumnOwners::with_owners(
                &acc.grid, &d.map, reach, me, owner,
            ));
        }
    }

    /// The owner of every hazard cell where the ranks own columns.
    pub fn column_owners(&self) -> Option<&[u32]> {
        self.dist.as_ref()?.columns.as_ref().map(|c| &c.owner[..])
    }

    /// The fields of the hazard cells this rank owns (none in a serial run).
    pub fn owned_hazard(&self, acc: &Accumulators) -> Vec<(u32, [f64; 6])> {
        self.dist
            .as_ref()
            .and_then(|d| d.columns.as_ref())
            .map_or(Vec::new(), |c| c.owned_fields(acc))
    }

    /// The cells this process keeps the maxima of (`None`: all of them).
    pub fn owned_cells(&self) -> Option<&[bool]> {
        self.dist.as_ref()?.columns.as_ref().map(|c| c.owned())
    }

    /// Brings every rank's cells onto rank 0's `acc` (collective; before a checkpoint or the
    /// maps are written).
    pub fn gather_hazard(&self, acc: &mut Accumulators) {
        if let Some(d) = &self.dist {
            if let Some(c) = &d.columns {
                c.gather_owned(d.comm(), acc);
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
    /// bed, u = v = 0. `cells` are the gauges' hazard cells (`None`: outside the raster, read
    /// as NaN).
    pub fn gauge_readings(&self, acc: &Accumulators, cells: &[Option<usize>]) -> Vec<f64> {
        let sums = self.column_sums(&acc.grid);
        let st = self.stencil(&acc.grid);
        let beds = acc.beds();
        let owned = self.owned_cells();
        let mut out = Vec::with_capacity(5 * cells.len());
        for c in cells {
            let Some(k) = *c else {
                out.extend([f64::NAN; 5]);
                continue;
            };
            if owned.is_some_and(|o| !o[k]) {
                out.extend([0.0; 5]);
                continue;
            }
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

/// Georeferencing and buildings of a lab scene's maps: local = map coordinates, the terrain
/// raster's CRS, the obstacles' plans as footprints.
pub fn scene_maps(scene: &Scene) -> crate::io::hazard_h5::MapMeta {
    use crate::hazard::summary::Footprint;
    let mut buildings: Vec<Footprint> = scene
        .obstacle
        .iter()
        .enumerate()
        .map(|(k, b)| Footprint {
            name: format!("obstacle {k}"),
            ring: vec![
                [b.lo[0], b.lo[1]],
                [b.hi[0], b.lo[1]],
                [b.hi[0], b.hi[1]],
                [b.lo[0], b.hi[1]],
            ],
        })
        .collect();
    let terrain = scene.terrain.as_ref();
    for b in terrain
        .and_then(|t| t.footprints.as_deref())
        .map_or(&[][..], |v| &v[..])
    {
        for (k, p) in b.polygon.0.iter().enumerate() {
            buildings.push(Footprint {
                name: if k == 0 {
                    b.label.clone()
                } else {
                    format!("{} part {k}", b.label)
                },
                ring: p.exterior().points().map(|q| [q.x(), q.y()]).collect(),
            });
        }
    }
    for b in terrain
        .and_then(|t| t.raised.as_deref())
        .map_or(&[][..], |r| &r.blocks[..])
    {
        buildings.push(Footprint {
            name: b.label.clone(),
            ring: b.ring.clone(),
        });
    }
    crate::io::hazard_h5::MapMeta {
        offset: scene.origin,
        crs_wkt: terrain.and_then(|t| t.crs_wkt.clone()).unwrap_or_default(),
        buildings,
        dim: scene.dim,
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
    let sums = sim.column_sums(&a.grid);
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
