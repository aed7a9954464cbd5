//! Real solids as CAD exporters and scanners write them (`tests/fixtures/real/`, see its
//! SOURCES.md): a chassis whose float32 seams leave slivers of holes and whose plane runs through
//! its vertices, an arm link that leaks and intersects itself once its holes are closed, a gripper
//! base of 43 leaking, crossing bodies whose union touches itself, a shelf whose panels touch, a
//! closed surface that passes through itself, and open surfaces that are no solid. Each evaluates
//! `ok` with halves that an independent engine (manifold-rust's strict import, which accepts only
//! closed 2-manifolds) accepts, or fails with an error that says what the file is.

mod common;

use std::path::{Path, PathBuf};

use common::{cutsim, f, fixture, row, rows};
use manifold_rust::manifold::Manifold;
use manifold_rust::types::{Error as ManifoldError, MeshGL64};

/// A half read back: as the strict import of manifold-rust takes it, and its volume by the
/// divergence theorem. (manifold-rust's own volume of a half whose bodies touch on vertices kept
/// apart, as the kiva shelf's panels do, is 0.3 % short, where trimesh and manifold3d agree with
/// this sum.)
fn strict(path: &Path) -> (Manifold, f64) {
    let mesh = cutsim::mesh::read_mesh(path, 1 << 10).expect("the half reads back");
    let gl = MeshGL64 {
        num_prop: 3,
        vert_properties: mesh.positions.iter().flat_map(|p| [p.x, p.y, p.z]).collect(),
        tri_verts: mesh.triangles.iter().flat_map(|t| t.map(u64::from)).collect(),
        ..MeshGL64::default()
    };
    let volume = (0..mesh.triangles.len())
        .map(|t| {
            let [a, b, c] = mesh.corners(t);
            a.coords.dot(&b.coords.cross(&c.coords)) / 6.0
        })
        .sum();
    (Manifold::from_mesh_gl64(&gl), volume)
}

/// `eval --no-robot --export DIR/halves` of `files` into `dir`, which must succeed: the rows and
/// the export folder.
fn eval_exported(files: &[PathBuf], dir: &Path) -> (Vec<serde_json::Value>, PathBuf) {
    let export = dir.join("halves");
    let output = cutsim()
        .arg("eval")
        .args(files)
        .args(["--no-robot", "-q", "--out"])
        .arg(dir)
        .arg("--export")
        .arg(&export)
        .output()
        .unwrap();
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    (rows(dir), export)
}

#[test]
fn real_cad_parts_cut_into_halves_an_independent_engine_accepts() {
    let dir = tempfile::tempdir().unwrap();
    let parts = [
        ("racecar_chassis", false),
        ("xarm6_link5", true),
        ("xarm_gripper_base", true),
        ("kiva_pod_lowres", true),
    ];
    let files = parts.map(|(name, _)| fixture(&format!("real/{name}.stl")));
    let (rows, export) = eval_exported(&files, dir.path());
    for (name, resolved) in parts {
        let r = row(&rows, name);
        assert_eq!(r["status"], "ok", "{r}");
        assert!(f(r, "re_v_pct") <= 1e-6, "{r}");
        let warnings = r["warnings"].to_string();
        assert_eq!(warnings.contains("resolved into the solid"), resolved, "{warnings}");
        let volume = f(r, "volume");
        let mut halves = 0.0;
        for side in ["above", "below"] {
            let (half, volume) = strict(&export.join(format!("{name}.{side}.obj")));
            assert_eq!(half.status(), ManifoldError::NoError, "{name}.{side} is no closed 2-manifold");
            halves += volume;
        }
        assert!((halves - volume).abs() <= 1e-9 * volume, "{name}: halves {halves} vs volume {volume}");
    }
    // The chassis' seams are float32 rounding (0 and 5e-18), closed by merging, not filled.
    let chassis = row(&rows, "racecar_chassis")["warnings"].to_string();
    assert!(chassis.contains("closed seams by merging 12 boundary vertices"), "{chassis}");
    assert!(!chassis.contains("filled"), "{chassis}");
}

