//! The volume view's costs, side by side in one run for every example: a
//! 128^3 retina cast on the CPU and on the GPU backend, against the
//! slice view of the same scene at 512 x 512, and the composite of the
//! retina at 800 x 600, which is all that an orbit or opacity change costs
//! (the viewer's drag). Run with `cargo bench --bench volume`; the table
//! goes into docs/performance.md. Without `--bench` (`cargo test
//! --all-targets`) it is a smoke test on a 16^3 retina. Names after `--`
//! keep only the examples whose file name contains one of them.

use std::time::{Duration, Instant};

#[allow(dead_code)] // this bench takes what it needs of the shared helpers
mod common;

use imp4::check::check_file;
use imp4::ir::{Scene, ViewMode};
use imp4::render::volume::{composite, Retina, Showing};
use imp4::render::{Backend, Engine, Overrides, TreeScope};

fn timed<T>(work: impl FnOnce() -> T) -> (Duration, T) {
    let start = Instant::now();
    let value = work();
    (start.elapsed(), value)
}

/// The retina of side `side` on `backend`, and the time its cast took
/// (trees built before); None when the GPU backend does not start.
fn cast(scene: &Scene, side: u32, backend: Backend) -> Option<(Duration, Retina)> {
    let overrides = Overrides {
        view: Some(ViewMode::Volume),
        retina: Some(side),
        ..Overrides::default()
    };
    let mut engine = Engine::new(scene, scene.default_params(), overrides, backend).ok()?;
    let camera = engine.look().camera;
    let (time, retina) = timed(|| engine.retina(&camera, &|_| ()).cloned());
    Some((time, retina.ok()?))
}

/// The slice view at `side` x `side` on the CPU, trees of the view built first.
fn slice(scene: &Scene, side: u32) -> Duration {
    let overrides = Overrides {
        width: Some(side),
        height: Some(side),
        trees: TreeScope::View,
        ..Overrides::default()
    };
    let mut engine = Engine::new(scene, scene.default_params(), overrides, Backend::Cpu).unwrap();
    let camera = engine.look().camera;
    timed(|| engine.render(&camera, side, side, &|_| ()).unwrap()).0
}

fn main() {
    let (side, image) = if common::measuring() {
        (128, 512)
    } else {
        (16, 32)
    };
    println!(
        "retina {side}^3 ({} rays), slice {image}x{image} ({} rays), CPU on {} threads",
        side * side * side,
        image * image,
        rayon::current_num_threads()
    );
    println!("| scene | CPU slice | CPU retina | CPU retina / slice, per ray | GPU retina | CPU / GPU | voxels agreeing | composite 800x600 | retina cast / composite |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for path in common::examples() {
        let scene = check_file(&path).unwrap().scene.unwrap();
        let slice_time = slice(&scene, image);
        let (cpu_time, cpu) = cast(&scene, side, Backend::Cpu).unwrap();
        let gpu = cast(&scene, side, Backend::Gpu);
        let look = scene.default_look();
        let showing = Showing {
            volume: look.volume,
            background: look.background,
            depth_cue: false,
        };
        let (composite_time, _) = timed(|| composite(&cpu, &showing, 800, 600));
        let per_ray = |time: Duration, rays: u32| time.as_secs_f64() / f64::from(rays);
        let (gpu_cell, ratio_cell, agree_cell) = match &gpu {
            Some((gpu_time, gpu)) => {
                let agree = (gpu.depths().iter().zip(cpu.depths()))
                    .filter(|(g, c)| {
                        g.is_finite() == c.is_finite()
                            && (!c.is_finite() || (*g - *c).abs() <= 1e-3 * c.abs().max(1.0))
                    })
                    .count();
                (
                    format!("{:.2} s", gpu_time.as_secs_f64()),
                    format!("{:.2}x", cpu_time.as_secs_f64() / gpu_time.as_secs_f64()),
                    format!("{:.2}%", 100.0 * agree as f64 / cpu.depths().len() as f64),
                )
            }
            None => ("-".into(), "-".into(), "-".into()),
        };
        println!(
            "| {} | {:.3} s | {:.2} s | {:.2}x | {gpu_cell} | {ratio_cell} | {agree_cell} | {:.3} s | {:.1}x |",
            path.file_stem().unwrap().to_string_lossy(),
            slice_time.as_secs_f64(),
            cpu_time.as_secs_f64(),
            per_ray(cpu_time, side * side * side) / per_ray(slice_time, image * image),
            composite_time.as_secs_f64(),
            cpu_time.as_secs_f64() / composite_time.as_secs_f64(),
        );
    }
}
