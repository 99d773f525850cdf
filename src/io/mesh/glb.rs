//! Binary glTF 2.0 (Khronos, glTF 2.0 specification, 2021: the GLB container, §4.4; +y up,
//! so a point (x, y, z) of the run's z-up frame is stored as (x, z, −y)): one
//! node and mesh per named [`MeshData`], positions and normals as float VEC3, colours as
//! COLOR_0, each scalar field as the application attribute `_NAME` (float SCALAR), indices
//! as unsigned int; the run's frame, CRS and origin in `asset.extras`. [`read_glb`] reads a
//! file back and checks what a viewer relies on (header, chunk lengths, accessor bounds,
//! indices within the vertices, POSITION's min and max).

use super::MeshData;
use crate::io::error::OutputError;
use serde_json::{json, Value};
use std::path::Path;

const MAGIC: u32 = 0x4654_6C67;
const JSON_CHUNK: u32 = 0x4E4F_534A;
const BIN_CHUNK: u32 = 0x004E_4942;
const FLOAT: u32 = 5126;
const UINT: u32 = 5125;

/// The glTF attribute name of a scalar field (`depth` → `_DEPTH`).
pub fn attribute_name(field: &str) -> String {
    format!("_{}", field.to_uppercase())
}

struct Builder {
    bin: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

impl Builder {
    /// Appends `data` (4-byte aligned) as a buffer view and an accessor of `count` items of
    /// `kind` ("VEC3", "SCALAR") and component `comp`; returns the accessor's index.
    fn add(&mut self, data: &[u8], count: usize, kind: &str, comp: u32, extra: Value) -> usize {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let target = if comp == UINT { 34963 } else { 34962 };
        self.views.push(json!({
            "buffer": 0, "byteOffset": self.bin.len(), "byteLength": data.len(), "target": target
        }));
        self.bin.extend_from_slice(data);
        let mut a = json!({
            "bufferView": self.views.len() - 1, "componentType": comp, "count": count, "type": kind
        });
        if let (Some(a), Some(e)) = (a.as_object_mut(), extra.as_object()) {
            a.extend(e.clone());
        }
        self.accessors.push(a);
        self.accessors.len() - 1
    }
}

fn floats(v: impl Iterator<Item = f32>) -> Vec<u8> {
    v.flat_map(f32::to_le_bytes).collect()
}

/// Writes `meshes` (name, mesh; meshes without triangles are left out) to `path` as one GLB,
/// `extras` under `asset.extras`.
pub fn write_glb(
    path: &Path,
    meshes: &[(&str, &MeshData)],
    extras: &Value,
) -> Result<(), OutputError> {
    let mut b = Builder {
        bin: Vec::new(),
        views: Vec::new(),
        accessors: Vec::new(),
    };
    let (mut gl_meshes, mut nodes) = (Vec::new(), Vec::new());
    for (name, m) in meshes.iter().filter(|(_, m)| !m.triangles.is_empty()) {
        let n = m.positions.len();
        let up = |p: &[f32; 3]| [p[0], p[2], -p[1]];
        let gl: Vec<[f32; 3]> = m.positions.iter().map(up).collect();
        let (mut lo, mut hi) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
        for p in &gl {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let mut attrs = serde_json::Map::new();
        let pos = floats(gl.iter().flatten().copied());
        attrs.insert(
            "POSITION".into(),
            b.add(&pos, n, "VEC3", FLOAT, json!({"min": lo, "max": hi}))
                .into(),
        );
        let nor = floats(m.normals().iter().flat_map(up));
        attrs.insert(
            "NORMAL".into(),
            b.add(&nor, n, "VEC3", FLOAT, json!({})).into(),
        );
        if m.colors.len() == n {
            let c = floats(m.colors.iter().flatten().copied());
            attrs.insert(
                "COLOR_0".into(),
                b.add(&c, n, "VEC3", FLOAT, json!({})).into(),
            );
        }
        for (f, v) in m.fields.iter().filter(|(_, v)| v.len() == n) {
            let data = floats(v.iter().copied());
            attrs.insert(
                attribute_name(f),
                b.add(&data, n, "SCALAR", FLOAT, json!({})).into(),
            );
        }
        let idx: Vec<u8> = m
            .triangles
            .iter()
            .flatten()
            .flat_map(|i| i.to_le_bytes())
            .collect();
        let indices = b.add(&idx, 3 * m.triangles.len(), "SCALAR", UINT, json!({}));
        gl_meshes.push(json!({"name": name, "primitives": [{"attributes": attrs, "indices": indices, "mode": 4}]}));
        nodes.push(json!({"name": name, "mesh": gl_meshes.len() - 1}));
    }
    while !b.bin.len().is_multiple_of(4) {
        b.bin.push(0);
    }
    let mut doc = json!({
        "asset": {"version": "2.0", "generator": "runup", "extras": extras},
        "scene": 0,
        "scenes": [{"nodes": (0..nodes.len()).collect::<Vec<_>>()}],
        "nodes": nodes,
        "meshes": gl_meshes,
    });
    if !b.bin.is_empty() {
        doc["buffers"] = json!([{"byteLength": b.bin.len()}]);
        doc["bufferViews"] = Value::Array(b.views);
        doc["accessors"] = Value::Array(b.accessors);
    }
    let mut js = serde_json::to_vec(&doc).unwrap_or_default();
    while !js.len().is_multiple_of(4) {
        js.push(b' ');
    }
    let total = 12 + 8 + js.len() + if b.bin.is_empty() { 0 } else { 8 + b.bin.len() };
    let mut out = Vec::with_capacity(total);
    for w in [MAGIC, 2, total as u32, js.len() as u32, JSON_CHUNK] {
        out.extend_from_slice(&w.to_le_bytes());
    }
    out.extend_from_slice(&js);
    if !b.bin.is_empty() {
        out.extend_from_slice(&(b.bin.len() as u32).to_le_bytes());
        out.extend_from_slice(&BIN_CHUNK.to_le_bytes());
        out.extend_from_slice(&b.bin);
    }
    super::write_file(path, &out)
}

/// Reads a GLB written by [`write_glb`] (or any GLB of float positions and u32 indices): its
/// JSON and its meshes by node name, every accessor checked against its buffer view and the
/// indices against the vertices.
pub fn read_glb(path: &Path) -> Result<(Value, Vec<(String, MeshData)>), OutputError> {
    let bad = |why: String| OutputError::Mesh {
        path: path.into(),
        why,
    };
    let raw = std::fs::read(path).map_err(|e| bad(e.to_string()))?;
    let word = |o: usize| -> Result<u32, OutputError> {
        raw.get(o..o + 4)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            .ok_or_else(|| bad(format!("ends at byte {}", raw.len())))
    };
    if word(0)? != MAGIC || word(4)? != 2 {
        return Err(bad("no glTF 2 header".into()));
    }
    if word(8)? as usize != raw.len() {
        return Err(bad(format!(
            "header length {} ≠ file length {}",
            word(8)?,
            raw.len()
        )));
    }
    let jl = word(12)? as usize;
    if word(16)? != JSON_CHUNK || 20 + jl > raw.len() {
        return Err(bad("no JSON chunk first".into()));
    }
    let doc: Value = serde_json::from_slice(&raw[20..20 + jl]).map_err(|e| bad(e.to_string()))?;
    if doc["asset"]["version"] != "2.0" {
        return Err(bad("asset.version is not 2.0".into()));
    }
    let bin: &[u8] = if raw.len() > 20 + jl {
        let bl = word(20 + jl)? as usize;
        if word(24 + jl)? != BIN_CHUNK || 28 + jl + bl > raw.len() {
            return Err(bad("the BIN chunk overruns the file".into()));
        }
        &raw[28 + jl..28 + jl + bl]
    } else {
        &[]
    };
    let accessor = |i: &Value, want: &str, comp: u32| -> Result<Vec<u8>, OutputError> {
        let a = &doc["accessors"][i.as_u64().unwrap_or(u64::MAX) as usize];
        let v = &doc["bufferViews"][a["bufferView"].as_u64().unwrap_or(u64::MAX) as usize];
        let width = if want == "VEC3" { 12 } else { 4 };
        if a["type"] != want || a["componentType"] != comp {
            return Err(bad(format!("accessor {i} is not {want} of {comp}")));
        }
        let n = a["count"].as_u64().unwrap_or(0) as usize * width;
        let start = v["byteOffset"].as_u64().unwrap_or(0) as usize
            + a["byteOffset"].as_u64().unwrap_or(0) as usize;
        if n > v["byteLength"].as_u64().unwrap_or(0) as usize || start + n > bin.len() {
            return Err(bad(format!("accessor {i} overruns its buffer view")));
        }
        Ok(bin[start..start + n].to_vec())
    };
    let f32s = |b: &[u8]| -> Vec<f32> {
        b.chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect()
    };
    let mut out = Vec::new();
    for node in doc["nodes"].as_array().map_or(&[][..], |v| &v[..]) {
        let mesh = &doc["meshes"][node["mesh"].as_u64().unwrap_or(u64::MAX) as usize];
        let prim = &mesh["primitives"][0];
        let attrs = prim["attributes"]
            .as_object()
            .ok_or_else(|| bad("a mesh without attributes".into()))?;
        let p = f32s(&accessor(&attrs["POSITION"], "VEC3", FLOAT)?);
        let positions: Vec<[f32; 3]> = p.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
        let a = &doc["accessors"][attrs["POSITION"].as_u64().unwrap_or(0) as usize];
        for k in 0..3 {
            let (lo, hi) = (a["min"][k].as_f64(), a["max"][k].as_f64());
            let (l, h) = positions
                .iter()
                .fold((f32::INFINITY, f32::NEG_INFINITY), |(l, h), q| {
                    (l.min(q[k]), h.max(q[k]))
                });
            if lo != Some(l as f64) || hi != Some(h as f64) {
                return Err(bad(format!(
                    "POSITION's min/max on axis {k} are not its values'"
                )));
            }
        }
        let idx: Vec<u32> = accessor(&prim["indices"], "SCALAR", UINT)?
            .chunks_exact(4)
            .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect();
        if !idx.len().is_multiple_of(3) || idx.iter().any(|&i| i as usize >= positions.len()) {
            return Err(bad("indices outside the vertices".into()));
        }
        let mut m = MeshData {
            triangles: idx.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
            ..Default::default()
        };
        for (name, acc) in attrs.iter().filter(|(n, _)| n.starts_with('_')) {
            m.fields.push((
                name[1..].to_lowercase(),
                f32s(&accessor(acc, "SCALAR", FLOAT)?),
            ));
        }
        if let Some(c) = attrs.get("COLOR_0") {
            m.colors = f32s(&accessor(c, "VEC3", FLOAT)?)
                .chunks_exact(3)
                .map(|c| [c[0], c[1], c[2]])
                .collect();
        }
        // Back to the run's z-up frame.
        m.positions = positions.iter().map(|q| [q[0], -q[2], q[1]]).collect();
        out.push((node["name"].as_str().unwrap_or("").to_string(), m));
    }
    Ok((doc, out))
}
