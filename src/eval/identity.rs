//! What an input is, byte for byte: its size and SHA-256, recorded in every row so that a run
//! says exactly which files it measured and `--resume` can tell an unchanged input from an edited
//! one. The file is streamed through the hash, never held whole.

use std::fs::File;
use std::io::{self, Read};
use std::path::Path;

use sha2::{Digest, Sha256};

/// An input file's size and content hash.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct InputIdentity {
    pub bytes: u64,
    /// Lowercase hex.
    pub sha256: String,
}

/// Reads `path` once and returns its size and SHA-256. Only regular files of at most `max_bytes`
/// are read: opening a FIFO would block until a writer comes, and a file over the input cap is
/// refused by the load without being read, so it is not read here either.
pub(crate) fn identify(path: &Path, max_bytes: u64) -> io::Result<InputIdentity> {
    let metadata = std::fs::metadata(path)?;
    if !metadata.is_file() || metadata.len() > max_bytes {
        return Err(io::Error::other("not a regular file within the input cap"));
    }
    let mut file = File::open(path)?;
    let mut hasher = Sha256::new();
    let mut buffer = vec![0u8; 1 << 16];
    let mut bytes = 0u64;
    loop {
        let n = match file.read(&mut buffer) {
            Ok(0) => break,
            Ok(n) => n,
            Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(e),
        };
        hasher.update(&buffer[..n]);
        bytes += n as u64;
    }
    let sha256 = hasher.finalize().iter().map(|b| format!("{b:02x}")).collect();
    Ok(InputIdentity { bytes, sha256 })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_hash_is_sha256() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("abc.obj");
        std::fs::write(&path, "abc").unwrap();
        let identity = identify(&path, u64::MAX).unwrap();
        assert_eq!(identity.bytes, 3);
        // FIPS 180-2, appendix B.1.
        assert_eq!(identity.sha256, "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
        assert!(identify(&dir.path().join("absent.obj"), u64::MAX).is_err());
        // Over the cap, or not a regular file (a directory here): no identity, nothing read.
        assert!(identify(&path, 2).is_err());
        assert!(identify(dir.path(), u64::MAX).is_err());
    }
}
