//! `imp4c SCENE [-o OUT.png] [--depth DEPTH.pfm] ...`: the render flags,
//! checked before any work, and the render itself.
//!
//! In: a checked scene and the flags. Out: the picture (and depth map,
//! volumes), in the formats their extensions name
//! ([`crate::render::formats`]), committed together by the one writer
//! ([`Outputs`]): a run that fails replaces none of its files. An exit
//! code. Every bad flag — an unknown param (listing the known ones), a
//! value out of its range, a size of 0 or over [`MAX_SIZE`], an unknown
//! extension, an unwritable output — is exit code 2 before the tree or any
//! ray is computed.
//!
//! The render goes through an [`Engine`], which holds the backend rules
//! ([`crate::render::engine::fall_back`]): with `auto`, a GPU that fails
//! to start or to render leaves a note (no adapter, a tile past its time
//! limit) or a warning, printed on stderr once the engine is made or the
//! render done, and the CPU renders. What stops the engine is exit code 3
//! for a generated shader that naga rejects (a bug in imp4, whatever
//! `--backend` says) and exit code 2 for any other error ([`failure`]).
//!
//! With any animation flag (`--animate`, ...) the run is an animation's
//! instead ([`super::animate`]), with these flags for every frame.
//!
//! Memory: the picture, [`Picture::BYTES_PER_PIXEL`] bytes a pixel, and a
//! working set that does not grow with the image (a tile, a row); the PNG
//! and PFM are encoded row by row into their temporary files, an EXR in
//! blocks of 16 rows, a few at a time.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};

use crate::codegen::wgsl::{SCREEN_TILE, SEGMENTS};
use crate::diagnostics::{colors, render_colored, Problem, Sources};
use crate::ir::settings::{self, Input, Setting};
use crate::ir::{LookError, Scene, ViewMode};
use crate::render::engine::{EngineError, Progress, Unit};
use crate::render::formats::{check_volume, DepthFormat, ImageFormat};
use crate::render::gpu::{GpuError, GpuTileStats};
use crate::render::nrrd::{write_colors, write_depths};
use crate::render::output::{check_writable, is_stdout, OutputError, Outputs};
use crate::render::{Backend, BuildProgress, Engine, Overrides, TileStats, TreeScope, TreeUse};

use super::farm;
use super::flags::RenderArgs;
use super::params::param_values;
use super::{invalid_shader, EXIT_INTERNAL, EXIT_USAGE};

/// The largest width or height, as in the language's `render` block.
pub const MAX_SIZE: u32 = settings::WIDTH.max();

/// Why a render stopped, and the exit code that says so.
#[derive(Debug, PartialEq, Eq)]
pub(super) struct Failure {
    pub code: u8,
    /// The whole report, `error: ...` or `internal error: ...`.
    pub message: String,
}

impl From<String> for Failure {
    fn from(message: String) -> Failure {
        Failure {
            code: EXIT_USAGE,
            message: format!("error: {message}"),
        }
    }
}

/// A file that could not be written is exit code 2, as any I/O error.
impl From<OutputError> for Failure {
    fn from(error: OutputError) -> Failure {
        Failure::from(error.to_string())
    }
}

/// The report and exit code of what stopped the engine: a shader naga
/// rejects is an internal error (exit code 3), anything else exit code 2.
pub(super) fn failure(error: EngineError) -> Failure {
    match error {
        EngineError::Gpu(GpuError::InvalidShader(invalid)) => Failure {
            code: EXIT_INTERNAL,
            message: invalid_shader(&invalid),
        },
        error => Failure::from(error.to_string()),
    }
}

/// The diagnostic (exit code 2) of a look rule that `params` break
/// ([`Problem::look`]).
pub(super) fn look_failure(
    sources: &Sources,
    scene: &Scene,
    error: LookError,
    params: &[f64],
    at: &str,
) -> Failure {
    let problem = Problem::look(scene, error, params, at);
    Failure {
        code: EXIT_USAGE,
        message: render_colored(sources, &[problem], colors(std::io::stderr().is_terminal()))
            .trim_end()
            .to_string(),
    }
}

