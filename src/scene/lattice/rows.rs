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
use super::sink::Sink;
use super::walk::Walk;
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
pub(super) fn pass<const D: usize>(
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
