//! glTF 2.0 output of a [`Model`]: binary `.glb` ([`to_glb`]) or JSON `.gltf`
//! with the buffer embedded as a base64 data URI or in a separate `.bin` file
//! ([`to_gltf`]).
//!
//! The document is built with the `gltf-json` crate's typed structures, so
//! property names and enumerated values (component types, buffer targets,
//! primitive modes, alpha modes) are the specification's. Layout:
//!
//! * one buffer: every part's positions (`f32` × 3, little-endian), then
//!   every part's triangle indices (`u32`); both runs are 4-byte aligned and
//!   the buffer's `byteLength` is its exact length;
//! * two buffer views: vertices (`ARRAY_BUFFER`, `byteStride` 12, shared by
//!   the position accessors) and indices (`ELEMENT_ARRAY_BUFFER`);
//! * per part: a `POSITION` accessor with the exact `min`/`max` of its `f32`
//!   values, an index accessor, a mesh with one `TRIANGLES` primitive and a
//!   node, both named after the part ([`super::part_name`]);
//! * the nodes grouped under three named nodes, `polygons`,
//!   `extremal lines` and `swaths`, in one scene;
//! * one material per palette entry used, `doubleSided`, `BLEND` when its
//!   alpha is below 1, emissive for the light.
//!
//! No normals are written: glTF viewers then shade with flat normals, as the
//! specification requires.

use base64::Engine as _;
use gltf_json as json;
use json::validation::Checked::Valid;
use json::validation::USize64;

use super::{Model, PartKind, MATERIALS};

/// Where the buffer of a `.gltf` document goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Buffer<'a> {
    /// Inside the JSON, as a `data:application/octet-stream;base64,` URI.
    Embedded,
    /// In a separate file with this relative URI (for example `scene.bin`);
    /// the caller writes the bytes returned by [`to_gltf`] there.
    External(&'a str),
}

/// The binary glTF (`.glb`) of the model.
pub fn to_glb(model: &Model) -> Vec<u8> {
    let bin = buffer_bytes(model);
    let root = document(model, bin.len(), None);
    let mut json = json::serialize::to_vec(&root).expect("a glTF document serialises");
    while json.len() % 4 != 0 {
        json.push(b' ');
    }
    let mut bin = bin;
    while bin.len() % 4 != 0 {
        bin.push(0);
    }
    let bin_chunk = if bin.is_empty() { 0 } else { 8 + bin.len() };
    let total = 12 + 8 + json.len() + bin_chunk;
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    if !bin.is_empty() {
        out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&bin);
    }
    out
}

/// The JSON glTF (`.gltf`) of the model and its buffer's bytes. With
/// [`Buffer::Embedded`] the bytes are already inside the JSON (the returned
/// vector is still the buffer, for reference); with [`Buffer::External`] the
/// caller must write them to the given URI.
pub fn to_gltf(model: &Model, buffer: Buffer<'_>) -> (String, Vec<u8>) {
    let bin = buffer_bytes(model);
    let uri = match buffer {
        Buffer::Embedded => format!(
            "data:application/octet-stream;base64,{}",
            base64::engine::general_purpose::STANDARD.encode(&bin)
        ),
        Buffer::External(name) => name.to_string(),
    };
    let root = document(model, bin.len(), Some(uri));
    let text = json::serialize::to_string_pretty(&root).expect("a glTF document serialises");
    (text, bin)
}

/// Positions of every part, then indices of every part.
fn buffer_bytes(model: &Model) -> Vec<u8> {
    let (nv, nt) = model.counts();
    let mut out = Vec::with_capacity(12 * nv + 12 * nt);
    for p in &model.parts {
        for v in &p.positions {
            for x in v {
                out.extend_from_slice(&x.to_le_bytes());
            }
        }
    }
    for p in &model.parts {
        for t in &p.triangles {
            for i in t {
                out.extend_from_slice(&i.to_le_bytes());
            }
        }
    }
    out
}

