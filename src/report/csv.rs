//! `metrics.csv`: one row per object, one column per `Row` field in declaration order, so the
//! header is the output contract itself. Cells are plain values a spreadsheet or pandas reads
//! without help: `None` is an empty cell, booleans `true`/`false`, lists joined with `; ` (a record
//! in a list as `key=value` pairs: `loop=0 reason=range:q3 targets=4`), and
//! floats in Rust's shortest round-trip form (`1e-12`, `0.1`, `0.0` for `-0.0`), never rounded.
//! Empty text (no error, no warnings) is [`EMPTY_TEXT`], not an empty cell: a column whose cells
//! are all empty reads as numbers full of NaN in pandas, and `error` is empty in every good run.
//! Text that starts with `=`, `+`, `-`, `@`, tab or carriage return (an object named `=cmd()`)
//! gets a leading `'`, so that a spreadsheet shows it instead of running it as a formula.

use serde_json::Value;

use super::Exporter;
use crate::record::{row_field_names, row_fields};
use crate::record::{Row, RunRecord};

pub(crate) struct CsvExporter;

/// The cell of a text field with no text. pandas' default NA strings do not include it.
pub(crate) const EMPTY_TEXT: &str = "-";

impl Exporter for CsvExporter {
    fn serialize(&self, run: &RunRecord) -> anyhow::Result<Vec<u8>> {
        let mut bytes = header_line()?;
        for row in &run.objects {
            bytes.extend(row_line(row)?);
        }
        Ok(bytes)
    }
}

/// The header line, newline included.
pub(crate) fn header_line() -> anyhow::Result<Vec<u8>> {
    let mut writer = ::csv::Writer::from_writer(Vec::new());
    writer.write_record(row_field_names())?;
    Ok(writer.into_inner()?)
}

/// One row's line, newline included, as the whole-run file has it: appending these to a header
/// gives the same bytes as [`CsvExporter`].
pub(crate) fn row_line(row: &Row) -> anyhow::Result<Vec<u8>> {
    let mut writer = ::csv::WriterBuilder::new().has_headers(false).from_writer(Vec::new());
    writer.write_record(row_fields(row).iter().map(|(_, value)| cell(value)))?;
    Ok(writer.into_inner()?)
}

/// One CSV cell for one field value.
fn cell(value: &Value) -> String {
    match value {
        Value::Null => String::new(),
        Value::Bool(b) => b.to_string(),
        Value::Number(n) => match n.as_f64() {
            // Integers print as integers; only genuine floats take the round-trip float form.
            Some(x) if n.is_f64() => crate::text::round_trip(x),
            _ => n.to_string(),
        },
        Value::String(s) if s.is_empty() => EMPTY_TEXT.to_string(),
        Value::String(s) => crate::text::csv_text(s).into_owned(),
        Value::Array(items) if items.is_empty() => EMPTY_TEXT.to_string(),
        Value::Array(items) => {
            crate::text::csv_text(&items.iter().map(cell).collect::<Vec<_>>().join("; ")).into_owned()
        }
        // A record in a list (`skipped_reasons`): `key=value` pairs.
        Value::Object(map) => {
            map.iter().map(|(key, value)| format!("{key}={}", cell(value))).collect::<Vec<_>>().join(" ")
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::tests::sample_run;

    fn exported() -> String {
        String::from_utf8(CsvExporter.serialize(&sample_run()).unwrap()).unwrap()
    }

    #[test]
    fn header_is_the_row_fields_in_order() {
        let text = exported();
        let header = text.lines().next().unwrap();
        assert!(header
            .starts_with("object,file,input_bytes,input_sha256,input_up,status,error,warnings,triangles,"));
        assert!(header.ends_with(",ik_ms,load_ms,total_ms,error_stage"));
    }

    #[test]
    fn floats_round_trip_and_missing_is_empty() {
        let run = sample_run();
        let text = exported();
        let mut reader = ::csv::Reader::from_reader(text.as_bytes());
        let headers = reader.headers().unwrap().clone();
        let col = |name: &str| headers.iter().position(|h| h == name).unwrap();
        let records: Vec<_> = reader.records().map(Result::unwrap).collect();
        assert_eq!(records.len(), run.objects.len());
        for (record, row) in records.iter().zip(&run.objects) {
            let re_v = &record[col("re_v_pct")];
            match row.re_v_pct {
                Some(x) => assert_eq!(re_v.parse::<f64>().unwrap().to_bits(), x.to_bits()),
                None => assert_eq!(re_v, ""),
            }
            let closed = &record[col("closed")];
            assert!(["true", "false", ""].contains(&closed));
        }
        // The tiny RE_V of the cube must survive as itself, not as 0.
        assert_eq!(&records[0][col("re_v_pct")], "1.2345678901234e-13");
        assert_eq!(&records[1][col("warnings")], "welded 24 duplicate vertices; filled 1 hole");
    }

    #[test]
    fn cells_format_each_kind() {
        assert_eq!(cell(&Value::Null), "");
        assert_eq!(cell(&serde_json::json!(12)), "12");
        assert_eq!(cell(&serde_json::json!(1.0)), "1.0");
        assert_eq!(cell(&serde_json::json!(1e-12)), "1e-12");
        assert_eq!(cell(&serde_json::json!(false)), "false");
        assert_eq!(cell(&serde_json::json!(-0.0)), "0.0");
        assert_eq!(cell(&serde_json::json!("")), EMPTY_TEXT);
        assert_eq!(cell(&serde_json::json!([])), EMPTY_TEXT);
    }
}
