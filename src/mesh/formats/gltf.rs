//! glTF 2.0, as JSON (`.gltf` with external or embedded `data:` buffers) or binary (`.glb`),
//! through the `gltf` crate (the maintained reader of the format). Tightly packed accessors, what
//! exporters write, are read in parallel straight from their bytes; strided and sparse ones go
//! through the crate's accessor reader. Every triangle primitive (triangles, strips, fans) of
//! every mesh instance in the default scene (else the first one, else every root node) is read
//! with its node's world transform applied, in f64; a mirroring transform flips the winding back
//! so that the solid still faces out. Draco-compressed geometry, quantized positions, point or
//! line primitives, non-integer indices and strides shorter than their elements are refused with
//! a message that says what to do. A buffer file is read only when an accessor read here needs
//! it, and only if its URI is relative, percent-decoded, inside the glTF's folder (also once links
//! are resolved) and a regular file; it counts against the input cap with the glTF itself
//! (`gltf_buffers`).

use std::borrow::Cow;
use std::path::Path;

use gltf::accessor::{DataType, Dimensions};
use gltf::mesh::Mode;
use nalgebra::{Matrix4, Point3};
use rayon::prelude::*;

use super::gltf_buffers::buffers_needed;
use super::{malformed, Format};
use crate::mesh::{Mesh, MeshError};

const DRACO: &str = "KHR_draco_mesh_compression";

/// Whether `bytes` are a GLB: the `glTF` magic and a length field equal to the file's length.
pub(crate) fn is_glb(bytes: &[u8]) -> bool {
    let length = bytes.get(8..12).map(|l| u32::from_le_bytes([l[0], l[1], l[2], l[3]]) as usize);
    bytes.starts_with(b"glTF") && length == Some(bytes.len())
}

/// Whether the file's start (byte-order mark stripped) is glTF JSON: an object with an `"asset"`.
pub(crate) fn has_json_header(start: &[u8]) -> bool {
    start.trim_ascii_start().starts_with(b"{") && memchr::memmem::find(start, b"\"asset\"").is_some()
}

/// Parses glTF JSON or GLB bytes; `path` locates external buffer files, which share the cap of
/// `max_input_mb` with `bytes`.
pub(crate) fn parse_gltf(bytes: &[u8], path: &Path, max_input_mb: u64) -> Result<Mesh, MeshError> {
    let gltf = gltf::Gltf::from_slice_without_validation(bytes)
        .map_err(|e| malformed(Format::Gltf, e.to_string()))?;
    // Draco first: validation only calls it an unsupported extension.
    if gltf.extensions_used().any(|e| e == DRACO) {
        return Err(draco());
    }
    validate(gltf.document.as_json())?;

    let nodes = gltf.nodes().count();
    let roots: Vec<gltf::Node> = match gltf.default_scene().or_else(|| gltf.scenes().next()) {
        Some(scene) => scene.nodes().collect(),
        None => {
            let mut is_child = vec![false; nodes];
            gltf.nodes().flat_map(|n| n.children()).for_each(|c| is_child[c.index()] = true);
            gltf.nodes().filter(|n| !is_child[n.index()]).collect()
        }
    };
    // The mesh instances with their world transforms, in the order they are appended.
    let mut instances: Vec<(gltf::Mesh, Matrix4<f64>)> = Vec::new();
    let mut visited = vec![false; nodes];
    let mut stack: Vec<(gltf::Node, Matrix4<f64>)> =
        roots.into_iter().map(|n| (n, Matrix4::identity())).collect();
    while let Some((node, parent)) = stack.pop() {
        if std::mem::replace(&mut visited[node.index()], true) {
            return Err(malformed(
                Format::Gltf,
                format!("node {} is reached twice: the nodes are not a tree", node.index()),
            ));
        }
        let local = node.transform().matrix();
        let world = parent * Matrix4::from_fn(|r, c| f64::from(local[c][r]));
        if let Some(instance) = node.mesh() {
            instances.push((instance, world));
        }
        stack.extend(node.children().map(|child| (child, world)));
    }
    let buffers = buffers_needed(&gltf, &instances, path, bytes.len(), max_input_mb)?;
    let mut mesh = Mesh::default();
    for (instance, world) in &instances {
        for primitive in instance.primitives() {
            append_primitive(&mut mesh, instance, &primitive, world, &buffers)?;
        }
    }
    Ok(mesh)
}

