//! A small builder over `gltf-json`'s typed glTF 2.0 schema: it appends typed arrays to one binary
//! buffer (each view 4-byte aligned, as the spec asks), creates the accessors with the `min`/`max`
//! that positions and animation times must carry, and packs the JSON and the buffer into a GLB
//! container with the `gltf` crate's writer. The schema types keep every index typed, so a mesh
//! can only name an accessor and a channel only a node.

use std::borrow::Cow;
use std::collections::BTreeMap;

use gltf_json as json;
use json::accessor::{ComponentType, GenericComponentType, Type};
use json::buffer::Target;
use json::mesh::{Mode, Semantic};
use json::validation::{Checked::Valid, USize64};
use json::{Accessor, Index};

/// A glTF document under construction and its binary buffer.
pub(super) struct GlbWriter {
    root: json::Root,
    bin: Vec<u8>,
}

/// One primitive before it is attached to a mesh: what to draw and how.
pub(super) struct Part {
    pub(super) positions: Index<Accessor>,
    pub(super) indices: Option<Index<Accessor>>,
    pub(super) material: Index<json::Material>,
    pub(super) mode: Mode,
}

impl GlbWriter {
    pub(super) fn new() -> Self {
        let mut root = json::Root::default();
        root.asset.generator = Some(format!("cutsim {}", env!("CARGO_PKG_VERSION")));
        Self { root, bin: Vec::new() }
    }

    /// Appends `bytes` as one buffer view, padded to a multiple of 4 bytes.
    fn view(&mut self, bytes: &[u8], target: Option<Target>) -> Index<json::buffer::View> {
        let offset = self.bin.len();
        self.bin.extend_from_slice(bytes);
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        self.root.push(json::buffer::View {
            buffer: Index::new(0),
            byte_length: USize64::from(bytes.len()),
            byte_offset: Some(USize64::from(offset)),
            byte_stride: None,
            name: None,
            target: target.map(Valid),
            extensions: None,
            extras: Default::default(),
        })
    }

    fn accessor(
        &mut self,
        bytes: &[u8],
        count: usize,
        kind: (ComponentType, Type),
        target: Option<Target>,
        bounds: Option<(Vec<f32>, Vec<f32>)>,
    ) -> Index<Accessor> {
        let view = self.view(bytes, target);
        let (min, max) = bounds.map_or((None, None), |(lo, hi)| (Some(lo.into()), Some(hi.into())));
        self.root.push(Accessor {
            buffer_view: Some(view),
            byte_offset: Some(USize64(0)),
            count: USize64::from(count),
            component_type: Valid(GenericComponentType(kind.0)),
            type_: Valid(kind.1),
            min,
            max,
            name: None,
            normalized: false,
            sparse: None,
            extensions: None,
            extras: Default::default(),
        })
    }

