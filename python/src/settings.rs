//! The keyword arguments of `render`, `volume` and `animate`, and param
//! values, checked in one place against the limits the checker uses.
//!
//! In: Python objects under their keywords. Out: [`Overrides`] and a
//! [`Backend`] for the engine, or param values; else `TypeError` (not a
//! number, not a whole number, not a word) or `ValueError` (out of range,
//! an unknown word or param), worded as the checker words the same
//! setting in a `render` block ([`out_of_range_words`],
//! [`unknown_word_words`]): "width must be in [1, 16384]; this is 0".
//!
//! What holds: [`SETTINGS`] is the one table of the keywords' limits
//! here; its numbers are the checker's constants. The library's settings
//! table (src/ir/settings.rs, issue 20) is to replace it.

use imp4::check::{MAX_IMAGE_SIDE, MAX_RETINA, MAX_SAMPLES, MAX_TREE_DEPTH};
use imp4::diagnostics::{out_of_range_words, unknown_word_words};
use imp4::ir::{Allowed, Roots, Scene, ViewMode};
use imp4::render::{Backend, Overrides, TreeScope};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyString};

/// What a keyword takes.
enum Kind {
    /// A whole number in `lo..=hi`.
    Whole(u32, u32),
    /// A number among `Allowed`.
    Number(Allowed),
    /// One of these words.
    Word(&'static [&'static str]),
}

/// The keywords and their limits (the module doc).
const SETTINGS: &[(&str, Kind)] = &[
    ("width", Kind::Whole(1, MAX_IMAGE_SIDE)),
    ("height", Kind::Whole(1, MAX_IMAGE_SIDE)),
    ("samples", Kind::Whole(1, MAX_SAMPLES)),
    ("tree_depth", Kind::Whole(0, MAX_TREE_DEPTH)),
    ("retina", Kind::Whole(1, MAX_RETINA)),
    ("opacity", Kind::Number(Allowed::Closed(0.0, 1.0))),
    ("roots", Kind::Word(&["sampled", "certified"])),
    ("view", Kind::Word(&["slice", "volume"])),
    ("backend", Kind::Word(&["auto", "cpu", "gpu"])),
    ("trees", Kind::Word(&["view", "domain"])),
];

/// The orbit's yaw, any finite number of degrees, and its pitch, short
/// of straight up or down: the checker's `orbit = (YAW, PITCH)`.
const YAW: Allowed = Allowed::Finite;
const PITCH: Allowed = Allowed::Open {
    lo: -std::f64::consts::FRAC_PI_2,
    hi: std::f64::consts::FRAC_PI_2,
    degrees: true,
};

/// The keyword arguments every render takes, as Python gave them.
#[derive(Default)]
pub struct RenderKeywords<'py> {
    pub width: Option<Bound<'py, PyAny>>,
    pub height: Option<Bound<'py, PyAny>>,
    pub backend: Option<Bound<'py, PyAny>>,
    pub view: Option<Bound<'py, PyAny>>,
    pub roots: Option<Bound<'py, PyAny>>,
    pub samples: Option<Bound<'py, PyAny>>,
    pub tree_depth: Option<Bound<'py, PyAny>>,
    pub retina: Option<Bound<'py, PyAny>>,
    pub orbit: Option<Bound<'py, PyAny>>,
    pub opacity: Option<Bound<'py, PyAny>>,
    pub depth_cue: Option<Bound<'py, PyAny>>,
    pub trees: Option<Bound<'py, PyAny>>,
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
    /// The render keywords among `kwargs`, and the rest (params).
    pub fn split(
        kwargs: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<(RenderKeywords<'py>, Option<Bound<'py, PyDict>>)> {
        let Some(kwargs) = kwargs else {
            return Ok((RenderKeywords::default(), None));
        };
        let rest = kwargs.copy()?;
        let take = |key: &str| -> PyResult<Option<Bound<'py, PyAny>>> {
            let value = rest.get_item(key)?;
            rest.del_item(key).ok();
            Ok(value)
        };
        let keywords = RenderKeywords {
            width: take("width")?,
            height: take("height")?,
            backend: take("backend")?,
            view: take("view")?,
            roots: take("roots")?,
            samples: take("samples")?,
            tree_depth: take("tree_depth")?,
            retina: take("retina")?,
            orbit: take("orbit")?,
            opacity: take("opacity")?,
            depth_cue: take("depth_cue")?,
            trees: take("trees")?,
        };
        Ok((keywords, Some(rest)))
    }

    /// The keywords checked, as the engine takes them.
    pub fn request(&self) -> PyResult<Request> {
        let whole = |key: &str, value: &Option<Bound<'_, PyAny>>| {
            value.as_ref().map(|v| whole(key, v)).transpose()
        };
        let word = |key: &str, value: &Option<Bound<'_, PyAny>>| {
            value.as_ref().map(|v| word(key, v)).transpose()
        };
        let backend = match word("backend", &self.backend)? {
            Some("cpu") => Backend::Cpu,
            Some("gpu") => Backend::Gpu,
            _ => Backend::Auto,
        };
        let overrides = Overrides {
            width: whole("width", &self.width)?,
            height: whole("height", &self.height)?,
            tree_depth: whole("tree_depth", &self.tree_depth)?,
            samples: whole("samples", &self.samples)?,
            retina: whole("retina", &self.retina)?,
            roots: word("roots", &self.roots)?.map(|w| match w {
                "certified" => Roots::Certified,
                _ => Roots::Sampled,
            }),
            view: word("view", &self.view)?.map(|w| match w {
                "volume" => ViewMode::Volume,
                _ => ViewMode::Slice,
            }),
            orbit: self.orbit.as_ref().map(orbit).transpose()?,
            opacity: self
                .opacity
                .as_ref()
                .map(|v| number("opacity", v))
                .transpose()?,
            depth_cue: self.depth_cue.as_ref().map(switch).transpose()?,
            ..Overrides::default()
        };
        let trees = word("trees", &self.trees)?.map(|w| match w {
            "view" => TreeScope::View,
            _ => TreeScope::Domain,
        });
        Ok(Request {
            backend,
            overrides,
            trees,
        })
    }
}

