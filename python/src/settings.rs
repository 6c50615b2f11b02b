//! The keyword arguments of `render`, `volume` and `animate`, and param
//! values, checked against the library's settings table.
//!
//! In: Python objects under their keywords. Out: [`Overrides`] and a
//! [`Backend`] for the engine, or param values; else `TypeError` (not a
//! number, not a whole number, not a word) or `ValueError` (out of range,
//! an unknown word or param).
//!
//! What holds: a keyword that names a setting is the setting of that name
//! in `imp4::ir::settings::RENDER`, set through [`Overrides::set`], so its
//! limits and its error's words are the checker's ("width must be in
//! [1, 16384]; this is 0"). Only `backend` and `trees`, which choose how a
//! picture is made and not what it shows, are this module's own.

use imp4::ir::settings::{self, Input, Kind, Problem, SettingError};
use imp4::ir::{Allowed, Scene};
use imp4::render::{Backend, Overrides, TreeScope};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyString};

/// The backends a render may ask for.
const BACKENDS: &[&str] = &["auto", "cpu", "gpu"];
/// What a tree build covers (`imp4c --trees`).
const TREE_SCOPES: &[&str] = &["view", "domain"];

/// The render keywords a call was given, by name, in the order given.
#[derive(Default)]
pub struct RenderKeywords<'py> {
    given: Vec<(String, Bound<'py, PyAny>)>,
}

/// What a render is asked for, checked.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Request {
    pub backend: Backend,
    pub overrides: Overrides,
    /// The tree scope asked for, if any (else the caller's default).
    pub trees: Option<TreeScope>,
}

