//! The comparison case of `make bench`: the 2-D dam break in the Koshizuka & Oka proportions
//! at L = 1 m (column 1 m × 2 m in a tank 4 m × 3 m), d = 0.01 m (20,000 fluid particles),
//! t = 0 → 1.0 s, with its surge-front error against Koshizuka & Oka (1996) up to
//! T = t √(2g/L) = 3. The figures of DualSPHysics 5.4 on this machine were measured here with the same case (2026-12-13).

use crate::verify::cases::dambreak_ko_at;
use crate::verify::{front_errors, load_series};
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::time::Instant;

type Error = Box<dyn std::error::Error + Send + Sync>;

/// Another code's figures for the same case.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Reference {
    /// Code and how it ran.
    pub code: String,
    /// Wall time, s.
    pub wall_s: f64,
    /// Time steps.
    pub steps: u64,
    /// Surge-front RMS error against Koshizuka & Oka, in units of L.
    pub front_rms_ko: f64,
}

/// The comparison run's figures.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct KoBench {
    /// Pressure scheme.
    pub scheme: String,
    /// "2d".
    pub dimension: String,
    /// Column width L, m.
    pub length_m: f64,
    /// Particle spacing d, m.
    pub spacing_m: f64,
    /// Fluid particles.
    pub fluid_particles: usize,
    /// All particles.
    pub particles: usize,
    /// Rayon threads.
    pub threads: usize,
    /// Simulated time, s.
    pub end_time_s: f64,
    /// Steps taken.
    pub steps: u64,
    /// Wall time of the whole run (build included), s.
    pub wall_s: f64,
    /// particles × steps / wall_s.
    pub particle_steps_per_s: f64,
    /// Surge-front RMS error against Koshizuka & Oka up to T = 3, in units of L.
    pub front_rms_ko: f64,
    /// Largest lead of the front over Koshizuka & Oka up to T = 3, in units of L.
    pub front_max_lead_ko: f64,
    /// The same case in DualSPHysics 5.4.
    pub reference: Reference,
}

/// Column width of the comparison case, m.
pub const L: f64 = 1.0;

/// Runs the comparison case at spacing `d` (m; 0.01 for the comparison's figure) to `end_time` (s).
pub fn run(data_dir: &Path, d: f64, end_time: f64) -> Result<KoBench, Error> {
    let ko = load_series(&data_dir.join("dambreak/ko1996_experiment_surge_front.txt"))?;
    let mut scene = dambreak_ko_at(2, d, L, end_time, 0.0);
    scene.output_interval = end_time;
    scene.validate()?;
    let t0 = Instant::now();
    let r = crate::solve::run_scene::<2>(&scene, &Default::default())?;
    let wall = t0.elapsed().as_secs_f64();
    let front = crate::verify::cases::ko_front(&r.samples, scene.scheme.gravity, L, d);
    let fk = front_errors(&front, &ko, 3.0);
    let particles = r.sim.ps.len();
    Ok(KoBench {
        scheme: r.sim.scheme.kind().name().into(),
        dimension: "2d".into(),
        length_m: L,
        spacing_m: d,
        fluid_particles: r.sim.ps.count(crate::particles::ParticleKind::Fluid),
        particles,
        threads: rayon::current_num_threads(),
        end_time_s: r.sim.time,
        steps: r.sim.step,
        wall_s: wall,
        particle_steps_per_s: particles as f64 * r.sim.step as f64 / wall,
        front_rms_ko: fk.rms,
        front_max_lead_ko: fk.max_lead,
        reference: Reference {
            code: "DualSPHysics 5.4 (CPU, 2 threads), this machine, measured 2026-12-13".into(),
            wall_s: 296.0,
            steps: 35_359,
            front_rms_ko: 0.32,
        },
    })
}
