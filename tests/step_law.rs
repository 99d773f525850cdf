//! Issue 19: a slice of the stability map (`runup stability --map`) that the depth law of the
//! gravity-number step stands on. At depths the law lets take a large step, the map's cells at
//! that step are stable against their G = 1e-4 references (the map's bounds: pressure L2,
//! interior density, spurious speed, energy, bore front); where the map found the instability
//! that sets the law's limits (a single-layer bore under the mirror surface, a tank ten
//! particles deep at G = 1e-2), the monitor still stops it by name.

use runup::sph::timestep::DtParams;
use runup::verify::stability_map::{measure_cells, CellKind};

#[test]
fn the_depth_law_steps_where_the_map_is_stable_and_the_monitor_stops_the_rest() {
    let law = DtParams::default();
    let g2 = law.gravity_number_at(2.5);
    let g3 = law.gravity_number_at(3.0);
    assert!(g2 >= 3e-3 && g3 >= 1e-3, "law: n = 2.5 → {g2}, 3 → {g3}");
    let list = [
        (CellKind::Tank, 2, 3, 1e-4),
        (CellKind::Tank, 2, 3, g3),
        (CellKind::Tank, 2, 2, 1e-4),
        (CellKind::Tank, 2, 2, g2),
        (CellKind::Bore, 2, 2, 1e-4),
        (CellKind::Bore, 2, 2, g2),
        (CellKind::Bore, 2, 1, 1e-3),
        (CellKind::Tank, 2, 10, 1e-2),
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
