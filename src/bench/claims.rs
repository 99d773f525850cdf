//! The figures docs/results.md's "Performance" table claims, with the machine and date they came from:
//! `make bench` prints each beside this run's value and the difference, and writes them to
//! bench.json (`readme_claims`). A report, not a test: another machine gives other figures.

/// The machine docs/results.md's figures were measured on.
pub const MACHINE: &str = "2 vCPU AMD EPYC (AVX-512), 24 GiB, streaming read 14.4 / 28.7 GB/s \
                           on 1 / 2 threads, 2026-12-20 05:20 UTC (a shared host: its speed \
                           moves by up to 2x within an hour)";

/// One row of docs/results.md's table: dimension, target particles, threads, particle-steps/s, peak
/// bytes per particle.
pub struct Claim {
    /// 2 or 3.
    pub dim: usize,
    /// Target total particles of the bench scene.
    pub total: usize,
    /// Rayon threads.
    pub threads: usize,
    /// Particle-steps per second.
    pub particle_steps_per_s: f64,
    /// Peak resident bytes per particle.
    pub bytes_per_particle: f64,
}

const fn claim(dim: usize, total: usize, threads: usize, ps: f64, b: f64) -> Claim {
    Claim {
        dim,
        total,
        threads,
        particle_steps_per_s: ps,
        bytes_per_particle: b,
    }
}

/// docs/results.md's table, row by row.
pub const CLAIMS: [Claim; 8] = [
    claim(2, 100_000, 1, 2.093e6, 282.0),
    claim(2, 100_000, 2, 3.640e6, 279.0),
    claim(2, 1_000_000, 1, 1.804e6, 95.0),
    claim(2, 1_000_000, 2, 3.450e6, 95.0),
    claim(3, 100_000, 1, 1.813e6, 420.0),
    claim(3, 100_000, 2, 3.282e6, 473.0),
    claim(3, 1_000_000, 1, 0.710e6, 119.0),
    claim(3, 1_000_000, 2, 1.380e6, 119.0),
];

/// docs/results.md's thread efficiency 1 → 2 per (dimension, target particles).
pub const EFFICIENCY: [(usize, usize, f64); 4] = [
    (2, 100_000, 0.87),
    (2, 1_000_000, 0.96),
    (3, 100_000, 0.91),
    (3, 1_000_000, 0.97),
];

/// A claimed figure against a measured one: (what, claimed, measured, difference in %).
pub fn row(what: String, claimed: f64, measured: f64) -> serde_json::Value {
    let diff = 100.0 * (measured / claimed - 1.0);
    println!("  {what:<44} docs {claimed:>12.4e}  here {measured:>12.4e}  {diff:>+7.1} %");
    serde_json::json!({
        "figure": what, "readme": claimed, "measured": measured, "difference_percent": diff
    })
}
