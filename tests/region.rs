//! `imp4c --region X,Y,W,H` and `imp4 join` (issue 25): a region is byte
//! for byte that rectangle of the whole render, on the CPU and on the GPU;
//! bad regions stop before any work; the joined parts are byte for byte
//! the single render's file; parts that do not tile the picture are
//! refused, saying where, with nothing written.
//!
//! The GPU checks say SKIPPED and pass without an adapter, unless
//! `IMP4_REQUIRE_GPU=1`.

mod common;

use std::path::Path;

use common::cli::{example, imp4, imp4c, stderr, succeeded};
use common::decode_rgb_png as decode;

/// The rectangle (x, y, w, h) of a `width`-wide RGB picture.
fn crop(pixels: &[u8], width: u32, (x, y, w, h): (u32, u32, u32, u32)) -> Vec<u8> {
    (y..y + h)
        .flat_map(|row| {
            let start = 3 * (row * width + x) as usize;
            pixels[start..start + 3 * w as usize].to_vec()
        })
        .collect()
}

const SIZE: [&str; 4] = ["--width", "48", "--height", "36"];

/// Regions of a 48 x 36 picture: corners, an edge strip, one pixel, a
/// block off the tile grid, the whole picture.
const REGIONS: [(u32, u32, u32, u32); 6] = [
    (0, 0, 17, 11),
    (31, 25, 17, 11),
    (0, 35, 48, 1),
    (20, 7, 1, 1),
    (5, 3, 29, 30),
    (0, 0, 48, 36),
];

/// Renders `scene` whole and in each of [`REGIONS`] on `backend`, and
/// checks that each region is that crop of the whole, byte for byte.
fn regions_are_crops(scene: &str, backend: &str) {
    let dir = tempfile::tempdir().unwrap();
    let whole = dir.path().join("whole.png");
    let flags = ["--backend", backend];
    let mut args = vec![scene, "-o", whole.to_str().unwrap()];
    args.extend(SIZE.iter().chain(&flags));
    succeeded(&imp4c(&args, dir.path()), scene);
    let (width, height, pixels) = decode(&whole);
    assert_eq!((width, height), (48, 36));
    for region in REGIONS {
        let part = dir.path().join("part.png");
        let (x, y, w, h) = region;
        let text = format!("{x},{y},{w},{h}");
        let mut args = vec![scene, "--region", &text, "-o", part.to_str().unwrap()];
        args.extend(SIZE.iter().chain(&flags));
        succeeded(&imp4c(&args, dir.path()), &text);
        let (part_width, part_height, part_pixels) = decode(&part);
        assert_eq!((part_width, part_height), (w, h), "{scene} {text}");
        assert!(
            part_pixels == crop(&pixels, width, region),
            "{scene} --region {text} on {backend} differs from the whole render there"
        );
    }
}

const EXAMPLES: [&str; 4] = [
    "tiger.imp4",
    "csg.imp4",
    "duocylinder.imp4",
    "slice_sweep.imp4",
];

#[test]
fn cpu_regions_are_the_whole_render_s_pixels() {
    for name in EXAMPLES {
        regions_are_crops(&example(name), "cpu");
    }
}

#[test]
fn gpu_regions_are_the_whole_gpu_render_s_pixels() {
    if imp4::render::gpu::Gpu::new().is_err() {
        if std::env::var_os("IMP4_REQUIRE_GPU").is_some_and(|v| v == "1") {
            panic!("IMP4_REQUIRE_GPU=1, but wgpu finds no adapter");
        }
        eprintln!("SKIPPED gpu_regions_are_the_whole_gpu_render_s_pixels: no GPU adapter");
        return;
    }
    for name in EXAMPLES {
        regions_are_crops(&example(name), "gpu");
    }
}

#[test]
fn a_region_s_depths_are_the_whole_render_s_depths_there() {
    let dir = tempfile::tempdir().unwrap();
    let scene = example("tiger.imp4");
    let mut args = vec![scene.as_str(), "-o", "whole.png", "--depth", "whole.pfm"];
    args.extend(SIZE);
    succeeded(&imp4c(&args, dir.path()), "whole");
    let mut args = vec![scene.as_str(), "-o", "part.png", "--depth", "part.pfm"];
    args.extend(SIZE.iter().chain(&["--region", "10,4,30,20"]));
    succeeded(&imp4c(&args, dir.path()), "part");
    let read = |name: &str| {
        let bytes = std::fs::read(dir.path().join(name)).unwrap();
        imp4::render::image::read_pfm(&bytes).unwrap()
    };
    let (width, _, whole) = read("whole.pfm");
    let (w, h, part) = read("part.pfm");
    assert_eq!((w, h), (30, 20));
    let crop: Vec<u32> = (4..24)
        .flat_map(|row| (10..40).map(move |column| (row, column)))
        .map(|(row, column)| whole[(row * width + column) as usize].to_bits())
        .collect();
    assert_eq!(part.iter().map(|d| d.to_bits()).collect::<Vec<_>>(), crop);
}

#[test]
fn bad_regions_are_usage_errors_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let scene = example("tiger.imp4");
    let cases: [(&str, &[&str]); 9] = [
        ("outside", &["--region", "40,0,9,36"]),
        ("below", &["--region", "0,30,48,7"]),
        ("empty", &["--region", "0,0,0,5"]),
        ("overflow", &["--region", "4294967295,0,1,1"]),
        ("too_big_a_number", &["--region", "4294967296,0,1,1"]),
        ("three_numbers", &["--region", "0,0,5"]),
        ("negative", &["--region", "-1,0,5,5"]),
        (
            "animation",
            &[
                "--region",
                "0,0,5,5",
                "--animate",
                "x=0..1",
                "--frames",
                "2",
            ],
        ),
        ("volume_view", &["--region", "0,0,5,5", "--view", "volume"]),
    ];
    let mut report = String::new();
    for (name, flags) in cases {
        let mut args = vec![scene.as_str(), "-o", "part.png"];
        args.extend(SIZE.iter().chain(flags.iter()));
        let output = imp4c(&args, dir.path());
        assert_eq!(output.status.code(), Some(2), "{name}: {}", stderr(&output));
        assert!(!dir.path().join("part.png").exists(), "{name} wrote a part");
        report += &format!("{name}: {}", stderr(&output));
    }
    insta::assert_snapshot!(report);
}

