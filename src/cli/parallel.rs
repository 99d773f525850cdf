//! The parallel side of the command line: MPI start-up under mpirun and `--ranks N`
//! (re-running this command under mpirun).

use crate::parallel::Ranks;
use crate::Error;
use std::ffi::OsString;
use std::process::ExitCode;

/// The world communicator when started by mpirun (any rank count), else `None`: a process
/// started directly makes no MPI call at all.
pub fn world() -> Result<Option<Ranks>, Error> {
    if crate::parallel::launched_ranks().is_none() {
        return Ok(None);
    }
    #[cfg(feature = "mpi")]
    {
        let c = crate::parallel::mpi_comm::MpiComm::init()?;
        Ok(Some(Ranks(std::rc::Rc::new(c))))
    }
    #[cfg(not(feature = "mpi"))]
    Err("started by mpirun, but this runup was built without MPI (cargo feature `mpi`)".into())
}

/// Re-runs this process's command line under `mpirun -np ranks` (without `--ranks`), one rayon
/// thread per rank per core share, and returns its exit code.
pub fn respawn(ranks: usize) -> Result<ExitCode, Error> {
    let exe = std::env::current_exe()?;
    let mut args: Vec<OsString> = Vec::new();
    let mut skip = false;
    for a in std::env::args_os().skip(1) {
        if skip {
            skip = false;
            continue;
        }
        let s = a.to_string_lossy();
        if s == "--ranks" {
            skip = true;
            continue;
        }
        if s.starts_with("--ranks=") {
            continue;
        }
        args.push(a);
    }
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let threads = std::env::var("RAYON_NUM_THREADS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or((cores / ranks).max(1));
    let mut cmd = std::process::Command::new("mpirun");
    cmd.args([
        "--allow-run-as-root",
        "--oversubscribe",
        "--bind-to",
        "none",
    ])
    .args(["-np", &ranks.to_string()])
    .args(["-x", &format!("RAYON_NUM_THREADS={threads}")])
    .arg(exe)
    .args(args);
    tracing::info!(?cmd, "re-running under mpirun");
    let status = cmd
        .status()
        .map_err(|e| format!("cannot start mpirun (openmpi-bin): {e}"))?;
    Ok(ExitCode::from(
        status.code().unwrap_or(1).clamp(0, 255) as u8
    ))
}

/// Reads the scene's terrain: on a rank other than 0 of a run that reads strips (`strips`),
/// all but the heights, which it reads once the blocks are split; on its rank 0, the
/// heights by bands as the census's passes need them; else whole. An error ends
/// every rank, since the others would wait for rank 0's census.
pub(super) fn load_terrain(
    s: &mut crate::scene::Scene,
    strips: bool,
    ranks: Option<&crate::parallel::Ranks>,
) -> Result<(), crate::io::error::InputError> {
    let rank = ranks.map_or(0, |r| r.0.rank());
    let loaded = match (strips, rank) {
        (true, 0) => crate::io::dem::load_scene_terrain_banded(s),
        (true, _) => crate::io::dem::load_scene_terrain_deferred(s),
        _ => crate::io::dem::load_scene_terrain(s),
    };
    if let (Err(e), Some(r)) = (&loaded, ranks.filter(|r| r.0.size() > 1)) {
        eprintln!("error (rank {} of {}): {e}", r.0.rank(), r.0.size());
        r.0.abort(1);
    }
    loaded
}

/// How a rank reads the heights by bands (`io::dem::read_bands`).
pub(super) fn strip_reader() -> crate::solve::StripReader {
    crate::solve::StripReader(std::sync::Arc::new(|s| {
        crate::io::dem::read_bands(s).map_err(|e| e.to_string())
    }))
}
