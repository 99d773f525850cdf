//! The candidate test in lanes against the f64 search: the same neighbours, in the same order,
//! with the same r and r² bits, on every instruction set this CPU runs.
use super::*;

fn lcg(state: &mut u64) -> f64 {
    *state = state
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    ((*state >> 11) as f64) / ((1u64 << 53) as f64)
}

type Found = Vec<(usize, Vec<u64>, u64)>;

/// Every particle's neighbours as (j, r bits, r² bits), on `lanes`, staged or not.
fn neighbours<const D: usize>(
    pos: &[Vector<D>],
    radius: f64,
    reach: usize,
    lanes: Lanes,
    window: Option<(Vector<D>, Vector<D>)>,
) -> (Vec<Found>, Vec<Vector<D>>) {
    let mut grid = CellGrid::<D>::with_reach(radius, reach);
    grid.set_lanes(lanes);
    let perm = grid.sort_within(pos, None, window).to_vec();
    let sorted: Vec<Vector<D>> = perm.iter().map(|&i| pos[i as usize]).collect();
    grid.stage(&sorted);
    let mut scratch = Scratch::new();
    let found = (0..sorted.len())
        .map(|i| {
            let mut got = Vec::new();
            grid.for_each_neighbour_in(&mut scratch, &sorted, i, |j, r, r2| {
                got.push((j, r.iter().map(|v| v.to_bits()).collect(), r2.to_bits()))
            });
            got
        })
        .collect();
    (found, sorted)
}

fn same_on_every_lane_set<const D: usize>(
    pos: &[Vector<D>],
    radius: f64,
    window: Option<(Vector<D>, Vector<D>)>,
) {
    // Reach 4 has more rows than a buffer keeps (81 in 3-D): found per query.
    for reach in [1, 2, 4] {
        let (want, sorted) = neighbours(pos, radius, reach, Lanes::Portable, window);
        // The oracle: the f64 search is the brute force's set.
        for (i, w) in want.iter().enumerate() {
            let mut js: Vec<usize> = w.iter().map(|n| n.0).collect();
            js.sort_unstable();
            assert_eq!(js, brute_force(&sorted, i, radius), "reach {reach}, {i}");
        }
        for lanes in [Lanes::Avx2, Lanes::Avx512] {
            let (got, _) = neighbours(pos, radius, reach, lanes, window);
            assert_eq!(got, want, "{} reach {reach}", lanes.or_supported().name());
        }
    }
}

#[test]
fn lanes_find_the_f64_neighbours_in_3d_at_site_coordinates() {
    // A jittered lattice 5 × 10⁵ m from the origin (UTM-like numbers): f32 holds positions
    // there to 3 cm, relative to the grid corner to ~10⁻⁸ m.
    let mut s = 7u64;
    let d = 0.5;
    let mut pos = Vec::new();
    for i in 0..14 {
        for j in 0..14 {
            for k in 0..14 {
                let c = [i as f64, j as f64, k as f64];
                pos.push(std::array::from_fn(|a| {
                    5e5 + (c[a] + 0.3 * (lcg(&mut s) - 0.5)) * d
                }));
            }
        }
    }
    same_on_every_lane_set::<3>(&pos, 3.0 * d, None);
}

#[test]
fn lanes_keep_pairs_at_exactly_the_radius_out_in_2d_and_3d() {
    // A regular lattice with the radius a whole number of spacings: many pairs sit at r equal
    // to the radius to the last bit, or one rounding either side of it.
    let d = 0.1;
    let pos2: Vec<Vector<2>> = (0..900)
        .map(|n| [(n % 30) as f64 * d, (n / 30) as f64 * d])
        .collect();
    same_on_every_lane_set::<2>(&pos2, 2.0 * d, None);
    let pos3: Vec<Vector<3>> = (0..2744)
        .map(|n| {
            [
                (n % 14) as f64 * d,
                (n / 14 % 14) as f64 * d,
                (n / 196) as f64 * d,
            ]
        })
        .collect();
    same_on_every_lane_set::<3>(&pos3, 3.0 * d, None);
}

#[test]
fn lanes_stay_exact_with_runaway_and_non_finite_particles() {
    let mut s = 3u64;
    let mut pos: Vec<Vector<3>> = (0..1500)
        .map(|_| std::array::from_fn(|_| lcg(&mut s)))
        .collect();
    // Clamped into the border cells by the window; the staged copy's error bound grows with
    // them (more candidates get the f64 test), the hits do not change.
    pos.push([1e9, -1e9, 0.5]);
    pos.push([1e9 + 0.01, -1e9, 0.5]);
    let window = Some(([-0.1; 3], [1.1; 3]));
    same_on_every_lane_set::<3>(&pos, 0.15, window);
    // A position past the staging limit, then a NaN: nothing is staged, the f64 test runs.
    pos.push([1e16, 0.0, 0.0]);
    same_on_every_lane_set::<3>(&pos, 0.15, window);
    pos.push([f64::NAN, 0.5, 0.5]);
    same_on_every_lane_set::<3>(&pos, 0.15, window);
}