    /// Vertex positions (VEC3 float) with their bounds. `points` must not be empty.
    pub(super) fn positions(&mut self, points: &[[f32; 3]]) -> Index<Accessor> {
        let mut lo = [f32::INFINITY; 3];
        let mut hi = [f32::NEG_INFINITY; 3];
        for p in points {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let bytes: Vec<u8> = points.iter().flatten().flat_map(|v| v.to_le_bytes()).collect();
        let bounds = Some((lo.to_vec(), hi.to_vec()));
        self.accessor(
            &bytes,
            points.len(),
            (ComponentType::F32, Type::Vec3),
            Some(Target::ArrayBuffer),
            bounds,
        )
    }

    /// Vertex indices (SCALAR u32). `indices` must not be empty.
    pub(super) fn indices(&mut self, indices: &[u32]) -> Index<Accessor> {
        let bytes: Vec<u8> = indices.iter().flat_map(|v| v.to_le_bytes()).collect();
        let kind = (ComponentType::U32, Type::Scalar);
        self.accessor(&bytes, indices.len(), kind, Some(Target::ElementArrayBuffer), None)
    }

    /// Animation key times in seconds (SCALAR float, strictly increasing) with their bounds.
    pub(super) fn times(&mut self, times: &[f32]) -> Index<Accessor> {
        let bytes: Vec<u8> = times.iter().flat_map(|v| v.to_le_bytes()).collect();
        let bounds = Some((vec![times[0]], vec![times[times.len() - 1]]));
        self.accessor(&bytes, times.len(), (ComponentType::F32, Type::Scalar), None, bounds)
    }

    /// Unit quaternions `[x, y, z, w]` (VEC4 float), the output of a rotation channel.
    pub(super) fn rotations(&mut self, rotations: &[[f32; 4]]) -> Index<Accessor> {
        let bytes: Vec<u8> = rotations.iter().flatten().flat_map(|v| v.to_le_bytes()).collect();
        self.accessor(&bytes, rotations.len(), (ComponentType::F32, Type::Vec4), None, None)
    }

    /// A matte material of colour `rgba`; alpha below 1 blends (the robot is see-through).
    pub(super) fn material(&mut self, name: &str, rgba: [f32; 4]) -> Index<json::Material> {
        let mut material = json::Material {
            name: Some(name.into()),
            alpha_mode: Valid(if rgba[3] < 1.0 {
                json::material::AlphaMode::Blend
            } else {
                json::material::AlphaMode::Opaque
            }),
            ..Default::default()
        };
        material.pbr_metallic_roughness.base_color_factor = json::material::PbrBaseColorFactor(rgba);
        material.pbr_metallic_roughness.metallic_factor = json::material::StrengthFactor(0.0);
        material.pbr_metallic_roughness.roughness_factor = json::material::StrengthFactor(0.8);
        self.root.push(material)
    }

    /// A mesh of `parts`.
    pub(super) fn mesh(&mut self, name: &str, parts: Vec<Part>) -> Index<json::Mesh> {
        let primitives = parts
            .into_iter()
            .map(|part| json::mesh::Primitive {
                attributes: BTreeMap::from([(Valid(Semantic::Positions), part.positions)]),
                indices: part.indices,
                material: Some(part.material),
                mode: Valid(part.mode),
                targets: None,
                extensions: None,
                extras: Default::default(),
            })
            .collect();
        self.root.push(json::Mesh {
            name: Some(name.into()),
            primitives,
            weights: None,
            extensions: None,
            extras: Default::default(),
        })
    }

    pub(super) fn node(&mut self, node: json::Node) -> Index<json::Node> {
        self.root.push(node)
    }

    /// Makes `child` a child of `parent`.
    pub(super) fn adopt(&mut self, parent: Index<json::Node>, child: Index<json::Node>) {
        self.root.nodes[parent.value()].children.get_or_insert_with(Vec::new).push(child);
    }

    /// A LINEAR rotation channel on `node` from key `times` to `rotations`.
    pub(super) fn rotation_channel(
        &mut self,
        animation: &mut json::Animation,
        node: Index<json::Node>,
        times: Index<Accessor>,
        rotations: &[[f32; 4]],
    ) {
        let output = self.rotations(rotations);
        let sampler = Index::push(
            &mut animation.samplers,
            json::animation::Sampler {
                input: times,
                interpolation: Valid(json::animation::Interpolation::Linear),
                output,
                extensions: None,
                extras: Default::default(),
            },
        );
        animation.channels.push(json::animation::Channel {
            sampler,
            target: json::animation::Target {
                node,
                path: Valid(json::animation::Property::Rotation),
                extensions: None,
                extras: Default::default(),
            },
            extensions: None,
            extras: Default::default(),
        });
    }

    pub(super) fn animation(&mut self, animation: json::Animation) {
        self.root.push(animation);
    }

    /// The GLB bytes of a document whose one scene has the root nodes `roots`.
    pub(super) fn finish(
        mut self,
        scene_name: &str,
        roots: Vec<Index<json::Node>>,
    ) -> anyhow::Result<Vec<u8>> {
        self.root.buffers.push(json::Buffer {
            byte_length: USize64::from(self.bin.len()),
            name: None,
            uri: None,
            extensions: None,
            extras: Default::default(),
        });
        let scene = self.root.push(json::Scene {
            name: Some(scene_name.into()),
            nodes: roots,
            extensions: None,
            extras: Default::default(),
        });
        self.root.scene = Some(scene);
        let json_text = json::serialize::to_string(&self.root)?;
        let glb = gltf::binary::Glb {
            // `to_writer` computes the lengths itself; the header here only fills the struct.
            header: gltf::binary::Header { magic: *b"glTF", version: 2, length: 0 },
            json: Cow::Owned(json_text.into_bytes()),
            bin: Some(Cow::Owned(self.bin)),
        };
        Ok(glb.to_vec()?)
    }
}

/// A node named `name` with an optional mesh, translation and rotation `[x, y, z, w]`.
pub(super) fn node(
    name: &str,
    mesh: Option<Index<json::Mesh>>,
    translation: Option<[f32; 3]>,
    rotation: Option<[f32; 4]>,
) -> json::Node {
    json::Node {
        name: Some(name.into()),
        mesh,
        translation,
        rotation: rotation.map(json::scene::UnitQuaternion),
        ..Default::default()
    }
}
