//! imp4: a compiler and renderer for implicit 3-manifolds F(x, y, z, w) = 0 in R^4.
//!
//! The pipeline, one module per phase:
//! - [`syntax`]: `.imp4` text to an AST with spans (logos lexer, LALRPOP parser).
//! - [`check`]: imports, names, types and inlining, from AST to the typed [`ir`].
//! - [`ir`]: the scene and, per surface, a hash-consed field DAG.
//! - [`deriv`]: the gradient dF/dx..dF/dw as nodes of F's own DAG (normals,
//!   docs/method.md section 1).
//! - [`interval`]: outward-rounded interval arithmetic, the natural interval
//!   extension of every field operation.
//! - [`eval`]: flat tapes compiled from a field DAG, and the point, gradient
//!   and interval evaluators that run them.
//! - [`tree16`]: the 16-tree of cells where F may vanish (docs/method.md
//!   section 3).
//! - [`render`]: the camera, ray casting and Phong shading in R^4, on the CPU
//!   ([`render::cpu`], the reference) or the GPU ([`render::gpu`], wgpu); PNG,
//!   PFM, OpenEXR and NRRD output, every file through one writer
//!   ([`render::output`]).
//! - [`mesh`]: the slice as a watertight triangle mesh (dual contouring on
//!   an octree refined by intervals) and its STL, OBJ, PLY and GLB files.
//! - [`source`]: the file store the spans point into, below the checker and the diagnostics.
//! - [`diagnostics`]: every phase's errors, worded and rendered in one place.
//! - [`stdlib`]: the `.imp4` libraries embedded in the binary.
//! - [`codegen`]: generated Rust for each field, point, interval and gradient
//!   (`imp4c --emit rust`; [`build`] runs it from a user's build script), and
//!   the GPU backend's WGSL ray-cast shader, validated by naga
//!   (`imp4c --emit wgsl`).
//! - [`cli`]: the `imp4` and `imp4c` commands.
//! - [`view`]: `imp4 view`, the interactive viewer (its state, turns and
//!   saved views also with `render` alone, for the browser playground).
//!
//! The method is explained in `docs/method.md` (interval arithmetic, the
//! 16-tree, ray casting and Phong lighting in R^4); the language in
//! `docs/language.md`.

//! # Features
//!
//! - `render` (default): [`render`] and [`codegen::wgsl`], the CPU and GPU
//!   renderers, the generated WGSL and its validation, PNG, PFM, OpenEXR and
//!   NRRD output, and [`mesh`]. It pulls in wgpu, naga, png, exr, stl_io,
//!   ply-rs-bw and gltf-json.
//! - `cli` (default, with `render`): [`cli`] and [`view`], the `imp4` and
//!   `imp4c` commands, animations and the viewer's window. It pulls in
//!   clap, indicatif, gif, egui, winit and notify.
//!
//! On `wasm32-unknown-unknown` (the browser playground, web/ and
//! docs/web.md) imp4 builds with `render` alone: rayon falls back to the
//! calling thread there, the checker runs on the calling thread, clocks
//! read the browser's (`web_time`), and an import of a path is a located
//! error, since the page has no file system.
//!
//! Without them imp4 is a library of the language, the IR, the gradient,
//! the intervals, the tapes and the generated Rust: a crate that evaluates
//! a scene's fields compiled to Rust by its build script ([`build`])
//! depends on it so, and builds none of the renderer:
//!
//! ```toml
//! [dependencies]
//! imp4 = { version = "0.1", default-features = false }
//!
//! [build-dependencies]
//! imp4 = { version = "0.1", default-features = false }
//! ```
//!
//! ```no_run
//! // build.rs
//! use std::path::Path;
//!
//! fn main() {
//!     println!("cargo:rerun-if-changed=scenes/tiger.imp4");
//!     let out = Path::new(&std::env::var("OUT_DIR").unwrap()).join("scene.rs");
//!     if let Err(error) = imp4::build::compile_scene(Path::new("scenes/tiger.imp4"), &out) {
//!         panic!("{error}");
//!     }
//! }
//! ```

pub mod check;
#[cfg(feature = "cli")]
pub mod cli;
pub mod codegen;
pub mod deriv;
pub mod diagnostics;
pub mod eval;
pub mod interval;
pub mod ir;
#[cfg(feature = "render")]
pub mod mesh;
#[cfg(feature = "render")]
pub mod render;
pub mod source;
pub mod span;
pub mod stdlib;
pub mod syntax;
pub mod tree16;
#[cfg(feature = "render")]
pub mod view;

pub use codegen::build;
