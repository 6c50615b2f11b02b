//! The CPU's screen-space tiles (src/render/tiles.rs) against plain
//! sampling, on random well-typed scenes (tests/common/scene_gen.rs, the
//! fuzzer's generator): no tile the pass drops holds a sign change that
//! plain sampling finds. Every sample interval of every ray whose ends
//! differ in sign overlaps the t-range of a live leaf over that ray's
//! pixel, with no ray leaving the tiles at a root, so every sign change
//! along it counts, not only the first.

#[path = "common/scene_gen.rs"]
#[allow(dead_code)]
mod scene_gen;

use imp4::check::check_source;
use imp4::eval::{PointEvaluator, Tape};
use imp4::ir::ViewMode;
use imp4::render::tiles::{span, LiveTile, LEAF_LEVEL};
use imp4::render::{sign_change, Overrides, Renderer};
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

/// Whether a live leaf of surface `index` over pixel (i, j) meets [a, b].
fn covered(leaves: &[LiveTile], index: usize, (i, j): (u32, u32), (a, b): (f64, f64)) -> bool {
    leaves.iter().any(|tile| {
        tile.surface == index
            && (tile.x..tile.x + tile.width).contains(&i)
            && (tile.y..tile.y + tile.height).contains(&j)
            && tile.t.0 <= b
            && a <= tile.t.1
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
