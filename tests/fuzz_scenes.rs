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

fn run(seed: u64) {
    let generated = scene(&mut SplitMix(seed));
    drive(&generated, seed ^ 0x5eed, Effort::default());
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
        return run(seed);
    }
    for seed in 0..CASES {
        let outcome = std::panic::catch_unwind(|| run(seed));
        if let Err(panic) = outcome {
            eprintln!("seed {seed} failed (rerun with FUZZ_SEED={seed})");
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
