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
//! - The engine renders on the GPU when the page opened one
//!   ([`Playground::open_gpu`], wgpu's WebGPU backend) and the scene's
//!   pipeline compiled on it ([`Playground::compile_gpu`]), else on the
//!   CPU (rayon runs on the calling thread in wasm). It builds trees
//!   blocking, on the calling thread: the browser has no build thread.
//!   The page bounds a call's time by running it in a worker it can stop.
//! - Trees too large for one of the device's storage buffers are drawn
//!   shallower on the GPU, with a note; a lost device is replaced by a
//!   new one, or else the CPU draws, with a note.

use imp4::check::check_source;
use imp4::diagnostics::{to_json, JsonDiagnostic, Problem};
use imp4::ir::settings::Input as SettingInput;
use imp4::ir::{Look, Scene, ViewMode};
use imp4::render::engine::Active;
use imp4::render::gpu::{DeviceLoss, Gpu, GpuError, GpuRenderer};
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
    /// `gpu` or `cpu`: the backend that draws now.
    pub backend: &'static str,
    /// The GPU adapter's name, on the GPU.
    pub adapter: Option<String>,
    /// The backend as the viewer's panel names it.
    pub label: String,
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
    /// The deepest trees the GPU's buffers hold, once a deeper one did not fit.
    depth_cap: Option<u32>,
    /// Says when the device the engine renders on is lost.
    loss: Option<DeviceLoss>,
    /// The page's notes since the status last took them.
    notes: Vec<String>,
}

/// Where the page's GPU is.
enum Device {
    /// The page draws on the CPU ([`Playground::open_gpu`] said why).
    Cpu,
    /// A device that serves no scene yet.
    Spare(Box<Gpu>),
    /// Given to a scene's engine: the next scene takes it back, or opens
    /// a new one if the engine lost it.
    Given,
}

pub struct Playground {
    current: Option<Current>,
    device: Device,
    /// The page's own cap on a storage buffer, below the device's (the
    /// tests' way to reach the limit with small trees).
    buffer_cap: Option<u64>,
}

impl Default for Playground {
    fn default() -> Playground {
        Playground {
            current: None,
            device: Device::Cpu,
            buffer_cap: None,
        }
    }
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
                // The device goes on to the new scene.
                let old_gpu = self.current.as_mut().and_then(|old| old.engine.take_gpu());
                if let Some(gpu) = old_gpu {
                    self.device = Device::Spare(Box::new(gpu.into_gpu()));
                }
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

    /// Opens the GPU (in the browser, `navigator.gpu` through wgpu's
    /// WebGPU backend): its adapter's name, or why the page draws on the
    /// CPU. `buffer_cap` caps a storage buffer below the device's limit.
    pub async fn open_gpu(&mut self, buffer_cap: Option<u64>) -> Result<String, String> {
        self.buffer_cap = buffer_cap;
        match Gpu::open().await {
            Ok(gpu) => {
                let name = gpu.adapter_name().to_string();
                self.device = Device::Spare(Box::new(gpu));
                Ok(name)
            }
            Err(error) => {
                self.device = Device::Cpu;
                Err(cpu_reason(&error))
            }
        }
    }

    /// Whether the current scene would draw on the GPU once its pipeline
    /// is compiled ([`Playground::compile_gpu`]).
    pub fn wants_gpu(&self) -> bool {
        !matches!(self.device, Device::Cpu)
            && self
                .current
                .as_ref()
                .is_some_and(|c| c.engine.gpu().is_none())
    }

    /// Compiles the current scene's pipeline on the GPU, which then draws
    /// it; a scene the GPU refuses draws on the CPU, with a note.
    pub async fn compile_gpu(&mut self) {
        if !self.wants_gpu() {
            return;
        }
        let Some(current) = self.current.as_mut() else {
            return;
        };
        let gpu = match std::mem::replace(&mut self.device, Device::Given) {
            Device::Spare(gpu) => *gpu,
            _ => match Gpu::open().await {
                Ok(gpu) => gpu,
                Err(error) => {
                    let why = cpu_reason(&error);
                    current
                        .notes
                        .push(format!("note: {why}: drawing on the CPU"));
                    self.device = Device::Cpu;
                    return;
                }
            },
        };
        match GpuRenderer::new_async(gpu, &current.scene).await {
            Ok(renderer) => {
                current.loss = Some(renderer.gpu().loss());
                current.engine.use_gpu(renderer);
            }
            Err(error) => current.notes.push(format!(
                "warning: {error}\nnote: drawing this scene on the CPU"
            )),
        }
    }

