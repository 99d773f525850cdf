//! The column pass by rows against the whole-plan pass as it was written before the rows
//! (a flood fill from the edge, box minima over the grid, one diffusion over the plan): the
//! same fields to the bit, over hollows, buildings, a polygon and both surfaces.

use super::*;
use geo::{polygon, Contains, MultiPolygon, Point};

/// The pass as it was: references for the rows.
fn level_below(z: f64, z_origin: f64, d: f64) -> i64 {
    ((z - z_origin) / d - 0.5).ceil() as i64 - 1
}

fn box_min(v: &[i64], nx: usize, ny: usize, r: usize) -> Vec<i64> {
    let mut a = vec![0; v.len()];
    for j in 0..ny {
        for i in 0..nx {
            let (lo, hi) = (i.saturating_sub(r), (i + r).min(nx - 1));
            a[j * nx + i] = (lo..=hi).map(|ii| v[j * nx + ii]).min().unwrap_or(0);
        }
    }
    let mut b = vec![0; v.len()];
    for j in 0..ny {
        let (lo, hi) = (j.saturating_sub(r), (j + r).min(ny - 1));
        for i in 0..nx {
            b[j * nx + i] = (lo..=hi).map(|jj| a[jj * nx + i]).min().unwrap_or(0);
        }
    }
    b
}

fn reference_columns(
    hf: &HeightField,
    buildings: &[Building],
    p: &RasterParams,
    z_origin: f64,
) -> Columns {
    let d = p.spacing;
    let [x0, y0, x1, y1] = p.roi;
    let nx = ((x1 - x0) / d).floor().max(1.0) as usize;
    let ny = ((y1 - y0) / d).floor().max(1.0) as usize;
    let cx = |i: usize| x0 + (i as f64 + 0.5) * d;
    let cy = |j: usize| y0 + (j as f64 + 0.5) * d;
    let mut ground = vec![0.0; nx * ny];
    for j in 0..ny {
        for i in 0..nx {
            ground[j * nx + i] = hf.sample(cx(i), cy(j));
        }
    }
    let (building, roof) = reference_building_grid(nx, ny, [x0, y0], d, buildings, |c| ground[c]);
    let surface = |c: usize| match building[c] {
        0 => ground[c],
        id => ground[c].max(roof[id as usize - 1]),
    };
    let top: Vec<i64> = (0..nx * ny)
        .map(|c| level_below(surface(c), z_origin, d))
        .collect();
    let near1 = box_min(&top, nx, ny, 1);
    let nw = p.layers.max(1);
    let near_nw = box_min(&top, nx, ny, nw);
    let wall_low: Vec<i64> = (0..nx * ny).map(|c| near1[c].min(top[c])).collect();
    let low: Vec<i64> = (0..nx * ny)
        .map(|c| (near_nw[c] + 1 - nw as i64).min(top[c]))
        .collect();
    let active: Vec<bool> = match &p.roi_polygon {
        None => vec![true; nx * ny],
        Some(poly) => (0..nx * ny)
            .map(|c| poly.contains(&Point::new(cx(c % nx), cy(c / nx))))
            .collect(),
    };
    let mut water = water_levels(&ground, &building, nx, ny, p, cx, cy);
    for (w, a) in water.iter_mut().zip(&active) {
        if !a {
            *w = f64::NEG_INFINITY;
        }
    }
    let (shift, fill) = match p.surface {
        TerrainSurface::Lattice => (vec![0.0; nx * ny], vec![0; nx * ny]),
        TerrainSurface::Ground => {
            let shift = (0..nx * ny)
                .map(|c| surface(c) - 0.5 * d - (z_origin + (top[c] as f64 + 0.5) * d))
                .collect();
            let depth: Vec<f64> = (0..nx * ny).map(|c| (water[c] - surface(c)) / d).collect();
            (shift, fill_layers(&depth, nx, ny))
        }
    };
    Columns {
        nx,
        ny,
        ground,
        active,
        building,
        top,
        wall_low,
        low,
        water,
        roof,
        shift,
        fill,
        mode: p.surface,
    }
}

