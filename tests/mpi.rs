//! Decomposed runs under a real `mpirun` (OpenMPI): 1, 2, 4 and 8 ranks (oversubscribed) give the
//! serial particle state bit for bit (h5diff of the last snapshot, written in id order) and the
//! serial probe series within 1e-12 relative (the probe sums are added over ranks in another
//! order); particle counts are checked every step by the solve itself; a rank without fluid
//! runs; a partition file made for other particles is refused by name; the loads on the bodies
//! (forces.csv) are the serial ones byte for byte; the hazard maps, gauges and building loads of
//! a site on 4 and 8 ranks are the serial ones bit for bit; an inflow buffer built by block
//! gives the serial run.

use std::path::Path;
use std::process::Output;

mod common;

use common::ranks::mpirun;
use common::{csv, runup_command};

/// 3-D dam break, Koshizuka & Oka proportions, coarse (d = L/8), to T = t √(2g/L) ≈ 1.7.
const DAMBREAK: &str = r#"
dim = 3
loads = "all"
spacing = 0.01825
end_time = 0.1
output_interval = 0.05
probe_interval = 0.005
[tank]
lo = [0.0, 0.0, 0.0]
hi = [0.584, 0.146, 0.438]
[[water]]
lo = [0.0, 0.0, 0.0]
hi = [0.146, 0.146, 0.292]
[[probe]]
kind = "front"
name = "front"
[[probe]]
kind = "pressure"
name = "p_wall"
at = [0.0, 0.073, 0.02]
[[probe]]
kind = "height"
name = "h"
at = [0.05, 0.073, 0.0]
"#;

/// 3-D hydrostatic tank, 12 particles deep.
const TANK: &str = r#"
dim = 3
spacing = 0.01
end_time = 0.08
output_interval = 0.04
probe_interval = 0.004
[tank]
lo = [0.0, 0.0, 0.0]
hi = [0.2, 0.1, 0.15]
[[water]]
lo = [0.0, 0.0, 0.0]
hi = [0.2, 0.1, 0.12]
[[probe]]
kind = "pressure"
name = "bottom"
at = [0.1, 0.05, 0.005]
[[probe]]
kind = "pressure"
name = "mid"
at = [0.05, 0.05, 0.06]
"#;

