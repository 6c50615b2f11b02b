//! `imp4c SCENE --animate NAME=A..B --frames N -o PATTERN`: frames of a
//! scene whose params sweep from A to B, as image sequences for render
//! farms, an animated GIF, or a video through ffmpeg (docs/animation.md).
//!
//! In: a checked scene and the flags. Out: the frames' files and an exit
//! code. Every bad flag, and every frame of the run whose look breaks a
//! rule (a degenerate camera, a colour out of range), is exit code 2
//! before any frame is rendered.
//!
//! What holds:
//! - Frame k of N gives each animated param A + (B - A) k / (N - 1) (A
//!   when N = 1), or A + (B - A) k / N with `--cyclic`, and every other
//!   param its default or `--set` value: so frame k is pixel for pixel
//!   `imp4c --set NAME=value_k`, and a frame range renders the same frames
//!   as a full run, named by their global numbers.
//! - One [`Engine`] renders every frame: the GPU pipeline is built once,
//!   a frame's look (camera, lights, materials, rotations) is uniforms,
//!   and a surface's tree is rebuilt only when a param its field reads
//!   changes.
//! - Every file is written atomically ([`output`]), so `--skip-existing`
//!   can trust that a frame file that exists is whole.
//! - `--mesh PATTERN` writes frame k's slice as a mesh too
//!   ([`super::mesh`]), committed in one [`Outputs`] with the frame's
//!   picture and depth map, so a killed run never leaves a frame's mesh
//!   without its picture; with no `-o`, the meshes are all it writes.

pub mod output;
pub mod pattern;

use std::time::Instant;

use output::{FrameError, MAX_GIF_FPS};
use pattern::{Output, Pattern};

use super::farm::TaskLog;
use super::flags::{AnimateArgs, RenderArgs};
use super::mesh::MeshPlan;
use super::params::{param_values, parse_number};
use super::render::{failure, look_failure, overrides, print_notes, progress_bar, Failure};
use crate::diagnostics::Sources;
use crate::ir::Scene;
use crate::render::formats::DepthFormat;
use crate::render::output::{check_writable, Outputs};
use crate::render::Engine;

/// The most frames an animation may have: over 4.5 hours at 60 fps, and
/// few enough that a run's list of frames stays small.
pub const MAX_FRAMES: u64 = 1_000_000;
/// The highest `--fps` (a GIF's is [`MAX_GIF_FPS`]).
pub const MAX_FPS: f64 = 1000.0;
/// The lowest `--fps`: a GIF frame lasts at most 655.35 s.
pub const MIN_FPS: f64 = 0.01;

/// One param's sweep.
#[derive(Clone, Debug, PartialEq)]
struct Track {
    param: usize,
    from: f64,
    to: f64,
}

/// An animation as the flags describe it, checked.
#[derive(Debug)]
struct Plan {
    frames: u64,
    cyclic: bool,
    tracks: Vec<Track>,
    /// The params of every frame before the tracks apply.
    base: Vec<f64>,
    /// The frames this run renders, inclusive.
    first: u64,
    last: u64,
    /// `None` when only meshes are asked for.
    output: Option<Output>,
    depth: Option<(Pattern, DepthFormat)>,
    mesh: Option<(Pattern, MeshPlan)>,
    fps: f64,
    skip_existing: bool,
}

