//! The engine every front end renders with (`imp4::render::Engine`): the
//! CPU picture is `Renderer::render_cpu`'s bit for bit; plain trees
//! installed at once by `set_params` draw the full trees' picture; a newer
//! request cancels a stale build, whose trees are never installed; and a
//! render, a camera change or a samples change rebuilds nothing. The GPU
//! tests say SKIPPED and pass without an adapter, unless
//! `IMP4_REQUIRE_GPU=1`.

mod common;

use imp4::ir::{CameraDefect, LookError, Scene};
use imp4::render::engine::{Active, Progress};
use imp4::render::image::pixels_within;
use imp4::render::tiles::TILE;
use imp4::render::{Backend, Engine, EngineError, Overrides, Picture, Renderer};

use common::{check_relative, gpu_or_skip};

fn load(relative: &str) -> Scene {
    check_relative(relative)
        .scene
        .unwrap_or_else(|| panic!("{relative} checks"))
}

fn size(width: u32, height: u32, tree_depth: u32) -> Overrides {
    Overrides {
        width: Some(width),
        height: Some(height),
        tree_depth: Some(tree_depth),
        ..Overrides::default()
    }
}

/// The engine's picture from the scene's camera at the settings' size.
fn render(engine: &mut Engine, scene: &Scene) -> Picture {
    let settings = engine.renderer().prepared().settings;
    assert_eq!(
        engine.look(),
        &scene.look(engine.renderer().params()).unwrap()
    );
    let camera = engine.look().camera;
    engine
        .render(&camera, settings.width, settings.height, &|_: Progress| ())
        .expect("the engine renders")
}

/// Fails, without printing both pictures, unless they are the same bit for bit.
#[track_caller]
fn assert_same(what: &str, a: &Picture, b: &Picture) {
    assert_eq!((a.width, a.height), (b.width, b.height), "{what}");
    let bits = |p: &Picture, i: usize| {
        (
            p.color[i].to_array().map(f32::to_bits),
            p.depth[i].to_bits(),
        )
    };
    let differ = (0..a.color.len())
        .filter(|&i| bits(a, i) != bits(b, i))
        .count();
    assert!(differ == 0, "{what}: {differ} pixels differ");
}

/// The tiger's params with its tube radius r scaled.
fn tiger_params(scene: &Scene, scale: f64) -> Vec<f64> {
    let mut params = scene.default_params();
    params[scene.param_id("r").expect("the tiger has r").index()] *= scale;
    params
}

fn depths(engine: &Engine) -> Vec<u32> {
    engine
        .renderer()
        .surfaces()
        .iter()
        .map(|s| s.tree.depth)
        .collect()
}

#[test]
fn the_cpu_engine_draws_render_cpu_s_picture() {
    for example in [
        "examples/hypersphere.imp4",
        "examples/tiger.imp4",
        "examples/duocylinder.imp4",
    ] {
        let scene = load(example);
        let overrides = size(40, 30, scene.render.tree_depth.min(4));
        let mut engine =
            Engine::new(&scene, scene.default_params(), overrides, Backend::Cpu).unwrap();
        let renderer = Renderer::new(&scene, scene.default_params(), overrides).unwrap();
        assert_same(
            example,
            &render(&mut engine, &scene),
            &renderer.render_cpu(&|| ()).0,
        );
        assert!(engine.take_notes().is_empty());
        assert!(matches!(engine.active(), Active::Cpu { threads } if threads >= 1));
        assert!(engine.cpu_stats().is_some_and(|s| s.rays == 40 * 30));
    }
}

#[test]
fn plain_trees_after_set_params_draw_the_full_trees_picture() {
    let scene = load("examples/tiger.imp4");
    let mut engine = Engine::new(
        &scene,
        scene.default_params(),
        size(40, 30, 5),
        Backend::Cpu,
    )
    .unwrap();
    let params = tiger_params(&scene, 0.7);
    engine.set_params(params.clone()).unwrap();
    assert!(engine.trees_pending());
    // r is the tiger's; the ball's field reads no param, so its tree stays.
    assert_eq!(depths(&engine), [0, 5]);
    assert_eq!(engine.renderer().params(), params);
    let plain = render(&mut engine, &scene);
    engine.finish_trees().unwrap();
    assert!(!engine.trees_pending());
    assert_eq!(depths(&engine), [5, 5]);
    let full = render(&mut engine, &scene);
    assert_same("plain against full trees", &plain, &full);
    let fresh = Renderer::new(&scene, params, size(40, 30, 5)).unwrap();
    assert_same("a fresh renderer", &full, &fresh.render_cpu(&|| ()).0);
    let mut default = Engine::new(
        &scene,
        scene.default_params(),
        size(40, 30, 5),
        Backend::Cpu,
    )
    .unwrap();
    assert!(
        full != render(&mut default, &scene),
        "r changed the picture"
    );
}

