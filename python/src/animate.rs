//! Animations: `scene.animate(...)`, an iterator of frames, and
//! `imp4.save_gif`, which writes frames as imp4c's `--animate` writes them.
//!
//! In: tracks (param -> (start, end)), a frame count, render keywords;
//! then pictures and an output path. Out: [`Picture`]s, one a `next()`;
//! a GIF or a video.
//!
//! What holds: frame k's params are imp4c's ([`frame_value`]), so frame
//! k is the picture of `scene.render(**{param: value_k})`; every frame
//! is rendered by the scene's one engine over trees of the whole domain,
//! as imp4c's animations are; the files go through imp4c's animation
//! writers ([`Writer`]: a temporary file that takes its name at the end),
//! with imp4c's limits on the frame rate and its words for them.

use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};

use imp4::cli::animate::output::{ffmpeg_available, FrameError, Writer, MAX_GIF_FPS};
use imp4::cli::animate::pattern::Output;
use imp4::cli::animate::{frame_value, MAX_FPS, MAX_FRAMES, MIN_FPS};
use imp4::ir::Allowed;
use imp4::render::output::Outputs;
use imp4::render::TreeScope;
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::picture::Picture;
use crate::render::still;
use crate::scene::{Job, Scene};
use crate::settings::{self, real, within, RenderKeywords, Request};

/// The frames of `scene.animate(...)`, rendered as they are read.
#[pyclass(module = "imp4", frozen)]
pub struct Frames {
    scene: Py<Scene>,
    request: Request,
    /// The params of every frame before the tracks apply.
    base: Vec<f64>,
    /// (param, start, end)
    tracks: Vec<(usize, f64, f64)>,
    frames: u64,
    cyclic: bool,
    next: AtomicU64,
}

impl Frames {
    pub fn new(
        scene: &Bound<'_, Scene>,
        tracks: &Bound<'_, PyDict>,
        frames: &Bound<'_, PyAny>,
        cyclic: bool,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Frames> {
        let s = scene.get();
        let frames = real("frames", frames, "a whole number")?;
        if frames.fract() != 0.0 {
            return Err(PyTypeError::new_err(format!(
                "frames must be a whole number; this is {frames}"
            )));
        }
        within("frames", frames, Allowed::Closed(1.0, MAX_FRAMES as f64))?;
        let (keywords, params) = RenderKeywords::split(kwargs)?;
        let base = s.params_with(params.as_ref())?;
        let mut checked: Vec<(usize, f64, f64)> = Vec::new();
        for (name, ends) in tracks.iter() {
            let name: String = name.extract()?;
            let id = settings::param_id(&s.scene, &name)?;
            if params
                .as_ref()
                .is_some_and(|p| p.contains(&name).unwrap_or(false))
            {
                return Err(PyValueError::new_err(format!(
                    "`{name}` is animated and also given as a keyword; drop one of them"
                )));
            }
            let (start, end) = ends
                .extract::<(Bound<'_, PyAny>, Bound<'_, PyAny>)>()
                .map_err(|_| {
                    PyTypeError::new_err(format!(
                        "the track of `{name}` must be a pair (start, end), such as (0, 180)"
                    ))
                })?;
            let what = format!("`{name}`");
            let end_value = |value: &Bound<'_, PyAny>| -> PyResult<f64> {
                let x = within(&what, real(&what, value, "a number")?, Allowed::Finite)?;
                match s.scene.params[id].range {
                    Some((lo, hi)) => within(&what, x, Allowed::Closed(lo, hi)),
                    None => Ok(x),
                }
            };
            checked.push((id, end_value(&start)?, end_value(&end)?));
        }
        let frames = Frames {
            scene: scene.clone().unbind(),
            request: keywords.request()?,
            base,
            tracks: checked,
            frames: frames as u64,
            cyclic,
            next: AtomicU64::new(0),
        };
        // Every frame's look first, as imp4c checks them: a camera that
        // degenerates at the last frame stops the animation before the first.
        for k in 0..frames.frames.min(MAX_CHECKED_LOOKS) {
            s.check_look(&frames.params(k))?;
        }
        Ok(frames)
    }

