//! The town as meshes, in the run's local frame: the terrain (the DEM's height field sampled
//! on a grid of at most a stated number of vertices, or the tank's floor), and the buildings
//! (the footprints and raised blocks extruded from their ground to their roof, the obstacle
//! boxes as boxes).

use crate::io::mesh::MeshData;
use crate::scene::Scene;
use geo::TriangulateEarcut;

/// Ground colour (linear RGB).
const GROUND: [f32; 3] = [0.42, 0.45, 0.36];
/// Building colour (linear RGB).
const BUILDING: [f32; 3] = [0.78, 0.76, 0.72];

/// The terrain ("terrain") and buildings ("buildings") of `scene`; the terrain on at most
/// `max_vertices` vertices.
pub fn town_meshes(scene: &Scene, max_vertices: usize) -> Vec<(String, MeshData)> {
    let (lo, hi) = (scene.tank.lo, scene.tank.hi);
    let field = scene.terrain.as_ref().and_then(|t| t.field.clone());
    let floor = lo[2];
    let ground = |x: f64, y: f64| {
        field
            .as_ref()
            .map(|f| f.sample(x, y))
            .filter(|z| z.is_finite())
            .unwrap_or(floor)
    };
    let (w, h) = (hi[0] - lo[0], hi[1] - lo[1]);
    let pixel = field.as_ref().map_or(w.max(h), |f| f.dx.min(f.dy));
    let step = pixel.max((w * h / max_vertices.max(4) as f64).sqrt());
    let (nx, ny) = (
        ((w / step).ceil() as usize).max(1) + 1,
        ((h / step).ceil() as usize).max(1) + 1,
    );
    let mut t = MeshData::default();
    for j in 0..ny {
        for i in 0..nx {
            let x = (lo[0] + i as f64 * step).min(hi[0]);
            let y = (lo[1] + j as f64 * step).min(hi[1]);
            t.positions.push([x as f32, y as f32, ground(x, y) as f32]);
            t.colors.push(GROUND);
        }
    }
    for j in 0..ny - 1 {
        for i in 0..nx - 1 {
            let a = (j * nx + i) as u32;
            let (b, c, d) = (a + 1, a + 1 + nx as u32, a + nx as u32);
            t.triangles.push([a, b, c]);
            t.triangles.push([a, c, d]);
        }
    }
    let mut b = MeshData::default();
    let terrain = scene.terrain.as_ref();
    for f in terrain
        .and_then(|t| t.footprints.as_deref())
        .map_or(&[][..], |v| &v[..])
    {
        for p in &f.polygon.0 {
            let ring: Vec<[f64; 2]> = p.exterior().points().map(|q| [q.x(), q.y()]).collect();
            let base = ring
                .iter()
                .map(|q| ground(q[0], q[1]))
                .fold(f64::INFINITY, f64::min);
            let top = ring
                .iter()
                .map(|q| ground(q[0], q[1]))
                .fold(f64::NEG_INFINITY, f64::max);
            extrude(&mut b, p, base, top + f.height);
        }
    }
    for r in terrain
        .and_then(|t| t.raised.as_deref())
        .map_or(&[][..], |r| &r.blocks[..])
    {
        let ring: Vec<geo::Coord<f64>> = r
            .ring
            .iter()
            .map(|q| geo::coord! {x: q[0], y: q[1]})
            .collect();
        let p = geo::Polygon::new(geo::LineString::new(ring), Vec::new());
        extrude(&mut b, &p, r.base, r.base + r.height);
    }
    for o in &scene.obstacle {
        let p = geo::Rect::new(
            geo::coord! {x: o.lo[0], y: o.lo[1]},
            geo::coord! {x: o.hi[0], y: o.hi[1]},
        )
        .to_polygon();
        extrude(&mut b, &p, o.lo[2], o.hi[2]);
    }
    vec![("terrain".into(), t), ("buildings".into(), b)]
}

/// Adds polygon `p` (local m) as a prism from `base` to `top` (m): its walls outward, its
/// roof up.
fn extrude(m: &mut MeshData, p: &geo::Polygon<f64>, base: f64, top: f64) {
    if top.partial_cmp(&base) != Some(std::cmp::Ordering::Greater) {
        return;
    }
    let mut add = |q: [f64; 3]| {
        m.positions.push(q.map(|v| v as f32));
        m.colors.push(BUILDING);
        (m.positions.len() - 1) as u32
    };
    let mut rings = vec![p.exterior()];
    rings.extend(p.interiors());
    for (k, r) in rings.iter().enumerate() {
        let pts: Vec<[f64; 2]> = r.points().map(|q| [q.x(), q.y()]).collect();
        // Outward: the exterior anticlockwise, the holes clockwise.
        let area: f64 = pts
            .windows(2)
            .map(|w| w[0][0] * w[1][1] - w[1][0] * w[0][1])
            .sum();
        let flip = (area < 0.0) == (k == 0);
        for w in pts.windows(2) {
            let (a, c) = if flip { (w[1], w[0]) } else { (w[0], w[1]) };
            let q = [
                add([a[0], a[1], base]),
                add([c[0], c[1], base]),
                add([c[0], c[1], top]),
                add([a[0], a[1], top]),
            ];
            let tris = [[q[0], q[1], q[2]], [q[0], q[2], q[3]]];
            m.triangles.extend(tris);
        }
    }
    for tri in p.earcut_triangles() {
        let v = tri.to_array();
        let cross = (v[1].x - v[0].x) * (v[2].y - v[0].y) - (v[1].y - v[0].y) * (v[2].x - v[0].x);
        let order = if cross >= 0.0 { [0, 1, 2] } else { [0, 2, 1] };
        let ids = order.map(|k| add([v[k].x, v[k].y, top]));
        m.triangles.push(ids);
    }
}
