//! The active set (docs/decisions.md "Active set"): static solids with no fluid near
//! them leave the step's arrays and come back when water comes near. A run with it and one
//! with every particle (`--all-particles`) give the same final state bit for bit, the same
//! gauges and probes (to round-off of the array sums: 1e-12 relative), and the same hazard
//! fields, while the held-out solids are most of a site's particles. A decomposed run (which
//! keeps every particle) gives the serial state bit for bit, the site's neighbour lists
//! included. The runs with every particle test their candidates in f64, the others in the
//! vector lanes of this CPU (`--lanes`, docs/decisions.md "Performance").

use std::path::Path;
use std::process::Command;

mod common;

use common::csv;

fn last_snapshot(dir: &Path) -> std::path::PathBuf {
    let mut snaps: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .unwrap()
                .to_string_lossy()
                .starts_with("snap_")
        })
        .collect();
    snaps.sort();
    snaps.pop().expect("a snapshot")
}

/// h5diff of two files (with `exclude`: objects whose attributes are left out), asserting
/// that they agree.
fn same_h5(a: &Path, b: &Path, exclude: &[&str]) {
    let mut c = Command::new("h5diff");
    for e in exclude {
        c.args(["--exclude-attribute", e]);
    }
    let o = c.arg(a).arg(b).output().unwrap();
    assert!(
        o.status.success(),
        "{} and {} differ:\n{}{}",
        a.display(),
        b.display(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

/// Every number of two CSV files within 1e-12 relative (the same rows and columns).
fn same_csv(a: &Path, b: &Path) {
    let ((ha, ra), (hb, rb)) = (csv(a), csv(b));
    assert_eq!(ha, hb);
    assert_eq!(ra.len(), rb.len(), "{}: rows", a.display());
    for (x, y) in ra.iter().zip(&rb) {
        for (u, v) in x.iter().zip(y) {
            let same = u == v || (u - v).abs() <= 1e-12 * v.abs().max(1e-9);
            assert!(same, "{}: {u} vs {v} in {x:?}", a.display());
        }
    }
}

fn step_cost(dir: &Path) -> serde_json::Value {
    let t = std::fs::read_to_string(dir.join("solve.json")).unwrap();
    serde_json::from_str::<serde_json::Value>(&t).unwrap()["step_cost"].clone()
}

/// Runs `scene` with and without the active set, asserts the same results and returns the
/// step costs (with, without).
fn with_and_without(scene: &Path, extra: &[&str]) -> (serde_json::Value, serde_json::Value) {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("active"), tmp.path().join("all"));
    let mut args = vec!["--threads", "1"];
    args.extend_from_slice(extra);
    common::solve(scene, &a, &args);
    // The reference also runs the candidate test in f64 (`--lanes portable`; the other in
    // the widest lanes of this CPU): neither changes a bit.
    args.extend_from_slice(&["--all-particles", "--lanes", "portable"]);
    common::solve(scene, &b, &args);
    same_h5(&last_snapshot(&a), &last_snapshot(&b), &[]);
    same_csv(&a.join("probes.csv"), &b.join("probes.csv"));
    if a.join("gauges.csv").exists() {
        same_csv(&a.join("gauges.csv"), &b.join("gauges.csv"));
    }
    if common::hazard_written(&a) {
        common::assert_same_hazard(&a, &b, "hazard maps");
    }
    (step_cost(&a), step_cost(&b))
}

/// The default site at 4 m for 3 s (the reservoir's surge into the first streets): the same
/// results, and fewer than a third of the particles in the step's arrays.
#[test]
fn merewether_with_the_active_set_is_the_run_with_every_particle() {
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("pipeline/sites/merewether/scene.toml");
    let (with, without) = with_and_without(&scene, &["--res", "4", "--end-time", "3"]);
    println!("with: {with}\nwithout: {without}");
    let all = without["array_particles_per_step"].as_f64().unwrap();
    let active = with["array_particles_per_step"].as_f64().unwrap();
    assert!(active < all / 3.0, "{active} of {all} particles per step");
    assert!(with["held_out_solids_at_end"].as_u64().unwrap() > 0);
    assert_eq!(without["held_out_solids_at_end"].as_u64(), Some(0));
    assert_eq!(
        with["fluid_particles_per_step"],
        without["fluid_particles_per_step"]
    );
}

/// A surge over a long dry floor fed by an inflow buffer (moving solids that must never be
/// held out) into an outlet: the floor ahead of the front joins as the front arrives.
#[test]
fn an_inflow_surge_over_a_dry_floor_with_the_active_set_is_the_same() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tmp.path().join("surge.toml");
    std::fs::write(
        &scene,
        "dim = 2\nspacing = 0.01\nend_time = 0.8\noutput_interval = 0.4\nprobe_interval = 0.02\n\
         [tank]\nlo = [0.0, 0.0, 0.0]\nhi = [2.0, 0.0, 0.3]\n\
         [[water]]\nlo = [0.05, 0.0, 0.0]\nhi = [0.3, 0.0, 0.1]\n\
         [inflow]\nx = 0.05\neta = 0.1\nu = 0.3\n\
         [[outlet]]\nlo = [1.9, 0.0, 0.0]\nhi = [2.0, 0.0, 0.3]\n\
         [[probe]]\nkind = \"front\"\nname = \"front\"\n",
    )
    .unwrap();
    let (with, without) = with_and_without(&scene, &[]);
    println!("with: {with}\nwithout: {without}");
    let (a, b) = (
        with["array_particles_per_step"].as_f64().unwrap(),
        without["array_particles_per_step"].as_f64().unwrap(),
    );
    assert!(a < 0.9 * b, "{a} vs {b} particles per step");
}

/// The default site at 4 m for 2 s on 2 MPI ranks, each with its active set (the wet blocks
/// of both ranks mark what stays) and the lists of its fluid's neighbours, against the serial
/// run: the same final state, gauges, probes and hazard fields bit for bit, and the same
/// solids held out.
#[test]
fn merewether_on_two_ranks_is_the_serial_run_with_the_active_set() {
    two_ranks_against_serial("pipeline/sites/merewether/scene.toml", "2", &[]);
}

/// As above with the blocks split again every 5 steps (a threshold every load passes): the
/// held-out solids rejoin before each repartition, migrate to their new owners and are held
/// out there again, without a bit of difference.
#[test]
fn merewether_on_two_ranks_repartitioning_is_the_serial_run() {
    two_ranks_against_serial(
        "pipeline/sites/merewether/scene.toml",
        "1",
        &["--rebalance-every", "5", "--rebalance-threshold", "1.0"],
    );
}

/// The study's Merewether at 4 m for 100 s (a volume source on one rank's ground,
/// Manning friction by region, the column sums over ranks) on 2 ranks against serial: bit
/// for bit, probes and the mass budget included.
#[test]
fn merewether_study_on_two_ranks_is_the_serial_run() {
    two_ranks_against_serial("pipeline/sites/merewether-study/scene.toml", "100", &[]);
}

fn two_ranks_against_serial(scene: &str, end: &str, mpi_extra: &[&str]) {
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join(scene);
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("serial"), tmp.path().join("np2"));
    let args = ["--res", "4", "--end-time", end];
    common::solve(&scene, &a, &[&["--threads", "1"], &args[..]].concat());
    let o = Command::new("mpirun")
        .args([
            "--allow-run-as-root",
            "--oversubscribe",
            "--bind-to",
            "none",
        ])
        .args(["-np", "2", "-x", "RAYON_NUM_THREADS=1"])
        .arg(env!("CARGO_BIN_EXE_runup"))
        .arg("solve")
        .arg(&scene)
        .args(args)
        .args(mpi_extra)
        .arg("-o")
        .arg(&b)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stem = common::last_snap_stem(&a);
    assert_eq!(common::last_snap_stem(&b), stem);
    common::assert_same_snapshot(&a, &b, &stem, "2 ranks against serial");
    same_csv(&a.join("gauges.csv"), &b.join("gauges.csv"));
    same_csv(&a.join("probes.csv"), &b.join("probes.csv"));
    if common::hazard_written(&a) {
        common::assert_same_hazard(&a, &b, "hazard maps");
    }
    let (serial, ranks) = (step_cost(&a), step_cost(&b));
    println!("serial: {serial}\n2 ranks: {ranks}");
    let held = serial["held_out_solids_at_end"].as_u64().unwrap();
    assert!(held > 0, "{serial}");
    assert_eq!(
        ranks["held_out_solids_at_end"].as_u64(),
        Some(held),
        "{ranks}"
    );
    let all = serial["array_particles_per_step"].as_f64().unwrap();
    let np2 = ranks["array_particles_per_step"].as_f64().unwrap();
    // Both ranks' arrays together: the serial run's plus the ghosts, far below every particle.
    assert!(
        np2 < 2.0 * all,
        "{np2} particles per step on 2 ranks, serial {all}"
    );
}