#[test]
fn a_stale_copy_is_never_read() {
    let mut s = 11u64;
    let pos: Vec<Vector<2>> = (0..500)
        .map(|_| std::array::from_fn(|_| lcg(&mut s)))
        .collect();
    let mut grid = CellGrid::<2>::with_reach(0.1, 1);
    grid.set_lanes(Lanes::detect());
    let perm = grid.sort(&pos).to_vec();
    let mut sorted: Vec<Vector<2>> = perm.iter().map(|&i| pos[i as usize]).collect();
    grid.stage(&sorted);
    grid.forget_pairs();
    // Moved after the copy was dropped: the query sees the new positions.
    sorted[0] = sorted[1];
    let mut got = Vec::new();
    grid.for_each_neighbour(&sorted, 0, |j, _, _| got.push(j));
    assert!(got.contains(&1), "the moved particle's neighbour");
    // Another slice of the same length is not the staged one either.
    grid.stage(&sorted);
    let copy = sorted.clone();
    assert!(grid.staged_for(&copy, &copy[0]).is_none());
    assert!(grid.lanes() == Lanes::Portable || grid.staged_for(&sorted, &sorted[0]).is_some());
}

#[test]
fn a_buffer_kept_across_sorts_and_cells_finds_the_brute_force_neighbours() {
    // One gather buffer for every query of two sorts: its cached rows must follow the cell and
    // the sort, never answer for another.
    let mut s = 5u64;
    let mut pos: Vec<Vector<3>> = (0..1200)
        .map(|_| std::array::from_fn(|_| lcg(&mut s)))
        .collect();
    // Two fixed corners keep the grid's origin and size from one sort to the next, so the
    // probe's cell has the same index in both.
    pos.push([0.0; 3]);
    pos.push([1.0; 3]);
    let probe = [0.5, 0.5, 0.5];
    pos.push(probe);
    let mut grid = CellGrid::<3>::with_reach(0.15, 2);
    let mut scratch = Scratch::new();
    for round in 0..3 {
        let perm = grid.sort(&pos).to_vec();
        let sorted: Vec<Vector<3>> = perm.iter().map(|&i| pos[i as usize]).collect();
        grid.stage(&sorted);
        let at = sorted.iter().position(|p| *p == probe).unwrap();
        // The probe first (its cell's rows may still be in the buffer from the last round),
        // then every other particle, then the rest: queries hop between cells.
        let order = std::iter::once(at)
            .chain((0..sorted.len()).step_by(2))
            .chain((1..sorted.len()).step_by(2))
            .chain(std::iter::once(at));
        for i in order {
            let mut got = Vec::new();
            grid.for_each_neighbour_in(&mut scratch, &sorted, i, |j, _, _| got.push(j));
            got.sort_unstable();
            assert_eq!(got, brute_force(&sorted, i, 0.15), "round {round}, {i}");
        }
        grid.forget_pairs();
        // Move the others by a fraction of a cell (inside the corners): the probe's cell and
        // its rows hold other particles at other indices.
        for p in pos.iter_mut().take(1200) {
            p[1] = (p[1] + 0.037).min(0.999);
        }
    }
}

#[test]
fn points_off_the_particles_find_the_f64_neighbours() {
    // Probe points inside, at the edge of and far outside the staged particles, on the
    // staged slice: the same neighbours as the f64 search (outside the staged reach the query
    // runs in f64).
    let mut s = 9u64;
    let pos: Vec<Vector<2>> = (0..800)
        .map(|_| std::array::from_fn(|_| 1000.0 + lcg(&mut s)))
        .collect();
    let (radius, mut grid) = (0.08, CellGrid::<2>::with_reach(0.08, 1));
    grid.set_lanes(Lanes::detect());
    let perm = grid.sort(&pos).to_vec();
    let sorted: Vec<Vector<2>> = perm.iter().map(|&i| pos[i as usize]).collect();
    grid.stage(&sorted);
    let points = [
        [1000.5, 1000.5],
        [1000.0 - 0.05, 1000.3],
        [1001.03, 1001.03],
        [-5e6, 1000.5],
        [3e9, -3e9],
    ];
    for x in points {
        let mut got = Vec::new();
        grid.for_each_near(&sorted, &x, |j, _, _| got.push(j));
        got.sort_unstable();
        let want: Vec<usize> = (0..sorted.len())
            .filter(|&j| norm2(&sub(&x, &sorted[j])) < radius * radius)
            .collect();
        assert_eq!(got, want, "{x:?}");
    }
}
