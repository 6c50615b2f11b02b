//! The generated WGSL: every example, stdlib shape and builtin validates
//! with naga (no GPU needed), and the examples' generated parts are
//! snapshots, reviewed as diffs (`cargo insta review`).

mod common;

use imp4::codegen::wgsl::{emit_scene_part, emit_wgsl, validate};

use common::{check_relative, imp4_files};

fn scenes() -> Vec<String> {
    let mut files = imp4_files("examples");
    files.extend(imp4_files("tests/scenes"));
    files
}

#[test]
fn every_shader_validates() {
    let files = scenes();
    assert!(files.len() >= 9);
    for file in files {
        let scene = check_relative(&file).scene.expect("the scene checks");
        let shader = emit_wgsl(&scene, None);
        if let Err(invalid) = validate(&shader) {
            panic!("{file}: {invalid}");
        }
    }
}

#[test]
fn generated_parts_of_the_examples() {
    for file in imp4_files("examples") {
        let scene = check_relative(&file).scene.expect("the example checks");
        let name = file
            .trim_start_matches("examples/")
            .trim_end_matches(".imp4");
        insta::assert_snapshot!(
            format!("wgsl_{name}"),
            emit_scene_part(&scene, Some(std::path::Path::new(&file)))
        );
    }
}
