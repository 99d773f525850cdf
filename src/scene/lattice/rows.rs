//! A terrain scene's walk, one lattice row of the tank at a time, so that no pass of the
//! builder holds the terrain's columns over the whole plan: a row's particles depend on that
//! row's columns alone (docs/decisions.md "Scaling model").
//!
//! The identifiers stay those of the walk over the whole lattice (level by level, the rows of
//! each level from the south, x fastest), then the beaches, then the terrain's solid columns
//! in row order. A first pass counts what each row holds at each level; the prefix sums of
//! those counts are the identifier at the start of every (level, row) segment, and the second
//! pass numbers each segment from its own. The kept particles are put in identifier order
//! (each at its index when all are kept, else sorted at the end), so that the set is the one
//! the whole walk gives, bit for bit.

use super::shore::Shore;
use super::sink::Sink;
use super::walk::Walk;
use crate::math::Vector;
use crate::particles::ParticleKind;
use crate::scene::terrain::{raster_params, scene_footprints};
use crate::terrain::TerrainPlan;

/// Walks a terrain scene's lattice into `ps` ([`super::build_particles_where`]).
pub(super) fn walk_terrain<const D: usize>(walk: &Walk<D>, shore: &mut Shore<D>, ps: &mut Sink<D>) {
    let scene = walk.scene();
    let Some((hf, p)) = raster_params(scene, D) else {
        return;
    };
    let plan = TerrainPlan::new(hf, scene_footprints(scene), p, scene.tank.lo[2]);
    let (_, ny) = plan.size();
    // The water a column without a building holds besides the still water: the highest
    // `[[water]]` block over its centre.
    let over = |x: f64, y: f64, w: f64| {
        scene
            .water
            .iter()
            .filter(|b| x > b.lo[0] && x < b.hi[0] && (D == 2 || (y > b.lo[1] && y < b.hi[1])))
            .map(|b| b.hi[2])
            .fold(w, f64::max)
    };
    let rows: Vec<i64> = if D == 3 {
        (walk.lo_i[1]..walk.hi_i[1]).collect()
    } else {
        vec![0]
    };
    let levels = walk.lo_i[D - 1]..walk.hi_i[D - 1];
    let nl = levels.clone().count();
    let at = |i: i64, j: i64, k: i64| -> [i64; D] {
        let mut idx = [0; D];
        idx[0] = i;
        if D == 3 {
            idx[1] = j;
        }
        idx[D - 1] = k;
        idx
    };
    // Walks every row of the tank (a 2-D tank has one): `segment(ps, level, row)` before
    // each (level, row) segment and once more (level = the count of levels) after the row's
    // last, then `solids` with the row's terrain columns still set.
    let pass = |ps: &mut Sink<D>,
                shore: &mut Shore<D>,
                segment: &mut dyn FnMut(&mut Sink<D>, usize, usize),
                solids: &mut dyn FnMut(&mut Sink<D>, &Shore<D>)| {
        let mut stream = plan.rows(&over);
        for (r, &j) in rows.iter().enumerate() {
            let terrain = (D == 2 || (j >= 0 && (j as usize) < ny))
                .then(|| stream.next())
                .flatten();
            shore.set_row(terrain);
            for (l, k) in levels.clone().enumerate() {
                segment(ps, l, r);
                for i in walk.lo_i[0]..walk.hi_i[0] {
                    walk.visit(shore, &at(i, j, k), ps);
                }
            }
            segment(ps, nl, r);
            solids(ps, shore);
        }
        shore.set_row(None);
    };
    // First pass: what each (level, row) segment holds, then where each one starts.
    let nr = rows.len();
    let mut start = vec![0u32; nl * nr];
    let mut none = |_: &Vector<D>, _: ParticleKind, _: u32| false;
    let mut counter = Sink::new(&mut none);
    let mut open: Option<(usize, u32)> = None;
    let mut solids = 0usize;
    pass(
        &mut counter,
        shore,
        &mut |c, l, r| {
            if let Some((seg, from)) = open.take() {
                start[seg] = c.offered() - from;
            }
            if l < nl {
                open = Some((l * nr + r, c.offered()));
            }
        },
        &mut |_, shore| solids += shore.row_solids(),
    );
    let mut next = 0u32;
    for s in start.iter_mut() {
        let n = *s;
        *s = next;
        next += n;
    }
    let walked = next;
    let mut beach = Sink::new(&mut none);
    shore.push_beaches(&mut beach, walk.rho0);
    let mut solid = walked + beach.offered();
    // A sink that keeps every particle puts each at its identifier's index; one that keeps
    // some sorts them at the end.
    let placed = ps.place_all(solid as usize + solids);
    // Second pass: each segment numbered from its start, each row's terrain solids after the
    // beaches, in row order.
    pass(
        ps,
        shore,
        &mut |ps, l, r| {
            if l < nl {
                ps.set_next(start[l * nr + r]);
            }
        },
        &mut |ps, shore| {
            ps.set_next(solid);
            shore.push_row_solids(ps, walk.rho0);
            solid = ps.offered();
        },
    );
    ps.set_next(walked);
    shore.push_beaches(ps, walk.rho0);
    ps.set_next(solid);
    if !placed {
        let order = ps.ps.id_order();
        ps.ps.reorder(&order, &mut Vec::new());
    }
}