fn check(o: &Output, what: &str) {
    assert!(
        o.status.success(),
        "{what}: {}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

fn probes(dir: &Path) -> Vec<Vec<f64>> {
    csv(&dir.join("probes.csv")).1
}

/// Runs `scene` serially and on each of `ranks`; compares each with the serial run. `extra`:
/// more `solve` arguments for the decomposed runs.
fn same_as_serial(name: &str, text: &str, extra: &[&str], ranks: &[usize]) {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tmp.path().join(format!("{name}.toml"));
    std::fs::write(&scene, text).unwrap();
    let serial = tmp.path().join("serial");
    let o = runup_command()
        .args(["--threads", "1", "solve"])
        .arg(&scene)
        .arg("-o")
        .arg(&serial)
        .output()
        .unwrap();
    check(&o, "serial");
    let reference = probes(&serial);
    assert!(reference.len() > 10);
    for &np in ranks {
        let out = tmp.path().join(format!("np{np}"));
        let o = mpirun(np)
            .args(["-v", "solve"])
            .arg(&scene)
            .args(extra)
            .arg("-o")
            .arg(&out)
            .output()
            .unwrap();
        check(&o, &format!("{name} on {np} ranks"));
        if np > 1 && !extra.is_empty() {
            assert!(
                String::from_utf8_lossy(&o.stderr).contains("repartitioned"),
                "{name} np {np}: no repartition"
            );
        }
        let got = probes(&out);
        assert_eq!(got.len(), reference.len(), "{name} np {np}: samples");
        for (a, b) in got.iter().zip(&reference) {
            for (x, y) in a.iter().zip(b) {
                let tol = 1e-12 * y.abs().max(1e-9);
                assert!(
                    (x - y).abs() <= tol,
                    "{name} np {np}: {x} vs {y} (row {a:?})"
                );
            }
        }
        // The loads on the tank's walls, summed in fixed point: bit for bit.
        let forces = |d: &Path| std::fs::read_to_string(d.join("forces.csv")).unwrap();
        assert!(forces(&serial).lines().count() > 10, "{name}: no loads");
        assert!(
            forces(&serial) == forces(&out),
            "{name} np {np}: forces.csv differs"
        );
        // The particle state (the parts of the ranks merged in id order): bit for bit.
        let stem = common::last_snap_stem(&serial);
        assert_eq!(common::last_snap_stem(&out), stem, "{name} np {np}");
        common::assert_same_snapshot(&serial, &out, &stem, &format!("{name} np {np}"));
        if np > 1 {
            // Each rank wrote its own part; none is the whole set.
            let parts = runup::io::snapshots::files_of(&out, &stem);
            assert_eq!(parts.len(), np, "{name} np {np}: parts {parts:?}");
        }
    }
}

#[test]
fn dambreak_3d_on_1_2_4_8_ranks_matches_serial() {
    // Repartition whenever the load is off by more than 1 % (checked every 10 steps): the
    // particles migrate to new owners mid-run (an all-to-all once, then peers only again)
    // and the state must not notice.
    same_as_serial(
        "dambreak3d",
        DAMBREAK,
        &["--rebalance-every", "10", "--rebalance-threshold", "1.01"],
        &[1, 2, 4, 8],
    );
}

#[test]
fn hydrostatic_3d_on_1_2_4_8_ranks_matches_serial() {
    same_as_serial("tank3d", TANK, &[], &[1, 2, 4, 8]);
}

#[test]
fn ranks_without_fluid_run_and_foreign_partitions_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    // One drop of 2 × 2 × 2 particles in a tank: three of four ranks hold no fluid.
    let drop = TANK
        .replace("hi = [0.2, 0.1, 0.12]", "hi = [0.02, 0.02, 0.02]")
        .replace("end_time = 0.08", "end_time = 0.02");
    let scene = tmp.path().join("drop.toml");
    std::fs::write(&scene, &drop).unwrap();
    let o = mpirun(4)
        .arg("solve")
        .arg(&scene)
        .arg("-o")
        .arg(tmp.path().join("drop"))
        .output()
        .unwrap();
    check(&o, "drop on 4 ranks");
    // A partition of the tank, then a solve of the drop with it: refused by name.
    let tank = tmp.path().join("tank.toml");
    std::fs::write(&tank, TANK).unwrap();
    let part = tmp.path().join("tank-partition.h5");
    let o = runup_command()
        .arg("partition")
        .arg(&tank)
        .args(["--parts", "2", "-o"])
        .arg(&part)
        .output()
        .unwrap();
    check(&o, "partition");
    let stats: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(stats["imbalance"].as_f64().unwrap() < 1.1, "{stats}");
    assert!(stats["edge_cut"].as_u64().unwrap() > 0, "{stats}");
    let o = mpirun(2)
        .arg("solve")
        .arg(&scene)
        .arg("--partition")
        .arg(&part)
        .arg("-o")
        .arg(tmp.path().join("refused"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "a foreign partition was accepted");
    assert!(
        err.contains("tank-partition.h5") && err.contains("made for other particles"),
        "{err}"
    );
    // The matching partition is taken.
    let o = mpirun(2)
        .arg("solve")
        .arg(&tank)
        .arg("--partition")
        .arg(&part)
        .arg("-o")
        .arg(tmp.path().join("with-partition"))
        .output()
        .unwrap();
    check(&o, "solve with its partition");
}

/// Stage 2 on a real site: Merewether (EPSG:32756 DEM + 60 houses) at 2 m, 4 parts.
#[test]
fn partition_of_a_rasterized_site_balances_and_reports_its_halo() {
    let tmp = tempfile::tempdir().unwrap();
    let site = Path::new(env!("CARGO_MANIFEST_DIR")).join("pipeline/sites/merewether/scene.toml");
    let o = runup_command()
        .arg("rasterize")
        .arg(&site)
        .args(["--res", "2", "-o"])
        .arg(tmp.path())
        .output()
        .unwrap();
    check(&o, "rasterize");
    let particles = tmp.path().join("particles.h5");
    let o = runup_command()
        .arg("partition")
        .arg(&particles)
        .args(["--parts", "4"])
        .output()
        .unwrap();
    check(&o, "partition");
    let st: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let loads: Vec<u64> = st["loads"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_u64().unwrap())
        .collect();
    assert_eq!(loads.len(), 4);
    assert!(loads.iter().all(|&l| l > 0), "{st}");
    // METIS k-way default tolerance is 3 %.
    assert!(st["imbalance"].as_f64().unwrap() < 1.05, "{st}");
    let halo = st["halo_fraction"].as_f64().unwrap();
    assert!(halo > 0.0 && halo < 0.3, "{st}");
    assert!(tmp.path().join("partition.h5").exists());
    // Named refusals: no such file, zero parts.
    let o = runup_command()
        .args(["partition", "/nonexistent/particles.h5", "--parts", "2"])
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("/nonexistent/particles.h5"));
    let o = runup_command()
        .arg("partition")
        .arg(&particles)
        .args(["--parts", "0"])
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--parts"));
}

/// `runup verify <case> --ranks 2` re-runs itself under mpirun and writes the JSON of the
/// serial run: the same front metrics, bit for bit (2-D dam break at L/20).
#[test]
fn verify_on_two_ranks_writes_the_serial_json() {
    let tmp = tempfile::tempdir().unwrap();
    let mut json = Vec::new();
    for ranks in [None, Some("2")] {
        let out = tmp.path().join(ranks.unwrap_or("serial"));
        let mut c = runup_command();
        c.args(["verify", "dambreak-ko-2d", "--res", "0.0073", "--out"])
            .arg(&out);
        if let Some(n) = ranks {
            c.args(["--ranks", n]);
        }
        check(&c.output().unwrap(), "verify");
        let v: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(out.join("dambreak-ko-2d.json")).unwrap(),
        )
        .unwrap();
        json.push(v);
    }
    let (a, b) = (&json[0]["metrics"], &json[1]["metrics"]);
    for key in [
        "front_rms_ko",
        "front_rms_mm",
        "front_max_lead_ko",
        "t_end_star",
    ] {
        assert_eq!(a[key], b[key], "{key}");
    }
    let (va, vb) = (
        a["volume_drift_end"].as_f64().unwrap(),
        b["volume_drift_end"].as_f64().unwrap(),
    );
    assert!((va - vb).abs() < 1e-12, "volume drift {va} vs {vb}");
    assert_eq!(json[0]["steps"], json[1]["steps"]);
    assert_eq!(json[1]["ranks"], 2);
}

