//! An inflow along a line whose η(t) varies along it: named stations, interpolated in y
//! between them (docs/decisions.md "Inflow along a line"). A y-varying record makes a y-varying
//! wave at the line, the mass budget closes exactly, one station is the uniform series, and
//! stations off the line, out of order, at one position, or with records that do not cover
//! the run are refused by name before any compute.

mod common;

use common::{col, csv, runup};
use runup::scene::Scene;
use std::path::Path;

/// A 3-D channel 1.2 m long, 1 m wide, 0.2 m deep at d = 0.05 m with an inflow at x = 0.1 m:
/// station S (y = 0.1 m) holds still, station N (y = 0.9 m) raises the level by 4 cm over
/// 0.2 s. Gauges 0.2 m past the plane at y = 0.1, 0.5 and 0.9 m.
fn channel(dir: &Path, stations: &str) -> std::path::PathBuf {
    std::fs::write(dir.join("still.txt"), "0 0\n10 0\n").unwrap();
    std::fs::write(dir.join("rise.txt"), "t eta\n0 0\n0.2 0.04\n10 0.04\n").unwrap();
    let scene = format!(
        "dim = 3\nspacing = 0.05\nend_time = 0.6\nprobe_interval = 0.02\n\
         [tank]\nlo = [0.0, 0.0, 0.0]\nhi = [1.2, 1.0, 0.5]\n\
         [[water]]\nlo = [0.1, 0.0, 0.0]\nhi = [1.2, 1.0, 0.2]\n\
         [inflow]\nx = 0.1\neta = 0.2\n{stations}\n\
         [[probe]]\nname = \"south\"\nkind = \"level\"\nat = [0.3, 0.1, 0.0]\n\
         [[probe]]\nname = \"middle\"\nkind = \"level\"\nat = [0.3, 0.5, 0.0]\n\
         [[probe]]\nname = \"north\"\nkind = \"level\"\nat = [0.3, 0.9, 0.0]\n"
    );
    let path = dir.join("line.toml");
    std::fs::write(&path, scene).unwrap();
    path
}

const TWO: &str = "[[inflow.station]]\nname = \"S\"\ny = 0.1\nseries = \"still.txt\"\n\
                   [[inflow.station]]\nname = \"N\"\ny = 0.9\nseries = \"rise.txt\"\n";

#[test]
fn a_line_varying_in_y_makes_a_wave_varying_in_y_and_keeps_its_mass() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = channel(tmp.path(), TWO);
    let out = tmp.path().join("run");
    common::solve(&scene, &out, &[]);
    let (head, rows) = csv(&out.join("probes.csv"));
    let rise = |name: &str| {
        let c = col(&head, name);
        rows.iter()
            .map(|r| r[c] - rows[0][c])
            .fold(f64::MIN, f64::max)
    };
    let (s, m, n) = (rise("south"), rise("middle"), rise("north"));
    println!("level rise at the line's south / middle / north: {s:.4} / {m:.4} / {n:.4} m");
    // Station N raises its lanes 4 cm (0.8 d), station S none; the middle lies halfway.
    assert!(n >= 0.025, "north rose {n} m, its station 0.04 m");
    assert!(s <= 0.5 * n, "south rose {s} m against the north's {n} m");
    assert!(m > s && m < n, "the middle {m} m not between {s} and {n}");
    // The mass budget: fluid in the domain = at the start + in through the line, exactly.
    let (f, i) = (col(&head, "fluid_kg"), col(&head, "inflow_kg"));
    let last = rows.last().unwrap();
    assert!(last[i] > 0.0, "nothing came in");
    assert_eq!(last[f], rows[0][f] + last[i], "mass budget does not close");
}

