//! imp4 in the browser: the playground page's WebAssembly, which the page
//! runs in a web worker (web/js/worker.js) so that no call can hang the
//! tab (docs/web.md).
//!
//! In: JavaScript calls with scene text, sizes, inputs and names. Out: JSON
//! text for structured answers (the diagnostics are `imp4 check --format
//! json`'s own structs) and byte arrays for pictures. What holds: the
//! bindings only translate; the session is [`playground::Playground`],
//! which native tests drive too, and every answer that can fail is a
//! `Result` whose error is a message for the page, never a panic.

pub mod playground;

use imp4::ir::settings::Input as SettingInput;
use imp4::view::state::Input;
use wasm_bindgen::prelude::*;

use playground::{drag_kind, Playground};

mod examples {
    include!(concat!(env!("OUT_DIR"), "/examples.rs"));
}
pub use examples::EXAMPLES;

/// The playground, as the worker holds it.
#[wasm_bindgen]
pub struct Page {
    playground: Playground,
}

impl Default for Page {
    fn default() -> Page {
        Page::new()
    }
}

#[wasm_bindgen]
impl Page {
    #[wasm_bindgen(constructor)]
    pub fn new() -> Page {
        Page {
            playground: Playground::new(),
        }
    }

    /// `{ ok, diagnostics, error? }` as JSON; `keep_view` keeps the turn
    /// of the scene shown (an edit), else the scene's own view.
    #[wasm_bindgen(js_name = setScene)]
    pub fn set_scene(&mut self, text: &str, keep_view: bool) -> String {
        json(&self.playground.set_scene(text, keep_view))
    }

    /// The picture as RGBA rows, top first.
    #[wasm_bindgen(js_name = renderRgba)]
    pub fn render_rgba(&mut self, width: u32, height: u32) -> Result<Vec<u8>, String> {
        self.playground.render_rgba(width, height)
    }

    /// The picture as a PNG.
    #[wasm_bindgen(js_name = renderPng)]
    pub fn render_png(&mut self, width: u32, height: u32) -> Result<Vec<u8>, String> {
        self.playground.render_png(width, height)
    }

    /// A drag of `kind` (`orbit`, `turn4`, `cube`) by (dx, dy) CSS pixels.
    pub fn drag(&mut self, kind: &str, dx: f64, dy: f64) -> Result<(), String> {
        let kind = drag_kind(kind).ok_or_else(|| format!("unknown drag `{kind}`"))?;
        self.playground.input(Input::Drag { kind, dx, dy })
    }

    /// Wheel notches, positive away from the user.
    pub fn wheel(&mut self, notches: f64) -> Result<(), String> {
        self.playground.input(Input::Wheel { notches })
    }

    /// PageUp (+1) and PageDown (-1).
    pub fn hyperplane(&mut self, steps: f64) -> Result<(), String> {
        self.playground.input(Input::Hyperplane { steps })
    }

    /// R: the scene's own camera.
    pub fn reset(&mut self) -> Result<(), String> {
        self.playground.input(Input::Reset)
    }

    /// V: the slice view to the volume view and back.
    #[wasm_bindgen(js_name = toggleView)]
    pub fn toggle_view(&mut self) -> Result<(), String> {
        self.playground.input(Input::ToggleView)
    }

    /// A param, or a render setting, to a number.
    #[wasm_bindgen(js_name = setNumber)]
    pub fn set_number(&mut self, name: &str, value: f64) -> Result<(), String> {
        self.playground.set(name, SettingInput::Number(value))
    }

    /// A render setting to a word (`view`, `roots`, ...).
    #[wasm_bindgen(js_name = setWord)]
    pub fn set_word(&mut self, name: &str, value: &str) -> Result<(), String> {
        self.playground
            .set(name, SettingInput::Word(value.to_string()))
    }

    /// `{ view, params, backend, notes, width, height }` as JSON.
    pub fn status(&mut self) -> Result<String, String> {
        self.playground.status().map(|status| json(&status))
    }

    /// The scene with the current view spliced in (the viewer's F12).
    #[wasm_bindgen(js_name = savedScene)]
    pub fn saved_scene(&self) -> Result<String, String> {
        self.playground.saved_scene()
    }
}

/// The embedded examples as JSON `[[name, text], ...]`, sorted by name.
#[wasm_bindgen]
pub fn examples() -> String {
    json(&EXAMPLES)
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
