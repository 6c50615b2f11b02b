//! Helpers shared by the integration tests.

#![allow(dead_code)] // each test crate uses its own part of this module

#[cfg(feature = "cli")]
pub mod cli;
pub mod mesh;
pub mod rng;
#[cfg(feature = "cli")]
pub mod viewer;

use std::path::{Path, PathBuf};

use imp4::check::Checked;
use imp4::diagnostics::render;
#[cfg(feature = "render")]
use imp4::ir::Scene;
#[cfg(feature = "render")]
use imp4::render::gpu::{Gpu, GpuRenderer};
#[cfg(feature = "render")]
use imp4::render::{Picture, Renderer};

/// The repository root; tests run from here so that rendered paths are relative.
pub fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Checks `relative` (a path from the repository root), with the current
/// folder set to the root so that the file names in messages are relative.
pub fn check_relative(relative: &str) -> Checked {
    std::env::set_current_dir(root()).expect("cannot enter the repository root");
    imp4::check::check_file(Path::new(relative))
        .unwrap_or_else(|e| panic!("cannot read {relative}: {e}"))
}

/// Every rendered problem of a check, for failure messages and snapshots.
pub fn rendered(checked: &Checked) -> String {
    render(&checked.sources, &checked.problems)
}

/// The `.imp4` files in `folder` (relative to the root), sorted, as relative paths.
pub fn imp4_files(folder: &str) -> Vec<String> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(root().join(folder))
        .unwrap_or_else(|e| panic!("cannot list {folder}: {e}"))
        .map(|entry| entry.expect("cannot read a folder entry").path())
        .filter(|path| path.extension().is_some_and(|e| e == "imp4"))
        .collect();
    files.sort();
    files
        .iter()
        .map(|path| format!("{folder}/{}", path.file_name().unwrap().to_string_lossy()))
        .collect()
}

/// The scene of `text`, checked from a file of its own; panics on errors.
#[cfg(feature = "render")]
pub fn scene_of(text: &str) -> Scene {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("scene.imp4");
    std::fs::write(&path, text).unwrap();
    imp4::check::check_file(&path)
        .unwrap()
        .scene
        .expect("the test scene checks")
}

/// A GPU device, or None after saying loudly that the calling test is
/// skipped. With `IMP4_REQUIRE_GPU=1` (as CI sets it) a missing adapter
/// fails the test instead.
#[cfg(feature = "render")]
pub fn gpu_or_skip() -> Option<Gpu> {
    let test = std::thread::current()
        .name()
        .unwrap_or("a GPU test")
        .to_string();
    match Gpu::new() {
        Ok(gpu) => Some(gpu),
        Err(error) => {
            if std::env::var_os("IMP4_REQUIRE_GPU").is_some_and(|v| v == "1") {
                panic!("{test}: IMP4_REQUIRE_GPU=1, but {error}");
            }
            eprintln!("SKIPPED {test}: {error}");
            None
        }
    }
}

/// This process's resident set, in bytes.
#[cfg(target_os = "linux")]
pub fn rss() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap();
    let line = status
        .lines()
        .find(|l| l.starts_with("VmRSS:"))
        .expect("VmRSS in /proc/self/status");
    let kb: u64 = line.split_whitespace().nth(1).unwrap().parse().unwrap();
    kb * 1024
}

/// Which renderer a test runs on.
#[cfg(feature = "render")]
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Backend {
    Cpu,
    Gpu,
}

/// `renderer`'s picture of `scene` on `backend`; None when the backend is
/// the GPU and the test is skipped.
#[cfg(feature = "render")]
pub fn render_on(backend: Backend, scene: &Scene, renderer: &Renderer) -> Option<Picture> {
    match backend {
        Backend::Cpu => Some(renderer.render_cpu(&|| ()).0),
        Backend::Gpu => {
            let mut gpu = GpuRenderer::new(gpu_or_skip()?, scene).expect("the GPU backend starts");
            Some(gpu.render(renderer, &|| ()).expect("the GPU renders"))
        }
    }
}

/// Runs a test body `fn(Backend)` once per backend, as `NAME::cpu` and
/// `NAME::gpu`.
#[macro_export]
macro_rules! on_both_backends {
    ($($name:ident => $body:ident;)*) => {$(
        mod $name {
            #[test]
            fn cpu() {
                super::$body($crate::common::Backend::Cpu)
            }
            #[test]
            fn gpu() {
                super::$body($crate::common::Backend::Gpu)
            }
        }
    )*};
}

/// Runs a test body `fn(Backend, Roots)` once per backend and root mode,
/// as `NAME::cpu_sampled`, `NAME::cpu_certified`, `NAME::gpu_sampled` and
/// `NAME::gpu_certified`.
#[macro_export]
macro_rules! on_both_backends_and_root_modes {
    ($($name:ident => $body:ident;)*) => {$(
        mod $name {
            use imp4::ir::Roots;
            use $crate::common::Backend;
            #[test]
            fn cpu_sampled() {
                super::$body(Backend::Cpu, Roots::Sampled)
            }
            #[test]
            fn cpu_certified() {
                super::$body(Backend::Cpu, Roots::Certified)
            }
            #[test]
            fn gpu_sampled() {
                super::$body(Backend::Gpu, Roots::Sampled)
            }
            #[test]
            fn gpu_certified() {
                super::$body(Backend::Gpu, Roots::Certified)
            }
        }
    )*};
}

/// A PNG's width, height and 8-bit RGB rows.
#[cfg(feature = "render")]
pub fn decode_rgb_png(path: &Path) -> (u32, u32, Vec<u8>) {
    let file = std::fs::File::open(path).unwrap();
    let mut reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .unwrap();
    let mut pixels = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut pixels).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    (info.width, info.height, pixels)
}
