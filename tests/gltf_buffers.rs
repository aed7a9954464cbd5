//! glTF buffer URIs written by an attacker: each `.gltf` here points its buffer somewhere it
//! should not (a secret beside the folder, an absolute path, a link out, a FIFO, `/dev/zero`, a
//! file past the cap, another scheme). Each is a clear error naming the URI within a second, and
//! nothing outside the folder is read; the relative, percent-encoded and linked-inside URIs that
//! real exporters write still read.

use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use cutsim::mesh::{read_mesh, Mesh, MeshError};

/// The unit cube's 8 corners (f32) and 12 outward triangles (u32), as one buffer's bytes.
fn cube_buffer() -> Vec<u8> {
    let corners: [[f32; 3]; 8] =
        std::array::from_fn(|i| [(i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32]);
    let triangles: [[u32; 3]; 12] = [
        [0, 2, 1],
        [1, 2, 3],
        [4, 5, 6],
        [5, 7, 6],
        [0, 1, 4],
        [1, 5, 4],
        [2, 6, 3],
        [3, 6, 7],
        [0, 4, 2],
        [2, 4, 6],
        [1, 3, 5],
        [3, 7, 5],
    ];
    let mut bytes: Vec<u8> = corners.iter().flatten().flat_map(|c| c.to_le_bytes()).collect();
    bytes.extend(triangles.iter().flatten().flat_map(|i| i.to_le_bytes()));
    bytes
}

/// A glTF whose cube reads buffer 0 from `uri`; `extra` URIs are further buffers no accessor uses.
fn gltf_json(uri: &str, extra: &[&str]) -> String {
    let mut buffers = vec![serde_json::json!({ "uri": uri, "byteLength": 240 })];
    buffers.extend(extra.iter().map(|u| serde_json::json!({ "uri": u, "byteLength": 240 })));
    serde_json::json!({
        "asset": { "version": "2.0" },
        "scene": 0,
        "scenes": [{ "nodes": [0] }],
        "nodes": [{ "mesh": 0 }],
        "meshes": [{ "primitives": [{ "attributes": { "POSITION": 0 }, "indices": 1 }] }],
        "accessors": [
            { "bufferView": 0, "componentType": 5126, "count": 8, "type": "VEC3",
              "min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 1.0] },
            { "bufferView": 1, "componentType": 5125, "count": 36, "type": "SCALAR" }
        ],
        "bufferViews": [
            { "buffer": 0, "byteOffset": 0, "byteLength": 96 },
            { "buffer": 0, "byteOffset": 96, "byteLength": 144 }
        ],
        "buffers": buffers
    })
    .to_string()
}

/// `dir/secret.bin` (a valid cube buffer: read, it would become the mesh) and the folder
/// `dir/model/` the glTF lives in.
fn layout() -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("secret.bin"), cube_buffer()).unwrap();
    let model = dir.path().join("model");
    std::fs::create_dir(&model).unwrap();
    (dir, model)
}

/// Reads `model/m.gltf` (holding `json`) with a cap of `cap_mb`, on a thread: a read that hangs
/// or runs long fails the test after five seconds instead of stalling it.
fn read_within(model: &Path, json: &str, cap_mb: u64) -> (Result<Mesh, MeshError>, Duration) {
    let path = model.join("m.gltf");
    std::fs::write(&path, json).unwrap();
    let (send, receive) = mpsc::channel();
    let start = Instant::now();
    std::thread::spawn(move || drop(send.send(read_mesh(&path, cap_mb))));
    let read =
        receive.recv_timeout(Duration::from_secs(5)).unwrap_or_else(|_| panic!("no answer in 5 s: {json}"));
    (read, start.elapsed())
}

fn assert_refused(model: &Path, uri: &str, cap_mb: u64, says: &str) {
    let (read, took) = read_within(model, &gltf_json(uri, &[]), cap_mb);
    let error = read.expect_err(uri).to_string();
    assert!(error.contains(says), "{uri}: {error}");
    if !error.contains("input cap") {
        assert!(error.contains(&format!("'{uri}'")), "the URI is named: {error}");
    }
    assert!(took <= Duration::from_secs(1), "{uri}: {took:?}");
}

