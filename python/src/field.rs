//! `scene.eval` and `scene.enclose`: F and its gradient at many points,
//! and F's interval enclosure over a box, as `imp4 eval --point` and
//! `--box` compute them (the same tapes and evaluators).
//!
//! In: an (M, 4) array of real numbers, or a box's corners lo and hi.
//! Out: F as (M,) and its gradient as (M, 4) float64 arrays, or the
//! enclosure's ends. A wrong shape is a `ValueError`, a dtype that is not
//! a real number (complex, text, objects, bool) a `TypeError`, and a box
//! whose low corner is above its high one on a side a `ValueError`.

use imp4::eval::{gradient_tape, PointEvaluator};
use imp4::ir::Surface;
use numpy::ndarray::{Array1, Array2};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;

use crate::camera::vector;

/// The points as an (M, 4) float64 array, checked.
fn points_array<'py>(points: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let numpy = points.py().import("numpy")?;
    let array = numpy.call_method1("asarray", (points,))?;
    let kind: String = array.getattr("dtype")?.getattr("kind")?.extract()?;
    if !matches!(kind.as_str(), "i" | "u" | "f") {
        let dtype = array.getattr("dtype")?.str()?;
        return Err(PyTypeError::new_err(format!(
            "points must be an array of real numbers (integers or floats), not of dtype {dtype}"
        )));
    }
    let shape: Vec<usize> = array.getattr("shape")?.extract()?;
    if shape.len() != 2 || shape[1] != 4 {
        return Err(PyValueError::new_err(format!(
            "points must have shape (M, 4), one point (x, y, z, w) a row, not {shape:?}"
        )));
    }
    let floats = array.call_method1("astype", (numpy.getattr("float64")?,))?;
    Ok(floats.cast_into::<PyArray2<f64>>()?)
}

/// F at M points, (M,), and its gradient there, (M, 4).
pub type Evaluated<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>);

/// F and its gradient at each of `points`; see the module doc.
pub fn eval<'py>(
    py: Python<'py>,
    surface: &Surface,
    points: &Bound<'py, PyAny>,
    params: &[f64],
) -> PyResult<Evaluated<'py>> {
    let array = points_array(points)?;
    let readonly = array.readonly();
    let view = readonly.as_array();
    if view.iter().any(|x| !x.is_finite()) {
        return Err(PyValueError::new_err(
            "points must be finite: one of them has a NaN or an infinity",
        ));
    }
    let m = array.shape()[0];
    let (values, gradients) = py.detach(|| {
        let mut evaluator = PointEvaluator::new(gradient_tape(&surface.field));
        let mut values = Vec::with_capacity(m);
        let mut gradients = Vec::with_capacity(4 * m);
        for row in view.rows() {
            let out = evaluator.eval([row[0], row[1], row[2], row[3]], params);
            values.push(out[0]);
            gradients.extend_from_slice(&out[1..5]);
        }
        (values, gradients)
    });
    let gradients = Array2::from_shape_vec((m, 4), gradients).expect("4 components a point");
    Ok((
        Array1::from_vec(values).into_pyarray(py),
        gradients.into_pyarray(py),
    ))
}

/// F's enclosure over the box [lo, hi]; see the module doc.
pub fn enclose(
    surface: &Surface,
    lo: &Bound<'_, PyAny>,
    hi: &Bound<'_, PyAny>,
    params: &[f64],
) -> PyResult<(f64, f64)> {
    let (lo, hi) = (vector("lo", lo)?, vector("hi", hi)?);
    let enclosure = imp4::cli::enclose(surface, lo.to_array(), hi.to_array(), params)
        .map_err(|e| PyValueError::new_err(format!("the box's {e}")))?;
    Ok((enclosure.lo, enclosure.hi))
}
