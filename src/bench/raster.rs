//! Rasterize throughput: a synthetic 2 km × 1 km plane beach (1:25, sea on the west half) with
//! a 20 × 10 grid of 20 m × 20 m buildings, at d = 1 m (2 m quick), timed over the column
//! pass and particle emission (file I/O excluded: it is GDAL's and HDF5's).

use crate::terrain::{self, Building, HeightField, RasterParams};
use geo::{polygon, MultiPolygon};
use std::time::Instant;

/// One rasterize measurement.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct RasterBench {
    /// Spacing, m.
    pub spacing_m: f64,
    /// Particles made.
    pub particles: usize,
    /// Rayon threads.
    pub threads: usize,
    /// Wall time of columns + emission, s (best of 3).
    pub seconds: f64,
    /// Particles per second.
    pub particles_per_s: f64,
}

/// Runs the measurement on the current rayon pool.
pub fn run(quick: bool) -> RasterBench {
    let (nx, ny) = (2000, 1000);
    let mut z = Vec::with_capacity(nx * ny);
    for _ in 0..ny {
        for i in 0..nx {
            z.push(-20.0 + (i as f64 + 0.5) / 25.0);
        }
    }
    let hf = HeightField::whole(0.0, 0.0, 1.0, 1.0, nx, ny, z);
    let mut buildings = Vec::new();
    for bj in 0..10 {
        for bi in 0..20 {
            let (x, y) = (1010.0 + 48.0 * bi as f64, 20.0 + 96.0 * bj as f64);
            buildings.push(Building {
                id: buildings.len() as u32 + 1,
                label: format!("b{bi}-{bj}"),
                polygon: MultiPolygon(vec![polygon![
                    (x: x, y: y), (x: x + 20.0, y: y), (x: x + 20.0, y: y + 20.0), (x: x, y: y + 20.0)
                ]]),
                height: 12.0,
            });
        }
    }
    let d = if quick { 2.0 } else { 1.0 };
    let p = RasterParams {
        spacing: d,
        roi: hf.extent(),
        roi_polygon: None,
        still_water: Some(0.0),
        connected: true,
        water: vec![],
        layers: 3,
        surface: terrain::TerrainSurface::Lattice,
    };
    let mut best = f64::INFINITY;
    let mut n = 0;
    for _ in 0..3 {
        let t = Instant::now();
        let z0 = terrain::z_origin(&hf, d);
        let cols = terrain::columns(&hf, &buildings, &p, z0);
        let r = terrain::emit(&cols, &p, z0, &|_| {});
        best = best.min(t.elapsed().as_secs_f64());
        n = r.pos.len();
    }
    RasterBench {
        spacing_m: d,
        particles: n,
        threads: rayon::current_num_threads(),
        seconds: best,
        particles_per_s: n as f64 / best,
    }
}

/// What reading a DEM tile costs a scene over a small tank: the whole tile against the
/// window the scene reads (docs/decisions.md "Rasterize", what is read).
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct TerrainReadBench {
    /// Cells of the tile (Float32 GeoTIFF, 1 m cells).
    pub tile_cells: usize,
    /// Cells of the window a scene over a 200 × 200 m tank at 2 m reads.
    pub window_cells: usize,
    /// Bytes of heights held reading the whole tile (8 a cell).
    pub whole_bytes: usize,
    /// Bytes of heights held reading the window.
    pub window_bytes: usize,
    /// Wall time of the whole tile's read, s.
    pub whole_s: f64,
    /// Wall time of the scene's terrain load (the window, its checks), s.
    pub window_s: f64,
}

