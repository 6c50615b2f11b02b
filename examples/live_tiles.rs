//! Draws the CPU's live screen-space tiles (src/render/tiles.rs) over the
//! picture they render, for docs/method.md's figure: each level's live
//! tiles outlined in its colour (root tiles white, then yellow, then the
//! leaves cyan), as the render meets them (a ray leaves the tiles at its
//! root). A tile outlined is live over some t-range of its pixels.
//!
//! `cargo run --release --example live_tiles -- SCENE OUT.png [WIDTH HEIGHT]`

use std::path::Path;

use glam::Vec3;
use imp4::check::check_file;
use imp4::render::formats::ImageFormat;
use imp4::render::output::write_atomic;
use imp4::render::tiles::LiveTile;
use imp4::render::{Overrides, Picture, Renderer};

/// The outline colour of each level, the root tiles' first (linear RGB).
const COLOURS: [Vec3; 3] = [
    Vec3::new(1.0, 1.0, 1.0),
    Vec3::new(1.0, 0.8, 0.0),
    Vec3::new(0.0, 0.8, 1.0),
];

/// Outlines `tile` in `picture` in its level's colour.
fn outline(picture: &mut Picture, tile: &LiveTile) {
    let colour = COLOURS[tile.level.min(COLOURS.len() - 1)];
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
    // The finer levels on top.
    tiles.sort_by_key(|tile| tile.level);
    for tile in &tiles {
        outline(&mut picture, tile);
    }
    write_atomic(Path::new(out), |file| {
        ImageFormat::Png.write(file, &picture, &[])
    })
    .map_err(|e| format!("{out}: {e}"))
}
