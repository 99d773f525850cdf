//! probes.csv: one line per probe sample, flushed as it is written.

use crate::io::snapshots::{io, OutputError};
use crate::scene::ProbeSpec;
use crate::solve::sample::Sample;
use std::io::Write;
use std::path::{Path, PathBuf};

/// probes.csv: `t,<probe names…>,volume,mean_interior_density,kinetic_energy,u_max`.
pub struct ProbeCsv {
    path: PathBuf,
    file: std::io::BufWriter<std::fs::File>,
}

impl ProbeCsv {
    /// Creates the file and writes the header.
    pub fn create(path: &Path, probes: &[ProbeSpec]) -> Result<Self, OutputError> {
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).map_err(io(dir))?;
        }
        let f = std::fs::File::create(path).map_err(io(path))?;
        let mut me = Self {
            path: path.into(),
            file: std::io::BufWriter::new(f),
        };
        let names: Vec<&str> = probes.iter().map(|p| p.name()).collect();
        let header = format!(
            "t,{}{}volume,mean_interior_density,kinetic_energy,u_max,fluid_kg,outflow_kg,inflow_kg\n",
            names.join(","),
            if names.is_empty() { "" } else { "," }
        );
        me.file.write_all(header.as_bytes()).map_err(io(path))?;
        Ok(me)
    }

    /// Appends one sample and flushes, so a killed run keeps its series.
    pub fn write(&mut self, s: &Sample) -> Result<(), OutputError> {
        let mut line = format!("{:e}", s.t);
        for v in &s.probes {
            line += &format!(",{v:e}");
        }
        line += &format!(
            ",{:e},{:e},{:e},{:e},{:e},{:e},{:e}\n",
            s.volume.volume,
            s.volume.mean_interior_density,
            s.volume.kinetic_energy,
            s.u_max,
            s.mass.in_domain,
            s.mass.outflow,
            s.mass.inflow
        );
        self.file
            .write_all(line.as_bytes())
            .map_err(io(&self.path))?;
        self.file.flush().map_err(io(&self.path))
    }
}
