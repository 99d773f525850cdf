//! Outflow: fluid entering an outlet leaves the run and is counted; the mass budget
//! (in the domain + out = at the start) closes exactly at every sample, serially and on two
//! ranks, and removed particles are gone from the snapshots.

use std::path::Path;

mod common;

use common::{col, csv};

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

/// Runs `runup solve SCENE -o OUT` on `ranks` ranks ("1": serial) and asserts success.
fn solve(scene: &Path, out: &Path, ranks: &str) {
    let extra: &[&str] = if ranks == "1" {
        &[]
    } else {
        &["--ranks", ranks]
    };
    common::solve(scene, out, extra);
}

fn budget(dir: &Path) -> Vec<(f64, f64, f64)> {
    let (head, rows) = csv(&dir.join("probes.csv"));
    let (f, o, i) = (
        col(&head, "fluid_kg"),
        col(&head, "outflow_kg"),
        col(&head, "inflow_kg"),
    );
    rows.iter().map(|v| (v[f], v[o], v[i])).collect()
}

#[test]
fn outlet_removes_fluid_and_the_mass_budget_closes() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tmp.path().join("outlet.toml");
    std::fs::write(&scene, SCENE).unwrap();
    let mut runs = Vec::new();
    for ranks in ["1", "2"] {
        let out = tmp.path().join(format!("np{ranks}"));
        solve(&scene, &out, ranks);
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
        let snap = runup::io::snapshots::read_merged(&out, "snap_00002").unwrap();
        let kind = &snap.kind;
        let n = kind.iter().filter(|&&k| k == 0).count() as f64;
        assert!((n * 1000.0 * 0.0073f64.powi(2) - b.last().unwrap().0).abs() < 1e-9 * m0);
        // No fluid left inside the outlet (removed at the start of each step: at most one
        // step's worth may have entered since, well inside d of its face).
        for (k, p) in kind.iter().zip(&snap.position) {
            if *k == 0 {
                assert!(p[0] < 0.5 + 0.0073, "fluid at x = {} in the outlet", p[0]);
            }
        }
        runs.push(b);
    }
    assert_eq!(runs[0], runs[1], "2 ranks changed the budget");
}

/// 2-D still tank 20 d deep with an inflow buffer at rest (η = still level, u = 0) over its
/// first 5 columns, or plain: the largest fluid speed from 0.5 s to `end` (s), / √(gH).
fn still_tank_speed(with_inflow: bool, end: f64) -> f64 {
    let tmp = tempfile::tempdir().unwrap();
    let x0 = if with_inflow { 0.05 } else { 0.0 };
    let mut text = format!(
        "dim = 2\nspacing = 0.01\nend_time = {end}\nprobe_interval = 0.01\n\
         [tank]\nlo = [0.0, 0.0, 0.0]\nhi = [0.4, 0.0, 0.3]\n\
         [[water]]\nlo = [{x0}, 0.0, 0.0]\nhi = [0.4, 0.0, 0.2]\n"
    );
    if with_inflow {
        text += "[inflow]\nx = 0.05\neta = 0.2\nu = 0.0\n";
    }
    let scene = tmp.path().join("tank.toml");
    std::fs::write(&scene, text).unwrap();
    let out = tmp.path().join("run");
    solve(&scene, &out, "1");
    let (head, rows) = csv(&out.join("probes.csv"));
    let (cu, ci) = (col(&head, "u_max"), col(&head, "inflow_kg"));
    let mut umax: f64 = 0.0;
    for v in rows {
        assert_eq!(v[ci], 0.0, "a buffer at rest lets nothing in");
        if v[0] >= 0.5 {
            umax = umax.max(v[cu]);
        }
    }
    umax / (9.81f64 * 0.2).sqrt()
}

/// A still tank with an inflow of η = const, u = 0 stays still: spurious speed
/// < 1 % of √(gH) (the bound asked of an inflow at rest), checked over 0.5–2 s. Measured with the mirror free
/// surface over 0.5–3 s: 0.74 % with the buffer, 0.48 % without it (docs/numerics.md "Free
/// surface"); with the older P = 0-only surface the plain tank passed 1 % by 0.1 s, reached
/// 4.7 % at 1 s and 18 % at 3 s.
#[test]
fn still_inflow_keeps_a_tank_still() {
    let (with, without) = (still_tank_speed(true, 2.0), still_tank_speed(false, 2.0));
    println!("spurious speed / √(gH): with inflow {with}, without {without}");
    assert!(with < 0.01, "with inflow {with} √(gH)");
    assert!(without < 0.01, "without inflow {without} √(gH)");
}

/// Inflow u = 0.1 m/s, η = 0.1 m into a channel that drains through an outlet; the
/// budget in + out = start + inflow closes exactly at every sample (1 and 2 ranks alike) and
/// the inflow mass is the flux ρ0 u η t within one lattice column. Run at the fixed
/// gravity-number step (G = 9e-5, 9.0 kg at 1 s): at the depth law's larger steps one or two
/// particles flow back across the plane and are returned to the buffer (8.9 kg at G = 1e-3,
/// 8.8 kg at 3e-4, whatever the sweeps), 0.1–0.2 kg under this bound; the budget stays exact
/// (docs/decisions.md "Step limit by depth").
#[test]
fn inflow_flux_and_budget_close() {
    let tmp = tempfile::tempdir().unwrap();
    let d = 0.01;
    let text = format!(
        "dim = 2\nspacing = {d}\nend_time = 1.0\nprobe_interval = 0.02\n\
         [tank]\nlo = [0.0, 0.0, 0.0]\nhi = [1.0, 0.0, 0.3]\n\
         [[water]]\nlo = [0.05, 0.0, 0.0]\nhi = [1.0, 0.0, 0.1]\n\
         [[outlet]]\nlo = [0.9, 0.0, 0.0]\nhi = [1.0, 0.0, 0.3]\n\
         [inflow]\nx = 0.05\neta = 0.1\nu = 0.1\n\
         [scheme.dt]\ngravity_law = \"fixed\"\n"
    );
    let scene = tmp.path().join("channel.toml");
    std::fs::write(&scene, text).unwrap();
    let mut runs = Vec::new();
    for ranks in ["1", "2"] {
        let out = tmp.path().join(format!("np{ranks}"));
        solve(&scene, &out, ranks);
        let b = budget(&out);
        let m = 1000.0 * d * d;
        let m0 = b[0].0 + b[0].1 - b[0].2;
        for &(f, o, i) in &b {
            assert!(
                ((f + o - i) / m0 - 1.0).abs() < 1e-12,
                "budget {f} + {o} − {i} vs {m0}"
            );
        }
        // ρ0 u η t over the 10 lattice rows of the buffer, within one column (10 particles).
        let (_, _, inflow) = *b.last().unwrap();
        let flux = 1000.0 * 0.1 * 0.1 * 1.0;
        assert!(
            (inflow - flux).abs() <= 10.0 * m + 1e-9,
            "inflow {inflow} kg vs flux {flux} kg"
        );
        assert!(b.last().unwrap().1 > 0.0, "nothing reached the outlet");
        runs.push(b);
    }
    assert_eq!(runs[0], runs[1], "2 ranks changed the budget");
    // And the particle state, bit for bit (particles that entered on one rank, moved on).
    common::assert_same_snapshot(
        &tmp.path().join("np1"),
        &tmp.path().join("np2"),
        "snap_00001",
        "an inflow channel on 2 ranks",
    );
}
