//! `render { exposure = STOPS; }` and `imp4c --exposure STOPS`: the
//! picture's linear colours scaled by 2^STOPS on either view, the depths
//! untouched, and values outside the settings table's limits refused by
//! the checker, the flag and `Overrides::set` alike.

mod common;

use std::process::Command;

use imp4::ir::settings::Input;
use imp4::render::engine::Progress;
use imp4::render::{Backend, Engine, Overrides, Picture};

use common::scene_of;

const GLOME: &str = "surface s { f(p) = length(p) - 1; domain = box(-2, 2); }
camera { from = (0, 0, 0, 4); to = (0, 0, 0, 0); }
light point { position = (2, 3, 1, 5); }
";

/// The glome with `settings` in its render block.
fn glome(settings: &str) -> String {
    format!("{GLOME}render {{ width = 40; height = 30; {settings} }}\n")
}

fn render(text: &str, overrides: Overrides) -> Picture {
    let scene = scene_of(text);
    let mut engine = Engine::new(&scene, scene.default_params(), overrides, Backend::Cpu).unwrap();
    let camera = engine.look().camera;
    engine.render(&camera, 40, 30, &|_: Progress| ()).unwrap()
}

#[test]
fn one_stop_doubles_every_linear_colour_and_keeps_the_depths() {
    for view in ["slice", "volume"] {
        let text = glome(&format!("view = {view}; retina = 8;"));
        let plain = render(&text, Overrides::default());
        let mut brighter = Overrides::default();
        brighter.set("exposure", &Input::Number(1.0)).unwrap();
        let exposed = render(&text, brighter);
        assert_eq!(exposed.depth, plain.depth, "{view}");
        assert!(
            plain.color.iter().any(|c| c.max_element() > 0.05),
            "{view}: a lit picture"
        );
        for (a, b) in exposed.color.iter().zip(&plain.color) {
            assert_eq!(*a, *b * 2.0, "{view}");
        }
        let written = glome(&format!("view = {view}; retina = 8; exposure = 1;"));
        assert_eq!(
            render(&written, Overrides::default()),
            exposed,
            "{view}: the scene's own"
        );
    }
}

#[test]
fn an_exposure_outside_the_limits_is_refused_everywhere() {
    let checked = imp4::check::check_source("scene.imp4", &glome("exposure = 17;"));
    let report = common::rendered(&checked);
    assert!(report.contains("exposure must be in [-16, 16]"), "{report}");

    let error = Overrides::default()
        .set("exposure", &Input::Number(-20.0))
        .unwrap_err();
    assert_eq!(
        error.to_string(),
        "exposure must be in [-16, 16]; this is -20"
    );

    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("glome.imp4");
    std::fs::write(&scene, glome("")).unwrap();
    let output = Command::new(env!("CARGO_BIN_EXE_imp4c"))
        .arg(&scene)
        .args(["--exposure", "20", "-o"])
        .arg(dir.path().join("out.png"))
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("--exposure 20: exposure must be in [-16, 16]; this is 20"),
        "{stderr}"
    );
    assert!(!dir.path().join("out.png").exists());
}