fn document(model: &Model, byte_length: usize, uri: Option<String>) -> json::Root {
    let mut root = json::Root {
        asset: json::Asset {
            generator: Some(format!("antipenumbra {}", env!("CARGO_PKG_VERSION"))),
            ..Default::default()
        },
        ..Default::default()
    };
    let (nv, _) = model.counts();
    let vertex_bytes = 12 * nv;
    let buffer = root.push(json::Buffer {
        byte_length: USize64(byte_length as u64),
        name: Some("antipenumbra".into()),
        uri,
        extensions: None,
        extras: Default::default(),
    });
    let view = |root: &mut json::Root, name: &str, offset: usize, len: usize, target, stride| {
        root.push(json::buffer::View {
            buffer,
            byte_length: USize64(len as u64),
            byte_offset: Some(USize64(offset as u64)),
            byte_stride: stride,
            name: Some(name.into()),
            target: Some(Valid(target)),
            extensions: None,
            extras: Default::default(),
        })
    };
    let vertices = view(
        &mut root,
        "vertices",
        0,
        vertex_bytes,
        json::buffer::Target::ArrayBuffer,
        Some(json::buffer::Stride(12)),
    );
    let indices = view(
        &mut root,
        "indices",
        vertex_bytes,
        byte_length - vertex_bytes,
        json::buffer::Target::ElementArrayBuffer,
        None,
    );
    // materials: the palette entries used, in palette order
    let used = model.used_materials();
    let mut material_index = vec![None; MATERIALS.len()];
    for &m in &used {
        let spec = &MATERIALS[m];
        let blend = spec.color[3] < 1.0;
        material_index[m] = Some(root.push(json::Material {
            name: Some(spec.name.into()),
            double_sided: true,
            alpha_mode: Valid(if blend {
                json::material::AlphaMode::Blend
            } else {
                json::material::AlphaMode::Opaque
            }),
            emissive_factor: json::material::EmissiveFactor(spec.emissive),
            pbr_metallic_roughness: json::material::PbrMetallicRoughness {
                base_color_factor: json::material::PbrBaseColorFactor(spec.color),
                metallic_factor: json::material::StrengthFactor(0.0),
                roughness_factor: json::material::StrengthFactor(0.8),
                ..Default::default()
            },
            ..Default::default()
        }));
    }
    let mut groups: [Vec<json::Index<json::Node>>; 3] = Default::default();
    let (mut voff, mut ioff) = (0usize, 0usize);
    for part in &model.parts {
        let (lo, hi) = bounds(&part.positions);
        let pos = root.push(json::Accessor {
            buffer_view: Some(vertices),
            byte_offset: Some(USize64(voff as u64)),
            count: USize64(part.positions.len() as u64),
            component_type: Valid(json::accessor::GenericComponentType(
                json::accessor::ComponentType::F32,
            )),
            extensions: None,
            extras: Default::default(),
            type_: Valid(json::accessor::Type::Vec3),
            min: Some(json::Value::from(lo.to_vec())),
            max: Some(json::Value::from(hi.to_vec())),
            name: Some(format!("{} positions", part.name)),
            normalized: false,
            sparse: None,
        });
        let idx = root.push(json::Accessor {
            buffer_view: Some(indices),
            byte_offset: Some(USize64(ioff as u64)),
            count: USize64(3 * part.triangles.len() as u64),
            component_type: Valid(json::accessor::GenericComponentType(
                json::accessor::ComponentType::U32,
            )),
            extensions: None,
            extras: Default::default(),
            type_: Valid(json::accessor::Type::Scalar),
            min: None,
            max: None,
            name: Some(format!("{} indices", part.name)),
            normalized: false,
            sparse: None,
        });
        voff += 12 * part.positions.len();
        ioff += 12 * part.triangles.len();
        let mesh = root.push(json::Mesh {
            extensions: None,
            extras: Default::default(),
            name: Some(part.name.clone()),
            primitives: vec![json::mesh::Primitive {
                attributes: [(Valid(json::mesh::Semantic::Positions), pos)]
                    .into_iter()
                    .collect(),
                extensions: None,
                extras: Default::default(),
                indices: Some(idx),
                material: material_index[part.material],
                mode: Valid(json::mesh::Mode::Triangles),
                targets: None,
            }],
            weights: None,
        });
        let node = root.push(json::Node {
            mesh: Some(mesh),
            name: Some(part.name.clone()),
            ..Default::default()
        });
        let g = match part.kind {
            PartKind::Light | PartKind::Hole(_) => 0,
            PartKind::Line { .. } => 1,
            PartKind::Swath { .. } => 2,
        };
        groups[g].push(node);
    }
    let mut top = Vec::new();
    for (name, children) in ["polygons", "extremal lines", "swaths"]
        .into_iter()
        .zip(groups)
    {
        if children.is_empty() {
            continue;
        }
        top.push(root.push(json::Node {
            children: Some(children),
            name: Some(name.into()),
            ..Default::default()
        }));
    }
    let scene = root.push(json::Scene {
        extensions: None,
        extras: Default::default(),
        name: Some("antipenumbra".into()),
        nodes: top,
    });
    root.scene = Some(scene);
    if model.parts.is_empty() {
        // nothing to reference the empty buffer and views: leave them out
        root.buffers.clear();
        root.buffer_views.clear();
    }
    root
}

fn bounds(ps: &[[f32; 3]]) -> ([f32; 3], [f32; 3]) {
    let mut lo = [f32::INFINITY; 3];
    let mut hi = [f32::NEG_INFINITY; 3];
    for p in ps {
        for j in 0..3 {
            lo[j] = lo[j].min(p[j]);
            hi[j] = hi[j].max(p[j]);
        }
    }
    (lo, hi)
}
