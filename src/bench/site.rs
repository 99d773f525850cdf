//! The site row of `make bench`: the default site (Merewether, 2 m) through `runup solve` in a
//! child process, 1 and 2 threads and 2 MPI ranks of 1 thread, with the active set and with
//! every particle (`--all-particles`): wall ms per step and µs of core time per fluid
//! particle-step, from the run's solve.json (docs/decisions.md "Active set").

use super::Error;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The shipped scene of the default site (relative to the repository root, where `make bench`
/// runs).
pub const SCENE: &str = "pipeline/sites/merewether/scene.toml";

/// One site run.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SiteBench {
    /// Scene file.
    pub scene: String,
    /// Particle spacing, m.
    pub spacing_m: f64,
    /// Rayon threads (per rank).
    pub threads: usize,
    /// MPI ranks (1: serial).
    #[serde(default = "one")]
    pub ranks: usize,
    /// Whether static solids with no fluid near them were held out.
    pub active_set: bool,
    /// Steps taken.
    pub steps: u64,
    /// Wall time per step, s.
    pub wall_s_per_step: f64,
    /// Fluid particles per step.
    pub fluid_particles: f64,
    /// Particles in the step's arrays per step.
    pub array_particles: f64,
    /// Core time per fluid particle-step (wall × ranks × threads / fluid particle-steps), µs.
    pub us_per_fluid_particle_step: f64,
}

fn one() -> usize {
    1
}

/// Runs the site at `spacing` (m) to `end` (s) on `ranks` MPI ranks (1: serial) of
/// `threads` threads into a temporary folder.
pub fn run(
    exe: &Path,
    spacing: f64,
    end: f64,
    (ranks, threads): (usize, usize),
    active_set: bool,
) -> Result<SiteBench, Error> {
    let dir = std::env::temp_dir().join(format!(
        "runup-bench-site-{}-{ranks}-{threads}-{active_set}",
        std::process::id()
    ));
    let mut c = std::process::Command::new(exe);
    c.args(["--threads", &threads.to_string(), "solve", SCENE])
        .args([
            "--res",
            &spacing.to_string(),
            "--end-time",
            &end.to_string(),
        ])
        .arg("-o")
        .arg(&dir)
        .arg("--overwrite");
    if !active_set {
        c.arg("--all-particles");
    }
    if ranks > 1 {
        c.args(["--ranks", &ranks.to_string()]);
    }
    let o = c.output()?;
    if !o.status.success() {
        return Err(format!(
            "site bench ({SCENE}): {}",
            String::from_utf8_lossy(&o.stderr)
        )
        .into());
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("solve.json"))?)?;
    std::fs::remove_dir_all(&dir)?;
    // A field the solve did not write is a named error, not a NaN in bench.json.
    let field = |v: &serde_json::Value, k: &str| {
        v[k].as_f64()
            .filter(|x| x.is_finite())
            .ok_or_else(|| format!("site bench: solve.json of {SCENE} has no number `{k}`"))
    };
    let cost = &json["step_cost"];
    let steps = field(&json, "steps")? as u64;
    Ok(SiteBench {
        scene: SCENE.into(),
        spacing_m: spacing,
        threads,
        ranks,
        active_set,
        steps,
        wall_s_per_step: field(&json, "wall_s")? / steps.max(1) as f64,
        fluid_particles: field(cost, "fluid_particles_per_step")?,
        array_particles: field(cost, "array_particles_per_step")?,
        us_per_fluid_particle_step: field(cost, "us_per_fluid_particle_step")?,
    })
}
