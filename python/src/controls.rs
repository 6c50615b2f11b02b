//! The viewer's drag, wheel and hyperplane controls for the notebook
//! widget (python/imp4/widget.py): the viewer's own [`ViewState`] and
//! bindings ([`drag_kind`]), so that a drag in a notebook turns the
//! camera as it does in `imp4 view` (docs/language.md section 17).
//!
//! In: mouse motion in points with its buttons and modifiers, wheel
//! notches, PageUp/PageDown steps. Out: the camera (a dict, as
//! `scene.camera` takes it) and the volume view's orbit (degrees).
//! What holds: the turn is relative to the scene's camera at the params
//! set now, as the viewer's is to the look's.

use std::sync::Mutex;

use egui::Modifiers;
use imp4::ir::ViewMode;
use imp4::view::controls::{drag_kind, Buttons};
use imp4::view::session::preview_size;
use imp4::view::state::{Input, ViewState};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::camera;
use crate::scene::Scene;

/// The viewer's camera controls over a scene (for imp4.widget).
#[pyclass(module = "imp4", frozen)]
pub struct Controls {
    scene: Py<Scene>,
    state: Mutex<ViewState>,
}

impl Controls {
    /// The state, its home the scene's look at the params set now.
    fn state(&self, scene: &Scene) -> PyResult<std::sync::MutexGuard<'_, ViewState>> {
        let look = scene
            .scene
            .look(&scene.current_params())
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        let mut state = self.state.lock().unwrap_or_else(|p| p.into_inner());
        state.set_home(&look);
        Ok(state)
    }
}

#[pymethods]
impl Controls {
    /// Controls at the scene's own camera.
    #[new]
    fn new(scene: Bound<'_, Scene>) -> Controls {
        let state = ViewState::new(&scene.get().scene);
        Controls {
            scene: scene.unbind(),
            state: Mutex::new(state),
        }
    }

    /// A drag of (dx, dy) points, dy downwards, with `button` ("primary",
    /// "secondary" or "middle") and modifiers, in `view` ("slice" or
    /// "volume"), as the viewer binds it.
    #[pyo3(signature = (dx, dy, *, button = "primary", shift = false, ctrl = false, view = "slice"))]
    #[allow(clippy::too_many_arguments)]
    fn drag(
        &self,
        dx: f64,
        dy: f64,
        button: &str,
        shift: bool,
        ctrl: bool,
        view: &str,
    ) -> PyResult<()> {
        let buttons = Buttons {
            primary: button == "primary",
            secondary: button == "secondary",
            middle: button == "middle",
        };
        let modifiers = Modifiers {
            shift,
            ctrl,
            ..Modifiers::NONE
        };
        let view = match view {
            "volume" => ViewMode::Volume,
            _ => ViewMode::Slice,
        };
        if !(dx.is_finite() && dy.is_finite()) {
            return Err(PyValueError::new_err("a drag's dx and dy must be finite"));
        }
        if let Some(kind) = drag_kind(buttons, modifiers, view) {
            self.state(self.scene.get())?
                .apply(Input::Drag { kind, dx, dy });
        }
        Ok(())
    }

    /// Wheel notches, positive towards the object (zooms in).
    fn wheel(&self, notches: f64) -> PyResult<()> {
        self.state(self.scene.get())?
            .apply(Input::Wheel { notches });
        Ok(())
    }

    /// PageUp (+1) or PageDown (-1) steps of the hyperplane along over'.
    fn hyperplane(&self, steps: f64) -> PyResult<()> {
        self.state(self.scene.get())?
            .apply(Input::Hyperplane { steps });
        Ok(())
    }

    /// Back to the scene's camera and orbit.
    fn reset(&self) -> PyResult<()> {
        self.state(self.scene.get())?.apply(Input::Reset);
        Ok(())
    }

    /// The camera the controls have turned, as `scene.camera` takes it.
    #[getter]
    fn camera<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let camera = self.state(self.scene.get())?.camera();
        camera::to_dict(py, &camera)
    }

    /// The size of a preview of a width x height frame, for a measured
    /// cost of `seconds_per_pixel`: the viewer's ([`preview_size`]), a
    /// whole fraction of each side that brings a frame within its budget.
    #[staticmethod]
    fn preview_size(width: u32, height: u32, seconds_per_pixel: f64) -> (u32, u32) {
        let [w, h] = preview_size([width, height], seconds_per_pixel);
        (w, h)
    }

    /// The volume view's orbit (yaw, pitch) in degrees, as `render` takes it.
    #[getter]
    fn orbit(&self) -> PyResult<(f64, f64)> {
        let (yaw, pitch) = self.state(self.scene.get())?.orbit();
        Ok((yaw.to_degrees(), pitch.to_degrees()))
    }
}
