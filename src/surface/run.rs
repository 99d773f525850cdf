//! The stage's loop: a finished run folder's scene and snapshots in, the meshes and
//! `surfaces.json` out.

use super::reconstruct::{surface_of, Reconstruction};
use crate::io::mesh::{glb, vtk, MeshData};
use crate::neighbour::CellGrid;
use crate::scene::Scene;
use crate::sph::kernel::{Kernel, KernelKind};
use crate::Error;
use serde::{Deserialize, Serialize};
use serde_json::json;
use std::path::{Path, PathBuf};

/// What `runup surface` makes (`--settings FILE`, TOML).
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct SurfaceSettings {
    /// A mesh every this many snapshots (1: each). Default 1.
    pub every: usize,
    /// Most vertices of the terrain mesh. Default 250 000.
    pub terrain_vertices: usize,
    /// Eye height of the viewer's walk mode above the ground, m in the run's frame (a lab
    /// model's: the full-scale 1.7 m over its scale). Default 1.7.
    pub eye_height_m: f64,
    /// The reconstruction ([`Reconstruction`]).
    pub reconstruction: Reconstruction,
}

impl Default for SurfaceSettings {
    fn default() -> Self {
        Self {
            every: 1,
            terrain_vertices: 250_000,
            eye_height_m: 1.7,
            reconstruction: Reconstruction::default(),
        }
    }
}

impl SurfaceSettings {
    /// Every value in its range, or a named error (before any file is read or written).
    pub fn check(&self) -> Result<(), String> {
        let r = &self.reconstruction;
        let bad = |field: &str, v: f64, want: &str| {
            Err(format!("surface settings: {field} = {v}, expected {want}"))
        };
        if self.every == 0 {
            return bad("every", 0.0, "a whole number ≥ 1");
        }
        if self.terrain_vertices < 4 {
            return bad(
                "terrain_vertices",
                self.terrain_vertices as f64,
                "at least 4",
            );
        }
        if !(self.eye_height_m.is_finite() && self.eye_height_m > 0.0) {
            return bad("eye_height_m", self.eye_height_m, "a height > 0 m");
        }
        if !(r.cube.is_finite() && r.cube > 0.0 && r.cube <= 4.0) {
            return bad(
                "reconstruction.cube",
                r.cube,
                "a cell of 0 < cube ≤ 4 particle spacings",
            );
        }
        if !(r.support.is_finite() && r.support >= 2.0 && r.support <= 16.0) {
            return bad("reconstruction.support", r.support, "2 … 16 particle radii");
        }
        if !(r.iso.is_finite() && r.iso > 0.0 && r.iso < 1.0) {
            return bad(
                "reconstruction.iso",
                r.iso,
                "a density 0 < iso < 1 of the rest density",
            );
        }
        if r.max_triangles < 100 {
            return bad(
                "reconstruction.max_triangles",
                r.max_triangles as f64,
                "at least 100",
            );
        }
        Ok(())
    }
}

/// What of run.json this stage reads.
#[derive(Deserialize)]
struct Record {
    scene: PathBuf,
    res: Option<f64>,
}

/// The snapshot stems of a run folder (`snap_NNNNN`, whole or in parts), in order.
fn stems(run: &Path) -> Vec<String> {
    let mut s: Vec<String> = std::fs::read_dir(run)
        .map(|d| {
            d.flatten()
                .filter_map(|e| e.file_name().into_string().ok())
                .collect()
        })
        .unwrap_or_default();
    s.retain(|n| n.starts_with("snap_") && n.ends_with(".h5"));
    let mut out: Vec<String> = s
        .iter()
        .map(|n| n[..n.find('.').unwrap_or(n.len())].to_string())
        .collect();
    out.retain(|n| n.len() > 5 && n[5..].bytes().all(|b| b.is_ascii_digit()));
    out.sort();
    out.dedup();
    out
}

