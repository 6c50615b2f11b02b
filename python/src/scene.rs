//! `imp4.Scene`: a checked scene, its params and camera, and everything
//! rendered or evaluated from it.
//!
//! In: a scene file or text, then calls. Out: [`Picture`]s, [`Volume`]s,
//! arrays and dicts, or exceptions (lib.rs).
//!
//! What holds:
//! - A scene with errors never becomes a Scene: [`CheckError`] carries
//!   the diagnostics of `imp4 check --format json` and its report.
//! - Renders go through one cached [`Engine`], as imp4c's animations do:
//!   while the backend and the settings stay, a new render only sets the
//!   params (rebuilding the trees of the surfaces whose fields read one
//!   that changed), the orbit, opacity and depth cue, and casts (or only
//!   composites the volume view's retina again); any other change makes a
//!   new engine. The
//!   engine is taken out of the scene while it works, so a render that
//!   Ctrl-C unwinds leaves no half-used engine behind.
//! - A still's trees cover what its view needs, as imp4c's do: the
//!   camera's hyperplane in the slice view, the domain in the volume view
//!   and for a retina; the picture is the same either way.

use std::path::Path;
use std::sync::{Mutex, MutexGuard};

use imp4::check::{check_file, Checked};
use imp4::diagnostics::{render as report, to_json, Problem, Sources};
use imp4::ir::{self, Camera, ViewMode};
use imp4::render::engine::Progress;
use imp4::render::gpu::GpuError;
use imp4::render::{Backend, Engine, EngineError, Overrides, TreeScope};
use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::picture::{Picture, Volume};
use crate::settings::{self, setting_error, RenderKeywords, Request};
use crate::work::{self, Cancel};
use crate::{animate, camera, field, render, CheckError, InternalError};

/// A checked scene: its params and camera, and what is rendered and
/// evaluated from it. `imp4.load(path)` reads one from a file,
/// `imp4.Scene(text, name="scene.imp4")` checks text.
#[pyclass(module = "imp4", frozen)]
pub struct Scene {
    pub(crate) name: String,
    pub(crate) scene: ir::Scene,
    sources: Sources,
    /// The warnings of the check, as `imp4 check --format json` has them.
    warnings: String,
    state: Mutex<State>,
}

/// What calls change: the params set, the camera set, the engine.
struct State {
    params: Vec<f64>,
    /// The camera set through `scene.camera`, over the scene's.
    camera: Option<Camera>,
    engine: Option<Cached>,
}

/// The engine, and the backend and settings it was made for.
pub(crate) struct Cached {
    backend: Backend,
    overrides: Overrides,
    engine: Engine,
}

/// Where the engine of a render comes from, and what it casts.
pub(crate) struct Job {
    pub request: Request,
    pub params: Vec<f64>,
    /// The tree scope unless the request names one.
    pub scope: TreeScope,
}

impl Scene {
    /// Checks the file at `path`.
    pub fn load(py: Python<'_>, path: &Path) -> PyResult<Scene> {
        let checked = py.detach(|| check_file(path)).map_err(|e| {
            let message = format!("cannot read {}: {e}", path.display());
            match e.kind() {
                std::io::ErrorKind::NotFound => PyFileNotFoundError::new_err(message),
                _ => PyOSError::new_err(message),
            }
        })?;
        Scene::checked(py, &path.display().to_string(), checked)
    }

    /// The scene of a check, or its [`CheckError`].
    fn checked(py: Python<'_>, name: &str, checked: Checked) -> PyResult<Scene> {
        let json = |problems: &[Problem]| {
            serde_json::to_string(&to_json(&checked.sources, problems))
                .expect("diagnostics are plain data")
        };
        let Some(scene) = checked.scene else {
            let report = match checked.has_errors() {
                true => report(&checked.sources, &checked.problems)
                    .trim_end()
                    .to_string(),
                false => {
                    format!("{name} is a library (definitions only): it has no surface or camera")
                }
            };
            let error = CheckError::new_err(report);
            let diagnostics = from_json(py, &json(&checked.problems))?;
            error.value(py).setattr("diagnostics", diagnostics)?;
            return Err(error);
        };
        Ok(Scene {
            name: name.to_string(),
            warnings: json(&checked.problems),
            sources: checked.sources,
            state: Mutex::new(State {
                params: scene.default_params(),
                camera: None,
                engine: None,
            }),
            scene,
        })
    }

