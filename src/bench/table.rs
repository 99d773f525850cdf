//! `make bench`: every configuration in a child process of its own (so that its peak RSS is
//! its own), a printed table and `target/bench.json`.

use super::{bench_scene, raster, BenchEntry, Error};
use std::path::Path;
use std::process::Command;

/// Fluid particles of the bench scene whose total (fluid + wall + dummy) is about `total`.
pub fn fluid_for_total(dim: usize, total: usize) -> usize {
    let count = |f: usize| particles_of(dim, f);
    let mut f = total / 3;
    for _ in 0..3 {
        let n = count(f).max(1);
        f = ((f as f64) * total as f64 / n as f64).round() as usize;
    }
    f
}

/// All particles (fluid + wall + dummy) of the bench scene with about `fluid` fluid particles.
fn particles_of(dim: usize, fluid: usize) -> usize {
    match dim {
        2 => crate::scene::build_particles::<2>(&bench_scene(2, fluid))
            .particles
            .len(),
        _ => crate::scene::build_particles::<3>(&bench_scene(3, fluid))
            .particles
            .len(),
    }
}

fn child(exe: &Path, args: &[String]) -> Result<Vec<u8>, Error> {
    let o = Command::new(exe).args(args).output()?;
    if !o.status.success() {
        return Err(format!(
            "bench child {args:?} failed: {}",
            String::from_utf8_lossy(&o.stderr)
        )
        .into());
    }
    Ok(o.stdout)
}

/// Single-thread streaming bandwidth (sum of a 256 MiB array) and the two-thread figure,
/// B/s: the memory limit the step's passes are compared with.
fn stream_bandwidth() -> (f64, f64) {
    use rayon::prelude::*;
    let n = 32 << 20;
    let a: Vec<f64> = (0..n).map(|i| i as f64).collect();
    let mut best = [0.0f64; 2];
    for (k, threads) in [1usize, 2].into_iter().enumerate() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("a rayon pool of 1 or 2 threads");
        for _ in 0..3 {
            let t = std::time::Instant::now();
            let s: f64 =
                pool.install(|| a.par_chunks(1 << 16).map(|c| c.iter().sum::<f64>()).sum());
            let bw = (n * 8) as f64 / t.elapsed().as_secs_f64();
            std::hint::black_box(s);
            best[k] = best[k].max(bw);
        }
    }
    (best[0], best[1])
}