fn kind(key: &str) -> &'static Kind {
    &SETTINGS
        .iter()
        .find(|(name, _)| *name == key)
        .expect("every keyword is in SETTINGS")
        .1
}

/// The checker's message and hint as one line.
fn line((message, hint): (String, String)) -> String {
    format!("{message}; {hint}")
}

/// A whole number within `key`'s limits.
fn whole(key: &str, value: &Bound<'_, PyAny>) -> PyResult<u32> {
    let Kind::Whole(lo, hi) = *kind(key) else {
        unreachable!("{key} is a whole number")
    };
    let x = real(key, value, "a whole number")?;
    if x.fract() != 0.0 {
        return Err(PyTypeError::new_err(format!(
            "{key} must be a whole number; this is {x}"
        )));
    }
    let allowed = Allowed::Closed(f64::from(lo), f64::from(hi));
    if !allowed.contains(x) {
        return Err(PyValueError::new_err(line(out_of_range_words(
            key, x, &allowed,
        ))));
    }
    Ok(x as u32)
}

/// A number among `key`'s allowed values.
fn number(key: &str, value: &Bound<'_, PyAny>) -> PyResult<f64> {
    let Kind::Number(allowed) = *kind(key) else {
        unreachable!("{key} is a number")
    };
    within(key, real(key, value, "a number")?, allowed)
}

/// `x` if `allowed` holds it, else the checker's words for `what`.
pub fn within(what: &str, x: f64, allowed: Allowed) -> PyResult<f64> {
    if allowed.contains(x) {
        Ok(x)
    } else {
        Err(PyValueError::new_err(line(out_of_range_words(
            what, x, &allowed,
        ))))
    }
}

/// One of `key`'s words.
fn word(key: &str, value: &Bound<'_, PyAny>) -> PyResult<&'static str> {
    let Kind::Word(options) = *kind(key) else {
        unreachable!("{key} is a word")
    };
    let text = match value.is_instance_of::<PyString>() {
        true => value.extract::<String>().ok(),
        false => None,
    };
    let Some(text) = text else {
        let (message, hint) = unknown_word_words(key, "", options, &None);
        return Err(PyTypeError::new_err(format!(
            "{message}, not {}; {hint}",
            type_name(value)
        )));
    };
    options
        .iter()
        .find(|o| **o == text)
        .copied()
        .ok_or_else(|| PyValueError::new_err(line(unknown_word_words(key, &text, options, &None))))
}

/// `depth_cue`: True or False.
fn switch(value: &Bound<'_, PyAny>) -> PyResult<bool> {
    value.cast::<PyBool>().map(|b| b.is_true()).map_err(|_| {
        PyTypeError::new_err(format!(
            "depth_cue must be True or False, not {}",
            type_name(value)
        ))
    })
}

/// `orbit = (yaw, pitch)` in degrees, as radians.
fn orbit(value: &Bound<'_, PyAny>) -> PyResult<(f64, f64)> {
    let pair: Vec<Bound<'_, PyAny>> = value
        .try_iter()
        .and_then(|items| items.collect::<PyResult<_>>())
        .map_err(|_| orbit_shape(value))?;
    let [yaw, pitch] = pair.as_slice() else {
        return Err(orbit_shape(value));
    };
    let yaw = real("the orbit's yaw", yaw, "a number")?.to_radians();
    let pitch = real("the orbit's pitch", pitch, "a number")?.to_radians();
    Ok((
        within("the orbit's yaw", yaw, YAW)?,
        within("the orbit's pitch", pitch, PITCH)?,
    ))
}

fn orbit_shape(value: &Bound<'_, PyAny>) -> PyErr {
    PyTypeError::new_err(format!(
        "orbit must be a pair (yaw, pitch) in degrees, such as (30, 20), not {}",
        type_name(value)
    ))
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