    fn state(&self) -> MutexGuard<'_, State> {
        // A render that unwinds holds no lock: the state is whole.
        self.state
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
    }

    pub(crate) fn current_params(&self) -> Vec<f64> {
        self.state().params.clone()
    }

    /// The params with `kwargs` set, checked, with a look that keeps the
    /// look's rules (else the diagnostic imp4c prints for `--set`).
    pub(crate) fn params_with(&self, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<f64>> {
        let params = settings::params(&self.scene, &self.current_params(), kwargs)?;
        self.check_look(&params)?;
        Ok(params)
    }

    pub(crate) fn check_look(&self, params: &[f64]) -> PyResult<()> {
        match self.scene.look(params) {
            Ok(_) => Ok(()),
            Err(error) => {
                let problem = Problem::look(&self.scene, error, params, "with");
                let text = report(&self.sources, &[problem]);
                Err(PyValueError::new_err(text.trim_end().to_string()))
            }
        }
    }

    /// Runs `cast` on the engine of `job` (the cached one when it fits),
    /// without the GIL; the engine goes back into the cache afterwards.
    pub(crate) fn with_engine<T: Send>(
        &self,
        py: Python<'_>,
        job: Job,
        cast: impl FnOnce(&mut Engine, &Camera, &Cancel) -> PyResult<T> + Send,
    ) -> PyResult<T> {
        let overrides = Overrides {
            trees: job.request.trees.unwrap_or(job.scope),
            ..job.request.overrides
        };
        let backend = job.request.backend;
        let (cached, camera) = {
            let mut state = self.state();
            (state.engine.take(), state.camera)
        };
        work::run(py, |cancel| {
            let mut engine = match cached {
                Some(c) if c.backend == backend && reusable(&c.overrides, &overrides) => {
                    let mut engine = c.engine;
                    engine
                        .set_params_blocking(job.params)
                        .map_err(engine_error)?;
                    // Only the composite's settings differ (`reusable`).
                    engine.set_overrides(overrides).map_err(setting_error)?;
                    engine
                }
                other => {
                    // The old engine goes first: two could double the memory.
                    drop(other);
                    Engine::new_reporting(
                        &self.scene,
                        job.params,
                        overrides,
                        backend,
                        backend.tree_use(),
                        &|_| cancel.check(),
                    )
                    .map_err(engine_error)?
                }
            };
            let camera = camera.unwrap_or(engine.look().camera);
            engine.set_stop(Some(cancel.flag()));
            let result = cast(&mut engine, &camera, cancel);
            engine.set_stop(None);
            self.state().engine = Some(Cached {
                backend,
                overrides,
                engine,
            });
            result
        })
    }

    /// The surface `name`, or the first.
    fn surface(&self, name: Option<&str>) -> PyResult<&ir::Surface> {
        match name {
            None => Ok(&self.scene.surfaces[0]),
            Some(name) => self.scene.surface(name).ok_or_else(|| {
                let names: Vec<&str> = self
                    .scene
                    .surfaces
                    .iter()
                    .map(|s| s.name.as_str())
                    .collect();
                PyValueError::new_err(format!(
                    "no surface `{name}`; the scene has {}",
                    names.join(", ")
                ))
            }),
        }
    }
}

/// Whether an engine made for `cached` renders `wanted` once given
/// `wanted` whole (`Engine::set_overrides`, which takes the scene's own
/// value back for an override left out): only the orbit, the opacity and
/// the depth cue, which change the composite and cast nothing, may differ.
fn reusable(cached: &Overrides, wanted: &Overrides) -> bool {
    let fixed = |o: &Overrides| Overrides {
        orbit: None,
        opacity: None,
        depth_cue: None,
        ..*o
    };
    fixed(cached) == fixed(wanted)
}

/// What stopped the engine, as Python sees it: a shader naga rejects is
/// a bug in imp4 (exit code 3 of imp4c), a look rule a `ValueError`,
/// anything else (a tree over its budget, a GPU that failed with
/// `backend="gpu"`) a `RuntimeError`, each worded as imp4c words it.
pub(crate) fn engine_error(error: EngineError) -> PyErr {
    match error {
        EngineError::Gpu(GpuError::InvalidShader(invalid)) => {
            InternalError::new_err(imp4::cli::invalid_shader(&invalid))
        }
        EngineError::Look(error) => PyValueError::new_err(error.to_string()),
        error => PyRuntimeError::new_err(error.to_string()),
    }
}

/// A JSON text as Python objects.
pub(crate) fn from_json<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}

#[pymethods]
impl Scene {
    /// Checks the scene `text`, shown in messages as the file `name`; it
    /// may import only the standard library. Raises CheckError when it has
    /// errors.
    #[new]
    #[pyo3(signature = (text, name = "scene.imp4"))]
    fn new(py: Python<'_>, text: &str, name: &str) -> PyResult<Scene> {
        let checked = py.detach(|| imp4::check::check_text(name, text));
        Scene::checked(py, name, checked)
    }

