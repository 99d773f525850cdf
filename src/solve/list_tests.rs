//! The pair lists change the time of a step, never its result (docs/decisions.md "Performance",
//! "pair lists by size"): a dam-break tank full of water, listed by the budget rule, against
//! the same tank searched every pass; nor does the candidate test in lanes (the f32 copy and
//! its f64 recheck, `neighbour/simd.rs`) against the f64 test alone.

use super::Simulation;
use crate::neighbour::Lanes;
use crate::scene::Scene;

/// A dam-break column (2 m × 2 m, 0.5 m wide in 3-D) in a 4 m × 3 m tank with about `fluid`
/// fluid particles.
fn tank(dim: usize, fluid: usize) -> Scene {
    let d = if dim == 2 {
        (2.0 / fluid as f64).sqrt()
    } else {
        (1.0 / fluid as f64).cbrt()
    };
    let wy = if dim == 2 { 0.0 } else { 0.5 };
    let text = format!(
        "dim = {dim}\nspacing = {d}\nend_time = 1.0\n[tank]\nlo = [0, 0, 0]\nhi = [4.0, {wy}, 3.0]\n\
         [[water]]\nlo = [0, 0, 0]\nhi = [1.0, {wy}, 2.0]\n"
    );
    toml::from_str(&text).expect("the tank's text is fixed and valid")
}

/// Steps `steps` times and returns the state (positions, velocities, pressures, ids) and
/// whether every step listed its pairs.
fn run<const D: usize>(
    fluid: usize,
    budget: usize,
    steps: usize,
    lanes: Lanes,
) -> (Vec<f64>, Vec<u32>, bool) {
    let scene = tank(D, fluid);
    let (mut sim, _) = Simulation::<D>::from_scene(&scene).expect("the bench scene is valid");
    sim.set_pair_list_budget(budget);
    sim.set_lanes(lanes);
    let mut listed = true;
    for _ in 0..steps {
        sim.advance(f64::INFINITY).expect("the dam break runs");
        listed &= sim.pair_lists();
    }
    let mut state = Vec::new();
    for i in 0..sim.ps.len() {
        state.extend_from_slice(&sim.ps.pos[i]);
        state.extend_from_slice(&sim.ps.vel[i]);
        state.push(sim.ps.p[i]);
    }
    (state, sim.ps.id.clone(), listed)
}

fn lists_match_the_search<const D: usize>(fluid: usize) {
    let (a, ids_a, listed) = run::<D>(fluid, super::PAIR_LIST_BUDGET, 80, Lanes::detect());
    let (b, ids_b, searched) = run::<D>(fluid, 0, 80, Lanes::Portable);
    // The tank is mostly water, so only the budget rule lists it.
    assert!(listed, "{D}-D: the budget rule listed every step");
    assert!(!searched, "{D}-D: budget 0 searched");
    same_bits::<D>((&a, &ids_a), (&b, &ids_b));
    // Searched every pass in lanes: the f64 test's neighbours too.
    let (c, ids_c, _) = run::<D>(fluid, 0, 80, Lanes::detect());
    same_bits::<D>((&c, &ids_c), (&b, &ids_b));
}

fn same_bits<const D: usize>((a, ids_a): (&[f64], &[u32]), (b, ids_b): (&[f64], &[u32])) {
    assert_eq!(ids_a, ids_b, "{D}-D: the same order");
    let differ = a
        .iter()
        .zip(b)
        .filter(|(x, y)| x.to_bits() != y.to_bits())
        .count();
    assert_eq!(differ, 0, "{D}-D: {differ} of {} values differ", a.len());
}

#[test]
fn listed_and_laned_tank_is_the_searched_tank_bit_for_bit_2d() {
    lists_match_the_search::<2>(3000);
}

#[test]
fn listed_and_laned_tank_is_the_searched_tank_bit_for_bit_3d() {
    lists_match_the_search::<3>(8000);
}
