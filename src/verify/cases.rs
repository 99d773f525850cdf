//! Scene definitions of the verification cases (docs/numerics.md "Verification"), built as ordinary
//! scenes so that they test the code the sites use.

use crate::scene::{BoxSpec, ProbeSpec, Scene};
use crate::sph::params::SchemeParams;

/// Koshizuka & Oka 1996 column width L, m.
pub const KO_L: f64 = 0.146;

fn b(lo: [f64; 3], hi: [f64; 3]) -> BoxSpec {
    BoxSpec { lo, hi }
}

/// Hydrostatic tank `depth_layers` spacings deep and as wide (2-D) or half as wide (3-D).
pub fn hydrostatic(dim: usize, spacing: f64, depth_layers: usize, end_time: f64) -> Scene {
    let h = depth_layers as f64 * spacing;
    let w = if dim == 2 { h } else { 0.5 * h };
    let wy = if dim == 2 { 0.0 } else { w };
    Scene {
        dim,
        spacing,
        end_time,
        output_interval: 0.0,
        probe_interval: Some(end_time / 100.0),
        wall_layers: None,
        tank: b([0.0; 3], [w, wy, h + 4.0 * spacing]),
        water: vec![b([0.0; 3], [w, wy, h])],
        scheme: SchemeParams::default(),
        probe: vec![
            ProbeSpec::Pressure {
                name: "bottom".into(),
                at: [0.5 * w, 0.5 * wy, 0.5 * spacing],
            },
            ProbeSpec::HydrostaticError {
                name: "l2".into(),
                depth: h,
            },
        ],
        ..Scene::default()
    }
}

/// The Koshizuka & Oka dam break: column L × 2L in a tank 4L wide (3-L high, open top), to
/// T = t √(2g/L) = `t_end_star`. In 3-D the tank is `width` deep in y.
pub fn dambreak_ko(dim: usize, spacing: f64, t_end_star: f64, width: f64) -> Scene {
    let end_time = t_end_star / (2.0 * 9.81 / KO_L).sqrt();
    dambreak_ko_at(dim, spacing, KO_L, end_time, width)
}

/// The surge front of a KO dam break in KO's units: (t √(2g/L), x_front / L), the front
/// probe (the foremost particle centre) taken half a spacing `d` further, from the run's samples.
pub fn ko_front(samples: &[crate::solve::run::Sample], g: f64, l: f64, d: f64) -> Vec<(f64, f64)> {
    let tscale = (2.0 * g / l).sqrt();
    samples
        .iter()
        .map(|s| (s.t * tscale, (s.probes[0] + 0.5 * d) / l))
        .collect()
}

/// The Koshizuka & Oka proportions at column width `l` (m), run to `end_time` (s): column
/// l × 2l in a tank 4l long and 3l high (the bench's comparison case uses l = 1 m).
pub fn dambreak_ko_at(dim: usize, spacing: f64, l: f64, end_time: f64, width: f64) -> Scene {
    let wy = if dim == 2 { 0.0 } else { width };
    Scene {
        dim,
        spacing,
        end_time,
        output_interval: end_time / 4.0,
        probe_interval: Some(end_time / 120.0),
        wall_layers: None,
        tank: b([0.0; 3], [4.0 * l, wy, 3.0 * l]),
        water: vec![b([0.0; 3], [l, wy, 2.0 * l])],
        scheme: SchemeParams::default(),
        probe: vec![
            ProbeSpec::Front {
                name: "front".into(),
            },
            ProbeSpec::Pressure {
                name: "p_wall_left".into(),
                at: [0.5 * spacing, 0.5 * wy, 0.5 * spacing],
            },
        ],
        ..Scene::default()
    }
}

/// Buchner (2002) / Zhou (1999) dam break: column 2H × H (H = 0.6 m) in a tank 5.366H long and
/// 2H high, to t* = t √(g/H) = `t_end_star`. Probes: sensor P1 on the downstream wall (9 mm,
/// top at y = 0.16 m), sampled at three heights across its face.
pub fn dambreak_buchner(spacing: f64, t_end_star: f64) -> Scene {
    let hh: f64 = 0.6;
    let len = 5.366 * hh;
    let end_time = t_end_star / (9.81 / hh).sqrt();
    let probe = |name: &str, z: f64| ProbeSpec::Pressure {
        name: name.into(),
        at: [len, 0.0, z],
    };
    Scene {
        dim: 2,
        spacing,
        end_time,
        output_interval: 0.0,
        probe_interval: Some(end_time / 600.0),
        wall_layers: None,
        tank: b([0.0; 3], [len, 0.0, 2.0 * hh]),
        water: vec![b([0.0; 3], [2.0 * hh, 0.0, hh])],
        scheme: SchemeParams::default(),
        probe: vec![
            probe("p1_low", 0.16 - 0.0085),
            probe("p1_mid", 0.16 - 0.0045),
            probe("p1_high", 0.16 - 0.0005),
        ],
        ..Scene::default()
    }
}
