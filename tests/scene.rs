//! `<object>.glb` as a viewer reads it: Khronos' glTF-Validator accepts it with no errors, the node
//! chain of the arm animated to each key puts the needle tip where `joints.csv` says, the
//! turntable node carries the cut targets to where the arm met them, and the caps and the skipped
//! targets are their own primitives.

mod common;

use std::collections::BTreeMap;
use std::path::Path;

use common::tools::run_gltf_validator;
use common::{cutsim, f, object, row, rows};
use nalgebra::{Isometry3, Point3, Quaternion, Translation3, UnitQuaternion};
use serde_json::Value;

/// A parsed GLB: its JSON and its binary chunk.
struct Scene {
    json: Value,
    bin: Vec<u8>,
}

impl Scene {
    fn read(path: &Path) -> Self {
        let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let glb = gltf::binary::Glb::from_slice(&bytes).expect("a GLB container");
        let json = serde_json::from_slice(&glb.json).expect("GLB JSON");
        Self { json, bin: glb.bin.expect("a BIN chunk").into_owned() }
    }

    /// The floats (or u32 indices) of accessor `index`, flattened.
    fn floats(&self, index: usize) -> Vec<f64> {
        let accessor = &self.json["accessors"][index];
        let view = &self.json["bufferViews"][accessor["bufferView"].as_u64().unwrap() as usize];
        let start = view["byteOffset"].as_u64().unwrap_or(0) as usize
            + accessor["byteOffset"].as_u64().unwrap_or(0) as usize;
        let width = match accessor["type"].as_str().unwrap() {
            "SCALAR" => 1,
            "VEC3" => 3,
            "VEC4" => 4,
            other => panic!("unexpected accessor type {other}"),
        };
        let n = accessor["count"].as_u64().unwrap() as usize * width;
        let word = |i: usize| <[u8; 4]>::try_from(&self.bin[start + 4 * i..start + 4 * i + 4]).unwrap();
        match accessor["componentType"].as_u64().unwrap() {
            5126 => (0..n).map(|i| f32::from_le_bytes(word(i)) as f64).collect(),
            5125 => (0..n).map(|i| u32::from_le_bytes(word(i)) as f64).collect(),
            other => panic!("unexpected component type {other}"),
        }
    }

    fn node_index(&self, name: &str) -> usize {
        self.json["nodes"]
            .as_array()
            .unwrap()
            .iter()
            .position(|n| n["name"] == name)
            .unwrap_or_else(|| panic!("no node {name}"))
    }

    fn child(&self, parent: usize, name: &str) -> usize {
        let index = self.node_index(name);
        let children = self.json["nodes"][parent]["children"].as_array().expect("children");
        assert!(
            children.iter().any(|c| c.as_u64() == Some(index as u64)),
            "{name} is not under node {parent}"
        );
        index
    }

    /// A node's rest transform (translation and rotation; cutsim writes no scale or matrix).
    fn local(&self, index: usize) -> Isometry3<f64> {
        let node = &self.json["nodes"][index];
        assert!(node.get("scale").is_none() && node.get("matrix").is_none());
        let t = node["translation"]
            .as_array()
            .map_or([0.0; 3], |t| std::array::from_fn(|k| t[k].as_f64().unwrap()));
        let r = node["rotation"]
            .as_array()
            .map_or([0.0, 0.0, 0.0, 1.0], |r| std::array::from_fn(|k| r[k].as_f64().unwrap()));
        Isometry3::from_parts(Translation3::new(t[0], t[1], t[2]), rotation(r))
    }

