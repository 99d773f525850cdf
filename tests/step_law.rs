//! A slice of the stability map (`runup stability --map`) that the depth law of the
//! gravity-number step stands on. At depths the law lets take a large step, the map's cells at
//! that step are stable against their G = 1e-4 references (the map's bounds: pressure L2,
//! interior density, spurious speed, energy, bore front); where the map found the instability
//! that sets the law's limits (a single-layer bore under the mirror surface, a tank ten
//! particles deep at G = 1e-2), the monitor still stops it by name.

use runup::sph::timestep::DtParams;
use runup::verify::stability_map::{measure_cells, CellAt, CellKind};

#[test]
fn the_depth_law_steps_where_the_map_is_stable_and_the_monitor_stops_the_rest() {
    let law = DtParams::default();
    let g2 = law.gravity_number_at(2.5);
    let g3 = law.gravity_number_at(3.0);
    assert!(g2 >= 3e-3 && g3 >= 1e-3, "law: n = 2.5 → {g2}, 3 → {g3}");
    let list = [
        CellAt::new(CellKind::Tank, 2, 3, 1e-4),
        CellAt::new(CellKind::Tank, 2, 3, g3),
        CellAt::new(CellKind::Tank, 2, 2, 1e-4),
        CellAt::new(CellKind::Tank, 2, 2, g2),
        CellAt::new(CellKind::Bore, 2, 2, 1e-4),
        CellAt::new(CellKind::Bore, 2, 2, g2),
        CellAt::new(CellKind::Bore, 2, 1, 1e-3),
        CellAt::new(CellKind::Tank, 2, 10, 1e-2),
    ];
    let cells = measure_cells(&list);
    for c in &cells {
        println!(
            "{:?} {}-D n = {} G = {:.0e}: steps {}, L2 {:.4}, Δρ {:.4}, u {:.4}, ΔE {:.4}, front {:.3}, stopped {:?}, stable {}",
            c.kind, c.dim, c.depth_layers, c.g, c.steps, c.pressure_l2, c.density_drift,
            c.spurious_speed, c.energy_drift, c.front_ratio, c.stopped, c.stable
        );
    }
    for c in &cells[..6] {
        assert!(c.stable, "{c:?}");
    }
    // Larger steps than the law allows fail by name.
    for c in &cells[6..] {
        let e = c.stopped.as_deref().unwrap_or("");
        assert!(e.contains("unstable at step"), "{c:?}");
    }
    // The bore over a dry bed two particles deep runs slower than Ritter's 2 √(gH) (the
    // discretisation at two particles, not the step: the reference at G = 1e-4 is as slow),
    // and the large step changes its front by less than 5 % of Ritter's.
    let (b_ref, b_law) = (&cells[4], &cells[5]);
    assert!(
        (b_law.front_ratio - b_ref.front_ratio).abs() < 0.05,
        "{b_ref:?} {b_law:?}"
    );
    assert!(
        b_law.steps * 3 < b_ref.steps,
        "{} vs {}",
        b_law.steps,
        b_ref.steps
    );
}

/// The law's depth is read from the pressure: a still tank started hydrostatic reads its own
/// depth in particles, and the step follows the law there.
#[test]
fn a_still_tank_reads_its_depth_in_particles_from_the_pressure() {
    use runup::verify::stability_map::tank_scene;
    for (dim, n) in [(2, 3usize), (2, 10), (3, 5)] {
        let mut s = tank_scene(dim, n, 1e-4);
        s.scheme.dt = DtParams::default();
        let depth = if dim == 2 {
            runup::solve::Simulation::<2>::from_scene(&s)
                .unwrap()
                .0
                .depth_layers()
        } else {
            runup::solve::Simulation::<3>::from_scene(&s)
                .unwrap()
                .0
                .depth_layers()
        };
        assert!(
            (depth - n as f64).abs() < 1e-9,
            "{dim}-D tank {n} d deep read {depth}"
        );
    }
}

