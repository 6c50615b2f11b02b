//! The typed scene IR: what the checker produces and every later phase
//! (gradient, evaluators, 16-tree, code generators, renderers) consumes.
//!
//! In: built only by [`crate::check`], which guarantees the invariants below.
//! Out: a [`Scene`] of plain data plus, per surface, a hash-consed field
//! DAG ([`Context`]).
//!
//! Invariants (established by the checker):
//! - At least one surface; every surface's domain has `lo < hi` on each axis.
//! - Every colour component lies in [0, 1]; every param default lies in its range.
//! - At the params' defaults the [`Looks`] (camera, lights, materials,
//!   rotations, ambient and background, which params may drive) keep
//!   their rules: [`Scene::default_look`] succeeds. Other param values may
//!   break them ([`Scene::look`] says how).
//! - Every `rotate` is a rotation matrix (orthonormal, determinant +1) for
//!   any param values: rotations are built from plane rotations only.
//! - Domains and render settings are plain numbers, never params.

mod expr;
mod infix;
mod look;
mod print;
pub mod settings;

pub use expr::{
    max, min, Axis, BinaryOp, Context, Node, NodeId, ParamId, UnaryOp, MAX_EXPONENT,
    MAX_INTEGER_POWER,
};
pub use infix::{infix, INLINE_LIMIT};
pub use look::{
    Allowed, CameraDefect, CameraNodes, LightNodes, Look, LookError, Looks, MaterialNodes,
    ProjectionNodes, Rule, RuleKind, Vec4Nodes, VolumeLook, VolumeNodes,
};
pub use print::print_scene;

use glam::{DVec3, DVec4};

use crate::span::Span;

/// A checked, inlined scene.
#[derive(Clone, Debug)]
pub struct Scene {
    /// Run-time numbers, indexed by [`ParamId`]; the fields refer to them.
    pub params: Vec<Param>,
    pub surfaces: Vec<Surface>,
    /// The camera, lights, materials and rotations, as params drive them.
    pub looks: Looks,
    pub render: RenderSettings,
}

impl Scene {
    /// The params' default values, indexed by [`ParamId`].
    pub fn default_params(&self) -> Vec<f64> {
        self.params.iter().map(|p| p.default).collect()
    }

    pub fn param_id(&self, name: &str) -> Option<ParamId> {
        self.params
            .iter()
            .position(|p| p.name == name)
            .map(|i| ParamId(i as u32))
    }

    /// The camera, lights, materials and rotations at `params`.
    pub fn look(&self, params: &[f64]) -> Result<Look, LookError> {
        self.looks.at(params)
    }

    /// The look at the params' defaults, which the checker has checked.
    pub fn default_look(&self) -> Look {
        self.look(&self.default_params())
            .expect("the checker checks the look at the defaults")
    }

    pub fn surface(&self, name: &str) -> Option<&Surface> {
        self.surfaces.iter().find(|s| s.name == name)
    }
}

#[derive(Clone, Debug)]
pub struct Param {
    pub name: String,
    pub default: f64,
    /// Inclusive range `[lo, hi]`, `lo <= default <= hi`.
    pub range: Option<(f64, f64)>,
    pub span: Span,
}

/// One implicit 3-manifold: the zero set of `field` inside `domain`,
/// rotated by its look's rotation (which maps the surface's own
/// coordinates to world coordinates) and drawn in its look's material.
#[derive(Clone, Debug)]
pub struct Surface {
    pub name: String,
    pub field: Field,
    /// In the surface's own coordinates.
    pub domain: Domain,
    pub span: Span,
}

/// F(x, y, z, w) as the node `root` of its own context.
#[derive(Clone, Debug)]
pub struct Field {
    pub context: Context,
    pub root: NodeId,
}

impl Field {
    pub fn eval_point(&self, point: [f64; 4], params: &[f64]) -> f64 {
        self.context.eval_point(self.root, point, params)
    }

    /// The number of nodes F depends on.
    pub fn size(&self) -> usize {
        self.context.reachable(self.root).len()
    }

    /// The params F reads, in increasing order: only these rebuild its tree.
    pub fn params(&self) -> Vec<ParamId> {
        self.context.params_of(&[self.root])
    }
}

