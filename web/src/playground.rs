//! The playground's session: the last good scene, its engine and the
//! viewer's state, as the page's worker drives them (`lib.rs` binds them
//! to JavaScript).
//!
//! In: scene text (the editor, a link, an example), the user's drags,
//! wheel and keys in the viewer's terms ([`Input`]), params and settings
//! by name. Out: the diagnostics as `imp4 check --format json` prints them
//! ([`to_json`], the same code), pictures as 8-bit sRGB (RGBA for the
//! canvas, PNG as imp4c writes it), the scene spliced with the view as the
//! viewer's F12 saves it ([`saved_scene_text`]), and the state the page
//! shows.
//!
//! What holds:
//! - A text with errors keeps the last good scene, view and picture.
//! - Every input goes through the viewer's own [`ViewState`], so drags,
//!   the wheel, PageUp/PageDown and R have its signs and rates
//!   (docs/language.md section 17), and the camera follows the look at
//!   the current params as the viewer's does.
//! - The engine renders on the CPU here (rayon runs on the calling
//!   thread in wasm) and builds trees blocking, on the calling thread:
//!   the browser has no build thread. The page bounds a call's time by
//!   running it in a worker it can stop.

use imp4::check::check_source;
use imp4::diagnostics::{to_json, JsonDiagnostic, Problem};
use imp4::ir::settings::Input as SettingInput;
use imp4::ir::{Look, Scene, ViewMode};
use imp4::render::image::{png_bytes, srgb8_pixel};
use imp4::render::{Backend, Engine, Overrides, Picture};
use imp4::view::save::{saved_scene_text, SavedView};
use imp4::view::state::{DragKind, Input, ViewState};
use serde::Serialize;

/// The name diagnostics give the page's scene.
pub const SCENE_NAME: &str = "scene.imp4";

/// What checking a text gave: `ok` when it has no errors and draws a
/// scene, which is then the current one.
#[derive(Serialize)]
pub struct Checked {
    pub ok: bool,
    pub diagnostics: Vec<JsonDiagnostic>,
    /// Why a scene that checked clean cannot be drawn (a tree past its
    /// budget), or that the text holds no scene.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

/// A param as the page's slider shows it.
#[derive(Serialize)]
pub struct Slider {
    pub name: String,
    pub value: f64,
    pub min: f64,
    pub max: f64,
}

/// What the page's status line and `imp4.state()` read.
#[derive(Serialize)]
pub struct Status {
    /// `slice` or `volume`.
    pub view: &'static str,
    pub params: Vec<Slider>,
    /// The engine's backend, as the viewer's panel names it.
    pub backend: String,
    /// The engine's notes since the last call (a GPU fallback, say).
    pub notes: Vec<String>,
    /// The scene's render size.
    pub width: u32,
    pub height: u32,
}

/// One drawable scene.
struct Current {
    text: String,
    scene: Scene,
    state: ViewState,
    /// The look at the state's params, whose camera is the state's home.
    look: Look,
    engine: Engine,
    /// Settings set by name ([`Playground::set`]) that are not the state's.
    overrides: Overrides,
}

#[derive(Default)]
pub struct Playground {
    current: Option<Current>,
}

impl Playground {
    pub fn new() -> Playground {
        Playground::default()
    }

    /// Checks `text`; when it draws, it becomes the current scene, with
    /// the current view kept (as the viewer keeps it on a reload) when
    /// `keep_view`, else the scene's own.
    pub fn set_scene(&mut self, text: &str, keep_view: bool) -> Checked {
        let checked = check_source(SCENE_NAME, text);
        let diagnostics = to_json(&checked.sources, &checked.problems);
        let Some(scene) = checked.scene else {
            let error = (!checked.has_errors()).then(|| "the text holds no scene".to_string());
            return Checked {
                ok: false,
                diagnostics,
                error,
            };
        };
        let state = match (&self.current, keep_view) {
            (Some(current), true) => current.state.reloaded(&scene),
            _ => ViewState::new(&scene),
        };
        match Current::new(text, scene, state) {
            Ok(current) => {
                self.current = Some(current);
                Checked {
                    ok: true,
                    diagnostics,
                    error: None,
                }
            }
            Err(error) => Checked {
                ok: false,
                diagnostics,
                error: Some(error),
            },
        }
    }

    /// Whether a scene is up.
    pub fn ready(&self) -> bool {
        self.current.is_some()
    }

    /// The current scene's picture at `width` x `height`, as 8-bit sRGB
    /// RGBA rows, top first (a canvas's `ImageData`).
    pub fn render_rgba(&mut self, width: u32, height: u32) -> Result<Vec<u8>, String> {
        let picture = self.current_mut()?.render(width, height)?;
        Ok(picture
            .color
            .iter()
            .flat_map(|&c| {
                let [r, g, b] = srgb8_pixel(c);
                [r, g, b, 255]
            })
            .collect())
    }

    /// The current scene's picture at `width` x `height` as a PNG, the
    /// bytes imp4c's encoder makes of it.
    pub fn render_png(&mut self, width: u32, height: u32) -> Result<Vec<u8>, String> {
        let picture = self.current_mut()?.render(width, height)?;
        png_bytes(&picture).map_err(|e| format!("cannot encode the PNG: {e}"))
    }

    /// A viewer input: a drag (`orbit`, `turn4` or `cube`, in CSS pixels,
    /// dy down), wheel notches, hyperplane steps, `reset` or `toggle_view`.
    pub fn input(&mut self, input: Input) -> Result<(), String> {
        let current = self.current_mut()?;
        current.state.apply(input);
        current.follow_params()
    }

