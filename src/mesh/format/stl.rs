//! Binary STL through `stl_io`: every surface's triangles, each with its
//! facet normal (the triangle's, normalised), vertices counter-clockwise
//! seen from outside, as 3D printers expect.

use std::io::{self, Write};

use stl_io::{Normal, Triangle, Vertex};

use super::f32s;
use crate::mesh::SliceMesh;

pub fn write(out: &mut impl Write, mesh: &SliceMesh) -> io::Result<()> {
    let triangles = mesh.surfaces.iter().flat_map(|surface| {
        let geometry = &surface.geometry;
        geometry.triangles.iter().map(move |t| {
            let [a, b, c] = t.map(|i| geometry.positions[i as usize]);
            Triangle {
                normal: Normal::new(f32s((b - a).cross(c - a).normalize_or_zero())),
                vertices: [a, b, c].map(|p| Vertex::new(f32s(p))),
            }
        })
    });
    stl_io::write_stl(out, Counted::new(triangles, mesh.triangles()))
}

/// An iterator whose length is known, as `write_stl` needs for the header.
struct Counted<I> {
    inner: I,
    left: usize,
}

impl<I> Counted<I> {
    fn new(inner: I, len: usize) -> Counted<I> {
        Counted { inner, left: len }
    }
}

impl<I: Iterator> Iterator for Counted<I> {
    type Item = I::Item;

    fn next(&mut self) -> Option<I::Item> {
        let item = self.inner.next()?;
        self.left -= 1;
        Some(item)
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        (self.left, Some(self.left))
    }
}

impl<I: Iterator> ExactSizeIterator for Counted<I> {}