fn reference_building_grid(
    nx: usize,
    ny: usize,
    origin: [f64; 2],
    d: f64,
    buildings: &[Building],
    ground: impl Fn(usize) -> f64,
) -> (Vec<u32>, Vec<f64>) {
    let [x0, y0] = origin;
    let cx = |i: usize| x0 + (i as f64 + 0.5) * d;
    let cy = |j: usize| y0 + (j as f64 + 0.5) * d;
    let mut building = vec![0u32; nx * ny];
    let mut roof = vec![f64::NEG_INFINITY; buildings.len()];
    for (b_idx, b) in buildings.iter().enumerate() {
        let Some(r) = geo::BoundingRect::bounding_rect(&b.polygon) else {
            continue;
        };
        let i_lo = (((r.min().x - x0) / d - 0.5).floor().max(0.0)) as usize;
        let j_lo = (((r.min().y - y0) / d - 0.5).floor().max(0.0)) as usize;
        let i_hi = (((r.max().x - x0) / d).ceil().max(0.0) as usize).min(nx);
        let j_hi = (((r.max().y - y0) / d).ceil().max(0.0) as usize).min(ny);
        let (mut sum, mut n) = (0.0, 0usize);
        let mut cells = Vec::new();
        for j in j_lo..j_hi {
            for i in i_lo..i_hi {
                if b.polygon.contains(&Point::new(cx(i), cy(j))) {
                    cells.push(j * nx + i);
                    sum += ground(j * nx + i);
                    n += 1;
                }
            }
        }
        if n == 0 {
            let Some(c) = geo::Centroid::centroid(&b.polygon) else {
                continue;
            };
            let (fi, fj) = ((c.x() - x0) / d, (c.y() - y0) / d);
            if fi < 0.0 || fj < 0.0 || fi >= nx as f64 || fj >= ny as f64 {
                continue;
            }
            let cell = fj as usize * nx + fi as usize;
            cells.push(cell);
            sum = ground(cell);
            n = 1;
        }
        roof[b_idx] = sum / n as f64 + b.height;
        for c in cells {
            let prev = building[c];
            if prev == 0 || roof[prev as usize - 1] < roof[b_idx] {
                building[c] = b.id;
            }
        }
    }
    (building, roof)
}

fn water_levels(
    ground: &[f64],
    building: &[u32],
    nx: usize,
    ny: usize,
    p: &RasterParams,
    cx: impl Fn(usize) -> f64,
    cy: impl Fn(usize) -> f64,
) -> Vec<f64> {
    let mut water = vec![f64::NEG_INFINITY; nx * ny];
    if let Some(eta) = p.still_water {
        let wet = |c: usize| building[c] == 0 && ground[c] < eta;
        if p.connected {
            let mut stack: Vec<usize> = (0..nx * ny)
                .filter(|&c| {
                    let (i, j) = (c % nx, c / nx);
                    (i == 0 || j == 0 || i + 1 == nx || j + 1 == ny) && wet(c)
                })
                .collect();
            for &c in &stack {
                water[c] = eta;
            }
            while let Some(c) = stack.pop() {
                for n in neighbours4(c, nx, ny) {
                    if water[n] == f64::NEG_INFINITY && wet(n) {
                        water[n] = eta;
                        stack.push(n);
                    }
                }
            }
        } else {
            for c in 0..nx * ny {
                if wet(c) {
                    water[c] = eta;
                }
            }
        }
    }
    for r in &p.water {
        for j in 0..ny {
            for i in 0..nx {
                let (x, y, c) = (cx(i), cy(j), j * nx + i);
                let inside = x >= r.bbox[0] && x <= r.bbox[2] && y >= r.bbox[1] && y <= r.bbox[3];
                if inside && building[c] == 0 && ground[c] < r.level {
                    water[c] = water[c].max(r.level);
                }
            }
        }
    }
    water
}

/// A 60 × 44 m raster of 1 m cells: a beach rising to the east, hollows inland below the
/// sea, a ridge, and a shoal.
fn coast() -> HeightField {
    super::tests::field(60, 44, |x, y| {
        let mut h = 0.08 * x - 1.5 + 0.4 * (0.31 * y).sin() + 0.2 * (0.17 * x * y).cos();
        let hollow = ((x - 45.0).powi(2) + (y - 20.0).powi(2)).sqrt();
        if hollow < 6.0 {
            h -= 4.0 * (1.0 - hollow / 6.0);
        }
        if (29.0..31.0).contains(&x) && y > 8.0 {
            h += 3.0;
        }
        h
    })
}

fn town() -> Vec<Building> {
    let b = |id: u32, p: geo::Polygon<f64>, height: f64| Building {
        id,
        label: format!("b{id}"),
        polygon: MultiPolygon(vec![p]),
        height,
    };
    vec![
        b(
            1,
            polygon![(x: 20.0, y: 5.0), (x: 27.0, y: 5.0), (x: 27.0, y: 14.0), (x: 20.0, y: 14.0)],
            6.0,
        ),
        // Overlaps the first with a higher roof, and one with a lower roof.
        b(
            2,
            polygon![(x: 24.0, y: 10.0), (x: 33.0, y: 12.0), (x: 30.0, y: 19.0)],
            9.0,
        ),
        b(
            3,
            polygon![(x: 22.0, y: 12.0), (x: 26.0, y: 12.0), (x: 26.0, y: 17.0), (x: 22.0, y: 17.0)],
            1.0,
        ),
        // Narrower than the spacing: the column under its centroid.
        b(
            4,
            polygon![(x: 40.2, y: 30.2), (x: 40.5, y: 30.2), (x: 40.5, y: 30.5)],
            4.0,
        ),
        // Half outside the plan, and one wholly outside.
        b(
            5,
            polygon![(x: 50.0, y: 38.0), (x: 70.0, y: 38.0), (x: 70.0, y: 50.0), (x: 50.0, y: 50.0)],
            3.0,
        ),
        b(
            6,
            polygon![(x: 80.0, y: 80.0), (x: 82.0, y: 80.0), (x: 82.0, y: 82.0)],
            3.0,
        ),
    ]
}

