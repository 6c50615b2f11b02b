//! `imp4c SCENE [-o OUT.png] [--depth DEPTH.pfm] ...`: the render flags,
//! checked before any work, and the render itself.
//!
//! In: a checked scene and the flags. Out: the PNG (and PFM) written
//! atomically, an exit code. Every bad flag — an unknown param (listing the
//! known ones), a value out of its range, a size of 0 or over
//! [`MAX_SIZE`], an unwritable output — is exit code 2 before the tree or
//! any ray is computed.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};

use crate::check::{MAX_IMAGE_SIDE, MAX_SAMPLES, MAX_TREE_DEPTH};
use crate::ir::Scene;
use crate::render::gpu::{Gpu, GpuError, GpuRenderer};
use crate::render::image::{check_writable, pfm_bytes, png_bytes, write_atomic};
use crate::render::{Overrides, Picture, Renderer};

use super::params::param_values;
use super::{EXIT_INTERNAL, EXIT_USAGE};

/// The largest width or height, as in the language's `render` block.
pub const MAX_SIZE: u32 = MAX_IMAGE_SIDE;

#[derive(Copy, Clone, Debug, PartialEq, Eq, ValueEnum)]
pub enum Backend {
    Cpu,
    Gpu,
    /// The GPU when there is an adapter, else the CPU (saying so on stderr).
    Auto,
}

#[derive(Args, Debug)]
pub struct RenderArgs {
    /// The PNG to write [default: the scene's name with .png, in the current folder].
    #[arg(short, long, value_name = "OUT.png")]
    pub output: Option<PathBuf>,
    /// Also write the depth along each ray as a PFM (+inf where nothing is hit).
    #[arg(long, value_name = "DEPTH.pfm")]
    pub depth: Option<PathBuf>,
    /// Image width in pixels, instead of the scene's.
    #[arg(long, value_name = "W")]
    pub width: Option<u32>,
    /// Image height in pixels, instead of the scene's.
    #[arg(long, value_name = "H")]
    pub height: Option<u32>,
    /// Set a param for this run (repeatable).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
    /// Depth of the 16-tree, instead of the scene's `tree_depth`.
    #[arg(long, value_name = "N")]
    pub tree_depth: Option<u32>,
    /// Samples per ray, instead of the scene's `samples`.
    #[arg(long, value_name = "N")]
    pub samples: Option<u32>,
    #[arg(long, value_enum, default_value = "auto")]
    pub backend: Backend,
    /// Report the tree, the counts and the times on standard error.
    #[arg(short, long)]
    pub verbose: bool,
}

/// Renders `scene` (read from `scene_path`) as the flags say.
pub fn render_command(args: &RenderArgs, scene: &Scene, scene_path: &Path) -> u8 {
    match run(args, scene, scene_path) {
        Ok(()) => 0,
        Err(failure) => {
            eprintln!("error: {}", failure.message);
            failure.code
        }
    }
}

/// Why a render stopped, and the exit code that says so.
struct Failure {
    code: u8,
    message: String,
}

impl From<String> for Failure {
    fn from(message: String) -> Failure {
        Failure {
            code: EXIT_USAGE,
            message,
        }
    }
}

impl From<GpuError> for Failure {
    fn from(error: GpuError) -> Failure {
        let code = match error {
            GpuError::InvalidShader(_) => EXIT_INTERNAL,
            _ => EXIT_USAGE,
        };
        Failure {
            code,
            message: error.to_string(),
        }
    }
}

