use super::*;

const DAM: &str = r#"
dim = 2
spacing = 0.01
end_time = 0.1
[tank]
lo = [0.0, 0.0, 0.0]
hi = [0.4, 0.0, 0.3]
[[water]]
lo = [0.0, 0.0, 0.0]
hi = [0.1, 0.0, 0.2]
[[probe]]
kind = "front"
name = "front"
"#;

#[test]
fn parses_and_builds_expected_counts() {
    let s = Scene::parse(DAM).unwrap();
    let b = build_particles::<2>(&s);
    let ps = &b.particles;
    assert_eq!(ps.count(crate::particles::ParticleKind::Fluid), 10 * 20);
    // Walls: one layer around bottom and both sides (40 + 2·30 + 2 corners) ...
    assert_eq!(
        ps.count(crate::particles::ParticleKind::Wall),
        40 + 2 * 30 + 2
    );
    // ... and two dummy layers behind it.
    let dummies = (46 * 33 - 40 * 30) - (40 + 2 * 30 + 2);
    assert_eq!(ps.count(crate::particles::ParticleKind::Dummy), dummies);
    // Hydrostatic initial pressure of the deepest fluid particle.
    let pmax = ps.p.iter().cloned().fold(0.0, f64::max);
    assert!((pmax - 1000.0 * 9.81 * 0.195).abs() < 1e-9);
}

#[test]
fn bad_fields_are_named() {
    let cases = [
        ("spacing = 0.01", "spacing = -1.0", "spacing"),
        ("dim = 2", "dim = 4", "dim"),
        ("hi = [0.1, 0.0, 0.2]", "hi = [0.5, 0.0, 0.2]", "water[0]"),
        ("end_time = 0.1", "end_time = 0.0", "end_time"),
    ];
    for (from, to, name) in cases {
        let err = Scene::parse(&DAM.replace(from, to))
            .unwrap_err()
            .to_string();
        assert!(err.contains(name), "{err}");
    }
    let err = Scene::parse(&DAM.replace("[tank]", "colour = 3\n[tank]")).unwrap_err();
    assert!(err.to_string().contains("colour"), "{err}");
    let err = Scene::parse(&format!("{DAM}\n[scheme]\nbeta = 2.0\n")).unwrap_err();
    assert!(err.to_string().contains("beta"), "{err}");
}

#[test]
fn missing_file_is_named() {
    let err = Scene::load(Path::new("/nonexistent/scene.toml")).unwrap_err();
    assert!(err.to_string().contains("/nonexistent/scene.toml"));
}

