//! Run output: HDF5 snapshots with an XDMF index for ParaView.

pub use super::error::OutputError;
use crate::particles::ParticleSet;
use std::path::{Path, PathBuf};

pub(crate) fn io(path: &Path) -> impl FnOnce(std::io::Error) -> OutputError + '_ {
    move |source| OutputError::Io {
        path: path.into(),
        source,
    }
}

/// Snapshot series: `snap_NNNNN.h5` per output time and `snapshots.xmf` rewritten each time.
pub struct Snapshots {
    dir: PathBuf,
    written: Vec<(f64, String, usize)>,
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

    /// Continues a series of which `written` (time s, file, particles) exist already.
    pub fn resume(dir: &Path, written: Vec<(f64, String, usize)>) -> Result<Self, OutputError> {
        let mut me = Self::create(dir)?;
        me.written = written;
        Ok(me)
    }

    /// The snapshots written: (time s, file, particles).
    pub fn written(&self) -> &[(f64, String, usize)] {
        &self.written
    }

    /// Path of the last snapshot written.
    pub fn last_path(&self) -> Option<PathBuf> {
        self.written.last().map(|w| self.dir.join(&w.1))
    }

    /// Writes one snapshot at time `t` (s) and step `step`, then rewrites the XDMF index.
    /// Row k of every dataset is particle `order[k]` (particle k without an order).
    pub fn write<const D: usize>(
        &mut self,
        ps: &ParticleSet<D>,
        order: Option<&[u32]>,
        t: f64,
        step: u64,
    ) -> Result<(), OutputError> {
        let name = format!("snap_{:05}.h5", self.written.len());
        let path = self.dir.join(&name);
        #[cfg(feature = "hdf5")]
        super::snapshot_h5::write_snapshot(&path, ps, order, t, step)?;
        #[cfg(not(feature = "hdf5"))]
        let _ = (order, step, &path);
        self.written.push((t, name, ps.len()));
        self.write_xdmf()
    }

    fn write_xdmf(&self) -> Result<(), OutputError> {
        let path = self.dir.join("snapshots.xmf");
        let mut s = String::from(
            "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n<Domain>\n\
             <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n",
        );
        for (t, file, n) in &self.written {
            let item = |name: &str, dims: &str, ty: &str, prec: u8| {
                format!(
                    "<DataItem Dimensions=\"{dims}\" NumberType=\"{ty}\" Precision=\"{prec}\" \
                     Format=\"HDF\">{file}:/{name}</DataItem>"
                )
            };
            s += &format!(
                "<Grid Name=\"t{t:.6}\" GridType=\"Uniform\">\n<Time Value=\"{t}\"/>\n\
                 <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{n}\"/>\n\
                 <Geometry GeometryType=\"XYZ\">{}</Geometry>\n",
                item("position", &format!("{n} 3"), "Float", 8)
            );
            for (name, kind, dims, ty, prec) in [
                ("velocity", "Vector", format!("{n} 3"), "Float", 8),
                ("pressure", "Scalar", n.to_string(), "Float", 8),
                ("density", "Scalar", n.to_string(), "Float", 8),
                ("kind", "Scalar", n.to_string(), "UChar", 1),
                ("id", "Scalar", n.to_string(), "UInt", 4),
            ] {
                s += &format!(
                    "<Attribute Name=\"{name}\" AttributeType=\"{kind}\" Center=\"Node\">{}</Attribute>\n",
                    item(name, &dims, ty, prec)
                );
            }
            s += "</Grid>\n";
        }
        s += "</Grid>\n</Domain>\n</Xdmf>\n";
        std::fs::write(&path, s).map_err(io(&path))
    }
}
