//! Readers and writers of the pipeline's files: DEMs and footprints through GDAL/OGR
//! (feature `gdal`), particles.h5 through HDF5 (feature `hdf5`). The numerics never see them.

pub mod chart;
#[cfg(feature = "gdal")]
pub mod dem;
pub mod error;
#[cfg(feature = "gdal")]
pub mod footprints;
#[cfg(feature = "gdal")]
pub mod gauges;
#[cfg(feature = "gdal")]
pub mod geotiff;
pub mod hazard_h5;
pub mod mesh;
#[cfg(feature = "hdf5")]
pub mod particles_h5;
#[cfg(feature = "hdf5")]
pub mod partition_h5;
#[cfg(feature = "hdf5")]
mod snapshot_h5;
pub mod snapshots;

/// SHA-256 of a file as lowercase hex (recorded for every source file of an output).
pub fn sha256_file(path: &std::path::Path) -> std::io::Result<String> {
    use sha2::{Digest, Sha256};
    use std::io::Read;
    let mut f = std::fs::File::open(path)?;
    let mut h = Sha256::new();
    let mut buf = vec![0u8; 1 << 16];
    loop {
        let n = f.read(&mut buf)?;
        if n == 0 {
            break;
        }
        h.update(&buf[..n]);
    }
    Ok(h.finalize().iter().map(|b| format!("{b:02x}")).collect())
}

/// Bytes free to an unprivileged writer on the file system holding `path` (its nearest
/// existing ancestor), or None where the system does not say.
pub fn free_bytes(path: &std::path::Path) -> Option<f64> {
    let mut p = path;
    while !p.exists() {
        p = p.parent()?;
    }
    let c = std::ffi::CString::new(p.as_os_str().as_encoded_bytes()).ok()?;
    // SAFETY: statvfs is plain old data, for which all-zero bytes are a valid value.
    let mut st: libc::statvfs = unsafe { std::mem::zeroed() };
    // SAFETY: `c` is a NUL-terminated path and `st` a statvfs the call fills.
    let rc = unsafe { libc::statvfs(c.as_ptr(), &mut st) };
    (rc == 0).then_some(st.f_bavail as f64 * st.f_frsize as f64)
}

/// A field in kiB of a Linux `/proc` file (`VmHWM:` of /proc/self/status, `MemAvailable:` of
/// /proc/meminfo), in bytes; `None` where the file or the field is missing.
pub fn proc_kib(file: &str, field: &str) -> Option<f64> {
    std::fs::read_to_string(file).ok().and_then(|s| {
        s.lines()
            .find(|l| l.starts_with(field))
            .and_then(|l| l.split_whitespace().nth(1)?.parse::<f64>().ok())
            .map(|kib| kib * 1024.0)
    })
}