/// Renders a still (or a farm's part of one) as the flags say.
pub(super) fn run(
    args: &RenderArgs,
    scene: &Scene,
    sources: &Sources,
    scene_path: &Path,
) -> Result<(), Failure> {
    let params = param_values(scene, &args.set)?;
    if let Err(error) = scene.look(&params) {
        return Err(look_failure(sources, scene, error, &params, "with --set"));
    }
    let overrides = overrides(args)?;
    // A still's slice view has one hyperplane: its trees need only the
    // cells it meets. A retina's rays leave it.
    let retina_wanted = args.volume.is_some() || args.volume_rgba.is_some();
    let volume = overrides.settings(&scene.render).view == ViewMode::Volume;
    let scope = match volume || retina_wanted {
        true => TreeScope::Domain,
        false => TreeScope::View,
    };
    let overrides = Overrides {
        trees: args.trees.unwrap_or(scope),
        ..overrides
    };
    let output = args
        .output
        .clone()
        .unwrap_or_else(|| default_output(scene_path));
    let formats = check_outputs(args, &output)?;
    let mut part = farm::Part::from_flags(args, &overrides.settings(&scene.render), volume)?;
    if part
        .as_mut()
        .is_some_and(|part| part.skipped(args, &output))
    {
        return Ok(());
    }

    let start = Instant::now();
    let bar = progress_bar("building the 16-trees");
    let backend = args.backend();
    let gpu = backend != Backend::Cpu;
    // `--trees` asks for trees even where the CPU's tiles would not read them.
    let tree_use = match args.trees {
        Some(_) => TreeUse::Cells,
        None => backend.tree_use(),
    };
    let mut engine = Engine::new_reporting(scene, params, overrides, backend, tree_use, &|step| {
        report_build(&bar, scene, step, gpu)
    })
    .map_err(failure)?;
    bar.finish_and_clear();
    if args.verbose {
        for (surface, prepared) in scene.surfaces.iter().zip(engine.renderer().surfaces()) {
            let stats = &prepared.tree.stats;
            eprintln!(
                "16-tree {}: depth {}, {} cells visited, kept per level {:?}, built in {:.3?}",
                surface.name, prepared.tree.depth, stats.visited, stats.kept, stats.time
            );
        }
    }
    print_notes(&mut engine);

    let renderer = engine.renderer();
    let (width, height) = renderer.picture_size();
    if let (true, Some(gpu)) = (args.verbose, engine.gpu()) {
        let side = gpu.tile_side(renderer);
        eprintln!("GPU adapter: {}", gpu.adapter());
        eprintln!(
            "GPU tiles: {side}x{side} pixels, {} of them, at an estimated {} units a ray",
            gpu.tile_count(renderer),
            gpu.ray_work(renderer)
        );
    }
    let bar = progress_bar("rendering");
    let camera = engine.look().camera;
    // What the bar says while `retina` (a retina's cast) or a picture renders.
    let show = |retina: bool| {
        let bar = &bar;
        move |step: Progress| {
            bar.set_message(match (step.unit, retina) {
                (Unit::Rows, false) => "rendering rows",
                (Unit::Tiles, false) => "rendering tiles",
                (Unit::Rows, true) => "casting the retina, rows",
                (Unit::Tiles, true) => "casting the retina, tiles",
            });
            bar.set_length(step.total);
            bar.set_position(step.done);
        }
    };
    let picture = match &part {
        Some(part) => engine.render_view(part.view(&camera), &show(false)),
        None => engine.render(&camera, width, height, &show(volume)),
    }
    .map_err(failure)?;
    // Before a slice view's retina is cast for --volume, which has counts
    // and times of its own.
    let report = args
        .verbose
        .then(|| render_report(&engine, volume, width, height));
    // Each output is written whole into its temporary file here, and
    // committed with the others at the end.
    let mut outputs = Outputs::new();
    if retina_wanted {
        let retina = engine.retina(&camera, &show(true)).map_err(failure)?;
        if let Some(path) = &args.volume {
            outputs.write(path, |out| write_depths(out, retina))?;
        }
        if let Some(path) = &args.volume_rgba {
            outputs.write(path, |out| write_colors(out, retina))?;
        }
    }
    bar.finish_and_clear();
    print_notes(&mut engine);
    if let Some(Some(report)) = report {
        eprintln!("{report}");
    }

    let (image, depth) = formats;
    let text = part.as_ref().map(farm::Part::text).unwrap_or_default();
    outputs.write(&output, |out| image.write(out, &picture, &text))?;
    if let (Some(path), Some(depth)) = (&args.depth, depth) {
        outputs.write(path, |out| depth.write(out, &picture))?;
    }
    outputs.commit()?;
    if args.verbose {
        eprintln!("{:.3?} in all", start.elapsed());
    }
    if let Some(part) = &mut part {
        part.done(engine.render_time(), start.elapsed());
    }
    Ok(())
}

