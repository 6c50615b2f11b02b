//! "Export mesh" (the panel's button, key M): the current view's slice
//! as a binary glTF mesh, `STEM-view-NNN.glb` beside the scene, numbered
//! with the saved views ([`super::save`]).
//!
//! In: the scene file's path, the checked [`Scene`], the panel's param
//! values and the viewer's camera. Out: a [`MeshExport`] (the request,
//! made without a window: [`MeshExport::new`]) whose [`MeshExport::write`]
//! meshes the slice ([`crate::mesh`], at [`DEFAULT_DEPTH`]) and writes
//! the file, returning its path.
//!
//! What holds: the mesh is the slice the picture shows (the viewer's
//! camera, the panel's params and the look they drive). It is made before
//! a number is claimed, so a failed export leaves nothing; the `.glb` is
//! then claimed with create-new semantics (as a saved view's `.imp4` is)
//! and written through a temporary file renamed over it.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::save::{claim_new, next_free_number, view_file};
use crate::ir::{Camera, Look, Scene};
use crate::mesh::format::{self, Format};
use crate::mesh::{slice_mesh, MeshOptions, DEFAULT_DEPTH};

/// What an export writes: the scene, its params and the look they drive,
/// with the viewer's camera.
#[derive(Clone, Debug)]
pub struct MeshExport {
    pub scene_path: PathBuf,
    pub scene: Arc<Scene>,
    pub params: Vec<f64>,
    pub look: Look,
}

impl MeshExport {
    /// The export of the view that `camera` and `params` show, or why the
    /// params break the scene's look.
    pub fn new(
        scene_path: &Path,
        scene: Arc<Scene>,
        params: Vec<f64>,
        camera: Camera,
    ) -> Result<MeshExport, String> {
        let look = scene
            .look(&params)
            .map_err(|e| format!("cannot export the mesh: {e}"))?;
        Ok(MeshExport {
            scene_path: scene_path.to_path_buf(),
            scene,
            params,
            look: Look { camera, ..look },
        })
    }

    /// Meshes the slice and writes it; the `.glb`'s path.
    pub fn write(&self) -> Result<PathBuf, String> {
        let options = MeshOptions {
            depth: DEFAULT_DEPTH,
            certified: false,
        };
        let mesh = slice_mesh(&self.scene, &self.params, &self.look, options)
            .map_err(|e| format!("cannot export the mesh: {e}"))?;
        let failed = |e: std::io::Error| format!("cannot export the mesh: {e}");
        let path = loop {
            let number = next_free_number(&self.scene_path).map_err(failed)?;
            let path = view_file(&self.scene_path, number, "glb").map_err(failed)?;
            if claim_new(&path).map_err(failed)? {
                break path;
            }
        };
        if let Err(error) = format::write(&path, Format::Glb, &mesh) {
            let _ = std::fs::remove_file(&path);
            return Err(failed(error.error));
        }
        Ok(path)
    }
}
