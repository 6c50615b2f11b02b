//! The whole pipeline on generated scenes: the fuzzer's bytes are the
//! randomness of the scene generator (tests/common/scene_gen.rs), so
//! every input is a well-typed scene, and tests/common/pipeline.rs drives
//! it through check, gradient, the point, interval and gradient tapes
//! (interval containment), the generated Rust and WGSL (deterministic,
//! naga-valid) and a tiny CPU picture. The first byte picks the mode:
//! odd bytes mutate the scene's text into a (probably) wrong one, which
//! must only ever give sound diagnostics.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "../../tests/common/scene_gen.rs"]
#[allow(dead_code)]
mod scene_gen;

#[path = "../../tests/common/pipeline.rs"]
#[allow(dead_code)]
mod pipeline;

use pipeline::Effort;
use scene_gen::Bytes;

fuzz_target!(|bytes: &[u8]| {
    let Some((&mode, rest)) = bytes.split_first() else {
        return;
    };
    // The points and boxes: a hash of the input, so that a crash replays.
    let seed = rest.iter().fold(0xcbf2_9ce4_8422_2325_u64, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3)
    });
    if mode % 2 == 1 {
        let text = scene_gen::wrong_scene(&mut Bytes(rest));
        pipeline::check_wrong(&text);
        return;
    }
    let generated = scene_gen::scene(&mut Bytes(rest));
    let effort = Effort {
        boxes: 6,
        points: 4,
        ..Effort::default()
    };
    pipeline::drive(&generated, seed, effort);
});