    /// Sets a param by name, or else a render setting by its name in the
    /// settings table (`samples`, `view`, ...), checked as imp4c's flags are.
    pub fn set(&mut self, name: &str, value: SettingInput) -> Result<(), String> {
        let current = self.current_mut()?;
        if let Some(id) = current.scene.param_id(name) {
            let SettingInput::Number(value) = value else {
                return Err(format!("param `{name}` takes a number"));
            };
            let param = &current.scene.params[id.index()];
            if let Some((lo, hi)) = param.range {
                if !(lo..=hi).contains(&value) {
                    return Err(format!(
                        "param `{name}` is {value}, outside its range {lo}..{hi}"
                    ));
                }
            }
            if !value.is_finite() {
                return Err(format!("param `{name}` must be finite"));
            }
            let old = current.state.clone();
            current.state.apply(Input::SetParam {
                index: id.index(),
                value,
            });
            return current.follow_params().inspect_err(|_| current.state = old);
        }
        match name {
            "view" => {
                let view = match value {
                    SettingInput::Word(word) if word == "slice" => ViewMode::Slice,
                    SettingInput::Word(word) if word == "volume" => ViewMode::Volume,
                    _ => return Err("view is `slice` or `volume`".into()),
                };
                current.state.apply(Input::SetView(view));
                Ok(())
            }
            _ => {
                let mut overrides = current.overrides;
                overrides.set(name, &value).map_err(|e| e.to_string())?;
                current.overrides = overrides;
                Ok(())
            }
        }
    }

    /// The state the page shows.
    pub fn status(&mut self) -> Result<Status, String> {
        let current = self.current_mut()?;
        let settings = current.overrides.settings(&current.scene.render);
        Ok(Status {
            view: match current.state.view {
                ViewMode::Slice => "slice",
                ViewMode::Volume => "volume",
            },
            params: current
                .state
                .params
                .iter()
                .map(|p| Slider {
                    name: p.name.clone(),
                    value: p.value,
                    min: p.range.0,
                    max: p.range.1,
                })
                .collect(),
            backend: current.engine.active().to_string(),
            notes: current.engine.take_notes(),
            width: settings.width,
            height: settings.height,
        })
    }

    /// The current scene's text with the current camera, params and view
    /// spliced in, as the viewer's F12 saves it: a scene that imp4c
    /// renders to the page's picture at the scene's size.
    pub fn saved_scene(&self) -> Result<String, String> {
        let current = self.current()?;
        let settings = current.overrides.settings(&current.scene.render);
        let shown = SavedView::of(
            &current.state,
            current.scene.render.view,
            settings.width,
            settings.height,
        );
        // The page's own settings (imp4.set) come before the state's.
        let view = SavedView {
            samples: current.overrides.samples.or(shown.samples),
            tree_depth: current.overrides.tree_depth.or(shown.tree_depth),
            exposure: current.overrides.exposure.or(shown.exposure),
            ..shown
        };
        saved_scene_text(&current.text, &current.scene, &view).map_err(|e| e.to_string())
    }

    fn current(&self) -> Result<&Current, String> {
        self.current.as_ref().ok_or_else(no_scene)
    }

    fn current_mut(&mut self) -> Result<&mut Current, String> {
        self.current.as_mut().ok_or_else(no_scene)
    }
}

fn no_scene() -> String {
    "no scene yet: set one that checks clean".to_string()
}

impl Current {
    fn new(text: &str, scene: Scene, mut state: ViewState) -> Result<Current, String> {
        let look = match scene.look(&state.param_values()) {
            Ok(look) => look,
            // Kept params the new scene's look refuses: its defaults.
            Err(_) => {
                state = ViewState::new(&scene);
                scene.default_look()
            }
        };
        state.set_home(&look);
        let engine = Engine::new(
            &scene,
            state.param_values(),
            Overrides::default(),
            Backend::Cpu,
        )
        .map_err(|e| format!("error: {e}"))?;
        Ok(Current {
            text: text.to_string(),
            scene,
            state,
            look,
            engine,
            overrides: Overrides::default(),
        })
    }

    /// Takes the look at the state's params (its camera is the home
    /// camera) and builds their trees, when they changed.
    fn follow_params(&mut self) -> Result<(), String> {
        let params = self.state.param_values();
        if params == self.engine.renderer().params() {
            return Ok(());
        }
        let look = self.scene.look(&params).map_err(|error| {
            let problem = Problem::look(&self.scene, error, &params, "with the page's");
            problem.to_diagnostic().message
        })?;
        self.engine
            .set_params_blocking(params)
            .map_err(|e| format!("error: {e}"))?;
        self.state.set_home(&look);
        self.look = look;
        Ok(())
    }

    fn render(&mut self, width: u32, height: u32) -> Result<Picture, String> {
        let (samples, tree_depth) = self.state.setting_overrides();
        let overrides = Overrides {
            samples: self.overrides.samples.or(samples),
            tree_depth: self.overrides.tree_depth.or(tree_depth),
            view: Some(self.state.view),
            retina: self.overrides.retina.or(Some(self.state.retina)),
            orbit: Some(self.state.orbit()),
            opacity: self.overrides.opacity.or(Some(self.state.opacity())),
            depth_cue: self.overrides.depth_cue.or(Some(self.state.depth_cue)),
            ..self.overrides
        };
        self.engine
            .set_overrides(overrides)
            .map_err(|e| format!("error: {e}"))?;
        let camera = self.state.camera();
        self.engine
            .render(&camera, width, height, &|_| {})
            .map_err(|e| format!("error: {e}"))
    }
}

/// A drag kind by the page's name for it.
pub fn drag_kind(name: &str) -> Option<DragKind> {
    match name {
        "orbit" => Some(DragKind::Orbit),
        "turn4" => Some(DragKind::Turn4),
        "cube" => Some(DragKind::Cube),
        _ => None,
    }
}
