//! `runup bench`: particle-steps per second of the EISPH step in 2-D and 3-D at 1 and 2
//! threads, and peak resident bytes per particle, each configuration in a child process so that
//! its peak RSS is its own. Also the rasterize throughput ([`raster`]). Writes
//! `target/bench.json`.

pub mod raster;

use crate::scene::Scene;
use crate::solve::Simulation;
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::time::Instant;

type Error = Box<dyn std::error::Error + Send + Sync>;

/// One benchmark measurement.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct BenchEntry {
    /// Pressure scheme.
    pub scheme: String,
    /// "2d" or "3d".
    pub dimension: String,
    /// All particles (fluid + wall + dummy).
    pub particles: usize,
    /// Fluid particles.
    pub fluid_particles: usize,
    /// Rayon threads.
    pub threads: usize,
    /// Timed steps.
    pub steps: u64,
    /// Wall time of the timed steps, s.
    pub wall_s: f64,
    /// particles × steps / wall_s.
    pub particle_steps_per_s: f64,
    /// (peak RSS − RSS before the particles were built) / particles, B.
    pub bytes_per_particle: f64,
    /// Bytes of the particle arrays and scheme scratch alone, per particle, B.
    pub array_bytes_per_particle: f64,
}

fn status_kib(field: &str) -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    s.lines()
        .find(|l| l.starts_with(field))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|v| v.parse::<f64>().ok())
}

/// A dam-break column in the Koshizuka & Oka proportions (L = 1 m) with about `fluid` fluid
/// particles: the benchmark scene.
pub fn bench_scene(dim: usize, fluid: usize) -> Scene {
    let (l, w) = (1.0, 0.5);
    let d = if dim == 2 {
        (2.0 * l * l / fluid as f64).sqrt()
    } else {
        (2.0 * l * l * w / fluid as f64).cbrt()
    };
    let wy = if dim == 2 { 0.0 } else { w };
    let text = format!(
        "dim = {dim}\nspacing = {d}\nend_time = 1.0\n[tank]\nlo = [0, 0, 0]\nhi = [{}, {wy}, {}]\n\
         [[water]]\nlo = [0, 0, 0]\nhi = [{l}, {wy}, {}]\n",
        4.0 * l,
        3.0 * l,
        2.0 * l
    );
    toml::from_str(&text).expect("the bench scene text is fixed and valid")
}

/// Runs one configuration in this process (threads = the current rayon pool).
pub fn run_one(dim: usize, fluid: usize, steps: u64) -> Result<BenchEntry, Error> {
    let before = status_kib("VmRSS:").unwrap_or(0.0) * 1024.0;
    let scene = bench_scene(dim, fluid);
    scene.validate()?;
    match dim {
        2 => measure::<2>(&scene, steps, before),
        3 => measure::<3>(&scene, steps, before),
        _ => Err(format!("--dim must be 2 or 3, got {dim}").into()),
    }
}

fn measure<const D: usize>(scene: &Scene, steps: u64, rss0: f64) -> Result<BenchEntry, Error> {
    let (mut sim, counts) = Simulation::<D>::from_scene(scene)?;
    let (n, nf) = (counts.iter().sum::<usize>(), counts[0]);
    for _ in 0..3 {
        sim.advance(f64::INFINITY)?;
    }
    let t0 = Instant::now();
    for _ in 0..steps {
        sim.advance(f64::INFINITY)?;
    }
    let wall = t0.elapsed().as_secs_f64();
    let peak = status_kib("VmHWM:").unwrap_or(0.0) * 1024.0;
    Ok(BenchEntry {
        scheme: sim.scheme.kind().name().into(),
        dimension: format!("{D}d"),
        particles: n,
        fluid_particles: nf,
        threads: rayon::current_num_threads(),
        steps,
        wall_s: wall,
        particle_steps_per_s: n as f64 * steps as f64 / wall,
        bytes_per_particle: (peak - rss0) / n as f64,
        array_bytes_per_particle: (sim.ps.heap_bytes() + sim.scheme.heap_bytes()) as f64 / n as f64,
    })
}

/// Runs every configuration (2-D and 3-D, 100k fluid particles, 1 and 2 threads) as child
/// processes, prints a table and writes `out`.
pub fn run_all(out: &Path, quick: bool) -> Result<(), Error> {
    let exe = std::env::current_exe()?;
    let steps = if quick { 3 } else { 30 };
    let mut entries = Vec::new();
    println!(
        "{:>6} {:>4} {:>9} {:>7} {:>14} {:>8}",
        "scheme", "dim", "particles", "threads", "p-steps/s", "B/part"
    );
    for dim in [2usize, 3] {
        for threads in [1usize, 2] {
            let o = std::process::Command::new(&exe)
                .args(["--threads", &threads.to_string(), "bench-one", "--dim"])
                .arg(dim.to_string())
                .args(["--particles", "100000", "--steps", &steps.to_string()])
                .output()?;
            if !o.status.success() {
                return Err(
                    format!("bench child failed: {}", String::from_utf8_lossy(&o.stderr)).into(),
                );
            }
            let e: BenchEntry = serde_json::from_slice(&o.stdout)?;
            println!(
                "{:>6} {:>4} {:>9} {:>7} {:>14.0} {:>8.0}",
                e.scheme,
                e.dimension,
                e.particles,
                e.threads,
                e.particle_steps_per_s,
                e.bytes_per_particle
            );
            entries.push(e);
        }
    }
    let mut raster = Vec::new();
    for threads in [1usize, 2] {
        let mut cmd = std::process::Command::new(&exe);
        cmd.args(["--threads", &threads.to_string(), "bench-raster"]);
        if quick {
            cmd.arg("--quick");
        }
        let o = cmd.output()?;
        if !o.status.success() {
            return Err(
                format!("bench child failed: {}", String::from_utf8_lossy(&o.stderr)).into(),
            );
        }
        let r: raster::RasterBench = serde_json::from_slice(&o.stdout)?;
        println!(
            "rasterize d = {} m, {} threads: {} particles in {:.3} s, {:.2} M particles/s",
            r.spacing_m,
            r.threads,
            r.particles,
            r.seconds,
            r.particles_per_s / 1e6
        );
        raster.push(r);
    }
    let json = serde_json::json!({
        "machine": { "cores": std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1) },
        "targets": {
            "particle_steps_per_s_3d_2_threads": 2.0e6,
            "bytes_per_particle": 120.0,
            "rasterize_particles_per_s_2_threads": 5.0e6,
        },
        "entries": entries,
        "rasterize": raster,
    });
    if let Some(dir) = out.parent() {
        std::fs::create_dir_all(dir)?;
    }
    std::fs::write(out, serde_json::to_string_pretty(&json)?)?;
    println!("wrote {}", out.display());
    Ok(())
}
