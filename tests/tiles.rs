//! The CPU's screen-space tiles (src/render/tiles.rs) against plain
//! sampling, on random well-typed scenes (tests/common/scene_gen.rs, the
//! fuzzer's generator): no tile the pass drops holds a sign change that
//! plain sampling finds. Every sample interval of every ray whose ends
//! differ in sign starts in the t-range (widened by the guard) of a live
//! leaf over that ray's pixel, so that the leaf chooses it, with no ray
//! leaving the tiles at a root, so every sign change along it counts, not
//! only the first. And the walk down the 16-tree, which the tiles replace
//! on the CPU, draws the same pictures as they do.

#[path = "common/scene_gen.rs"]
#[allow(dead_code)]
mod scene_gen;

use imp4::check::check_source;
use imp4::eval::{PointEvaluator, Tape};
use imp4::ir::{Roots, ViewMode};
use imp4::render::cpu::Culling;
use imp4::render::tiles::{span, LiveTile, LEAF_LEVEL};
use imp4::render::{sign_change, Overrides, Renderer, TreeScope, TreeUse, INTERVAL_GUARD};
use proptest::prelude::*;
use scene_gen::{scene, SplitMix};

/// The picture's side: two root tiles across, the second one cut short.
const SIDE: u32 = 72;

/// The sign changes that plain sampling finds along pixel (i, j)'s ray
/// on surface `index`, as sample intervals (t_k, t_k+1).
fn sign_changes(
    renderer: &Renderer,
    evaluator: &mut PointEvaluator,
    index: usize,
    (i, j): (u32, u32),
) -> Vec<(f64, f64)> {
    let prepared = renderer.prepared();
    let surface = &prepared.surfaces[index];
    let ray = (prepared.view.ray(i, j)).to_local(&prepared.look.rotations[index]);
    let Some((enter, exit)) = span(surface, &ray) else {
        return Vec::new();
    };
    let samples = prepared.settings.samples as usize;
    let step = (exit - enter) / samples as f64;
    let mut f = |t: f64| evaluator.eval(ray.at(t).to_array(), renderer.params())[0];
    let ts: Vec<f64> = (0..=samples).map(|k| enter + k as f64 * step).collect();
    let values: Vec<f64> = ts.iter().map(|&t| f(t)).collect();
    (0..samples)
        .filter(|&k| sign_change(values[k], values[k + 1]))
        .map(|k| (ts[k], ts[k + 1]))
        .collect()
}