    /// Per animated node: key times and `[x, y, z, w]` rotations.
    fn channels(&self) -> BTreeMap<usize, (Vec<f64>, Vec<[f64; 4]>)> {
        let animation = &self.json["animations"][0];
        animation["channels"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| {
                assert_eq!(c["target"]["path"], "rotation");
                let sampler = &animation["samplers"][c["sampler"].as_u64().unwrap() as usize];
                assert_eq!(sampler["interpolation"].as_str().unwrap_or("LINEAR"), "LINEAR");
                let times = self.floats(sampler["input"].as_u64().unwrap() as usize);
                let q = self.floats(sampler["output"].as_u64().unwrap() as usize);
                let q = q.chunks(4).map(|c| [c[0], c[1], c[2], c[3]]).collect();
                (c["target"]["node"].as_u64().unwrap() as usize, (times, q))
            })
            .collect()
    }

    /// Primitives by material name, over every mesh.
    fn primitives_by_material(&self) -> Vec<(String, Value)> {
        let materials = &self.json["materials"];
        let mut out = Vec::new();
        for mesh in self.json["meshes"].as_array().unwrap() {
            for p in mesh["primitives"].as_array().unwrap() {
                let name =
                    materials[p["material"].as_u64().unwrap() as usize]["name"].as_str().unwrap().to_string();
                out.push((name, p.clone()));
            }
        }
        out
    }
}

fn rotation(r: [f64; 4]) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(Quaternion::new(r[3], r[0], r[1], r[2]))
}

/// `joints.csv` as rows of named cells.
fn joints(path: &Path) -> Vec<BTreeMap<String, String>> {
    let mut reader = csv::Reader::from_path(path).expect("joints.csv");
    let headers = reader.headers().unwrap().clone();
    reader
        .records()
        .map(|r| headers.iter().zip(r.unwrap().iter()).map(|(h, v)| (h.to_string(), v.to_string())).collect())
        .collect()
}

fn num(row: &BTreeMap<String, String>, key: &str) -> f64 {
    row[key].parse().unwrap_or(f64::NAN)
}

fn export(dir: &Path, mesh: &str, extra: &[&str]) {
    let out = dir.join("results");
    cutsim()
        .args(["eval", "-q", "--tool-length", "0.15", "--export"])
        .arg(dir)
        .arg("--out")
        .arg(&out)
        .args(extra)
        .arg(object(mesh))
        .assert()
        .success();
}

#[test]
fn the_bunny_scene_passes_the_khronos_validator() {
    let dir = tempfile::tempdir().unwrap();
    export(dir.path(), "bunny.obj", &[]);
    let report = run_gltf_validator(&dir.path().join("bunny.glb"));
    assert_eq!(report["issues"]["numErrors"], 0, "{report:#}");
}

#[test]
fn an_offset_needle_is_drawn_where_the_plan_holds_it() {
    let offset = "0.03,-0.02,0.01,10,-25,40";
    let dir = tempfile::tempdir().unwrap();
    export(dir.path(), "cube.obj", &["--tool-offset", offset]);
    let scene = Scene::read(&dir.path().join("cube.glb"));
    let needle = scene.node_index("needle");
    assert_eq!(scene.local(needle), Isometry3::identity(), "the needle is drawn in the flange frame");
    let mesh = scene.json["nodes"][needle]["mesh"].as_u64().unwrap() as usize;
    let accessor = scene.json["meshes"][mesh]["primitives"][0]["attributes"]["POSITION"].as_u64().unwrap();
    let points: Vec<Point3<f64>> =
        scene.floats(accessor as usize).chunks(3).map(|c| Point3::new(c[0], c[1], c[2])).collect();
    let tool =
        cutsim::robot::Robot::builtin("irb120", 0.15).unwrap().with_tool_offset(offset.parse().unwrap()).tool;
    let (base, axis) = (tool.base(), tool.axis());
    // A capsule about base → tip: every point within its radius of the segment, and its ends a
    // radius beyond the base and the tip.
    let along: Vec<f64> = points.iter().map(|p| (p - base).dot(&axis)).collect();
    let radius = points
        .iter()
        .zip(&along)
        .map(|(p, &s)| (p - (base + axis * s.clamp(0.0, 0.15))).norm())
        .fold(0.0, f64::max);
    assert!(radius > 0.0 && radius < 0.005, "{radius}");
    let (first, last) =
        along.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &s| (a.min(s), b.max(s)));
    assert!((first + radius).abs() < 1e-6 && (last - 0.15 - radius).abs() < 1e-6, "{first} {last} {radius}");
}

