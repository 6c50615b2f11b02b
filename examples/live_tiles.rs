//! Draws the CPU's live screen-space tiles (src/render/tiles.rs) over the
//! picture they render, for docs/method.md's figure: the live root tiles
//! outlined in white, the live tiles of the next level in yellow, and the
//! pixels of live leaves tinted blue, as the render meets them (a ray
//! leaves the tiles at its root). A tile drawn is live over some t-range
//! of its pixels.
//!
//! `cargo run --release --example live_tiles -- SCENE OUT.png [WIDTH HEIGHT]`

use std::path::Path;

use glam::Vec3;
use imp4::check::check_file;
use imp4::render::formats::ImageFormat;
use imp4::render::output::write_atomic;
use imp4::render::tiles::{LiveTile, LEAF_LEVEL};
use imp4::render::{Overrides, Picture, Renderer};

/// The outline colours of the two coarsest levels, the root tiles' first,
/// and the leaves' tint (linear RGB).
const COLOURS: [Vec3; 2] = [Vec3::new(1.0, 1.0, 1.0), Vec3::new(1.0, 0.7, 0.0)];
const LEAF_TINT: Vec3 = Vec3::new(0.0, 0.6, 1.0);

/// Outlines `tile` in `picture` in its level's colour.
fn outline(picture: &mut Picture, tile: &LiveTile) {
    let colour = COLOURS[tile.level];
    let (right, bottom) = (tile.x + tile.width - 1, tile.y + tile.height - 1);
    for i in tile.x..=right {
        for j in [tile.y, bottom] {
            let at = picture.index(i, j);
            picture.color[at] = colour;
        }
    }
    for j in tile.y..=bottom {
        for i in [tile.x, right] {
            let at = picture.index(i, j);
            picture.color[at] = colour;
        }
    }
}

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [scene, out, size @ ..] = args.as_slice() else {
        return Err("usage: live_tiles SCENE OUT.png [WIDTH HEIGHT]".into());
    };
    let number = |s: &String| s.parse::<u32>().map_err(|e| format!("{s}: {e}"));
    let (width, height) = match size {
        [] => (None, None),
        [w, h] => (Some(number(w)?), Some(number(h)?)),
        _ => return Err("give both WIDTH and HEIGHT, or neither".into()),
    };
    let checked = check_file(Path::new(scene)).map_err(|e| format!("{scene}: {e}"))?;
    let scene = checked
        .scene
        .ok_or("the scene has errors: run imp4 check")?;
    let overrides = Overrides {
        width,
        height,
        ..Overrides::default()
    };
    let renderer = Renderer::new(&scene, scene.default_params(), overrides)
        .map_err(|e| format!("no renderer: {e}"))?;
    let (mut picture, _) = renderer.render_cpu(&|| ());
    let mut tiles = renderer.live_tiles(true);
    let mut leaf = vec![false; picture.color.len()];
    for tile in tiles.iter().filter(|tile| tile.level == LEAF_LEVEL) {
        for j in tile.y..tile.y + tile.height {
            for i in tile.x..tile.x + tile.width {
                leaf[picture.index(i, j)] = true;
            }
        }
    }
    for (colour, _) in picture.color.iter_mut().zip(&leaf).filter(|(_, &l)| l) {
        *colour = colour.lerp(LEAF_TINT, 0.45);
    }
    // The two coarsest levels outlined, the finer on top.
    tiles.retain(|tile| tile.level < COLOURS.len());
    tiles.sort_by_key(|tile| tile.level);
    for tile in &tiles {
        outline(&mut picture, tile);
    }
    write_atomic(Path::new(out), |file| {
        ImageFormat::Png.write(file, &picture, &[])
    })
    .map_err(|e| format!("{out}: {e}"))
}
