//! Geometry that real exporters write and that must be repaired or refused clearly: T-junctions,
//! extreme proportions and scales, and flags that would make unbounded work.

mod common;

use std::path::{Path, PathBuf};

use common::{eval, f, row};

/// The unit cube scaled by `scale`. With `t_junction`, its −y face is split at the midpoint of
/// its bottom edge, which the bottom face keeps whole (as CAD exports do); the halving plane
/// x = 0.5 passes through that vertex.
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
    text += &format!("v {:e} 0 0\n", 0.5 * scale[0]);
    // Corners 1-based; the −y face is [1, 2, 6] and [1, 6, 5], the bottom keeps the edge 1–2.
    let mut faces: Vec<[u32; 3]> = vec![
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
    ];
    if t_junction {
        faces[4] = [1, 9, 6];
        faces.push([9, 2, 6]);
    }
    for t in &faces {
        text += &format!("f {} {} {}\n", t[0], t[1], t[2]);
    }
    let path = dir.join(format!("{name}.obj"));
    std::fs::write(&path, text).expect("a temp file");
    path
}

#[test]
fn a_t_junction_is_split_and_the_cube_is_cut() {
    let dir = tempfile::tempdir().unwrap();
    let path = cube_obj(dir.path(), "t_junction", [1.0; 3], true);
    let (_, rows, _dir) = eval(&[path], &["--no-robot"]);
    let cube = row(&rows, "t_junction");
    assert_eq!(cube["status"], "ok", "{cube}");
    assert!(cube["warnings"].to_string().contains("split edges at 1 T-junctions"), "{cube}");
    assert!(f(cube, "re_v_pct") <= 1e-10, "{cube}");
    assert!((f(cube, "volume") - 1.0).abs() < 1e-15, "{cube}");
}

#[test]
fn a_long_thin_bar_is_a_solid() {
    let dir = tempfile::tempdir().unwrap();
    let path = cube_obj(dir.path(), "bar", [1.0, 1e-7, 1e-7], false);
    let (_, rows, _dir) = eval(&[path], &["--no-robot"]);
    let bar = row(&rows, "bar");
    assert_eq!(bar["status"], "ok", "{bar}");
    assert!((f(bar, "volume") / 1e-14 - 1.0).abs() < 1e-12, "{bar}");
    assert!(f(bar, "re_v_pct") <= 1e-10, "{bar}");
}

#[test]
fn a_spacing_that_would_make_millions_of_targets_is_that_objects_error() {
    let (output, rows, _dir) = eval(&[common::object("cube.obj")], &["--spacing", "1e-7"]);
    assert_eq!(output.status.code(), Some(2));
    let cube = row(&rows, "cube");
    assert_eq!(cube["status"], "error");
    let error = cube["error"].as_str().unwrap();
    assert!(error.contains("--spacing 0.0000001 m would put about"), "{error}");
}