/// Kinetic energy per unit mass over g (m), mean height of the fluid (m) and the front (m)
/// of a 2-D simulation.
fn sheet_state(sim: &runup::solve::Simulation<2>) -> (f64, f64, f64) {
    use runup::particles::ParticleKind;
    let ps = &sim.ps;
    let (mut ke, mut z, mut m, mut front) = (0.0, 0.0, 0.0, f64::MIN);
    for i in 0..ps.len() {
        if ps.kind[i] == ParticleKind::Fluid {
            ke += 0.5 * (ps.vel[i][0].powi(2) + ps.vel[i][1].powi(2)) / 9.81;
            z += ps.pos[i][1];
            front = front.max(ps.pos[i][0]);
            m += 1.0;
        }
    }
    (ke / m, z / m, front)
}

/// The single layer (a block one particle deep, 10 d long, released on a dry bed) that sets
/// the law's n < 2 limit: above G = 1e-4 the monitor stops it for energy growth, but the
/// growth is a bounded push, not a growing mode. The layer cannot thin (its particles stay at
/// d/2 above the bed), so the potential energy a spreading sheet releases is not booked; its
/// kinetic energy rises to a plateau of a few per cent of M g d within 2–4 s and then decays.
/// And the small step is not the converged one: the front's travel grows with G at every G
/// (resolution, not step: Ritter's front would travel 50 d).
#[test]
fn a_single_layer_gets_a_bounded_push_that_grows_with_the_step() {
    use runup::solve::Simulation;
    use runup::verify::stability_map::bore_scene;
    let mut fronts = Vec::new();
    for g in [3e-5, 1e-4, 1e-3, 1e-2] {
        let s = bore_scene(1, g);
        let (mut sim, _) = Simulation::<2>::from_scene(&s).unwrap();
        let mut at = Vec::new();
        for t_end in [2.0, 4.0, 8.0] {
            while sim.time < t_end - 1e-12 {
                sim.advance(t_end - sim.time).unwrap();
            }
            at.push(sheet_state(&sim));
        }
        let (ke4, _, _) = at[1];
        let (ke8, z8, front8) = at[2];
        println!("G = {g:.0e}: KE/(M g) at 2, 4, 8 s: {:.4}, {:.4}, {ke8:.4} m; mean z {z8:.3} m; front travel {:.2} d",
            at[0].0, at[1].0, front8 - 9.5);
        assert!(
            ke8 <= 1.02 * ke4,
            "G = {g}: KE grows after 4 s: {ke4} → {ke8}"
        );
        assert!(ke8 < 0.1, "G = {g}: KE {ke8} m of head");
        assert!(
            (z8 - 0.5).abs() < 0.01,
            "G = {g}: the layer left the bed: {z8}"
        );
        fronts.push(front8 - 9.5);
    }
    for w in fronts.windows(2) {
        assert!(w[1] > w[0], "front travel not growing with G: {fronts:?}");
    }
    assert!(fronts[3] < 0.3 * 50.0, "{fronts:?}");
}

/// Where the law adds sweeps it is because one sweep does not hold the step: a still tank at
/// the depth the law plans more sweeps for is stable at the plan's G with the plan's sweeps
/// (against the one-sweep G = 1e-4 reference) and not with one sweep at the same G.
#[test]
fn the_law_adds_sweeps_where_one_sweep_does_not_hold_its_step() {
    let law = DtParams::default();
    let (n, plan) = [5usize, 7, 10, 14]
        .into_iter()
        .map(|n| (n, law.plan_at(n as f64, 1, true)))
        .find(|(_, p)| p.sweeps > 1)
        .expect("the law adds sweeps at some depth of 5–14 particles");
    let list = [
        CellAt::new(CellKind::Tank, 2, n, 1e-4),
        CellAt::new(CellKind::Tank, 2, n, plan.gravity_number).sweeps(plan.sweeps),
        CellAt::new(CellKind::Tank, 2, n, plan.gravity_number),
    ];
    let cells = measure_cells(&list);
    for c in &cells {
        println!(
            "tank 2-D n = {} sweeps {} G = {:.0e}: L2 {:.4}, Δρ {:.4}, u {:.4}, ΔE {:.4}, stopped {}, stable {}",
            c.depth_layers, c.sweeps, c.g, c.pressure_l2, c.density_drift, c.spurious_speed,
            c.energy_drift, c.stopped.is_some(), c.stable
        );
    }
    assert!(cells[1].stable, "{:?}", cells[1]);
    assert!(!cells[2].stable, "{:?}", cells[2]);
}
