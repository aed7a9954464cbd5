//! One run's results folder while the run goes on, and the writing of a run's files into a
//! folder. Each finished row is appended to the journal
//! (`metrics.jsonl`, `metrics.csv`: constant cost per object, in finish order); the whole-run
//! files (`metrics.json` with `complete: false`, `report.md`, the plots) are rewritten at the
//! start, then at most every [`SNAPSHOT_INTERVAL`] (longer when a rewrite itself is slow, so that
//! rewriting stays a small share of the run however long it gets), and once at the end, when
//! every file, the journal included, is written whole in input order. So the final files do not
//! depend on `--jobs`, and a killed run leaves every finished row in the journal. With
//! `--resume` the journal starts with the earlier run's rows, and a row is reused from there; a
//! reader of the journal mid-run takes the last line of an object as its row.

use std::path::Path;
use std::time::{Duration, Instant};

use anyhow::Result;

mod journal;
mod lock;

use std::fs;

use journal::Journal;
pub(crate) use lock::FolderLock;

use crate::files::{io_failure, write_replacing};
use crate::record::{Row, RunRecord};
use crate::report::Format;

/// Shortest time between two rewrites of the whole-run files during a run.
pub(crate) const SNAPSHOT_INTERVAL: Duration = Duration::from_secs(5);
/// A rewrite waits at least this many times its own last duration, which bounds the time spent
/// rewriting to about 1/20 of the run.
const SNAPSHOT_SPACING_FACTOR: u32 = 20;

/// The results folder of a running batch, locked for this process.
pub(crate) struct RunOutput {
    lock: FolderLock,
    journal: Journal,
    next_snapshot: Instant,
    /// The journal starts with an earlier run's rows (`--resume`).
    carried: bool,
}

impl RunOutput {
    /// Starts the folder of `lock` afresh: a journal holding only `carried` (the rows an earlier
    /// run left for `--resume`, kept so that a resumed run that is killed again loses none of
    /// them), and the whole-run files of `run` (no rows yet, `complete: false`), so that the
    /// config is on disk before the first object.
    pub(crate) fn create(lock: FolderLock, run: &RunRecord, carried: &[Row]) -> Result<Self> {
        remove_stale_temporaries(lock.dir());
        let mut journal = Journal::create(lock.dir(), &run.config)?;
        for row in carried {
            journal.append(row)?;
        }
        let mut output = Self { lock, journal, next_snapshot: Instant::now(), carried: !carried.is_empty() };
        output.snapshot(run)?;
        Ok(output)
    }

    /// Appends a finished row to the journal; a row reused from the carried ones is there already.
    pub(crate) fn append(&mut self, row: &Row, reused: bool) -> Result<()> {
        if reused && self.carried {
            return Ok(());
        }
        self.journal.append(row)
    }

    /// Whether the whole-run files are due for a rewrite.
    pub(crate) fn snapshot_due(&self) -> bool {
        Instant::now() >= self.next_snapshot
    }

    /// Rewrites the whole-run files (not the journal) from `run`.
    pub(crate) fn snapshot(&mut self, run: &RunRecord) -> Result<()> {
        let started = Instant::now();
        let whole: Vec<Format> = Format::ALL.into_iter().filter(|f| !f.is_appended()).collect();
        write_formats(run, self.dir(), &whole)?;
        let spacing = (started.elapsed() * SNAPSHOT_SPACING_FACTOR).max(SNAPSHOT_INTERVAL);
        self.next_snapshot = Instant::now() + spacing;
        Ok(())
    }

    /// Writes every file whole from the final `run`, `metrics.json` last, and unlocks. The
    /// journal is rewritten only when its rows were appended out of input order: otherwise it
    /// already holds the final bytes.
    pub(crate) fn finish(self, run: &RunRecord, appended_in_order: bool) -> Result<()> {
        drop(self.journal);
        if appended_in_order && !self.carried {
            let whole: Vec<Format> = Format::ALL.into_iter().filter(|f| !f.is_appended()).collect();
            write_formats(run, self.lock.dir(), &whole)
        } else {
            write_all(run, self.lock.dir())
        }
    }

    /// The results folder.
    pub(crate) fn dir(&self) -> &Path {
        self.lock.dir()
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::read_journal;
    use crate::report::tests::sample_run;

    #[test]
    fn a_resumed_journal_keeps_the_carried_rows_and_appends_only_new_ones() {
        let dir = tempfile::tempdir().unwrap();
        let run = sample_run();
        let carried = &run.objects[..2];
        let lock = FolderLock::acquire(dir.path()).unwrap();
        let mut output = RunOutput::create(lock, &run.with_objects(Vec::new()), carried).unwrap();
        let journal = dir.path().join(Format::Jsonl.file_name());
        let rows = |path: &Path| -> Vec<Row> {
            let read = read_journal(path, &run.config).unwrap();
            assert!(read.iter().all(|r| r.verified));
            read.into_iter().map(|r| r.row).collect()
        };
        assert_eq!(rows(&journal), carried);
        output.append(&run.objects[0], true).unwrap();
        output.append(&run.objects[3], false).unwrap();
        let appended = rows(&journal);
        assert_eq!(appended.len(), 3);
        assert_eq!(appended[2], run.objects[3]);
        // Appended "in order", but after carried rows: the end still rewrites the journal whole.
        output.finish(&run, true).unwrap();
        assert_eq!(rows(&journal), run.objects);
    }
}