impl Plan {
    fn new(render: &RenderArgs, scene: &Scene) -> Result<Plan, String> {
        let args = &render.animation;
        if args.animate.is_empty() {
            return Err(
                "--frames, --cyclic, --frame-range, --fps and --skip-existing need --animate NAME=A..B"
                    .to_string(),
            );
        }
        if render.volume.is_some() || render.volume_rgba.is_some() {
            return Err(
                "--volume and --volume-rgba write one still's retina, not an animation's: \
                 render the frame with --set instead"
                    .to_string(),
            );
        }
        let frames = args
            .frames
            .ok_or("--animate needs --frames N, the number of frames")?;
        if !(1..=MAX_FRAMES).contains(&frames) {
            return Err(format!(
                "--frames {frames}: must be between 1 and {MAX_FRAMES}"
            ));
        }
        let base = param_values(scene, &render.set)?;
        let tracks = tracks(args, scene, &render.set)?;
        let (first, last) = match &args.frame_range {
            Some(range) => frame_range(range, frames)?,
            None => (0, frames - 1),
        };
        let output = match (&render.output, &render.mesh) {
            (Some(text), _) => Some(Output::parse(&text.to_string_lossy())?),
            (None, Some(_)) => None,
            (None, None) => {
                return Err(
                    "--animate needs -o PATTERN: out/frame-%04d.png, out.gif, out.mp4 \
                     or out.webm, or --mesh PATTERN"
                        .to_string(),
                )
            }
        };
        let mesh = match &render.mesh {
            Some(text) => {
                let text = text.to_string_lossy();
                let pattern = Pattern::parse(&text)?.ok_or_else(|| {
                    format!("--mesh {text}: with --animate, a pattern with a frame number, such as out/slice-%04d.glb")
                })?;
                let plan = MeshPlan::new(render, scene, &pattern.path(0))?;
                Some((pattern, plan))
            }
            None => None,
        };
        let depth = match &render.depth {
            Some(text) => Some(pattern::depth_pattern(&text.to_string_lossy())?),
            None => None,
        };
        let one_file = match &output {
            Some(Output::Sequence(..)) | None => None,
            Some(Output::Gif(_)) => Some("a GIF"),
            Some(Output::Video { .. }) => Some("a video"),
        };
        if let Some(file) = one_file {
            if args.frame_range.is_some() {
                return Err(format!(
                    "--frame-range renders part of an image sequence; {file} needs every frame \
                     (render the chunks as PNGs, then assemble them with ffmpeg: docs/animation.md)"
                ));
            }
            if args.skip_existing {
                return Err(format!(
                    "--skip-existing works on an image sequence, not on {file}"
                ));
            }
        }
        let max_fps = match output {
            Some(Output::Sequence(..)) | None if args.fps.is_some() => {
                return Err(
                    "--fps: an image sequence has no frame rate; give it to ffmpeg when \
                     assembling the frames"
                        .to_string(),
                )
            }
            Some(Output::Gif(_)) => MAX_GIF_FPS,
            _ => MAX_FPS,
        };
        let fps = args.fps.unwrap_or(30.0);
        if !(MIN_FPS..=max_fps).contains(&fps) {
            let why = if max_fps == MAX_GIF_FPS {
                " (a GIF's frame delays are whole hundredths of a second, and browsers slow \
                 delays under 2/100 s down to 1/10 s; use a video for more)"
            } else {
                ""
            };
            return Err(format!(
                "--fps {fps}: must be between {MIN_FPS} and {max_fps}{why}"
            ));
        }
        Ok(Plan {
            frames,
            cyclic: args.cyclic,
            tracks,
            base,
            first,
            last,
            output,
            depth,
            mesh,
            fps,
            skip_existing: args.skip_existing,
        })
    }

    /// The param values of frame `k`.
    fn params(&self, k: u64) -> Vec<f64> {
        let mut values = self.base.clone();
        for track in &self.tracks {
            values[track.param] = frame_value(track.from, track.to, k, self.frames, self.cyclic);
        }
        values
    }

    /// The files frame `k` writes, when they are one a frame.
    fn frame_files(&self, k: u64) -> Vec<std::path::PathBuf> {
        let mut files = Vec::new();
        if let Some(Output::Sequence(pattern, _)) = &self.output {
            files.push(pattern.path(k));
        }
        files.extend(self.depth.iter().map(|(depth, _)| depth.path(k)));
        if let Some((pattern, plan)) = &self.mesh {
            files.extend(plan.format.files(&pattern.path(k)));
        }
        files
    }

    /// Stages frame `k`'s mesh in the frame's `files`, if meshes are
    /// asked for.
    fn mesh(
        &self,
        scene: &Scene,
        k: u64,
        verbose: bool,
        files: &mut Outputs,
    ) -> Result<(), Failure> {
        if let Some((pattern, plan)) = &self.mesh {
            plan.stage(scene, &self.params(k), &pattern.path(k), verbose, files)?;
        }
        Ok(())
    }
}

/// A param's value at frame `k` of `frames` (module doc).
pub fn frame_value(from: f64, to: f64, k: u64, frames: u64, cyclic: bool) -> f64 {
    let steps = match (cyclic, frames) {
        (true, _) => frames,
        (false, 1) => return from,
        (false, _) => frames - 1,
    };
    from + (to - from) * k as f64 / steps as f64
}