/// The `-v` line of the render just done, if a backend drew it: in the
/// volume view the counts are the retina's, its rays voxels.
fn render_report(engine: &Engine, volume: bool, width: u32, height: u32) -> Option<String> {
    let side = engine.renderer().prepared().settings.retina;
    let (what, composited, unit) = match volume {
        true => (
            format!("a {side}^3 retina"),
            format!(", composited at {width}x{height}"),
            "voxel",
        ),
        false => (format!("{width}x{height}"), String::new(), "pixel"),
    };
    if let Some(stats) = engine.cpu_stats() {
        let per_ray = |count: u64| count as f64 / stats.rays.max(1) as f64;
        let enclosures = if stats.enclosures > 0 {
            format!(", {:.1} interval evaluations", per_ray(stats.enclosures))
        } else {
            String::new()
        };
        Some(format!(
            "rendered {what} on the CPU{composited} in {:.3?} ({} hits, {:.1} F evaluations{enclosures} per {unit}){}",
            engine.render_time(),
            stats.hits,
            per_ray(stats.evaluations),
            tile_report(&stats.tiles),
        ))
    } else {
        engine.gpu().map(|gpu| {
            format!(
                "GPU pipeline created in {:.3?}; rendered {what} on the GPU in {:.3?}{composited}{}",
                gpu.times().pipeline,
                gpu.times().render,
                gpu_tile_report(&gpu.times().tiles),
            )
        })
    }
}

/// The `-v` line of the screen-space tiles, after a newline, if the render
/// used them: the live and tested tiles of each level, root tiles first,
/// and the live leaves' tape lengths against the full tape's.
fn tile_report(tiles: &TileStats) -> String {
    if tiles.tested.is_empty() {
        return String::new();
    }
    let levels: Vec<String> = (tiles.live.iter().zip(&tiles.tested))
        .map(|(live, tested)| format!("{live}/{tested}"))
        .collect();
    let leaves = tiles.live_leaves();
    format!(
        "\ntiles live/tested by level: {}; leaf tapes {:.1} instructions on average ({} to {}) of {}",
        levels.join(", "),
        tiles.leaf_instructions as f64 / leaves.max(1) as f64,
        tiles.leaf_shortest,
        tiles.leaf_longest,
        tiles.full_instructions,
    )
}

/// The `-v` line of the GPU's tile pass, after a newline, if the render
/// ran it: its screen tiles, then their t-segments, live of tested.
fn gpu_tile_report(tiles: &GpuTileStats) -> String {
    if tiles.tested[0] == 0 {
        return String::new();
    }
    format!(
        "\nGPU tiles live/tested by level: {}/{} tiles of {SCREEN_TILE}x{SCREEN_TILE} pixels, {}/{} t-segments ({SEGMENTS} a tile)",
        tiles.live[0], tiles.tested[0], tiles.live[1], tiles.tested[1],
    )
}

