//! Outflow (issue 6): fluid entering an outlet leaves the run and is counted; the mass budget
//! (in the domain + out = at the start) closes exactly at every sample, serially and on two
//! ranks, and removed particles are gone from the snapshots.

use std::path::Path;
use std::process::Command;

/// 2-D dam break (L = 0.146 m, d = L/20) whose surge runs into an outlet at the far wall.
const SCENE: &str = r#"
dim = 2
spacing = 0.0073
end_time = 0.5
output_interval = 0.25
probe_interval = 0.01
[tank]
lo = [0.0, 0.0, 0.0]
hi = [0.584, 0.0, 0.438]
[[water]]
lo = [0.0, 0.0, 0.0]
hi = [0.146, 0.0, 0.292]
[[outlet]]
lo = [0.5, 0.0, 0.0]
hi = [0.584, 0.0, 0.438]
[[probe]]
kind = "front"
name = "front"
"#;

fn budget(dir: &Path) -> Vec<(f64, f64, f64)> {
    let csv = std::fs::read_to_string(dir.join("probes.csv")).unwrap();
    let mut lines = csv.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| head.iter().position(|h| *h == n).unwrap();
    let (f, o, i) = (col("fluid_kg"), col("outflow_kg"), col("inflow_kg"));
    lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            (v[f], v[o], v[i])
        })
        .collect()
}

#[test]
fn outlet_removes_fluid_and_the_mass_budget_closes() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tmp.path().join("outlet.toml");
    std::fs::write(&scene, SCENE).unwrap();
    let mut runs = Vec::new();
    for ranks in ["1", "2"] {
        let out = tmp.path().join(format!("np{ranks}"));
        let mut c = Command::new(env!("CARGO_BIN_EXE_runup"));
        c.arg("solve").arg(&scene).arg("-o").arg(&out);
        if ranks != "1" {
            c.args(["--ranks", ranks]);
        }
        let o = c.output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let b = budget(&out);
        // Column of 20 × 40 particles of ρ0 d² each.
        let m0 = 20.0 * 40.0 * 1000.0 * 0.0073f64.powi(2);
        for &(f, o, i) in &b {
            assert_eq!(i, 0.0);
            assert!(
                ((f + o - i) / m0 - 1.0).abs() < 1e-12,
                "budget {f} + {o} vs {m0}"
            );
        }
        let (_, out_end, _) = *b.last().unwrap();
        // By t = 0.5 s (T ≈ 5.8) the surge has hit the far wall: a good part has left.
        assert!(out_end > 0.05 * m0, "outflow {out_end} of {m0}");
        // The last snapshot holds exactly the fluid still in the domain.
        let f = hdf5::File::open(out.join("snap_00002.h5")).unwrap();
        let kind: Vec<u8> = f.dataset("kind").unwrap().read_raw().unwrap();
        let n = kind.iter().filter(|&&k| k == 0).count() as f64;
        assert!((n * 1000.0 * 0.0073f64.powi(2) - b.last().unwrap().0).abs() < 1e-9 * m0);
        let pos: Vec<f64> = f.dataset("position").unwrap().read_raw().unwrap();
        // No fluid left inside the outlet (removed at the start of each step: at most one
        // step's worth may have entered since, well inside d of its face).
        for (k, p) in kind.iter().zip(pos.chunks_exact(3)) {
            if *k == 0 {
                assert!(p[0] < 0.5 + 0.0073, "fluid at x = {} in the outlet", p[0]);
            }
        }
        runs.push(b);
    }
    assert_eq!(runs[0], runs[1], "2 ranks changed the budget");
}
