//! The generated WGSL: every example, stdlib shape and builtin validates
//! with naga (no GPU needed), in both modules (all pipelines', and the
//! sampled pipelines' without interval code), and the examples' generated parts are
//! snapshots, reviewed as diffs (`cargo insta review`).

mod common;

use imp4::codegen::wgsl::{emit_sampled_wgsl, emit_scene_part, emit_wgsl, validate};
use imp4::render::rules::wgsl_options;

use common::{check_relative, imp4_files};
use imp4::check::check_source;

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
        let sampled = emit_sampled_wgsl(&scene, &wgsl_options());
        for shader in [emit_wgsl(&scene, None, &wgsl_options()), sampled.clone()] {
            if let Err(invalid) = validate(&shader) {
                panic!("{file}: {invalid}");
            }
        }
        // The sampled pipelines' module has no interval code.
        assert!(
            !sampled.contains("fn field_interval") && !sampled.contains("fn iv_"),
            "{file}"
        );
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
            emit_scene_part(&scene, Some(std::path::Path::new(&file)), &wgsl_options())
        );
    }
}

/// Changing params, the camera, lights, materials, rotations or render
/// settings needs no new shader: only the fields and the number of
/// surfaces and lights are compiled in. So a param may drive any of them.
#[test]
fn the_shader_depends_only_on_the_fields() {
    let tiger = std::fs::read_to_string(common::root().join("examples/tiger.imp4")).unwrap();
    let scene = check_source("tiger.imp4", &tiger)
        .scene
        .expect("the example checks");
    let mut driven = tiger.clone();
    for (from, to) in [
        (
            "param r = 0.4 in [0.1, 0.9];",
            "param r = 0.2 in [0.1, 0.9]; param turn = 0 in [0, 360];",
        ),
        (
            "from = (0, 0, 0, 5)",
            "from = (0, 0, turn / 360, 5 + turn / 100)",
        ),
        (
            "color = rgb(0.95, 0.55, 0.15)",
            "color = rgb(0.5, turn / 360, 0.15)",
        ),
        ("ks = 0.4", "ks = turn / 720"),
        ("rotation(xw, 30deg)", "rotation(xw, turn * 1deg)"),
        ("position = (4, 4, 4, 4)", "position = (4, 4, 4, turn)"),
        (
            "background = rgb(0.05, 0.05, 0.08)",
            "background = rgb(0.05, turn / 360, 1)",
        ),
        ("samples = 96", "samples = 12"),
        ("tree_depth = 6", "tree_depth = 2"),
    ] {
        assert!(driven.contains(from), "{from}");
        driven = driven.replace(from, to);
    }
    let checked = check_source("tiger.imp4", &driven);
    let report = common::rendered(&checked);
    let changed = checked.scene.unwrap_or_else(|| panic!("{report}"));
    assert_eq!(
        emit_wgsl(&changed, None, &wgsl_options()),
        emit_wgsl(&scene, None, &wgsl_options())
    );
}