#[test]
fn wavemaker_is_parsed_and_bad_heights_are_named() {
    let text = format!(
        "{DAM}\n[wavemaker]\nwave = \"solitary\"\nheight = 0.02\ndepth = 0.2\n\
         [wavemaker.paddle]\nlo = [0.0, 0.0, 0.0]\nhi = [0.03, 0.0, 0.3]\n"
    );
    let s = Scene::parse(&text).unwrap();
    let w = s.wavemaker.as_ref().unwrap();
    assert_eq!((w.wave, w.height, w.depth), (WaveKind::Solitary, 0.02, 0.2));
    let e = Scene::parse(&text.replace("height = 0.02", "height = 0.19"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("wavemaker.height"), "{e}");
    let e = Scene::parse(&text.replace("hi = [0.03, 0.0, 0.3]", "hi = [0.03, 0.0, 0.5]"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("wavemaker.paddle"), "{e}");
}

const BEACH: &str = r#"
dim = 2
spacing = 0.01
end_time = 0.1
[tank]
lo = [0.0, 0.0, 0.0]
hi = [1.0, 0.0, 0.2]
[[water]]
lo = [0.0, 0.0, 0.0]
hi = [1.0, 0.0, 0.1]
[[slope]]
toe = 0.4
cot = 5.0
[initial_wave]
height = 0.02
depth = 0.1
crest = 0.2
"#;

#[test]
fn a_beach_is_a_plane_of_wall_particles_and_the_water_stays_clear_of_it() {
    use crate::particles::ParticleKind;
    let s = Scene::parse(BEACH).unwrap();
    let b = build_particles::<2>(&s);
    let ps = &b.particles;
    let (sn, cs) = (1.0 / 26f64.sqrt(), 5.0 / 26f64.sqrt());
    let phi = |p: &[f64; 2]| (p[0] - 0.4) * -sn + p[1] * cs;
    let d = 0.01;
    let mut on_slope = 0;
    for (p, k) in ps.pos.iter().zip(&ps.kind) {
        let inside = p[0] > 0.0 && p[0] < 1.0 && p[1] >= 0.0;
        match k {
            // Wall layer centres half a spacing under the plane, dummies further down.
            ParticleKind::Wall if inside => {
                assert!((phi(p) + 0.5 * d).abs() < 1e-12, "wall at {p:?}");
                on_slope += 1;
            }
            ParticleKind::Dummy if inside => assert!(phi(p) < -d, "dummy at {p:?}"),
            ParticleKind::Fluid => assert!(phi(p) >= 0.5 * d - 1e-12, "fluid at {p:?}"),
            _ => {}
        }
    }
    // The slope from the floor to the +x wall is 0.6·√26/5 m long: one wall particle per d,
    // less the first few whose centres would lie under the floor.
    let n = 0.6 * 26f64.sqrt() / 5.0 / d;
    assert!(
        on_slope as f64 > n - 4.0 && on_slope as f64 <= n,
        "{on_slope} of {n}"
    );
    // The guard knows the plane: a point 1 cm above it is 1 cm from the nearest solid.
    let (dist, n) = b.geometry.distance(&[0.7, 0.06 + 0.01 / cs]);
    assert!(
        (dist - 0.01).abs() < 1e-9 && (n[1] - cs).abs() < 1e-12,
        "{dist} {n:?}"
    );
}

#[test]
fn the_initial_solitary_wave_has_its_height_and_speed() {
    use crate::particles::ParticleKind;
    let s = Scene::parse(BEACH).unwrap();
    let b = build_particles::<2>(&s);
    let ps = &b.particles;
    let fluid = |i: usize| ps.kind[i] == ParticleKind::Fluid;
    let top = (0..ps.len())
        .filter(|&i| fluid(i))
        .map(|i| ps.pos[i][1] + 0.005)
        .fold(0.0, f64::max);
    // Crest 0.1 + 0.02 m, on the lattice (±d/2).
    assert!((top - 0.12).abs() <= 0.005 + 1e-12, "top {top}");
    let umax = (0..ps.len())
        .filter(|&i| fluid(i))
        .map(|i| ps.vel[i][0])
        .fold(0.0, f64::max);
    // u = η √(g/d) at the crest.
    let expect = 0.02 * (9.81f64 / 0.1).sqrt();
    assert!(
        (umax - expect).abs() < 1e-3 * expect,
        "u {umax} vs {expect}"
    );
    // The front rises (w > 0 ahead of the crest), the back falls.
    let w_at = |x: f64| {
        (0..ps.len())
            .find(|&i| fluid(i) && (ps.pos[i][0] - x).abs() < 0.005 && ps.pos[i][1] > 0.05)
            .map(|i| ps.vel[i][1])
            .unwrap()
    };
    assert!(w_at(0.305) > 0.0 && w_at(0.105) < 0.0);
}

#[test]
fn forcing_fields_are_checked_by_name() {
    let cases = [
        ("cot = 5.0", "cot = -1.0", "slope[0].cot"),
        ("height = 0.02", "height = 0.09", "initial_wave.height"),
        ("toe = 0.4", "toe = 2.0", "slope[0].toe"),
    ];
    for (from, to, name) in cases {
        let err = Scene::parse(&BEACH.replace(from, to))
            .unwrap_err()
            .to_string();
        assert!(err.contains(name), "{err}");
    }
    let text = format!(
        "{DAM}\n[wavemaker]\nwave = \"series\"\n\
         [wavemaker.paddle]\nlo = [0.0, 0.0, 0.0]\nhi = [0.03, 0.0, 0.3]\n"
    );
    let err = Scene::parse(&text).unwrap_err().to_string();
    assert!(err.contains("wavemaker.series"), "{err}");
    let text = DAM
        .replace(
            "[[water]]",
            "[inflow]\nx = 0.05\neta = 0.2\nseries = \"/nonexistent/eta.csv\"\n[[water]]",
        )
        .replace(
            "lo = [0.0, 0.0, 0.0]\nhi = [0.1",
            "lo = [0.05, 0.0, 0.0]\nhi = [0.1",
        );
    let err = Scene::parse(&text).unwrap_err().to_string();
    assert!(err.contains("/nonexistent/eta.csv"), "{err}");
}

/// `surface = "offset"` stands each terrain column's top wall particle d/2 under
/// the ground (a plane rising 0.13 d per column here), where the lattice leaves it anywhere
/// in (0, d] under it: the staircase of steps of d is gone.
#[test]
fn an_offset_terrain_puts_the_top_wall_half_a_spacing_under_the_ground() {
    let text =
        "spacing = 0.1\nend_time = 1.0\n[tank]\nlo = [0.0, 0.0, 0.0]\nhi = [2.0, 0.5, 1.0]\n\
                [[water]]\nlo = [0.0, 0.0, 0.8]\nhi = [0.2, 0.5, 0.9]\n\
                [terrain]\nraster = \"plane.tif\"\nsurface = \"offset\"\n";
    let ground = |x: f64| 0.3 + 0.13 * x;
    let hf = crate::terrain::HeightField {
        x0: -1.0,
        y0: -1.0,
        col0: 0,
        row0: 0,
        dx: 0.05,
        dy: 0.05,
        nx: 100,
        ny: 60,
        z: (0..6000)
            .map(|k| ground(-1.0 + ((k % 100) as f64 + 0.5) * 0.05))
            .collect(),
    };
    let tops = |surface: &str| {
        let mut s = Scene::parse(&text.replace("\"offset\"", surface)).unwrap();
        s.terrain.as_mut().unwrap().field = Some(std::sync::Arc::new(hf.clone()));
        let ps = build_particles::<3>(&s).particles;
        let mut top = std::collections::BTreeMap::new();
        for i in (0..ps.len()).filter(|&i| ps.kind[i] == crate::particles::ParticleKind::Wall) {
            let p = ps.pos[i];
            if p[0] > 0.0 && p[0] < 2.0 && p[1] > 0.0 && p[1] < 0.5 && p[2] > 0.05 {
                let key = ((p[0] * 1e6) as i64, (p[1] * 1e6) as i64);
                let e = top.entry(key).or_insert(f64::MIN);
                *e = p[2].max(*e);
            }
        }
        top.into_iter()
            .map(|((x, _), z)| ground(x as f64 * 1e-6) - z)
            .collect::<Vec<f64>>()
    };
    let offset = tops("\"offset\"");
    assert!(offset.len() > 50);
    for gap in &offset {
        assert!(
            (gap - 0.05).abs() < 1e-9,
            "top wall {gap} m under the ground"
        );
    }
    let lattice = tops("\"lattice\"");
    let spread = lattice.iter().fold(0.0f64, |m, g| m.max((g - 0.05).abs()));
    assert!(spread > 0.03, "the lattice's gaps vary by {spread} m");
}

/// Built in parts (as ranks build their own blocks), the parts hold every particle of the
/// whole build once, with its identifier, position, kind, velocity and pressure; the beach
/// (solids pushed after the lattice) and the solitary wave's velocities included.
#[test]
fn built_in_parts_the_scene_is_the_whole_one_by_identifier() {
    let s = Scene::parse(BEACH).unwrap();
    let whole = build_particles::<2>(&s).particles;
    let mut parts = Vec::new();
    for side in [0.0, 1.0] {
        let b = build_particles_where::<2>(&s, &mut |x, _, _| f64::from(x[0] >= 0.55) == side);
        parts.push(b.particles);
    }
    assert!(parts.iter().all(|p| p.len() > 100));
    assert_eq!(parts[0].len() + parts[1].len(), whole.len());
    for p in &parts {
        for i in 0..p.len() {
            let j = p.id[i] as usize;
            assert_eq!(whole.id[j] as usize, j);
            assert_eq!(p.pos[i], whole.pos[j]);
            assert_eq!(p.kind[i], whole.kind[j]);
            assert_eq!(p.vel[i], whole.vel[j]);
            assert_eq!(p.p[i], whole.p[j]);
        }
    }
    assert!(whole.vel.iter().any(|v| v[0] > 0.0), "the wave moves");
}

#[test]
fn a_weightless_scene_takes_the_intervals_its_other_bounds_allow() {
    // Without gravity the step at rest is bounded by viscosity (C d²/ν) and `dt.max` only;
    // the gravity-number bound of g = 0 once asked for intervals of 1e149 s.
    let scene = |interval: &str, nu: &str| {
        let head = format!("end_time = 1.0\nprobe_interval = {interval}");
        let text = DAM.replace("end_time = 0.1", &head);
        Scene::parse(&format!(
            "{text}[scheme]\ngravity = 0.0\nviscosity = {nu}\n"
        ))
    };
    assert!(scene("0.1", "5e-5").is_ok());
    // C d²/ν = 0.125 · 1e-4 / 5e-5 = 0.25 s: 1/16 of it is 15.6 ms.
    let msg = scene("0.01", "5e-5").unwrap_err().to_string();
    assert!(
        msg.contains("probe_interval") && msg.contains("1.562e-2"),
        "{msg}"
    );
    // Weightless and inviscid: no bound at rest.
    assert!(scene("0.001", "0.0").is_ok());
}

#[test]
fn a_velocity_probe_takes_an_axis_of_the_scene() {
    let probe = |axis: &str| {
        format!(
            "{DAM}\n[[probe]]\nkind = \"velocity\"\nname = \"u\"\nat = [0.2, 0.0, 0.02]\n{axis}"
        )
    };
    let s = Scene::parse(&probe("")).unwrap();
    assert!(matches!(
        s.probe[1],
        ProbeSpec::Velocity { axis: Axis::X, .. }
    ));
    let s = Scene::parse(&probe("axis = \"z\"")).unwrap();
    assert!(matches!(
        s.probe[1],
        ProbeSpec::Velocity { axis: Axis::Z, .. }
    ));
    // y is no axis of a 2-D scene; a point outside the tank is refused as for pressure.
    let err = Scene::parse(&probe("axis = \"y\""))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("probe[1].axis") && err.contains("x or z in 2-D"),
        "{err}"
    );
    let err = Scene::parse(&probe("").replace("[0.2, 0.0, 0.02]", "[0.5, 0.0, 0.02]"))
        .unwrap_err()
        .to_string();
    assert!(err.contains("probe[1].at"), "{err}");
}
