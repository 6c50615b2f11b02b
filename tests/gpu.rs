//! The GPU backend against the CPU reference renderer: every example, a
//! param change and a camera change on one pipeline, and images of several
//! tiles. Without an adapter these tests say SKIPPED and pass, unless
//! `IMP4_REQUIRE_GPU=1` (CI installs lavapipe and sets it).

mod common;

use imp4::ir::Scene;
use imp4::render::gpu::{tile_side, GpuRenderer, TILE_SAMPLE_BUDGET, TILE_SIDE};
use imp4::render::image::pixels_within;
use imp4::render::{Overrides, Picture, Renderer};

use common::{check_relative, gpu_or_skip, imp4_files};

fn load(relative: &str) -> Scene {
    check_relative(relative)
        .scene
        .unwrap_or_else(|| panic!("{relative} checks"))
}

/// The issue's parity bar: at least 99% of pixels within 2/255 on every
/// channel, and depths within 1e-3 relative where both backends hit.
fn assert_parity(what: &str, gpu: &Picture, cpu: &Picture) {
    assert_eq!((gpu.width, gpu.height), (cpu.width, cpu.height));
    let pixels = gpu.color.len();
    let close = pixels_within(gpu, cpu, 2);
    assert!(
        close * 100 >= pixels * 99,
        "{what}: only {close} of {pixels} pixels within 2/255"
    );
    let mut both_hit = 0;
    for (index, (&g, &c)) in gpu.depth.iter().zip(&cpu.depth).enumerate() {
        if g.is_finite() && c.is_finite() {
            both_hit += 1;
            assert!(
                ((g - c) / c).abs() < 1e-3,
                "{what}: pixel {index}: depth {g} on the GPU, {c} on the CPU"
            );
        }
    }
    let cpu_hits = cpu.depth.iter().filter(|d| d.is_finite()).count();
    assert!(
        both_hit * 100 >= cpu_hits * 99,
        "{what}: {both_hit} of {cpu_hits} hits shared"
    );
}

#[test]
fn every_example_matches_the_cpu_renderer() {
    let Some(mut gpu) = gpu_or_skip() else {
        return;
    };
    let examples = imp4_files("examples");
    assert!(examples.len() >= 7);
    for example in examples {
        let scene = load(&example);
        // Depth 5 at most keeps the CSG example's tree build short in tests.
        let overrides = Overrides {
            width: Some(96),
            height: Some(72),
            tree_depth: Some(scene.render.tree_depth.min(5)),
            samples: None,
        };
        let renderer = Renderer::new(&scene, scene.default_params(), overrides).unwrap();
        let mut backend = GpuRenderer::new(gpu, &scene).expect("the GPU backend starts");
        let picture = backend.render(&renderer, &|| ()).expect("the GPU renders");
        assert_parity(&example, &picture, &renderer.render_cpu(&|| ()).0);
        assert!(
            picture.depth.iter().any(|d| d.is_finite()),
            "{example}: nothing hit"
        );
        gpu = backend.into_gpu();
    }
}

#[test]
fn params_and_camera_change_without_a_new_pipeline() {
    let Some(gpu) = gpu_or_skip() else {
        return;
    };
    let scene = load("examples/tiger.imp4");
    let overrides = Overrides {
        width: Some(80),
        height: Some(60),
        ..Overrides::default()
    };
    let mut renderer = Renderer::new(&scene, scene.default_params(), overrides).unwrap();
    let mut backend = GpuRenderer::new(gpu, &scene).unwrap();
    let before = backend.render(&renderer, &|| ()).unwrap();
    assert_parity("default params", &before, &renderer.render_cpu(&|| ()).0);

    let mut params = scene.default_params();
    let r = scene
        .param_id("r")
        .expect("the tiger has a param r")
        .index();
    params[r] *= 0.6;
    renderer.set_params(params).unwrap();
    let thinner = backend.render(&renderer, &|| ()).unwrap();
    assert_parity("r changed", &thinner, &renderer.render_cpu(&|| ()).0);
    let hits = |p: &Picture| p.depth.iter().filter(|d| d.is_finite()).count();
    assert!(
        hits(&thinner) < hits(&before),
        "a thinner tiger covers less"
    );

    let mut camera = scene.camera;
    camera.from *= 1.5;
    renderer.set_view(&camera, 64, 64);
    let farther = backend.render(&renderer, &|| ()).unwrap();
    assert_parity("camera moved", &farther, &renderer.render_cpu(&|| ()).0);
    assert_eq!(backend.pipelines_built(), 1);
}

#[test]
fn images_of_several_tiles_are_stitched_in_place() {
    let Some(gpu) = gpu_or_skip() else {
        return;
    };
    let scene = load("examples/hypersphere.imp4");
    // 2 x 2 tiles, the right and bottom ones partial.
    let overrides = Overrides {
        width: Some(300),
        height: Some(270),
        ..Overrides::default()
    };
    let renderer = Renderer::new(&scene, scene.default_params(), overrides).unwrap();
    assert_eq!(GpuRenderer::tile_count(&renderer), 4);
    let mut backend = GpuRenderer::new(gpu, &scene).unwrap();
    let picture = backend.render(&renderer, &|| ()).unwrap();
    assert_parity("300x270", &picture, &renderer.render_cpu(&|| ()).0);
}

#[test]
fn many_samples_make_small_tiles() {
    assert_eq!(tile_side(96), TILE_SIDE);
    assert_eq!(tile_side(1), TILE_SIDE);
    assert_eq!(tile_side(100_000), 8);
    let side = tile_side(1000);
    assert!(side.is_multiple_of(8) && u64::from(side * side) * 1000 <= TILE_SAMPLE_BUDGET);
}
