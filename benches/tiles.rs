//! Issue 22's CPU measures, side by side in one run: the tiger in
//! perspective at 1024 x 768, end to end (`Renderer::new_reporting` with
//! the trees imp4c builds: of the view for a still, none of the domain
//! for the tiles, every one for the walk; then `render_cpu`), with the
//! scene's tree depth against plain sampling (`tree_depth = 0`),
//! sampled and certified roots; the fidget peer's orthographic
//! cross-section (benches/peers/fidget) at 1024 x 1024; and the tiger's
//! 128^3 retina; each of these four by the walk down the
//! 16-tree (`Culling::Walk`, main's renderer before the tiles) and by the
//! default culling. Each row is the median of the rounds, which
//! interleave the renders so that all see the same load, with the
//! screen-space tiles live and tested at each level. Run with
//! `cargo bench --bench tiles`; words after `--` keep only the renders
//! whose name contains one; without `--bench` it is a smoke test at
//! 64 x 48 and one round. The table goes into docs/performance.md.

use std::path::Path;
use std::time::{Duration, Instant};

#[allow(dead_code)] // this bench takes what it needs of the shared helpers
mod common;

use imp4::check::check_file;
use imp4::ir::{Roots, Scene, ViewMode};
use imp4::render::cpu::Culling;
use imp4::render::{Overrides, Picture, RenderStats, Renderer, TreeScope, TreeUse};

/// One render to time: its name, its scene, its overrides and how the
/// CPU culls.
struct Case {
    name: String,
    scene: usize,
    overrides: Overrides,
    culling: Culling,
}

/// The CPU time of this process so far, all threads (user and system),
/// from /proc/self/stat in its clock ticks of 1/100 s (Linux; `None`
/// elsewhere). Under the load of other builds the wall time of a render
/// swings with its share of the cores; its CPU time much less.
fn cpu_time() -> Option<Duration> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // The fields after the command's closing parenthesis; utime and
    // stime are the 14th and 15th of the line.
    let fields: Vec<&str> = stat.rsplit_once(')')?.1.split_whitespace().collect();
    let ticks: u64 = fields.get(11)?.parse::<u64>().ok()? + fields.get(12)?.parse::<u64>().ok()?;
    Some(Duration::from_millis(10 * ticks))
}

/// Checks, builds and renders a case; the wall and CPU time of all of it.
fn run(scene: &Scene, case: &Case) -> (Duration, Option<Duration>, Picture, RenderStats) {
    let (start, cpu) = (Instant::now(), cpu_time());
    // As imp4c builds them: the walk reads the trees' cells, the tiles
    // only their depth (`TreeUse::Cpu`).
    let tree_use = match case.culling {
        Culling::Walk => TreeUse::Cells,
        Culling::Tiles => TreeUse::Cpu,
    };
    let renderer = Renderer::new_reporting(
        scene,
        scene.default_params(),
        case.overrides,
        tree_use,
        &|_| {},
    )
    .unwrap();
    let (picture, stats) = renderer.render_cpu_by(case.culling, &|| ());
    let cpu = cpu.zip(cpu_time()).map(|(before, after)| after - before);
    (start.elapsed(), cpu, picture, stats)
}