/// The `gltf` crate's validation, after the one check it assumes: its POSITION rule indexes the
/// accessors before their indices are checked, and panicked on one past the end.
fn validate(root: &gltf_json::Root) -> Result<(), MeshError> {
    use gltf_json::validation::Validate;
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            let positions =
                primitive.attributes.get(&gltf_json::validation::Checked::Valid(gltf::Semantic::Positions));
            if let Some(accessor) = positions.filter(|a| a.value() >= root.accessors.len()) {
                return Err(malformed(
                    Format::Gltf,
                    format!(
                        "mesh {m}, primitive {p}: POSITION is accessor {}, but the file has {} accessors",
                        accessor.value(),
                        root.accessors.len()
                    ),
                ));
            }
        }
    }
    let mut errors = Vec::new();
    root.validate(root, gltf_json::Path::new, &mut |path, error| errors.push((path(), error)));
    if errors.is_empty() {
        Ok(())
    } else {
        Err(malformed(Format::Gltf, gltf::Error::Validation(errors).to_string()))
    }
}

fn draco() -> MeshError {
    MeshError::Unsupported {
        reason: format!("the glTF geometry is Draco-compressed ({DRACO}), which cutsim does not decode; export it without Draco compression (e.g. gltf-transform copy IN OUT)"),
    }
}

fn append_primitive(
    mesh: &mut Mesh,
    instance: &gltf::Mesh,
    primitive: &gltf::Primitive,
    world: &Matrix4<f64>,
    buffers: &[Cow<[u8]>],
) -> Result<(), MeshError> {
    let name = || {
        let mesh_name =
            instance.name().map_or_else(|| format!("mesh {}", instance.index()), |n| format!("mesh '{n}'"));
        format!("{mesh_name}, primitive {}", primitive.index())
    };
    let mode = primitive.mode();
    if !matches!(mode, Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan) {
        return Err(MeshError::Unsupported {
            reason: format!(
                "glTF {} draws {mode:?}, not triangles; points and lines bound no solid: remove that primitive or export the surface",
                name()
            ),
        });
    }
    let reader = primitive.reader(|b| buffers.get(b.index()).map(|d| &d[..]));
    let to_world =
        |[x, y, z]: [f32; 3]| world.transform_point(&Point3::new(f64::from(x), f64::from(y), f64::from(z)));
    let first = mesh.positions.len();
    // The crate's reader takes positions as f32 and would panic on indices of another type, so
    // both types are checked first.
    let positions = primitive
        .get(&gltf::Semantic::Positions)
        .ok_or_else(|| malformed(Format::Gltf, format!("{} has no POSITION attribute", name())))?;
    if (positions.data_type(), positions.dimensions()) != (DataType::F32, Dimensions::Vec3) {
        return Err(MeshError::Unsupported {
            reason: format!(
                "glTF {} stores POSITION as {:?} {:?}, not float VEC3 (quantized?); dequantize it first (e.g. gltf-transform dequantize IN OUT)",
                name(),
                positions.data_type(),
                positions.dimensions()
            ),
        });
    }
    readable(&positions).map_err(|why| malformed(Format::Gltf, format!("{}: POSITION {why}", name())))?;
    // An accessor without a buffer view is `count` zeros (before its sparse values): what it
    // costs is not bounded by the file's size, so it is asked for.
    crate::mesh::buffer::headroom(positions.count().saturating_mul(24), "glTF positions")?;
    match packed(&positions, buffers) {
        Some(bytes) => mesh.positions.par_extend(
            bytes.par_chunks_exact(12).map(|c| to_world(std::array::from_fn(|k| f32_at(c, 4 * k)))),
        ),
        None => mesh.positions.extend(
            reader
                .read_positions()
                .ok_or_else(|| malformed(Format::Gltf, format!("{} has no readable POSITION data", name())))?
                .map(to_world),
        ),
    }
    let count = mesh.positions.len() - first;
    let indices: Vec<u32> = match primitive.indices() {
        None => (0..count as u32).collect(),
        Some(accessor) => {
            let (data_type, dimensions) = (accessor.data_type(), accessor.dimensions());
            if !matches!(data_type, DataType::U8 | DataType::U16 | DataType::U32)
                || dimensions != Dimensions::Scalar
            {
                return Err(malformed(
                    Format::Gltf,
                    format!(
                        "{} has indices of type {data_type:?} {dimensions:?}, not unsigned integer SCALAR",
                        name()
                    ),
                ));
            }
            readable(&accessor)
                .map_err(|why| malformed(Format::Gltf, format!("{}: indices {why}", name())))?;
            match packed(&accessor, buffers) {
                Some(bytes) => match data_type {
                    DataType::U8 => bytes.par_iter().map(|&i| u32::from(i)).collect(),
                    DataType::U16 => bytes
                        .par_chunks_exact(2)
                        .map(|c| u32::from(u16::from_le_bytes([c[0], c[1]])))
                        .collect(),
                    _ => bytes
                        .par_chunks_exact(4)
                        .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
                        .collect(),
                },
                None => reader.read_indices().map(|i| i.into_u32().collect()).ok_or_else(|| {
                    malformed(Format::Gltf, format!("{} has no readable index data", name()))
                })?,
            }
        }
    };
    if indices.par_iter().max().is_some_and(|&i| i as usize >= count) {
        return Err(MeshError::IndexOutOfRange);
    }
    let mirrored = world.fixed_view::<3, 3>(0, 0).determinant() < 0.0;
    let base = first as u32;
    let turn = |t: [u32; 3]| {
        let [a, b, c] = t.map(|i| base + i);
        if mirrored {
            [a, c, b]
        } else {
            [a, b, c]
        }
    };
    let corners = indices.len();
    match mode {
        Mode::TriangleStrip => mesh.triangles.extend((0..corners.saturating_sub(2)).map(|i| {
            let (b, c) = if i % 2 == 0 { (i + 1, i + 2) } else { (i + 2, i + 1) };
            turn([indices[i], indices[b], indices[c]])
        })),
        Mode::TriangleFan => mesh
            .triangles
            .extend((1..corners.saturating_sub(1)).map(|i| turn([indices[0], indices[i], indices[i + 1]]))),
        _ => mesh.triangles.par_extend(indices.par_chunks_exact(3).map(|t| turn([t[0], t[1], t[2]]))),
    }
    Ok(())
}

