//! Memory of a render (issue 9): the picture's 16 bytes a pixel plus a
//! bounded working set on both backends, and a GPU backend whose memory
//! stays flat however many tiles it casts. Peak RSS is read exactly, from
//! `wait4` on an `imp4c` child, or from /proc/self/status for frames cast
//! in this process; nothing here depends on time.

mod common;

use std::path::Path;
use std::process::{Command, Stdio};

use imp4::render::gpu::GpuRenderer;
use imp4::render::{Overrides, Picture, Renderer};

#[cfg(target_os = "linux")]
use common::rss;

/// The peak RSS of `imp4c ARGS`, in bytes, and whether it succeeded.
#[cfg(target_os = "linux")]
#[allow(clippy::zombie_processes)] // reaped by wait4, which std cannot see
fn imp4c_peak_rss(args: &[&str], dir: &Path) -> (u64, bool, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_imp4c"))
        .args(args)
        .current_dir(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stderr = child.stderr.take().expect("piped");
    let reader = std::thread::spawn(move || {
        let mut text = String::new();
        std::io::Read::read_to_string(&mut stderr, &mut text).unwrap();
        text
    });
    let mut status = 0;
    // SAFETY: a zeroed rusage is a valid value for wait4 to fill in.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: waits for our own child, which nothing else waits for.
    let pid = unsafe { libc::wait4(child.id() as libc::pid_t, &mut status, 0, &mut usage) };
    assert_eq!(pid, child.id() as libc::pid_t, "wait4 failed");
    let success = libc::WIFEXITED(status) && libc::WEXITSTATUS(status) == 0;
    // ru_maxrss is in kilobytes on Linux.
    (
        usage.ru_maxrss as u64 * 1024,
        success,
        reader.join().unwrap(),
    )
}

/// The peak RSS of `imp4c` on an empty scene (tests/hostile/empty_4096.imp4,
/// nothing hit) on `backend` with `args`, run in `dir`, which must succeed.
#[cfg(target_os = "linux")]
fn empty_scene_peak_rss(backend: &str, args: &[&str], dir: &Path) -> u64 {
    let scene = format!(
        "{}/tests/hostile/empty_4096.imp4",
        env!("CARGO_MANIFEST_DIR")
    );
    let mut all = vec![scene.as_str(), "--backend", backend];
    all.extend(args);
    let (peak, success, stderr) = imp4c_peak_rss(&all, dir);
    assert!(success, "{backend}: {stderr}");
    peak
}

/// Says how many bytes each of `cells` pixels or voxels took between a
/// tiny render's peak RSS and a large one's, each with what it drew, and
/// holds them to the [`allowance`].
fn assert_within_allowance(backend: &str, full: (u64, &str), tiny: (u64, &str), cells: u64) {
    let per_cell = full.0.saturating_sub(tiny.0) as f64 / cells as f64;
    eprintln!(
        "{backend}: peak RSS {} MB for {}, {} MB for {}: {per_cell:.1} bytes each",
        full.0 >> 20,
        full.1,
        tiny.0 >> 20,
        tiny.1
    );
    assert!(
        full.0 <= tiny.0 + allowance(cells),
        "{backend}: {per_cell:.1} bytes each over the baseline"
    );
}

/// The allowance over a tiny render of the same scene: 20 bytes a pixel
/// (the picture keeps 16) and 16 MB of slack for allocator and driver noise.
fn allowance(pixels: u64) -> u64 {
    20 * pixels + (16 << 20)
}

/// An empty 4096 x 4096 picture (tests/hostile/empty_4096.imp4, nothing
/// hit) written as PNG and PFM, against the same scene at 16 x 16.
#[cfg(target_os = "linux")]
fn empty_picture_within_the_allowance(backend: &str) {
    if backend == "gpu" && common::gpu_or_skip().is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let run = |size: Option<&str>| {
        let mut args = vec!["-o", "out.png", "--depth", "out.pfm"];
        if let Some(size) = size {
            args.extend(["--width", size, "--height", size]);
        }
        empty_scene_peak_rss(backend, &args, dir.path())
    };
    let baseline = run(Some("16"));
    let full = run(None);
    let pixels = 4096 * 4096;
    assert_within_allowance(
        backend,
        (full, "4096 x 4096"),
        (baseline, "16 x 16"),
        pixels,
    );
    let png = std::fs::metadata(dir.path().join("out.png")).unwrap().len();
    let pfm = std::fs::metadata(dir.path().join("out.pfm")).unwrap().len();
    assert!(png > 0 && pfm == 4 * pixels + "Pf\n4096 4096\n-1.0\n".len() as u64);
}

#[cfg(target_os = "linux")]
#[test]
fn an_empty_4096_picture_keeps_16_bytes_a_pixel_on_the_cpu() {
    empty_picture_within_the_allowance("cpu");
}

#[cfg(target_os = "linux")]
#[test]
fn an_empty_4096_picture_keeps_16_bytes_a_pixel_on_the_gpu() {
    empty_picture_within_the_allowance("gpu");
}

/// The same empty scene in the volume view: a retina of 256^3 voxels,
/// written as NRRD depths, against a retina of 8^3, both composited at
/// 16 x 16. The retina keeps 16 bytes a voxel, within the 20 allowed.
#[cfg(target_os = "linux")]
fn empty_retina_within_the_allowance(backend: &str) {
    if backend == "gpu" && common::gpu_or_skip().is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let run = |side: &str| {
        let mut args = vec!["--view", "volume", "--retina", side, "-o", "out.png"];
        args.extend(["--width", "16", "--height", "16", "--volume", "out.nrrd"]);
        empty_scene_peak_rss(backend, &args, dir.path())
    };
    let baseline = run("8");
    let full = run("256");
    let voxels = 256 * 256 * 256;
    assert_within_allowance(backend, (full, "a 256^3 retina"), (baseline, "8^3"), voxels);
    let nrrd = std::fs::metadata(dir.path().join("out.nrrd"))
        .unwrap()
        .len();
    assert!(
        nrrd > 4 * voxels && nrrd < 4 * voxels + 1024,
        "{nrrd} bytes"
    );
}

#[cfg(target_os = "linux")]
#[test]
fn an_empty_256_retina_keeps_16_bytes_a_voxel_on_the_cpu() {
    empty_retina_within_the_allowance("cpu");
}

#[cfg(target_os = "linux")]
#[test]
fn an_empty_256_retina_keeps_16_bytes_a_voxel_on_the_gpu() {
    empty_retina_within_the_allowance("gpu");
}

#[test]
fn a_picture_is_16_bytes_a_pixel() {
    assert_eq!(Picture::BYTES_PER_PIXEL, 16);
    let picture = Picture::new(3, 2, glam::DVec3::ONE);
    assert_eq!(picture.color.len() * 12 + picture.depth.len() * 4, 6 * 16);
}

/// 2000 one-tile frames on one `GpuRenderer`, each a dispatch of its own:
/// before issue 9, lavapipe kept about 0.6 MB per dispatch (1.2 GB here).
/// Growth after the first frame stays under 50 MB.
#[cfg(target_os = "linux")]
#[test]
fn gpu_memory_stays_flat_over_many_tiles() {
    let Some(gpu) = common::gpu_or_skip() else {
        return;
    };
    let checked = common::check_relative("tests/hostile/gpu_samples_100000.imp4");
    let scene = checked.scene.expect("the scene checks");
    let overrides = Overrides {
        width: Some(8),
        height: Some(8),
        samples: Some(64),
        tree_depth: Some(2),
        ..Overrides::default()
    };
    let renderer = Renderer::new(&scene, vec![], overrides).unwrap();
    let mut backend = GpuRenderer::new(gpu, &scene).unwrap();
    assert_eq!(backend.tile_count(&renderer), 1);
    let first = backend.render(&renderer, &|| ()).unwrap();
    let before = rss();
    for _ in 0..2000 {
        let picture = backend.render(&renderer, &|| ()).unwrap();
        assert_eq!(picture, first);
    }
    let growth = rss().saturating_sub(before);
    eprintln!("GPU memory growth over 2000 tiles: {} KB", growth >> 10);
    assert!(growth < 50 << 20, "grew {} MB", growth >> 20);
}
