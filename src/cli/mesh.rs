//! `imp4c SCENE --mesh OUT.EXT [--mesh-depth N]`: the slice as a mesh
//! file (docs/mesh.md), alone or beside the picture that `-o` asks for,
//! and one mesh a frame with `--animate` ([`super::animate`]).
//!
//! In: a checked scene and the flags. Out: the mesh file (an OBJ's `.mtl`
//! beside it), written atomically (an animation's frame's mesh in the
//! frame's [`Outputs`], with its picture), and an exit code. The extension, the
//! depth (1 to [`MAX_DEPTH`]: the size limit, so a mesh that could
//! outgrow memory is refused before any work) and the output's folder are
//! checked first: a bad one is exit code 2. An empty slice writes a valid
//! empty file and says so in a note.

use std::path::Path;
use std::time::Instant;

use super::flags::RenderArgs;
use super::params::param_values;
use super::render::{look_failure, overrides, Failure};
use crate::diagnostics::Sources;
use crate::ir::{Roots, Scene};
use crate::mesh::format::{self, Format};
use crate::mesh::{slice_mesh, MeshOptions, SliceMesh, DEFAULT_DEPTH, MAX_DEPTH};
use crate::render::image::check_writable;
use crate::render::output::Outputs;

/// The mesh flags, checked: how to mesh, and in which format.
#[derive(Debug)]
pub struct MeshPlan {
    pub options: MeshOptions,
    pub format: Format,
}

impl MeshPlan {
    /// `--mesh-depth` and the roots the flags ask for, with the format of
    /// `path` (a frame's name, in an animation).
    pub fn new(args: &RenderArgs, scene: &Scene, path: &Path) -> Result<MeshPlan, String> {
        let format = Format::of(path)?;
        let depth = args.mesh_depth.unwrap_or(DEFAULT_DEPTH);
        if !(1..=MAX_DEPTH).contains(&depth) {
            return Err(format!(
                "--mesh-depth {depth}: must be between 1 and {MAX_DEPTH} \
                 (2^N cells a side; docs/mesh.md gives the sizes)"
            ));
        }
        let roots = overrides(args)?.settings(&scene.render).roots;
        Ok(MeshPlan {
            options: MeshOptions {
                depth,
                certified: roots == Roots::Certified,
            },
            format,
        })
    }

    /// Checks that the mesh's files could be written at `path`.
    pub fn check_writable(&self, path: &Path) -> Result<(), String> {
        for file in self.format.files(path) {
            check_writable(&file).map_err(|e| format!("cannot write {}: {e}", file.display()))?;
        }
        Ok(())
    }

    /// Meshes the slice at `params` and stages its files at `path` in
    /// `files` (committed by the caller, with a frame's other files in an
    /// animation); with `verbose`, each surface's counts on standard error.
    pub fn stage(
        &self,
        scene: &Scene,
        params: &[f64],
        path: &Path,
        verbose: bool,
        files: &mut Outputs,
    ) -> Result<SliceMesh, Failure> {
        let start = Instant::now();
        let look = scene
            .look(params)
            .expect("the flags' looks are checked before any work");
        let mesh = slice_mesh(scene, params, &look, self.options)
            .map_err(|e| Failure::from(e.to_string()))?;
        if verbose {
            for line in report(&mesh, self.options) {
                eprintln!("{line}");
            }
        }
        if mesh.is_empty() {
            eprintln!(
                "note: the slice is empty: no surface meets the camera's hyperplane; {} is an \
                 empty mesh",
                path.display()
            );
        }
        format::stage(files, path, self.format, &mesh).map_err(|e| e.to_string())?;
        if verbose {
            eprintln!(
                "mesh: {} triangles, {} vertices in {:.3?}",
                mesh.triangles(),
                mesh.vertices(),
                start.elapsed()
            );
        }
        Ok(mesh)
    }
}

/// `-v`'s lines: each surface's cells, ambiguous cells and size.
pub fn report(mesh: &SliceMesh, options: MeshOptions) -> Vec<String> {
    mesh.surfaces
        .iter()
        .map(|surface| {
            let stats = &surface.stats;
            let ambiguous = match stats.ambiguous {
                Some(count) => format!(", {count} ambiguous (certified roots)"),
                None => String::new(),
            };
            format!(
                "mesh {}: depth {}, cell {:.4}, {} cells{ambiguous}, {} triangles, {} vertices, \
                 in {:.3?}",
                surface.name,
                options.depth,
                stats.cell_size,
                stats.cells,
                surface.geometry.triangles.len(),
                surface.geometry.positions.len(),
                stats.time
            )
        })
        .collect()
}

/// A still's mesh: the flags checked, then the picture if `-o` asks for
/// one, then the mesh.
pub fn run(
    args: &RenderArgs,
    scene: &Scene,
    sources: &Sources,
    path: &Path,
    picture: impl FnOnce() -> Result<(), Failure>,
) -> Result<(), Failure> {
    let params = param_values(scene, &args.set)?;
    if let Err(error) = scene.look(&params) {
        return Err(look_failure(sources, scene, error, &params, "with --set"));
    }
    let plan = MeshPlan::new(args, scene, path)?;
    plan.check_writable(path)?;
    if args.output.is_some() || args.depth.is_some() {
        picture()?;
    }
    let mut files = Outputs::new();
    plan.stage(scene, &params, path, args.verbose, &mut files)?;
    files.commit().map_err(|e| Failure::from(e.to_string()))
}
