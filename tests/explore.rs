use runup::solve::{run_scene, RunOptions};
use runup::verify::{cases, front_errors, load_series};
#[test]
fn explore() {
    let l = cases::KO_L;
    let ko = load_series(std::path::Path::new("data-samples/dambreak/ko1996_experiment_surge_front.txt")).unwrap();
    let v: Vec<(f64,String)> = serde_json::from_str(&std::env::var("EXP").unwrap()).unwrap();
    for (n, patch) in v {
        let d = l / n;
        let mut s = cases::dambreak_ko(2, d, 3.0, 0.0);
        let mut t = toml::Value::try_from(&s.scheme).unwrap();
        let p: toml::Value = toml::from_str(&patch).unwrap();
        for (k, val) in p.as_table().unwrap() { t.as_table_mut().unwrap().insert(k.clone(), val.clone()); }
        s.scheme = t.try_into().unwrap();
        let r = run_scene::<2>(&s, &RunOptions::default()).unwrap();
        let f = (2.0*9.81/l).sqrt();
        let front: Vec<(f64,f64)> = r.samples.iter().map(|x| (x.t*f, (x.probes[0]+0.5*d)/l)).collect();
        let e = front_errors(&front, &ko, 3.0);
        let v0 = r.samples[0].volume.volume;
        let vd = r.samples.iter().map(|x| (x.volume.volume/v0-1.0).abs()).fold(0.0,f64::max);
        println!("L/{n} {patch}: rms {:.4} lead {:.3} vdrift {:.4} steps {} wall {:.1}", e.rms, e.max_lead, vd, r.sim.step, r.wall_s);
    }
}
