//! Output formats for one run: every exporter turns a whole [`RunRecord`] into bytes and knows
//! nothing of files. A run's folder ([`RunOutput`]) grows `metrics.jsonl` and `metrics.csv` by a
//! line per finished object ([`journal`]) and rewrites the whole-run files (`metrics.json`,
//! `report.md`, the plots) only now and then and at the end, so a batch costs the same per object
//! whatever its length. Whole files are replaced by rename from a temporary in the same
//! directory: a crash mid-write leaves the previous complete file, never half of a new one.
//! A new format is one file here plus one arm in [`Format`].

pub(crate) mod csv;
pub(crate) mod html;
mod journal;
pub(crate) mod json;
pub(crate) mod jsonl;
mod lock;
pub(crate) mod markdown;
mod objects;
mod output;
pub(crate) mod plot;
mod scene;
pub(crate) mod stem;
pub(crate) mod thesis;

use std::fs;
use std::io;
use std::path::Path;

use crate::record::RunRecord;

pub(crate) use lock::FolderLock;
pub(crate) use objects::{export_cut, export_robot};
pub(crate) use output::RunOutput;
pub(crate) use scene::{export_scene, ObjectScene, SceneMotion};

/// Turns a run into the bytes of one output file.
pub(crate) trait Exporter {
    fn serialize(&self, run: &RunRecord) -> anyhow::Result<Vec<u8>>;
}

/// The formats cutsim writes, each with its fixed file name under the results directory.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Format {
    Csv,
    Jsonl,
    Json,
    Markdown,
    Svg,
}

impl Format {
    /// All formats, in the order [`write_all`] writes them: `metrics.json` last, so that a
    /// `complete: true` there means every other file is complete too.
    pub(crate) const ALL: [Format; 5] =
        [Format::Csv, Format::Jsonl, Format::Markdown, Format::Svg, Format::Json];

    /// The formats appended row by row during a run; the others are written whole.
    pub(crate) fn is_appended(self) -> bool {
        matches!(self, Format::Csv | Format::Jsonl)
    }

    /// The file name inside the results directory (docs/design.md, "Outputs").
    pub(crate) fn file_name(self) -> &'static str {
        match self {
            Format::Csv => "metrics.csv",
            Format::Jsonl => "metrics.jsonl",
            Format::Json => "metrics.json",
            Format::Markdown => "report.md",
            Format::Svg => "plane_time.svg",
        }
    }

    pub(crate) fn exporter(self) -> Box<dyn Exporter> {
        match self {
            Format::Csv => Box::new(csv::CsvExporter),
            Format::Jsonl => Box::new(jsonl::JsonlExporter),
            Format::Json => Box::new(json::JsonExporter),
            Format::Markdown => Box::new(markdown::MarkdownExporter),
            Format::Svg => Box::new(plot::PlaneTimePlot),
        }
    }
}

/// Writes every format into `out_dir` (created if missing), each replaced whole.
pub(crate) fn write_all(run: &RunRecord, out_dir: &Path) -> anyhow::Result<()> {
    write_formats(run, out_dir, &Format::ALL)
}

/// Writes `formats` of `run` into `out_dir` (created if missing), each replaced whole, in order.
pub(crate) fn write_formats(run: &RunRecord, out_dir: &Path, formats: &[Format]) -> anyhow::Result<()> {
    fs::create_dir_all(out_dir).map_err(|e| io_failure("create the results directory", out_dir, e))?;
    for format in formats {
        let path = out_dir.join(format.file_name());
        let bytes = format
            .exporter()
            .serialize(run)
            .map_err(|e| e.context(format!("cannot format {}", path.display())))?;
        write_replacing(&path, &bytes)?;
    }
    Ok(())
}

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

/// Removes the temporaries of killed writers (`.metrics.json.tmp-PID`) from `dir`; call it only
/// while holding the folder's [`FolderLock`], when no other writer can own one.
pub(crate) fn remove_stale_temporaries(dir: &Path) {
    let Ok(entries) = fs::read_dir(dir) else { return };
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        let is_ours = Format::ALL.iter().any(|f| name.starts_with(&format!(".{}.tmp-", f.file_name())));
        if is_ours {
            let _ = fs::remove_file(entry.path());
        }
    }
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

#[cfg(test)]
pub(crate) mod tests;
