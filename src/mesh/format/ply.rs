//! Binary little-endian PLY through `ply-rs-bw`: one `vertex` element
//! (x, y, z, nx, ny, nz as float; red, green, blue as 8-bit sRGB, each
//! surface's diffuse colour) and one `face` element (`vertex_indices`, a
//! list of three uints), every surface's in scene order. The elements are
//! streamed one at a time, so nothing the size of the mesh is copied.

use std::io::{self, Write};

use ply_rs_bw::ply::{
    Addable, ElementDef, Encoding, Header, PropertyAccess, PropertyDef, PropertyType, ScalarType,
};
use ply_rs_bw::writer::Writer;

use super::f32s;
use crate::mesh::SliceMesh;
use crate::render::image::srgb8_pixel;

/// One element of either kind, as the writer reads its properties.
enum Element {
    Vertex {
        position: [f32; 3],
        normal: [f32; 3],
        color: [u8; 3],
    },
    Face([u32; 3]),
}

impl PropertyAccess for Element {
    fn new() -> Self {
        Element::Face([0; 3])
    }

    fn get_float(&self, name: &str) -> Option<f32> {
        let Element::Vertex {
            position, normal, ..
        } = self
        else {
            return None;
        };
        let axis = |a: &str| ["x", "y", "z"].iter().position(|&n| n == a);
        match name.strip_prefix('n') {
            Some(a) => axis(a).map(|i| normal[i]),
            None => axis(name).map(|i| position[i]),
        }
    }

    fn get_uchar(&self, name: &str) -> Option<u8> {
        let Element::Vertex { color, .. } = self else {
            return None;
        };
        let i = ["red", "green", "blue"].iter().position(|&n| n == name)?;
        Some(color[i])
    }

    fn get_list_uint(&self, name: &str) -> Option<&[u32]> {
        match (self, name) {
            (Element::Face(indices), "vertex_indices") => Some(indices),
            _ => None,
        }
    }
}

fn element(name: &str, count: usize, properties: &[(&str, PropertyType)]) -> ElementDef {
    let mut def = ElementDef::new(name.to_string());
    def.count = count;
    for (property, kind) in properties {
        def.properties
            .add(PropertyDef::new(property.to_string(), kind.clone()));
    }
    def
}

pub fn write(out: &mut impl Write, mesh: &SliceMesh) -> io::Result<()> {
    let float = || PropertyType::Scalar(ScalarType::Float);
    let uchar = || PropertyType::Scalar(ScalarType::UChar);
    let vertex = element(
        "vertex",
        mesh.vertices(),
        &[
            ("x", float()),
            ("y", float()),
            ("z", float()),
            ("nx", float()),
            ("ny", float()),
            ("nz", float()),
            ("red", uchar()),
            ("green", uchar()),
            ("blue", uchar()),
        ],
    );
    let face = element(
        "face",
        mesh.triangles(),
        &[(
            "vertex_indices",
            PropertyType::List(ScalarType::UChar, ScalarType::UInt),
        )],
    );
    let mut header = Header::new();
    header.encoding = Encoding::BinaryLittleEndian;
    header
        .comments
        .push("the slice of an imp4 scene: x right, y up', z back".to_string());
    header.elements.add(vertex.clone());
    header.elements.add(face.clone());
    let writer = Writer::<Element>::new();
    writer.write_header(out, &header)?;
    for surface in &mesh.surfaces {
        let geometry = &surface.geometry;
        let color = srgb8_pixel(surface.material.diffuse.as_vec3());
        for (p, n) in geometry.positions.iter().zip(&geometry.normals) {
            let v = Element::Vertex {
                position: f32s(*p),
                normal: f32s(*n),
                color,
            };
            writer.write_little_endian_element(out, &v, &vertex)?;
        }
    }
    let mut first = 0u32;
    for surface in &mesh.surfaces {
        let geometry = &surface.geometry;
        for t in &geometry.triangles {
            let f = Element::Face(t.map(|i| first + i));
            writer.write_little_endian_element(out, &f, &face)?;
        }
        first += geometry.positions.len() as u32;
    }
    out.flush()
}
