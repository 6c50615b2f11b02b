//! The slice as a mesh: each surface's solid in the camera's hyperplane,
//! as a watertight, manifold, outward-oriented triangle mesh, and its
//! files (STL, OBJ, PLY, glTF binary: [`format`]); docs/mesh.md.
//!
//! In: a checked [`Scene`], param values, a [`Look`] (its camera and each
//! surface's rotation and material) and [`MeshOptions`]. Out: a
//! [`SliceMesh`], one [`SurfaceMesh`] per surface in scene order.
//!
//! The phases, one module each:
//! - [`field`]: G(x, y, z), the surface's field on the slice clipped by
//!   its domain, in the slice's coordinates: x along right, y along up',
//!   z along back, in scene units, origin at `to` (docs/language.md).
//! - [`octree`]: the cube around the slice's part of the domain, split
//!   2^depth times a side where intervals say G may vanish.
//! - [`contour`]: dual contouring of those cells, with a QEF vertex per
//!   piece of surface in a cell ([`qef`]), sharp features flipped into
//!   edges.
//!
//! What holds:
//! - Every mesh is closed, manifold and oriented with its normals towards
//!   G > 0 (outside); where a solid meets its domain's wall it is capped.
//! - Every vertex is a crossing of a cell edge, within
//!   [`contour::CROSSING_TOLERANCE`] of the edge's length of G = 0, or a
//!   cell's vertex: inside its cell, which is within one cell of the
//!   surface, or on an edge or corner of the surface up to
//!   [`qef::REACH`] cells beside it.
//! - The cells are bounded by [`MAX_CELLS`] and the depth by [`MAX_DEPTH`];
//!   the mesh, its vertices and its files are the same on any thread count.

pub mod contour;
pub mod field;
pub mod format;
pub mod octree;
pub mod qef;

use std::time::Duration;

use glam::DVec3;
use web_time::Instant;

use crate::ir::{Look, Material, Scene};
use crate::render::Frame;
use contour::Geometry;
use field::{slice_bounds, Embedding, SliceField};
use octree::Grid;

/// `--mesh-depth`'s default: 128 cells a side.
pub const DEFAULT_DEPTH: u32 = 7;

/// The deepest octree: 1024 cells a side.
pub const MAX_DEPTH: u32 = 10;

/// The most cells one surface's octree may keep at its depth limit:
/// 4,194,304, about 12 million triangles and 1.5 GB at the peak; the
/// build stops with [`MeshError::TooManyCells`] past it.
pub const MAX_CELLS: usize = 1 << 22;

/// How the slice is meshed.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct MeshOptions {
    /// The octree's depth: the cube is cut into 2^depth cells a side.
    pub depth: u32,
    /// Count the cells whose topology intervals cannot settle (certified
    /// roots).
    pub certified: bool,
}

/// One surface's mesh, in the slice's coordinates.
#[derive(Clone, Debug, PartialEq)]
pub struct SurfaceMesh {
    pub name: String,
    pub material: Material,
    pub geometry: Geometry,
    pub stats: MeshStats,
}

/// What `-v` reports about one surface's mesh.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeshStats {
    /// The octree's cells at the depth limit that G may vanish in.
    pub cells: usize,
    /// With certified roots, how many of them stay ambiguous.
    pub ambiguous: Option<usize>,
    /// The cells' side, in scene units (0 where the slice misses the domain).
    pub cell_size: f64,
    pub time: Duration,
}

/// Every surface's mesh, in scene order.
#[derive(Clone, Debug, PartialEq)]
pub struct SliceMesh {
    pub surfaces: Vec<SurfaceMesh>,
}

impl SliceMesh {
    pub fn triangles(&self) -> usize {
        self.surfaces
            .iter()
            .map(|s| s.geometry.triangles.len())
            .sum()
    }

    pub fn vertices(&self) -> usize {
        self.surfaces
            .iter()
            .map(|s| s.geometry.positions.len())
            .sum()
    }

    pub fn is_empty(&self) -> bool {
        self.triangles() == 0
    }
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub enum MeshError {
    /// Surface `surface`'s octree would keep more than [`MAX_CELLS`] cells.
    TooManyCells { surface: String, depth: u32 },
}

impl std::fmt::Display for MeshError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            MeshError::TooManyCells { surface, depth } => write!(
                f,
                "the mesh of surface `{surface}` would keep more than {MAX_CELLS} cells at \
                 --mesh-depth {depth}: lower --mesh-depth"
            ),
        }
    }
}

impl std::error::Error for MeshError {}

/// Meshes every surface's slice as `look`'s camera sees it.
pub fn slice_mesh(
    scene: &Scene,
    params: &[f64],
    look: &Look,
    options: MeshOptions,
) -> Result<SliceMesh, MeshError> {
    let frame = Frame::new(&look.camera);
    let surfaces = scene
        .surfaces
        .iter()
        .enumerate()
        .map(|(i, surface)| {
            let start = Instant::now();
            let embedding = Embedding::new(&look.rotations[i], &frame, look.camera.to);
            let (geometry, mut stats) =
                match slice_bounds(&surface.domain, &embedding) {
                    None => (Geometry::default(), MeshStats::default()),
                    Some(bounds) => {
                        let field = SliceField::new(&surface.field, &surface.domain, &embedding);
                        let grid = grid(bounds, options.depth);
                        let leaves = octree::refine(&field, &grid, params, options.certified)
                            .map_err(|_| MeshError::TooManyCells {
                                surface: surface.name.clone(),
                                depth: options.depth,
                            })?;
                        let stats = MeshStats {
                            cells: leaves.cells.len(),
                            ambiguous: leaves.ambiguous,
                            cell_size: grid.step,
                            time: Duration::ZERO,
                        };
                        (contour::contour(&field, &grid, params, leaves.cells), stats)
                    }
                };
            stats.time = start.elapsed();
            Ok(SurfaceMesh {
                name: surface.name.clone(),
                material: look.materials[i],
                geometry,
                stats,
            })
        })
        .collect::<Result<_, _>>()?;
    Ok(SliceMesh { surfaces })
}

/// The cube of 2^depth cells a side around `bounds`, one cell wider on
/// every side, so that its border is outside the domain.
fn grid((lo, hi): (DVec3, DVec3), depth: u32) -> Grid {
    let side = 1u32 << depth;
    let centre = 0.5 * (lo + hi);
    // A slice that only touches the domain still gets cells of some size.
    let extent = (hi - lo)
        .max_element()
        .max(1e-9 * (1.0 + centre.abs().max_element()));
    let step = extent / f64::from(side.saturating_sub(2).max(1));
    Grid {
        origin: centre - DVec3::splat(0.5 * step * f64::from(side)),
        step,
        depth,
    }
}