/// The accessor's bytes, when its elements are tightly packed inside their buffer view (no stride
/// gap, no sparse values): read in parallel, where the `gltf` reader goes element by element.
/// `None` sends the accessor to that reader, which handles the rest.
fn packed<'a>(accessor: &gltf::Accessor, buffers: &'a [Cow<[u8]>]) -> Option<&'a [u8]> {
    if accessor.sparse().is_some() {
        return None;
    }
    let view = accessor.view()?;
    let length = accessor.count().checked_mul(accessor.size())?;
    if view.stride().is_some_and(|s| s != accessor.size())
        || accessor.offset().checked_add(length)? > view.length()
    {
        return None;
    }
    let start = view.offset().checked_add(accessor.offset())?;
    buffers.get(view.buffer().index())?.get(start..start.checked_add(length)?)
}

/// Refuses what the `gltf` reader would panic on, or do wrapping arithmetic on: an element stride
/// shorter than the element (it slices each element at the stride), a count of 0 (it computes
/// `offset + stride·(count − 1) + size` unchecked), spans past `usize`, and more elements than
/// its u32 counter holds; in the accessor's view and in its sparse views.
fn readable(accessor: &gltf::Accessor) -> Result<(), String> {
    let narrow = |view: Option<gltf::buffer::View>, size: usize| match view
        .and_then(|v| v.stride().map(|stride| (v.index(), stride)))
    {
        Some((index, stride)) if stride < size => {
            Err(format!("has byteStride {stride} in buffer view {index}, less than its {size}-byte elements"))
        }
        _ => Ok(()),
    };
    let span = |view: gltf::buffer::View, offset: usize, count: usize, size: usize| {
        let stride = view.stride().unwrap_or(size);
        let end = stride.checked_mul(count - 1).and_then(|s| s.checked_add(offset)?.checked_add(size));
        match (end, view.offset().checked_add(view.length())) {
            (Some(_), Some(_)) => Ok(()),
            _ => Err(format!("spans more bytes than can be addressed in buffer view {}", view.index())),
        }
    };
    let count = accessor.count();
    if count == 0 || u32::try_from(count).is_err() {
        return Err(format!("has count {count}, outside 1..=4294967295"));
    }
    narrow(accessor.view(), accessor.size())?;
    if let Some(view) = accessor.view() {
        span(view, accessor.offset(), count, accessor.size())?;
    }
    if let Some(sparse) = accessor.sparse() {
        let (indices, values) = (sparse.indices(), sparse.values());
        narrow(Some(indices.view()), indices.index_type().size())?;
        narrow(Some(values.view()), accessor.size())?;
        let sparse_count = sparse.count();
        if sparse_count == 0 {
            return Err("has a sparse count of 0".to_string());
        }
        span(indices.view(), indices.offset(), sparse_count, indices.index_type().size())?;
        span(values.view(), values.offset(), sparse_count, accessor.size())?;
    }
    Ok(())
}

/// The little-endian f32 at byte `at`.
fn f32_at(bytes: &[u8], at: usize) -> f32 {
    f32::from_le_bytes([bytes[at], bytes[at + 1], bytes[at + 2], bytes[at + 3]])
}
