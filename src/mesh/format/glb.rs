//! Binary glTF 2.0 (GLB): the JSON through `gltf-json`, the container by
//! hand (a 12-byte header, a JSON chunk padded with spaces, a BIN chunk
//! padded with zeros, each with its 8-byte chunk header).
//!
//! Each surface with triangles is one mesh, one node and one material:
//! positions (with their bounds, as glTF requires), unit normals, u32
//! indices (never 16-bit, so that no mesh outgrows them), and a
//! metal-free PBR material whose base colour is the surface's linear
//! diffuse colour and whose roughness follows its Phong shininess. glTF's
//! +Y is up and its axes right-handed, as the slice's x, y, z are.

use std::collections::BTreeMap;
use std::io::{self, Write};

use gltf_json as json;
use json::validation::Checked::Valid;
use json::validation::USize64;

use super::f32s;
use crate::mesh::{SliceMesh, SurfaceMesh};

const MAGIC: &[u8; 4] = b"glTF";
const JSON_CHUNK: u32 = 0x4E4F_534A;
const BIN_CHUNK: u32 = 0x004E_4942;

pub fn write(out: &mut impl Write, mesh: &SliceMesh) -> io::Result<()> {
    let mut root = json::Root {
        asset: json::Asset {
            generator: Some(format!("imp4 {}", env!("CARGO_PKG_VERSION"))),
            ..Default::default()
        },
        ..Default::default()
    };
    let mut bin: Vec<u8> = Vec::new();
    let surfaces: Vec<&SurfaceMesh> = mesh
        .surfaces
        .iter()
        .filter(|s| !s.geometry.triangles.is_empty())
        .collect();
    let buffer = (!surfaces.is_empty()).then(|| {
        root.push(json::Buffer {
            byte_length: USize64(0),
            extensions: None,
            extras: Default::default(),
            name: None,
            uri: None,
        })
    });
    let mut nodes = Vec::new();
    for surface in surfaces {
        let buffer = buffer.expect("a surface with triangles has a buffer");
        let geometry = &surface.geometry;
        let positions: Vec<[f32; 3]> = geometry.positions.iter().map(|p| f32s(*p)).collect();
        let (lo, hi) = positions.iter().fold(
            ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]),
            |(lo, hi), p| {
                (
                    std::array::from_fn(|a| lo[a].min(p[a])),
                    std::array::from_fn(|a| hi[a].max(p[a])),
                )
            },
        );
        let position_view = view(&mut root, &mut bin, buffer, positions.iter().flatten());
        let normals = geometry.normals.iter().flat_map(|n| f32s(*n));
        let normal_view = view(
            &mut root,
            &mut bin,
            buffer,
            normals.collect::<Vec<_>>().iter(),
        );
        let index_view = index_view(&mut root, &mut bin, buffer, &geometry.triangles);
        let count = geometry.positions.len();
        let position = accessor(
            &mut root,
            position_view,
            count,
            json::accessor::Type::Vec3,
            Some((lo, hi)),
            json::accessor::ComponentType::F32,
        );
        let normal = accessor(
            &mut root,
            normal_view,
            count,
            json::accessor::Type::Vec3,
            None,
            json::accessor::ComponentType::F32,
        );
        let indices = accessor(
            &mut root,
            index_view,
            3 * geometry.triangles.len(),
            json::accessor::Type::Scalar,
            None,
            json::accessor::ComponentType::U32,
        );
        let material = root.push(material(surface));
        let primitive = json::mesh::Primitive {
            attributes: BTreeMap::from([
                (Valid(json::mesh::Semantic::Positions), position),
                (Valid(json::mesh::Semantic::Normals), normal),
            ]),
            extensions: None,
            extras: Default::default(),
            indices: Some(indices),
            material: Some(material),
            mode: Valid(json::mesh::Mode::Triangles),
            targets: None,
        };
        let mesh = root.push(json::Mesh {
            extensions: None,
            extras: Default::default(),
            name: Some(surface.name.clone()),
            primitives: vec![primitive],
            weights: None,
        });
        nodes.push(root.push(json::Node {
            mesh: Some(mesh),
            name: Some(surface.name.clone()),
            ..Default::default()
        }));
    }
    if let Some(buffer) = buffer {
        root.buffers[buffer.value()].byte_length = USize64::from(bin.len());
    }
    // A scene with no nodes is left out: glTF allows no scene, and
    // readers refuse a scene without its `nodes`.
    if !nodes.is_empty() {
        let scene = root.push(json::Scene {
            extensions: None,
            extras: Default::default(),
            name: None,
            nodes,
        });
        root.scene = Some(scene);
    }
    let mut text = json::serialize::to_vec(&root).map_err(io::Error::other)?;
    container(out, &mut text, &mut bin)
}

