//! Geometry that real exporters write and that must be repaired or refused clearly: T-junctions,
//! extreme proportions and scales, and flags that would make unbounded work.

mod common;

use std::path::{Path, PathBuf};

use common::{cutsim, f, row, rows};

/// The unit cube scaled by `scale`, with its +x face split at the midpoint of its bottom edge
/// when `t_junction` (the bottom face keeps that edge whole, as CAD exports do).
fn cube_obj(dir: &Path, name: &str, scale: [f64; 3], t_junction: bool) -> PathBuf {
    let mut text = String::new();
    for (x, y, z) in [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)]
    {
        text += &format!(
            "v {:e} {:e} {:e}\n",
            f64::from(x) * scale[0],
            f64::from(y) * scale[1],
            f64::from(z) * scale[2]
        );
    }
    text += &format!("v {:e} {:e} 0\n", scale[0], 0.5 * scale[1]);
    let faces: &[[u32; 3]] = if t_junction {
        &[
            [1, 3, 2],
            [1, 4, 3],
            [5, 6, 7],
            [5, 7, 8],
            [1, 2, 6],
            [1, 6, 5],
            [2, 9, 7],
            [9, 3, 7],
            [2, 7, 6],
            [3, 4, 8],
            [3, 8, 7],
            [4, 1, 5],
            [4, 5, 8],
        ]
    } else {
        &[
            [1, 3, 2],
            [1, 4, 3],
            [5, 6, 7],
            [5, 7, 8],
            [1, 2, 6],
            [1, 6, 5],
            [2, 3, 7],
            [2, 7, 6],
            [3, 4, 8],
            [3, 8, 7],
            [4, 1, 5],
            [4, 5, 8],
        ]
    };
    for t in faces {
        text += &format!("f {} {} {}\n", t[0], t[1], t[2]);
    }
    let path = dir.join(format!("{name}.obj"));
    std::fs::write(&path, text).expect("a temp file");
    path
}

fn eval(paths: &[PathBuf], extra: &[&str]) -> (std::process::Output, Vec<serde_json::Value>) {
    let out = tempfile::tempdir().expect("a temp dir");
    let output = cutsim()
        .arg("eval")
        .args(paths)
        .arg("--out")
        .arg(out.path())
        .args(extra)
        .output()
        .expect("cutsim runs");
    (output, rows(out.path()))
}

#[test]
fn a_t_junction_is_split_and_the_cube_is_cut() {
    let dir = tempfile::tempdir().unwrap();
    let path = cube_obj(dir.path(), "t_junction", [1.0; 3], true);
    let (_, rows) = eval(&[path], &["--no-robot"]);
    let cube = row(&rows, "t_junction");
    assert_eq!(cube["status"], "ok", "{cube}");
    assert!(cube["warnings"].to_string().contains("split edges at 1 T-junctions"), "{cube}");
    assert!(f(cube, "re_v_pct") <= 1e-10, "{cube}");
    assert!((f(cube, "volume") - 1.0).abs() < 1e-15, "{cube}");
}