/// Writes a tile of 4000 × 4000 cells (1000 × 1000 quick) in a scratch folder, reads it
/// whole and as a scene over a 200 m tank at its middle reads it, and removes it.
pub fn terrain_read(quick: bool) -> Result<TerrainReadBench, crate::Error> {
    let n = if quick { 1000 } else { 4000 };
    let dir = std::env::temp_dir().join(format!("runup-bench-tile-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    let tile = dir.join("tile.tif");
    crate::io::dem::write_tile(&tile, 0.0, 0.0, 1.0, (n, n), |x, y| {
        (-5.0 + 0.002 * x + 0.001 * y) as f32
    })?;
    let t = Instant::now();
    let whole = crate::io::dem::read_heightfield(&tile)?;
    let whole_s = t.elapsed().as_secs_f64();
    let (c, scene) = (0.5 * n as f64, dir.join("scene.toml"));
    std::fs::write(
        &scene,
        format!(
            "dim = 3\nspacing = 2.0\nend_time = 1.0\n[tank]\nlo = [{}, {}, -6.0]\n\
             hi = [{}, {}, 4.0]\n[terrain]\nraster = \"tile.tif\"\nstill_water_level = 0.0\n",
            c - 100.0,
            c - 100.0,
            c + 100.0,
            c + 100.0
        ),
    )?;
    let t = Instant::now();
    let s = crate::rasterize::load(&scene, None)?;
    let window_s = t.elapsed().as_secs_f64();
    let window = s.terrain.and_then(|t| t.field).map_or(0, |f| f.nx * f.ny);
    std::fs::remove_dir_all(&dir)?;
    Ok(TerrainReadBench {
        tile_cells: whole.nx * whole.ny,
        window_cells: window,
        whole_bytes: whole.z.len() * 8,
        window_bytes: window * 8,
        whole_s,
        window_s,
    })
}

/// What a pass of the builder holds over a terrain besides the particles it keeps: a census
/// (a rank counts the whole scene and keeps none) over a tile, against the grid of the plan's
/// columns each pass held before it walked the rows (docs/decisions.md "Scaling model").
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct TerrainCensusBench {
    /// Lattice columns of the tank's plan.
    pub columns: usize,
    /// The scene's particles, counted.
    pub particles: u32,
    /// Bytes of the column grid over the whole plan (`terrain::Columns`: 57 a column), which
    /// every pass of the builder held until 2026-12-24, its temporaries not counted.
    pub grid_bytes: usize,
    /// The census's growth of the resident peak (VmHWM after resetting it, less the resident
    /// size before), bytes: the rows, the buildings' roofs and the connected water's runs.
    pub census_peak_bytes: f64,
    /// Wall time of the census, s.
    pub census_s: f64,
    /// Wall time of the row table (the census's first pass), s.
    pub table_s: f64,
    /// Wall time of the table's plan alone (the roofs and the connected water, no
    /// particle), s: what rank 0 makes alone before every rank counts its run of the rows
    /// (`table_s / ranks` each).
    pub plan_s: f64,
    /// Lattice rows of the tank, and those of the middle eighth (a rank's of 8).
    pub rows: usize,
    /// Lattice rows of the middle eighth.
    pub strip_rows: usize,
    /// Wall time of building the middle eighth's rows from the table, keeping none, s.
    pub strip_s: f64,
    /// DEM cells of the whole window over the tank.
    pub window_cells: usize,
    /// DEM cells of a band of 64 rows: all of the heights a pass over bands of them holds.
    pub band_cells: usize,
    /// Wall time of the row table with the heights read by those bands, s.
    pub bands_table_s: f64,
    /// Bands the table's passes read.
    pub table_bands: usize,
    /// Wall time of building the middle eighth's rows over bands, s.
    pub bands_strip_s: f64,
    /// Bands the eighth's build read.
    pub strip_bands: usize,
}

/// A census over a 2000 × 2000 m tile of 1 m cells at d = 1 m (1000 × 1000 quick): a beach
/// under still water, its plan's column grid against what the census holds.
pub fn terrain_census(quick: bool) -> Result<TerrainCensusBench, crate::Error> {
    let n = if quick { 1000 } else { 2000 };
    let dir = std::env::temp_dir().join(format!("runup-bench-census-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    crate::io::dem::write_tile(&dir.join("tile.tif"), 0.0, 0.0, 1.0, (n, n), |x, y| {
        (-4.0 + 0.004 * x + 0.5 * (0.01 * y).sin()) as f32
    })?;
    let scene = dir.join("scene.toml");
    let e = n as f64 - 1.0;
    std::fs::write(
        &scene,
        format!(
            "dim = 3\nspacing = 1.0\nend_time = 1.0\n[tank]\nlo = [1.0, 1.0, -6.0]\n\
             hi = [{e}, {e}, 5.0]\n[terrain]\nraster = \"tile.tif\"\nstill_water_level = 0.0\n"
        ),
    )?;
    let s = crate::rasterize::load(&scene, None)?;
    let columns = ((e - 1.0) as usize).pow(2);
    let status = "/proc/self/status";
    let before = crate::io::proc_kib(status, "VmRSS:").unwrap_or(0.0);
    // Resets the resident peak to the present size (Linux, proc(5) clear_refs).
    std::fs::write("/proc/self/clear_refs", "5")?;
    let t = Instant::now();
    let mut particles = 0u32;
    let mut count = |_: &[f64; 3], _: crate::particles::ParticleKind, id: u32| {
        particles = particles.max(id + 1);
        false
    };
    crate::scene::build_particles_where::<3>(&s, &mut count);
    let census_s = t.elapsed().as_secs_f64();
    let peak = crate::io::proc_kib(status, "VmHWM:").unwrap_or(0.0);
    // A rank of 8 on this square tile: the table, then the middle eighth of the rows.
    let t = Instant::now();
    let table = crate::scene::terrain_table::<3>(&s).ok_or("the tile builds no row table")?;
    let table_s = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let plan = crate::scene::terrain_table_plan::<3>(&s).ok_or("the tile makes no plan")?;
    let plan_s = t.elapsed().as_secs_f64();
    if plan.rows() != table.rows() || plan.roofs() != table.roofs() {
        return Err("the plan is not the table's".into());
    }
    let rows = table.rows();
    let strip = rows * 7 / 16..rows * 9 / 16;
    let t = Instant::now();
    crate::scene::build_rows_where::<3>(&s, &table, strip.clone(), &mut |_, _, _| false);
    let strip_s = t.elapsed().as_secs_f64();
    let (window_cells, nx) = s
        .terrain
        .as_ref()
        .and_then(|t| t.field.as_ref())
        .map_or((0, 0), |f| (f.z.len(), f.nx));
    // The same with the heights read by bands of 64 rows, as every rank of a run on ranks
    // reads them (the table rank 0's census makes, then a rank's eighth).
    let mut b = s.clone();
    let (band_rows, tb) = (64, b.terrain.as_mut().ok_or("no terrain")?);
    let f = tb.field.take().ok_or("no heights")?;
    tb.read = crate::scene::FieldRead::Bands(crate::scene::WindowFacts {
        range: f.range(),
        grid: [f.x0, f.y0, f.dx, f.dy],
        ..Default::default()
    });
    let bands = crate::io::dem::read_bands_of(&b, Some(band_rows))?;
    b.terrain.as_mut().ok_or("no terrain")?.bands = Some(bands.clone());
    let t = Instant::now();
    if crate::scene::terrain_table::<3>(&b).as_ref() != Some(&table) {
        return Err("the bands give another row table".into());
    }
    let (bands_table_s, table_bands) = (t.elapsed().as_secs_f64(), bands.reads());
    let t = Instant::now();
    crate::scene::build_rows_where::<3>(&b, &table, strip.clone(), &mut |_, _, _| false);
    let (bands_strip_s, strip_bands) = (t.elapsed().as_secs_f64(), bands.reads() - table_bands);
    Ok(TerrainCensusBench {
        columns,
        particles,
        grid_bytes: 57 * columns,
        census_peak_bytes: (peak - before).max(0.0),
        census_s,
        table_s,
        plan_s,
        rows,
        strip_rows: strip.len(),
        strip_s,
        window_cells,
        band_cells: band_rows * nx,
        bands_table_s,
        table_bands,
        bands_strip_s,
        strip_bands,
    })
    .and_then(|b| {
        std::fs::remove_dir_all(&dir)?;
        Ok(b)
    })
}
