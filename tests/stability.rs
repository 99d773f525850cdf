//! The stability matrix ends every case within its tolerance or with a named error and
//! a saved last good state, never a panic or a non-finite output; the dam break at the default
//! Δt has no particle inside a wall, at 6× the limit the monitor stops it by name and halving Δt
//! recovers it. The scene parser never panics on mangled input (a property test).

mod common;

use common::{runup, Lcg};
use runup::scene::Scene;
use runup::verify::stability;

#[test]
fn stability_matrix_outcomes() {
    let tmp = tempfile::tempdir().unwrap();
    let res = stability::run(tmp.path()).unwrap();
    assert!(res.len() >= 20, "{} cases", res.len());
    for o in &res {
        assert_ne!(o.outcome, "FAILED", "{}: {}", o.name, o.detail);
        if o.outcome == "stopped" && o.detail.contains("unstable") {
            // A run stopped mid-way names its last good state, and that file exists.
            let path = o.detail.split("last good state: ").nth(1).unwrap();
            let path = path.split(". Remedy").next().unwrap();
            assert!(std::path::Path::new(path).exists(), "{}: {path}", o.name);
        }
    }
    let get = |n: &str| res.iter().find(|o| o.name.starts_with(n)).unwrap();
    let one = get("dam break, Δt 1×");
    assert_eq!(one.outcome, "stable");
    assert!(
        one.detail.contains("max inside solids before projection 0"),
        "{}",
        one.detail
    );
    // 6×: with the mirror free surface the dam break runs within every bound at 5×.
    let five = get("dam break, Δt 6× the limit");
    assert_eq!(five.outcome, "stopped");
    assert!(five.detail.contains("unstable at step"), "{}", five.detail);
    // The recovery really halved the step (the first step after each rollback is
    // half the step the restored state took at the multiplier before: dt_before carries the
    // earlier halvings) and reached the end time.
    let rec = get("dam break, Δt 6×, --on-instability");
    assert_eq!(rec.outcome, "recovered", "{}", rec.detail);
    assert!(!rec.halvings.is_empty() && rec.halvings.len() <= 4);
    for (k, h) in rec.halvings.iter().enumerate() {
        assert_eq!(h.dt_scale, 0.5f64.powi(k as i32 + 1), "{h:?}");
        let ratio = h.dt_after / h.dt_before;
        assert!(ratio <= 0.5 * (1.0 + 1e-9) && ratio > 0.4, "{h:?}");
        assert!(h.back_to < h.failed_at, "{h:?}");
    }
    // α past the depth limit: refused or caught, never silently wrong (volume bound holds).
    let deep = get("tank 40 d deep, α = 0.3");
    assert_eq!(deep.outcome, "stopped", "{}", deep.detail);
    assert_eq!(get("fluid placed overlapping").outcome, "stopped");
    assert!(tmp.path().join("stability.md").exists());
}

#[test]
fn scene_parser_never_panics_on_mangled_input() {
    let base = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("pipeline/dambreak-2d.toml"),
    )
    .unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let tokens = [
        "-1",
        "0",
        "1e308",
        "nan",
        "inf",
        "\"x\"",
        "[]",
        "[1.0]",
        "true",
        "=",
        "[[",
        "]]",
        "\n",
        "dim = 7",
        "spacing = -0.1",
        "[inflow]",
        "[[slope]]",
        "cot = 0",
        "[terrain]",
        "raster = \"missing.tif\"",
        "[hazard]",
        "cell = 0",
        "series = \"nope.txt\"",
    ];
    let (mut rng, mut named) = (Lcg(12345), 0);
    for _ in 0..3000 {
        let mut t: Vec<char> = base.chars().collect();
        for _ in 0..1 + rng.next() % 4 {
            let at = (rng.next() as usize) % t.len().max(1);
            match rng.next() % 3 {
                0 if !t.is_empty() => {
                    t.remove(at);
                }
                1 => {
                    let tok = tokens[(rng.next() as usize) % tokens.len()];
                    for (k, c) in tok.chars().enumerate() {
                        t.insert((at + k).min(t.len()), c);
                    }
                }
                2 => t.truncate(at),
                _ => {}
            }
        }
        let text: String = t.into_iter().collect();
        let r = std::panic::catch_unwind(|| {
            Scene::parse_in(&text, tmp.path()).and_then(|s| s.validate().map(|_| s))
        });
        match r {
            Err(_) => panic!("the scene parser panicked on:\n{text}"),
            Ok(Err(e)) => {
                assert!(!e.to_string().is_empty());
                named += 1;
            }
            Ok(Ok(_)) => {}
        }
    }
    assert!(
        named > 1000,
        "only {named} of 3000 mangled scenes were refused"
    );
}

/// Truncated or wrong files (raster, particles.h5, checkpoint, hazard.h5) give a named error
/// with the file, never a panic, before any compute.
#[test]
fn truncated_and_wrong_inputs_are_named() {
    let tmp = tempfile::tempdir().unwrap();
    let p = |n: &str| tmp.path().join(n);
    let s = |n: &str| p(n).to_str().unwrap().to_string();
    let basin = "dim = 3\nspacing = 0.02\nend_time = 0.02\n[tank]\nlo = [0.0, 0.0, -0.1]\n\
                 hi = [0.2, 0.2, 0.2]\n[[water]]\nlo = [0.0, 0.0, -0.1]\nhi = [0.2, 0.2, 0.0]\n";
    let check = |o: std::process::Output, file: &str| {
        let err = String::from_utf8_lossy(&o.stderr).to_string();
        assert!(!o.status.success(), "accepted {file}");
        assert!(err.contains(file), "error does not name {file}: {err}");
        assert!(!err.contains("panicked"), "panic on {file}: {err}");
    };
    // A terrain raster cut in half.
    let dem = std::fs::read(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("data-samples/okushiri_monai/monai_bathymetry.tif"),
    )
    .unwrap();
    std::fs::write(p("cut.tif"), &dem[..dem.len() / 2]).unwrap();
    std::fs::write(
        p("t.toml"),
        format!("{basin}[terrain]\nraster = \"cut.tif\"\n"),
    )
    .unwrap();
    check(runup(&["solve", &s("t.toml"), "-o", &s("r1")]), "cut.tif");
    // A text file as particles.h5, as checkpoint.bin and as hazard.h5.
    std::fs::write(p("b.toml"), basin).unwrap();
    std::fs::write(p("bad.h5"), "not hdf5").unwrap();
    check(
        runup(&[
            "solve",
            &s("b.toml"),
            "--particles",
            &s("bad.h5"),
            "-o",
            &s("r2"),
        ]),
        "bad.h5",
    );
    let o = runup(&[
        "solve",
        &s("b.toml"),
        "-o",
        &s("r3"),
        "--checkpoint-steps",
        "1",
    ]);
    assert!(o.status.success());
    let cp = p("r3").join("checkpoint.bin");
    let bytes = std::fs::read(&cp).unwrap();
    std::fs::write(&cp, &bytes[..bytes.len() / 3]).unwrap();
    check(runup(&["solve", "--resume", &s("r3")]), "checkpoint.bin");
    std::fs::write(p("r3").join("hazard.h5"), "garbage").unwrap();
    check(runup(&["extract", &s("r3"), "-o", &s("maps")]), "hazard.h5");
}
