//! ISPH reference scheme: the CG pressure solve converges to its tolerance every step and
//! reports its iteration count; the pressure it finds is hydrostatic to within 10 %,
//! from a start at rest with P = 0 (the solve, not the initial state, makes it hydrostatic).

use runup::scene::Scene;
use runup::solve::Simulation;
use runup::sph::scheme::SchemeKind;

#[test]
fn isph_cg_converges_every_step_and_reports_iterations() {
    let text = r#"
dim = 2
spacing = 0.01
end_time = 0.05
[tank]
lo = [0.0, 0.0, 0.0]
hi = [0.2, 0.0, 0.25]
[[water]]
lo = [0.0, 0.0, 0.0]
hi = [0.2, 0.0, 0.2]
[scheme]
method = "isph"
hydrostatic_init = false
"#;
    let scene = Scene::parse(text).unwrap();
    let (mut sim, _) = Simulation::<2>::from_scene(&scene).unwrap();
    assert_eq!(sim.scheme.kind(), SchemeKind::Isph);
    let tol = scene.scheme.isph.tolerance;
    for _ in 0..100 {
        sim.advance(f64::INFINITY).unwrap();
        let st = sim.scheme.stats();
        assert!(st.iterations > 0, "iteration count reported");
        assert!(
            st.residual <= tol,
            "step {}: residual {}",
            sim.step,
            st.residual
        );
    }
    let st = sim.scheme.stats();
    assert!(st.worst_residual <= tol);
    assert!(st.total_iterations >= 100);
    // Deepest fluid row: within 10 % of ρ0 g (H − z).
    let ps = &sim.ps;
    let (mut s, mut n) = (0.0, 0);
    for i in 0..ps.len() {
        if ps.kind[i] == runup::particles::ParticleKind::Fluid && ps.pos[i][1] < 0.01 {
            s += ps.p[i] / (1000.0 * 9.81 * (0.2 - ps.pos[i][1]));
            n += 1;
        }
    }
    let ratio = s / n as f64;
    println!("bottom-row pressure / ρ0 g (H − z) = {ratio}");
    assert!(
        (ratio - 1.0).abs() < 0.1,
        "bottom-row pressure ratio {ratio}"
    );
}
