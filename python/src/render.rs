//! A still: one picture from the scene's engine, and what `imp4c -v`
//! reports of it as `picture.stats`.
//!
//! In: a scene and a [`Job`]. Out: a [`Picture`] whose stats are a dict:
//! `backend` (the engine's [`Active`](imp4::render::engine::Active), as
//! the viewer's panel names it), `render_seconds`, `tree_seconds`,
//! `trees` (per surface: name, depth, cells visited, kept per level,
//! seconds), `cpu` (rays, F evaluations, interval evaluations, hits; None
//! on the GPU), `gpu` (adapter, pipeline and render seconds; None on the
//! CPU) and `notes` (the engine's notes, such as a fall back to the CPU,
//! each also a Python warning).

use imp4::render::Engine;
use pyo3::exceptions::PyRuntimeWarning;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::picture::Picture;
use crate::scene::{engine_error, Job, Scene};

/// Renders `job` with the scene's engine.
pub fn still(py: Python<'_>, scene: &Scene, job: Job) -> PyResult<Picture> {
    let (picture, stats) = scene.with_engine(py, job, |engine, camera, cancel| {
        let (width, height) = engine.renderer().picture_size();
        let picture = engine
            .render(camera, width, height, &|_| cancel.check())
            .map_err(engine_error)?;
        Ok((picture, Stats::of(scene, engine)))
    })?;
    Ok(Picture::new(picture, stats.into_dict(py)?.unbind()))
}

/// The stats, gathered without the GIL.
struct Stats {
    backend: String,
    render_seconds: f64,
    tree_seconds: f64,
    trees: Vec<(String, u32, u64, Vec<usize>, f64)>,
    cpu: Option<[u64; 4]>,
    gpu: Option<(String, f64, f64)>,
    notes: Vec<String>,
}

impl Stats {
    fn of(scene: &Scene, engine: &mut Engine) -> Stats {
        let surfaces = scene.scene.surfaces.iter();
        let trees = surfaces
            .zip(engine.renderer().surfaces())
            .map(|(surface, prepared)| {
                let stats = &prepared.tree.stats;
                let (depth, visited) = (prepared.tree.depth, stats.visited);
                let seconds = stats.time.as_secs_f64();
                (
                    surface.name.clone(),
                    depth,
                    visited,
                    stats.kept.clone(),
                    seconds,
                )
            })
            .collect();
        Stats {
            backend: engine.active().to_string(),
            render_seconds: engine.render_time().as_secs_f64(),
            tree_seconds: engine.tree_time().as_secs_f64(),
            trees,
            cpu: engine
                .cpu_stats()
                .map(|s| [s.rays, s.evaluations, s.enclosures, s.hits]),
            gpu: engine.gpu().map(|gpu| {
                let times = gpu.times();
                let seconds = (times.pipeline.as_secs_f64(), times.render.as_secs_f64());
                (gpu.adapter(), seconds.0, seconds.1)
            }),
            notes: engine.take_notes(),
        }
    }

    /// The dict, warning once for each note.
    fn into_dict(self, py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
        let dict = PyDict::new(py);
        dict.set_item("backend", self.backend)?;
        dict.set_item("render_seconds", self.render_seconds)?;
        dict.set_item("tree_seconds", self.tree_seconds)?;
        let trees = PyDict::new(py);
        for (name, depth, visited, kept, seconds) in self.trees {
            let tree = PyDict::new(py);
            tree.set_item("depth", depth)?;
            tree.set_item("visited", visited)?;
            tree.set_item("kept", kept)?;
            tree.set_item("seconds", seconds)?;
            trees.set_item(name, tree)?;
        }
        dict.set_item("trees", trees)?;
        let cpu = match self.cpu {
            Some([rays, evaluations, enclosures, hits]) => {
                let cpu = PyDict::new(py);
                cpu.set_item("rays", rays)?;
                cpu.set_item("evaluations", evaluations)?;
                cpu.set_item("enclosures", enclosures)?;
                cpu.set_item("hits", hits)?;
                Some(cpu)
            }
            None => None,
        };
        dict.set_item("cpu", cpu)?;
        let gpu = match self.gpu {
            Some((adapter, pipeline, render)) => {
                let gpu = PyDict::new(py);
                gpu.set_item("adapter", adapter)?;
                gpu.set_item("pipeline_seconds", pipeline)?;
                gpu.set_item("render_seconds", render)?;
                Some(gpu)
            }
            None => None,
        };
        dict.set_item("gpu", gpu)?;
        for note in &self.notes {
            let text = std::ffi::CString::new(note.as_str()).unwrap_or_default();
            PyErr::warn(py, py.get_type::<PyRuntimeWarning>().as_any(), &text, 1)?;
        }
        dict.set_item("notes", self.notes)?;
        Ok(dict)
    }
}
