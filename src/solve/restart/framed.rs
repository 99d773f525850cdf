//! The frame of every checkpoint file: an 8-byte magic, the SHA-256 of the body (32 bytes),
//! the body (bincode, little-endian, f64 bits exact). A damaged file fails the checksum; a
//! file of another format fails its magic.

use super::identity::CheckpointError;
use bincode::Options;
use serde::{de::DeserializeOwned, Serialize};
use std::io::{Read, Write};
use std::path::Path;

fn sha256(b: &[u8]) -> [u8; 32] {
    use sha2::Digest;
    sha2::Sha256::digest(b).into()
}

/// Lowercase hex of a digest.
pub(super) fn hex(d: &[u8; 32]) -> String {
    d.iter().map(|b| format!("{b:02x}")).collect()
}

/// Writes `value` framed by `magic` to `path` through `path.tmp` (a kill during the write
/// keeps the file that was there); returns the body's digest. The body is encoded straight
/// into the file through a buffer, hashed on the way, and its digest written into the place
/// kept for it: no body-sized copy of the state (a checkpoint of a large share held the
/// encoded body beside the state it encodes).
pub(super) fn save<T: Serialize>(
    path: &Path,
    magic: &[u8; 8],
    value: &T,
) -> Result<[u8; 32], CheckpointError> {
    use sha2::Digest;
    use std::io::{Seek, SeekFrom};
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = std::path::PathBuf::from(tmp);
    let io = |source| CheckpointError::Io {
        path: tmp.clone(),
        source,
    };
    let f = std::fs::File::create(&tmp).map_err(io)?;
    let mut w = Hashing {
        out: std::io::BufWriter::with_capacity(1 << 20, f),
        sha: sha2::Sha256::new(),
    };
    w.out.write_all(magic).map_err(io)?;
    w.out.write_all(&[0; 32]).map_err(io)?;
    bincode::serialize_into(&mut w, value).map_err(|e| CheckpointError::Format {
        path: tmp.clone(),
        why: e.to_string(),
    })?;
    let sum: [u8; 32] = w.sha.finalize().into();
    let mut f = w.out.into_inner().map_err(|e| io(e.into_error()))?;
    f.seek(SeekFrom::Start(magic.len() as u64)).map_err(io)?;
    f.write_all(&sum).map_err(io)?;
    f.sync_all().map_err(io)?;
    std::fs::rename(&tmp, path).map_err(|source| CheckpointError::Io {
        path: path.into(),
        source,
    })?;
    Ok(sum)
}

/// A writer that hashes what goes through it.
struct Hashing<W: Write> {
    out: W,
    sha: sha2::Sha256,
}

impl<W: Write> Write for Hashing<W> {
    fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
        use sha2::Digest;
        let n = self.out.write(b)?;
        self.sha.update(&b[..n]);
        Ok(n)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.out.flush()
    }
}

/// Reads a file framed by `magic` (`what` names it in errors) and returns its value and its
/// body's digest.
pub(super) fn load<T: DeserializeOwned>(
    path: &Path,
    magic: &[u8; 8],
    what: &str,
) -> Result<(T, [u8; 32]), CheckpointError> {
    let fmt = |why: String| CheckpointError::Format {
        path: path.into(),
        why,
    };
    let mut buf = Vec::new();
    std::fs::File::open(path)
        .and_then(|mut f| f.read_to_end(&mut buf))
        .map_err(|source| CheckpointError::Io {
            path: path.into(),
            source,
        })?;
    if buf.len() >= 8 && buf.starts_with(&magic[..7]) && &buf[..8] != magic {
        return Err(fmt(
            "written by another version of runup (another format): start the run again".into(),
        ));
    }
    let head = magic.len() + 32;
    if buf.len() < head || &buf[..magic.len()] != magic {
        return Err(fmt(format!(
            "not a runup {what} (no {} header)",
            String::from_utf8_lossy(magic)
        )));
    }
    let sum = sha256(&buf[head..]);
    if sum.as_slice() != &buf[magic.len()..head] {
        return Err(fmt(
            "damaged: the SHA-256 of its body does not match the one it was written with".into(),
        ));
    }
    // A checksum-true body that still fails to decode is from another build of runup.
    let value = bincode::DefaultOptions::new()
        .with_fixint_encoding()
        .allow_trailing_bytes()
        .with_limit(buf.len() as u64)
        .deserialize(&buf[head..])
        .map_err(|e| fmt(format!("unreadable ({e})")))?;
    Ok((value, sum))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_flipped_byte_another_format_and_a_stranger_are_named() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("x.bin");
        let sum = save(&path, b"RUNUPTS2", &vec![1.5f64, -2.0]).unwrap();
        let (v, again): (Vec<f64>, _) = load(&path, b"RUNUPTS2", "test file").unwrap();
        assert_eq!((v, again), (vec![1.5, -2.0], sum));
        let why = |r: Result<(Vec<f64>, [u8; 32]), CheckpointError>| match r {
            Err(CheckpointError::Format { why, .. }) => why,
            other => panic!("{other:?}"),
        };
        assert!(why(load(&path, b"RUNUPTS3", "test file")).contains("another version"));
        assert!(why(load(&path, b"SOMEONE1", "test file")).contains("not a runup test file"));
        let mut b = std::fs::read(&path).unwrap();
        let n = b.len();
        b[n - 1] ^= 1;
        std::fs::write(&path, b).unwrap();
        assert!(why(load(&path, b"RUNUPTS2", "test file")).contains("damaged"));
    }
}
