//! `runup report` end to end at the coarsest level: every scheme and the EISPH sweep run, the
//! report's numbers are those of the run records it points to, and the files are written.

mod common;

#[test]
fn report_runs_end_to_end_on_the_coarsest_level() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("rep");
    let o = common::runup_command()
        .args(["report", "--levels", "12", "--spheric-res", "0.1", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    let rows = j["rows"].as_array().unwrap();
    // Dam break: 3 schemes × 1 level + 2 Δt + 2 α variants of EISPH; SPHERIC: 3 schemes.
    assert_eq!(rows.len(), 10);
    let pareto = j["pareto"].as_array().unwrap();
    assert_eq!(pareto.len(), 10);
    for case in ["dambreak-ko-2d", "spheric2-3d"] {
        let on_front = rows
            .iter()
            .zip(pareto)
            .filter(|(r, p)| r["case"] == case && **p == true);
        assert!(on_front.count() >= 1, "{case}: no Pareto point");
    }
    for r in rows.iter().filter(|r| r["case"] == "spheric2-3d") {
        let rec = &r["record"];
        let dir = out.join(r["run_dir"].as_str().unwrap());
        let run: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("spheric2-3d.json")).unwrap())
                .unwrap();
        for k in [
            "p1_peak_filtered_rel_error",
            "p1_arrival_error_s",
            "h2_rms_m",
            "h4_rms_m",
        ] {
            assert_eq!(run["metrics"][k], rec["metrics"][k], "{k}");
            assert!(rec["metrics"][k].as_f64().unwrap().is_finite(), "{k}");
        }
        // Heights within the tank's depth scale: the reservoir starts 0.55 m deep.
        assert!(rec["metrics"]["h4_rms_m"].as_f64().unwrap() < 0.2);
    }
    for r in rows.iter().filter(|r| r["case"] == "dambreak-ko-2d") {
        let rec = &r["record"];
        let dir = out.join(r["run_dir"].as_str().unwrap());
        let run: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(dir.join("dambreak-ko-2d.json")).unwrap(),
        )
        .unwrap();
        assert_eq!(
            run["metrics"]["front_rms_ko"],
            rec["metrics"]["front_rms_ko"]
        );
        assert_eq!(run["scheme"], r["scheme"]);
        let rms = rec["metrics"]["front_rms_ko"].as_f64().unwrap();
        // Every scheme leads the experiment, and none is off by more than the column width.
        assert!(rms > 0.0 && rms < 1.0, "{rms}");
        assert!(rec["metrics"]["front_max_lead_ko"].as_f64().unwrap() > 0.0);
        assert!(rec["wall_s"].as_f64().unwrap() > 0.0);
    }
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("cores") && md.contains("| wcsph |") && md.contains("| isph |"));
    assert!(md.contains("SPHERIC Test 2") && md.contains("H2 RMS"));
    for case in ["dambreak-ko-2d", "spheric2-3d"] {
        let png = out.join(format!("error_vs_time_{case}.png"));
        assert_eq!(&std::fs::read(png).unwrap()[1..4], b"PNG");
    }
}