    /// The scene's name: its path, or the name given with its text.
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    /// The check's warnings, as dicts with the fields of
    /// `imp4 check --format json`.
    #[getter]
    fn warnings<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        from_json(py, &self.warnings)
    }

    /// The params: a dict from each name to {"default": value, "range":
    /// (lo, hi) or None}, in the scene's order.
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let params = PyDict::new(py);
        for param in &self.scene.params {
            let entry = PyDict::new(py);
            entry.set_item("default", param.default)?;
            entry.set_item("range", param.range)?;
            params.set_item(&param.name, entry)?;
        }
        Ok(params)
    }

    /// The params' values now (their defaults until `set` changes them).
    #[getter]
    fn values<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let values = PyDict::new(py);
        for (param, value) in self.scene.params.iter().zip(self.current_params()) {
            values.set_item(&param.name, value)?;
        }
        Ok(values)
    }

    /// What `imp4 info --json` prints for the scene, as a dict.
    fn info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let info = imp4::cli::info_json(&self.scene, &self.name);
        from_json(py, &info.to_string())
    }

    /// The 4D camera as a dict: from, to, up, over (4-tuples), projection
    /// ("perspective" or "orthographic") and fov (degrees) or height. It
    /// is the scene's at the params set, until a camera is assigned.
    /// Assign a dict of some of those keys to change them (checked as the
    /// checker checks a camera), or None to go back to the scene's.
    #[getter]
    fn get_camera<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        camera::to_dict(py, &self.camera_now()?)
    }

    #[setter]
    fn set_camera(&self, value: Option<&Bound<'_, PyDict>>) -> PyResult<()> {
        let camera = match value {
            None => None,
            Some(dict) => Some(camera::from_dict(&self.camera_now()?, dict)?),
        };
        self.state().camera = camera;
        Ok(())
    }

    /// Sets params by name (`scene.set(t=0.5)`), checked against their
    /// ranges, for every later render; returns the scene.
    #[pyo3(signature = (**params))]
    fn set<'py>(
        slf: &Bound<'py, Self>,
        params: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, Self>> {
        let values = slf.get().params_with(params)?;
        slf.get().state().params = values;
        Ok(slf.clone())
    }

    /// Renders a picture as imp4c does, with the scene's settings but
    /// those given: width and height in pixels; backend "auto", "cpu" or
    /// "gpu"; view "slice" or "volume"; roots "sampled" or "certified";
    /// samples; tree_depth; retina (the volume view's side N); orbit
    /// (yaw, pitch) in degrees; opacity in [0, 1]; depth_cue; trees
    /// "view" or "domain"; and any other setting of the render block that
    /// imp4c has a flag for (exposure, in stops). Each is checked against
    /// the settings table and worded as the checker words it. Other
    /// keywords set params for this render only. Ctrl-C raises
    /// KeyboardInterrupt: a CPU render casts no row after it, a GPU render
    /// stops after the tile under way.
    #[pyo3(signature = (
        width = None, height = None, *, backend = None, view = None, roots = None,
        samples = None, tree_depth = None, retina = None, orbit = None, opacity = None,
        depth_cue = None, trees = None, **params
    ))]
    #[allow(clippy::too_many_arguments)]
    fn render<'py>(
        &self,
        py: Python<'py>,
        width: Option<Bound<'py, PyAny>>,
        height: Option<Bound<'py, PyAny>>,
        backend: Option<Bound<'py, PyAny>>,
        view: Option<Bound<'py, PyAny>>,
        roots: Option<Bound<'py, PyAny>>,
        samples: Option<Bound<'py, PyAny>>,
        tree_depth: Option<Bound<'py, PyAny>>,
        retina: Option<Bound<'py, PyAny>>,
        orbit: Option<Bound<'py, PyAny>>,
        opacity: Option<Bound<'py, PyAny>>,
        depth_cue: Option<Bound<'py, PyAny>>,
        trees: Option<Bound<'py, PyAny>>,
        params: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Picture> {
        let keywords = RenderKeywords::named([
            ("width", width),
            ("height", height),
            ("backend", backend),
            ("view", view),
            ("roots", roots),
            ("samples", samples),
            ("tree_depth", tree_depth),
            ("retina", retina),
            ("orbit", orbit),
            ("opacity", opacity),
            ("depth_cue", depth_cue),
            ("trees", trees),
        ]);
        // Settings without a named argument of their own (`exposure`).
        let (more, params) = RenderKeywords::split(params)?;
        let request = keywords.and(more).request()?;
        let params = self.params_with(params.as_ref())?;
        let view = request.overrides.settings(&self.scene.render).view;
        let scope = match view == ViewMode::Volume {
            true => TreeScope::Domain,
            false => TreeScope::View,
        };
        render::still(
            py,
            self,
            Job {
                request,
                params,
                scope,
            },
        )
    }

    /// The retina of the volume view, N x N x N voxels (N = retina, else
    /// the scene's), as imp4c's --volume and --volume-rgba write it: a
    /// Volume whose `depths` (float32 (N, N, N) indexed [k, j, i], inf for
    /// a miss) and `rgba` (uint8 (N, N, N, 4)) unpack as
    /// `depths, rgba = scene.volume(retina=64)`. Takes backend, roots,
    /// samples and tree_depth as render does; other keywords set params.
    #[pyo3(signature = (
        retina = None, *, backend = None, roots = None, samples = None, tree_depth = None,
        **params
    ))]
    #[allow(clippy::too_many_arguments)]
    fn volume<'py>(
        &self,
        py: Python<'py>,
        retina: Option<Bound<'py, PyAny>>,
        backend: Option<Bound<'py, PyAny>>,
        roots: Option<Bound<'py, PyAny>>,
        samples: Option<Bound<'py, PyAny>>,
        tree_depth: Option<Bound<'py, PyAny>>,
        params: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Volume> {
        let keywords = RenderKeywords::named([
            ("retina", retina),
            ("backend", backend),
            ("roots", roots),
            ("samples", samples),
            ("tree_depth", tree_depth),
        ]);
        let job = Job {
            request: keywords.request()?,
            params: self.params_with(params)?,
            scope: TreeScope::Domain,
        };
        let retina = self.with_engine(py, job, |engine, camera, cancel| {
            let progress = |_: Progress| cancel.check();
            let retina = engine.retina(camera, &progress).map_err(engine_error)?;
            Ok(retina.clone())
        })?;
        Ok(Volume::new(py, &retina))
    }

    /// Frames of an animation, as imp4c --animate renders them: `tracks`
    /// maps each animated param to its (start, end); frame k of `frames`
    /// gives it start + (end - start) k / (frames - 1), or k / frames
    /// with `cyclic`. Other keywords are render's, or set params for every
    /// frame. Returns an iterator of Picture; the frames are rendered as
    /// it is read.
    #[pyo3(signature = (tracks, frames, cyclic = false, **kwargs))]
    fn animate(
        slf: &Bound<'_, Self>,
        tracks: &Bound<'_, PyDict>,
        frames: &Bound<'_, PyAny>,
        cyclic: bool,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<animate::Frames> {
        animate::Frames::new(slf, tracks, frames, cyclic, kwargs)
    }

    /// F and its gradient at each row of `points`, an (M, 4) array of
    /// (x, y, z, w): a float64 array (M,) and one (M, 4), as `imp4 eval
    /// --point` computes them. `surface` names the surface (default the
    /// first); other keywords set params for this call.
    #[pyo3(signature = (points, *, surface = None, **params))]
    fn eval<'py>(
        &self,
        py: Python<'py>,
        points: &Bound<'py, PyAny>,
        surface: Option<&str>,
        params: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<field::Evaluated<'py>> {
        let params = settings::params(&self.scene, &self.current_params(), params)?;
        field::eval(py, self.surface(surface)?, points, &params)
    }

    /// F's interval enclosure over the box from corner `lo` to corner
    /// `hi` (4 numbers each): (lower, upper), as `imp4 eval --box`
    /// computes it. F may vanish in the box only if lower <= 0 <= upper.
    #[pyo3(signature = (lo, hi, *, surface = None, **params))]
    fn enclose(
        &self,
        lo: &Bound<'_, PyAny>,
        hi: &Bound<'_, PyAny>,
        surface: Option<&str>,
        params: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<(f64, f64)> {
        let params = settings::params(&self.scene, &self.current_params(), params)?;
        field::enclose(self.surface(surface)?, lo, hi, &params)
    }

    fn __repr__(&self) -> String {
        let names: Vec<&str> = self
            .scene
            .surfaces
            .iter()
            .map(|s| s.name.as_str())
            .collect();
        format!(
            "<imp4.Scene {}: surfaces {}, {} params>",
            self.name,
            names.join(", "),
            self.scene.params.len()
        )
    }
}

impl Scene {
    /// The camera renders use now.
    fn camera_now(&self) -> PyResult<Camera> {
        let (camera, params) = {
            let state = self.state();
            (state.camera, state.params.clone())
        };
        match camera {
            Some(camera) => Ok(camera),
            None => Ok(self
                .scene
                .look(&params)
                .map_err(|e| PyValueError::new_err(e.to_string()))?
                .camera),
        }
    }
}
