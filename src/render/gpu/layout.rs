//! Host-side bytes of the shader's structs, laid out as naga laid them out.
//!
//! In: the validated naga module and a struct's name. Out: its bytes,
//! written member by member by name, so the Rust side cannot drift from the
//! WGSL structs. A missing struct or member is a bug in imp4's own
//! raycast.wgsl, which every GPU test would catch: it panics.

use glam::DVec4;

/// The bytes of one WGSL struct, written member by member at the offsets
/// naga computed for the validated shader.
#[derive(Clone)]
pub(super) struct StructBytes<'m> {
    members: &'m [naga::StructMember],
    pub(super) bytes: Vec<u8>,
}

impl<'m> StructBytes<'m> {
    /// A zeroed instance of the struct `name`.
    ///
    /// Panics if the shader has no such struct: raycast.wgsl is part of
    /// imp4, and every GPU test would fail.
    pub(super) fn new(module: &'m naga::Module, name: &str) -> Self {
        let (members, span) = module
            .types
            .iter()
            .find_map(|(_, ty)| match &ty.inner {
                naga::TypeInner::Struct { members, span } if ty.name.as_deref() == Some(name) => {
                    Some((members.as_slice(), *span))
                }
                _ => None,
            })
            .unwrap_or_else(|| panic!("raycast.wgsl defines no struct {name}"));
        StructBytes {
            members,
            bytes: vec![0; span as usize],
        }
    }

    pub(super) fn size(&self) -> u32 {
        self.bytes.len() as u32
    }

    fn put(&mut self, member: &str, at: usize, word: [u8; 4]) {
        let offset = self
            .members
            .iter()
            .find(|m| m.name.as_deref() == Some(member))
            .unwrap_or_else(|| panic!("raycast.wgsl's struct has no member {member}"))
            .offset as usize;
        self.bytes[offset + at..offset + at + 4].copy_from_slice(&word);
    }

    pub(super) fn f32(&mut self, member: &str, value: f32) {
        self.put(member, 0, value.to_le_bytes());
    }

    pub(super) fn u32(&mut self, member: &str, value: u32) {
        self.put(member, 0, value.to_le_bytes());
    }

    /// Component `at / 4` of a vector member.
    pub(super) fn u32_at(&mut self, member: &str, at: usize, value: u32) {
        self.put(member, at, value.to_le_bytes());
    }

    pub(super) fn vec4(&mut self, member: &str, value: DVec4) {
        for (k, v) in value.to_array().into_iter().enumerate() {
            self.put(member, 4 * k, (v as f32).to_le_bytes());
        }
    }

    pub(super) fn mat4(&mut self, member: &str, columns: [[f32; 4]; 4]) {
        for (k, v) in columns.into_iter().flatten().enumerate() {
            self.put(member, 4 * k, v.to_le_bytes());
        }
    }
}