/// Depth over the bed (m, ≥ 0) and speed (m/s) at each vertex: the speed the Wendland C2
/// weighted mean of the fluid's within 2 d (the project's kernel and cell search), the bed the
/// terrain's (or the tank's floor).
fn vertex_fields(
    m: &super::reconstruct::Closed,
    fluid: &[[f64; 3]],
    vel: &[[f64; 3]],
    d: f64,
    scene: &Scene,
) -> Vec<(String, Vec<f32>)> {
    let kernel = Kernel::new(KernelKind::WendlandC2, d, 3);
    let mut grid = CellGrid::<3>::new(kernel.support());
    let perm = grid.sort(fluid).to_vec();
    let pos: Vec<[f64; 3]> = perm.iter().map(|&i| fluid[i as usize]).collect();
    let vel: Vec<[f64; 3]> = perm.iter().map(|&i| vel[i as usize]).collect();
    let field = scene.terrain.as_ref().and_then(|t| t.field.clone());
    let floor = scene.tank.lo[2];
    let (mut depth, mut speed) = (Vec::new(), Vec::new());
    for v in &m.vertices {
        let (mut w, mut u) = (0.0, [0.0; 3]);
        grid.for_each_near(&pos, v, |j, _, r2| {
            let k = kernel.w(r2.sqrt());
            w += k;
            (0..3).for_each(|a| u[a] += k * vel[j][a]);
        });
        let s = if w > 0.0 {
            (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt() / w
        } else {
            0.0
        };
        speed.push(s as f32);
        let bed = field
            .as_ref()
            .map(|f| f.sample(v[0], v[1]))
            .filter(|z| z.is_finite())
            .unwrap_or(floor);
        depth.push((v[2] - bed).max(0.0) as f32);
    }
    vec![("depth".into(), depth), ("speed".into(), speed)]
}

/// Makes the surface meshes of the run folder `run` and the town mesh into `out`; returns
/// `surfaces.json`'s document.
pub fn surface_run(
    run: &Path,
    out: &Path,
    settings: &SurfaceSettings,
) -> Result<serde_json::Value, Error> {
    settings.check()?;
    let path = run.join("run.json");
    let text = std::fs::read_to_string(&path).map_err(|e| {
        format!(
            "{}: no run record ({e}); is {} a run folder?",
            path.display(),
            run.display()
        )
    })?;
    let rec: Record = serde_json::from_str(&text)
        .map_err(|e| format!("{}: not a runup run record ({e})", path.display()))?;
    let mut scene = Scene::load(&rec.scene)?;
    if let Some(d) = rec.res {
        scene.spacing = d;
    }
    scene.validate()?;
    if scene.dim != 3 {
        return Err(format!(
            "{}: a {}-D run has no water surface to mesh (surface needs dim = 3)",
            rec.scene.display(),
            scene.dim
        )
        .into());
    }
    crate::io::dem::load_scene_terrain(&mut scene)?;
    let stems = stems(run);
    if stems.is_empty() {
        return Err(format!(
            "{}: no snapshots (snap_NNNNN.h5); the run wrote none",
            run.display()
        )
        .into());
    }
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let t0 = std::time::Instant::now();
    let d = scene.spacing;
    let crs = scene
        .terrain
        .as_ref()
        .and_then(|t| t.crs_wkt.clone())
        .unwrap_or_default();
    let frame = json!({
        "frame": "the run's local metres, x east, y north, z up (glTF: x, z up, −y); add origin for the CRS",
        "origin": scene.origin,
        "crs_wkt": crs,
    });
    let town = super::town::town_meshes(&scene, settings.terrain_vertices);
    let refs: Vec<(&str, &MeshData)> = town.iter().map(|(n, m)| (n.as_str(), m)).collect();
    glb::write_glb(&out.join("town.glb"), &refs, &frame)?;
    let mut rows = Vec::new();
    let mut depth_max = 0f32;
    let chosen: Vec<&String> = stems.iter().step_by(settings.every).collect();
    for (k, stem) in chosen.iter().enumerate() {
        let s = crate::io::snapshots::read_merged(run, stem)?;
        let fluid: Vec<usize> = (0..s.kind.len()).filter(|&i| s.kind[i] == 0).collect();
        let pos: Vec<[f64; 3]> = fluid.iter().map(|&i| s.position[i]).collect();
        let vel: Vec<[f64; 3]> = fluid.iter().map(|&i| s.velocity[i]).collect();
        let t = std::time::Instant::now();
        let m =
            surface_of(&pos, d, &settings.reconstruction).map_err(|e| format!("{stem}: {e}"))?;
        let mesh = MeshData {
            positions: m.vertices.iter().map(|v| v.map(|x| x as f32)).collect(),
            triangles: m.triangles.clone(),
            fields: vertex_fields(&m, &pos, &vel, d, &scene),
            colors: Vec::new(),
        };
        let name = stem.replacen("snap_", "surface_", 1);
        depth_max = mesh.fields[0].1.iter().fold(depth_max, |a, &b| a.max(b));
        let extras = json!({"time_s": s.time, "frame": frame});
        glb::write_glb(
            &out.join(format!("{name}.glb")),
            &[("water", &mesh)],
            &extras,
        )?;
        vtk::write_vtk(
            &out.join(format!("{name}.vtk")),
            &mesh,
            &format!("water surface t = {} s", s.time),
        )?;
        let particles = pos.len() as f64 * d * d * d;
        let volume = m.volume();
        rows.push(json!({
            "time_s": s.time,
            "glb": format!("{name}.glb"),
            "vtk": format!("{name}.vtk"),
            "fluid_particles": pos.len(),
            "triangles": m.triangles.len(),
            "vertices": m.vertices.len(),
            "cube_m": m.cube_m,
            "watertight": m.watertight(),
            "volume_m3": volume,
            "particle_volume_m3": particles,
            "volume_error": if particles > 0.0 { volume / particles - 1.0 } else { 0.0 },
            "seconds": t.elapsed().as_secs_f64(),
        }));
        tracing::info!(
            snapshot = k + 1,
            of = chosen.len(),
            t = s.time,
            triangles = m.triangles.len(),
            "surface"
        );
        if particles > 0.0 && (volume / particles - 1.0).abs() > 0.05 {
            tracing::warn!(
                t = s.time,
                volume_error = volume / particles - 1.0,
                "the mesh's volume is more than 5 % off the particles': the flow is too few \
                 particles deep for its surface to be resolved (a finer spacing)"
            );
        }
    }
    let doc = json!({
        "run": run,
        "town": "town.glb",
        "spacing_m": d,
        "bounds": {"lo": scene.tank.lo, "hi": scene.tank.hi},
        "depth_max_m": depth_max,
        "eye_height_m": settings.eye_height_m,
        "settings": settings,
        "frame": frame,
        "snapshots": rows,
        "seconds": t0.elapsed().as_secs_f64(),
    });
    crate::io::mesh::write_file(
        &out.join("surfaces.json"),
        (serde_json::to_string_pretty(&doc)? + "\n").as_bytes(),
    )?;
    Ok(doc)
}
