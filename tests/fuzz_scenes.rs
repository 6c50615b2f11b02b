//! Random well-typed scenes (tests/common/scene_gen.rs) through the whole
//! pipeline (tests/common/pipeline.rs): each checks clean, and its
//! fields, gradient, tapes, generated Rust and WGSL and a tiny CPU
//! picture hold up. The same generator and checks run coverage-guided in
//! `fuzz/` (docs/fuzzing.md); here a fixed set of seeds, so that a
//! failure reproduces with `FUZZ_SEED=N cargo test --test fuzz_scenes`.

#[path = "common/scene_gen.rs"]
#[allow(dead_code)]
mod scene_gen;

#[path = "common/pipeline.rs"]
#[allow(dead_code)]
mod pipeline;

use pipeline::{drive, Effort};
use scene_gen::{scene, SplitMix};

/// Scenes per run: about a minute of the test profile on two cores.
const CASES: u64 = 300;

/// Mutated scenes per run (each is only checked: cheap).
const WRONG_CASES: u64 = 2000;

fn run(seed: u64) -> usize {
    let generated = scene(&mut SplitMix(seed));
    drive(&generated, seed ^ 0x5eed, Effort::default())
}

#[test]
fn generated_scenes_survive_the_pipeline() {
    if let Some(n) = std::env::var("FUZZ_SURVEY")
        .ok()
        .and_then(|s| s.parse().ok())
    {
        return survey(n);
    }
    if let Some(seed) = std::env::var("FUZZ_SEED").ok().and_then(|s| s.parse().ok()) {
        eprintln!("{}", scene(&mut SplitMix(seed)).text);
        run(seed);
        return;
    }
    // FUZZ_CASES=N runs more (or fewer) seeds, for a longer soak.
    let cases = std::env::var("FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(CASES);
    let mut showing = 0;
    for seed in 0..cases {
        match std::panic::catch_unwind(|| run(seed)) {
            Ok(hits) => showing += usize::from(hits > 0),
            Err(panic) => {
                eprintln!("seed {seed} failed (rerun with FUZZ_SEED={seed})");
                std::panic::resume_unwind(panic);
            }
        }
    }
    // The pictures must show something often enough that shading,
    // bisection and highlights are exercised, not only misses.
    eprintln!("{showing} of {cases} pictures hit a surface");
    assert!(
        showing * 5 >= cases as usize,
        "only {showing} of {cases} pictures hit a surface"
    );
}

/// What the generator promises to cover, each at least once in the
/// scenes of the fixed seeds.
#[test]
fn the_generator_covers_the_language() {
    let mut text = String::new();
    for seed in 0..CASES {
        text.push_str(&scene(&mut SplitMix(seed)).text);
    }
    let mut wanted: Vec<String> = scene_gen::UNARY
        .iter()
        .chain(scene_gen::PLANES)
        .chain(scene_gen::SHAPE_NAMES)
        .chain(scene_gen::CSG_NAMES)
        .map(|name| format!("{name}("))
        .collect();
    wanted.iter_mut().for_each(|w| {
        if scene_gen::PLANES.contains(&&w[..w.len() - 1]) {
            *w = format!("rotation({}, ", &w[..w.len() - 1]);
        }
    });
    for fixed in [
        "min(", "max(", "clamp(", "atan2(", "dot(", "length(", ")^2", ")^-", ")^64", ")^65",
        ")^(1/3)", ")^n", ".0;", "let ", ".x", ".w", "{ let", "deg", "pi", "tau", "-> vec4",
        "-> float", ": vec4", ": float", "param ", " in [", "const ", "phong {", "rotate = ",
        "f(p)", "f(x, y, z, w)", "box([", "projection = orthographic", "projection = perspective",
        "fov = ", "height = ", "up = ", "over = ", "light point", "light directional",
        "render {", "tree_depth = ", "samples = ", "bisection = ", "= off", "shininess = ",
    ] {
        wanted.push(fixed.to_string());
    }
    let missing: Vec<&String> = wanted.iter().filter(|w| !text.contains(w.as_str())).collect();
    assert!(missing.is_empty(), "no generated scene has {missing:?}");
}

/// Deliberately wrong scenes (mutated generated ones) give sound
/// diagnostics and never panic.
#[test]
fn mutated_scenes_give_sound_diagnostics() {
    for seed in 0..WRONG_CASES {
        let text = scene_gen::wrong_scene(&mut SplitMix(seed));
        let outcome = std::panic::catch_unwind(|| pipeline::check_wrong(&text));
        if let Err(panic) = outcome {
            eprintln!("mutated seed {seed} failed:\n{text}");
            std::panic::resume_unwind(panic);
        }
    }
}

/// Running out of entropy (a fuzzer's short input) still gives a scene
/// that checks: every choice 0 is the smallest production.
#[test]
fn an_empty_input_gives_the_smallest_scene() {
    let generated = scene(&mut scene_gen::Bytes(&[]));
    drive(&generated, 0, Effort::default());
}

/// `FUZZ_SURVEY=N`: the first error of each of the first N seeds' scenes
/// that do not check (a generator's bugs, all at once).
fn survey(n: u64) {
    for seed in 0..n {
        let generated = scene(&mut SplitMix(seed));
        let checked = imp4::check::check_source("generated.imp4", &generated.text);
        if checked.has_errors() {
            let report = imp4::diagnostics::render(&checked.sources, &checked.problems);
            let first = report
                .lines()
                .find(|l| l.starts_with("error"))
                .unwrap_or("");
            let at = report
                .lines()
                .find(|l| l.contains(" │ ") && !l.trim_end().ends_with('│'))
                .unwrap_or("");
            eprintln!("seed {seed}: {first}\n    {}", &at[..at.len().min(300)]);
        }
    }
}
