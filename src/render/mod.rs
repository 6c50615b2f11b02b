//! Rendering: the rules every backend follows; the CPU backend ([`cpu`],
//! the reference) and the GPU backend ([`gpu`], the same rules in WGSL);
//! and the [`Engine`] ([`engine`]) that every front end renders with: it
//! owns both backends for one scene, picks between them (`--backend cpu |
//! gpu | auto`, and falling back from the GPU to the CPU), renders any
//! camera and size without rebuilding anything, and rebuilds the trees of
//! new params in the background, drawing with plain trees meanwhile.
//!
//! In: a checked [`Scene`], param values and [`Overrides`] from the command
//! line. Out: a [`Picture`] (linear colours and depths, row 0 at the top,
//! in f32: [`Picture::BYTES_PER_PIXEL`]) and [`RenderStats`].
//!
//! The rules both backends follow are in [`rules`]; the CPU side of a
//! scene (its fields, params and trees) in [`renderer`]; the background
//! tree builds in [`builds`]; a still's parts (`--region`) and their
//! join in [`parts`].

mod builds;
pub mod camera;
pub mod cpu;
pub mod engine;
pub mod error;
mod field;
pub mod formats;
pub mod gpu;
pub mod image;
pub mod nrrd;
pub mod openexr;
pub mod output;
pub mod overrides;
pub mod parts;
pub mod prepared;
pub mod renderer;
pub mod roots;
pub mod rules;
mod sampler;
pub mod tiles;
pub mod volume;
mod walk;

pub use builds::BuildProgress;
pub use camera::{Frame, Ray, Region, View};
pub use engine::{Backend, Engine};
pub use error::{EngineError, GpuError};
pub use overrides::{Overrides, TreeScope};
pub use prepared::{Prepared, PreparedSurface};
pub use renderer::{Renderer, TreeUse};
pub use roots::{refine, sign_change};
pub use rules::{
    distance_to_boundary, highlight, shade, slab_range, FieldEvaluator, Picture, RenderStats,
    Slabs, TileStats, BOUNDARY_PIXELS, INTERVAL_GUARD, ROOT_TOLERANCE, ROOT_TOLERANCE_RELATIVE,
    SILHOUETTE_COS,
};
