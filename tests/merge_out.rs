//! `cutsim merge` told to write into one of its own shards (the shard folder itself, a folder
//! inside it, the same folder spelled another way, or the folder of a shard given as its
//! metrics.json) is refused with exit 2 before anything is written, and the shard keeps its bytes.

mod common;

use common::{cutsim, object};

#[test]
fn merge_refuses_an_out_that_is_or_is_inside_a_shard() {
    let dir = tempfile::tempdir().unwrap();
    let shard = dir.path().join("shard");
    let eval = cutsim()
        .arg("eval")
        .arg(object("cube.obj"))
        .arg("--out")
        .arg(&shard)
        .args(["--no-robot", "--shard", "0/1"])
        .output()
        .unwrap();
    assert!(eval.status.success(), "{}", String::from_utf8_lossy(&eval.stderr));
    let before: Vec<(std::ffi::OsString, Vec<u8>)> = {
        let mut files: Vec<_> = std::fs::read_dir(&shard)
            .unwrap()
            .map(|e| e.unwrap())
            .map(|e| (e.file_name(), std::fs::read(e.path()).unwrap()))
            .collect();
        files.sort();
        files
    };
    let spelled_otherwise = dir.path().join("shard/../shard/.");
    for (input, out) in [
        (shard.clone(), shard.clone()),
        (shard.clone(), shard.join("merged")),
        (shard.clone(), spelled_otherwise.clone()),
        (shard.join("metrics.json"), shard.clone()),
    ] {
        let merge = cutsim().arg("merge").arg(&input).arg("--out").arg(&out).output().unwrap();
        let stderr = String::from_utf8_lossy(&merge.stderr);
        assert_eq!(merge.status.code(), Some(2), "{} -> {}: {stderr}", input.display(), out.display());
        assert!(stderr.contains("give another --out"), "{stderr}");
    }
    assert!(!shard.join("merged").exists());
    let mut after: Vec<_> = std::fs::read_dir(&shard)
        .unwrap()
        .map(|e| e.unwrap())
        .map(|e| (e.file_name(), std::fs::read(e.path()).unwrap()))
        .collect();
    after.sort();
    assert!(after == before, "the shard's files changed");
    let merge =
        cutsim().arg("merge").arg(&shard).arg("--out").arg(dir.path().join("merged")).output().unwrap();
    assert!(merge.status.success(), "{}", String::from_utf8_lossy(&merge.stderr));
}
