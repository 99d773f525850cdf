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

/// Reads the scene's terrain: on the ranks of a run that reads bands (`bands`), the
/// heights by bands as the passes need them (rank 0 scans them once, or reads them whole
/// to fill nodata, and tells the others: [`share_bands`]); else whole. An error ends
/// every rank, since the others would wait for rank 0's census.
pub(super) fn load_terrain(
    s: &mut crate::scene::Scene,
    bands: bool,
    ranks: Option<&crate::parallel::Ranks>,
) -> Result<(), crate::io::error::InputError> {
    let rank = ranks.map_or(0, |r| r.0.rank());
    let loaded = match (bands, rank) {
        (true, 0) => crate::io::dem::load_scene_terrain_banded(s),
        (true, _) => crate::io::dem::load_scene_terrain_deferred(s),
        _ => crate::io::dem::load_scene_terrain(s),
    };
    let ranks = ranks.filter(|r| r.0.size() > 1);
    let loaded = match (loaded, ranks) {
        (Ok(()), Some(r)) if bands => share_bands(s, &*r.0),
        (l, _) => l,
    };
    if let (Err(e), Some(r)) = (&loaded, ranks) {
        eprintln!("error (rank {} of {}): {e}", r.0.rank(), r.0.size());
        r.0.abort(1);
    }
    loaded
}

/// Rank 0's facts of the heights (their range, digest and grid; the heights a nodata fill
/// gave; the raised blocks, as runs of cells) to every rank, which then reads them by
/// bands: a rank holds one band, and every rank has the run's identity before the split (a
/// resume checks it). Rank 0 holds the window whole only where the whole read's message is
/// due (its load then fails). Collective.
fn share_bands(
    s: &mut crate::scene::Scene,
    comm: &dyn crate::parallel::Comm,
) -> Result<(), crate::io::error::InputError> {
    type Raised = Option<crate::terrain::RaisedBlocks>;
    type Facts = (
        crate::scene::WindowFacts,
        crate::terrain::FilledCells,
        Raised,
    );
    let mut buf = Vec::new();
    if comm.rank() == 0 {
        let facts: Option<Facts> = s.terrain.as_ref().and_then(|t| {
            Some((
                t.window_facts()?,
                t.filled.clone(),
                t.raised.as_deref().cloned(),
            ))
        });
        buf = bincode::serialize(&facts).unwrap_or_default();
    }
    comm.broadcast(&mut buf);
    let facts: Option<Facts> =
        bincode::deserialize(&buf).map_err(|e| crate::io::error::InputError::Unreadable {
            what: "DEM",
            path: "<rank 0>".into(),
            message: format!("the heights' facts from rank 0: {e}"),
        })?;
    let Some((w, filled, raised)) = facts else {
        return Ok(());
    };
    if let Some(t) = s.terrain.as_mut() {
        let read = crate::scene::FieldRead::Bands(w);
        (t.field, t.read, t.filled, t.bands) = (None, read, filled, None);
        t.raised = raised.map(std::sync::Arc::new);
    }
    let bands = crate::io::dem::read_bands(s)?;
    if let Some(t) = s.terrain.as_mut() {
        t.bands = Some(bands);
    }
    Ok(())
}

/// How a rank reads the heights by bands (`io::dem::read_bands`).
pub(super) fn bands_reader() -> crate::solve::BandReader {
    crate::solve::BandReader(std::sync::Arc::new(|s| {
        crate::io::dem::read_bands(s).map_err(|e| e.to_string())
    }))
}

/// The census of `s` ([`crate::solve::build::Census::shared`], with the particles' digest if
/// `digest`), the same on every rank:
/// its counts (fluid, wall, dummy) and total with the inflow buffer, and the census kept
/// for the run. Collective.
pub(super) fn census<const D: usize>(
    s: &crate::scene::Scene,
    digest: bool,
    comm: &dyn crate::parallel::Comm,
) -> Result<(([usize; 3], usize), crate::solve::Prepared), Error> {
    let c = crate::solve::build::Census::<D>::shared(s, digest, comm)?;
    let n = c.0.with_buffer(s);
    Ok((n, crate::solve::Prepared(std::sync::Arc::new(c))))
}
