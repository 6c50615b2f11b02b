//! The GPU's screen-space tiles (src/codegen/wgsl/screen_tiles.wgsl)
//! against plain sampling on the GPU, on random well-typed scenes
//! (tests/common/scene_gen.rs, the fuzzer's generator): with the tile pass
//! (the default) and without it at tree depth 0 (every sample interval of
//! every ray searched), the pictures are the same, byte for byte, in both
//! root modes. The search is the same code in both, so a tile pass that
//! dropped a t-segment holding a root that plain sampling finds first
//! would show as a pixel that differs. And on the examples, in both views,
//! the tiles find what the walk down the 16-trees finds (the parity bar of
//! tests/gpu.rs against each other), and `-v`'s counts add up.
//! Without an adapter these tests say SKIPPED and pass, unless
//! `IMP4_REQUIRE_GPU=1`.

mod common;
#[path = "common/scene_gen.rs"]
#[allow(dead_code)]
mod scene_gen;

use imp4::check::check_source;
use imp4::codegen::wgsl::{shader_nodes, SEGMENTS};
use imp4::ir::{Roots, ViewMode};
use imp4::render::gpu::{Gpu, GpuError, GpuRenderer};
use imp4::render::image::pixels_within;
use imp4::render::{Overrides, Picture, Renderer};
use scene_gen::{scene, SplitMix};

use common::{check_relative, gpu_or_skip};

/// The picture's side: three screen tiles across, the last cut short.
const SIDE: u32 = 40;

/// Random scenes: few, as lavapipe compiles three pipelines a scene, and
/// small ones.
const CASES: u64 = 8;
const MAX_NODES: usize = 64;

/// `renderer`'s picture on `backend` with the tile pass and without it.
fn with_and_without_tiles(backend: &mut GpuRenderer, renderer: &Renderer) -> (Picture, Picture) {
    backend.set_screen_tiles(true);
    let tiles = backend
        .render(renderer, &|| ())
        .expect("renders with tiles");
    backend.set_screen_tiles(false);
    let plain = backend.render(renderer, &|| ()).expect("renders without");
    backend.set_screen_tiles(true);
    (tiles, plain)
}

fn same(a: &Picture, b: &Picture) -> bool {
    let bits = |p: &Picture| -> Vec<u32> {
        (p.color.iter().flat_map(|c| c.to_array()))
            .chain(p.depth.iter().copied())
            .map(f32::to_bits)
            .collect()
    };
    (a.width, a.height) == (b.width, b.height) && bits(a) == bits(b)
}

#[test]
fn the_tile_pass_drops_no_root_that_plain_sampling_finds() {
    let Some(mut gpu) = gpu_or_skip() else {
        return;
    };
    let (mut drawn, mut cases) = (0, 0);
    for case in 0..CASES * 8 {
        if cases == CASES {
            break;
        }
        let seed = 0x9e37_79b9_7f4a_7c15u64.wrapping_mul(case + 1);
        let generated = scene(&mut SplitMix(seed));
        let scene = check_source("generated.imp4", &generated.text)
            .scene
            .expect("the generator writes scenes that check clean");
        // Small fields only: lavapipe takes a minute to compile a
        // certified pipeline of a few hundred nodes.
        if shader_nodes(&scene) > MAX_NODES {
            continue;
        }
        cases += 1;
        let mut backend = match GpuRenderer::new(gpu, &scene) {
            Ok(backend) => backend,
            // A field too large for a shader is the GPU's limit, not the tiles'.
            Err(error @ GpuError::FieldTooLarge { .. }) => {
                eprintln!("case {case}: {error}");
                gpu = Gpu::new().expect("the adapter opened before");
                continue;
            }
            Err(error) => panic!("case {case}: {error}\n{}", generated.text),
        };
        for roots in [Roots::Sampled, Roots::Certified] {
            let overrides = Overrides {
                width: Some(SIDE),
                height: Some(SIDE * 3 / 4),
                view: Some(ViewMode::Slice),
                samples: Some(scene.render.samples.min(48)),
                tree_depth: Some(0),
                roots: Some(roots),
                ..Overrides::default()
            };
            // A look rule may fail on random params: such a scene draws nothing.
            let Ok(renderer) = Renderer::new(&scene, scene.default_params(), overrides) else {
                continue;
            };
            let (tiles, plain) = with_and_without_tiles(&mut backend, &renderer);
            drawn += plain.depth.iter().filter(|d| d.is_finite()).count();
            assert!(
                same(&tiles, &plain),
                "case {case}, {roots:?}: the tile pass changed the picture \
                 ({} of {} pixels within 2/255)\n{}",
                pixels_within(&tiles, &plain, 2),
                plain.color.len(),
                generated.text
            );
        }
        gpu = backend.into_gpu();
    }
    assert_eq!(cases, CASES, "too few small scenes");
    assert!(drawn > 0, "no random scene drew anything");
}

