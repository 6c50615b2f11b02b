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

/// Changing params, the camera, lights, materials, rotations or render
/// settings needs no new shader: only the fields and the number of
/// surfaces and lights are compiled in.
#[test]
fn the_shader_depends_only_on_the_fields() {
    let scene = check_relative("examples/tiger.imp4")
        .scene
        .expect("the example checks");
    let mut changed = scene.clone();
    for param in &mut changed.params {
        param.default *= 0.5;
    }
    changed.camera.from *= 2.0;
    changed.lights.reverse();
    for surface in &mut changed.surfaces {
        surface.material.kd = 0.25;
        surface.rotate = surface.rotate.transpose();
        surface.domain.hi *= 1.5;
    }
    changed.render.samples += 7;
    changed.render.tree_depth = 2;
    changed.render.background = glam::DVec3::ONE;
    assert_eq!(emit_wgsl(&changed, None), emit_wgsl(&scene, None));
}