fn main() {
    let measuring = common::measuring();
    let (width, height, side, retina) = if measuring {
        (1024, 768, 1024, 128)
    } else {
        (64, 48, 64, 8)
    };
    let rounds = if measuring { 5 } else { 1 };
    let root = env!("CARGO_MANIFEST_DIR");
    let scenes: Vec<Scene> = [
        "examples/tiger.imp4",
        "benches/peers/fidget/cross_section.imp4",
    ]
    .iter()
    .map(|path| {
        check_file(&Path::new(root).join(path))
            .unwrap()
            .scene
            .unwrap()
    })
    .collect();
    let depth = common::tree_depth(scenes[0].render.tree_depth);
    let tiger = |tree_depth, roots| Overrides {
        width: Some(width),
        height: Some(height),
        tree_depth: Some(tree_depth),
        roots: Some(roots),
        trees: TreeScope::View,
        ..Overrides::default()
    };
    // Each measure by the walk (main's renderer before the tiles) and by
    // the default culling, side by side.
    let measures = [
        ("tiger 1024x768 sampled", 0, tiger(depth, Roots::Sampled)),
        (
            "tiger 1024x768 certified",
            0,
            tiger(depth, Roots::Certified),
        ),
        (
            "cross-section 1024x1024",
            1,
            Overrides {
                width: Some(side),
                height: Some(side),
                tree_depth: Some(common::tree_depth(scenes[1].render.tree_depth)),
                trees: TreeScope::View,
                ..Overrides::default()
            },
        ),
        (
            "tiger retina 128^3",
            0,
            Overrides {
                view: Some(ViewMode::Volume),
                retina: Some(retina),
                tree_depth: Some(depth),
                ..Overrides::default()
            },
        ),
    ];
    let mut cases = vec![Case {
        name: "tiger 1024x768 plain".into(),
        scene: 0,
        overrides: tiger(0, Roots::Sampled),
        culling: Culling::default(),
    }];
    for (name, scene, overrides) in measures {
        for (culling, by) in [(Culling::Walk, "walk"), (Culling::default(), "default")] {
            cases.push(Case {
                name: format!("{name} {by}"),
                scene,
                overrides,
                culling,
            });
        }
    }
    let words: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with("--"))
        .collect();
    let cases: Vec<Case> = (cases.into_iter())
        .filter(|case| words.is_empty() || words.iter().any(|w| case.name.contains(w.as_str())))
        .collect();
    let (mut times, mut cpu_times) = (vec![Vec::new(); cases.len()], vec![Vec::new(); cases.len()]);
    let mut last = Vec::new();
    for _ in 0..rounds {
        last.clear();
        for (case, (times, cpu_times)) in cases.iter().zip(times.iter_mut().zip(&mut cpu_times)) {
            let (time, cpu, picture, stats) = run(&scenes[case.scene], case);
            times.push(time);
            cpu_times.extend(cpu);
            last.push((picture, stats));
        }
    }
    let median =
        |times: Vec<Duration>| (!times.is_empty()).then(|| common::median(times).as_secs_f64());
    let medians: Vec<f64> = times.into_iter().map(|t| median(t).unwrap()).collect();
    // The wall times where the CPU times are unknown.
    let cpu_medians: Vec<f64> = (cpu_times.into_iter().zip(&medians))
        .map(|(t, &wall)| median(t).unwrap_or(wall))
        .collect();
    println!(
        "| render (end to end, CPU) | time | CPU time | F evals/pixel | enclosures/pixel | hits | tiles live/tested by level |"
    );
    println!("|---|---|---|---|---|---|---|");
    for (((case, time), cpu), (picture, stats)) in
        cases.iter().zip(&medians).zip(&cpu_medians).zip(&last)
    {
        let pixels = f64::from(picture.width) * f64::from(picture.height);
        let tiles: Vec<String> = (stats.tiles.live.iter().zip(&stats.tiles.tested))
            .map(|(live, tested)| format!("{live}/{tested}"))
            .collect();
        println!(
            "| {} | {:.1} ms | {:.0} ms | {:.2} | {:.2} | {} | {} |",
            case.name,
            1e3 * time,
            1e3 * cpu,
            stats.evaluations as f64 / pixels,
            stats.enclosures as f64 / pixels,
            stats.hits,
            tiles.join(", "),
        );
    }
    // Case 0 is plain sampling, then each measure's walk and default.
    if cases.len() < 9 {
        return;
    }
    println!();
    for (pair, (name, ..)) in measures.iter().enumerate() {
        let (walk, default) = (1 + 2 * pair, 2 + 2 * pair);
        println!(
            "{}: default / walk = {:.3}x, CPU time {:.3}x, pictures {}",
            name,
            medians[default] / medians[walk],
            cpu_medians[default] / cpu_medians[walk],
            if last[walk].0 == last[default].0 {
                "equal"
            } else {
                "DIFFER"
            }
        );
    }
    println!(
        "plain / default = {:.2}x, certified / sampled = {:.2}x, retina / slice = {:.2}x; \
         default and plain pictures {}",
        medians[0] / medians[2],
        medians[4] / medians[2],
        medians[8] / medians[2],
        if last[0].0 == last[2].0 {
            "equal"
        } else {
            "DIFFER"
        }
    );
}