/// In 2-D a line is a point: one station with η in its first column and `velocity =
/// "linear"` drives the buffer exactly as the uniform `series` does.
#[test]
fn one_station_is_the_uniform_series() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("s.txt"), "0 0\n0.1 0.02\n0.3 0.03\n1 0.0\n").unwrap();
    let base = "dim = 2\nspacing = 0.02\nend_time = 0.4\nprobe_interval = 0.05\n\
                [tank]\nlo = [0.0, 0.0, 0.0]\nhi = [1.0, 0.0, 0.4]\n\
                [[water]]\nlo = [0.06, 0.0, 0.0]\nhi = [1.0, 0.0, 0.1]\n\
                [inflow]\nx = 0.06\neta = 0.1\nvelocity = \"linear\"\n\
                [[probe]]\nname = \"g\"\nkind = \"level\"\nat = [0.4, 0.0, 0.0]\n";
    let mut runs = Vec::new();
    for (name, drive) in [
        ("series", "series = \"s.txt\"\n"),
        (
            "station",
            "[[inflow.station]]\nname = \"G\"\nseries = \"s.txt\"\n",
        ),
    ] {
        let path = tmp.path().join(format!("{name}.toml"));
        let text = base.replace(
            "velocity = \"linear\"\n",
            &format!("velocity = \"linear\"\n{drive}"),
        );
        std::fs::write(&path, text).unwrap();
        let out = tmp.path().join(name);
        common::solve(&path, &out, &[]);
        runs.push(std::fs::read_to_string(out.join("probes.csv")).unwrap());
    }
    assert_eq!(runs[0], runs[1], "one station differs from the series");
    let (head, rows) = csv(&tmp.path().join("series/probes.csv"));
    let g = col(&head, "g");
    let rise = rows
        .iter()
        .map(|r| r[g] - rows[0][g])
        .fold(f64::MIN, f64::max);
    assert!(rise > 0.01, "the wave did not reach the gauge: {rise} m");
}

#[test]
fn bad_stations_are_named_before_compute() {
    let tmp = tempfile::tempdir().unwrap();
    let good = channel(tmp.path(), TWO);
    assert!(Scene::load(&good).is_ok());
    let text = std::fs::read_to_string(&good).unwrap();
    let cases: &[(&str, &str, &str)] = &[
        ("y = 0.9", "y = 1.5", "inflow.station[1].y"),
        ("y = 0.9", "y = 0.05", "increasing y"),
        ("y = 0.9", "y = 0.1", "overlap"),
        ("name = \"N\"", "name = \"S\"", "inflow.station[1].name"),
        (
            "series = \"rise.txt\"",
            "series = \"rise.txt\"\neta_column = 3",
            "column 3",
        ),
        (
            "eta = 0.2\n",
            "eta = 0.2\ntime_offset = 9.5\n",
            "covering the run",
        ),
        (
            "eta = 0.2\n",
            "eta = 0.2\ntime_offset = -1\n",
            "covering the run",
        ),
        (
            "eta = 0.2\n",
            "eta = 0.2\nseries = \"still.txt\"\n",
            "either one series",
        ),
        (
            "series = \"rise.txt\"",
            "series = \"nothere.txt\"",
            "nothere.txt",
        ),
    ];
    for (from, to, want) in cases {
        let path = tmp.path().join("bad.toml");
        std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
        let err = Scene::load(&path).unwrap_err().to_string();
        assert!(err.contains(want), "{from} → {to}: {err}");
        // The command line names it too, and computes nothing.
        let o = runup(&[
            "solve",
            path.to_str().unwrap(),
            "-o",
            tmp.path().join("r").to_str().unwrap(),
        ]);
        assert!(!o.status.success());
        assert!(!tmp.path().join("r/probes.csv").exists());
    }
    // A 2-D line is a point: one station.
    let two_d = text
        .replace("dim = 3", "dim = 2")
        .replace("hi = [1.2, 1.0, 0.5]", "hi = [1.2, 0.0, 0.5]");
    let path = tmp.path().join("bad2.toml");
    std::fs::write(&path, two_d).unwrap();
    let err = Scene::load(&path).unwrap_err().to_string();
    assert!(err.contains("a 2-D line is a point"), "{err}");
}