#[test]
fn a_part_s_log_names_it_and_ends_with_a_line_a_script_parses() {
    let dir = tempfile::tempdir().unwrap();
    let scene = example("tiger.imp4");
    let mut args = vec![scene.as_str(), "-o", "part.png", "--skip-existing"];
    args.extend(SIZE.iter().chain(&["--region", "0,0,24,18"]));
    let output = imp4c(&args, dir.path());
    succeeded(&output, "part");
    assert!(output.stdout.is_empty());
    let log = stderr(&output);
    let lines: Vec<&str> = log.lines().collect();
    assert_eq!(lines.len(), 2, "{log}");
    assert!(lines[0].starts_with("region 0,0,24,18 in 48x36: "), "{log}");
    assert!(lines[0].ends_with(" s"), "{log}");
    assert!(lines[1].starts_with("done: 1 region, 0 skipped, "), "{log}");
    let before = std::fs::read(dir.path().join("part.png")).unwrap();
    let again = imp4c(&args, dir.path());
    succeeded(&again, "again");
    assert_eq!(
        stderr(&again),
        "region 0,0,24,18 in 48x36: skipped, its file exists\ndone: 0 regions, 1 skipped, 0.0 s\n"
    );
    assert_eq!(std::fs::read(dir.path().join("part.png")).unwrap(), before);
}

/// Renders the parts of a `columns` x `rows` grid of the 48 x 36 tiger
/// into `dir`, named part-K.png, uneven as the regions script makes them.
fn render_grid(dir: &Path, columns: u32, rows: u32) -> Vec<String> {
    let scene = example("tiger.imp4");
    let mut names = Vec::new();
    for task in 0..columns * rows {
        let (column, row) = (task % columns, task / columns);
        let (x, y) = (column * 48 / columns, row * 36 / rows);
        let (w, h) = ((column + 1) * 48 / columns - x, (row + 1) * 36 / rows - y);
        let name = format!("part-{task}.png");
        let region = format!("{x},{y},{w},{h}");
        let mut args = vec![scene.as_str(), "--region", &region, "-o", &name];
        args.extend(SIZE);
        succeeded(&imp4c(&args, dir), &region);
        names.push(name);
    }
    names
}

#[test]
fn joined_parts_are_the_single_render_s_file_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    let scene = example("tiger.imp4");
    let mut args = vec![scene.as_str(), "-o", "whole.png"];
    args.extend(SIZE);
    succeeded(&imp4c(&args, dir.path()), "whole");
    let whole = std::fs::read(dir.path().join("whole.png")).unwrap();
    let mut names = render_grid(dir.path(), 3, 4);
    // In any order.
    names.reverse();
    names.swap(1, 7);
    let mut args = vec!["join", "-o", "joined.png"];
    args.extend(names.iter().map(String::as_str));
    let output = imp4(&args, dir.path());
    succeeded(&output, "join");
    assert!(output.stdout.is_empty() && output.stderr.is_empty());
    assert!(std::fs::read(dir.path().join("joined.png")).unwrap() == whole);
}

#[test]
fn parts_that_do_not_tile_the_picture_are_refused_saying_where() {
    let dir = tempfile::tempdir().unwrap();
    let names = render_grid(dir.path(), 2, 2);
    let scene = example("tiger.imp4");
    let mut args = vec![scene.as_str(), "--region", "20,10,10,10", "-o", "extra.png"];
    args.extend(SIZE);
    succeeded(&imp4c(&args, dir.path()), "extra");
    let mut args = vec![scene.as_str(), "-o", "whole.png", "--width", "40"];
    args.extend(["--height", "36"]);
    succeeded(&imp4c(&args, dir.path()), "a plain render");
    let mut args = vec![scene.as_str(), "--region", "0,0,24,18", "-o", "other.png"];
    args.extend(["--width", "50", "--height", "36"]);
    succeeded(&imp4c(&args, dir.path()), "a part of another size");
    let truncated = std::fs::read(dir.path().join(&names[3])).unwrap();
    std::fs::write(
        dir.path().join("truncated.png"),
        &truncated[..truncated.len() - 30],
    )
    .unwrap();
    let n = |k: usize| names[k].as_str();
    let cases: [(&str, Vec<&str>); 6] = [
        ("gap", vec![n(0), n(1), n(2)]),
        ("overlap", vec![n(0), n(1), n(2), n(3), "extra.png"]),
        ("twice", vec![n(0), n(1), n(2), n(3), n(2)]),
        ("not_a_part", vec![n(0), n(1), n(2), "whole.png"]),
        ("two_sizes", vec![n(0), n(1), n(2), n(3), "other.png"]),
        ("truncated", vec![n(0), n(1), n(2), "truncated.png"]),
    ];
    let mut report = String::new();
    for (name, parts) in cases {
        let mut args = vec!["join", "-o", "joined.png"];
        args.extend(parts);
        let output = imp4(&args, dir.path());
        assert_eq!(output.status.code(), Some(2), "{name}: {}", stderr(&output));
        assert!(!dir.path().join("joined.png").exists(), "{name} wrote");
        report += &format!("{name}: {}", stderr(&output));
    }
    insta::assert_snapshot!(report);
}
