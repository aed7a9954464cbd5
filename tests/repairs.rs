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
    write_obj(dir, name, &text)
}

/// Writes `text` to `<dir>/<name>.obj`.
fn write_obj(dir: &Path, name: &str, text: &str) -> PathBuf {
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
    assert_eq!(output.status.code(), Some(3));
    let cube = row(&rows, "cube");
    assert_eq!(cube["status"], "error");
    let error = cube["error"].as_str().unwrap();
    assert!(error.contains("--spacing 0.0000001 m would put about"), "{error}");
}

/// The shipped bunny with every coordinate multiplied by `scale`.
fn scaled_bunny(dir: &Path, name: &str, scale: f64) -> PathBuf {
    let text = std::fs::read_to_string(common::object("bunny.obj")).expect("the shipped bunny");
    let mut out = String::new();
    for line in text.lines() {
        match line.strip_prefix("v ") {
            Some(rest) => {
                let c: Vec<f64> = rest.split_whitespace().map(|x| x.parse().expect("a number")).collect();
                out += &format!("v {:e} {:e} {:e}\n", c[0] * scale, c[1] * scale, c[2] * scale);
            }
            None => out += &format!("{line}\n"),
        }
    }
    write_obj(dir, name, &out)
}

#[test]
fn results_do_not_depend_on_the_files_units_from_1e_minus_100_to_1e100() {
    let dir = tempfile::tempdir().unwrap();
    let exponents = [-100, -60, -30, 0, 30, 60, 100];
    let mut paths = Vec::new();
    for k in exponents {
        let s = 10f64.powi(k);
        paths.push(cube_obj(dir.path(), &format!("cube_e{k}"), [s; 3], false));
        paths.push(scaled_bunny(dir.path(), &format!("bunny_e{k}"), s));
    }
    let (_, rows, _dir) = eval(&paths, &["--no-robot"]);
    let bunny = row(&rows, "bunny_e0");
    for k in exponents {
        let s = 10f64.powi(k);
        let cube = row(&rows, &format!("cube_e{k}"));
        assert_eq!(cube["status"], "ok", "{cube}");
        assert!((f(cube, "volume") / s.powi(3) - 1.0).abs() < 1e-12, "{cube}");
        assert!(f(cube, "re_v_pct") <= 1e-11, "{cube}");
        let scaled = row(&rows, &format!("bunny_e{k}"));
        assert_eq!(scaled["status"], "ok", "{scaled}");
        assert!(f(scaled, "re_v_pct") <= 1e-11, "{scaled}");
        assert_eq!(scaled["loops"], bunny["loops"], "{scaled}");
        // Per unit of the file: the same solid, plane and section, to rounding of the input.
        let same = |key: &str, power: i32| {
            let (a, b) = (f(scaled, key) / s.powi(power), f(bunny, key));
            assert!((a - b).abs() <= 1e-9 * b.abs(), "{key} at 1e{k}: {a} vs {b}");
        };
        same("volume", 3);
        same("cap_area", 2);
        same("plane_d", 1);
        for n in ["plane_nx", "plane_ny", "plane_nz"] {
            assert!((f(scaled, n) - f(bunny, n)).abs() < 1e-9, "{n} at 1e{k}: {scaled}");
        }
    }
}

#[test]
fn scales_whose_volume_f64_cannot_hold_are_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let paths: Vec<PathBuf> = [-200, -120, 120, 150]
        .iter()
        .map(|&k| cube_obj(dir.path(), &format!("cube_e{k}"), [10f64.powi(k); 3], false))
        .collect();
    let (output, rows, _dir) = eval(&paths, &["--no-robot"]);
    assert_eq!(output.status.code(), Some(3));
    for (k, decades) in [(-200, "1e-600"), (-120, "1e-360"), (120, "1e360"), (150, "1e450")] {
        let cube = row(&rows, &format!("cube_e{k}"));
        assert_eq!(cube["status"], "error", "{cube}");
        let error = cube["error"].as_str().unwrap();
        assert!(
            error.contains(&format!(
                "cube_e{k}.obj: the enclosed volume is about {decades} in the file's units"
            )),
            "{error}"
        );
        assert!(error.contains("rescale the file's coordinates"), "{error}");
    }
}
