//! What a render gives Python: a [`Picture`] (a still or an animation's
//! frame) and a [`Volume`] (a retina's voxels), as numpy arrays.
//!
//! In: the engine's [`imp4::render::Picture`] or [`Retina`]. Out: arrays,
//! files and a notebook's PNG. What holds: `rgb` is the PNG's pixels
//! ([`srgb8`], what imp4c's PNG holds), the RGBA volume the RGBA NRRD's
//! voxels ([`rgba8_voxel`]), and every file goes through the one writer,
//! [`write_atomic`], with imp4c's formats ([`ImageFormat`], [`DepthFormat`]).

use std::path::PathBuf;

use imp4::render::formats::{DepthFormat, ImageFormat};
use imp4::render::image::{png_bytes, srgb8};
use imp4::render::nrrd::rgba8_voxel;
use imp4::render::output::write_atomic;
use imp4::render::volume::Retina;
use numpy::ndarray::{Array2, Array3, Array4};
use numpy::{IntoPyArray, PyArray2, PyArray3, PyArray4};
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyTuple};

/// A rendered picture: `rgb` (the sRGB pixels imp4c writes), `linear`,
/// `depth` and `hit` arrays, row 0 at the top; `stats`; `save(path)`.
/// A notebook shows it as its PNG.
#[pyclass(module = "imp4", frozen)]
pub struct Picture {
    pub(crate) picture: imp4::render::Picture,
    stats: Py<PyDict>,
}

impl Picture {
    pub fn new(picture: imp4::render::Picture, stats: Py<PyDict>) -> Picture {
        Picture { picture, stats }
    }

    fn shape(&self) -> (usize, usize) {
        (self.picture.height as usize, self.picture.width as usize)
    }
}

#[pymethods]
impl Picture {
    /// The width in pixels.
    #[getter]
    fn width(&self) -> u32 {
        self.picture.width
    }

    /// The height in pixels.
    #[getter]
    fn height(&self) -> u32 {
        self.picture.height
    }

    /// The 8-bit sRGB pixels, uint8 of shape (height, width, 3): the
    /// pixels of the PNG imp4c writes. A new array each time.
    #[getter]
    fn rgb<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<u8>> {
        let (h, w) = self.shape();
        let bytes = py.detach(|| srgb8(&self.picture));
        Array3::from_shape_vec((h, w, 3), bytes)
            .expect("three bytes a pixel")
            .into_pyarray(py)
    }

    /// The linear colours before sRGB encoding and clamping, float32 of
    /// shape (height, width, 3). A new array each time.
    #[getter]
    fn linear<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<f32>> {
        let (h, w) = self.shape();
        let floats: Vec<f32> = self
            .picture
            .color
            .iter()
            .flat_map(|c| c.to_array())
            .collect();
        Array3::from_shape_vec((h, w, 3), floats)
            .expect("three floats a pixel")
            .into_pyarray(py)
    }

    /// The depth along each pixel's unit ray, float32 of shape (height,
    /// width), inf where the ray hits nothing (what `--depth` writes in
    /// the slice view; in the volume view, the 4D depth of the first voxel
    /// a pixel shows). A new array each time.
    #[getter]
    fn depth<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f32>> {
        let (h, w) = self.shape();
        Array2::from_shape_vec((h, w), self.picture.depth.clone())
            .expect("a depth a pixel")
            .into_pyarray(py)
    }

    /// Whether each pixel's ray hit the shape: bool of shape (height,
    /// width), the pixels of finite depth.
    #[getter]
    fn hit<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<bool>> {
        let (h, w) = self.shape();
        let hits = self.picture.depth.iter().map(|t| t.is_finite()).collect();
        Array2::from_shape_vec((h, w), hits)
            .expect("a flag a pixel")
            .into_pyarray(py)
    }

