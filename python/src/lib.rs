//! imp4 for Python: the `imp4._imp4` extension module that the `imp4`
//! package re-exports (python/imp4/__init__.py, docs/python.md).
//!
//! In: scene files or text, keyword arguments and numpy arrays from Python.
//! Out: [`Scene`]s, [`Picture`]s, [`Volume`]s and numpy arrays, or Python
//! exceptions: [`CheckError`] for a scene with errors, `ValueError` and
//! `TypeError` for bad arguments (worded as the checker words them,
//! [`settings`]), `KeyboardInterrupt` for a render stopped by Ctrl-C, and
//! [`InternalError`] for a bug in imp4.
//!
//! What holds:
//! - Everything is the library's own: the checker, the [`Engine`] that
//!   imp4c renders with, the writers and the animation writers, so that a
//!   picture is imp4c's byte for byte.
//! - The GIL is released while a scene is checked, trees are built and
//!   rays are cast; the work runs on a thread of its own, and the calling
//!   thread looks for signals every [`SIGNAL_POLL`] ([`work`]).
//! - No panic crosses into Python: one becomes [`InternalError`] with the
//!   "please report it" line of exit code 3.
//!
//! [`Engine`]: imp4::render::Engine

mod animate;
mod camera;
mod controls;
mod field;
mod picture;
mod render;
mod scene;
mod settings;
mod work;

use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyRuntimeError};
use pyo3::prelude::*;

pub use picture::{Picture, Volume};
pub use scene::Scene;
pub use work::SIGNAL_POLL;

create_exception!(
    imp4,
    CheckError,
    PyException,
    "The scene has errors. `.diagnostics` lists them as dicts with the fields of \
     `imp4 check --format json`; `str()` is the report `imp4 check` prints."
);
create_exception!(
    imp4,
    InternalError,
    PyRuntimeError,
    "A bug in imp4 itself (exit code 3 of the commands): please report it."
);

/// Checks the scene file at `path` (imports resolve relative to the file)
/// and returns it as a Scene. Raises CheckError when it has errors, and
/// OSError when it cannot be read.
#[pyfunction]
fn load(py: Python<'_>, path: std::path::PathBuf) -> PyResult<Scene> {
    Scene::load(py, &path)
}

/// Writes pictures (an iterable of Picture, all of one size, such as
/// `scene.animate(...)`) as an animated GIF (`.gif`) or a video through
/// ffmpeg (`.mp4`, `.webm`), at `fps` frames a second, as imp4c's
/// `--animate` writes them. The file appears whole or not at all.
#[pyfunction]
#[pyo3(signature = (pictures, path, fps = 30.0))]
fn save_gif(
    py: Python<'_>,
    pictures: &Bound<'_, PyAny>,
    path: std::path::PathBuf,
    fps: f64,
) -> PyResult<()> {
    animate::save(py, pictures, &path, fps)
}

/// The extension module.
#[pymodule]
fn _imp4(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("CheckError", py.get_type::<CheckError>())?;
    m.add("InternalError", py.get_type::<InternalError>())?;
    m.add_class::<Scene>()?;
    m.add_class::<Picture>()?;
    m.add_class::<Volume>()?;
    m.add_class::<animate::Frames>()?;
    m.add_class::<controls::Controls>()?;
    m.add_function(wrap_pyfunction!(load, m)?)?;
    m.add_function(wrap_pyfunction!(save_gif, m)?)?;
    Ok(())
}
