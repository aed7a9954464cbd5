//! `metrics.jsonl`: one row per line, each the row's compact JSON object with the keys of
//! `metrics.json`'s rows. It is the run's journal: a line is appended and flushed as each object
//! finishes, so a killed run keeps every finished row, and `--resume` reads it back. Readers:
//! `pandas.read_json("metrics.jsonl", lines=True)`, `jq -s`.

use super::Exporter;
use crate::record::{Row, RunRecord};

pub(crate) struct JsonlExporter;

impl Exporter for JsonlExporter {
    fn serialize(&self, run: &RunRecord) -> anyhow::Result<Vec<u8>> {
        let mut bytes = Vec::new();
        for row in &run.objects {
            bytes.extend(row_line(row)?);
        }
        Ok(bytes)
    }
}

/// One row as a line, newline included.
pub(crate) fn row_line(row: &Row) -> anyhow::Result<Vec<u8>> {
    let mut bytes = serde_json::to_vec(row)?;
    bytes.push(b'\n');
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::tests::sample_run;

    #[test]
    fn every_line_is_a_row_that_reads_back_exactly() {
        let run = sample_run();
        let text = String::from_utf8(JsonlExporter.serialize(&run).unwrap()).unwrap();
        let rows: Vec<Row> = text.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
        assert_eq!(rows, run.objects);
    }
}
