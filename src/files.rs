//! Writing files safely: whole files are replaced by rename from a temporary in the same directory
//! (a crash mid-write leaves the previous complete file, never half of a new one), appended and
//! lock files are opened without following a link, and an I/O error names the path and the fix.

use std::fs;
use std::io;
use std::path::Path;

/// Writes `bytes` to `path` through a temporary file in the same directory and a rename, which
/// is atomic on one file system: readers and a later crash see the old file or the new one.
/// The temporary is created afresh (`O_EXCL`) under an unpredictable name, so a link planted
/// where it would be is never written through, and a link planted at `path` itself is refused.
/// A failed write removes its temporary. No fsync: the guard is against a crashed batch, not a
/// power cut, and a sync per file would dominate small batches.
pub(crate) fn write_replacing(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    use std::io::Write as _;
    refuse_link(path)?;
    let dir = match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent,
        _ => Path::new("."),
    };
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let prefix = format!(".{name}.tmp-");
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix);
    // As `fs::write` would create it: readable by others unless the umask says otherwise.
    #[cfg(unix)]
    builder.permissions(std::os::unix::fs::PermissionsExt::from_mode(0o666));
    let mut tmp = builder.tempfile_in(dir).map_err(|e| io_failure("create a temporary file for", path, e))?;
    tmp.write_all(bytes).map_err(|e| io_failure("write", tmp.path(), e))?;
    tmp.persist(path).map_err(|e| io_failure("replace", path, e.error))?;
    Ok(())
}

/// An error when `path` is a symbolic link: cutsim writes only files it creates or regular files,
/// never through a link someone planted in an output folder.
pub(crate) fn refuse_link(path: &Path) -> anyhow::Result<()> {
    match fs::symlink_metadata(path) {
        Ok(metadata) if metadata.file_type().is_symlink() => Err(planted_link(path)),
        _ => Ok(()),
    }
}

fn planted_link(path: &Path) -> anyhow::Error {
    let target = fs::read_link(path).map(|t| format!(" (to {})", t.display())).unwrap_or_default();
    anyhow::anyhow!(
        "refusing to write {}: it is a symbolic link{target}, and cutsim never writes through a link in its output folders; remove the link or give another folder",
        path.display()
    )
}

/// Opens `path` for writing with `options`, without following a link there and without blocking
/// on a FIFO, and only if it is (or becomes) a regular file with no other hard link: a link
/// planted in an output folder is refused, naming the path, and its target is not touched.
pub(crate) fn open_output(options: &mut fs::OpenOptions, path: &Path) -> anyhow::Result<fs::File> {
    #[cfg(unix)]
    std::os::unix::fs::OpenOptionsExt::custom_flags(options, libc::O_NOFOLLOW | libc::O_NONBLOCK);
    let file = options.open(path).map_err(|e| {
        #[cfg(unix)]
        if e.raw_os_error() == Some(libc::ELOOP) {
            return planted_link(path);
        }
        io_failure("create", path, e)
    })?;
    let metadata = file.metadata().map_err(|e| io_failure("create", path, e))?;
    #[cfg(unix)]
    let shared = std::os::unix::fs::MetadataExt::nlink(&metadata) > 1;
    #[cfg(not(unix))]
    let shared = false;
    if !metadata.is_file() || shared {
        anyhow::bail!(
            "refusing to write {}: it is {}, not a file of its own; remove it or give another folder",
            path.display(),
            if shared { "a hard link to another file" } else { "not a regular file" }
        );
    }
    Ok(file)
}

/// An I/O error as a message that names the path and says what to do about it:
/// `cannot write results/metrics.csv: no space left on the device; free some space or give
/// another --out`.
pub(crate) fn io_failure(action: &str, path: &Path, error: io::Error) -> anyhow::Error {
    let fix = match error.kind() {
        io::ErrorKind::StorageFull | io::ErrorKind::QuotaExceeded => {
            "; free some space or give another --out"
        }
        io::ErrorKind::PermissionDenied | io::ErrorKind::ReadOnlyFilesystem => {
            "; give a folder you can write to with --out"
        }
        _ => "",
    };
    anyhow::anyhow!("cannot {action} {}: {error}{fix}", path.display())
}
