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