#[test]
fn buffer_uris_outside_the_folder_are_refused_and_nothing_is_read() {
    let (dir, model) = layout();
    let secret = dir.path().join("secret.bin");
    assert_refused(&model, "../secret.bin", 10, "leads out of the glTF's folder");
    assert_refused(&model, "%2e%2e/secret.bin", 10, "leads out of the glTF's folder");
    assert_refused(&model, "sub/../../secret.bin", 10, "leads out of the glTF's folder");
    assert_refused(&model, "..%2Fsecret.bin", 10, "leads out of the glTF's folder");
    assert_refused(&model, secret.to_str().unwrap(), 10, "is an absolute path");
    assert_refused(&model, &format!("file://{}", secret.display()), 10, "has a scheme");
    assert_refused(&model, "%2Fetc%2Fpasswd", 10, "is an absolute path");
    assert_refused(&model, "/etc/passwd", 10, "is an absolute path");
    assert_refused(&model, "https://example.com/cube.bin", 10, "has a scheme");
    assert_refused(&model, "missing.bin", 10, "does not exist");
    assert_refused(&model, "", 10, "names no file");
    assert_refused(&model, "bad%zzname.bin", 10, "'%'");
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink(&secret, model.join("link.bin")).unwrap();
        assert_refused(&model, "link.bin", 10, "through a symbolic link");
        std::os::unix::fs::symlink("/dev/zero", model.join("zero.bin")).unwrap();
        assert_refused(&model, "zero.bin", 10, "through a symbolic link");
        std::os::unix::fs::symlink(dir.path(), model.join("up")).unwrap();
        assert_refused(&model, "up/secret.bin", 10, "through a symbolic link");
    }
}

#[cfg(unix)]
#[test]
fn fifos_devices_and_folders_in_the_folder_are_refused_without_blocking() {
    let (_dir, model) = layout();
    let made = std::process::Command::new("mkfifo").arg(model.join("pipe.bin")).status().unwrap();
    assert!(made.success());
    assert_refused(&model, "pipe.bin", 10, "is not a regular file (it is a FIFO)");
    std::fs::create_dir(model.join("folder.bin")).unwrap();
    assert_refused(&model, "folder.bin", 10, "is not a regular file (it is a directory)");
    // A FIFO that no accessor uses is never opened: the cube reads.
    std::fs::write(model.join("cube.bin"), cube_buffer()).unwrap();
    let (read, took) = read_within(&model, &gltf_json("cube.bin", &["pipe.bin", "../secret.bin"]), 10);
    assert_eq!(read.expect("the used buffer reads").triangles.len(), 12);
    assert!(took <= Duration::from_secs(1), "{took:?}");
}

#[test]
fn a_buffer_file_past_the_cap_is_refused_before_it_is_read() {
    let (_dir, model) = layout();
    // 6 GB that take no disk (sparse), each byte a zero: read, it would take seconds and memory.
    let huge = std::fs::File::create(model.join("huge.bin")).unwrap();
    huge.set_len(6_000_000_000).unwrap();
    assert_refused(&model, "huge.bin", 1, "over the input cap of 1 MB");
    // The glTF and its buffer share the cap: 600 kB each pass 1 MB together.
    let mut big = cube_buffer();
    big.resize(600_000, 0);
    std::fs::write(model.join("big.bin"), &big).unwrap();
    let padded = format!("{}{}", gltf_json("big.bin", &[]), " ".repeat(600_000));
    let (read, _) = read_within(&model, &padded, 1);
    assert!(read.expect_err("over the cap").to_string().contains("over the input cap"));
    let (read, _) = read_within(&model, &gltf_json("big.bin", &[]), 1);
    assert_eq!(read.expect("under the cap").triangles.len(), 12);
}

#[test]
fn relative_encoded_and_linked_inside_uris_still_read() {
    let (_dir, model) = layout();
    std::fs::create_dir(model.join("sub")).unwrap();
    std::fs::write(model.join("my buf.bin"), cube_buffer()).unwrap();
    std::fs::write(model.join("sub/cube.bin"), cube_buffer()).unwrap();
    for uri in ["my%20buf.bin", "./sub/cube.bin", "sub/../my%20buf.bin", "sub%2Fcube.bin"] {
        let (read, _) = read_within(&model, &gltf_json(uri, &[]), 10);
        assert_eq!(read.unwrap_or_else(|e| panic!("{uri}: {e}")).triangles.len(), 12, "{uri}");
    }
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink("sub/cube.bin", model.join("inside.bin")).unwrap();
        let (read, _) = read_within(&model, &gltf_json("inside.bin", &[]), 10);
        assert_eq!(read.expect("a link inside the folder").triangles.len(), 12);
    }
}
