//! The mesh's files: which format an output's extension names, and the
//! writers, each through the one writer's [`Outputs`].
//!
//! In: a [`SliceMesh`] and an output path. Out: the file (an OBJ's `.mtl`
//! beside it), whole or not at all, committed alone ([`write`]) or with
//! the run's other outputs ([`stage`]).
//!
//! What each format carries (docs/mesh.md):
//! - STL ([`stl`]): binary, every surface's triangles in one solid, each
//!   with its facet normal; no colours.
//! - OBJ ([`obj`]): text, one object per surface with its vertices,
//!   normals and faces, and a `.mtl` of linear colours.
//! - PLY ([`ply`]): binary little-endian, vertices with normals and 8-bit
//!   sRGB colours, triangles.
//! - GLB ([`glb`]): binary glTF 2.0, one mesh per surface with normals,
//!   32-bit indices and a PBR material of its linear diffuse colour.
//!
//! Every format stores f32 coordinates in the slice's frame: x right,
//! y up', z back (towards the eye), right-handed, +Y up.

mod glb;
mod obj;
mod ply;
mod stl;

use std::path::{Path, PathBuf};

use super::SliceMesh;
use crate::render::output::{OutputError, Outputs};

/// A mesh file format, named by the output's extension.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Format {
    Stl,
    Obj,
    Ply,
    Glb,
}

/// The extensions, as a message lists them.
pub const EXTENSIONS: &str = "stl, obj, ply or glb";

impl Format {
    /// The format of `path`'s extension (in any case), or a message
    /// saying which extensions there are.
    pub fn of(path: &Path) -> Result<Format, String> {
        let extension = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match extension.as_deref() {
            Some("stl") => Ok(Format::Stl),
            Some("obj") => Ok(Format::Obj),
            Some("ply") => Ok(Format::Ply),
            Some("glb") => Ok(Format::Glb),
            _ => Err(format!(
                "--mesh {}: the extension names the format: {EXTENSIONS}",
                path.display()
            )),
        }
    }

    /// The files a mesh at `path` writes: an OBJ's `.mtl` too.
    pub fn files(self, path: &Path) -> Vec<PathBuf> {
        match self {
            Format::Obj => vec![path.to_path_buf(), obj::library_path(path)],
            _ => vec![path.to_path_buf()],
        }
    }
}

/// Writes `mesh`'s files at `path` in `format` into `files`, to be
/// committed with the run's other outputs (an animation's frame: its
/// picture and its mesh together); an OBJ's `.mtl` is staged first, so
/// that it is renamed first and the OBJ never names a library that is
/// not there.
pub fn stage(
    files: &mut Outputs,
    path: &Path,
    format: Format,
    mesh: &SliceMesh,
) -> Result<(), OutputError> {
    match format {
        Format::Stl => files.write(path, |out| stl::write(out, mesh)),
        Format::Obj => {
            let library = obj::library_path(path);
            files.write(&library, |out| obj::write_library(out, mesh))?;
            files.write(path, |out| obj::write(out, mesh, &library))
        }
        Format::Ply => files.write(path, |out| ply::write(out, mesh)),
        Format::Glb => files.write(path, |out| glb::write(out, mesh)),
    }
}

/// Writes `mesh`'s files at `path` in `format`, all or none: [`stage`]d
/// and committed.
pub fn write(path: &Path, format: Format, mesh: &SliceMesh) -> Result<(), OutputError> {
    let mut files = Outputs::new();
    stage(&mut files, path, format, mesh)?;
    files.commit()
}

/// A vertex's coordinates as the files store them.
fn f32s(v: glam::DVec3) -> [f32; 3] {
    v.as_vec3().to_array()
}
