//! Stage 2, `runup partition`: the particles of a scene or of a particles.h5 split into one
//! part per MPI rank over blocks of the cell grid (METIS on the block graph,
//! [`crate::parallel::plan`]), written as partition.h5.

use crate::parallel::plan::{digest, plan, PartitionMeta};
use crate::particles::ParticleKind;
use crate::Error;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// `runup partition INPUT --parts N -o OUT`: INPUT is a particles.h5 of `rasterize` or a lab
/// scene (TOML). Writes OUT and prints the split's figures as JSON.
pub fn partition(input: &Path, parts: usize, out: &Path) -> Result<ExitCode, Error> {
    if parts == 0 {
        return Err("--parts must be at least 1".into());
    }
    if parts == 1 {
        println!("one part: nothing to partition (a one-rank solve needs no partition file)");
        return Ok(ExitCode::SUCCESS);
    }
    let is_scene = input.extension().is_some_and(|e| e == "toml");
    if is_scene {
        let scene = crate::rasterize::load(input, None)?;
        if scene.dim == 2 {
            from_scene::<2>(&scene, input, parts, out)
        } else {
            from_scene::<3>(&scene, input, parts, out)
        }
    } else {
        from_particles(input, parts, out)
    }
}

fn from_scene<const D: usize>(
    scene: &crate::scene::Scene,
    input: &Path,
    parts: usize,
    out: &Path,
) -> Result<ExitCode, Error> {
    let (built, _) = crate::forcing::build_forcing::<D>(scene);
    let mut ps = built.particles;
    let perm = ps.id_order();
    ps.reorder(&perm, &mut Vec::new());
    let grid = scene.scheme.cell_grid::<D>(scene.spacing);
    let window = crate::parallel::plan::grid_window(&ps.pos, grid.cell_size());
    finish(
        &ps.pos,
        &ps.kind,
        window,
        grid.halo_width(),
        parts,
        input,
        out,
    )
}

#[cfg(feature = "hdf5")]
fn from_particles(input: &Path, parts: usize, out: &Path) -> Result<ExitCode, Error> {
    if !input.exists() {
        return Err(format!("particle file {} does not exist", input.display()).into());
    }
    let (r, meta) = crate::io::particles_h5::read(input)
        .map_err(|e| format!("particle file {}: {e}", input.display()))?;
    // The solve's default parameters at this spacing (a site's particles are 3-D).
    let grid = crate::sph::params::SchemeParams::default().cell_grid::<3>(meta.spacing);
    let window = crate::parallel::plan::grid_window(&r.pos, grid.cell_size());
    finish(
        &r.pos,
        &r.kind,
        window,
        grid.halo_width(),
        parts,
        input,
        out,
    )
}

#[cfg(not(feature = "hdf5"))]
fn from_particles(input: &Path, _: usize, _: &Path) -> Result<ExitCode, Error> {
    Err(format!("{}: this runup was built without HDF5", input.display()).into())
}

fn finish<const D: usize>(
    pos: &[crate::math::Vector<D>],
    kind: &[ParticleKind],
    window: (crate::math::Vector<D>, crate::math::Vector<D>),
    width: f64,
    parts: usize,
    input: &Path,
    out: &Path,
) -> Result<ExitCode, Error> {
    let started = std::time::Instant::now();
    let (map, st) = plan(pos, kind, window, width, parts)?;
    let meta = PartitionMeta {
        parts,
        particles_digest: digest(pos, kind),
        source: input.display().to_string(),
        particles: pos.len() as u64,
        blocks: st.blocks as u64,
        edge_cut: st.edge_cut,
        imbalance: st.imbalance,
        ghosts: st.ghosts,
        halo_width: width,
    };
    if let Some(dir) = out.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)?;
    }
    write(out, &map, &meta)?;
    tracing::info!(
        wall_s = started.elapsed().as_secs_f64(),
        "partition written"
    );
    println!("{}", serde_json::to_string_pretty(&st)?);
    Ok(ExitCode::SUCCESS)
}

#[cfg(feature = "hdf5")]
fn write<const D: usize>(
    out: &Path,
    map: &crate::parallel::BlockMap<D>,
    meta: &PartitionMeta,
) -> Result<(), Error> {
    crate::io::partition_h5::write(out, map, meta)
        .map_err(|e| format!("cannot write {}: {e}", out.display()).into())
}

#[cfg(not(feature = "hdf5"))]
fn write<const D: usize>(
    out: &Path,
    _: &crate::parallel::BlockMap<D>,
    _: &PartitionMeta,
) -> Result<(), Error> {
    Err(format!("{}: this runup was built without HDF5", out.display()).into())
}

/// The default partition path next to a particle file.
pub fn default_out(input: &Path) -> PathBuf {
    input.with_file_name("partition.h5")
}
