//! the property test: mangled DEM values, inflow series files and checkpoint bytes never
//! make the binary panic or hang; each gives a named error or a run with finite output.

mod common;

use common::{basin, checkpointed_run, runup_timed, s, write_dem, Lcg};
use std::path::Path;

/// Runs `args` with a time bound and asserts the property: no panic, no hang, and either a
/// named error or a run whose probes.csv holds only finite numbers.
fn named_or_finite(args: &[&str], out: &Path, what: &str) -> bool {
    let (o, secs) = runup_timed(args, 60.0);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(secs < 60.0, "{what}: hung ({secs} s)");
    assert!(!err.contains("panicked"), "{what}: panic: {err}");
    if o.status.success() {
        let csv = std::fs::read_to_string(out.join("probes.csv")).unwrap_or_default();
        for v in csv.lines().skip(1).flat_map(|l| l.split(',')) {
            assert!(
                v.parse::<f64>().is_ok_and(f64::is_finite),
                "{what}: {v} in probes.csv"
            );
        }
        true
    } else {
        assert!(err.starts_with("error: "), "{what}: unnamed failure: {err}");
        false
    }
}

#[test]
fn mangled_dem_values_series_and_checkpoints_give_named_errors_or_finite_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let mut rng = Lcg(18);
    let values = [
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        1e30,
        -1e30,
        1e5,
        -1e5,
        0.0,
        -0.05,
        0.05,
        -9999.0,
        1e-300,
    ];
    let out = d.join("r");
    let (mut ok, mut named) = (0, 0);
    for k in 0..20 {
        // A slope with a random block of odd values.
        let (v, i0, j0, w) = (
            *rng.pick(&values),
            rng.next() % 20,
            rng.next() % 20,
            1 + rng.next() % 20,
        );
        write_dem(
            &d.join("dem.tif"),
            None,
            0.0,
            0.0,
            0.01,
            (20, 20),
            |x, y| {
                let (i, j) = ((x / 0.01) as u64, (y / 0.01) as u64);
                if i >= i0 && i < i0 + w && j >= j0 && j < j0 + w {
                    v
                } else {
                    -0.08 + 0.1 * x
                }
            },
        );
        let fill = if k % 2 == 0 {
            "nodata = \"fill\"\n"
        } else {
            ""
        };
        let scene = basin(d, fill);
        let args = ["solve", &s(&scene), "-o", &s(&out), "--overwrite"];
        if named_or_finite(&args, &out, &format!("DEM block {v} at ({i0}, {j0}) × {w}")) {
            ok += 1;
        } else {
            named += 1;
        }
    }
    // Series files of random rows.
    let tokens = [
        "0", "0.5", "1", "-1", "1e30", "-1e30", "nan", "inf", "0.01", "x", "", ";", "2", "0.1",
    ];
    let scene = d.join("inflow.toml");
    std::fs::write(
        &scene,
        "dim = 2\nspacing = 0.02\nend_time = 0.05\n[tank]\nlo = [0.0, 0.0, 0.0]\n\
         hi = [1.0, 0.0, 0.4]\n[[water]]\nlo = [0.1, 0.0, 0.0]\nhi = [1.0, 0.0, 0.2]\n\
         [inflow]\nx = 0.1\neta = 0.2\nseries = \"s.txt\"\n",
    )
    .unwrap();
    for k in 0..20 {
        let rows: Vec<String> = (0..1 + rng.next() % 5)
            .map(|r| {
                let cols: Vec<&str> = (0..1 + rng.next() % 3)
                    .map(|_| *rng.pick(&tokens))
                    .collect();
                if k % 3 == 0 {
                    format!("{} {}", r, cols.join(" "))
                } else {
                    cols.join(" ")
                }
            })
            .collect();
        std::fs::write(d.join("s.txt"), rows.join("\n")).unwrap();
        let args = ["solve", &s(&scene), "-o", &s(&out), "--overwrite"];
        if named_or_finite(&args, &out, &format!("series {rows:?}")) {
            ok += 1;
        } else {
            named += 1;
        }
    }
    // Checkpoint bytes: flips, truncations, junk appended, a zeroed header.
    let run = checkpointed_run(d, "c", "0.146", "0.03");
    let cp = run.join("checkpoint.bin");
    let good = std::fs::read(&cp).unwrap();
    for k in 0..20 {
        let mut b = good.clone();
        match k % 4 {
            0 => {
                let i = rng.next() as usize % b.len();
                b[i] ^= 1 << (rng.next() % 8);
            }
            1 => b.truncate(rng.next() as usize % b.len()),
            2 => b.extend((0..1 + rng.next() % 64).map(|x| x as u8)),
            _ => {
                let n = b.len().min(8);
                b[..n].fill(0)
            }
        }
        std::fs::write(&cp, &b).unwrap();
        let args = ["solve", "--resume", &s(&run), "--end-time", "0.04"];
        let (o, _) = runup_timed(&args, 60.0);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "mangled checkpoint {k} resumed");
        assert!(
            err.contains("checkpoint.bin") && !err.contains("panicked"),
            "{err}"
        );
        named += 1;
    }
    assert!(ok > 0 && named > 20, "{ok} finished, {named} refused");
}