fn run(args: &RenderArgs, scene: &Scene, scene_path: &Path) -> Result<(), Failure> {
    let params = param_values(scene, &args.set)?;
    let overrides = overrides(args)?;
    let output = args
        .output
        .clone()
        .unwrap_or_else(|| default_output(scene_path));
    for path in std::iter::once(&output).chain(&args.depth) {
        check_writable(path).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    }

    let start = Instant::now();
    let spinner = progress_bar(None, "building the 16-trees");
    let renderer = Renderer::new(scene, params, overrides).map_err(|e| e.to_string())?;
    spinner.finish_and_clear();
    if args.verbose {
        for (surface, prepared) in scene.surfaces.iter().zip(renderer.surfaces()) {
            let stats = &prepared.tree.stats;
            eprintln!(
                "16-tree {}: depth {}, {} cells visited, kept per level {:?}, built in {:.3?}",
                surface.name, prepared.tree.depth, stats.visited, stats.kept, stats.time
            );
        }
    }

    let picture = match args.backend {
        Backend::Cpu => render_on_cpu(&renderer, args.verbose),
        Backend::Gpu => render_on_gpu(scene, &renderer, args.verbose)?,
        Backend::Auto => match render_on_gpu(scene, &renderer, args.verbose) {
            Ok(picture) => picture,
            Err(GpuError::NoAdapter) => {
                eprintln!("note: no GPU adapter found; rendering on the CPU");
                render_on_cpu(&renderer, args.verbose)
            }
            Err(error) => {
                eprintln!("warning: {error}\nnote: rendering on the CPU instead");
                render_on_cpu(&renderer, args.verbose)
            }
        },
    };

    let png = png_bytes(&picture).map_err(|e| format!("cannot encode the PNG: {e}"))?;
    write_atomic(&output, &png).map_err(|e| format!("cannot write {}: {e}", output.display()))?;
    if let Some(depth) = &args.depth {
        write_atomic(depth, &pfm_bytes(&picture))
            .map_err(|e| format!("cannot write {}: {e}", depth.display()))?;
    }
    if args.verbose {
        eprintln!("{:.3?} in all", start.elapsed());
    }
    Ok(())
}

fn render_on_cpu(renderer: &Renderer, verbose: bool) -> Picture {
    let (width, height) = renderer.size();
    let rows = progress_bar(Some(u64::from(height)), "rendering rows");
    let start = Instant::now();
    let (picture, stats) = renderer.render_cpu(&|| rows.inc(1));
    rows.finish_and_clear();
    if verbose {
        eprintln!(
            "rendered {width}x{height} on the CPU in {:.3?} ({} hits, {:.1} F evaluations per pixel)",
            start.elapsed(),
            stats.hits,
            stats.evaluations as f64 / stats.rays.max(1) as f64,
        );
    }
    picture
}

fn render_on_gpu(scene: &Scene, renderer: &Renderer, verbose: bool) -> Result<Picture, GpuError> {
    let gpu = Gpu::new()?;
    if verbose {
        eprintln!("GPU adapter: {}", gpu.adapter());
    }
    let mut backend = GpuRenderer::new(gpu, scene)?;
    let (width, height) = renderer.size();
    let tiles = progress_bar(Some(GpuRenderer::tile_count(renderer)), "rendering tiles");
    let picture = backend.render(renderer, &|| tiles.inc(1))?;
    tiles.finish_and_clear();
    if verbose {
        let times = backend.times();
        eprintln!(
            "GPU pipeline created in {:.3?}; rendered {width}x{height} on the GPU in {:.3?}",
            times.pipeline, times.render
        );
    }
    Ok(picture)
}

fn overrides(args: &RenderArgs) -> Result<Overrides, String> {
    let check = |flag: &str, value: Option<u32>, lo: u32, hi: u32| match value {
        Some(v) if !(lo..=hi).contains(&v) => Err(format!("--{flag} {v}: must be in {lo}..={hi}")),
        _ => Ok(value),
    };
    Ok(Overrides {
        width: check("width", args.width, 1, MAX_SIZE)?,
        height: check("height", args.height, 1, MAX_SIZE)?,
        tree_depth: check("tree-depth", args.tree_depth, 0, MAX_TREE_DEPTH)?,
        samples: check("samples", args.samples, 1, MAX_SAMPLES)?,
    })
}

/// `scene.imp4` becomes `scene.png` in the current folder.
fn default_output(scene_path: &Path) -> PathBuf {
    let stem = scene_path.file_stem().unwrap_or(scene_path.as_os_str());
    PathBuf::from(stem).with_extension("png")
}

/// A bar (or a spinner when `length` is None) on a terminal; hidden otherwise.
fn progress_bar(length: Option<u64>, message: &'static str) -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = match length {
        Some(length) => ProgressBar::new(length).with_style(
            ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len}, {eta} left")
                .expect("a valid template"),
        ),
        None => ProgressBar::new_spinner(),
    };
    bar.set_message(message);
    bar
}
