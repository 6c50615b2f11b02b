//! Wavefront OBJ and its material library: one object per surface, named
//! after it, with `v`, `vn` and `f a//a b//b c//c` lines (1-based, shared
//! across objects), and a `.mtl` beside it whose `Kd` is the surface's
//! diffuse colour, linear, as Blender reads it.

use std::io::{self, Write};
use std::path::{Path, PathBuf};

use super::f32s;
use crate::mesh::SliceMesh;

/// `OUT.obj`'s material library, `OUT.mtl`.
pub fn library_path(path: &Path) -> PathBuf {
    path.with_extension("mtl")
}

pub fn write(out: &mut impl Write, mesh: &SliceMesh, library: &Path) -> io::Result<()> {
    writeln!(out, "# the slice of an imp4 scene: x right, y up', z back")?;
    let name = library.file_name().unwrap_or_default().to_string_lossy();
    writeln!(out, "mtllib {name}")?;
    let mut first = 1usize;
    for surface in &mesh.surfaces {
        let geometry = &surface.geometry;
        writeln!(out, "o {}", surface.name)?;
        writeln!(out, "usemtl {}", surface.name)?;
        for p in &geometry.positions {
            let [x, y, z] = f32s(*p);
            writeln!(out, "v {x} {y} {z}")?;
        }
        for n in &geometry.normals {
            let [x, y, z] = f32s(*n);
            writeln!(out, "vn {x} {y} {z}")?;
        }
        for t in &geometry.triangles {
            let [a, b, c] = t.map(|i| first + i as usize);
            writeln!(out, "f {a}//{a} {b}//{b} {c}//{c}")?;
        }
        first += geometry.positions.len();
    }
    out.flush()
}

pub fn write_library(out: &mut impl Write, mesh: &SliceMesh) -> io::Result<()> {
    writeln!(out, "# imp4 materials: linear RGB")?;
    for surface in &mesh.surfaces {
        let m = &surface.material;
        writeln!(out, "newmtl {}", surface.name)?;
        let rgb = |c: glam::DVec3, k: f64| {
            let [r, g, b] = f32s(c * k);
            format!("{r} {g} {b}")
        };
        writeln!(out, "Ka {}", rgb(m.ambient, m.ka))?;
        writeln!(out, "Kd {}", rgb(m.diffuse, 1.0))?;
        writeln!(out, "Ks {}", rgb(m.specular, m.ks))?;
        writeln!(out, "Ns {}", m.shininess as f32)?;
        writeln!(out, "illum 2")?;
    }
    out.flush()
}