/// Checks a still's outputs before any work: each extension names a format
/// the flag writes, at most one is `-`, and each could be written. Returns
/// the picture's and the depth map's formats.
fn check_outputs(
    args: &RenderArgs,
    output: &Path,
) -> Result<(ImageFormat, Option<DepthFormat>), String> {
    let image = ImageFormat::of("-o", output)?;
    let depth = args
        .depth
        .as_deref()
        .map(|path| DepthFormat::of("--depth", path))
        .transpose()?;
    let volumes = [
        ("--volume", &args.volume),
        ("--volume-rgba", &args.volume_rgba),
    ];
    for (flag, path) in volumes {
        if let Some(path) = path {
            check_volume(flag, path)?;
        }
    }
    let paths = std::iter::once(output).chain(args.depth.as_deref());
    let paths: Vec<&Path> = paths
        .chain(volumes.into_iter().filter_map(|(_, path)| path.as_deref()))
        .collect();
    if paths.iter().filter(|path| is_stdout(path)).count() > 1 {
        return Err("only one output can go to standard output (-)".to_string());
    }
    for path in paths {
        check_writable(path).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    }
    Ok((image, depth))
}

/// The engine's notes and warnings (GPU fallbacks), on stderr.
pub(super) fn print_notes(engine: &mut Engine) {
    for note in engine.take_notes() {
        eprintln!("{note}");
    }
}

/// `value` of the flag that overrides `setting`, if it is within the
/// setting's limits.
pub fn check_flag(setting: &Setting, value: Option<u32>) -> Result<Option<u32>, String> {
    let flag = setting.flag.expect("a setting with a flag");
    let (lo, hi) = setting.limits();
    match value {
        Some(v) if !(lo..=hi).contains(&v) => {
            Err(format!("--{flag} {v}: must be between {lo} and {hi}"))
        }
        _ => Ok(value),
    }
}

pub(super) fn overrides(args: &RenderArgs) -> Result<Overrides, String> {
    Ok(Overrides {
        width: check_flag(&settings::WIDTH, args.width)?,
        height: check_flag(&settings::HEIGHT, args.height)?,
        tree_depth: check_flag(&settings::TREE_DEPTH, args.tree_depth)?,
        samples: check_flag(&settings::SAMPLES, args.samples)?,
        roots: args.roots,
        trees: args.trees.unwrap_or_default(),
        view: args.view,
        retina: check_flag(&settings::RETINA, args.retina)?,
        orbit: args.orbit.as_deref().map(orbit_flag).transpose()?,
        depth_cue: args.depth_cue.as_deref().map(|word| word == "on"),
        opacity: match args.opacity {
            Some(a) if !settings::OPACITY.allowed().contains(a) => {
                let (lo, hi) = settings::OPACITY.allowed().ends().expect("a closed range");
                return Err(format!("--opacity {a}: must be between {lo} and {hi}"));
            }
            opacity => opacity,
        },
        exposure: match args.exposure {
            Some(stops) => match settings::EXPOSURE.parse(&Input::Number(stops)) {
                Ok(_) => Some(stops),
                Err(error) => return Err(format!("--exposure {stops}: {error}")),
            },
            None => None,
        },
    })
}

/// `--orbit YAW,PITCH`, in degrees (a `deg` after a number is allowed),
/// as radians: any finite yaw, a pitch in `settings::ORBIT_PITCH`.
fn orbit_flag(text: &str) -> Result<(f64, f64), String> {
    let usage = || format!("--orbit {text}: expected YAW,PITCH in degrees, such as 30,20");
    let (yaw, pitch) = text.split_once(',').ok_or_else(usage)?;
    let degrees = |part: &str| {
        let part = part.trim();
        let number = part.strip_suffix("deg").unwrap_or(part);
        number.parse::<f64>().ok().filter(|x| x.is_finite())
    };
    let (yaw, pitch) = (
        degrees(yaw).ok_or_else(usage)?,
        degrees(pitch).ok_or_else(usage)?,
    );
    if !settings::ORBIT_PITCH.contains(pitch.to_radians()) {
        let (lo, hi) = settings::ORBIT_PITCH.ends().expect("an open range");
        return Err(format!(
            "--orbit {text}: the pitch must be between {} and {} degrees, exclusive",
            lo.to_degrees(),
            hi.to_degrees()
        ));
    }
    Ok((yaw.to_radians(), pitch.to_radians()))
}

