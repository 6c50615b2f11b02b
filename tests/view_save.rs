//! Saving the viewer's view (`imp4::view::save`): the saved scene checks
//! clean beside the original and fixes exactly the camera, params and
//! render size it was given; `imp4c` renders it to the saved PNG; the
//! files are numbered from 001, skipping taken numbers.

use std::collections::BTreeSet;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

use glam::{DMat4, DVec4};
use imp4::check::{check_file, check_source};
use imp4::ir::{Camera, Projection, Scene, ViewMode};
use imp4::render::engine::{Backend, Engine};
use imp4::render::image::png_bytes;
use imp4::render::{Frame, Overrides, Picture, Renderer};
use imp4::view::save::{
    next_free_paths, save_view, saved_scene_text, view_paths, SaveError, SavedMode, SavedView,
};

mod common;

/// The scene in `path`, which must check without any problem.
fn checked(path: &Path) -> Scene {
    let checked = check_file(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(
        checked.problems.is_empty(),
        "{}:\n{}",
        path.display(),
        common::rendered(&checked)
    );
    checked.scene.expect("a scene, not a library")
}

/// The rotation by `angle` in the plane of axes `a` and `b`.
fn rotation(a: usize, b: usize, angle: f64) -> DMat4 {
    let mut m = DMat4::IDENTITY;
    let (sin, cos) = angle.sin_cos();
    m.col_mut(a)[a] = cos;
    m.col_mut(a)[b] = sin;
    m.col_mut(b)[a] = -sin;
    m.col_mut(b)[b] = cos;
    m
}

/// The scene's camera orbited about `to` in two planes, `to` moved and
/// the projection widened, so that every number is an awkward f64.
fn turned(camera: &Camera) -> Camera {
    let turn = rotation(0, 3, 0.3) * rotation(1, 2, -0.45);
    let to = camera.to + DVec4::new(0.01, -0.02, 0.003, 0.0);
    Camera {
        from: to + turn * (camera.from - camera.to),
        to,
        up: turn * camera.up,
        over: turn * camera.over,
        projection: match camera.projection {
            Projection::Perspective { fov } => Projection::Perspective { fov: fov * 1.1 },
            Projection::Orthographic { height } => Projection::Orthographic {
                height: height * 0.93,
            },
        },
    }
}

/// Every param moved off its default, inside its range.
fn moved_params(scene: &Scene) -> Vec<f64> {
    scene
        .params
        .iter()
        .map(|p| match p.range {
            Some((lo, hi)) => lo + (hi - lo) * 0.37,
            None => p.default + 0.123,
        })
        .collect()
}

fn turned_view(scene: &Scene) -> SavedView {
    SavedView {
        camera: turned(&scene.default_look().camera),
        params: moved_params(scene),
        width: 203,
        height: 117,
        samples: None,
        tree_depth: None,
        exposure: None,
        mode: None,
    }
}

/// Checks that `saved` (a scene file) fixes `view` and keeps the rest of `original`.
fn assert_saved(saved: &Path, original: &Scene, view: &SavedView) {
    let scene = checked(saved);
    let name = saved.display();
    let (got, want) = (
        Frame::new(&scene.default_look().camera),
        Frame::new(&view.camera),
    );
    let close = |a: DVec4, b: DVec4| (a - b).abs().max_element() <= 1e-12;
    assert!(
        close(got.right, want.right)
            && close(got.up, want.up)
            && close(got.over, want.over)
            && close(got.back, want.back),
        "{name}: frame {got:?}, not {want:?}"
    );
    assert!(
        close(scene.default_look().camera.from, view.camera.from),
        "{name}: from"
    );
    assert_eq!(
        scene.default_look().camera.projection,
        view.camera.projection,
        "{name}"
    );

    let names = |s: &Scene| s.params.iter().map(|p| p.name.clone()).collect::<Vec<_>>();
    assert_eq!(names(&scene), names(original), "{name}: params");
    assert_eq!(scene.default_params(), view.params, "{name}: param values");
    for (p, q) in scene.params.iter().zip(&original.params) {
        assert_eq!(p.range, q.range, "{name}: the range of {}", p.name);
    }

    let mut render = original.render;
    render.width = view.width;
    render.height = view.height;
    render.samples = view.samples.unwrap_or(render.samples);
    render.tree_depth = view.tree_depth.unwrap_or(render.tree_depth);
    let mut volume = original.look(&view.params).unwrap().volume;
    match view.mode {
        None => {}
        Some(SavedMode::Slice) => render.view = ViewMode::Slice,
        Some(SavedMode::Volume {
            retina,
            yaw,
            pitch,
            opacity,
            depth_cue,
        }) => {
            render.view = ViewMode::Volume;
            render.retina = retina;
            render.depth_cue = depth_cue;
            (volume.yaw, volume.pitch, volume.opacity) = (yaw, pitch, opacity);
        }
    }
    assert_eq!(scene.render, render, "{name}: render settings");
    assert_eq!(
        scene.default_look().volume,
        volume,
        "{name}: the orbit and opacity"
    );

    // Params may drive the look: the saved defaults are the view's params.
    let (look, original_look) = (scene.default_look(), original.look(&view.params).unwrap());
    assert_eq!(look.lights, original_look.lights, "{name}: lights");
    assert_eq!(look.background, original_look.background, "{name}");
    assert_eq!(scene.surfaces.len(), original.surfaces.len(), "{name}");
    assert_eq!(look.materials, original_look.materials, "{name}: materials");
    assert_eq!(look.rotations, original_look.rotations, "{name}: rotations");
    for (s, t) in scene.surfaces.iter().zip(&original.surfaces) {
        assert_eq!(
            (&s.name, s.domain),
            (&t.name, t.domain),
            "{name}: surface {}",
            t.name
        );
        assert_eq!(
            s.field.size(),
            t.field.size(),
            "{name}: the field of {}",
            t.name
        );
    }
}

/// Writes `source` as `name` in `folder` and returns its path.
fn write(folder: &Path, name: &str, source: &str) -> PathBuf {
    let path = folder.join(name);
    fs::create_dir_all(path.parent().unwrap()).unwrap();
    fs::write(&path, source).unwrap();
    path
}

/// Saves `view` of the scene at `path` with a blank picture and checks the
/// saved scene; returns the saved text.
fn save_and_check(path: &Path, view: &SavedView) -> String {
    let source = fs::read_to_string(path).unwrap();
    let scene = checked(path);
    let picture = Picture::new(view.width, view.height, scene.default_look().background);
    let (png, imp4) = save_view(path, &source, &scene, view, &picture).unwrap();
    assert_eq!(png.parent(), path.parent());
    assert_eq!(fs::read(&png).unwrap(), png_bytes(&picture).unwrap());
    assert_saved(&imp4, &scene, view);
    fs::read_to_string(imp4).unwrap()
}

/// The first relative import of a scene, if any: the examples are copied
/// elsewhere to be saved, which only holds for the standard library.
fn relative_import(source: &str) -> Option<&str> {
    source
        .lines()
        .map(str::trim_start)
        .find(|line| line.starts_with("import \".") || line.starts_with("import \"/"))
}

#[test]
fn every_example_saves_a_scene_that_fixes_the_view() {
    let examples = common::imp4_files("examples");
    assert!(examples.len() >= 7);
    for example in examples {
        let original = common::root().join(&example);
        let source = fs::read_to_string(&original).unwrap();
        assert_eq!(relative_import(&source), None, "{example}");
        let folder = tempfile::tempdir().unwrap();
        let copy = write(
            folder.path(),
            original.file_name().unwrap().to_str().unwrap(),
            &source,
        );
        let scene = checked(&copy);
        // Turned and moved, then with the panel's settings, then unchanged.
        let mut view = turned_view(&scene);
        save_and_check(&copy, &view);
        view.samples = Some(scene.render.samples + 7);
        view.tree_depth = Some(3);
        save_and_check(&copy, &view);
        let unchanged = SavedView {
            camera: scene.default_look().camera,
            params: scene.default_params(),
            width: scene.render.width,
            height: scene.render.height,
            samples: None,
            tree_depth: None,
            exposure: None,
            mode: None,
        };
        let text = save_and_check(&copy, &unchanged);
        // Only the camera block and the render size are rewritten (and
        // tiger's camera is written just as the new one is).
        let first_difference = text.bytes().zip(source.bytes()).position(|(a, b)| a != b);
        let camera_at = source.find("\ncamera {").unwrap();
        assert!(first_difference.is_none_or(|d| d > camera_at), "{example}");
        let files: BTreeSet<_> = fs::read_dir(folder.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        let stem = copy.file_stem().unwrap().to_str().unwrap();
        let mut expected = BTreeSet::from([copy.file_name().unwrap().to_str().unwrap().into()]);
        for n in 1..=3 {
            expected.insert(format!("{stem}-view-00{n}.png"));
            expected.insert(format!("{stem}-view-00{n}.imp4"));
        }
        assert_eq!(files, expected, "{example}");
    }
}

const LIBRARY: &str = "\
// A library with a param of its own.
param bulge = 0.2 in [0, 0.5];
fn blob(p: vec4, radius: float) -> float {
    (dot(p, p) - radius^2) / (2 * radius) - bulge * p.x^2
}
";

const IMPORTING: &str = "\
import \"shapes\";
import \"./lib/blob.imp4\";

param radius = 0.8 in [0.3, 1.2];

surface blob {
    f(p) = blob(p, radius);
    domain = box(-2, 2);
}

camera { from = (0, 0, 0, 4); to = (0, 0, 0, 0); } // one line

light point { position = (3, 3, 3, 3); }
";

#[test]
fn relative_imports_resolve_beside_the_original() {
    let folder = tempfile::tempdir().unwrap();
    write(folder.path(), "lib/blob.imp4", LIBRARY);
    let path = write(folder.path(), "scene.imp4", IMPORTING);
    let scene = checked(&path);
    assert_eq!(scene.params.len(), 2);
    let radius = scene.param_id("radius").unwrap().index();
    let mut view = turned_view(&scene);
    // The imported param keeps its default; the scene's own one moves.
    view.params = scene.default_params();
    view.params[radius] = 1.0 / 3.0;
    let text = save_and_check(&path, &view);
    assert!(text.contains("param radius = 0.3333333333333333 in [0.3, 1.2];"));
    assert!(text.contains("} // one line\n"), "{text}");
    // No render block: one is appended.
    assert!(
        text.ends_with("render {\n    width = 203;\n    height = 117;\n}\n"),
        "{text}"
    );
}

#[test]
fn a_changed_imported_param_is_refused_and_nothing_is_written() {
    let folder = tempfile::tempdir().unwrap();
    write(folder.path(), "lib/blob.imp4", LIBRARY);
    let path = write(folder.path(), "scene.imp4", IMPORTING);
    let scene = checked(&path);
    let view = turned_view(&scene);
    assert_eq!(
        saved_scene_text(IMPORTING, &scene, &view),
        Err(SaveError::ImportedParam {
            name: "bulge".into()
        })
    );
    let picture = Picture::new(view.width, view.height, scene.default_look().background);
    let error = save_view(&path, IMPORTING, &scene, &view, &picture).unwrap_err();
    assert_eq!(error.kind(), std::io::ErrorKind::InvalidInput);
    assert!(error
        .to_string()
        .contains("`bulge` is defined in an imported file"));
    assert_eq!(fs::read_dir(folder.path()).unwrap().count(), 2);
}

#[test]
fn a_scene_without_a_camera_block_gets_one() {
    let with_camera = "\
import \"shapes\";
surface s { f(p) = hypersphere(p, 1); domain = box(-2, 2); }
camera { from = (0, 0, 0, 5); to = (0, 0, 0, 0); }
light point { position = (3, 3, 3, 3); }
render { samples = 30; } // no size";
    let checked = check_source("camera.imp4", with_camera);
    let scene = checked.scene.expect("the scene checks");
    let source = with_camera.replace("camera { from = (0, 0, 0, 5); to = (0, 0, 0, 0); }\n", "");
    let view = turned_view(&scene);
    let text = saved_scene_text(&source, &scene, &view).unwrap();
    assert!(text.contains("render { samples = 30; width = 203; height = 117; } // no size\n"));
    assert!(
        text.contains("// no size\n\ncamera {\n    from = ("),
        "{text}"
    );
    let folder = tempfile::tempdir().unwrap();
    assert_saved(&write(folder.path(), "saved.imp4", &text), &scene, &view);
}

#[test]
fn an_orthographic_camera_keeps_its_projection_and_a_perspective_one_may_turn_orthographic() {
    let source = fs::read_to_string(common::root().join("examples/spheritorus.imp4")).unwrap();
    let folder = tempfile::tempdir().unwrap();
    let path = write(folder.path(), "spheritorus.imp4", &source);
    let scene = checked(&path);
    let view = turned_view(&scene);
    let text = save_and_check(&path, &view);
    assert!(
        text.contains("projection = orthographic;\n    height = 3.162"),
        "{text}"
    );

    let path = write(
        folder.path(),
        "tiger.imp4",
        &fs::read_to_string(common::root().join("examples/tiger.imp4")).unwrap(),
    );
    let scene = checked(&path);
    let mut view = turned_view(&scene);
    view.camera.projection = Projection::Orthographic { height: 2.5 };
    let text = save_and_check(&path, &view);
    assert!(
        text.contains("projection = orthographic;\n    height = 2.5;\n}"),
        "{text}"
    );
}

#[test]
fn values_the_checker_would_refuse_are_errors() {
    let path = common::root().join("examples/tiger.imp4");
    let source = fs::read_to_string(&path).unwrap();
    let scene = checked(&path);
    let view = turned_view(&scene);
    let refused = |change: &dyn Fn(&mut SavedView)| {
        let mut view = view.clone();
        change(&mut view);
        saved_scene_text(&source, &scene, &view).unwrap_err()
    };
    assert!(matches!(
        refused(&|v| v.params[0] = 2.0),
        SaveError::OutOfRange { what, .. } if what == "param `r`"
    ));
    assert!(matches!(
        refused(&|v| v.params[0] = f64::NAN),
        SaveError::NotFinite { .. }
    ));
    assert!(matches!(
        refused(&|v| {
            v.params.pop();
        }),
        SaveError::ParamCount {
            expected: 1,
            found: 0
        }
    ));
    assert!(matches!(
        refused(&|v| v.width = 0),
        SaveError::OutOfRange { .. }
    ));
    assert!(matches!(
        refused(&|v| v.tree_depth = Some(11)),
        SaveError::OutOfRange { .. }
    ));
    assert!(matches!(
        refused(&|v| v.camera.projection = Projection::Perspective { fov: 4.0 }),
        SaveError::OutOfRange { .. }
    ));
    assert!(matches!(
        refused(&|v| v.camera.from.x = f64::INFINITY),
        SaveError::NotFinite { .. }
    ));
    let broken = source.replace("camera {", "camera {{");
    assert_eq!(
        saved_scene_text(&broken, &scene, &view),
        Err(SaveError::Syntax)
    );
    let renamed = source.replace("param r", "param q");
    assert_eq!(
        saved_scene_text(&renamed, &scene, &view),
        Err(SaveError::UnknownParam { name: "q".into() })
    );
}

#[test]
fn tiger_saved_text_snapshot() {
    let path = common::root().join("examples/tiger.imp4");
    let source = fs::read_to_string(&path).unwrap();
    let scene = checked(&path);
    let mut view = turned_view(&scene);
    view.samples = Some(200);
    insta::assert_snapshot!(saved_scene_text(&source, &scene, &view).unwrap());
}

/// The contract end to end: the saved PNG is what `imp4c` renders from the
/// saved scene.
#[test]
fn imp4c_reproduces_the_saved_png() {
    let folder = tempfile::tempdir().unwrap();
    let source = fs::read_to_string(common::root().join("examples/tiger.imp4")).unwrap();
    let path = write(folder.path(), "tiger.imp4", &source);
    let scene = checked(&path);
    let view = SavedView {
        width: 48,
        height: 36,
        samples: Some(40),
        tree_depth: Some(3),
        ..turned_view(&scene)
    };
    let overrides = Overrides {
        width: Some(view.width),
        height: Some(view.height),
        tree_depth: view.tree_depth,
        samples: view.samples,
        ..Overrides::default()
    };
    let mut renderer = Renderer::new(&scene, view.params.clone(), overrides).unwrap();
    renderer.set_view(&view.camera, view.width, view.height);
    let (picture, stats) = renderer.render_cpu(&|| ());
    assert!(stats.hits > 0, "the turned tiger is in view");
    let (png, imp4) = save_view(&path, &source, &scene, &view, &picture).unwrap();
    assert_imp4c_reproduces(&imp4, &png, folder.path());
}

/// `imp4c IMP4` on the CPU writes, in `folder`, the very bytes of `png`.
fn assert_imp4c_reproduces(imp4: &Path, png: &Path, folder: &Path) {
    let out = folder.join("again.png");
    let output = Command::new(env!("CARGO_BIN_EXE_imp4c"))
        .args([imp4.as_os_str(), "-o".as_ref(), out.as_os_str()])
        .args(["--backend", "cpu"])
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    assert_eq!(fs::read(out).unwrap(), fs::read(png).unwrap());
}

/// The volume view end to end: the saved scene says `view = volume`, the
/// retina side, the orbit, the opacity and the depth cue, and `imp4c`
/// composites the same PNG from it, at the scene's own opacity and depth
/// cue and at the viewer's (set on the engine after the first picture, as
/// the viewer's worker sets them).
#[test]
fn imp4c_reproduces_a_saved_volume_view() {
    let folder = tempfile::tempdir().unwrap();
    let source = fs::read_to_string(common::root().join("examples/tiger.imp4")).unwrap();
    let path = write(folder.path(), "tiger.imp4", &source);
    let scene = checked(&path);
    assert!(!scene.render.depth_cue, "the tiger's own depth cue is off");
    let scene_opacity = scene.default_look().volume.opacity;
    let (yaw, pitch) = (-0.7, 0.4321);
    let volume = |opacity, depth_cue| SavedView {
        width: 40,
        height: 30,
        samples: Some(40),
        tree_depth: Some(3),
        mode: Some(SavedMode::Volume {
            retina: 12,
            yaw,
            pitch,
            opacity,
            depth_cue,
        }),
        ..turned_view(&scene)
    };
    let overrides = Overrides {
        tree_depth: Some(3),
        samples: Some(40),
        view: Some(ViewMode::Volume),
        retina: Some(12),
        orbit: Some((yaw, pitch)),
        ..Overrides::default()
    };
    let params = moved_params(&scene);
    let mut engine = Engine::new(&scene, params, overrides, Backend::Cpu).unwrap();
    let mut pictures = Vec::new();
    // An awkward f64 of the log slider's kind, and the cue turned on.
    for (opacity, depth_cue) in [(scene_opacity, false), (0.0123456789, true)] {
        let view = volume(opacity, depth_cue);
        let overrides = Overrides {
            opacity: Some(opacity),
            depth_cue: Some(depth_cue),
            ..*engine.overrides()
        };
        engine.set_overrides(overrides).unwrap();
        let picture = engine
            .render(&view.camera, view.width, view.height, &|_| {})
            .unwrap();
        let (png, imp4) = save_view(&path, &source, &scene, &view, &picture).unwrap();
        assert_saved(&imp4, &scene, &view);
        let text = fs::read_to_string(&imp4).unwrap();
        assert!(
            text.contains("view = volume;") && text.contains("retina = 12;"),
            "{text}"
        );
        assert!(text.contains("orbit = (-40.1"), "{text}");
        let cue = if depth_cue { "on" } else { "off" };
        assert!(text.contains(&format!("depth_cue = {cue};")), "{text}");
        assert_imp4c_reproduces(&imp4, &png, folder.path());
        pictures.push(picture);
    }
    assert!(
        fs::read_to_string(folder.path().join("tiger-view-002.imp4"))
            .unwrap()
            .contains("opacity = 0.0123456789;"),
        "the opacity is written as it reads back"
    );
    assert_ne!(
        png_bytes(&pictures[0]).unwrap(),
        png_bytes(&pictures[1]).unwrap(),
        "the opacity and the cue change the picture"
    );
}

#[test]
fn a_volume_scene_seen_as_a_slice_saves_view_slice_and_a_bad_orbit_or_opacity_is_refused() {
    let source = fs::read_to_string(common::root().join("examples/hypersphere.imp4"))
        .unwrap()
        .replacen("render {", "render { view = volume; retina = 8;", 1);
    let folder = tempfile::tempdir().unwrap();
    let path = write(folder.path(), "ball.imp4", &source);
    let scene = checked(&path);
    let view = SavedView {
        mode: Some(SavedMode::Slice),
        ..turned_view(&scene)
    };
    let text = save_and_check(&path, &view);
    assert!(text.contains("view = slice;"), "{text}");
    let volume = |pitch, opacity| SavedView {
        mode: Some(SavedMode::Volume {
            retina: 8,
            yaw: 0.0,
            pitch,
            opacity,
            depth_cue: false,
        }),
        ..turned_view(&scene)
    };
    for (pitch, opacity) in [
        (std::f64::consts::FRAC_PI_2, 0.1),
        (0.0, 1.5),
        (0.0, f64::NAN),
    ] {
        assert!(matches!(
            saved_scene_text(&source, &scene, &volume(pitch, opacity)),
            Err(SaveError::OutOfRange { .. })
        ));
    }
}

/// The panel's exposure is saved as `render { exposure }`, from which
/// `imp4c` writes the same PNG; one outside the settings table's range is
/// refused.
#[test]
fn imp4c_reproduces_a_saved_exposure_and_a_bad_one_is_refused() {
    let folder = tempfile::tempdir().unwrap();
    let source = fs::read_to_string(common::root().join("examples/tiger.imp4")).unwrap();
    let path = write(folder.path(), "tiger.imp4", &source);
    let scene = checked(&path);
    let view = SavedView {
        width: 40,
        height: 30,
        samples: Some(40),
        tree_depth: Some(3),
        exposure: Some(1.25),
        ..turned_view(&scene)
    };
    let overrides = Overrides {
        samples: view.samples,
        tree_depth: view.tree_depth,
        exposure: view.exposure,
        ..Overrides::default()
    };
    let mut engine = Engine::new(&scene, view.params.clone(), overrides, Backend::Cpu).unwrap();
    let picture = engine
        .render(&view.camera, view.width, view.height, &|_| {})
        .unwrap();
    let (png, imp4) = save_view(&path, &source, &scene, &view, &picture).unwrap();
    let text = fs::read_to_string(&imp4).unwrap();
    assert!(text.contains("exposure = 1.25;"), "{text}");
    assert_imp4c_reproduces(&imp4, &png, folder.path());
    for stops in [16.5, f64::NAN] {
        let bad = SavedView {
            exposure: Some(stops),
            ..turned_view(&scene)
        };
        assert!(matches!(
            saved_scene_text(&source, &scene, &bad),
            Err(SaveError::OutOfRange { .. })
        ));
    }
}

fn file_names(folder: &Path) -> Vec<String> {
    let mut names: Vec<String> = fs::read_dir(folder)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    names
}

#[test]
fn numbering_starts_at_001_skips_taken_numbers_and_goes_past_999() {
    let folder = tempfile::tempdir().unwrap();
    let scene = folder.path().join("my.scene.imp4");
    let name = |n: u32| {
        let (png, imp4) = view_paths(&scene, n).unwrap();
        let file = |p: PathBuf| p.file_name().unwrap().to_str().unwrap().to_string();
        (file(png), file(imp4))
    };
    assert_eq!(
        name(1),
        (
            "my.scene-view-001.png".into(),
            "my.scene-view-001.imp4".into()
        )
    );
    assert_eq!(name(1000).0, "my.scene-view-1000.png");
    let next = || next_free_paths(&scene).unwrap();
    assert_eq!(next(), view_paths(&scene, 1).unwrap());
    // A number is taken when either of its files exists.
    fs::write(folder.path().join(name(1).0), "").unwrap();
    fs::write(folder.path().join(name(2).1), "").unwrap();
    assert_eq!(next(), view_paths(&scene, 3).unwrap());
    for n in 3..=999 {
        fs::write(folder.path().join(name(n).0), "").unwrap();
    }
    assert_eq!(next(), view_paths(&scene, 1000).unwrap());
    // The first free number, not one past the largest.
    fs::remove_file(folder.path().join(name(2).1)).unwrap();
    assert_eq!(next(), view_paths(&scene, 2).unwrap());

    // A bare file name saves in the current folder's terms.
    assert_eq!(
        view_paths(Path::new("tiger.imp4"), 7).unwrap(),
        ("tiger-view-007.png".into(), "tiger-view-007.imp4".into())
    );
    assert!(view_paths(Path::new(".."), 1).is_err());
}

#[cfg(unix)]
#[test]
fn a_dangling_link_takes_its_number() {
    let folder = tempfile::tempdir().unwrap();
    let scene = folder.path().join("s.imp4");
    let (_, imp4) = view_paths(&scene, 1).unwrap();
    std::os::unix::fs::symlink(folder.path().join("nowhere"), imp4).unwrap();
    assert_eq!(
        next_free_paths(&scene).unwrap(),
        view_paths(&scene, 2).unwrap()
    );
}

#[test]
fn saves_at_once_take_different_numbers() {
    let folder = tempfile::tempdir().unwrap();
    let source = fs::read_to_string(common::root().join("examples/hypersphere.imp4")).unwrap();
    let path = write(folder.path(), "ball.imp4", &source);
    let scene = checked(&path);
    let view = SavedView {
        width: 4,
        height: 3,
        ..turned_view(&scene)
    };
    let picture = Picture::new(4, 3, scene.default_look().background);
    let saved: Vec<(PathBuf, PathBuf)> = std::thread::scope(|s| {
        let savers: Vec<_> = (0..8)
            .map(|_| s.spawn(|| save_view(&path, &source, &scene, &view, &picture).unwrap()))
            .collect();
        savers.into_iter().map(|t| t.join().unwrap()).collect()
    });
    let numbers: BTreeSet<_> = saved.iter().map(|(png, _)| png.clone()).collect();
    assert_eq!(numbers.len(), 8);
    let mut expected = vec!["ball.imp4".to_string()];
    for n in 1..=8 {
        expected.push(format!("ball-view-00{n}.imp4"));
        expected.push(format!("ball-view-00{n}.png"));
    }
    expected.sort();
    assert_eq!(file_names(folder.path()), expected);
    for (_, imp4) in &saved {
        assert_saved(imp4, &scene, &view);
    }
}

#[test]
fn a_picture_of_another_size_is_refused() {
    let folder = tempfile::tempdir().unwrap();
    let source = fs::read_to_string(common::root().join("examples/hypersphere.imp4")).unwrap();
    let path = write(folder.path(), "ball.imp4", &source);
    let scene = checked(&path);
    let view = turned_view(&scene);
    let picture = Picture::new(10, 10, scene.default_look().background);
    let error = save_view(&path, &source, &scene, &view, &picture).unwrap_err();
    assert_eq!(error.kind(), std::io::ErrorKind::InvalidInput);
    assert_eq!(file_names(folder.path()), ["ball.imp4"]);
}
