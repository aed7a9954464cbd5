//! `metrics.json`: the whole [`RunRecord`] pretty-printed, `{ "tool", "version", "config",
//! "objects": [row, …] }`, with `None` as `null`. serde_json writes floats in their shortest
//! round-trip form, so the file carries every digit the run computed.

use super::Exporter;
use crate::record::RunRecord;

pub(crate) struct JsonExporter;

impl Exporter for JsonExporter {
    fn serialize(&self, run: &RunRecord) -> anyhow::Result<Vec<u8>> {
        let mut bytes = serde_json::to_vec_pretty(run)?;
        bytes.push(b'\n');
        Ok(bytes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::tests::sample_run;

    #[test]
    fn round_trips_exactly() {
        let run = sample_run();
        let bytes = JsonExporter.serialize(&run).unwrap();
        let back: RunRecord = serde_json::from_slice(&bytes).unwrap();
        // Needs serde_json's `float_roundtrip` feature: its default parser may miss by one ULP.
        assert_eq!(back, run, "enable serde_json's float_roundtrip feature");
    }

    #[test]
    fn has_the_contract_keys() {
        let bytes = JsonExporter.serialize(&sample_run()).unwrap();
        let value: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
        for key in ["tool", "version", "config", "objects"] {
            assert!(value.get(key).is_some(), "missing {key}");
        }
        let first = &value["objects"][0];
        for name in crate::record::row_field_names() {
            assert!(first.get(name).is_some(), "row misses {name}");
        }
        assert!(first["collisions"].is_u64());
    }
}