/// The hyperbox `[lo.x, hi.x] x ... x [lo.w, hi.w]`.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Domain {
    pub lo: DVec4,
    pub hi: DVec4,
}

impl Domain {
    pub fn contains(&self, p: DVec4) -> bool {
        p.cmpge(self.lo).all() && p.cmple(self.hi).all()
    }
}

/// A linear RGB colour, each channel in [0, 1].
pub type Color = DVec3;

/// Phong material (docs/method.md section 6).
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Material {
    pub ambient: Color,
    pub diffuse: Color,
    pub specular: Color,
    pub ka: f64,
    pub kd: f64,
    pub ks: f64,
    pub shininess: f64,
}

#[derive(Copy, Clone, Debug, PartialEq)]
pub enum Projection {
    /// `fov` is the full vertical angle in radians, in (0, pi).
    Perspective { fov: f64 },
    /// `height` is the image's vertical extent in world units, > 0.
    Orthographic { height: f64 },
}

#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Camera {
    pub from: DVec4,
    pub to: DVec4,
    pub up: DVec4,
    pub over: DVec4,
    pub projection: Projection,
}

#[derive(Copy, Clone, Debug, PartialEq)]
pub enum Light {
    Point {
        position: DVec4,
        color: Color,
    },
    /// Light travelling along `direction` (not normalized).
    Directional {
        direction: DVec4,
        color: Color,
    },
}

/// How a ray finds F's first root (`render { roots = ... }`, `--roots`;
/// the rules are in `render/mod.rs`).
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
pub enum Roots {
    /// A root is found where two neighbouring samples differ in sign: a
    /// part thinner than the samples' spacing can be missed.
    #[default]
    Sampled,
    /// Interval arithmetic discards only the parts of the ray where F
    /// cannot vanish: nothing is missed, and a part too thin to resolve
    /// (or a tangency) is drawn as a hit.
    Certified,
}

impl Roots {
    /// The word the language and the command line use.
    pub fn word(self) -> &'static str {
        match self {
            Roots::Sampled => "sampled",
            Roots::Certified => "certified",
        }
    }

    /// The mode a word of [`settings::ROOTS`] names.
    pub fn from_word(word: &str) -> Option<Roots> {
        [Roots::Sampled, Roots::Certified]
            .into_iter()
            .find(|mode| mode.word() == word)
    }
}

/// What the picture shows (`render { view = ... }`, `--view`;
/// docs/language.md section 2).
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
pub enum ViewMode {
    /// The cross-section M ∩ H, one 3D slice, seen by a camera in H.
    #[default]
    Slice,
    /// All of M at once, as a 4D eye sees it: the first hits of rays
    /// through a 3D retina, an N x N x N cube shown as a volume from an
    /// orbit camera.
    Volume,
}

impl ViewMode {
    /// The word the language and the command line use.
    pub fn word(self) -> &'static str {
        match self {
            ViewMode::Slice => "slice",
            ViewMode::Volume => "volume",
        }
    }

    /// The view a word of [`settings::VIEW`] names.
    pub fn from_word(word: &str) -> Option<ViewMode> {
        [ViewMode::Slice, ViewMode::Volume]
            .into_iter()
            .find(|view| view.word() == word)
    }
}

#[derive(Copy, Clone, Debug, PartialEq)]
pub struct RenderSettings {
    pub width: u32,
    pub height: u32,
    pub tree_depth: u32,
    pub samples: u32,
    pub bisection: u32,
    pub roots: Roots,
    pub view: ViewMode,
    /// The volume view's retina side N: N^3 voxels.
    pub retina: u32,
    /// Whether the volume view tints each voxel by its place along over'.
    pub depth_cue: bool,
    /// `None` when the scene says `off`.
    pub silhouette: Option<Color>,
    pub boundary: Option<Color>,
    /// Stops: the picture's linear colours are scaled by 2^exposure.
    pub exposure: f64,
}

impl Default for Material {
    /// The documented defaults of an empty `phong { }`.
    fn default() -> Self {
        let grey = DVec3::splat(0.8);
        Material {
            ambient: grey,
            diffuse: grey,
            specular: DVec3::ONE,
            ka: 0.1,
            kd: 0.7,
            ks: 0.3,
            shininess: 32.0,
        }
    }
}
