use runup::solve::{run_scene, RunOptions};
use runup::verify::{cases, hydrostatic_errors};
fn go<const D: usize>(layers: usize, patch: &str) {
    let mut s = cases::hydrostatic(D, 0.01, layers, 1.0);
    if let Ok(w) = std::env::var("NARROW") {
        let w: f64 = w.parse().unwrap();
        s.tank.hi[0] = w;
        s.water[0].hi[0] = w;
    }
    let mut t = toml::Value::try_from(&s.scheme).unwrap();
    let p: toml::Value = toml::from_str(patch).unwrap();
    for (k, val) in p.as_table().unwrap() {
        t.as_table_mut().unwrap().insert(k.clone(), val.clone());
    }
    s.scheme = t.try_into().unwrap();
    let r = run_scene::<D>(&s, &RunOptions::default()).unwrap();
    let e = hydrostatic_errors(&r, layers as f64 * 0.01);
    println!(
        "{D}D {layers} {patch}: l2 {:.4} linf {:.3} vol {:.4} spur {:.4} bottom {:.4}",
        e.l2, e.linf, e.volume_drift, e.spurious_speed, e.bottom_ratio
    );
}
#[test]
fn explore() {
    let v: Vec<(usize, usize, String)> =
        serde_json::from_str(&std::env::var("EXP").unwrap()).unwrap();
    for (d, l, p) in v {
        if d == 2 {
            go::<2>(l, &p)
        } else {
            go::<3>(l, &p)
        }
    }
}
#[test]
fn where_fast() {
    let mut s = cases::hydrostatic(
        3,
        0.01,
        20,
        std::env::var("TEND")
            .map(|v| v.parse().unwrap())
            .unwrap_or(0.3),
    );
    s.scheme.alpha = Some(
        std::env::var("ALPHA")
            .map(|v| v.parse().unwrap())
            .unwrap_or(4.45e-4),
    );
    let r = run_scene::<3>(&s, &RunOptions::default()).unwrap();
    let ps = &r.sim.ps;
    let mut idx: Vec<usize> = (0..ps.len())
        .filter(|&i| ps.kind[i] == runup::particles::ParticleKind::Fluid)
        .collect();
    idx.sort_by(|&a, &b| {
        runup::math::norm(&ps.vel[b])
            .partial_cmp(&runup::math::norm(&ps.vel[a]))
            .unwrap()
    });
    for &i in idx.iter().take(12) {
        println!(
            "u {:.4} {:?} x {:?} rho {:.4} p {:.1} flag {} nb {}",
            runup::math::norm(&ps.vel[i]),
            ps.vel[i].map(|v| (v * 1000.0).round() / 1000.0),
            ps.pos[i].map(|v| (v * 1000.0).round() / 1000.0),
            ps.rho[i] / 1000.0,
            ps.p[i],
            r.sim.scheme.flags[i],
            r.sim.scheme.neighbours[i]
        );
    }
    for x in r.samples.iter().step_by(10) {
        println!("  t {:.3} umax {:.4}", x.t, x.u_max);
    }
}
#[test]
fn dam3() {
    use runup::verify::*;
    let l = cases::KO_L;
    let n: f64 = std::env::var("N")
        .map(|v| v.parse().unwrap())
        .unwrap_or(12.0);
    let mut sc = cases::dambreak_ko(3, l / n, 3.0, 0.5 * l);
    sc.scheme.alpha = Some(0.0);
    let rr = runup::solve::run_scene::<3>(&sc, &RunOptions::default()).unwrap();
    let v0 = rr.samples[0].volume.volume;
    println!(
        "a=0 vol end {} max {}",
        rr.samples.last().unwrap().volume.volume / v0 - 1.0,
        rr.samples
            .iter()
            .map(|x| (x.volume.volume / v0 - 1.0).abs())
            .fold(0.0, f64::max)
    );
    let r = run_case(
        Case::Dambreak3d,
        &VerifyOptions {
            spacing: Some(l / n),
            ..Default::default()
        },
    )
    .unwrap();
    println!("{}", serde_json::to_string(&r.metrics).unwrap());
    println!(
        "steps {} wall {} particles {}",
        r.steps, r.wall_s, r.particles
    );
}
#[test]
fn dam2() {
    use runup::verify::*;
    let l = cases::KO_L;
    let n: f64 = std::env::var("N")
        .map(|v| v.parse().unwrap())
        .unwrap_or(12.0);
    let r = run_case(
        Case::DambreakKo2d,
        &VerifyOptions {
            spacing: Some(l / n),
            ..Default::default()
        },
    )
    .unwrap();
    println!("{}", serde_json::to_string(&r.metrics).unwrap());
    println!(
        "steps {} wall {} particles {}",
        r.steps, r.wall_s, r.particles
    );
}
#[test]
fn dam2a() {
    let l = cases::KO_L;
    for n in [20.0, 50.0] {
        for a in [Some(0.0), None] {
            let mut sc = cases::dambreak_ko(2, l / n, 3.0, 0.0);
            sc.scheme.alpha = a;
            let rr = runup::solve::run_scene::<2>(&sc, &RunOptions::default()).unwrap();
            let v0 = rr.samples[0].volume.volume;
            println!(
                "L/{n} a={a:?} vol end {} max {}",
                rr.samples.last().unwrap().volume.volume / v0 - 1.0,
                rr.samples
                    .iter()
                    .map(|x| (x.volume.volume / v0 - 1.0).abs())
                    .fold(0.0, f64::max)
            );
        }
    }
}
