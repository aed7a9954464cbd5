//! The rows of a run as they finish: `metrics.jsonl` and `metrics.csv` grow by one line each per
//! object, written straight to the files (no user-space buffer), so a killed run keeps every
//! finished row and the cost per object does not grow with the batch. The two files stay
//! consistent: when either write fails (a full disk), both are cut back to the rows they had, so
//! they always hold the same rows, each one whole.

use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::Result;
use serde_json::Value;

use crate::files::io_failure;
use crate::record::Row;
use crate::report::{csv, jsonl, Format};

/// The two appended files of one run.
pub(crate) struct Journal {
    files: [Appended; 2],
    /// The run's config, which every `metrics.jsonl` line's seal covers.
    config: Value,
}

struct Appended {
    path: PathBuf,
    file: File,
    /// Bytes of whole lines written so far.
    len: u64,
}

impl Appended {
    fn create(path: PathBuf) -> Result<Self> {
        let file = crate::files::open_output(OpenOptions::new().create(true).append(true), &path)?;
        file.set_len(0).map_err(|e| io_failure("create", &path, e))?;
        Ok(Self { path, file, len: 0 })
    }
}

impl Journal {
    /// Starts both files empty in `dir` (the CSV with its header) for a run with `config`.
    pub(crate) fn create(dir: &Path, config: &Value) -> Result<Self> {
        let files = [
            Appended::create(dir.join(Format::Jsonl.file_name()))?,
            Appended::create(dir.join(Format::Csv.file_name()))?,
        ];
        let mut journal = Self { files, config: config.clone() };
        journal.write(&[Vec::new(), csv::header_line()?])?;
        Ok(journal)
    }

    /// Appends `row` to both files, or to neither.
    pub(crate) fn append(&mut self, row: &Row) -> Result<()> {
        self.write(&[jsonl::row_line(row, &self.config)?, csv::row_line(row)?])
    }

    fn write(&mut self, lines: &[Vec<u8>; 2]) -> Result<()> {
        for (i, line) in lines.iter().enumerate() {
            if let Err(e) = self.files[i].file.write_all(line) {
                let failed = self.files[i].path.clone();
                for appended in &mut self.files {
                    // Shrinking needs no space; if even that fails the error below still stands.
                    let _ = appended.file.set_len(appended.len);
                }
                return Err(io_failure("write", &failed, e));
            }
        }
        for (appended, line) in self.files.iter_mut().zip(lines) {
            appended.len += line.len() as u64;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::tests::sample_run;

    #[test]
    fn appended_rows_are_the_whole_run_files() {
        let dir = tempfile::tempdir().unwrap();
        let run = sample_run();
        let mut journal = Journal::create(dir.path(), &run.config).unwrap();
        for row in &run.objects {
            journal.append(row).unwrap();
        }
        for format in [Format::Csv, Format::Jsonl] {
            let written = std::fs::read(dir.path().join(format.file_name())).unwrap();
            assert_eq!(written, format.exporter().serialize(&run).unwrap(), "{format:?}");
        }
    }
}