    /// The params of frame `k`.
    fn params(&self, k: u64) -> Vec<f64> {
        let mut values = self.base.clone();
        for &(param, start, end) in &self.tracks {
            values[param] = frame_value(start, end, k, self.frames, self.cyclic);
        }
        values
    }
}

/// How many frames' looks are checked before the first is rendered: all
/// of any animation that renders in reasonable time; the others are
/// checked as they come.
const MAX_CHECKED_LOOKS: u64 = 100_000;

#[pymethods]
impl Frames {
    fn __iter__(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
        slf
    }

    /// Renders the next frame, or ends the iteration.
    fn __next__(&self, py: Python<'_>) -> PyResult<Option<Picture>> {
        let k = self.next.fetch_add(1, Ordering::Relaxed);
        if k >= self.frames {
            return Ok(None);
        }
        let scene = self.scene.get();
        let params = self.params(k);
        scene.check_look(&params)?;
        let job = Job {
            request: self.request,
            params,
            scope: TreeScope::Domain,
        };
        still(py, scene, job).map(Some)
    }

    /// The number of frames of the whole animation.
    fn __len__(&self) -> usize {
        self.frames as usize
    }
}

/// `imp4.save_gif`; see lib.rs.
pub fn save(py: Python<'_>, pictures: &Bound<'_, PyAny>, path: &Path, fps: f64) -> PyResult<()> {
    let name = path.display().to_string();
    let output = match Output::parse(&name) {
        Ok(output @ (Output::Gif(_) | Output::Video { .. })) => output,
        _ => {
            return Err(PyValueError::new_err(format!(
                "cannot write {name}: save_gif writes a .gif, or an .mp4 or .webm through ffmpeg"
            )))
        }
    };
    let max_fps = match output {
        Output::Gif(_) => MAX_GIF_FPS,
        _ => MAX_FPS,
    };
    let fps = within("fps", fps, Allowed::Closed(MIN_FPS, max_fps))?;
    if matches!(output, Output::Video { .. }) && !py.detach(ffmpeg_available) {
        return Err(PyRuntimeError::new_err(format!(
            "cannot write {name}: writing a video needs ffmpeg on PATH, and it is not there; \
             install ffmpeg, or save a .gif"
        )));
    }
    let cannot = |e: std::io::Error| PyRuntimeError::new_err(format!("cannot write {name}: {e}"));
    let mut writer: Option<(Writer, u32, u32)> = None;
    for (k, item) in (0u64..).zip(pictures.try_iter()?) {
        let item = item?;
        let picture = item.cast::<Picture>().map_err(|_| {
            PyTypeError::new_err(format!(
                "save_gif takes Pictures, not {}",
                settings::type_name(&item)
            ))
        })?;
        let picture = &picture.get().picture;
        let (width, height) = (picture.width, picture.height);
        if writer.is_none() {
            let started = py
                .detach(|| Writer::start(&output, width, height, fps))
                .map_err(cannot)?;
            writer = Some((started, width, height));
        }
        let (out, w, h) = writer.as_mut().expect("started above");
        if (width, height) != (*w, *h) {
            return Err(PyValueError::new_err(format!(
                "frame {k} is {width}x{height}, the first {w}x{h}: the frames of {name} must be \
                 of one size"
            )));
        }
        // save_gif writes one stream, so a frame leaves no file of its own
        // to commit.
        let mut files = Outputs::new();
        py.detach(|| out.frame(k, picture, &mut files))
            .map_err(|e| match e {
                FrameError::Stream(e) => cannot(e),
                FrameError::File(e) => PyRuntimeError::new_err(e.to_string()),
            })?;
    }
    let Some((writer, _, _)) = writer else {
        return Err(PyValueError::new_err(format!(
            "cannot write {name}: there are no pictures"
        )));
    };
    py.detach(|| writer.finish()).map_err(cannot)
}