/// Runs every configuration — EISPH 2-D and 3-D at about 100k and 1M particles on 1 and 2
/// threads, the KO dam break at L = 1 m, 1 → 2 ranks, rasterize — prints a table and writes
/// `out`. `quick`: 3 steps, 100k only, the comparison case to 0.05 s (smoke test).
pub fn run_all(out: &Path, quick: bool) -> Result<(), Error> {
    let exe = std::env::current_exe()?;
    let mut entries: Vec<BenchEntry> = Vec::new();
    println!(
        "{:>6} {:>4} {:>9} {:>7} {:>12} {:>7}  ms/step: sort density predict walls sweep \
         correct other",
        "scheme", "dim", "particles", "threads", "p-steps/s", "B/part"
    );
    let totals: &[usize] = if quick {
        &[100_000]
    } else {
        &[100_000, 1_000_000]
    };
    let mut efficiency = Vec::new();
    let mut claimed = Vec::new();
    for dim in [2usize, 3] {
        for &total in totals {
            let fluid = fluid_for_total(dim, total);
            let steps = if quick {
                3
            } else {
                (6.0e6 / total as f64).clamp(5.0, 40.0) as u64
            };
            let mut pair = Vec::new();
            for threads in [1usize, 2] {
                let out = child(
                    &exe,
                    &[
                        "--threads".into(),
                        threads.to_string(),
                        "bench-one".into(),
                        "--dim".into(),
                        dim.to_string(),
                        "--particles".into(),
                        fluid.to_string(),
                        "--steps".into(),
                        steps.to_string(),
                    ],
                )?;
                let e: BenchEntry = serde_json::from_slice(&out)?;
                let ms: Vec<String> = e
                    .phases_s_per_step
                    .iter()
                    .map(|(_, s)| format!("{:.1}", s * 1e3))
                    .collect();
                println!(
                    "{:>6} {:>4} {:>9} {:>7} {:>12.0} {:>7.0}  {}; snapshot {:.0} ms",
                    e.scheme,
                    e.dimension,
                    e.particles,
                    e.threads,
                    e.particle_steps_per_s,
                    e.bytes_per_particle,
                    ms.join(" "),
                    e.snapshot_write_s * 1e3
                );
                let ns: Vec<String> = e
                    .ns_per_pair
                    .iter()
                    .map(|(p, ns)| format!("{p} {:.1}", ns * threads as f64))
                    .collect();
                println!(
                    "{:>6} {:>4} {:>9} {:>7}   ns per fluid pair per core: {} ({:.0} pairs a pass)",
                    "",
                    "",
                    "",
                    "",
                    ns.join(", "),
                    e.fluid_pairs_per_step
                );
                let search: Vec<String> = e
                    .search_ns_per_pair
                    .iter()
                    .map(|(l, ns)| format!("{l} {:.1}", ns * threads as f64))
                    .collect();
                println!(
                    "{:>30}   candidate search alone, ns per pair per core: {} (run: {})",
                    "",
                    search.join(", "),
                    e.lanes
                );
                pair.push(e.particle_steps_per_s);
                if let Some(c) = super::claims::CLAIMS
                    .iter()
                    .find(|c| c.dim == dim && c.total == total && c.threads == threads)
                {
                    claimed.push((
                        format!("{dim}-D {total}, {threads} thread(s): particle-steps/s"),
                        c.particle_steps_per_s,
                        e.particle_steps_per_s,
                    ));
                    claimed.push((
                        format!("{dim}-D {total}, {threads} thread(s): B/particle"),
                        c.bytes_per_particle,
                        e.bytes_per_particle,
                    ));
                }
                entries.push(e);
            }
            let eff = pair[1] / (2.0 * pair[0]);
            println!(
                "{dim}-D {total}: thread efficiency 1 → 2 = {:.0} %",
                100.0 * eff
            );
            if let Some(c) = super::claims::EFFICIENCY
                .iter()
                .find(|c| c.0 == dim && c.1 == total)
            {
                claimed.push((
                    format!("{dim}-D {total}: thread efficiency 1 → 2"),
                    c.2,
                    eff,
                ));
            }
            efficiency.push(serde_json::json!({
                "dimension": format!("{dim}d"), "particles_target": total, "efficiency_1_to_2": eff
            }));
        }
    }
    let ko_end = if quick { "0.05" } else { "1.0" };
    let ko: super::ko::KoBench = serde_json::from_slice(&child(
        &exe,
        &[
            "--threads".into(),
            "2".into(),
            "bench-ko".into(),
            "--end-time".into(),
            ko_end.into(),
        ],
    )?)?;
    println!(
        "KO dam break L = 1 m, d = {} m ({} fluid, {} particles), 2 threads: t = 0 → {} s in \
         {:.1} s, {} steps, front RMS vs KO {:.3} (DualSPHysics 5.4: {} s, {} steps, {})",
        ko.spacing_m,
        ko.fluid_particles,
        ko.particles,
        ko.end_time_s,
        ko.wall_s,
        ko.steps,
        ko.front_rms_ko,
        ko.reference.wall_s,
        ko.reference.steps,
        ko.reference.front_rms_ko
    );
    let mut sites = Vec::new();
    if Path::new(super::site::SCENE).exists() {
        let end = if quick { 0.1 } else { 2.0 };
        let runs = [(1, 1), (1, 2), (2, 1)];
        for (active, (ranks, threads)) in
            [true, false].into_iter().flat_map(|a| runs.map(|r| (a, r)))
        {
            let r = super::site::run(&exe, 2.0, end, (ranks, threads), active)?;
            println!(
                "site {} d = {} m, {} rank(s) × {} threads, {}: {} steps, {:.1} ms/step, {:.0} \
                 fluid of {:.0} particles a step, {:.2} µs per fluid particle-step (core time)",
                r.scene,
                r.spacing_m,
                r.ranks,
                r.threads,
                if active {
                    "active set"
                } else {
                    "every particle"
                },
                r.steps,
                r.wall_s_per_step * 1e3,
                r.fluid_particles,
                r.array_particles,
                r.us_per_fluid_particle_step
            );
            sites.push(r);
        }
    } else {
        println!(
            "site row skipped: {} not found (run from the repository root)",
            super::site::SCENE
        );
    }
    let steps = if quick { 3 } else { 30 };
    let scaling = super::rank_scaling(&exe, steps)?;
    let mut rasters = Vec::new();
    for threads in [1usize, 2] {
        let mut args = vec![
            "--threads".into(),
            threads.to_string(),
            "bench-raster".into(),
        ];
        if quick {
            args.push("--quick".into());
        }
        let r: raster::RasterBench = serde_json::from_slice(&child(&exe, &args)?)?;
        println!(
            "rasterize d = {} m, {} threads: {} particles in {:.3} s, {:.2} M particles/s",
            r.spacing_m,
            r.threads,
            r.particles,
            r.seconds,
            r.particles_per_s / 1e6
        );
        rasters.push(r);
    }
    let terrain = raster::terrain_read(quick)?;
    println!(
        "terrain read: a {}-cell tile whole {:.1} MB in {:.3} s, a 200 m tank's window {:.2} MB in {:.3} s",
        terrain.tile_cells,
        terrain.whole_bytes as f64 / 1e6,
        terrain.whole_s,
        terrain.window_bytes as f64 / 1e6,
        terrain.window_s
    );
    let census = raster::terrain_census(quick)?;
    println!(
        "terrain census: {} columns, {} particles counted in {:.2} s holding {:.1} MB (the plan's column grid: {:.1} MB)",
        census.columns,
        census.particles,
        census.census_s,
        census.census_peak_bytes / 1e6,
        census.grid_bytes as f64 / 1e6
    );
    println!(
        "a rank of 8: the row table in {:.2} s; {} of {} rows built in {:.2} s; over bands of {} of the window's {} DEM cells: {:.2} s ({} bands) and {:.2} s ({} bands)",
        census.table_s,
        census.strip_rows,
        census.rows,
        census.strip_s,
        census.band_cells,
        census.window_cells,
        census.bands_table_s,
        census.table_bands,
        census.bands_strip_s,
        census.strip_bands
    );
    let (bw1, bw2) = stream_bandwidth();
    println!(
        "memory read bandwidth: {:.1} GB/s (1 thread), {:.1} GB/s (2 threads)",
        bw1 / 1e9,
        bw2 / 1e9
    );
    println!(
        "docs/results.md's figures ({}) against this run:",
        super::claims::MACHINE
    );
    let readme: Vec<serde_json::Value> = claimed
        .into_iter()
        .map(|(what, c, m)| super::claims::row(what, c, m))
        .collect();
    let json = serde_json::json!({
        "machine": {
            "cores": std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1),
            "read_bandwidth_b_per_s_1_thread": bw1,
            "read_bandwidth_b_per_s_2_threads": bw2,
        },
        "targets": {
            "particle_steps_per_s_3d_2_threads_1m": 2.0e6,
            "bytes_per_particle": 120.0,
            "thread_efficiency_1_to_2": 0.85,
            "ko_wall_s": 60.0,
            "rasterize_particles_per_s_2_threads": 5.0e6,
            "site_us_per_fluid_particle_step": 2.0,
        },
        "entries": entries,
        "thread_efficiency": efficiency,
        "comparison_ko_dambreak": ko,
        "rank_scaling": scaling,
        "rasterize": rasters,
        "terrain_read": terrain,
        "terrain_census": census,
        "site": sites,
        "readme_claims": {"machine": super::claims::MACHINE, "figures": readme},
    });
    if let Some(dir) = out.parent() {
        std::fs::create_dir_all(dir)?;
    }
    std::fs::write(out, serde_json::to_string_pretty(&json)?)?;
    println!("wrote {}", out.display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bench_scene_total_is_near_the_target() {
        for (dim, total) in [(2usize, 20_000usize), (3, 30_000)] {
            let n = particles_of(dim, fluid_for_total(dim, total));
            let err = (n as f64 / total as f64 - 1.0).abs();
            assert!(err < 0.03, "{dim}-D: {n} particles for a target of {total}");
        }
    }
}
