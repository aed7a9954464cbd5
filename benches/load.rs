//! Loading speed (README "Performance"): each phase on the 1.31M-triangle icosphere (the mesh of
//! `trimesh.creation.icosphere(subdivisions=8)`, generated here, so no Python is needed) — parse
//! OBJ bytes, prepare (weld, topology, repair, volume), and the whole load + prepare from the
//! file — and every other format's parse against OBJ's on the same mesh, in the same run.
//! The inputs are written once to `target/bench-inputs/`; `benches/load_peers.py` times trimesh
//! on the same OBJ.

// criterion_main! defines the bench's `main`, which cannot carry a doc comment.
#![allow(missing_docs)]

use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};

use cutsim::generate::icosphere;
use cutsim::mesh::formats::write::{self, PlyEncoding};
use cutsim::mesh::{self, Mesh};

const CAP_MB: u64 = 100_000;

/// Writes the bytes of one file.
type Writer<'a> = &'a dyn Fn() -> Vec<u8>;

/// The icosphere in every format, written once; `(label, path)` with OBJ first.
fn inputs(mesh: &Mesh) -> Vec<(&'static str, PathBuf)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/bench-inputs");
    std::fs::create_dir_all(&dir).expect("target/ is writable");
    let files: [(&str, &str, Writer); 8] = [
        ("obj", "icosphere_8.obj", &|| write::obj(mesh)),
        ("stl_binary", "icosphere_8.stl", &|| write::binary_stl(mesh)),
        ("stl_ascii", "icosphere_8_ascii.stl", &|| write::ascii_stl(mesh).into_bytes()),
        ("ply_binary", "icosphere_8.ply", &|| write::ply(mesh, PlyEncoding::BinaryLittleEndian)),
        ("ply_ascii", "icosphere_8_ascii.ply", &|| write::ply(mesh, PlyEncoding::Ascii)),
        ("off", "icosphere_8.off", &|| write::off(mesh).into_bytes()),
        ("glb", "icosphere_8.glb", &|| write::glb(mesh, None)),
        ("gltf_embedded", "icosphere_8.gltf", &|| gltf_embedded(mesh)),
    ];
    files
        .into_iter()
        .map(|(label, name, bytes)| {
            let path = dir.join(name);
            if !path.exists() {
                std::fs::write(&path, bytes()).expect("target/ is writable");
            }
            (label, path)
        })
        .collect()
}

/// A `.gltf` whose buffer is a base64 `data:` URI: the GLB's chunks, re-packed as text.
fn gltf_embedded(mesh: &Mesh) -> Vec<u8> {
    use base64::Engine;
    let glb = write::glb(mesh, None);
    let json_length = u32::from_le_bytes(glb[12..16].try_into().expect("4 bytes")) as usize;
    let mut json: serde_json::Value = serde_json::from_slice(&glb[20..20 + json_length]).expect("JSON");
    let bin = &glb[20 + json_length + 8..];
    let data = base64::engine::general_purpose::STANDARD.encode(bin);
    json["buffers"][0]["uri"] = format!("data:application/octet-stream;base64,{data}").into();
    json.to_string().into_bytes()
}

fn load(c: &mut Criterion) {
    let sphere = icosphere(8, 1.0);
    let triangles = sphere.triangles.len() as u64;
    let files = inputs(&sphere);
    for (label, path) in &files {
        let size = std::fs::metadata(path).map(|m| m.len()).unwrap_or(0);
        eprintln!("load/{label}: {triangles} triangles, {:.1} MB", size as f64 / 1e6);
    }
    let mut group = c.benchmark_group("load");
    group.sample_size(10).warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(6));
    group.throughput(Throughput::Elements(triangles));
    for (label, path) in &files {
        group.bench_function(format!("parse/{label}"), |b| {
            b.iter(|| mesh::read_mesh(black_box(path), CAP_MB).expect("reads"))
        });
    }
    let obj = &files[0].1;
    let raw = mesh::read_mesh(obj, CAP_MB).expect("reads");
    group.bench_function("prepare/obj", |b| {
        b.iter_batched(
            || raw.clone(),
            |raw| mesh::prepare(black_box(raw)).expect("a solid"),
            BatchSize::LargeInput,
        )
    });
    group.bench_function("load_prepare/obj", |b| b.iter(|| mesh::load(black_box(obj)).expect("loads")));
    group.finish();
}

criterion_group!(benches, load);
criterion_main!(benches);
