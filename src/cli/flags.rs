//! The flags of `imp4c SCENE ...` that render: a still's and an
//! animation's, which every kind of run reads (`render`, `animate`,
//! `mesh`, `farm`). The settings that override a scene's come with the
//! settings table's help ([`crate::ir::settings`]).
//!
//! In: the command line, parsed by clap. Out: [`RenderArgs`]. What holds:
//! the flags are only parsed here; every check of their values is the
//! run's, before any work.

use std::path::PathBuf;

use clap::Args;

use crate::ir::settings;
use crate::ir::{Roots, ViewMode};
use crate::render::{Backend, TreeScope};

#[derive(Args, Debug)]
pub struct RenderArgs {
    /// The picture to write, a .png (8-bit sRGB) or an .exr (linear RGB and
    /// the depth as Z), or - for a PNG on standard output [default: the
    /// scene's name with .png, in the current folder]; with --animate, a
    /// pattern (out/frame-%04d.png), a .gif, an .mp4 or a .webm.
    #[arg(short, long, value_name = "OUT.png")]
    pub output: Option<PathBuf>,
    /// Also write the depth along each ray as a .pfm or an .exr (a Z
    /// channel), +inf where nothing is hit; with --animate, a pattern
    /// (out/depth-%04d.pfm).
    #[arg(long, value_name = "DEPTH.pfm")]
    pub depth: Option<PathBuf>,
    #[arg(long, value_name = "W", help = settings::WIDTH.flag_help())]
    pub width: Option<u32>,
    #[arg(long, value_name = "H", help = settings::HEIGHT.flag_help())]
    pub height: Option<u32>,
    /// Set a param for this run (repeatable).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
    #[arg(long, value_name = "N", help = settings::TREE_DEPTH.flag_help())]
    pub tree_depth: Option<u32>,
    #[arg(long, value_name = "N", help = settings::SAMPLES.flag_help())]
    pub samples: Option<u32>,
    #[arg(long, value_enum, value_name = "MODE", help = settings::ROOTS.flag_help())]
    pub roots: Option<Roots>,
    /// What each 16-tree covers: `view`, the cells the camera's hyperplane
    /// meets (a still's default: a fraction of the build), or `domain`,
    /// the whole domain (an animation's default: one tree serves every
    /// camera). The picture is the same.
    #[arg(long, value_enum, value_name = "SCOPE")]
    pub trees: Option<TreeScope>,
    #[arg(long, value_enum, value_name = "VIEW", help = settings::VIEW.flag_help())]
    pub view: Option<ViewMode>,
    #[arg(long, value_name = "N", help = settings::RETINA.flag_help())]
    pub retina: Option<u32>,
    /// In degrees, with an optional `deg` after each number.
    #[arg(
        long,
        value_name = "YAW,PITCH",
        allow_hyphen_values = true,
        help = settings::ORBIT.flag_help()
    )]
    pub orbit: Option<String>,
    #[arg(
        long,
        value_name = "on|off",
        value_parser = settings::DEPTH_CUE.words().to_vec(),
        help = settings::DEPTH_CUE.flag_help()
    )]
    pub depth_cue: Option<String>,
    #[arg(long, value_name = "A", help = settings::OPACITY.flag_help())]
    pub opacity: Option<f64>,
    #[arg(long, value_name = "STOPS", allow_hyphen_values = true, help = settings::EXPOSURE.flag_help())]
    pub exposure: Option<f64>,
    /// Also write the retina's first-hit ray depths t as an NRRD volume
    /// (+inf where nothing is hit), for ParaView or 3D Slicer; in either
    /// view.
    #[arg(long, value_name = "OUT.nrrd")]
    pub volume: Option<PathBuf>,
    /// Also write the retina's colours as an RGBA NRRD volume (alpha 0
    /// where nothing is hit); in either view.
    #[arg(long, value_name = "OUT.nrrd")]
    pub volume_rgba: Option<PathBuf>,
    /// Which renderer draws the picture [default: auto].
    #[arg(long, value_enum)]
    pub backend: Option<Backend>,
    /// Report the tree, the counts and the times on standard error.
    #[arg(short, long)]
    pub verbose: bool,
    /// Render only this rectangle of the picture, X,Y,W,H in pixels from
    /// the top-left corner: one part of a still for a render farm, byte for
    /// byte the whole render's pixels there (join the parts with `imp4
    /// join`). With --skip-existing, an existing part is left as it is.
    #[arg(
        long,
        value_name = "X,Y,W,H",
        allow_hyphen_values = true,
        help_heading = "Render farm"
    )]
    pub region: Option<String>,
    #[command(flatten)]
    pub animation: AnimateArgs,
    /// Write the slice as a mesh, its solid capped by the domain: OUT.stl,
    /// .obj (and .mtl), .ply or .glb (docs/mesh.md); a picture too only
    /// with -o. With --animate, a pattern (out/slice-%04d.glb).
    #[arg(long, value_name = "OUT.EXT", help_heading = "Mesh")]
    pub mesh: Option<PathBuf>,
    /// The mesh's octree depth, 1 to 10: 2^N cells a side [default: 7].
    #[arg(long, value_name = "N", help_heading = "Mesh")]
    pub mesh_depth: Option<u32>,
}

