//! A journal line's seal. Each line of `metrics.jsonl` ends with `"row_sha256"`: the SHA-256 of
//! the run's config and of the row's fields but its timings (`*_ms`), each as JSON with sorted
//! keys. So `--resume` can tell a row this cutsim wrote for this config from one that was edited
//! since, or carried over from a run with another config: such a row does not verify and is
//! evaluated again. Leaving the timings out keeps the seal, like every other non-timing value,
//! the same in every run of the same inputs. The seal detects changes, it does not authenticate:
//! whoever can edit the journal can also recompute it.

use serde_json::Value;
use sha2::{Digest, Sha256};

use super::Row;

/// The journal key of the seal, after every field of the row.
pub(crate) const SEAL_KEY: &str = "row_sha256";

/// Hex digits of a SHA-256.
const SEAL_HEX_LEN: usize = 64;

/// The journal line of `row` in a run with `config`: the row's compact JSON with the seal as its
/// last key, newline included.
pub(crate) fn sealed_line(row: &Row, config: &Value) -> serde_json::Result<Vec<u8>> {
    let body = serde_json::to_vec(row)?;
    let seal = seal(config, serde_json::to_value(row)?)?;
    // `body` is a JSON object, so it ends with `}`; the seal goes in front of it.
    let mut line = body[..body.len() - 1].to_vec();
    line.extend_from_slice(format!(",\"{SEAL_KEY}\":\"{seal}\"}}\n").as_bytes());
    Ok(line)
}

/// A journal line read back: the row, and whether its seal verifies for `config`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct JournalRow {
    pub row: Row,
    /// The seal is there and matches the line and the config.
    pub verified: bool,
}

/// Reads one journal line; `None` when it is not a row (a torn last line).
pub(crate) fn open_line(line: &str, config: &Value) -> Option<JournalRow> {
    let suffix_len = format!(",\"{SEAL_KEY}\":\"\"}}").len() + SEAL_HEX_LEN;
    let split = line.len().checked_sub(suffix_len).filter(|&at| line.is_char_boundary(at));
    if let Some(at) = split {
        let (head, suffix) = line.split_at(at);
        let prefix = format!(",\"{SEAL_KEY}\":\"");
        let written = suffix.strip_prefix(&prefix).and_then(|s| s.strip_suffix("\"}"));
        if let Some(written) = written {
            let body = format!("{head}}}");
            if let Ok(value) = serde_json::from_str::<Value>(&body) {
                if let Ok(row) = serde_json::from_value::<Row>(value.clone()) {
                    let verified = seal(config, value).is_ok_and(|s| s == written);
                    return Some(JournalRow { row, verified });
                }
            }
        }
    }
    // No seal where it belongs (a journal of an older cutsim, or an edited line).
    let row = serde_json::from_str::<Row>(line).ok()?;
    Some(JournalRow { row, verified: false })
}

fn seal(config: &Value, mut row: Value) -> serde_json::Result<String> {
    if let Some(fields) = row.as_object_mut() {
        fields.retain(|key, _| !key.ends_with("_ms"));
    }
    let mut hasher = Sha256::new();
    hasher.update(serde_json::to_vec(config)?);
    hasher.update(b"\n");
    hasher.update(serde_json::to_vec(&row)?);
    Ok(hasher.finalize().iter().map(|b| format!("{b:02x}")).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::tests::sample_run;

    fn line_of(row: &Row, config: &Value) -> String {
        String::from_utf8(sealed_line(row, config).unwrap()).unwrap().trim_end().to_string()
    }

    #[test]
    fn a_sealed_line_reads_back_verified_and_is_plain_json() {
        let run = sample_run();
        for row in &run.objects {
            let line = line_of(row, &run.config);
            let read = open_line(&line, &run.config).unwrap();
            assert_eq!(read, JournalRow { row: row.clone(), verified: true });
            // Any JSON reader sees the row's keys and the seal.
            let value: Value = serde_json::from_str(&line).unwrap();
            assert_eq!(value[SEAL_KEY].as_str().unwrap().len(), SEAL_HEX_LEN);
            assert_eq!(value["object"], row.object.as_str());
        }
    }

    #[test]
    fn an_edited_value_another_config_or_a_missing_seal_does_not_verify() {
        let run = sample_run();
        let row = &run.objects[1];
        let line = line_of(row, &run.config);
        let volume = serde_json::to_string(&row.volume).unwrap();
        let edited = line.replacen(&format!("\"volume\":{volume}"), "\"volume\":1.5", 1);
        assert_ne!(edited, line, "the sample row has a volume to edit");
        let read = open_line(&edited, &run.config).unwrap();
        assert_eq!(read.row.volume, Some(1.5));
        assert!(!read.verified);

        let other = serde_json::json!({"size": 0.2});
        assert!(!open_line(&line, &other).unwrap().verified);

        let unsealed = String::from_utf8(serde_json::to_vec(row).unwrap()).unwrap();
        assert_eq!(open_line(&unsealed, &run.config), Some(JournalRow { row: row.clone(), verified: false }));
    }

    #[test]
    fn the_seal_leaves_the_timings_out() {
        let run = sample_run();
        let mut row = run.objects[1].clone();
        let line = line_of(&row, &run.config);
        row.total_ms = Some(row.total_ms.unwrap_or(0.0) + 1.0);
        let slower = line_of(&row, &run.config);
        assert_ne!(line, slower);
        let seal_of = |l: &str| serde_json::from_str::<Value>(l).unwrap()[SEAL_KEY].clone();
        assert_eq!(seal_of(&line), seal_of(&slower));
    }

    #[test]
    fn a_torn_line_is_no_row() {
        let run = sample_run();
        let line = line_of(&run.objects[0], &run.config);
        for cut in [1, line.len() / 2, line.len() - 1] {
            assert_eq!(open_line(&line[..cut], &run.config), None, "cut at {cut}");
        }
    }
}
