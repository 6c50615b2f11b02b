//! `scene.camera` as a dict: from, to, up, over (4-tuples), projection
//! ("perspective" or "orthographic") and fov (degrees, the full vertical
//! angle) or height (world units).
//!
//! In: a camera, or a dict of some of those keys over a camera. Out: the
//! dict, or the camera with them replaced, checked by the checker's rules
//! and worded as it words them (a fov in (0, 180) degrees, a height above
//! 0, a camera that has a frame: [`camera_defect_words`]).

use glam::DVec4;
use imp4::diagnostics::camera_defect_words;
use imp4::ir::settings::{self, Input, Parsed, Setting};
use imp4::ir::{Allowed, Camera, Projection};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::settings::{real, setting_error, type_name, within, word};

/// The camera as a dict (the module doc).
pub fn to_dict<'py>(py: Python<'py>, camera: &Camera) -> PyResult<Bound<'py, PyDict>> {
    let dict = PyDict::new(py);
    let vector = |v: DVec4| (v.x, v.y, v.z, v.w);
    dict.set_item("from", vector(camera.from))?;
    dict.set_item("to", vector(camera.to))?;
    dict.set_item("up", vector(camera.up))?;
    dict.set_item("over", vector(camera.over))?;
    match camera.projection {
        Projection::Perspective { fov } => {
            dict.set_item("projection", "perspective")?;
            dict.set_item("fov", fov.to_degrees())?;
        }
        Projection::Orthographic { height } => {
            dict.set_item("projection", "orthographic")?;
            dict.set_item("height", height)?;
        }
    }
    Ok(dict)
}

/// `camera` with the keys of `dict` replaced, checked.
pub fn from_dict(camera: &Camera, dict: &Bound<'_, PyDict>) -> PyResult<Camera> {
    let mut camera = *camera;
    let mut projection = None;
    let (mut fov, mut height) = (None, None);
    for (key, value) in dict.iter() {
        let key: String = key.extract()?;
        match key.as_str() {
            "from" => camera.from = vector(&key, &value)?,
            "to" => camera.to = vector(&key, &value)?,
            "up" => camera.up = vector(&key, &value)?,
            "over" => camera.over = vector(&key, &value)?,
            "projection" => {
                let words = settings::PROJECTION.words();
                projection = Some(word(settings::PROJECTION.name, &value, words)?);
            }
            "fov" => {
                let degrees = real("fov", &value, "a number of degrees")?;
                fov = Some(number(&settings::FOV, degrees.to_radians())?);
            }
            "height" => {
                let h = real("height", &value, "a number")?;
                height = Some(number(&settings::CAMERA_HEIGHT, h)?);
            }
            _ => {
                let keys: Vec<&str> = settings::CAMERA.iter().map(|s| s.name).collect();
                return Err(PyValueError::new_err(format!(
                    "the camera has no key `{key}`; its keys are {}",
                    keys.join(", ")
                )));
            }
        }
    }
    let perspective = match projection {
        Some(word) => word == "perspective",
        None => matches!(camera.projection, Projection::Perspective { .. }),
    };
    camera.projection = match (perspective, camera.projection) {
        (true, _) if height.is_some() => return Err(ignored("height", "a perspective")),
        (false, _) if fov.is_some() => return Err(ignored("fov", "an orthographic")),
        (true, Projection::Perspective { fov: old }) => Projection::Perspective {
            fov: fov.unwrap_or(old),
        },
        (true, _) => Projection::Perspective {
            fov: fov.ok_or_else(|| needs("a perspective", "fov"))?,
        },
        (false, Projection::Orthographic { height: old }) => Projection::Orthographic {
            height: height.unwrap_or(old),
        },
        (false, _) => Projection::Orthographic {
            height: height.ok_or_else(|| needs("an orthographic", "height"))?,
        },
    };
    if let Some(defect) = camera.defect() {
        let (message, hint) = camera_defect_words(defect);
        return Err(PyValueError::new_err(format!("{message}; {hint}")));
    }
    Ok(camera)
}

fn ignored(key: &str, camera: &str) -> PyErr {
    PyValueError::new_err(format!("{camera} camera has no `{key}`"))
}

fn needs(camera: &str, key: &str) -> PyErr {
    PyValueError::new_err(format!("{camera} camera needs `{key}`"))
}

/// `x` as the number setting `setting` takes it, in the checker's words if not.
fn number(setting: &Setting, x: f64) -> PyResult<f64> {
    match setting.parse(&Input::Number(x)).map_err(setting_error)? {
        Parsed::Number(x) => Ok(x),
        parsed => unreachable!("{} parsed as {parsed:?}", setting.name),
    }
}

/// A point or direction of R^4: 4 finite numbers.
pub fn vector(what: &str, value: &Bound<'_, PyAny>) -> PyResult<DVec4> {
    let shape = || {
        PyTypeError::new_err(format!(
            "{what} must be 4 numbers (x, y, z, w), not {}",
            type_name(value)
        ))
    };
    let items: Vec<Bound<'_, PyAny>> = value
        .try_iter()
        .and_then(|items| items.collect::<PyResult<_>>())
        .map_err(|_| shape())?;
    if items.len() != 4 {
        return Err(PyValueError::new_err(format!(
            "{what} must be 4 numbers (x, y, z, w), not {}",
            items.len()
        )));
    }
    let mut v = [0.0; 4];
    for (slot, item) in v.iter_mut().zip(&items) {
        *slot = within(what, real(what, item, "4 numbers")?, Allowed::Finite)?;
    }
    Ok(DVec4::from_array(v))
}
