//! Legacy VTK polydata, binary (Kitware, "VTK File Formats", VTK User's Guide 11th ed.,
//! 2010, §19.3: big-endian floats and ints): the points, the triangles as polygons, each
//! scalar field as point data. ParaView opens it beside the snapshots.

use super::MeshData;
use crate::io::error::OutputError;
use std::path::Path;

/// Writes `m` to `path` (`title`: the header's line, e.g. "water surface t = 12.5 s").
pub fn write_vtk(path: &Path, m: &MeshData, title: &str) -> Result<(), OutputError> {
    let n = m.positions.len();
    let mut out = Vec::new();
    let line = |out: &mut Vec<u8>, s: &str| {
        out.extend_from_slice(s.as_bytes());
        out.push(b'\n');
    };
    line(&mut out, "# vtk DataFile Version 3.0");
    line(
        &mut out,
        &title
            .replace('\n', " ")
            .chars()
            .take(250)
            .collect::<String>(),
    );
    line(&mut out, "BINARY");
    line(&mut out, "DATASET POLYDATA");
    line(&mut out, &format!("POINTS {n} float"));
    for p in &m.positions {
        p.iter()
            .for_each(|v| out.extend_from_slice(&v.to_be_bytes()));
    }
    out.push(b'\n');
    let t = m.triangles.len();
    line(&mut out, &format!("POLYGONS {t} {}", 4 * t));
    for tri in &m.triangles {
        out.extend_from_slice(&3i32.to_be_bytes());
        tri.iter()
            .for_each(|&i| out.extend_from_slice(&(i as i32).to_be_bytes()));
    }
    out.push(b'\n');
    let fields: Vec<_> = m.fields.iter().filter(|(_, v)| v.len() == n).collect();
    if !fields.is_empty() {
        line(&mut out, &format!("POINT_DATA {n}"));
        for (name, v) in fields {
            line(&mut out, &format!("SCALARS {name} float 1"));
            line(&mut out, "LOOKUP_TABLE default");
            v.iter()
                .for_each(|x| out.extend_from_slice(&x.to_be_bytes()));
            out.push(b'\n');
        }
    }
    super::write_file(path, &out)
}