    /// Destroys the GPU's device, as a browser does when it takes one
    /// away: the page's test of its recovery.
    pub fn lose_device(&mut self) -> Result<(), String> {
        let current = self.current_mut()?;
        let gpu = current.engine.gpu().ok_or("the page draws on the CPU")?;
        gpu.gpu().destroy();
        Ok(())
    }

    /// Whether a scene is up.
    pub fn ready(&self) -> bool {
        self.current.is_some()
    }

    /// The current scene's picture at `width` x `height`, on the GPU when
    /// it draws. A lost device is replaced for the next picture (this one
    /// is the CPU's), or else the CPU draws from then on.
    async fn render(&mut self, width: u32, height: u32) -> Result<Picture, String> {
        let cap = self.buffer_cap;
        let current = self.current_mut()?;
        let picture = current.render(width, height, cap).await?;
        let lost = current.loss.as_ref().and_then(DeviceLoss::reason);
        if lost.is_some() && current.engine.gpu().is_none() {
            current.loss = None;
            // The engine's word is about the failed render; this says why.
            current.engine.take_notes();
            current.notes.push(format!(
                "note: the GPU device was lost ({}); asking for a new one",
                lost.unwrap_or_default()
            ));
            self.compile_gpu().await;
        }
        Ok(picture)
    }

    /// The current scene's picture at `width` x `height`, as 8-bit sRGB
    /// RGBA rows, top first (a canvas's `ImageData`).
    pub async fn render_rgba(&mut self, width: u32, height: u32) -> Result<Vec<u8>, String> {
        let picture = self.render(width, height).await?;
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
    pub async fn render_png(&mut self, width: u32, height: u32) -> Result<Vec<u8>, String> {
        let picture = self.render(width, height).await?;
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
        let mut notes = std::mem::take(&mut current.notes);
        notes.extend(current.engine.take_notes());
        let active = current.engine.active();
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
            backend: match active {
                Active::Gpu { .. } => "gpu",
                Active::Cpu { .. } => "cpu",
            },
            adapter: current
                .engine
                .gpu()
                .map(|gpu| gpu.gpu().adapter_name().to_string()),
            label: active.to_string(),
            notes,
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

/// The page's one line on why it draws on the CPU.
fn cpu_reason(error: &GpuError) -> String {
    match error {
        GpuError::NoAdapter => "no WebGPU adapter".into(),
        other => format!("WebGPU failed to start: {other}"),
    }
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
            depth_cap: None,
            loss: None,
            notes: Vec::new(),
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

    /// Renders, on the GPU with trees its buffers hold (`cap` caps a
    /// buffer below the device's limit).
    async fn render(
        &mut self,
        width: u32,
        height: u32,
        cap: Option<u64>,
    ) -> Result<Picture, String> {
        self.fit_trees(cap)?;
        let camera = self.state.camera();
        self.engine
            .render_async(&camera, width, height, &|_| {})
            .await
            .map_err(|e| format!("error: {e}"))
    }

    /// Sets the engine's overrides for the state's view, with trees built
    /// shallower, with a note, while the GPU's buffers cannot hold them.
    fn fit_trees(&mut self, cap: Option<u64>) -> Result<(), String> {
        loop {
            self.engine
                .set_overrides_blocking(self.render_overrides())
                .map_err(|e| format!("error: {e}"))?;
            let Some(gpu) = self.engine.gpu() else {
                return Ok(());
            };
            let bytes = GpuRenderer::tree_bytes(self.engine.renderer());
            let limit = cap.map_or(gpu.buffer_limit(), |cap| cap.min(gpu.buffer_limit()));
            let depth = self.engine.renderer().prepared().settings.tree_depth;
            if bytes <= limit || depth == 0 {
                return Ok(());
            }
            self.depth_cap = Some(depth - 1);
            self.notes.push(format!(
                "note: the 16-trees of depth {depth} need {bytes} bytes, more than the GPU's \
                 {limit} for one buffer: drawing with trees of depth {}",
                depth - 1
            ));
        }
    }

    /// The overrides of a render of the state's view.
    fn render_overrides(&self) -> Overrides {
        let (samples, tree_depth) = self.state.setting_overrides();
        let tree_depth = self.overrides.tree_depth.or(tree_depth);
        let tree_depth = match (tree_depth, self.depth_cap) {
            (depth, Some(cap)) => Some(depth.unwrap_or(self.scene.render.tree_depth).min(cap)),
            (depth, None) => depth,
        };
        Overrides {
            samples: self.overrides.samples.or(samples),
            tree_depth,
            view: Some(self.state.view),
            retina: self.overrides.retina.or(Some(self.state.retina)),
            orbit: Some(self.state.orbit()),
            opacity: self.overrides.opacity.or(Some(self.state.opacity())),
            depth_cue: self.overrides.depth_cue.or(Some(self.state.depth_cue)),
            ..self.overrides
        }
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
