//! A terrain scene's walk, one lattice row of the tank at a time, so that no pass of the
//! builder holds the terrain's columns over the whole plan: a row's particles depend on that
//! row's columns alone (docs/decisions.md "Scaling model").
//!
//! The identifiers stay those of the walk over the whole lattice (level by level, the rows of
//! each level from the south, x fastest), then the beaches, then the terrain's solid columns
//! in row order. A first pass counts what each row holds at each level ([`count`]); the
//! prefix sums of those counts, the [`RowTable`], are the identifier at the start of every
//! (level, row) segment, and the second pass ([`number`]) numbers each segment from its own,
//! over every row or over some rows only. The kept particles are put in identifier order
//! (each at its index when all are kept, else sorted at the end), so that the set is the one
//! the whole walk gives, bit for bit.

use super::row_table::RowTable;
use super::shore::Shore;
use super::sink::{Keep, Sink};
use super::walk::Walk;
use crate::math::Vector;
use crate::particles::ParticleKind;
use crate::scene::terrain::{raster_params, scene_footprints};
use crate::scene::Scene;
use crate::terrain::TerrainPlan;
use std::ops::Range;

/// The water a column without a building holds besides the still water: the highest
/// `[[water]]` block over its centre.
pub(super) fn over<const D: usize>(scene: &Scene) -> impl Fn(f64, f64, f64) -> f64 + '_ {
    move |x: f64, y: f64, w: f64| {
        scene
            .water
            .iter()
            .filter(|b| x > b.lo[0] && x < b.hi[0] && (D == 2 || (y > b.lo[1] && y < b.hi[1])))
            .map(|b| b.hi[2])
            .fold(w, f64::max)
    }
}

/// The lattice rows of a walk (a 2-D tank has one, numbered 0).
pub(super) fn lattice_rows<const D: usize>(walk: &Walk<D>) -> Vec<i64> {
    if D == 3 {
        (walk.lo_i[1]..walk.hi_i[1]).collect()
    } else {
        vec![0]
    }
}

/// Walks the rows `rows` (indices into [`lattice_rows`]) of a terrain scene: `segment(ps,
/// level, row)` before each (level, row) segment and once more (level = the count of levels)
/// after the row's last, then `solids` with the row's terrain columns still set. The column
/// pass starts at the first plan row walked, with the fill's carry there if given.
#[allow(clippy::too_many_arguments)]
fn pass<const D: usize>(
    walk: &Walk<D>,
    shore: &mut Shore<D>,
    plan: &TerrainPlan,
    over: &dyn Fn(f64, f64, f64) -> f64,
    rows: Range<usize>,
    carry: Option<Vec<f64>>,
    ps: &mut Sink<D>,
    segment: &mut dyn FnMut(&mut Sink<D>, usize, usize),
    solids: &mut dyn FnMut(&mut Sink<D>, &Shore<D>, usize),
) {
    let (_, ny) = plan.size();
    let all = lattice_rows(walk);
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
    let j0 = all.get(rows.start).map_or(0, |&j| j.max(0) as usize);
    let mut stream = plan.rows_from(over, j0, carry);
    for r in rows {
        let j = all[r];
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
        solids(ps, shore, r);
    }
    shore.set_row(None);
}

/// The first pass over every row: what each (level, row) segment holds, then where each one
/// starts, with what the plan made over the whole field. With `seen`, every particle the walk
/// makes is offered to it, the terrain's solids too (their identifiers are not the walk's:
/// the table numbers them); without, the solids are only counted.
pub(super) fn count<const D: usize>(
    walk: &Walk<D>,
    shore: &mut Shore<D>,
    plan: &TerrainPlan,
    over: &dyn Fn(f64, f64, f64) -> f64,
    seen: Option<Keep<'_, D>>,
) -> RowTable {
    let nr = lattice_rows(walk).len();
    let nl = (walk.hi_i[D - 1] - walk.lo_i[D - 1]).max(0) as usize;
    let mut start = vec![0u32; nl * nr];
    let mut solid = vec![0u32; nr];
    let offer = seen.is_some();
    let mut none = |_: &Vector<D>, _: ParticleKind, _: u32| false;
    let seen: Keep<'_, D> = match seen {
        Some(s) => s,
        None => &mut none,
    };
    let mut counter = Sink::new(&mut *seen);
    let mut open: Option<(usize, u32)> = None;
    pass(
        walk,
        shore,
        plan,
        over,
        0..nr,
        None,
        &mut counter,
        &mut |c, l, r| {
            if let Some((seg, from)) = open.take() {
                start[seg] = c.offered() - from;
            }
            if l < nl {
                open = Some((l * nr + r, c.offered()));
            }
        },
        &mut |ps, shore, r| {
            solid[r] = shore.row_solids() as u32;
            if offer {
                shore.push_row_solids(ps, walk.rho0);
            }
        },
    );
    let mut next = 0u32;
    for s in start.iter_mut() {
        let n = *s;
        *s = next;
        next += n;
    }
    let walked = next;
    let mut beach = Sink::new(&mut *seen);
    shore.push_beaches(&mut beach, walk.rho0);
    // The terrain's solids after the beaches, row by row.
    let mut next = walked + beach.offered();
    for s in solid.iter_mut() {
        let n = *s;
        *s = next;
        next += n;
    }
    RowTable::new(nl, start, solid, walked, next, plan)
}

/// The second pass over the rows `rows` (indices into [`lattice_rows`]): each segment
/// numbered from its start in `table`, each row's terrain solids after the beaches in row
/// order, then the beaches; `carry`, the fill's at the first plan row, if the table has it.
pub(super) fn number<const D: usize>(
    walk: &Walk<D>,
    shore: &mut Shore<D>,
    plan: &TerrainPlan,
    over: &dyn Fn(f64, f64, f64) -> f64,
    table: &RowTable,
    rows: Range<usize>,
    ps: &mut Sink<D>,
) {
    let nr = table.rows();
    let carry = lattice_rows(walk)
        .get(rows.start)
        .and_then(|&j| table.carry(j.max(0) as usize));
    // A sink that keeps every particle puts each at its identifier's index; one that keeps
    // some sorts them at the end.
    let placed = rows == (0..nr) && ps.place_all(table.total() as usize);
    pass(
        walk,
        shore,
        plan,
        over,
        rows,
        carry,
        ps,
        &mut |ps, l, r| {
            if l < table.levels() {
                ps.set_next(table.start(l, r));
            }
        },
        &mut |ps, shore, r| {
            ps.set_next(table.solid(r));
            shore.push_row_solids(ps, walk.rho0);
        },
    );
    ps.set_next(table.walked());
    shore.push_beaches(ps, walk.rho0);
    if !placed {
        let order = ps.ps.id_order();
        ps.ps.reorder(&order, &mut Vec::new());
    }
}

/// Walks a terrain scene's lattice into `ps` ([`super::build_particles_where`]): the plan
/// made once, counted, then numbered over every row.
pub(super) fn walk_terrain<const D: usize>(walk: &Walk<D>, shore: &mut Shore<D>, ps: &mut Sink<D>) {
    let scene = walk.scene();
    let Some((hf, p)) = raster_params(scene, D) else {
        return;
    };
    let plan = TerrainPlan::new(hf, scene_footprints(scene), p, scene.tank.lo[2]);
    let over = over::<D>(scene);
    let table = count(walk, shore, &plan, &over, None);
    number(walk, shore, &plan, &over, &table, 0..table.rows(), ps);
}
