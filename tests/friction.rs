//! Manning bed friction against the normal depth of a uniform channel,
//! h_n = (q n / √S)^(3/5) (the Manning formula with the wide channel's R = h; Chow 1959,
//! "Open-Channel Hydraulics", ch. 5). The channel is 2-D and 8 m long. Its floor is flat; gravity's x component g S stands for the slope
//! S = 0.02 (the inclined frame). An inflow buffer feeds q = 0.3 m²/s at h = 0.10 m, 3 m/s,
//! and an outlet takes the water out at the far end. With n = 0.02 the flow is supercritical
//! (h_n = 0.150 m, Fr = 1.65), so its depth is set from upstream: it thickens from the inflow
//! towards h_n. Without friction it keeps thinning as it speeds up down the slope.

mod common;

use common::{col, csv};
use std::path::Path;

/// q n / √S at q = 0.3 m²/s, S = 0.02, to the power 3/5: h_n, m.
fn normal_depth(n: f64) -> f64 {
    (0.3 * n / 0.02f64.sqrt()).powf(0.6)
}

/// Runs the channel at spacing `d` (m) with Manning `n`; returns the mean water height of
/// the gauges at x = 6 and 7 m over the last 2 s of 8 (the steady part), m.
fn channel_depth(dir: &Path, d: f64, n: f64) -> f64 {
    let scene = dir.join(format!("channel-{n}.toml"));
    let mut probes = String::new();
    for x in [6.0, 7.0] {
        probes += &format!("[[probe]]\nkind = \"height\"\nname = \"h{x}\"\nat = [{x}, 0.0, 0.0]\n");
    }
    std::fs::write(
        &scene,
        format!(
            "dim = 2\nspacing = {d}\nend_time = 8.0\nprobe_interval = 0.05\n\
             [tank]\nlo = [0.0, 0.0, 0.0]\nhi = [8.0, 0.0, 0.5]\n\
             [inflow]\nx = 0.1\neta = 0.10\nu = 3.0\n\
             [[outlet]]\nlo = [7.7, 0.0, 0.0]\nhi = [8.0, 0.0, 0.5]\n\
             [scheme]\ngravity_x = {gx}\n\
             [friction]\nn = {n}\n{probes}",
            gx = 0.02 * 9.81,
        ),
    )
    .unwrap();
    let out = dir.join(format!("run-{n}"));
    common::solve(&scene, &out, &["--threads", "1"]);
    let (head, rows) = csv(&out.join("probes.csv"));
    let (t, a, b) = (col(&head, "t"), col(&head, "h6"), col(&head, "h7"));
    let late: Vec<f64> = rows
        .iter()
        .filter(|r| r[t] >= 6.0)
        .flat_map(|r| [r[a], r[b]])
        .collect();
    // The inflow and the outflow balance over the steady part (within 5 %).
    let (fi, fo) = (col(&head, "inflow_kg"), col(&head, "outflow_kg"));
    let (first, last) = (
        rows.iter().find(|r| r[t] >= 6.0).unwrap(),
        rows.last().unwrap(),
    );
    let (q_in, q_out) = (last[fi] - first[fi], last[fo] - first[fo]);
    println!("n = {n}: inflow {q_in:.1} kg, outflow {q_out:.1} kg over the last 2 s");
    assert!(
        (q_out - q_in).abs() <= 0.05 * q_in,
        "not steady: {q_in} kg in, {q_out} kg out"
    );
    late.iter().sum::<f64>() / late.len() as f64
}

fn check(d: f64) {
    let tmp = tempfile::tempdir().unwrap();
    let n = 0.02;
    let (h, h0, hn) = (
        channel_depth(tmp.path(), d, n),
        channel_depth(tmp.path(), d, 0.0),
        normal_depth(n),
    );
    println!(
        "d = {d}: h = {h:.4} m with n = {n} (h_n = {hn:.4} m, {:+.1} %), {h0:.4} m without",
        100.0 * (h / hn - 1.0)
    );
    assert!((h / hn - 1.0).abs() <= 0.10, "h = {h} m, h_n = {hn} m");
    // The control: without friction the same inflow runs thinner than 0.85 h_n, so it is the
    // bed stress that holds the depth.
    assert!(h0 < 0.85 * hn, "frictionless h = {h0} m, h_n = {hn} m");
}

/// Six particles across the normal depth.
#[test]
fn manning_holds_the_normal_depth_of_a_steep_channel() {
    check(0.025);
}

/// Twelve particles across the normal depth.
#[test]
#[ignore = "the fine level: make verify"]
fn manning_holds_the_normal_depth_at_twelve_particles() {
    check(0.0125);
}
