//! The `runup` binary under `mpirun`, as the tests that run it on ranks start it.

use std::process::Command;

/// The `runup` binary of this build under `mpirun -np np` (as root, oversubscribed, one
/// rayon thread a rank).
pub fn mpirun(np: usize) -> Command {
    let mut c = Command::new("mpirun");
    c.args([
        "--allow-run-as-root",
        "--oversubscribe",
        "--bind-to",
        "none",
    ])
    .args(["-np", &np.to_string(), "-x", "RAYON_NUM_THREADS=1"])
    .arg(env!("CARGO_BIN_EXE_runup"));
    c
}