impl<'py> RenderKeywords<'py> {
    /// The keywords of a signature that names them, those given.
    pub fn named<const N: usize>(keywords: [(&str, Option<Bound<'py, PyAny>>); N]) -> Self {
        let given = keywords
            .into_iter()
            .filter_map(|(name, value)| Some((name.to_string(), value?)))
            .collect();
        RenderKeywords { given }
    }

    /// These keywords and then `more`'s.
    pub fn and(mut self, more: RenderKeywords<'py>) -> Self {
        self.given.extend(more.given);
        self
    }

    /// The render keywords among `kwargs` (each setting that a flag
    /// overrides, `backend` and `trees`), and the rest (params).
    pub fn split(
        kwargs: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<(RenderKeywords<'py>, Option<Bound<'py, PyDict>>)> {
        let Some(kwargs) = kwargs else {
            return Ok((RenderKeywords::default(), None));
        };
        let rest = kwargs.copy()?;
        let mut given = Vec::new();
        for (key, value) in kwargs.iter() {
            let name: String = key.extract()?;
            if is_render_keyword(&name) {
                rest.del_item(&name)?;
                given.push((name, value));
            }
        }
        Ok((RenderKeywords { given }, Some(rest)))
    }

    /// The keywords checked, as the engine takes them.
    pub fn request(&self) -> PyResult<Request> {
        let mut request = Request {
            backend: Backend::Auto,
            overrides: Overrides::default(),
            trees: None,
        };
        for (name, value) in &self.given {
            match name.as_str() {
                "backend" => {
                    request.backend = match word("backend", value, BACKENDS)? {
                        "cpu" => Backend::Cpu,
                        "gpu" => Backend::Gpu,
                        _ => Backend::Auto,
                    }
                }
                "trees" => {
                    request.trees = Some(match word("trees", value, TREE_SCOPES)? {
                        "view" => TreeScope::View,
                        _ => TreeScope::Domain,
                    })
                }
                _ => {
                    let input = input(name, value)?;
                    request.overrides.set(name, &input).map_err(setting_error)?;
                }
            }
        }
        Ok(request)
    }
}

/// Whether `name` is a render keyword rather than a param.
fn is_render_keyword(name: &str) -> bool {
    name == "backend" || name == "trees" || settings::overridable(name).is_ok()
}

/// The table's input for the setting `name` from a Python value: numbers
/// as numbers, words as strings (`depth_cue` also as a bool), the orbit
/// as a pair of degrees.
fn input(name: &str, value: &Bound<'_, PyAny>) -> PyResult<Input> {
    let setting = settings::overridable(name).map_err(setting_error)?;
    let name = setting.name;
    match setting.kind {
        Kind::Integer { .. } => Ok(Input::Number(real(name, value, "a whole number")?)),
        Kind::Words(options) => match value.cast::<PyBool>() {
            Ok(on) if options == ["on", "off"] => {
                Ok(Input::Word(if on.is_true() { "on" } else { "off" }.into()))
            }
            _ => Ok(Input::Word(word(name, value, options)?.into())),
        },
        Kind::Orbit => {
            let shape = || {
                PyTypeError::new_err(format!(
                    "orbit must be a pair (yaw, pitch) in degrees, such as (30, 20), not {}",
                    type_name(value)
                ))
            };
            let pair: Vec<Bound<'_, PyAny>> = value
                .try_iter()
                .and_then(|items| items.collect::<PyResult<_>>())
                .map_err(|_| shape())?;
            let [yaw, pitch] = pair.as_slice() else {
                return Err(shape());
            };
            let yaw = real("the orbit's yaw", yaw, "a number")?;
            let pitch = real("the orbit's pitch", pitch, "a number")?;
            Ok(Input::Pair(yaw.to_radians(), pitch.to_radians()))
        }
        _ => Ok(Input::Number(real(name, value, "a number")?)),
    }
}

/// One of `options`, given as a string, in the table's words if not.
pub fn word(
    name: &'static str,
    value: &Bound<'_, PyAny>,
    options: &'static [&'static str],
) -> PyResult<&'static str> {
    let text = match value.is_instance_of::<PyString>() {
        true => value.extract::<String>()?,
        false => {
            let list: Vec<String> = options.iter().map(|o| format!("`{o}`")).collect();
            return Err(PyTypeError::new_err(format!(
                "{name} must be one of {}, not {}",
                list.join(", "),
                type_name(value)
            )));
        }
    };
    match options.iter().find(|o| **o == text) {
        Some(option) => Ok(option),
        None => Err(setting_error(SettingError {
            setting: name.into(),
            problem: Problem::UnknownWord {
                word: text,
                options,
            },
        })),
    }
}

/// A table error as Python's: a value of the wrong kind is a `TypeError`,
/// any other a `ValueError`.
pub fn setting_error(error: SettingError) -> PyErr {
    match error.problem {
        Problem::NotInteger { .. } | Problem::WrongKind { .. } => {
            PyTypeError::new_err(error.to_string())
        }
        _ => PyValueError::new_err(error.to_string()),
    }
}

/// `x` if `allowed` holds it, else the checker's words for `what`.
pub fn within(what: &str, x: f64, allowed: Allowed) -> PyResult<f64> {
    match allowed.contains(x) {
        true => Ok(x),
        false => Err(setting_error(SettingError {
            setting: what.to_string().into(),
            problem: Problem::OutOfRange { value: x, allowed },
        })),
    }
}

/// A real number (a Python or numpy int or float, not a bool), as f64.
pub fn real(what: &str, value: &Bound<'_, PyAny>, expected: &str) -> PyResult<f64> {
    let numeric = !value.is_instance_of::<PyBool>()
        && (value.is_instance_of::<PyInt>()
            || value.is_instance_of::<PyFloat>()
            || value.hasattr("__index__")?
            || value.hasattr("__float__")?);
    let x = match numeric {
        true => value.extract::<f64>().ok(),
        false => None,
    };
    x.ok_or_else(|| {
        PyTypeError::new_err(format!(
            "{what} must be {expected}, not {}",
            type_name(value)
        ))
    })
}

/// The Python type's name of `value`, for messages.
pub fn type_name(value: &Bound<'_, PyAny>) -> String {
    value
        .get_type()
        .name()
        .map_or_else(|_| "that".to_string(), |n| n.to_string())
}

/// `base` with the params of `kwargs` set: each a known param, a real
/// number, finite and within the param's range.
pub fn params(
    scene: &Scene,
    base: &[f64],
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<Vec<f64>> {
    let mut values = base.to_vec();
    for (key, value) in kwargs.into_iter().flat_map(|d| d.iter()) {
        let name: String = key.extract()?;
        let id = param_id(scene, &name)?;
        let param = &scene.params[id];
        let what = format!("`{name}`");
        let x = within(&what, real(&what, &value, "a number")?, Allowed::Finite)?;
        if let Some((lo, hi)) = param.range {
            within(&what, x, Allowed::Closed(lo, hi))?;
        }
        values[id] = x;
    }
    Ok(values)
}

/// The index of the param `name`, or a `ValueError` listing the known ones.
pub fn param_id(scene: &Scene, name: &str) -> PyResult<usize> {
    scene.param_id(name).map(|id| id.index()).ok_or_else(|| {
        let known: Vec<&str> = scene.params.iter().map(|p| p.name.as_str()).collect();
        let known = match known.is_empty() {
            true => "the scene has no params".to_string(),
            false => format!("known params: {}", known.join(", ")),
        };
        PyValueError::new_err(format!("unknown param `{name}`; {known}"))
    })
}
