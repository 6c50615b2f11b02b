//! imp4 in the browser: the playground page's WebAssembly, which the page
//! runs in a web worker (web/js/worker.js) so that no call can hang the
//! tab (docs/web.md).
//!
//! In: JavaScript calls with scene text, sizes, inputs and names. Out: JSON
//! text for structured answers (the diagnostics are `imp4 check --format
//! json`'s own structs) and byte arrays for pictures. What holds: the
//! bindings only translate; the session is [`playground::Playground`],
//! and every answer that can fail is a `Result` whose error is a message
//! for the page, never a panic. The GPU's calls are async (the browser's
//! WebGPU answers in promises): they resolve to JavaScript promises.

pub mod playground;

use std::cell::RefCell;

use imp4::ir::settings::Input as SettingInput;
use imp4::view::state::Input;
use wasm_bindgen::prelude::*;

use playground::{drag_kind, Playground};

mod examples {
    include!(concat!(env!("OUT_DIR"), "/examples.rs"));
}
pub use examples::EXAMPLES;

/// The playground, as the worker holds it. The worker makes one call at
/// a time (worker.js queues them); an async call holds the playground
/// until it resolves, and a call meanwhile is refused, never interleaved.
#[wasm_bindgen]
pub struct Page {
    playground: RefCell<Option<Playground>>,
}

impl Default for Page {
    fn default() -> Page {
        Page::new()
    }
}

impl Page {
    /// Runs `call` on the playground.
    fn with<T>(&self, call: impl FnOnce(&mut Playground) -> T) -> Result<T, String> {
        let mut playground = self.playground.borrow_mut();
        let playground = playground.as_mut().ok_or_else(busy)?;
        Ok(call(playground))
    }

    /// Takes the playground for an async call; [`Page::put`] gives it back.
    fn take(&self) -> Result<Playground, String> {
        self.playground.borrow_mut().take().ok_or_else(busy)
    }

    fn put(&self, playground: Playground) {
        *self.playground.borrow_mut() = Some(playground);
    }
}

fn busy() -> String {
    "the playground is busy with another call".to_string()
}

#[wasm_bindgen]
impl Page {
    #[wasm_bindgen(constructor)]
    pub fn new() -> Page {
        Page {
            playground: RefCell::new(Some(Playground::new())),
        }
    }

    /// Opens the GPU: the adapter's name, or rejects with why the page
    /// draws on the CPU. `buffer_cap` (0 for none) caps a storage buffer
    /// below the device's limit.
    #[wasm_bindgen(js_name = openGpu)]
    pub async fn open_gpu(&self, buffer_cap: f64) -> Result<String, String> {
        let mut playground = self.take()?;
        let cap = (buffer_cap >= 1.0).then_some(buffer_cap as u64);
        let opened = playground.open_gpu(cap).await;
        self.put(playground);
        opened
    }

    /// `{ ok, diagnostics, error? }` as JSON; `keep_view` keeps the turn
    /// of the scene shown (an edit), else the scene's own view. The scene
    /// draws on the CPU until [`Page::compile_gpu`].
    #[wasm_bindgen(js_name = setScene)]
    pub fn set_scene(&self, text: &str, keep_view: bool) -> Result<String, String> {
        self.with(|p| json(&p.set_scene(text, keep_view)))
    }

    /// Whether the current scene waits for its GPU pipeline.
    #[wasm_bindgen(js_name = wantsGpu)]
    pub fn wants_gpu(&self) -> Result<bool, String> {
        self.with(|p| p.wants_gpu())
    }

    /// Compiles the current scene's pipeline on the GPU, which then draws.
    #[wasm_bindgen(js_name = compileGpu)]
    pub async fn compile_gpu(&self) -> Result<(), String> {
        let mut playground = self.take()?;
        playground.compile_gpu().await;
        self.put(playground);
        Ok(())
    }

