//! Joining the shards of one batch (`eval --shard I/N` on many machines) into the record a single
//! run over all inputs writes: the rows in their batch order, from each shard's `positions`.
//! Refused: a shard that did not finish, shards of different batches (count, number of inputs),
//! different configs or cutsim versions (their rows would not be comparable), the same shard or
//! object twice, and missing shards unless they are allowed (the result is then incomplete).

use std::path::PathBuf;

use rustc_hash::FxHashMap;

use super::{Row, RunRecord};

/// Why shards cannot be merged; every message names the folders involved and the fix.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub(crate) struct MergeError(String);

/// Merges `shards` (each with the path it was read from). With `allow_missing`, absent shards
/// leave their objects out and the result says `complete: false`.
pub(crate) fn merge_runs(
    shards: &[(PathBuf, RunRecord)],
    allow_missing: bool,
) -> Result<RunRecord, MergeError> {
    let fail = |message: String| Err(MergeError(message));
    let Some((first_path, first)) = shards.first() else {
        return fail("no shards to merge".into());
    };
    let mut by_index: FxHashMap<u32, &PathBuf> = FxHashMap::default();
    let mut owner: FxHashMap<&str, &PathBuf> = FxHashMap::default();
    let mut placed: Vec<(u64, &Row)> = Vec::new();
    let shape = |run: &RunRecord| run.shard.as_ref().map(|s| (s.count, s.inputs));
    for (path, run) in shards {
        let shown = path.display();
        let Some(shard) = &run.shard else {
            return fail(format!(
                "{shown} is not a shard: merge the folders of `cutsim eval --shard I/N` runs"
            ));
        };
        if !run.complete {
            return fail(format!(
                "{shown} is an incomplete run (killed or still going); finish it with `cutsim eval --resume --shard {}/{}` first",
                shard.index, shard.count
            ));
        }
        if shape(run) != shape(first) {
            return fail(format!(
                "{shown} is shard {}/{} of {} inputs but {} is of {}/{} of {} inputs: not the same batch",
                shard.index,
                shard.count,
                shard.inputs,
                first_path.display(),
                first.shard.as_ref().map_or(0, |s| s.index),
                shape(first).map_or(0, |s| s.0),
                shape(first).map_or(0, |s| s.1)
            ));
        }
        if run.config != first.config || run.version != first.version {
            return fail(format!(
                "{shown} and {} were run with different configs or cutsim versions; rerun the shards with the same flags",
                first_path.display()
            ));
        }
        if let Some(other) = by_index.insert(shard.index, path) {
            return fail(format!(
                "overlapping shards: {} and {shown} are both shard {}/{}",
                other.display(),
                shard.index,
                shard.count
            ));
        }
        if shard.positions.len() != run.objects.len() {
            return fail(format!("{shown}: shard.positions does not match the rows; the file was edited"));
        }
        for (position, row) in shard.positions.iter().zip(&run.objects) {
            if let Some(other) = owner.insert(row.object.as_str(), path) {
                return fail(format!(
                    "overlapping shards: {} and {shown} both have the object {}",
                    other.display(),
                    row.object
                ));
            }
            placed.push((*position, row));
        }
    }
    let count = shape(first).map_or(0, |s| s.0);
    let missing: Vec<String> =
        (0..count).filter(|i| !by_index.contains_key(i)).map(|i| format!("{i}/{count}")).collect();
    if !missing.is_empty() && !allow_missing {
        return fail(format!(
            "missing shards {} of the batch; give their folders too, or pass --allow-missing",
            missing.join(", ")
        ));
    }
    placed.sort_by_key(|(position, _)| *position);
    if placed.windows(2).any(|w| w[0].0 == w[1].0) {
        return fail("overlapping shards: two rows claim the same input".into());
    }
    let mut merged = first.with_objects(placed.into_iter().map(|(_, row)| row.clone()).collect());
    merged.shard = None;
    merged.complete = missing.is_empty();
    merged.started = shards.iter().filter_map(|(_, r)| r.started.clone()).min();
    merged.finished = shards.iter().filter_map(|(_, r)| r.finished.clone()).max();
    Ok(merged)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::ShardRecord;

    /// Shard `index` of 3 over objects a..f, where object k sits at position k.
    fn shard(index: u32, names: &[(&str, u64)]) -> (PathBuf, RunRecord) {
        let rows = names.iter().map(|(n, _)| Row::new(*n, format!("{n}.obj"))).collect();
        let mut run = RunRecord::new(serde_json::json!({"plane": "exact"}), rows);
        run.complete = true;
        run.started = Some(format!("2026-01-01T00:00:0{index}Z"));
        run.finished = Some(format!("2026-01-01T00:01:0{index}Z"));
        let positions = names.iter().map(|(_, p)| *p).collect();
        run.shard = Some(ShardRecord { index, count: 3, inputs: 6, positions });
        (PathBuf::from(format!("shard{index}")), run)
    }

    fn shards() -> Vec<(PathBuf, RunRecord)> {
        vec![
            shard(1, &[("b", 1), ("e", 4)]),
            shard(0, &[("a", 0), ("d", 3)]),
            shard(2, &[("c", 2), ("f", 5)]),
        ]
    }

    #[test]
    fn rows_come_back_in_batch_order() {
        let merged = merge_runs(&shards(), false).unwrap();
        let names: Vec<&str> = merged.objects.iter().map(|r| r.object.as_str()).collect();
        assert_eq!(names, ["a", "b", "c", "d", "e", "f"]);
        assert!(merged.complete && merged.shard.is_none());
        assert_eq!(merged.started.as_deref(), Some("2026-01-01T00:00:00Z"));
        assert_eq!(merged.finished.as_deref(), Some("2026-01-01T00:01:02Z"));
    }

    #[test]
    fn overlaps_gaps_foreign_configs_and_unfinished_shards_are_refused() {
        let message =
            |shards: &[(PathBuf, RunRecord)], allow| merge_runs(shards, allow).unwrap_err().to_string();
        let mut twice = shards();
        twice.push(shard(1, &[("b", 1), ("e", 4)]));
        assert!(
            message(&twice, false).contains("shard1 and shard1 are both shard 1/3"),
            "{}",
            message(&twice, false)
        );
        let mut same_object = shards();
        same_object[0] = shard(1, &[("b", 1), ("a", 4)]);
        assert!(message(&same_object, false).contains("both have the object a"));
        let gap: Vec<_> = shards().into_iter().filter(|(p, _)| p != &PathBuf::from("shard2")).collect();
        assert!(message(&gap, false).contains("missing shards 2/3"), "{}", message(&gap, false));
        let partial = merge_runs(&gap, true).unwrap();
        assert!(!partial.complete);
        assert_eq!(partial.objects.len(), 4);
        let mut other_config = shards();
        other_config[2].1.config = serde_json::json!({"plane": "box"});
        assert!(message(&other_config, false).contains("different configs"));
        let mut killed = shards();
        killed[1].1.complete = false;
        assert!(message(&killed, false).contains("incomplete run"));
        let mut whole = shards();
        whole[0].1.shard = None;
        assert!(message(&whole, false).contains("is not a shard"));
    }
}
