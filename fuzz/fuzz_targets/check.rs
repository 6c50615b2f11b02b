//! The whole front end (lexer, parser, imports of the embedded stdlib,
//! names, types, inlining) on arbitrary text: it never panics, a scene
//! comes back only without errors, every diagnostic's spans lie inside
//! their files, and the report renders as text and as JSON.
#![no_main]

use libfuzzer_sys::fuzz_target;

// pipeline.rs drives generated scenes too, and names the generator.
#[path = "../../tests/common/scene_gen.rs"]
#[allow(dead_code)]
mod scene_gen;

#[path = "../../tests/common/pipeline.rs"]
#[allow(dead_code)]
mod pipeline;

fuzz_target!(|bytes: &[u8]| {
    let text = String::from_utf8_lossy(bytes);
    // Relative imports would read whatever lies around the current folder;
    // `./` imports of missing files are still fuzzed.
    if text.contains("..") {
        return;
    }
    pipeline::enter_empty_folder();
    let checked = imp4::check::check_source("fuzz.imp4", &text);
    pipeline::assert_diagnostics_sound(&checked);
});