/// The `--animate NAME=A..B` flags as tracks, each end within its param's range.
fn tracks(args: &AnimateArgs, scene: &Scene, sets: &[String]) -> Result<Vec<Track>, String> {
    let mut tracks: Vec<Track> = Vec::new();
    for flag in &args.animate {
        let bad = || format!("--animate {flag}: expected NAME=A..B, for example turn=0..360deg");
        let (name, range) = flag.split_once('=').ok_or_else(bad)?;
        let name = name.trim();
        let (from, to) = range.split_once("..").ok_or_else(bad)?;
        let Some(id) = scene.param_id(name) else {
            let known: Vec<&str> = scene.params.iter().map(|p| p.name.as_str()).collect();
            return Err(format!(
                "--animate {flag}: unknown param `{name}`; {}",
                if known.is_empty() {
                    "the scene has no params".to_string()
                } else {
                    format!("known params: {}", known.join(", "))
                }
            ));
        };
        let param = &scene.params[id.index()];
        let end = |text: &str| {
            parse_number(text)
                .ok_or_else(|| format!("--animate {flag}: `{}` is not a number", text.trim()))
        };
        let (from, to) = (end(from)?, end(to)?);
        if let Some((lo, hi)) = param.range {
            for value in [from, to] {
                if !(lo..=hi).contains(&value) {
                    return Err(format!(
                        "--animate {flag}: {value} is outside the range [{lo}, {hi}] of `{name}`"
                    ));
                }
            }
        }
        if tracks.iter().any(|t| t.param == id.index()) {
            return Err(format!("--animate {flag}: `{name}` is animated twice"));
        }
        let set_too = sets
            .iter()
            .any(|set| set.split_once('=').is_some_and(|(n, _)| n.trim() == name));
        if set_too {
            return Err(format!(
                "--animate {flag}: `{name}` is also given by --set; drop one of them"
            ));
        }
        tracks.push(Track {
            param: id.index(),
            from,
            to,
        });
    }
    Ok(tracks)
}

/// `I..J` within `0..frames`, inclusive.
fn frame_range(text: &str, frames: u64) -> Result<(u64, u64), String> {
    let bad = || {
        format!(
            "--frame-range {text}: expected I..J, the first and last frame (0-based, \
             inclusive) of the {frames}"
        )
    };
    let (first, last) = text.split_once("..").ok_or_else(bad)?;
    let number = |s: &str| s.trim().parse::<u64>().map_err(|_| bad());
    let (first, last) = (number(first)?, number(last)?);
    if first > last {
        return Err(format!(
            "--frame-range {text}: the first frame is after the last"
        ));
    }
    if last >= frames {
        return Err(format!(
            "--frame-range {text}: the frames are 0 to {} (--frames {frames})",
            frames - 1
        ));
    }
    Ok((first, last))
}

/// Renders the animation the flags ask for; see the module doc.
pub(super) fn run(args: &RenderArgs, scene: &Scene, sources: &Sources) -> Result<(), Failure> {
    let start = Instant::now();
    let plan = Plan::new(args, scene)?;
    let overrides = overrides(args)?;
    // Every frame this run renders has its look checked first: a camera
    // that degenerates at frame 400 stops the run before frame 0 is drawn.
    // A farm's chunk checks its own frames only.
    for k in plan.first..=plan.last {
        let params = plan.params(k);
        if let Err(error) = scene.look(&params) {
            let at = format!("at frame {k} of --frames {}, where", plan.frames);
            return Err(look_failure(sources, scene, error, &params, &at));
        }
    }
    prepare_outputs(&plan)?;
    // A farm's task (a frame range) logs every frame, and a last line.
    let mut log = args
        .animation
        .frame_range
        .is_some()
        .then(|| TaskLog::new("frame", !args.verbose));
    let mut todo = Vec::new();
    for k in plan.first..=plan.last {
        let files = plan.frame_files(k);
        match plan.skip_existing && files.iter().all(|f| f.exists()) {
            true => log
                .iter_mut()
                .for_each(|log| log.skipped(&k.to_string(), &files)),
            false => todo.push(k),
        }
    }
    let Some(&first) = todo.first() else {
        eprintln!("note: every frame's files exist already (--skip-existing)");
        log.iter().for_each(|log| log.done(start.elapsed()));
        return Ok(());
    };
    let Some(output) = &plan.output else {
        let bar = progress_bar("meshes");
        bar.set_length(todo.len() as u64);
        for &k in &todo {
            let mut files = Outputs::new();
            bar.suspend(|| plan.mesh(scene, k, args.verbose, &mut files))?;
            files
                .commit()
                .map_err(|error| format!("frame {k}: {error}"))?;
            bar.inc(1);
        }
        bar.finish_and_clear();
        return Ok(());
    };
    if matches!(output, Output::Video { .. }) {
        super::ignore_sigpipe();
    }
    let backend = args.backend();
    let params = plan.params(first);
    let mut engine = Engine::new_reporting(
        scene,
        params,
        overrides,
        backend,
        backend.tree_use(),
        &|_| {},
    )
    .map_err(failure)?;
    print_notes(&mut engine);
    let (width, height) = engine.renderer().picture_size();
    let mut writer = output::Writer::start(output, width, height, plan.fps)
        .map_err(|e| format!("cannot write {}: {e}", output_name(output, plan.first)))?;
    let bar = progress_bar("frames");
    bar.set_length(todo.len() as u64);
    for &k in &todo {
        let frame_start = Instant::now();
        let generation = engine.renderer().tree_generation();
        engine
            .set_params_blocking(plan.params(k))
            .map_err(failure)?;
        let rebuilt = engine.renderer().tree_generation() != generation;
        let camera = engine.look().camera;
        let picture = engine
            .render(&camera, width, height, &|_| {})
            .map_err(failure)?;
        print_notes(&mut engine);
        // A frame's files (its picture, depth map and mesh) are committed
        // together: --skip-existing finds all or none.
        let mut files = Outputs::new();
        writer
            .frame(k, &picture, &mut files)
            .map_err(|error| match error {
                FrameError::File(error) => format!("frame {k}: {error}"),
                FrameError::Stream(error) => {
                    let name = output_name(output, plan.first);
                    format!("cannot write frame {k} of {name}: {error}")
                }
            })?;
        if let Some((depth, format)) = &plan.depth {
            let path = depth.path(k);
            files
                .write(&path, |out| format.write(out, &picture))
                .map_err(|error| format!("frame {k}: {error}"))?;
        }
        bar.suspend(|| plan.mesh(scene, k, args.verbose, &mut files))?;
        files
            .commit()
            .map_err(|error| format!("frame {k}: {error}"))?;
        bar.inc(1);
        if let Some(log) = &mut log {
            log.rendered(&k.to_string(), frame_start.elapsed());
        }
        if args.verbose {
            bar.suspend(|| {
                eprintln!(
                    "frame {k}: {:.3?} ({}render {:.3?} on {})",
                    frame_start.elapsed(),
                    if rebuilt { "trees rebuilt, " } else { "" },
                    engine.render_time(),
                    engine.active()
                )
            });
        }
    }
    bar.finish_and_clear();
    writer
        .finish()
        .map_err(|e| format!("cannot write {}: {e}", output_name(output, plan.first)))?;
    if args.verbose {
        eprintln!("{} frames in {:.3?}", todo.len(), start.elapsed());
    }
    log.iter().for_each(|log| log.done(start.elapsed()));
    Ok(())
}

