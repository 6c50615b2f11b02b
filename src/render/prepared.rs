//! What a backend casts: the view, each surface's domain and 16-tree, the
//! look and the settings, for one set of param values.
//!
//! In: built and changed by [`super::Renderer`]. Out: read by both
//! backends. What holds: the trees are right for the renderer's params at
//! any depth (by the rules, every depth draws the same picture).

use crate::ir::{Domain, Look, RenderSettings};
use crate::tree16::Tree16;

use super::camera::View;

/// A surface ready to draw: its tree built for the current params.
#[derive(Clone, Debug)]
pub struct PreparedSurface {
    pub domain: Domain,
    pub tree: Tree16,
}

/// Everything a backend needs besides the evaluators.
#[derive(Clone, Debug)]
pub struct Prepared {
    pub view: View,
    pub surfaces: Vec<PreparedSurface>,
    /// The lights, and each surface's material and rotation, for the
    /// current params: uniforms, which rebuild nothing.
    pub look: Look,
    pub settings: RenderSettings,
}