#[test]
fn the_animated_arm_puts_the_needle_tip_where_joints_csv_says() {
    let dir = tempfile::tempdir().unwrap();
    export(dir.path(), "bunny.obj", &[]);
    let scene = Scene::read(&dir.path().join("bunny.glb"));
    let channels = scene.channels();
    assert_eq!(channels.len(), 6, "one channel per arm joint, no turntable");

    // The chain irb120 → joint_1 → link_1 → … → link_6 → needle.
    let base = scene.child(scene.node_index("robot_frame"), "irb120");
    let mut chain = Vec::new();
    let mut parent = base;
    for j in 1..=6 {
        let joint = scene.child(parent, &format!("joint_{j}"));
        let link = scene.child(joint, &format!("link_{j}"));
        chain.push((joint, link));
        parent = link;
    }
    scene.child(parent, "needle");

    let rows = joints(&dir.path().join("bunny.joints.csv"));
    let mut checked = 0;
    for r in rows.iter().filter(|r| !r["q1"].is_empty()) {
        let time = num(r, "time_s") as f32 as f64;
        // Each channel has its own keys; a waypoint ends a move, which every channel keys.
        let keys: Option<Vec<usize>> =
            chain.iter().map(|(joint, _)| channels[joint].0.iter().position(|&t| t == time)).collect();
        let Some(keys) = keys else { continue };
        let mut pose = scene.local(base);
        for ((joint, link), key) in chain.iter().zip(keys) {
            let (_, rotations) = &channels[joint];
            pose = pose
                * Isometry3::from_parts(Translation3::identity(), rotation(rotations[key]))
                * scene.local(*link);
        }
        let tip = pose * Point3::new(0.0, 0.0, 0.15);
        let written = Point3::new(num(r, "tip_x"), num(r, "tip_y"), num(r, "tip_z"));
        assert!((tip - written).norm() < 2e-5, "row {}: tip {tip} vs joints.csv {written}", r["index"]);
        checked += 1;
    }
    let posed = rows.iter().filter(|r| !r["q1"].is_empty()).count();
    assert!(checked * 10 >= posed * 9, "only {checked} of {posed} waypoints have a key");

    // Between the keys too: the channels interpolated as a viewer does (slerp) replay every sample
    // of motion.csv, the straight moves' samples the animation leaves out included.
    let mut worst = 0.0f64;
    let motion = joints(&dir.path().join("bunny.motion.csv"));
    for r in &motion {
        let time = num(r, "time_s");
        let mut pose = scene.local(base);
        for (joint, link) in &chain {
            let (times, rotations) = &channels[joint];
            let k = times.partition_point(|&t| t <= time).clamp(1, times.len() - 1);
            let f = ((time - times[k - 1]) / (times[k] - times[k - 1])).clamp(0.0, 1.0);
            let turn = rotation(rotations[k - 1]).slerp(&rotation(rotations[k]), f);
            pose = pose * Isometry3::from_parts(Translation3::identity(), turn) * scene.local(*link);
        }
        let tip = pose * Point3::new(0.0, 0.0, 0.15);
        worst = worst.max((tip - Point3::new(num(r, "tip_x"), num(r, "tip_y"), num(r, "tip_z"))).norm());
    }
    let keys: usize = channels.values().map(|(times, _)| times.len()).sum();
    assert!(
        worst < 5e-5,
        "between its {keys} keys the animation leaves the {} samples by {worst} m",
        motion.len()
    );
    eprintln!("{keys} keys over the six channels replay {} samples within {:.2e} m", motion.len(), worst);

    let metrics = rows_of(dir.path());
    let bunny = row(&metrics, "bunny");
    let primitives = scene.primitives_by_material();
    let count = |name: &str| -> Vec<u64> {
        primitives
            .iter()
            .filter(|(m, _)| m == name)
            .map(|(_, p)| {
                scene.json["accessors"][p["indices"].as_u64().unwrap() as usize]["count"].as_u64().unwrap()
            })
            .collect()
    };
    let caps = f(bunny, "cap_triangles") as u64;
    assert_eq!(count("cut_face"), [3 * caps, 3 * caps], "each half's cap is its own primitive");
    // The skipped targets as points, one primitive (and legend colour) per reason family.
    for family in ["reach", "range", "singular", "collision", "access"] {
        let name = format!("skipped_{family}");
        let expected = f(bunny, &name) as u64;
        let expected: Vec<u64> = if expected == 0 { vec![] } else { vec![expected] };
        assert_eq!(count(&name), expected, "{name}");
    }
    assert!(f(bunny, "skipped_targets") > 0.0, "the bunny skips targets, so the scene shows some");
    assert!(primitives.iter().any(|(m, p)| m == "cut_loops" && p["mode"] == 1));
    assert!(primitives.iter().any(|(m, p)| m == "needle_path" && p["mode"] == 3));
    assert!(primitives.iter().filter(|(m, _)| m.starts_with("skipped_")).all(|(_, p)| p["mode"] == 0));
}

