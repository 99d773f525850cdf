//! Run output: HDF5 snapshots with an XDMF index for ParaView. A serial run writes one file
//! per output time; a decomposed run writes one file per rank and time (its own particles,
//! in id order), and the index stitches the parts into one spatial collection per time
//! (ARCHITECTURE.md "Parallel runs at scale": no rank gathers the whole set).

pub use super::error::OutputError;
use crate::particles::ParticleSet;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

pub(crate) fn io(path: &Path) -> impl FnOnce(std::io::Error) -> OutputError + '_ {
    move |source| OutputError::Io {
        path: path.into(),
        source,
    }
}

/// One snapshot on record.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Snap {
    /// Simulated time, s.
    pub time: f64,
    /// File stem, `snap_NNNNN`.
    pub stem: String,
    /// Particles in each part: one entry for a single file (`snap_NNNNN.h5`), one per rank
    /// for the parts of a decomposed run (`snap_NNNNN.pKKKK.h5`).
    pub parts: Vec<usize>,
}

impl Snap {
    /// The file names of its parts, in rank order.
    pub fn files(&self) -> Vec<String> {
        if self.parts.len() == 1 {
            return vec![format!("{}.h5", self.stem)];
        }
        (0..self.parts.len())
            .map(|k| part_name(&self.stem, k))
            .collect()
    }

    /// Particles over all parts.
    pub fn particles(&self) -> usize {
        self.parts.iter().sum()
    }
}

fn part_name(stem: &str, k: usize) -> String {
    format!("{stem}.p{k:04}.h5")
}

/// Snapshot series: `snap_NNNNN.h5` (or its parts) per output time and `snapshots.xmf`
/// rewritten each time (by the rank that writes the index).
pub struct Snapshots {
    dir: PathBuf,
    written: Vec<Snap>,
}

impl Snapshots {
    /// Creates the directory.
    pub fn create(dir: &Path) -> Result<Self, OutputError> {
        if !cfg!(feature = "hdf5") {
            return Err(OutputError::NoHdf5);
        }
        std::fs::create_dir_all(dir).map_err(io(dir))?;
        Ok(Self {
            dir: dir.into(),
            written: Vec::new(),
        })
    }

    /// Continues a series of which `written` exist already.
    pub fn resume(dir: &Path, written: Vec<Snap>) -> Result<Self, OutputError> {
        let mut me = Self::create(dir)?;
        me.written = written;
        Ok(me)
    }

    /// The snapshots written.
    pub fn written(&self) -> &[Snap] {
        &self.written
    }

    /// Path of the last snapshot written (its first part).
    pub fn last_path(&self) -> Option<PathBuf> {
        self.written
            .last()
            .and_then(|w| w.files().first().map(|f| self.dir.join(f)))
    }

    fn next_stem(&self) -> String {
        format!("snap_{:05}", self.written.len())
    }

    /// Writes one snapshot at time `t` (s) and step `step` as a single file, then rewrites the
    /// XDMF index. Row k of every dataset is particle `order[k]` of the parts taken one after
    /// the other (every particle of them, in turn, without an order).
    pub fn write<const D: usize>(
        &mut self,
        parts: &[&ParticleSet<D>],
        order: Option<&[u32]>,
        t: f64,
        step: u64,
    ) -> Result<(), OutputError> {
        let stem = self.next_stem();
        let path = self.dir.join(format!("{stem}.h5"));
        #[cfg(feature = "hdf5")]
        super::snapshot_h5::write_snapshot(&path, parts, order, t, step)?;
        #[cfg(not(feature = "hdf5"))]
        let _ = (step, &path);
        let rows = order.map_or_else(|| parts.iter().map(|p| p.len()).sum(), <[u32]>::len);
        self.written.push(Snap {
            time: t,
            stem,
            parts: vec![rows],
        });
        self.write_xdmf()
    }

    /// Writes part `part` of the next snapshot (a rank's own particles, rows in the order
    /// given as for [`Snapshots::write`]); [`Snapshots::record`] enters it once every part
    /// is on disk.
    pub fn write_part<const D: usize>(
        &self,
        parts: &[&ParticleSet<D>],
        order: Option<&[u32]>,
        part: usize,
        t: f64,
        step: u64,
    ) -> Result<(), OutputError> {
        let path = self.dir.join(part_name(&self.next_stem(), part));
        #[cfg(feature = "hdf5")]
        super::snapshot_h5::write_snapshot(&path, parts, order, t, step)?;
        #[cfg(not(feature = "hdf5"))]
        let _ = (parts, order, step, &path);
        Ok(())
    }

    /// Enters the snapshot whose parts hold `parts` particles each, and rewrites the index
    /// where `index` (the rank that writes it).
    pub fn record(&mut self, t: f64, parts: Vec<usize>, index: bool) -> Result<(), OutputError> {
        let stem = self.next_stem();
        self.written.push(Snap {
            time: t,
            stem,
            parts,
        });
        if index {
            self.write_xdmf()
        } else {
            Ok(())
        }
    }

