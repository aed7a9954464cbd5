//! `--shard I/N`: one of N parts of a batch, for running a batch on many machines and merging
//! the parts. An input belongs to shard `FNV-1a(key) mod N`, where the key is its path as given,
//! relative to the working directory and with `/` separators. The hash depends on nothing but
//! the path, so every machine computes the same partition, and adding files to a dataset moves
//! no existing file to another shard.

use std::fmt;
use std::path::Path;
use std::str::FromStr;

use super::batch::Input;
use crate::record::ShardRecord;

/// Part `index` (from 0) of a batch split into `count` parts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Shard {
    pub index: u32,
    pub count: u32,
}

impl FromStr for Shard {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || {
            format!("'{s}' is not I/N with 0 <= I < N (e.g. 0/4; Slurm: $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT)")
        };
        let (index, count) = s.split_once('/').ok_or_else(bad)?;
        let (Ok(index), Ok(count)) = (index.trim().parse::<u32>(), count.trim().parse::<u32>()) else {
            return Err(bad());
        };
        if index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl Shard {
    /// Whether `path` belongs to this shard.
    pub(crate) fn holds(&self, path: &Path) -> bool {
        fnv1a(shard_key(path).as_bytes()) % u64::from(self.count) == u64::from(self.index)
    }

    /// This shard's inputs, in their batch order, and the record of where they came from.
    pub(crate) fn select(&self, inputs: Vec<Input>) -> (Vec<Input>, ShardRecord) {
        let total = inputs.len() as u64;
        let (positions, mine): (Vec<u64>, Vec<Input>) = inputs
            .into_iter()
            .enumerate()
            .filter(|(_, i)| self.holds(&i.path))
            .map(|(k, i)| (k as u64, i))
            .unzip();
        (mine, ShardRecord { index: self.index, count: self.count, inputs: total, positions })
    }
}

/// The path the hash sees: relative to the working directory when it is inside it, `./`
/// dropped, `/` separators, so `objects/cube.obj`, `./objects/cube.obj` and its absolute path agree.
fn shard_key(path: &Path) -> String {
    let relative = std::env::current_dir()
        .ok()
        .and_then(|cwd| path.strip_prefix(&cwd).ok().map(Path::to_path_buf))
        .unwrap_or_else(|| path.to_path_buf());
    let parts: Vec<String> = relative
        .components()
        .filter(|c| !matches!(c, std::path::Component::CurDir))
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    parts.join("/")
}

/// 64-bit FNV-1a: tiny, fixed forever, and well spread over short keys such as paths.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |hash, &b| (hash ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    #[test]
    fn fnv1a_matches_the_reference_values() {
        assert_eq!(fnv1a(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a(b"foobar"), 0x8594_4171_f739_67e8);
    }

    #[test]
    fn shards_partition_the_inputs_and_spellings_of_a_path_agree() {
        let inputs: Vec<Input> = (0..200)
            .map(|k| Input { path: PathBuf::from(format!("data/m{k}.obj")), object: format!("m{k}") })
            .collect();
        let mut seen = vec![0; inputs.len()];
        for index in 0..3 {
            let (mine, record) = Shard { index, count: 3 }.select(inputs.clone());
            assert!(mine.len() > 40, "{} of 200 in shard {index}", mine.len());
            assert_eq!(record.positions.len(), mine.len());
            for p in record.positions {
                seen[p as usize] += 1;
            }
        }
        assert!(seen.iter().all(|&n| n == 1));
        let cwd = std::env::current_dir().unwrap();
        assert_eq!(shard_key(&cwd.join("objects/cube.obj")), "objects/cube.obj");
        assert_eq!(shard_key(Path::new("./objects/cube.obj")), "objects/cube.obj");
    }

    #[test]
    fn shard_syntax() {
        assert_eq!("1/4".parse::<Shard>(), Ok(Shard { index: 1, count: 4 }));
        for bad in ["4/4", "1", "a/b", "0/0", "-1/3"] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
    }
}