fn rows_of(dir: &Path) -> Vec<Value> {
    rows(&dir.join("results"))
}

/// The cut targets of a `path.csv` (robot frame, the positioner at zero), in order.
fn cut_points(path: &Path) -> Vec<Point3<f64>> {
    csv::Reader::from_path(path)
        .unwrap()
        .records()
        .map(Result::unwrap)
        .filter(|r| &r[1] == "cut")
        .map(|r| Point3::new(r[2].parse().unwrap(), r[3].parse().unwrap(), r[4].parse().unwrap()))
        .collect()
}

#[test]
fn the_turntable_node_carries_the_targets_to_where_the_arm_met_them() {
    let dir = tempfile::tempdir().unwrap();
    export(dir.path(), "cube.obj", &["--positioner", "turntable"]);
    let glb = dir.path().join("cube.glb");
    assert_eq!(run_gltf_validator(&glb)["issues"]["numErrors"], 0);
    let scene = Scene::read(&glb);
    let channels = scene.channels();
    assert_eq!(channels.len(), 7, "six joints and the table");
    let table = scene.child(scene.node_index("robot_frame"), "turntable");
    let on_table = scene.child(table, "on_positioner");
    scene.child(on_table, "cube");
    let (times, rotations) = &channels[&table];

    let cut_points = cut_points(&dir.path().join("cube.path.csv"));
    let mut checked = 0;
    let mut turned = 0;
    for r in joints(&dir.path().join("cube.joints.csv"))
        .iter()
        .filter(|r| r["kind"] == "cut" && r["feasible"] == "true")
    {
        let time = num(r, "time_s") as f32 as f64;
        let Some(key) = times.iter().position(|&t| t == time) else { continue };
        let k: usize = r["cut_target"].parse().unwrap();
        let place = scene.local(table).translation
            * Isometry3::from_parts(Translation3::identity(), rotation(rotations[key]))
            * scene.local(on_table);
        let at = place * cut_points[k];
        let target = Point3::new(num(r, "target_x"), num(r, "target_y"), num(r, "target_z"));
        assert!((at - target).norm() < 2e-5, "cut target {k}: {at} vs {target}");
        checked += 1;
        turned += usize::from(num(r, "q7").abs() > 1e-6);
    }
    assert!(checked > 0 && turned > 0, "{checked} targets checked, {turned} at a turned table");
}