/// Merewether at 4 m for 2 s on 4 and 8 ranks (the lattice), the study's scene for 3 s on 4
/// (the ground, nodata filled), Seaside at 0.2 m for 8 s on 2 (raised blocks): each rank
/// reads the heights by bands and keeps the hazard cells of its own columns, yet the maps,
/// the gauges, the forces and the final state are the serial run's bit for bit.
#[test]
fn hazard_maps_and_gauges_on_4_and_8_ranks_are_the_serial_ones() {
    site_on_ranks("merewether", "4", "2", &[4, 8], 1000);
    site_on_ranks("merewether-study", "4", "3", &[4], 30);
    site_on_ranks("seaside", "0.2", "8", &[2], 30);
}

fn site_on_ranks(site: &str, res: &str, end: &str, nps: &[usize], forces: usize) {
    let scene =
        Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("pipeline/sites/{site}/scene.toml"));
    let tmp = tempfile::tempdir().unwrap();
    let args = ["--res", res, "--end-time", end];
    let serial = tmp.path().join("serial");
    let o = runup_command()
        .args(["--threads", "1", "solve"])
        .arg(&scene)
        .args(args)
        .arg("-o")
        .arg(&serial)
        .output()
        .unwrap();
    check(&o, "serial");
    for &np in nps {
        let out = tmp.path().join(format!("np{np}"));
        let o = mpirun(np)
            .arg("solve")
            .arg(&scene)
            .args(args)
            .arg("-o")
            .arg(&out)
            .output()
            .unwrap();
        check(&o, &format!("{site} on {np} ranks"));
        common::assert_same_snapshot(&serial, &out, "snap_00001", &format!("{site} np {np}"));
        // Each rank wrote the tile of its own cells; together they are the serial maps.
        assert!(
            !out.join("hazard.h5").exists(),
            "np {np}: a gathered hazard.h5"
        );
        common::assert_same_hazard(&serial, &out, &format!("{site} np {np}"));
        for (f, min) in [("gauges.csv", 100), ("forces.csv", forces)] {
            let (a, b) = (
                std::fs::read(serial.join(f)).unwrap(),
                std::fs::read(out.join(f)).unwrap(),
            );
            assert!(a.len() > min, "serial {f} holds rows");
            assert!(a == b, "np {np}: {f} differs from serial");
        }
        // solve.json gives the largest rank's peak beside rank 0's.
        let info: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("solve.json")).unwrap())
                .unwrap();
        let (max, root) = (
            info["peak_rss_max_rank_bytes"].as_f64().unwrap(),
            info["peak_rss_bytes"].as_f64().unwrap(),
        );
        assert!(
            max > 1e6 && max > 0.5 * root,
            "np {np}: peaks {max} / {root} B"
        );
    }
}

/// An inflow buffer on ranks that build only their blocks: its floor and its first id come
/// from the census, each buffer particle is kept by the owner of its block; on 2 and 4 ranks
/// the serial run bit for bit.
#[test]
fn inflow_channel_on_2_and_4_ranks_matches_serial() {
    same_as_serial("inflow", &common::inflow_channel(0.3, 0.1), &[], &[2, 4]);
}