#[test]
fn a_newer_request_cancels_the_stale_build() {
    let scene = load("examples/tiger.imp4");
    let mut engine = Engine::new(
        &scene,
        scene.default_params(),
        size(24, 18, 5),
        Backend::Cpu,
    )
    .unwrap();
    let (a, b) = (tiger_params(&scene, 0.5), tiger_params(&scene, 1.5));
    let before = engine.renderer().tree_generation();
    engine.set_params(a).unwrap();
    engine.set_params(b.clone()).unwrap();
    // Poll as the viewer does: A's build never gets installed, B's does.
    while !engine.poll_trees() {
        assert!(engine.trees_pending(), "B's trees were lost");
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    assert!(!engine.trees_pending());
    assert!(!engine.poll_trees(), "nothing more to install");
    // A's plain trees, B's plain trees, B's full trees: nothing else.
    assert_eq!(engine.renderer().tree_generation(), before + 3);
    assert_eq!(engine.renderer().params(), b);
    let expected = Renderer::new(&scene, b.clone(), size(24, 18, 5)).unwrap();
    for (installed, built) in engine.renderer().surfaces().iter().zip(expected.surfaces()) {
        assert_eq!(installed.tree.cells, built.tree.cells);
    }

    // Many requests in a row, as a dragged slider makes: only the last counts.
    for k in 0..50 {
        engine
            .set_params(tiger_params(&scene, 0.5 + 0.01 * f64::from(k)))
            .unwrap();
    }
    engine.set_params_blocking(b.clone()).unwrap();
    assert!(!engine.trees_pending() && !engine.poll_trees());
    assert_eq!(depths(&engine), [5, 5]);
    assert_same(
        "after many requests",
        &render(&mut engine, &scene),
        &expected.render_cpu(&|| ()).0,
    );
}

#[test]
fn a_render_a_camera_or_samples_change_rebuilds_nothing() {
    let scene = load("examples/hypersphere.imp4");
    let mut engine = Engine::new(
        &scene,
        scene.default_params(),
        size(32, 24, 4),
        Backend::Cpu,
    )
    .unwrap();
    let generation = engine.renderer().tree_generation();
    let tree_time = engine.tree_time();
    let first = render(&mut engine, &scene);
    assert_same(
        "the same camera twice",
        &first,
        &render(&mut engine, &scene),
    );

    let mut camera = scene.default_look().camera;
    camera.from *= 1.3;
    let moved = engine.render(&camera, 50, 20, &|_: Progress| ()).unwrap();
    assert_eq!((moved.width, moved.height), (50, 20));
    let mut expected = Renderer::new(&scene, scene.default_params(), size(32, 24, 4)).unwrap();
    expected.set_view(&camera, 50, 20);
    assert_same("camera moved", &moved, &expected.render_cpu(&|| ()).0);

    engine
        .set_overrides(Overrides {
            samples: Some(17),
            ..*engine.overrides()
        })
        .unwrap();
    let resampled = render(&mut engine, &scene);
    assert!(resampled != first, "the samples changed the picture");
    let mut overrides = size(32, 24, 4);
    overrides.samples = Some(17);
    let expected = Renderer::new(&scene, scene.default_params(), overrides).unwrap();
    assert_same(
        "samples changed",
        &resampled,
        &expected.render_cpu(&|| ()).0,
    );

    assert_eq!(engine.renderer().tree_generation(), generation);
    assert_eq!(engine.tree_time(), tree_time);
    assert!(!engine.trees_pending());
}

#[test]
fn a_tree_depth_change_rebuilds_in_the_background_and_keeps_the_picture() {
    let scene = load("examples/tiger.imp4");
    let mut engine = Engine::new(
        &scene,
        scene.default_params(),
        size(40, 30, 3),
        Backend::Cpu,
    )
    .unwrap();
    let picture = render(&mut engine, &scene);
    let generation = engine.renderer().tree_generation();
    engine
        .set_overrides(Overrides {
            tree_depth: Some(3),
            ..*engine.overrides()
        })
        .unwrap();
    assert!(!engine.trees_pending(), "the same depth rebuilds nothing");
    engine
        .set_overrides(Overrides {
            tree_depth: Some(5),
            ..*engine.overrides()
        })
        .unwrap();
    // The depth-3 trees are right for the params, so they stay meanwhile.
    assert!(engine.trees_pending());
    assert_eq!(depths(&engine), [3, 3]);
    engine.finish_trees().unwrap();
    assert_eq!(depths(&engine), [5, 5]);
    assert_same("depth 5", &render(&mut engine, &scene), &picture);
    engine
        .set_overrides(Overrides {
            tree_depth: Some(0),
            ..*engine.overrides()
        })
        .unwrap();
    assert!(!engine.trees_pending());
    assert_eq!(depths(&engine), [0, 0]);
    assert_same("depth 0", &render(&mut engine, &scene), &picture);
    assert_eq!(engine.renderer().tree_generation(), generation + 2);
}

#[test]
fn progress_counts_rows_on_the_cpu() {
    let scene = load("examples/hypersphere.imp4");
    let mut engine =
        Engine::new(&scene, scene.default_params(), size(8, 6, 2), Backend::Cpu).unwrap();
    let steps = std::sync::Mutex::new(Vec::new());
    engine
        .render(&scene.default_look().camera, 8, 6, &|step: Progress| {
            steps.lock().unwrap().push(step)
        })
        .unwrap();
    let mut steps = steps.into_inner().unwrap();
    steps.sort_by_key(|s| s.done);
    let done: Vec<u64> = steps.iter().map(|s| s.done).collect();
    assert_eq!(done, [1, 2, 3, 4, 5, 6]);
    assert!(steps.iter().all(|s| s.total == 6));
}

// ----- the GPU --------------------------------------------------------

/// The parity bar of tests/gpu.rs: 99% of pixels within 2/255.
fn assert_close(what: &str, gpu: &Picture, cpu: &Picture) {
    assert_eq!((gpu.width, gpu.height), (cpu.width, cpu.height), "{what}");
    let close = pixels_within(gpu, cpu, 2);
    assert!(
        close * 100 >= gpu.color.len() * 99,
        "{what}: only {close} of {} pixels within 2/255",
        gpu.color.len()
    );
}

/// One GPU engine follows params (plain trees, then full ones: the cells
/// are uploaded again each time), cameras and samples, without a new
/// pipeline, and matches the CPU engine throughout.
#[test]
fn the_gpu_engine_follows_params_cameras_and_samples() {
    if gpu_or_skip().is_none() {
        return;
    }
    let scene = load("examples/tiger.imp4");
    let overrides = size(48, 36, 5);
    let mut gpu = Engine::new(&scene, scene.default_params(), overrides, Backend::Gpu).unwrap();
    let mut cpu = Engine::new(&scene, scene.default_params(), overrides, Backend::Cpu).unwrap();
    assert!(
        matches!(gpu.active(), Active::Gpu { .. }),
        "{}",
        gpu.active()
    );
    assert!(gpu.active().to_string().starts_with("GPU: "));
    let pipeline = gpu.gpu().unwrap().times().pipeline;
    let first = render(&mut gpu, &scene);
    assert_close("default params", &first, &render(&mut cpu, &scene));
    assert_same("the same frame twice", &first, &render(&mut gpu, &scene));

    let params = tiger_params(&scene, 0.6);
    gpu.set_params(params.clone()).unwrap();
    cpu.set_params(params.clone()).unwrap();
    let plain = render(&mut gpu, &scene);
    assert_close("plain trees", &plain, &render(&mut cpu, &scene));
    gpu.finish_trees().unwrap();
    cpu.finish_trees().unwrap();
    let full = render(&mut gpu, &scene);
    let cpu_full = render(&mut cpu, &scene);
    assert_close("full trees", &full, &cpu_full);
    assert_close("plain against full trees", &plain, &full);
    assert!(full != first, "r changed the picture");

    let generation = gpu.renderer().tree_generation();
    let mut camera = scene.default_look().camera;
    camera.from *= 1.4;
    let moved = gpu.render(&camera, 40, 40, &|_: Progress| ()).unwrap();
    let cpu_moved = cpu.render(&camera, 40, 40, &|_: Progress| ()).unwrap();
    assert_close("camera moved", &moved, &cpu_moved);
    gpu.set_overrides(Overrides {
        samples: Some(40),
        ..*gpu.overrides()
    })
    .unwrap();
    cpu.set_overrides(Overrides {
        samples: Some(40),
        ..*cpu.overrides()
    })
    .unwrap();
    let resampled = gpu.render(&camera, 40, 40, &|_: Progress| ()).unwrap();
    assert_close(
        "samples changed",
        &resampled,
        &cpu.render(&camera, 40, 40, &|_: Progress| ()).unwrap(),
    );
    assert_eq!(gpu.renderer().tree_generation(), generation);
    assert_eq!(gpu.gpu().unwrap().times().pipeline, pipeline);
    assert!(matches!(gpu.active(), Active::Gpu { .. }));
    assert!(gpu.take_notes().is_empty());
}

/// A front end may render on a thread of its own.
#[test]
fn an_engine_can_move_to_another_thread() {
    fn send<T: Send>() {}
    send::<Engine>();
}

/// A param that only the look reads (here the tiger's turn, a rotation)
/// rebuilds no tree, in the background or blocking, and draws what a
/// fresh renderer at those params draws.
#[test]
fn params_only_the_look_reads_rebuild_no_tree() {
    let scene = load("examples/tiger_turn.imp4");
    let turn = scene.param_id("turn").unwrap().index();
    let mut engine = Engine::new(
        &scene,
        scene.default_params(),
        size(40, 30, 4),
        Backend::Cpu,
    )
    .unwrap();
    let generation = engine.renderer().tree_generation();
    let before = render(&mut engine, &scene);
    let mut params = scene.default_params();
    params[turn] = 1.0;
    engine.set_params(params.clone()).unwrap();
    assert!(!engine.trees_pending());
    assert_eq!(engine.renderer().tree_generation(), generation);
    let turned = render(&mut engine, &scene);
    assert_ne!(before, turned, "the turn changes the picture");
    let fresh = Renderer::new(&scene, params.clone(), size(40, 30, 4)).unwrap();
    assert_same("a turn", &turned, &fresh.render_cpu(&|| ()).0);
    params[turn] = 2.0;
    engine.set_params_blocking(params).unwrap();
    assert_eq!(engine.renderer().tree_generation(), generation);
}

/// Params whose look breaks a rule are refused and change nothing.
#[test]
fn params_that_break_the_look_change_nothing() {
    let checked = imp4::check::check_source(
        "spin.imp4",
        "param a = 0 in [0, 3.2];\n\
         surface s { f(p) = length(p) - 1; domain = box(-2, 2); }\n\
         camera { from = (0, 0, 0, 5); to = (0, 0, 0, 0); up = (0, cos(a), 0, sin(a)); }\n\
         light point { position = (4, 4, 4, 4); }\n",
    );
    let scene = checked.scene.expect("the scene checks at a = 0");
    let mut engine = Engine::new(&scene, vec![0.5], size(20, 20, 3), Backend::Cpu).unwrap();
    let look = engine.look().clone();
    let broken = vec![std::f64::consts::FRAC_PI_2];
    assert!(matches!(
        engine.set_params(broken.clone()),
        Err(LookError::DegenerateCamera {
            defect: CameraDefect::UpParallelToView,
            ..
        })
    ));
    assert!(matches!(
        engine.set_params_blocking(broken.clone()),
        Err(EngineError::Look(_))
    ));
    assert!(matches!(
        Engine::new(&scene, broken, size(20, 20, 3), Backend::Cpu),
        Err(EngineError::Look(_))
    ));
    assert_eq!(engine.look(), &look);
    assert_eq!(engine.renderer().params(), [0.5]);
}

/// A stop set from another thread while the rows are cast ends the render
/// with `Stopped`, before most rows; the engine then renders whole again.
/// The CPU casts bands of `TILE` rows (one tile each, at this width), each
/// reported when done, so the flag is set as the first band finishes and
/// only the bands then under way, one a worker, are finished after it.
#[test]
fn a_stop_set_during_a_render_stops_it_before_the_remaining_rows() {
    use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
    use std::sync::Arc;

    let scene = load("examples/tiger.imp4");
    let workers = rayon::current_num_threads() as u64;
    // Three bands a worker more than the workers can have under way.
    let height = TILE * (workers as u32 + 3);
    let mut engine = Engine::new(
        &scene,
        scene.default_params(),
        size(TILE, height, 3),
        Backend::Cpu,
    )
    .unwrap();
    let stop = Arc::new(AtomicBool::new(false));
    engine.set_stop(Some(Arc::clone(&stop)));
    let rows = AtomicU64::new(0);
    let camera = engine.look().camera;
    let stopped = engine.render(&camera, TILE, height, &|_: Progress| {
        // The flag is set as the tenth row is reported, as Ctrl-C would be.
        if rows.fetch_add(1, Ordering::Relaxed) == 9 {
            stop.store(true, Ordering::Relaxed);
        }
    });
    assert!(matches!(stopped, Err(EngineError::Stopped)), "{stopped:?}");
    let finished = rows.load(Ordering::Relaxed);
    assert!(
        finished <= u64::from(TILE) * workers,
        "{finished} rows of {height} with {workers} workers"
    );
    engine.set_stop(None);
    let whole = render(&mut engine, &scene);
    let fresh = Engine::new(
        &scene,
        scene.default_params(),
        size(TILE, height, 3),
        Backend::Cpu,
    )
    .unwrap();
    assert_same("after a stop", &whole, &render(&mut { fresh }, &scene));
}