    /// The test hook for a lost device: destroys it.
    #[wasm_bindgen(js_name = loseDevice)]
    pub fn lose_device(&self) -> Result<(), String> {
        self.with(|p| p.lose_device())?
    }

    /// The picture as RGBA rows, top first.
    #[wasm_bindgen(js_name = renderRgba)]
    pub async fn render_rgba(&self, width: u32, height: u32) -> Result<Vec<u8>, String> {
        let mut playground = self.take()?;
        let rgba = playground.render_rgba(width, height).await;
        self.put(playground);
        rgba
    }

    /// The picture as a PNG.
    #[wasm_bindgen(js_name = renderPng)]
    pub async fn render_png(&self, width: u32, height: u32) -> Result<Vec<u8>, String> {
        let mut playground = self.take()?;
        let png = playground.render_png(width, height).await;
        self.put(playground);
        png
    }

    /// A drag of `kind` (`orbit`, `turn4`, `cube`) by (dx, dy) CSS pixels.
    pub fn drag(&self, kind: &str, dx: f64, dy: f64) -> Result<(), String> {
        let kind = drag_kind(kind).ok_or_else(|| format!("unknown drag `{kind}`"))?;
        self.with(|p| p.input(Input::Drag { kind, dx, dy }))?
    }

    /// Wheel notches, positive away from the user.
    pub fn wheel(&self, notches: f64) -> Result<(), String> {
        self.with(|p| p.input(Input::Wheel { notches }))?
    }

    /// PageUp (+1) and PageDown (-1).
    pub fn hyperplane(&self, steps: f64) -> Result<(), String> {
        self.with(|p| p.input(Input::Hyperplane { steps }))?
    }

    /// R: the scene's own camera.
    pub fn reset(&self) -> Result<(), String> {
        self.with(|p| p.input(Input::Reset))?
    }

    /// V: the slice view to the volume view and back.
    #[wasm_bindgen(js_name = toggleView)]
    pub fn toggle_view(&self) -> Result<(), String> {
        self.with(|p| p.input(Input::ToggleView))?
    }

    /// A param, or a render setting, to a number.
    #[wasm_bindgen(js_name = setNumber)]
    pub fn set_number(&self, name: &str, value: f64) -> Result<(), String> {
        self.with(|p| p.set(name, SettingInput::Number(value)))?
    }

    /// A render setting to a word (`view`, `roots`, ...).
    #[wasm_bindgen(js_name = setWord)]
    pub fn set_word(&self, name: &str, value: &str) -> Result<(), String> {
        self.with(|p| p.set(name, SettingInput::Word(value.to_string())))?
    }

    /// `{ view, params, backend, adapter, label, notes, width, height }`
    /// as JSON.
    pub fn status(&self) -> Result<String, String> {
        self.with(|p| p.status().map(|status| json(&status)))?
    }

    /// The scene with the current view spliced in (the viewer's F12).
    #[wasm_bindgen(js_name = savedScene)]
    pub fn saved_scene(&self) -> Result<String, String> {
        self.with(|p| p.saved_scene())?
    }
}

/// The embedded examples as JSON `[[name, text], ...]`, sorted by name.
#[wasm_bindgen]
pub fn examples() -> String {
    json(&EXAMPLES)
}

/// The checker's limit on a scene file, which also bounds a link's
/// inflated scene (share.js).
#[wasm_bindgen(js_name = maxSceneBytes)]
pub fn max_scene_bytes() -> f64 {
    imp4::check::MAX_FILE_BYTES as f64
}

/// The viewer's preview reduction: the preview size for a picture area
/// at a measured cost per pixel, as `[width, height]`.
#[wasm_bindgen(js_name = previewSize)]
pub fn preview_size(width: u32, height: u32, seconds_per_pixel: f64) -> Vec<u32> {
    imp4::view::preview::preview_size([width, height], seconds_per_pixel).to_vec()
}

fn json(value: &impl serde::Serialize) -> String {
    serde_json::to_string(value).expect("plain data serializes")
}
