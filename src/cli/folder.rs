//! A run folder belongs to one run: the files a run writes there, the lock a run holds for
//! its life, the removal `--overwrite` makes of an earlier run's files, and the refusal of a
//! folder where an output would replace one of the scene's own inputs.

use super::Error;
use crate::scene::Scene;
use crate::solve::checkpoint::FILE;
use std::path::{Path, PathBuf};

/// Files a run writes into its folder (and nothing else there is touched).
const RUN_FILES: [&str; 8] = [
    "run.json",
    "solve.json",
    "probes.csv",
    "gauges.csv",
    "hazard.h5",
    "runup_line.csv",
    "snapshots.xmf",
    FILE,
];

/// The lock file of a run in progress: pid and start time (s since the Unix epoch).
const LOCK: &str = "run.lock";

/// The run's own files: those named, the snapshots and their parts, the checkpoint's parts,
/// the ranks' hazard tiles and the temporaries of either.
fn is_run_file(name: &str) -> bool {
    let name = name.strip_suffix(".tmp").unwrap_or(name);
    RUN_FILES.contains(&name)
        || (name.starts_with("snap_") && name.ends_with(".h5"))
        || (name.starts_with("checkpoint.") && name.ends_with(".bin"))
        || (name.starts_with("hazard.p") && name.ends_with(".h5"))
}

/// A new run writes into a folder without another run's files, or, with `--overwrite`, removes
/// them first (so no stale hazard.h5 or snapshot outlives the run that replaces it).
pub(super) fn fresh_folder(out: &Path, overwrite: bool) -> Result<(), Error> {
    let Ok(entries) = std::fs::read_dir(out) else {
        return Ok(());
    };
    let old: Vec<PathBuf> = entries
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_str().is_some_and(is_run_file))
        .map(|e| e.path())
        .collect();
    if old.is_empty() {
        return Ok(());
    }
    if !overwrite {
        return Err(format!(
            "-o {}: the folder holds another run's files ({} of them, e.g. {}); pass \
             --overwrite to replace that run, --resume {} to continue it, or choose another folder",
            out.display(),
            old.len(),
            old[0].display(),
            out.display()
        )
        .into());
    }
    for p in &old {
        std::fs::remove_file(p).map_err(|e| format!("cannot remove {}: {e}", p.display()))?;
    }
    tracing::info!(folder = %out.display(), files = old.len(), "removed the earlier run's files");
    Ok(())
}

/// Refuses an output folder where a file the run writes would replace one of the scene's own
/// inputs (its file, its gauges, series, raster or footprints): `-o` the scene's folder with a
/// gauges.csv in it would overwrite the input with the output.
pub(super) fn own_inputs(out: &Path, s: &Scene, scene_file: &Path) -> Result<(), Error> {
    let mut inputs: Vec<PathBuf> = vec![scene_file.to_path_buf()];
    inputs.extend(s.hazard.gauges.clone());
    if let Some(f) = &s.inflow {
        inputs.extend(f.series.clone());
        inputs.extend(f.stations.iter().map(|st| st.series.clone()));
    }
    if let Some(t) = &s.terrain {
        inputs.push(t.raster.clone());
        inputs.extend(t.buildings.as_ref().map(|b| b.path.clone()));
    }
    if let Some(w) = &s.wavemaker {
        inputs.extend(w.series.clone());
    }
    let inputs: Vec<PathBuf> = inputs
        .iter()
        .filter_map(|p| p.canonicalize().ok())
        .collect();
    let Ok(entries) = std::fs::read_dir(out) else {
        return Ok(());
    };
    for e in entries.filter_map(|e| e.ok()) {
        let name = e.file_name();
        let Some(n) = name.to_str().filter(|n| is_run_file(n)) else {
            continue;
        };
        if e.path().canonicalize().is_ok_and(|p| inputs.contains(&p)) {
            return Err(format!(
                "-o {}: {n} there is an input of the scene, and the run would write its own \
                 {n} over it; expected an output folder apart from the scene's inputs",
                out.display()
            )
            .into());
        }
    }
    Ok(())
}

/// The lock of a run folder, held for the run's life and removed when dropped.
pub(super) struct RunLock(PathBuf);

