//! Frame times of every example at 512 x 512 ([`common::image_side`]) on the GPU backend beside the
//! CPU reference renderer (rayon over every core), in one run, with the
//! GPU's pipeline creation and first frame (which uploads the trees)
//! reported apart from a steady frame (the frame buffer only). Beside the
//! GPU's default frame (the tile pass, then rays over its live
//! t-segments) it times the walk down the 16-trees that the tiles
//! replace, and certified roots with the tiles. Run with
//! `cargo bench --bench gpu`; the table goes into docs/performance.md.

use std::time::{Duration, Instant};

#[allow(dead_code)] // this bench takes what it needs of the shared helpers
mod common;

use imp4::check::check_file;
use imp4::ir::Roots;
use imp4::render::gpu::{Gpu, GpuRenderer};
use imp4::render::image::pixels_within;
use imp4::render::{Overrides, Renderer};

/// Steady GPU frames and CPU frames timed per scene; the best is reported.
const FRAMES: usize = 3;

fn best_of(frames: usize, mut frame: impl FnMut()) -> Duration {
    (0..frames)
        .map(|_| {
            let start = Instant::now();
            frame();
            start.elapsed()
        })
        .min()
        .expect("at least one frame")
}

fn main() {
    let side = common::image_side();
    let paths = common::examples();
    let mut gpu = match Gpu::new() {
        Ok(gpu) => gpu,
        Err(error) => {
            eprintln!("no GPU benchmark: {error}");
            return;
        }
    };
    println!(
        "adapter: {}; CPU renderer on {} threads",
        gpu.adapter(),
        rayon::current_num_threads()
    );
    println!("| scene | depth | tree build | CPU frame | GPU pipeline | GPU first frame | GPU frame | CPU / GPU | GPU walk frame | walk / tiles | GPU certified frame | certified / sampled | pixels within 2/255 |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for path in paths {
        let scene = check_file(&path).unwrap().scene.unwrap();
        let overrides = Overrides {
            width: Some(side),
            height: Some(side),
            tree_depth: Some(common::tree_depth(scene.render.tree_depth)),
            ..Overrides::default()
        };
        let start = Instant::now();
        let renderer = Renderer::new(&scene, scene.default_params(), overrides).unwrap();
        let build = start.elapsed();
        let mut cpu_picture = None;
        let cpu = best_of(FRAMES, || cpu_picture = Some(renderer.render_cpu(&|| ()).0));

        let mut backend = GpuRenderer::new(gpu, &scene).unwrap();
        let pipeline = backend.times().pipeline;
        let start = Instant::now();
        let mut gpu_picture = backend.render(&renderer, &|| ()).unwrap();
        let first = start.elapsed();
        let steady = best_of(FRAMES, || {
            gpu_picture = backend.render(&renderer, &|| ()).unwrap()
        });
        backend.set_screen_tiles(false);
        let walk = best_of(FRAMES, || {
            backend.render(&renderer, &|| ()).unwrap();
        });
        backend.set_screen_tiles(true);
        let certified_overrides = Overrides {
            roots: Some(Roots::Certified),
            ..overrides
        };
        let certified_renderer =
            Renderer::new(&scene, scene.default_params(), certified_overrides).unwrap();
        // The first certified frame makes its pipeline.
        backend.render(&certified_renderer, &|| ()).unwrap();
        let certified = best_of(FRAMES, || {
            backend.render(&certified_renderer, &|| ()).unwrap();
        });

        let close = pixels_within(&gpu_picture, &cpu_picture.unwrap(), 2);
        println!(
            "| {} | {} | {:.2} s | {:.3} s | {:.3} s | {:.3} s | {:.3} s | {:.2}x | {:.3} s | {:.2}x | {:.3} s | {:.2}x | {:.2}% |",
            path.file_stem().unwrap().to_string_lossy(),
            renderer.prepared().settings.tree_depth,
            build.as_secs_f64(),
            cpu.as_secs_f64(),
            pipeline.as_secs_f64(),
            first.as_secs_f64(),
            steady.as_secs_f64(),
            cpu.as_secs_f64() / steady.as_secs_f64(),
            walk.as_secs_f64(),
            walk.as_secs_f64() / steady.as_secs_f64(),
            certified.as_secs_f64(),
            certified.as_secs_f64() / steady.as_secs_f64(),
            100.0 * close as f64 / gpu_picture.color.len() as f64,
        );
        gpu = backend.into_gpu();
    }
}