/// Checks, before any frame, that the outputs can be written: the folders
/// of image sequences are made, and a video needs ffmpeg.
fn prepare_outputs(plan: &Plan) -> Result<(), Failure> {
    let mut files = plan.frame_files(plan.first);
    match &plan.output {
        Some(Output::Sequence(..)) | None => {}
        Some(Output::Gif(path)) => files.push(path.clone()),
        Some(Output::Video { path, .. }) => {
            if !output::ffmpeg_available() {
                return Err(Failure::from(format!(
                    "-o {}: writing a video needs ffmpeg on PATH, and it is not there; \
                     install ffmpeg, or write the frames as PNGs (-o out/frame-%04d.png) \
                     and assemble them later",
                    path.display()
                )));
            }
            files.push(path.clone());
        }
    }
    for file in files {
        if let Some(folder) = file.parent().filter(|f| !f.as_os_str().is_empty()) {
            std::fs::create_dir_all(folder)
                .map_err(|e| format!("cannot make the folder {}: {e}", folder.display()))?;
        }
        check_writable(&file).map_err(|e| format!("cannot write {}: {e}", file.display()))?;
    }
    Ok(())
}

/// The output's name, as messages say it (an image sequence's frame
/// errors name the frame's file instead): an image sequence by its file
/// of frame `first`.
fn output_name(output: &Output, first: u64) -> String {
    match output {
        Output::Sequence(pattern, _) => format!("{}", pattern.path(first).display()),
        Output::Gif(path) | Output::Video { path, .. } => format!("{}", path.display()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_sweep_from_a_to_b_and_cyclic_ones_stop_short_of_b() {
        let values: Vec<f64> = (0..5).map(|k| frame_value(0.0, 1.0, k, 5, false)).collect();
        assert_eq!(values, [0.0, 0.25, 0.5, 0.75, 1.0]);
        let turn: Vec<f64> = (0..4)
            .map(|k| frame_value(0.0, 360.0, k, 4, true))
            .collect();
        assert_eq!(turn, [0.0, 90.0, 180.0, 270.0]);
        assert_eq!(frame_value(0.3, 0.9, 0, 1, false), 0.3);
    }

    #[test]
    fn frame_ranges_are_inclusive_and_within_the_frames() {
        assert_eq!(frame_range("0..9", 600), Ok((0, 9)));
        assert_eq!(frame_range("590..599", 600), Ok((590, 599)));
        assert!(frame_range("595..600", 600).is_err());
        assert!(frame_range("5..4", 600).is_err());
        assert!(frame_range("-1..4", 600).is_err());
        assert!(frame_range("4", 600).is_err());
    }
}