impl RunLock {
    /// Takes the lock of `out` (creating the folder). Refused while another live process holds
    /// it, naming that process; a lock left by a process that is gone is taken over.
    pub(super) fn take(out: &Path) -> Result<Self, Error> {
        std::fs::create_dir_all(out)
            .map_err(|e| format!("cannot create {}: {e}", out.display()))?;
        let path = out.join(LOCK);
        let now = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_secs());
        let me = format!("{} {now}\n", std::process::id());
        for _ in 0..2 {
            match std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&path)
            {
                Ok(mut f) => {
                    use std::io::Write;
                    f.write_all(me.as_bytes())
                        .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
                    return Ok(Self(path));
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let held = std::fs::read_to_string(&path).unwrap_or_default();
                    let mut it = held.split_whitespace();
                    let pid = it.next().and_then(|p| p.parse::<u32>().ok());
                    let since = it.next().unwrap_or("?");
                    // Alive, and a runup (a pid a killed run left may be reused by another
                    // program).
                    let alive = |p: &u32| {
                        std::fs::read(format!("/proc/{p}/cmdline"))
                            .is_ok_and(|c| String::from_utf8_lossy(&c).contains("runup"))
                    };
                    if let Some(pid) = pid.filter(alive) {
                        return Err(format!(
                            "-o {}: another run is writing this folder (pid {pid}, started at \
                             {since} s since the epoch; {}); wait for it, stop it, or choose \
                             another folder",
                            out.display(),
                            path.display()
                        )
                        .into());
                    }
                    // The holder is gone (killed): the lock is stale.
                    tracing::warn!(lock = %path.display(), "taking over a stale run lock");
                    let _ = std::fs::remove_file(&path);
                }
                Err(e) => return Err(format!("cannot create {}: {e}", path.display()).into()),
            }
        }
        Err(format!("cannot take the lock {}", path.display()).into())
    }
}

impl Drop for RunLock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

/// Largest share of the free disk a run's records may be expected to take.
const DISK_SHARE: f64 = 0.5;

/// The bytes a new run of `s` with `particles` particles is expected to write: probes.csv
/// and gauges.csv (24 B a value, a row per probe interval), the snapshots (positions,
/// velocities, pressure, density, kind, id per particle) and the checkpoint and its temporary
/// (100 B per particle each).
pub(super) fn expected_bytes(s: &Scene, particles: usize) -> f64 {
    let rows = s.end_time / s.probe_interval() + 1.0;
    let columns = (s.probe.len() + 8) as f64 + (1 + 5 * s.gauge.len()) as f64;
    let csv = rows * columns * 24.0;
    let snapshot = particles as f64 * (2.0 * s.dim as f64 * 8.0 + 21.0);
    let snapshots = if s.output_interval > 0.0 {
        (s.end_time / s.output_interval + 1.0) * snapshot
    } else {
        snapshot
    };
    csv + snapshots + 2.0 * 100.0 * particles as f64
}

/// Refuses a run whose expected records exceed [`DISK_SHARE`] of the free disk under `out`,
/// with the figures, before it starts.
pub(super) fn output_fits(out: &Path, s: &Scene, particles: usize) -> Result<(), Error> {
    let need = expected_bytes(s, particles);
    let Some(free) = crate::io::free_bytes(out) else {
        return Ok(());
    };
    if need > DISK_SHARE * free {
        return Err(format!(
            "-o {}: the run would write about {:.3e} bytes (probes and gauges every {} s to \
             {} s, snapshots every {} s, checkpoints) where {:.3e} bytes are free; expected at \
             most {:.0} % of the free disk (a longer probe_interval or output_interval, a \
             shorter end_time, or another disk)",
            out.display(),
            need,
            s.probe_interval(),
            s.end_time,
            s.output_interval,
            free,
            100.0 * DISK_SHARE
        )
        .into());
    }
    Ok(())
}

/// Writes a record file whole or not at all: into a temporary beside it, then renamed over
/// it (a kill or a full disk during the write leaves the previous file).
pub(super) fn write_safely(path: &Path, text: &str) -> Result<(), Error> {
    let tmp = path.with_extension("json.tmp");
    std::fs::write(&tmp, text)
        .and_then(|_| std::fs::rename(&tmp, path))
        .map_err(|e| {
            let _ = std::fs::remove_file(&tmp);
            format!("cannot write {}: {e}", path.display()).into()
        })
}