/// A material of the surface's diffuse colour: no metal, a roughness
/// that grows as the Phong highlight widens ((2 / (n + 2))^(1/4)).
fn material(surface: &SurfaceMesh) -> json::Material {
    let m = &surface.material;
    let [r, g, b] = f32s(m.diffuse);
    json::Material {
        name: Some(surface.name.clone()),
        pbr_metallic_roughness: json::material::PbrMetallicRoughness {
            base_color_factor: json::material::PbrBaseColorFactor([r, g, b, 1.0]),
            metallic_factor: json::material::StrengthFactor(0.0),
            roughness_factor: json::material::StrengthFactor(
                (2.0 / (m.shininess + 2.0)).powf(0.25) as f32,
            ),
            ..Default::default()
        },
        ..Default::default()
    }
}

/// Appends f32s to the BIN chunk as a buffer view of vertex data.
fn view<'a>(
    root: &mut json::Root,
    bin: &mut Vec<u8>,
    buffer: json::Index<json::Buffer>,
    values: impl Iterator<Item = &'a f32>,
) -> json::Index<json::buffer::View> {
    let offset = bin.len();
    bin.extend(values.flat_map(|v| v.to_le_bytes()));
    push_view(
        root,
        buffer,
        offset,
        bin.len() - offset,
        json::buffer::Target::ArrayBuffer,
    )
}

fn index_view(
    root: &mut json::Root,
    bin: &mut Vec<u8>,
    buffer: json::Index<json::Buffer>,
    triangles: &[[u32; 3]],
) -> json::Index<json::buffer::View> {
    let offset = bin.len();
    bin.extend(triangles.iter().flatten().flat_map(|i| i.to_le_bytes()));
    let target = json::buffer::Target::ElementArrayBuffer;
    push_view(root, buffer, offset, bin.len() - offset, target)
}

fn push_view(
    root: &mut json::Root,
    buffer: json::Index<json::Buffer>,
    offset: usize,
    length: usize,
    target: json::buffer::Target,
) -> json::Index<json::buffer::View> {
    root.push(json::buffer::View {
        buffer,
        byte_length: USize64::from(length),
        byte_offset: Some(USize64::from(offset)),
        byte_stride: None,
        extensions: None,
        extras: Default::default(),
        name: None,
        target: Some(Valid(target)),
    })
}

fn accessor(
    root: &mut json::Root,
    view: json::Index<json::buffer::View>,
    count: usize,
    kind: json::accessor::Type,
    bounds: Option<([f32; 3], [f32; 3])>,
    component: json::accessor::ComponentType,
) -> json::Index<json::Accessor> {
    root.push(json::Accessor {
        buffer_view: Some(view),
        byte_offset: None,
        count: USize64::from(count),
        component_type: Valid(json::accessor::GenericComponentType(component)),
        extensions: None,
        extras: Default::default(),
        type_: Valid(kind),
        min: bounds.map(|(lo, _)| json::Value::from(Vec::from(lo))),
        max: bounds.map(|(_, hi)| json::Value::from(Vec::from(hi))),
        name: None,
        normalized: false,
        sparse: None,
    })
}

/// The GLB container around `text` (the JSON) and `bin`: both padded to
/// four bytes, the BIN chunk left out when empty.
fn container(out: &mut impl Write, text: &mut Vec<u8>, bin: &mut Vec<u8>) -> io::Result<()> {
    let pad = |v: &mut Vec<u8>, byte: u8| v.resize(v.len().next_multiple_of(4), byte);
    pad(text, b' ');
    pad(bin, 0);
    let chunks = 8 + text.len() + if bin.is_empty() { 0 } else { 8 + bin.len() };
    let too_big = || io::Error::other("the mesh is larger than a GLB file's 4 GiB");
    let length = u32::try_from(12 + chunks).map_err(|_| too_big())?;
    out.write_all(MAGIC)?;
    out.write_all(&2u32.to_le_bytes())?;
    out.write_all(&length.to_le_bytes())?;
    out.write_all(&(text.len() as u32).to_le_bytes())?;
    out.write_all(&JSON_CHUNK.to_le_bytes())?;
    out.write_all(text)?;
    if !bin.is_empty() {
        out.write_all(&(bin.len() as u32).to_le_bytes())?;
        out.write_all(&BIN_CHUNK.to_le_bytes())?;
        out.write_all(bin)?;
    }
    out.flush()
}
