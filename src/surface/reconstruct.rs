//! The water surface of a snapshot's fluid particles: marching cubes over the SPH density of
//! the particles (splashsurf_lib; Löschner, Böttcher, Jeske & Bender 2023, "Weighted Laplacian
//! Smoothing for Surface Reconstruction of Particle-based Fluids", its reconstruction), a
//! closed mesh around the fluid, with the checks a reader of it relies on: every edge shared by
//! two triangles in opposite directions (watertight and oriented) and the enclosed volume.

use splashsurf_lib::nalgebra::Vector3;
use splashsurf_lib::{reconstruct_surface, Parameters};

/// How the surface is reconstructed. Lengths in particle spacings d.
#[derive(Clone, Debug, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct Reconstruction {
    /// Marching-cubes cell edge, in d. Default 0.5 (a cell of half a particle: the surface
    /// of a layer one particle deep is resolved).
    pub cube: f64,
    /// Kernel support of the reconstruction's density, in particle radii r (r = d·(3/4π)^⅓,
    /// a sphere of the particle's volume). Default 4 (a smoothing length of 2 r, splashsurf's
    /// usual).
    pub support: f64,
    /// Density, relative to the rest density, that is the surface. Default 0.68: the value
    /// that keeps the meshes' volume within 5 % of the particles' (N·d³) over Seaside's run at
    /// 0.1 m (−3.3 … +4.1 %); splashsurf's usual 0.6 swells the town's thin sheets (+16 %),
    /// 0.7 thins them (−5.1 %) (docs/decisions.md "Water surface meshes").
    pub iso: f64,
    /// Most triangles per mesh: a denser mesh is redone on cells widened by the square root
    /// of the excess. Default 400 000.
    pub max_triangles: usize,
}

impl Default for Reconstruction {
    fn default() -> Self {
        Self {
            cube: 0.5,
            support: 4.0,
            iso: 0.68,
            max_triangles: 400_000,
        }
    }
}

/// A closed triangle mesh: vertices (m) and triangles.
#[derive(Clone, Debug, Default)]
pub struct Closed {
    /// Vertices, m.
    pub vertices: Vec<[f64; 3]>,
    /// Triangles, outward normals by the right hand.
    pub triangles: Vec<[u32; 3]>,
    /// The cell edge it was made on, m.
    pub cube_m: f64,
}

/// The surface around `fluid` (positions, m) of particles of spacing `d` (m).
pub fn surface_of(fluid: &[[f64; 3]], d: f64, s: &Reconstruction) -> Result<Closed, String> {
    if fluid.is_empty() {
        return Ok(Closed::default());
    }
    let r = d * (3.0 / (4.0 * std::f64::consts::PI)).cbrt();
    let pts: Vec<Vector3<f64>> = fluid
        .iter()
        .map(|p| Vector3::new(p[0], p[1], p[2]))
        .collect();
    let mut cube = s.cube * d;
    for _ in 0..4 {
        let mut p = Parameters::new(r, s.support * r, cube);
        p.iso_surface_threshold = s.iso;
        // Its vector lanes are single precision only; this reconstruction is in f64.
        p.enable_simd = false;
        let rec = reconstruct_surface::<i64, f64>(&pts, &p).map_err(|e| e.to_string())?;
        let m: splashsurf_lib::mesh::TriMesh3d<f64> = rec.into();
        if m.triangles.len() <= s.max_triangles.max(1) {
            return Ok(Closed {
                vertices: m.vertices.iter().map(|v| [v.x, v.y, v.z]).collect(),
                triangles: m.triangles.iter().map(|t| t.map(|i| i as u32)).collect(),
                cube_m: cube,
            });
        }
        cube *= 1.05 * (m.triangles.len() as f64 / s.max_triangles.max(1) as f64).sqrt();
    }
    Err(format!(
        "more than {} triangles even on cells of {cube:.3} m",
        s.max_triangles
    ))
}

impl Closed {
    /// True when every edge is shared by exactly two triangles that run it in opposite
    /// directions (a closed, consistently oriented surface; no mesh counts as closed).
    pub fn watertight(&self) -> bool {
        let mut edges: std::collections::HashMap<(u32, u32), i32> = Default::default();
        for t in &self.triangles {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                let e = edges.entry((a.min(b), a.max(b))).or_insert(0);
                *e += if a < b { 1 } else { 1 << 8 };
            }
        }
        !edges.is_empty() && edges.values().all(|&c| c == 1 + (1 << 8))
    }

    /// Enclosed volume, m³ (the divergence theorem over the triangles; exact for a closed
    /// mesh whatever its origin).
    pub fn volume(&self) -> f64 {
        self.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| self.vertices[i as usize]);
                a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
                    + a[2] * (b[0] * c[1] - b[1] * c[0])
            })
            .sum::<f64>()
            / 6.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A block of 20 × 20 × 10 particles at d = 0.1 m: one closed, outward mesh whose volume
    /// is the particles' (N·d³) within 5 %, and the triangle budget is kept by coarser cells.
    #[test]
    fn a_block_of_particles_closes_around_its_volume() {
        let d = 0.1;
        let mut p = Vec::new();
        for i in 0..20 {
            for j in 0..20 {
                for k in 0..10 {
                    p.push([
                        (i as f64 + 0.5) * d,
                        (j as f64 + 0.5) * d,
                        (k as f64 + 0.5) * d,
                    ]);
                }
            }
        }
        let m = surface_of(&p, d, &Reconstruction::default()).unwrap();
        assert!(m.watertight(), "not closed");
        let v = m.volume();
        let want = p.len() as f64 * d * d * d;
        assert!(
            (v / want - 1.0).abs() < 0.05,
            "volume {v} m³ against {want} m³"
        );
        let few = Reconstruction {
            max_triangles: m.triangles.len() / 3,
            ..Default::default()
        };
        let c = surface_of(&p, d, &few).unwrap();
        assert!(c.triangles.len() <= few.max_triangles && c.cube_m > m.cube_m);
        assert!(c.watertight());
        let mut open = m.clone();
        open.triangles.pop();
        assert!(!open.watertight());
    }
}
