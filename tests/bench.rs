//! `runup bench --quick`: the JSON that `make bench` writes names, for every entry, its scheme,
//! dimension, particle count and threads with `particle_steps_per_s` and `bytes_per_particle`,
//! and carries the per-phase breakdown, the thread efficiency, the KO comparison case, the rank
//! scaling and the rasterize throughput. Figures are the machine's; this checks their presence
//! and their internal consistency (phases add up to the step), not their size.

mod common;

#[test]
fn quick_bench_writes_every_field_the_issue_names() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("bench.json");
    let o = common::runup_command()
        .args(["bench", "--quick", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "bench failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let entries = j["entries"].as_array().unwrap();
    assert_eq!(entries.len(), 4, "2-D and 3-D × 1 and 2 threads");
    for e in entries {
        assert_eq!(e["scheme"], "eisph");
        assert!(e["dimension"] == "2d" || e["dimension"] == "3d");
        let n = e["particles"].as_f64().unwrap();
        assert!(
            (n / 100_000.0 - 1.0).abs() < 0.05,
            "particles {n} for a target of 100k"
        );
        let t = e["threads"].as_u64().unwrap();
        assert!(t == 1 || t == 2);
        assert!(e["particle_steps_per_s"].as_f64().unwrap() > 0.0);
        let b = e["bytes_per_particle"].as_f64().unwrap();
        assert!(b > 20.0 && b < 200.0, "{b} B/particle");
        // The phases account for the timed steps.
        let per_step = e["wall_s"].as_f64().unwrap() / e["steps"].as_f64().unwrap();
        let phases: f64 = e["phases_s_per_step"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p[1].as_f64().unwrap())
            .sum();
        assert!(
            (phases / per_step - 1.0).abs() < 0.02,
            "{phases} vs {per_step}"
        );
        assert!(
            e["snapshot_write_s"].as_f64().unwrap() > 0.0,
            "the output phase"
        );
        // Every neighbour pass was timed, and no phase was counted twice (the remainder
        // "other" would go negative).
        for p in e["phases_s_per_step"].as_array().unwrap() {
            let (name, v) = (p[0].as_str().unwrap(), p[1].as_f64().unwrap());
            match name {
                "other" => assert!(v >= 0.0, "phases overlap: other = {v}"),
                _ => assert!(v > 0.0, "phase {name} not timed"),
            }
        }
    }
    assert_eq!(j["thread_efficiency"].as_array().unwrap().len(), 2);
    let ko = &j["comparison_ko_dambreak"];
    assert_eq!(ko["fluid_particles"], 20_000);
    assert_eq!(ko["length_m"], 1.0);
    assert!(ko["steps"].as_u64().unwrap() > 0 && ko["wall_s"].as_f64().unwrap() > 0.0);
    assert_eq!(ko["reference"]["steps"], 35_359);
    assert!(j["rank_scaling"]["speedup_1_to_2"].as_f64().unwrap() > 0.0);
    assert_eq!(j["rasterize"].as_array().unwrap().len(), 2);
    assert!(
        j["machine"]["read_bandwidth_b_per_s_2_threads"]
            .as_f64()
            .unwrap()
            > 1e8
    );
}