/// The examples with the tile pass and with the walk, in both root modes
/// and both views: the walk's trees are built in f64 and the tiles
/// enclose in f32, so the two may part where a sign change is within
/// rounding, never more than the parity bar of tests/gpu.rs allows.
#[test]
fn the_tiles_and_the_walk_find_the_same_surfaces() {
    let Some(mut gpu) = gpu_or_skip() else {
        return;
    };
    for example in [
        "examples/tiger.imp4",
        "examples/csg.imp4",
        "examples/ditorus.imp4",
    ] {
        let scene = check_relative(example).scene.expect("the examples check");
        let mut backend = GpuRenderer::new(gpu, &scene).expect("a pipeline");
        for (roots, view) in [
            (Roots::Sampled, ViewMode::Slice),
            (Roots::Certified, ViewMode::Slice),
            (Roots::Sampled, ViewMode::Volume),
        ] {
            let overrides = Overrides {
                width: Some(64),
                height: Some(48),
                retina: Some(16),
                view: Some(view),
                roots: Some(roots),
                ..Overrides::default()
            };
            let renderer = Renderer::new(&scene, scene.default_params(), overrides).unwrap();
            let (tiles, walk) = with_and_without_tiles(&mut backend, &renderer);
            let what = format!("{example}, {roots:?}, {view:?}");
            let pixels = walk.color.len();
            let close = pixels_within(&tiles, &walk, 2);
            assert!(
                close * 100 >= pixels * 99,
                "{what}: {close} of {pixels} pixels alike"
            );
            let hits = |p: &Picture| p.depth.iter().filter(|d| d.is_finite()).count();
            assert!(hits(&walk) > 0, "{what}: nothing drawn");
            assert!(
                hits(&tiles).abs_diff(hits(&walk)) * 100 <= hits(&walk),
                "{what}: {} hits with tiles, {} with the walk",
                hits(&tiles),
                hits(&walk)
            );
        }
        gpu = backend.into_gpu();
    }
}

/// `-v`'s counts: every screen tile of a picture whose rays all meet the
/// domain is tested, each with [`SEGMENTS`] t-segments; some are live
/// where the surface is, and none without the tile pass.
#[test]
fn the_tile_pass_counts_its_tiles_and_segments() {
    let Some(gpu) = gpu_or_skip() else {
        return;
    };
    let scene = check_relative("examples/hypersphere.imp4")
        .scene
        .expect("the example checks");
    let mut backend = GpuRenderer::new(gpu, &scene).expect("a pipeline");
    let overrides = Overrides {
        width: Some(64),
        height: Some(48),
        ..Overrides::default()
    };
    let renderer = Renderer::new(&scene, scene.default_params(), overrides).unwrap();
    backend.render(&renderer, &|| ()).expect("renders");
    let stats = backend.times().tiles.clone();
    assert!(stats.tested[0] <= 4 * 3, "{stats:?}");
    assert_eq!(stats.tested[1], stats.tested[0] * u64::from(SEGMENTS));
    assert!(
        0 < stats.live[0] && stats.live[0] <= stats.tested[0],
        "{stats:?}"
    );
    assert!(
        stats.live[0] <= stats.live[1] && stats.live[1] < stats.tested[1],
        "{stats:?}"
    );
    backend.set_screen_tiles(false);
    backend.render(&renderer, &|| ()).expect("renders");
    assert_eq!(backend.times().tiles, Default::default());
}
