//! The lattice builder over a terrain, row by row, against the whole walk and the whole-plan
//! column pass.

use crate::particles::ParticleKind;
use crate::scene::{
    add_fill_carries, build_particles, build_particles_where, build_rows_where, terrain_table,
    Scene,
};
use geo::polygon;

/// A terrain scene built a row at a time numbers its particles as the whole lattice's walk
/// does (level by level, each level's rows from the south, x fastest; then the terrain's
/// solid columns row by row), its terrain columns and still water are those of the whole-plan
/// column pass ([`crate::terrain::emit`]), and built in parts it is the whole one by
/// identifier.
/// A 3 × 2 m tank over a hill with a hut on it, its terrain on `surface` ("lattice" or
/// "ground").
fn hill(surface: &str) -> Scene {
    let text = format!(
        "spacing = 0.1\nend_time = 1.0\n[tank]\nlo = [0.0, 0.0, 0.0]\nhi = [3.0, 2.0, 1.0]\n\
         [terrain]\nraster = \"hill.tif\"\nstill_water_level = 0.35\nsurface = \"{surface}\"\n"
    );
    let ground = |x: f64, y: f64| 0.1 + 0.15 * x + 0.1 * (3.0 * y).sin();
    let hf = crate::terrain::HeightField {
        x0: -0.5,
        y0: -0.5,
        col0: 0,
        row0: 0,
        dx: 0.05,
        dy: 0.05,
        nx: 80,
        ny: 60,
        z: (0..4800)
            .map(|k| {
                ground(
                    -0.5 + ((k % 80) as f64 + 0.5) * 0.05,
                    -0.5 + ((k / 80) as f64 + 0.5) * 0.05,
                )
            })
            .collect(),
    };
    let mut s = Scene::parse(&text).unwrap();
    let hut = crate::terrain::Building {
        id: 1,
        label: "hut".into(),
        polygon: geo::MultiPolygon(vec![
            polygon![(x: 1.5, y: 0.6), (x: 2.1, y: 0.6), (x: 2.1, y: 1.3), (x: 1.5, y: 1.3)],
        ]),
        height: 0.3,
    };
    let t = s.terrain.as_mut().unwrap();
    t.field = Some(std::sync::Arc::new(hf.clone()));
    t.footprints = Some(std::sync::Arc::new(vec![hut]));
    s
}

#[test]
fn a_terrain_scene_built_by_rows_is_the_whole_walk() {
    let s = hill("lattice");
    let whole = build_particles::<3>(&s).particles;
    let n = whole.len();
    assert!((0..n).all(|j| whole.id[j] as usize == j));
    let cell = |p: [f64; 3]| [p[2], p[1], p[0]].map(|v| (v / 0.1 - 0.5).round() as i64);
    // The terrain's solids come last; the walk before them goes up level by level.
    let cols = crate::scene::scene_columns(&s, 3).unwrap();
    let solids: usize = (0..cols.nx * cols.ny)
        .map(|c| (cols.top[c] - cols.low[c] + 1) as usize)
        .sum();
    let walked = n - solids;
    assert!((1..walked).all(|j| cell(whole.pos[j - 1]) < cell(whole.pos[j])));
    let column = |p: [f64; 3]| {
        let [k, j, i] = cell(p);
        [j, i, k]
    };
    assert!((walked + 1..n).all(|j| column(whole.pos[j - 1]) < column(whole.pos[j])));
    // In the plan, the particles of the whole-plan pass, kind by kind.
    let p = crate::terrain::RasterParams {
        spacing: 0.1,
        roi: [0.0, 0.0, 3.05, 2.05],
        roi_polygon: None,
        still_water: Some(0.35),
        connected: true,
        water: vec![],
        layers: s.wall_layers(),
        surface: crate::terrain::TerrainSurface::Lattice,
    };
    let r = crate::terrain::emit(&cols, &p, 0.0, &|_| {});
    let key = |x: [f64; 3], k: ParticleKind| {
        (
            [x[0], x[1], x[2]].map(|v| (v * 1e6).round() as i64),
            k as u8,
        )
    };
    let mut want: Vec<_> = r
        .pos
        .iter()
        .zip(&r.kind)
        .map(|(x, k)| key(*x, *k))
        .collect();
    let inside = |x: &[f64; 3]| x[0] > 0.0 && x[0] < 3.0 && x[1] > 0.0 && x[1] < 2.0 && x[2] < 1.0;
    let mut got: Vec<_> = (0..n)
        .filter(|&j| inside(&whole.pos[j]) && (j >= walked || whole.kind[j] == ParticleKind::Fluid))
        .map(|j| key(whole.pos[j], whole.kind[j]))
        .collect();
    want.sort_unstable();
    got.sort_unstable();
    assert!(want.len() > 2000 && r.counts[0] > 200, "{:?}", r.counts);
    assert_eq!(got, want);
    // In two parts, split across the rows.
    let mut total = 0;
    for side in [false, true] {
        let part = build_particles_where::<3>(&s, &mut |x, _, _| (x[1] >= 0.93) == side).particles;
        total += part.len();
        for i in 0..part.len() {
            let j = part.id[i] as usize;
            assert_eq!(
                (part.pos[i], part.kind[i], part.p[i]),
                (whole.pos[j], whole.kind[j], whole.p[j])
            );
        }
    }
    assert_eq!(total, n);
}

/// Runs of rows built alone from the census's table are, together, the whole build, particle
/// by particle, on the lattice and on the ground (whose fill starts a run from the carry the
/// table holds, or, without it, makes the rows south of the run first).
#[test]
fn runs_of_rows_built_from_the_table_are_the_whole_build() {
    for surface in ["lattice", "ground"] {
        let s = hill(surface);
        let whole = build_particles::<3>(&s).particles;
        let table = terrain_table::<3>(&s).unwrap();
        assert_eq!(table.total() as usize, whole.len());
        let cuts = [f64::NEG_INFINITY, 0.42, 0.93, 1.51, f64::INFINITY];
        let runs: Vec<_> = cuts
            .windows(2)
            .map(|c| table.rows_within((c[0], c[1])))
            .collect();
        assert_eq!(runs[0].start, 0);
        assert_eq!(runs[3].end, table.rows());
        assert!(runs
            .windows(2)
            .all(|w| w[0].end == w[1].start && w[0].len() > 2));
        let mut carried = table.clone();
        let starts: Vec<usize> = runs.iter().map(|r| r.start).collect();
        add_fill_carries::<3>(&s, &mut carried, &starts);
        assert_eq!(
            carried.carries_held(),
            if surface == "ground" { 3 } else { 0 }
        );
        for t in [&table, &carried] {
            let mut seen = vec![false; whole.len()];
            for run in &runs {
                let part = build_rows_where::<3>(&s, t, run.clone(), &mut |_, _, _| true).particles;
                assert!((1..part.len()).all(|i| part.id[i - 1] < part.id[i]));
                for i in 0..part.len() {
                    let j = part.id[i] as usize;
                    assert!(!seen[j], "{surface}: particle {j} built twice");
                    seen[j] = true;
                    assert_eq!(
                        (part.pos[i], part.kind[i], part.p[i], part.rho[i]),
                        (whole.pos[j], whole.kind[j], whole.p[j], whole.rho[j]),
                        "{surface}: particle {j}"
                    );
                }
            }
            assert!(seen.iter().all(|&b| b), "{surface}: every particle built");
        }
    }
}
