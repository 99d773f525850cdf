//! The pipeline stages of a scene-defined site: `rasterize` of a scene (its particles, counts
//! and the solve's memory, refused before anything is made when it will not fit) and the check
//! that a solve's particles are those of the particles.h5 it is given.

mod site_file;
#[cfg(all(feature = "gdal", feature = "hdf5"))]
mod site_stage;

pub use site_file::SiteFile;
#[cfg(all(feature = "gdal", feature = "hdf5"))]
pub use site_stage::{mem_available, rasterize_site, RasterizeOptions, RasterizeSummary};

use crate::particles::ParticleSet;
use crate::scene::Scene;
use crate::solve::Simulation;
use crate::Error;
use site_stage::SOLVE_BYTES_PER_PARTICLE;
use std::path::Path;
use std::process::ExitCode;

/// Share of the available memory a run may plan to use.
const MEMORY_SHARE: f64 = 0.8;

/// What `rasterize` of a scene reports (rasterize.json).
#[derive(Debug, serde::Serialize)]
struct SceneRasterized {
    scene: String,
    spacing: f64,
    particles: usize,
    counts: [usize; 3],
    solve_memory_bytes: f64,
    available_memory_bytes: f64,
    output: Option<String>,
}

fn counts<const D: usize>(ps: &ParticleSet<D>) -> [usize; 3] {
    use crate::particles::ParticleKind::*;
    [ps.count(Fluid), ps.count(Wall), ps.count(Dummy)]
}

/// `runup rasterize SCENE.toml --res D -o DIR [--dry-run]`.
pub fn rasterize_scene(
    path: &Path,
    res: Option<f64>,
    out: &Path,
    dry_run: bool,
) -> Result<ExitCode, Error> {
    let mut scene = Scene::load(path)?;
    if let Some(d) = res {
        scene.spacing = d;
    }
    scene.validate()?;
    crate::io::dem::load_scene_terrain(&mut scene)?;
    if scene.dim == 2 {
        write::<2>(&scene, path, out, dry_run)
    } else {
        write::<3>(&scene, path, out, dry_run)
    }
}

/// Refuses a scene whose lattice could not fit 80 % of the available memory in the solve,
/// before anything is built (rasterize and solve). Returns the available memory, bytes.
pub fn check_memory(scene: &Scene, path: &Path) -> Result<f64, Error> {
    let (lo, hi) = (scene.tank.lo, scene.tank.hi);
    let d = scene.spacing;
    let lattice: f64 = (0..3)
        .filter(|&k| scene.dim == 3 || k != 1)
        .map(|k| ((hi[k] - lo[k]) / d + 2.0 * scene.wall_layers() as f64).max(1.0))
        .product();
    let avail = mem_available();
    let bound = lattice * SOLVE_BYTES_PER_PARTICLE;
    if bound.is_nan() || bound > MEMORY_SHARE * avail {
        return Err(format!(
            "{} at d = {d} m: up to {:.3e} lattice points need up to {:.2} GB for the solve, \
             {:.2} GB available (80 % usable): refused before building; use a coarser --res",
            path.display(),
            lattice,
            bound / 1e9,
            avail / 1e9
        )
        .into());
    }
    Ok(avail)
}

fn write<const D: usize>(
    scene: &Scene,
    path: &Path,
    out: &Path,
    dry_run: bool,
) -> Result<ExitCode, Error> {
    let d = scene.spacing;
    let avail = check_memory(scene, path)?;
    let (sim, _) = Simulation::<D>::from_scene(scene)?;
    let (ps, _) = sim.gather_by_id().ok_or("gather")?;
    let c = counts(&ps);
    crate::solve::run::no_fluid_check(scene, c[0])?;
    let need = ps.len() as f64 * SOLVE_BYTES_PER_PARTICLE;
    let mut rep = SceneRasterized {
        scene: path.display().to_string(),
        spacing: d,
        particles: ps.len(),
        counts: c,
        solve_memory_bytes: need,
        available_memory_bytes: avail,
        output: None,
    };
    if !dry_run {
        std::fs::create_dir_all(out)
            .map_err(|e| format!("cannot create {}: {e}", out.display()))?;
        let file = out.join("particles.h5");
        let r = crate::terrain::Rasterized {
            origin: [scene.origin[0], scene.origin[1], 0.0],
            pos: ps.pos.iter().map(crate::math::to_xyz).collect(),
            kind: ps.kind.clone(),
            building: vec![0; ps.len()],
            counts: c,
        };
        let sha = crate::io::sha256_file(path)?;
        let meta = crate::io::particles_h5::ParticlesMeta {
            site: path.display().to_string(),
            crs_wkt: scene
                .terrain
                .as_ref()
                .and_then(|t| t.crs_wkt.clone())
                .unwrap_or_default(),
            origin: r.origin,
            spacing: d,
            counts: [c[0] as u64, c[1] as u64, c[2] as u64],
            grid: [0, 0],
            still_water_level: f64::NAN,
            inflow_local: vec![],
            sources_json: serde_json::to_string(&[serde_json::json!({
                "path": path.display().to_string(), "sha256": sha
            })])?,
            buildings_json: "[]".into(),
        };
        crate::io::particles_h5::write(&file, &r, &[], &meta)
            .map_err(|e| format!("cannot write {}: {e}", file.display()))?;
        rep.output = Some(file.display().to_string());
        std::fs::write(
            out.join("rasterize.json"),
            serde_json::to_string_pretty(&rep)?,
        )?;
    }
    println!("{}", serde_json::to_string_pretty(&rep)?);
    if need > MEMORY_SHARE * avail {
        return Err(format!(
            "{} at d = {d} m: {} particles need {:.2} GB for the solve, {:.2} GB available",
            path.display(),
            ps.len(),
            need / 1e9,
            avail / 1e9
        )
        .into());
    }
    Ok(ExitCode::SUCCESS)
}
