//! Depth from the SPH field, not from the particle count. Still water over a
//! sloping terrain bed (a DEM, through the whole solve → extract path): the depth map reads the
//! analytic depth η − bed(x) within d/10 wherever it is ≥ 1 d, and the shallower shore (0.3 d …
//! 1 d, where the lattice holds at most one particle) within d/2; a thin sheet one particle
//! thick over a staircase slope reads a continuous depth whose mean is the sheet's thickness.

mod common;

use common::{read_tif, runup, write_dem};
use runup::hazard::surface::{read, Stencil};
use runup::hazard::{ColumnSums, HazardGrid};
use runup::sph::kernel::{Kernel, KernelKind};

/// Bed z = −0.55 + 0.1 x (1:10) under still water at η = 0 in a 3-D flume 6 × 1 m at
/// d = 0.1 m: depth 5.5 d at x = 0 to the shoreline at x = 5.5 m.
#[test]
fn still_water_over_a_slope_reads_the_analytic_depth() {
    still_water_over_a_slope(0.1);
}

/// The same at d = 0.05 m (depth 11 d offshore; `make verify`).
#[test]
#[ignore = "the fine level: make verify"]
fn still_water_over_a_slope_reads_the_analytic_depth_fine() {
    still_water_over_a_slope(0.05);
}

fn still_water_over_a_slope(d: f64) {
    let bed = |x: f64| -0.55 + 0.1 * x;
    let tmp = tempfile::tempdir().unwrap();
    let dem = tmp.path().join("slope.tif");
    let n = (6.0 / d).round() as usize;
    write_dem(&dem, None, 0.0, 0.0, d, (n, n / 6), |x, _| bed(x));
    let scene = format!(
        "dim = 3\nspacing = {d}\nend_time = 0.004\n\
         [tank]\nlo = [0.0, 0.0, -0.6]\nhi = [6.0, 1.0, 0.3]\n\
         [terrain]\nraster = \"slope.tif\"\n\
         [[water]]\nlo = [0.0, 0.0, -0.6]\nhi = [6.0, 1.0, 0.0]\n\
         [hazard]\nevery = 1\n"
    );
    let path = tmp.path().join("slope.toml");
    std::fs::write(&path, scene).unwrap();
    let (run, maps) = (tmp.path().join("run"), tmp.path().join("maps"));
    let o = runup(&["solve", path.to_str().unwrap(), "-o", run.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = runup(&[
        "extract",
        run.to_str().unwrap(),
        "-o",
        maps.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // The largest depth over a run of 4 ms at rest: the initial field.
    let (h, nx, _, _) = read_tif(&maps.join("h.tif"));
    let (mut deep, mut shore, mut dry_wet) = (0.0f64, 0.0f64, 0usize);
    for (k, v) in h.iter().enumerate() {
        let x = ((k % nx) as f64 + 0.5) * d;
        let want = -bed(x);
        let got = if *v == -9999.0 { 0.0 } else { *v };
        if want >= d {
            deep = deep.max((got - want).abs());
        } else if want >= 0.3 * d {
            shore = shore.max((got - want).abs());
        } else if want < 0.0 && got > 0.0 {
            dry_wet += 1;
        }
    }
    println!(
        "still water on 1:10 at d = {d}: max |h − (η − bed)| = {:.4} d (depth ≥ 1 d), {:.4} d (0.3–1 d), \
         {dry_wet} cells above the shoreline read wet",
        deep / d,
        shore / d
    );
    assert!(deep <= 0.1 * d, "depth ≥ 1 d off by {deep} m (> d/10)");
    assert!(shore <= 0.5 * d, "shore depth off by {shore} m (> d/2)");
    assert_eq!(dry_wet, 0, "cells above the shoreline read wet");
}

/// A sheet one particle thick over the staircase of a 1:10 bed (the rasterizer's columns: the
/// solid top rounded to the nearest lattice level), d = 1. Over the raster's bed the model's
/// sheet is 0.5–1.5 d thick (the staircase); the field reads it smoothed — closer to the mean
/// thickness than the staircase's ± d/2 (a reading per column would give those), taking many
/// values, its mean the mean thickness within 2 % (the volume). (The ±d/2 of
/// the staircase is the rasterizer's rounding of the bed, which no reading of the water
/// removes: docs/decisions.md "Depth from the SPH field".)
#[test]
fn a_thin_sheet_on_a_slope_reads_a_continuous_depth() {
    let (nx, ny) = (60, 12);
    let g = HazardGrid {
        x0: 0.0,
        y0: 0.0,
        cell: 1.0,
        nx,
        ny,
    };
    let st = Stencil::new(&Kernel::new(KernelKind::WendlandC2, 1.5, 3), 1.0, 3);
    let bed = |i: usize| 0.1 * (i as f64 + 0.5);
    let mut top = vec![0.0; nx * ny];
    let mut ground = vec![0.0; nx * ny];
    let mut sums = ColumnSums::zeros(nx * ny);
    for c in 0..nx * ny {
        let i = c % nx;
        ground[c] = bed(i);
        top[c] = bed(i).round();
        sums.add(c, 1.0, 0.0);
    }
    // Mean thickness of the model's sheet over the raster bed (top + 1 − bed, averaged).
    let mean: f64 = (0..nx).map(|i| bed(i).round() + 1.0 - bed(i)).sum::<f64>() / nx as f64;
    let (mut lo, mut hi, mut worst) = (f64::INFINITY, 0.0f64, 0.0f64);
    let mut read_all = Vec::new();
    for j in 4..8 {
        for i in 10..50 {
            let c = j * nx + i;
            let r = read(&g, &st, c, &sums, &top, &ground, 1.0).expect("the sheet reads wet");
            lo = lo.min(r.h);
            hi = hi.max(r.h);
            worst = worst.max((r.h - mean).abs());
            read_all.push(r.h);
            assert!((r.u - 1.0).abs() < 1e-12);
        }
    }
    println!(
        "sheet of 1 d on 1:10: h from {lo:.3} to {hi:.3} d (column surfaces over the bed: 0.5–1.5 d), \
         max |h − mean thickness {mean:.3}| = {worst:.3} d"
    );
    let avg = read_all.iter().sum::<f64>() / read_all.len() as f64;
    let mut distinct: Vec<i64> = read_all
        .iter()
        .map(|h| (h * 100.0).round() as i64)
        .collect();
    distinct.sort();
    distinct.dedup();
    println!(
        "mean h {avg:.4} d, {} distinct values (to 0.01 d)",
        distinct.len()
    );
    assert!(
        worst <= 0.34,
        "the sheet's depth strays {worst} d from its mean"
    );
    assert!(
        (avg - mean).abs() < 0.02 * mean,
        "mean depth {avg} ≠ thickness {mean}"
    );
    assert!(
        distinct.len() >= 8,
        "the depth takes only {} values",
        distinct.len()
    );
}