fn assert_same(a: &Columns, b: &Columns, what: &str) {
    assert_eq!((a.nx, a.ny), (b.nx, b.ny), "{what}: size");
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&a.ground), bits(&b.ground), "{what}: ground");
    assert_eq!(a.active, b.active, "{what}: active");
    assert_eq!(a.building, b.building, "{what}: building");
    assert_eq!(bits(&a.roof), bits(&b.roof), "{what}: roof");
    assert_eq!(a.top, b.top, "{what}: top");
    assert_eq!(a.wall_low, b.wall_low, "{what}: wall_low");
    assert_eq!(a.low, b.low, "{what}: low");
    assert_eq!(bits(&a.water), bits(&b.water), "{what}: water");
    assert_eq!(bits(&a.shift), bits(&b.shift), "{what}: shift");
    assert_eq!(a.fill, b.fill, "{what}: fill");
}

#[test]
fn the_rows_give_the_whole_plans_columns() {
    let hf = coast();
    let town = town();
    let mut n = 0;
    for surface in [TerrainSurface::Lattice, TerrainSurface::Ground] {
        for connected in [true, false] {
            for (d, layers) in [(0.5, 3), (1.0, 1), (0.7, 4)] {
                let mut p = RasterParams {
                    spacing: d,
                    roi: [0.0, 0.0, 60.0, 44.0],
                    roi_polygon: None,
                    still_water: Some(0.3),
                    connected,
                    water: vec![WaterRegion {
                        bbox: [40.0, 14.0, 50.0, 26.0],
                        level: 0.8,
                    }],
                    layers,
                    surface,
                };
                let z0 = z_origin(&hf, d);
                let what = format!("{surface:?}, connected {connected}, d {d}");
                assert_same(
                    &columns(&hf, &town, &p, z0),
                    &reference_columns(&hf, &town, &p, z0),
                    &what,
                );
                p.roi_polygon = Some(
                    polygon![(x: 2.0, y: 1.0), (x: 58.0, y: 6.0), (x: 40.0, y: 43.0), (x: 1.0, y: 30.0)],
                );
                p.still_water = Some(-0.2);
                assert_same(
                    &columns(&hf, &town, &p, z0),
                    &reference_columns(&hf, &town, &p, z0),
                    &what,
                );
                n += 2;
            }
        }
    }
    assert_eq!(n, 24);
    // One row (a 2-D tank), and a sea that covers everything.
    let p = RasterParams {
        spacing: 0.5,
        roi: [0.0, 20.0, 60.0, 20.6],
        roi_polygon: None,
        still_water: Some(9.0),
        connected: true,
        water: vec![],
        layers: 3,
        surface: TerrainSurface::Ground,
    };
    let z0 = z_origin(&hf, 0.5);
    let (a, b) = (
        columns(&hf, &town, &p, z0),
        reference_columns(&hf, &town, &p, z0),
    );
    assert_eq!(a.ny, 1);
    assert_same(&a, &b, "one row");
}

/// The hollow inland stays dry when only the water connected to the edge is filled, and the
/// connected runs are exactly the flood fill's wet columns.
#[test]
fn connected_runs_are_the_flood_fill_from_the_edge() {
    let hf = coast();
    let p = RasterParams {
        spacing: 0.5,
        roi: [0.0, 0.0, 60.0, 44.0],
        roi_polygon: None,
        still_water: Some(0.3),
        connected: true,
        water: vec![],
        layers: 3,
        surface: TerrainSurface::Lattice,
    };
    let cols = columns(&hf, &town(), &p, z_origin(&hf, 0.5));
    let c = |x: f64, y: f64| (y / 0.5) as usize * cols.nx + (x / 0.5) as usize;
    assert!(cols.water[c(45.0, 20.0)].is_infinite(), "the hollow is dry");
    assert!(hf.sample(45.0, 20.0) < 0.3, "though below the sea");
    assert_eq!(cols.water[c(2.0, 20.0)], 0.3, "the sea is wet");
    // A ring of wet columns around a dry island, and a wet pond inside a dry ring.
    let (nx, ny) = (9, 7);
    let dry_ring = |i: usize, j: usize| {
        (1..=7).contains(&i) && (1..=5).contains(&j) && (i == 1 || i == 7 || j == 1 || j == 5)
    };
    let runs = connected_runs(nx, ny, |j| (0..nx).map(|i| !dry_ring(i, j)).collect());
    let wet: usize = runs.iter().flatten().map(|(a, b)| b - a).sum();
    let pond = 5 * 3;
    let ring = 7 * 5 - pond;
    assert_eq!(wet, nx * ny - ring - pond);
    assert!(
        runs[3].iter().all(|&(a, b)| b <= 1 || a >= 8),
        "{:?}",
        runs[3]
    );
}