/// `scene.imp4` becomes `scene.png` in the current folder.
fn default_output(scene_path: &Path) -> PathBuf {
    let stem = scene_path.file_stem().unwrap_or(scene_path.as_os_str());
    PathBuf::from(stem).with_extension("png")
}

/// Shows how far a tree build is: the surface, its level, and the boxes
/// of that level tested (the last level is most of the work, so its time
/// left is the build's). Once the last surface's last level is done, the
/// GPU pipeline, if any, is what is left.
fn report_build(bar: &ProgressBar, scene: &Scene, step: BuildProgress, gpu: bool) {
    let level = step.level;
    let last = step.surface + 1 == scene.surfaces.len() && level.level == level.depth;
    if last && level.done == level.total && gpu {
        bar.set_message("starting the GPU pipeline");
        return;
    }
    bar.set_message(format!(
        "16-tree {}: level {} of {}",
        scene.surfaces[step.surface].name, level.level, level.depth
    ));
    bar.set_length(level.total);
    bar.set_position(level.done);
    // The bar's redraws are rate-limited, and a tree of one view builds
    // its levels in milliseconds: each level shows at least once.
    if level.done == 0 {
        bar.force_draw();
    }
}

/// A bar with the time left on a terminal, ticking so that a slow step
/// never looks frozen; hidden otherwise.
pub(super) fn progress_bar(message: &'static str) -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(0).with_style(
        ProgressStyle::with_template("{spinner} {msg} [{bar:40}] {pos}/{len}, {eta} left")
            .expect("a valid template"),
    );
    bar.enable_steady_tick(std::time::Duration::from_millis(100));
    bar.set_message(message);
    bar
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::codegen::wgsl::InvalidShader;
    use crate::render::engine::fall_back;
    use std::time::Duration;

    /// What imp4c makes of the GPU's `error`: the engine's rule, then, if
    /// it stops, the report and exit code.
    fn gpu_failure(error: GpuError, backend: Backend) -> Result<String, Failure> {
        fall_back(error, backend).map_err(|error| failure(error.into()))
    }

    #[test]
    fn a_shader_naga_rejects_is_an_internal_error_on_every_backend() {
        let invalid = || {
            GpuError::InvalidShader(InvalidShader {
                diagnostic: "error: no such type `vec5`".to_string(),
            })
        };
        for backend in [Backend::Gpu, Backend::Auto] {
            let Err(failure) = gpu_failure(invalid(), backend) else {
                panic!("{backend:?} falls back on an invalid shader");
            };
            assert_eq!(failure.code, EXIT_INTERNAL);
            assert_eq!(
                failure.message,
                "internal error: the generated WGSL does not validate \
                 (this is a bug in imp4; please report it)\nerror: no such type `vec5`"
            );
        }
    }

    #[test]
    fn auto_falls_back_on_the_machine_s_limits_and_gpu_stops() {
        let timeout = || GpuError::Timeout {
            limit: Duration::from_millis(1500),
        };
        let Ok(note) = gpu_failure(timeout(), Backend::Auto) else {
            panic!("auto stops on a timeout");
        };
        assert!(
            note.starts_with("note: the GPU did not finish a tile within 1.5 s"),
            "{note}"
        );
        assert!(
            note.ends_with("note: rendering on the CPU instead"),
            "{note}"
        );
        for error in [
            timeout(),
            GpuError::NoAdapter,
            GpuError::Runtime("lost".into()),
        ] {
            let Err(failure) = gpu_failure(error, Backend::Gpu) else {
                panic!("gpu falls back");
            };
            assert_eq!(failure.code, EXIT_USAGE);
            assert!(
                failure.message.starts_with("error: "),
                "{}",
                failure.message
            );
        }
        assert!(matches!(
            gpu_failure(GpuError::Runtime("lost".into()), Backend::Auto),
            Ok(warning) if warning.starts_with("warning: ")
        ));
    }
}