#[test]
fn the_tilt_and_turn_nodes_carry_the_targets_to_where_the_arm_met_them() {
    let dir = tempfile::tempdir().unwrap();
    export(dir.path(), "cube.obj", &["--positioner", "tilt-turn"]);
    let glb = dir.path().join("cube.glb");
    assert_eq!(run_gltf_validator(&glb)["issues"]["numErrors"], 0);
    let scene = Scene::read(&glb);
    let channels = scene.channels();
    assert_eq!(channels.len(), 8, "six joints, the tilt and the turn");
    let tilt = scene.child(scene.node_index("robot_frame"), "positioner_tilt");
    let turn = scene.child(tilt, "positioner_turn");
    let on = scene.child(turn, "on_positioner");
    scene.child(on, "cube");
    let (tilt_times, tilt_rotations) = &channels[&tilt];
    let (turn_times, turn_rotations) = &channels[&turn];

    let cut_points = cut_points(&dir.path().join("cube.path.csv"));
    let (mut checked, mut tilted) = (0, 0);
    for r in joints(&dir.path().join("cube.joints.csv"))
        .iter()
        .filter(|r| r["kind"] == "cut" && r["feasible"] == "true")
    {
        let time = num(r, "time_s") as f32 as f64;
        let key = |times: &[f64]| times.iter().position(|&t| t == time);
        let (Some(tilt_key), Some(turn_key)) = (key(tilt_times), key(turn_times)) else { continue };
        let k: usize = r["cut_target"].parse().unwrap();
        let place = scene.local(tilt).translation
            * Isometry3::from_parts(Translation3::identity(), rotation(tilt_rotations[tilt_key]))
            * Isometry3::from_parts(Translation3::identity(), rotation(turn_rotations[turn_key]))
            * scene.local(on);
        let at = place * cut_points[k];
        let target = Point3::new(num(r, "target_x"), num(r, "target_y"), num(r, "target_z"));
        assert!((at - target).norm() < 2e-5, "cut target {k}: {at} vs {target}");
        checked += 1;
        tilted += usize::from(num(r, "q7").abs() > 1e-6);
    }
    assert!(checked > 0 && tilted > 0, "{checked} targets checked, {tilted} with the plate tilted");
}

#[test]
fn report_html_embeds_the_exported_scenes_from_eval_and_from_report() {
    let dir = tempfile::tempdir().unwrap();
    export(dir.path(), "cube.obj", &[]);
    let glb = std::fs::read(dir.path().join("cube.glb")).unwrap();
    let embedded = base64::Engine::encode(&base64::engine::general_purpose::STANDARD, &glb);
    let page = std::fs::read_to_string(dir.path().join("results/report.html")).unwrap();
    assert!(page.contains(&embedded), "eval --export embeds cube.glb");

    let again = dir.path().join("again");
    let metrics = dir.path().join("results/metrics.json");
    // Without --scenes, from the export folder the run recorded.
    cutsim().arg("report").arg(&metrics).arg("--out").arg(&again).assert().success();
    let page = std::fs::read_to_string(again.join("report.html")).unwrap();
    assert!(page.contains(&embedded), "report embeds the recorded export folder's cube.glb");
    // Moved away: the report says so and how to bring the view back.
    let moved = dir.path().join("moved");
    std::fs::create_dir(&moved).unwrap();
    std::fs::rename(dir.path().join("cube.glb"), moved.join("cube.glb")).unwrap();
    let output = cutsim().arg("report").arg(&metrics).arg("--out").arg(&again).output().unwrap();
    assert!(output.status.success());
    let said = String::from_utf8_lossy(&output.stderr);
    assert!(said.contains("no 3D view of 1 object (cube)") && said.contains("--scenes DIR"), "{said}");
    let page = std::fs::read_to_string(again.join("report.html")).unwrap();
    assert!(!page.contains("<figure class=\"scene\""), "no scene where none is found");
    cutsim()
        .arg("report")
        .arg(&metrics)
        .arg("--out")
        .arg(&again)
        .arg("--scenes")
        .arg(&moved)
        .assert()
        .success();
    let page = std::fs::read_to_string(again.join("report.html")).unwrap();
    assert!(page.contains(&embedded), "report --scenes embeds cube.glb");
}
