//! One writer per results folder: `eval` and `merge` hold an advisory lock on `DIR/.cutsim.lock`
//! for as long as they write there, and the file says who holds it (`pid 4242, since …`). A second
//! writer fails at once, naming the holder, instead of silently replacing the first one's rows.
//! The lock is the operating system's (`flock` on Unix, `LockFileEx` on Windows, through std's
//! `File::try_lock`), so it ends with the process however the process ends, and a stale file from
//! a killed run never blocks anyone. The file itself stays: deleting it would let two writers
//! lock two different files of the same name.

use std::fs::{self, File, OpenOptions, TryLockError};
use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};

use crate::files::io_failure;
use crate::record::now_utc;

/// The lock file's name inside the results folder.
pub(crate) const LOCK_FILE: &str = ".cutsim.lock";

/// The held lock on one results folder; released when dropped.
#[derive(Debug)]
pub(crate) struct FolderLock {
    _file: File,
    dir: PathBuf,
}

impl FolderLock {
    /// Creates `dir` if needed and locks it, or says who holds it.
    pub(crate) fn acquire(dir: &Path) -> Result<Self> {
        fs::create_dir_all(dir).map_err(|e| io_failure("create the results directory", dir, e))?;
        let path = dir.join(LOCK_FILE);
        let mut file = crate::files::open_output(
            OpenOptions::new().read(true).write(true).create(true).truncate(false),
            &path,
        )?;
        match file.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => {
                let holder = fs::read_to_string(&path).unwrap_or_default();
                let holder = if holder.trim().is_empty() { "pid unknown" } else { holder.trim() };
                bail!(
                    "{} is being written by another cutsim ({holder}); wait for it to finish or give \
                     another --out",
                    dir.display()
                );
            }
            Err(TryLockError::Error(e)) => {
                return Err(e).with_context(|| format!("cannot lock {}", path.display()));
            }
        }
        let holder = format!("pid {}, since {}\n", std::process::id(), now_utc());
        file.set_len(0)
            .and_then(|()| file.write_all(holder.as_bytes()))
            .map_err(|e| io_failure("write", &path, e))?;
        Ok(Self { _file: file, dir: dir.to_path_buf() })
    }

    /// The locked folder.
    pub(crate) fn dir(&self) -> &Path {
        &self.dir
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_lock_fails_naming_the_holder_and_the_first_release_frees_it() {
        let dir = tempfile::tempdir().unwrap();
        let first = FolderLock::acquire(dir.path()).unwrap();
        let message = FolderLock::acquire(dir.path()).unwrap_err().to_string();
        assert!(message.contains(&format!("pid {}", std::process::id())), "{message}");
        assert!(message.contains("another cutsim"), "{message}");
        drop(first);
        FolderLock::acquire(dir.path()).unwrap();
    }
}