#[test]
fn open_surfaces_are_no_solid_and_say_so() {
    let dir = tempfile::tempdir().unwrap();
    // A grid sheet as an OBJ exporter writes a plane, and a one-sided "range scan": a bumpy
    // height field.
    let mut sheet = String::from("# Blender plane\no Plane\n");
    let mut scan = String::from("# range scan\n");
    let n = 20;
    for j in 0..=n {
        for i in 0..=n {
            let (x, y) = (f64::from(i) / f64::from(n), f64::from(j) / f64::from(n));
            sheet.push_str(&format!("v {x:.6} {y:.6} 0.000000\n"));
            scan.push_str(&format!("v {x:.6} {y:.6} {:.6}\n", 0.05 * (7.0 * x).sin() * (5.0 * y).cos()));
        }
    }
    for j in 0..n {
        for i in 0..n {
            let v = |di: u32, dj: u32| (j + dj) * (n + 1) + i + di + 1;
            let face = format!("f {} {} {} {}\n", v(0, 0), v(1, 0), v(1, 1), v(0, 1));
            sheet.push_str(&face);
            scan.push_str(&face);
        }
    }
    std::fs::write(dir.path().join("sheet.obj"), sheet).unwrap();
    std::fs::write(dir.path().join("scan.obj"), scan).unwrap();
    let output = cutsim()
        .arg("eval")
        .arg(dir.path().join("sheet.obj"))
        .arg(dir.path().join("scan.obj"))
        .args(["--no-robot", "-q", "--out"])
        .arg(dir.path().join("out"))
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(3));
    let rows = rows(&dir.path().join("out"));
    for name in ["sheet", "scan"] {
        let error = row(&rows, name)["error"].as_str().unwrap().to_string();
        assert!(error.contains("not a closed solid") && error.contains("80 boundary edges"), "{error}");
        assert!(!error.contains("repair the mesh"), "{error}");
    }
}

/// A UV sphere whose north pole is pulled through the south pole, as a modeller's mistake leaves
/// it: closed and 2-manifold, so nothing flags it until the section at the halving plane has
/// loops that cross. The solid is then resolved, the plane found again, and the cut goes on.
#[test]
fn a_closed_surface_through_itself_is_resolved_when_its_section_shows_it() {
    let (n, m) = (24, 12);
    let mut text = String::from("# UV sphere whose north pole is pulled through the south pole\nv 0 0 -2\n");
    for i in 1..m {
        let theta = std::f64::consts::PI * f64::from(i) / f64::from(m);
        for j in 0..n {
            let phi = std::f64::consts::TAU * f64::from(j) / f64::from(n);
            let (x, y, z) = (theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos());
            text.push_str(&format!("v {x:.6} {y:.6} {z:.6}\n"));
        }
    }
    text.push_str("v 0 0 -1\n");
    let ring = |i: u32, j: u32| 2 + (i - 1) * n + j % n;
    for j in 0..n {
        text.push_str(&format!("f 1 {} {}\n", ring(1, j), ring(1, j + 1)));
    }
    for i in 1..m - 1 {
        for j in 0..n {
            let (a, b, c, d) = (ring(i, j), ring(i, j + 1), ring(i + 1, j + 1), ring(i + 1, j));
            text.push_str(&format!("f {a} {d} {c}\nf {a} {c} {b}\n"));
        }
    }
    let south = 2 + (m - 1) * n;
    for j in 0..n {
        text.push_str(&format!("f {south} {} {}\n", ring(m - 1, j + 1), ring(m - 1, j)));
    }
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("pulled.obj"), text).unwrap();
    let (rows, export) = eval_exported(&[dir.path().join("pulled.obj")], dir.path());
    let r = row(&rows, "pulled");
    assert!(r["warnings"].to_string().contains("the surface intersects itself: resolved"), "{r}");
    assert!(f(r, "re_v_pct") <= 1e-6, "{r}");
    for side in ["above", "below"] {
        assert_eq!(strict(&export.join(format!("pulled.{side}.obj"))).0.status(), ManifoldError::NoError);
    }
}
