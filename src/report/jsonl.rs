//! `metrics.jsonl`: one row per line, each the row's compact JSON object with the keys of
//! `metrics.json`'s rows and, last, the row's seal `row_sha256` (see `record::seal`). It is the run's journal: a line is appended and flushed as each object
//! finishes, so a killed run keeps every finished row, and `--resume` reads it back. Readers:
//! `pandas.read_json("metrics.jsonl", lines=True)`, `jq -s`.

use serde_json::Value;

use super::Exporter;
use crate::record::{sealed_line, Row, RunRecord};

pub(crate) struct JsonlExporter;

impl Exporter for JsonlExporter {
    fn serialize(&self, run: &RunRecord) -> anyhow::Result<Vec<u8>> {
        let mut bytes = Vec::new();
        for row in &run.objects {
            bytes.extend(row_line(row, &run.config)?);
        }
        Ok(bytes)
    }
}

/// One row of a run with `config` as a sealed line, newline included.
pub(crate) fn row_line(row: &Row, config: &Value) -> anyhow::Result<Vec<u8>> {
    Ok(sealed_line(row, config)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::SEAL_KEY;
    use crate::report::tests::sample_run;

    #[test]
    fn every_line_is_a_row_that_reads_back_exactly() {
        let run = sample_run();
        let text = String::from_utf8(JsonlExporter.serialize(&run).unwrap()).unwrap();
        let rows: Vec<Row> = text.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
        assert_eq!(rows, run.objects);
        for line in text.lines() {
            let value: Value = serde_json::from_str(line).unwrap();
            assert!(value[SEAL_KEY].is_string(), "{line}");
        }
    }
}