    fn write_xdmf(&self) -> Result<(), OutputError> {
        let path = self.dir.join("snapshots.xmf");
        let mut s = String::from(
            "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n<Domain>\n\
             <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n",
        );
        for snap in &self.written {
            let t = snap.time;
            let several = snap.parts.len() > 1;
            if several {
                s += &format!(
                    "<Grid Name=\"t{t:.6}\" GridType=\"Collection\" CollectionType=\"Spatial\">\n\
                     <Time Value=\"{t}\"/>\n"
                );
            }
            for (k, (file, &n)) in snap.files().iter().zip(&snap.parts).enumerate() {
                let name = if several {
                    format!("t{t:.6}_p{k}")
                } else {
                    format!("t{t:.6}")
                };
                s += &uniform_grid(&name, (!several).then_some(t), file, n);
            }
            if several {
                s += "</Grid>\n";
            }
        }
        s += "</Grid>\n</Domain>\n</Xdmf>\n";
        std::fs::write(&path, s).map_err(io(&path))
    }
}

/// One file's particles as an XDMF uniform grid (with its time where `time`).
fn uniform_grid(name: &str, time: Option<f64>, file: &str, n: usize) -> String {
    let item = |set: &str, dims: &str, ty: &str, prec: u8| {
        format!(
            "<DataItem Dimensions=\"{dims}\" NumberType=\"{ty}\" Precision=\"{prec}\" \
             Format=\"HDF\">{file}:/{set}</DataItem>"
        )
    };
    let mut s = format!("<Grid Name=\"{name}\" GridType=\"Uniform\">\n");
    if let Some(t) = time {
        s += &format!("<Time Value=\"{t}\"/>\n");
    }
    s += &format!(
        "<Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{n}\"/>\n\
         <Geometry GeometryType=\"XYZ\">{}</Geometry>\n",
        item("position", &format!("{n} 3"), "Float", 8)
    );
    for (set, kind, dims, ty, prec) in [
        ("velocity", "Vector", format!("{n} 3"), "Float", 8),
        ("pressure", "Scalar", n.to_string(), "Float", 8),
        ("density", "Scalar", n.to_string(), "Float", 8),
        ("kind", "Scalar", n.to_string(), "UChar", 1),
        ("id", "Scalar", n.to_string(), "UInt", 4),
    ] {
        s += &format!(
            "<Attribute Name=\"{set}\" AttributeType=\"{kind}\" Center=\"Node\">{}</Attribute>\n",
            item(set, &dims, ty, prec)
        );
    }
    s + "</Grid>\n"
}

/// The files of snapshot `stem` in `dir`: `stem.h5`, else its parts `stem.pKKKK.h5` in rank
/// order (empty: none).
pub fn files_of(dir: &Path, stem: &str) -> Vec<PathBuf> {
    let one = dir.join(format!("{stem}.h5"));
    if one.exists() {
        return vec![one];
    }
    (0..)
        .map(|k| dir.join(part_name(stem, k)))
        .take_while(|p| p.exists())
        .collect()
}

#[cfg(feature = "hdf5")]
pub use super::snapshot_h5::SnapshotData;

/// Reads snapshot `stem` of `dir`, its parts merged in id order.
#[cfg(feature = "hdf5")]
pub fn read_merged(dir: &Path, stem: &str) -> Result<SnapshotData, OutputError> {
    let files = files_of(dir, stem);
    if files.is_empty() {
        return Err(OutputError::Io {
            path: dir.join(format!("{stem}.h5")),
            source: std::io::Error::new(std::io::ErrorKind::NotFound, "no such snapshot"),
        });
    }
    let mut all = SnapshotData::default();
    for f in &files {
        let p = super::snapshot_h5::read_snapshot(f)?;
        all.time = p.time;
        all.position.extend(p.position);
        all.velocity.extend(p.velocity);
        all.pressure.extend(p.pressure);
        all.density.extend(p.density);
        all.kind.extend(p.kind);
        all.id.extend(p.id);
    }
    let mut order: Vec<usize> = (0..all.id.len()).collect();
    order.sort_unstable_by_key(|&i| all.id[i]);
    Ok(SnapshotData {
        position: order.iter().map(|&i| all.position[i]).collect(),
        velocity: order.iter().map(|&i| all.velocity[i]).collect(),
        pressure: order.iter().map(|&i| all.pressure[i]).collect(),
        density: order.iter().map(|&i| all.density[i]).collect(),
        kind: order.iter().map(|&i| all.kind[i]).collect(),
        id: order.iter().map(|&i| all.id[i]).collect(),
        time: all.time,
    })
}