impl RenderArgs {
    /// The renderer asked for, `auto` when none was.
    pub fn backend(&self) -> Backend {
        self.backend.unwrap_or(Backend::Auto)
    }

    /// The flags given, as written: what `--emit` would leave unused.
    pub fn given(&self) -> Vec<&'static str> {
        let flags = [
            ("-o", self.output.is_some()),
            ("--depth", self.depth.is_some()),
            ("--width", self.width.is_some()),
            ("--height", self.height.is_some()),
            ("--set", !self.set.is_empty()),
            ("--tree-depth", self.tree_depth.is_some()),
            ("--samples", self.samples.is_some()),
            ("--roots", self.roots.is_some()),
            ("--trees", self.trees.is_some()),
            ("--view", self.view.is_some()),
            ("--retina", self.retina.is_some()),
            ("--orbit", self.orbit.is_some()),
            ("--opacity", self.opacity.is_some()),
            ("--depth-cue", self.depth_cue.is_some()),
            ("--exposure", self.exposure.is_some()),
            ("--volume", self.volume.is_some()),
            ("--volume-rgba", self.volume_rgba.is_some()),
            ("--backend", self.backend.is_some()),
            ("-v", self.verbose),
            ("--region", self.region.is_some()),
            ("--animate", !self.animation.animate.is_empty()),
            ("--frames", self.animation.frames.is_some()),
            ("--cyclic", self.animation.cyclic),
            ("--frame-range", self.animation.frame_range.is_some()),
            ("--fps", self.animation.fps.is_some()),
            ("--skip-existing", self.animation.skip_existing),
            ("--mesh", self.mesh.is_some()),
            ("--mesh-depth", self.mesh_depth.is_some()),
        ];
        flags
            .into_iter()
            .filter(|(_, given)| *given)
            .map(|(flag, _)| flag)
            .collect()
    }
}

/// The animation flags, for every frame with the render flags
/// ([`super::animate`]).
#[derive(Args, Debug, Default)]
pub struct AnimateArgs {
    /// Sweep param NAME from A to B over the frames (repeatable); A and B
    /// may end in `deg`. Needs --frames and -o PATTERN.
    #[arg(long, value_name = "NAME=A..B", help_heading = "Animation")]
    pub animate: Vec<String>,
    /// The number of frames N of the whole animation.
    #[arg(long, value_name = "N", help_heading = "Animation")]
    pub frames: Option<u64>,
    /// Frame k takes A + (B - A) k / N, so that a full turn does not show
    /// its first frame twice when the animation loops.
    #[arg(long, help_heading = "Animation")]
    pub cyclic: bool,
    /// Render only frames I to J (inclusive, 0-based) of the N, named by
    /// their global numbers: one chunk of a render farm's job.
    #[arg(long, value_name = "I..J", help_heading = "Animation")]
    pub frame_range: Option<String>,
    /// Frames per second of a GIF or video [default: 30].
    #[arg(long, value_name = "F", help_heading = "Animation")]
    pub fps: Option<f64>,
    /// Leave the frames whose files exist as they are, so that a restarted
    /// task carries on where it stopped.
    #[arg(long, help_heading = "Animation")]
    pub skip_existing: bool,
}

impl AnimateArgs {
    /// Whether any animation flag was given.
    pub fn is_set(&self) -> bool {
        !self.animate.is_empty()
            || self.frames.is_some()
            || self.cyclic
            || self.frame_range.is_some()
            || self.fps.is_some()
            || self.skip_existing
    }
}