/// Whether a live leaf of surface `index` over pixel (i, j) chooses the
/// sample interval [a, b]: it starts in the leaf's t-range widened by
/// `INTERVAL_GUARD` of an interval (`b - a`) at each end.
fn covered(leaves: &[LiveTile], index: usize, (i, j): (u32, u32), (a, b): (f64, f64)) -> bool {
    let guard = INTERVAL_GUARD * (b - a);
    leaves.iter().any(|tile| {
        tile.surface == index
            && (tile.x..tile.x + tile.width).contains(&i)
            && (tile.y..tile.y + tile.height).contains(&j)
            && tile.t.0 - guard <= a
            && a < tile.t.1 + guard
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn no_dropped_tile_holds_a_sign_change_of_plain_sampling(seed in any::<u64>()) {
        let generated = scene(&mut SplitMix(seed));
        let scene = check_source("generated.imp4", &generated.text)
            .scene
            .expect("the generator writes scenes that check clean");
        let overrides = Overrides {
            width: Some(SIDE),
            height: Some(SIDE),
            view: Some(ViewMode::Slice),
            samples: Some(scene.render.samples.min(48)),
            tree_depth: Some(1),
            ..Overrides::default()
        };
        // A look rule may fail on random params: such a scene draws nothing.
        let Ok(renderer) = Renderer::new(&scene, scene.default_params(), overrides) else {
            return Ok(());
        };
        let leaves: Vec<LiveTile> = (renderer.live_tiles(false).into_iter())
            .filter(|tile| tile.level == LEAF_LEVEL)
            .collect();
        for (index, surface) in scene.surfaces.iter().enumerate() {
            let tape = Tape::new(&surface.field.context, &[surface.field.root]);
            let mut evaluator = PointEvaluator::new(tape);
            for j in 0..SIDE {
                for i in 0..SIDE {
                    for interval in sign_changes(&renderer, &mut evaluator, index, (i, j)) {
                        prop_assert!(
                            covered(&leaves, index, (i, j), interval),
                            "surface {index}, pixel ({i}, {j}): the sign change in {interval:?} \
                             lies in no live leaf\n{}",
                            generated.text
                        );
                    }
                }
            }
        }
    }
}

/// The walk down the 16-tree (`Culling::Walk`, kept for benches/tiles.rs)
/// and the tiles draw the same pictures, byte for byte, in both root
/// modes and in both views, at several tree depths.
#[test]
fn the_walk_and_the_tiles_draw_the_same_pictures() {
    let root = env!("CARGO_MANIFEST_DIR");
    for example in ["tiger", "csg", "ditorus", "tesseract"] {
        let path = std::path::Path::new(root).join(format!("examples/{example}.imp4"));
        let checked = imp4::check::check_file(&path).expect("the examples read");
        let scene = checked.scene.expect("the examples check");
        for (roots, view, tree_depth) in [
            (Roots::Sampled, ViewMode::Slice, 3),
            (Roots::Certified, ViewMode::Slice, 5),
            (Roots::Sampled, ViewMode::Volume, 4),
        ] {
            let overrides = Overrides {
                width: Some(SIDE),
                height: Some(SIDE * 3 / 4),
                retina: Some(16),
                view: Some(view),
                roots: Some(roots),
                tree_depth: Some(tree_depth),
                ..Overrides::default()
            };
            let renderer = Renderer::new(&scene, scene.default_params(), overrides).unwrap();
            let (walk, _) = renderer.render_cpu_by(Culling::Walk, &|| ());
            let (tiles, stats) = renderer.render_cpu_by(Culling::Tiles, &|| ());
            assert!(stats.hits > 0, "{example}: nothing drawn");
            assert!(
                walk == tiles,
                "{example}, {roots:?}, {view:?}, depth {tree_depth}: the pictures differ"
            );
        }
    }
}

/// A renderer for the CPU alone (`TreeUse::Cpu`, what `imp4c --backend
/// cpu` makes) builds the trees of a still's view but only the roots of
/// the whole domain's, and draws every picture a renderer with all its
/// trees draws.
#[test]
fn a_cpu_renderer_builds_no_domain_tree_and_draws_the_same_pictures() {
    let root = env!("CARGO_MANIFEST_DIR");
    let path = std::path::Path::new(root).join("examples/tiger.imp4");
    let scene = (imp4::check::check_file(&path).unwrap().scene).expect("the tiger checks");
    for (view, trees, built) in [
        (ViewMode::Slice, TreeScope::View, 4),
        (ViewMode::Slice, TreeScope::Domain, 0),
        (ViewMode::Volume, TreeScope::View, 0),
    ] {
        let overrides = Overrides {
            width: Some(SIDE),
            height: Some(SIDE * 3 / 4),
            retina: Some(16),
            view: Some(view),
            tree_depth: Some(4),
            trees,
            ..Overrides::default()
        };
        let params = scene.default_params();
        let cpu = Renderer::new_reporting(&scene, params.clone(), overrides, TreeUse::Cpu, &|_| {})
            .unwrap();
        let depths: Vec<u32> = cpu.surfaces().iter().map(|s| s.tree.depth).collect();
        assert_eq!(depths, [built, built], "{view:?}, {trees:?}");
        let every = Renderer::new(&scene, params, overrides).unwrap();
        assert!(
            cpu.render_cpu(&|| ()).0 == every.render_cpu(&|| ()).0,
            "{view:?}, {trees:?}: the pictures differ"
        );
    }
}
