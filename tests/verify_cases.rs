//! Verification cases of issue 2, asserted against their references (release-optimised).

use runup::verify::{run_case, Case, VerifyOptions};

fn opts(spacing: Option<f64>, out: &std::path::Path) -> VerifyOptions {
    VerifyOptions {
        spacing,
        out_dir: Some(out.to_path_buf()),
        ..Default::default()
    }
}

#[test]
fn dambreak_2d_front_against_koshizuka_oka() {
    let dir = tempfile::tempdir().unwrap();
    let l = runup::verify::cases::KO_L;
    for (n, tol) in [(20.0, 0.35), (50.0, 0.30)] {
        let r = run_case(Case::DambreakKo2d, &opts(Some(l / n), dir.path())).unwrap();
        println!("{}", serde_json::to_string_pretty(&r).unwrap());
        let m = &r.metrics;
        assert!(m["front_rms_ko"] <= tol, "L/{n}: front RMS {}", m["front_rms_ko"]);
        assert!(m["volume_drift_end"] < 0.01, "L/{n}: volume drift {}", m["volume_drift_end"]);
        assert!(m["t_end_star"] >= 3.0 - 1e-9);
        assert!(r.pass);
    }
    assert!(dir.path().join("dambreak-ko-2d.png").exists());
}
