use runup::solve::{run_scene, RunOptions};
use runup::verify::{cases, hydrostatic_errors};
#[test]
fn explore() {
    let v: Vec<String> = serde_json::from_str(&std::env::var("EXP").unwrap()).unwrap();
    for patch in v {
        let mut s = cases::hydrostatic(3, 0.01, 20, 1.0);
        let mut t = toml::Value::try_from(&s.scheme).unwrap();
        let p: toml::Value = toml::from_str(&patch).unwrap();
        for (k, val) in p.as_table().unwrap() {
            t.as_table_mut().unwrap().insert(k.clone(), val.clone());
        }
        s.scheme = t.try_into().unwrap();
        let r = run_scene::<3>(&s, &RunOptions::default()).unwrap();
        let e = hydrostatic_errors(&r, 0.2);
        println!(
            "{patch}: {e:?} steps {} alpha {}",
            r.sim.step, r.sim.scheme.alpha
        );
        for x in r.samples.iter().step_by(20) {
            println!(
                "  t {:.2} umax {:.4} rho {:.5}",
                x.t, x.u_max, x.volume.mean_interior_density
            );
        }
    }
}
