//! README's picture of an exported slice: imp4's render of a scene beside
//! the same render with the mesh that `imp4c --mesh` writes drawn over it
//! as a wireframe (its visible edges, depth-tested against the render).
//!
//! Usage: `cargo run --example mesh_wireframe -- SCENE OUT.png [DEPTH]`;
//! README.md's is `examples/tiger.imp4 docs/mesh_tiger.png 5`.

use std::path::Path;

use glam::{DVec3, Vec3};
use imp4::check::check_file;
use imp4::ir::Projection;
use imp4::mesh::{slice_mesh, MeshOptions};
use imp4::render::image::{write_atomic, write_png};
use imp4::render::{Frame, Overrides, Picture, Renderer};

const WIDTH: u32 = 480;
const HEIGHT: u32 = 360;
/// How far behind the render's surface an edge may be and still show.
const DEPTH_SLACK: f32 = 0.03;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [scene, out, rest @ ..] = args.as_slice() else {
        eprintln!("usage: mesh_wireframe SCENE OUT.png [DEPTH]");
        std::process::exit(2);
    };
    let depth = rest.first().map_or(5, |d| d.parse().expect("a depth"));
    let scene = check_file(Path::new(scene))
        .expect("a readable scene")
        .scene
        .expect("a scene without errors");
    let params = scene.default_params();
    let look = scene.look(&params).expect("the default look");
    let Projection::Perspective { fov } = look.camera.projection else {
        panic!("a perspective camera");
    };
    let overrides = Overrides {
        width: Some(WIDTH),
        height: Some(HEIGHT),
        ..Overrides::default()
    };
    let renderer = Renderer::new(&scene, params.clone(), overrides).expect("a renderer");
    let (picture, _) = renderer.render_cpu(&|| {});
    let options = MeshOptions {
        depth,
        certified: false,
    };
    let mesh = slice_mesh(&scene, &params, &look, options).expect("a mesh");

    // The slice's coordinates put the eye at (0, 0, d) looking along -z.
    let frame = Frame::new(&look.camera);
    let eye = DVec3::new(
        0.0,
        0.0,
        (look.camera.from - look.camera.to).dot(frame.back),
    );
    let a = (fov / 2.0).tan();
    let (w, h) = (f64::from(WIDTH), f64::from(HEIGHT));
    let project = |p: DVec3| {
        let (s, t) = (p.x / (eye.z - p.z), p.y / (eye.z - p.z));
        let i = (s / (a * w / h) + 1.0) * w / 2.0 - 0.5;
        let j = (1.0 - t / a) * h / 2.0 - 0.5;
        (i, j, (p - eye).length() as f32)
    };
    let mut wired = picture.clone();
    let line = Vec3::new(0.02, 0.02, 0.02);
    for surface in &mesh.surfaces {
        let g = &surface.geometry;
        for t in &g.triangles {
            for k in 0..3 {
                let (p, q) = (
                    g.positions[t[k] as usize],
                    g.positions[t[(k + 1) % 3] as usize],
                );
                let steps = 2
                    * (project(p).0 - project(q).0)
                        .abs()
                        .max((project(p).1 - project(q).1).abs())
                        .ceil() as usize
                    + 1;
                for n in 0..=steps {
                    let (i, j, distance) = project(p.lerp(q, n as f64 / steps as f64));
                    let (i, j) = (i.round(), j.round());
                    if i < 0.0 || j < 0.0 || i >= w || j >= h {
                        continue;
                    }
                    let index = wired.index(i as u32, j as u32);
                    if distance <= picture.depth[index] + DEPTH_SLACK {
                        wired.color[index] = line;
                    }
                }
            }
        }
    }
    let mut both = Picture::new(2 * WIDTH, HEIGHT, look.background);
    for j in 0..HEIGHT {
        for i in 0..WIDTH {
            let from = picture.index(i, j);
            both.color[both.index(i, j)] = picture.color[from];
            both.color[both.index(WIDTH + i, j)] = wired.color[from];
        }
    }
    write_atomic(Path::new(out), |file| write_png(file, &both)).expect("the PNG written");
    println!("{out}: {} triangles at depth {depth}", mesh.triangles());
}
