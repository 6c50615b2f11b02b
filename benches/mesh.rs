//! The tiger's slice (`examples/tiger.imp4`, both surfaces, the scene's
//! camera) meshed at octree depths 6, 8 and 10 (`--mesh-depth`): the time
//! (the median of three runs, interleaved by depth), the cells kept, the
//! triangles and vertices, and the sizes of the binary STL and GLB files,
//! with each depth's time relative to depth 6's, measured in the same
//! run. Run with `cargo bench --bench mesh`; the table goes into
//! docs/performance.md. Under `cargo test --all-targets` it runs once at
//! depths 3 and 4 as a smoke test.

use std::time::{Duration, Instant};

#[allow(dead_code)] // this bench takes what it needs of the shared helpers
mod common;

use imp4::check::check_file;
use imp4::mesh::format::{self, Format};
use imp4::mesh::{slice_mesh, MeshOptions, SliceMesh};

fn main() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/tiger.imp4");
    let scene = check_file(std::path::Path::new(path))
        .unwrap()
        .scene
        .unwrap();
    let params = scene.default_params();
    let look = scene.look(&params).unwrap();
    let (depths, runs): (&[u32], usize) = match common::measuring() {
        true => (&[6, 8, 10], 3),
        false => (&[3, 4], 1),
    };
    let mesh = |depth| {
        let options = MeshOptions {
            depth,
            certified: false,
        };
        let start = Instant::now();
        let mesh = slice_mesh(&scene, &params, &look, options).unwrap();
        (start.elapsed(), mesh)
    };
    let mut times: Vec<Vec<Duration>> = vec![Vec::new(); depths.len()];
    let mut meshes: Vec<Option<SliceMesh>> = vec![None; depths.len()];
    for _ in 0..runs {
        for (i, &depth) in depths.iter().enumerate() {
            let (time, made) = mesh(depth);
            times[i].push(time);
            meshes[i] = Some(made);
        }
    }
    let folder = tempfile::tempdir().unwrap();
    println!(
        "| depth | cells | triangles | vertices | time | vs depth {} | STL | GLB |",
        depths[0]
    );
    println!("|---|---|---|---|---|---|---|---|");
    let first = common::median(times[0].clone());
    for ((&depth, times), made) in depths.iter().zip(times).zip(meshes) {
        let made = made.expect("meshed");
        let size = |format, name: &str| {
            let file = folder.path().join(name);
            format::write(&file, format, &made).unwrap();
            std::fs::metadata(&file).unwrap().len() as f64 / 1e6
        };
        let time = common::median(times);
        let cells: usize = made.surfaces.iter().map(|s| s.stats.cells).sum();
        println!(
            "| {depth} | {cells} | {} | {} | {:.3} s | {:.1}x | {:.1} MB | {:.1} MB |",
            made.triangles(),
            made.vertices(),
            time.as_secs_f64(),
            time.as_secs_f64() / first.as_secs_f64(),
            size(Format::Stl, "tiger.stl"),
            size(Format::Glb, "tiger.glb"),
        );
    }
}
