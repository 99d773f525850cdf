//! Triangle meshes for 3-D viewers: binary glTF 2.0 (`glb.rs`: written and read back, the
//! browser viewer's format) and legacy VTK polydata (`vtk.rs`: ParaView's).

pub mod glb;
pub mod vtk;

/// A triangle mesh in the run's local frame (m), with scalar fields per vertex.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeshData {
    /// Vertex positions, m.
    pub positions: Vec<[f32; 3]>,
    /// Triangles, counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
    /// (name, one value per vertex), e.g. ("depth", m), ("speed", m/s).
    pub fields: Vec<(String, Vec<f32>)>,
    /// Linear RGB per vertex in 0..1 (empty: none).
    pub colors: Vec<[f32; 3]>,
}

impl MeshData {
    /// Unit normals per vertex: the area-weighted sum of the normals of its triangles.
    pub fn normals(&self) -> Vec<[f32; 3]> {
        let mut n = vec![[0f32; 3]; self.positions.len()];
        for t in &self.triangles {
            let p = t.map(|i| self.positions[i as usize]);
            let a = [0, 1, 2].map(|k| p[1][k] - p[0][k]);
            let b = [0, 1, 2].map(|k| p[2][k] - p[0][k]);
            let c = [
                a[1] * b[2] - a[2] * b[1],
                a[2] * b[0] - a[0] * b[2],
                a[0] * b[1] - a[1] * b[0],
            ];
            for &i in t {
                (0..3).for_each(|k| n[i as usize][k] += c[k]);
            }
        }
        for v in &mut n {
            let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            *v = if l > 0.0 {
                v.map(|x| x / l)
            } else {
                [0.0, 0.0, 1.0]
            };
        }
        n
    }
}

/// Writes `bytes` to `path` through a temporary renamed over it (a reader never sees half a
/// mesh).
pub(crate) fn write_file(
    path: &std::path::Path,
    bytes: &[u8],
) -> Result<(), crate::io::error::OutputError> {
    let tmp = path.with_extension("tmp");
    let err = |source| crate::io::error::OutputError::Io {
        path: path.into(),
        source,
    };
    std::fs::write(&tmp, bytes).map_err(err)?;
    std::fs::rename(&tmp, path).map_err(err)
}