    /// What `imp4c -v` reports of the render: the backend, the times in
    /// seconds, each surface's 16-tree and, on the CPU, the counts.
    #[getter]
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.stats.bind(py).copy()
    }

    /// Writes the picture as imp4c's `-o` and `--depth` do: `.png` (8-bit
    /// sRGB), `.exr` (linear RGB with the depth as Z) or `.pfm` (the
    /// depths, +inf for a miss), atomically: the file appears whole or not
    /// at all.
    fn save(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        let picture = &self.picture;
        let written = match (
            ImageFormat::of("save", &path),
            DepthFormat::of("save", &path),
        ) {
            (Ok(format), _) => {
                py.detach(|| write_atomic(&path, |out| format.write(out, picture, &[])))
            }
            (_, Ok(format)) => py.detach(|| write_atomic(&path, |out| format.write(out, picture))),
            (Err(_), Err(_)) => {
                return Err(PyValueError::new_err(format!(
                    "cannot write {}: a picture is saved as .png, .exr or .pfm",
                    path.display()
                )))
            }
        };
        written.map_err(|e| PyOSError::new_err(format!("cannot write {}: {e}", path.display())))
    }

    /// The PNG's bytes, for notebooks.
    fn _repr_png_<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let bytes = py
            .detach(|| png_bytes(&self.picture))
            .map_err(|e| PyOSError::new_err(format!("cannot encode the PNG: {e}")))?;
        Ok(PyBytes::new(py, &bytes))
    }

    fn __repr__(&self) -> String {
        let hits = self.picture.depth.iter().filter(|t| t.is_finite()).count();
        format!(
            "<imp4.Picture {}x{}, {hits} pixels hit>",
            self.picture.width, self.picture.height
        )
    }
}

/// A retina's voxels: `depths`, float32 (N, N, N) indexed [k, j, i], inf
/// for a miss, and `rgba`, uint8 (N, N, N, 4), alpha 0 for a miss: the
/// two NRRD volumes of `imp4c --volume` and `--volume-rgba`. Unpacks as
/// `depths, rgba = scene.volume(...)`.
#[pyclass(module = "imp4", frozen)]
pub struct Volume {
    depths: Py<PyArray3<f32>>,
    rgba: Py<PyArray4<u8>>,
    side: u32,
}

impl Volume {
    /// The retina's voxels as arrays; the copies are made without the GIL.
    pub fn new(py: Python<'_>, retina: &Retina) -> Volume {
        let n = retina.side() as usize;
        let (depths, rgba) = py.detach(|| {
            let rgba: Vec<u8> = (retina.colors().iter().zip(retina.depths()))
                .flat_map(|(&color, &depth)| rgba8_voxel(color, depth))
                .collect();
            (retina.depths().to_vec(), rgba)
        });
        let depths = Array3::from_shape_vec((n, n, n), depths).expect("N^3 voxels");
        let rgba = Array4::from_shape_vec((n, n, n, 4), rgba).expect("4 bytes a voxel");
        Volume {
            depths: depths.into_pyarray(py).unbind(),
            rgba: rgba.into_pyarray(py).unbind(),
            side: retina.side(),
        }
    }
}

#[pymethods]
impl Volume {
    /// Each voxel's first-hit ray depth t in R^4, float32 (N, N, N)
    /// indexed [k, j, i], inf for a miss.
    #[getter]
    fn depths<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<f32>> {
        self.depths.bind(py).clone()
    }

    /// Each voxel's colour, 8-bit sRGB and alpha (255 for a hit, 0 for a
    /// miss), uint8 (N, N, N, 4) indexed [k, j, i].
    #[getter]
    fn rgba<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray4<u8>> {
        self.rgba.bind(py).clone()
    }

    /// N, the retina's side.
    #[getter]
    fn side(&self) -> u32 {
        self.side
    }

    /// `depths`, then `rgba`.
    fn __iter__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        PyTuple::new(
            py,
            [self.depths.bind(py).as_any(), self.rgba.bind(py).as_any()],
        )?
        .as_any()
        .try_iter()
        .map(Bound::into_any)
    }

    fn __len__(&self) -> usize {
        2
    }

    fn __repr__(&self) -> String {
        let n = self.side;
        format!("<imp4.Volume {n}x{n}x{n}>")
    }
}
