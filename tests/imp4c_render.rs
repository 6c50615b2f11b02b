//! `imp4c` rendering from the command line: outputs, flags and exit codes.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use imp4::render::image::read_pfm;

mod common;

use common::cli::{example, imp4c, imp4c_command, stderr};

#[test]
fn every_example_renders_small() {
    let dir = tempfile::tempdir().unwrap();
    let mut examples: Vec<PathBuf> = std::fs::read_dir(example(""))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "imp4"))
        .collect();
    examples.sort();
    assert!(examples.len() >= 7);
    for path in examples {
        let out = dir.path().join("out.png");
        let output = imp4c(
            &[
                path.to_str().unwrap(),
                "-o",
                out.to_str().unwrap(),
                "--width",
                "64",
                "--height",
                "48",
            ],
            dir.path(),
        );
        assert!(
            output.status.success(),
            "{}: {}",
            path.display(),
            stderr(&output)
        );
        let decoder =
            png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&out).unwrap()));
        let info = decoder.read_info().unwrap().info().clone();
        assert_eq!((info.width, info.height), (64, 48));
    }
}

#[test]
fn default_output_and_depth_map() {
    let dir = tempfile::tempdir().unwrap();
    let output = imp4c(
        &[
            &example("hypersphere.imp4"),
            "--width",
            "20",
            "--height",
            "10",
            "--depth",
            "d.pfm",
            "-v",
        ],
        dir.path(),
    );
    assert!(output.status.success(), "{}", stderr(&output));
    assert!(dir.path().join("hypersphere.png").exists());
    assert!(stderr(&output).contains("cells visited"));
    let (w, h, depth) = read_pfm(&std::fs::read(dir.path().join("d.pfm")).unwrap()).unwrap();
    assert_eq!((w, h), (20, 10));
    // The camera is 4.5 from the unit sphere's centre: the middle hits at 3.5.
    assert!((depth[4 * 20 + 10] - 3.5).abs() < 0.05);
    assert_eq!(depth[0], f32::INFINITY);
}

/// A still's trees cover the cells its view meets, `--trees domain` the
/// whole domain: the same PNG, from far fewer leaves.
#[test]
fn a_still_builds_trees_of_its_view_and_draws_what_the_whole_trees_draw() {
    let dir = tempfile::tempdir().unwrap();
    let leaves = |trees: Option<&str>, out: &str| -> u64 {
        let mut args = vec![example("tiger.imp4"), "--width".into(), "64".into()];
        args.extend(["--height", "48", "--backend", "cpu", "-v", "-o", out].map(String::from));
        args.extend(
            trees
                .map(|t| ["--trees".to_string(), t.to_string()])
                .into_iter()
                .flatten(),
        );
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let output = imp4c(&args, dir.path());
        assert!(output.status.success(), "{}", stderr(&output));
        let line = stderr(&output)
            .lines()
            .find(|l| l.starts_with("16-tree tiger:"))
            .expect("-v reports the tiger's tree")
            .to_string();
        let kept = line.split('[').nth(1).unwrap().split(']').next().unwrap();
        kept.rsplit(", ").next().unwrap().parse().unwrap()
    };
    let view = leaves(None, "view.png");
    assert_eq!(leaves(Some("view"), "view_again.png"), view);
    let domain = leaves(Some("domain"), "domain.png");
    assert!(
        10 * view < domain,
        "{view} leaves for the view, {domain} for the domain"
    );
    let read = |name: &str| std::fs::read(dir.path().join(name)).unwrap();
    assert!(read("view.png") == read("domain.png"), "the same picture");
    let output = imp4c(&[&example("tiger.imp4"), "--trees", "all"], dir.path());
    assert_eq!(output.status.code(), Some(2), "{}", stderr(&output));
}

#[test]
fn bad_flags_exit_2_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let scene = example("hypersphere.imp4");
    let cases: &[(&[&str], &str)] = &[
        (&["--set", "nope=1"], "known params: shift"),
        (&["--set", "shift=5"], "outside the range"),
        (&["--set", "shift"], "NAME=VALUE"),
        (&["--width", "0"], "--width 0"),
        (&["--height", "16385"], "--height 16385"),
        (&["--tree-depth", "11"], "--tree-depth"),
        (&["--samples", "0"], "--samples"),
        (&["-o", "/nonexistent-folder/x.png"], "cannot write"),
    ];
    common::cli::assert_usage_errors(&scene, cases, dir.path());
    assert!(!dir.path().join("hypersphere.png").exists());
}

/// `imp4c` with wgpu limited to a backend this platform lacks: no adapter.
fn imp4c_without_adapter(args: &[&str], dir: &Path) -> Output {
    let backend = if cfg!(target_os = "macos") {
        "dx12"
    } else {
        "metal"
    };
    imp4c_command(args, dir)
        .env("WGPU_BACKEND", backend)
        .output()
        .unwrap()
}

#[test]
fn without_an_adapter_gpu_fails_and_auto_falls_back_to_the_cpu() {
    let dir = tempfile::tempdir().unwrap();
    let scene = example("hypersphere.imp4");
    let args = [scene.as_str(), "--width", "16", "--height", "12"];
    let gpu = imp4c_without_adapter(&[&args[..], &["--backend", "gpu"]].concat(), dir.path());
    assert_eq!(gpu.status.code(), Some(2));
    assert!(
        stderr(&gpu).contains("no GPU adapter found"),
        "{}",
        stderr(&gpu)
    );
    assert!(!dir.path().join("hypersphere.png").exists());

    let auto = imp4c_without_adapter(&args, dir.path());
    assert!(auto.status.success(), "{}", stderr(&auto));
    assert!(
        stderr(&auto).contains("rendering on the CPU"),
        "{}",
        stderr(&auto)
    );
    assert!(dir.path().join("hypersphere.png").exists());
}

#[test]
fn a_field_too_large_for_a_shader_renders_on_the_cpu() {
    let dir = tempfile::tempdir().unwrap();
    // 60 functions of 20 distinct terms: about 12,000 nodes with the gradient.
    let mut text = String::new();
    for j in 0..60 {
        let terms: Vec<String> = (1..=20)
            .map(|k| format!("sin(p.x * {k}.5 + p.y * {j}.1) * cos(p.z * {k}.25 - p.w)"))
            .collect();
        text += &format!("fn g{j}(p: vec4) -> float {{ {} }}\n", terms.join(" + "));
    }
    let sum: Vec<String> = (0..60).map(|j| format!("g{j}(p)")).collect();
    text += &format!(
        "surface big {{ f(p) = p.x * p.x + p.y * p.y + p.z * p.z + p.w * p.w - 1 + 0.0001 * ({}); \
         domain = box(-2, 2); }}
camera {{ from = (0, 0, 0, 4); to = (0, 0, 0, 0); }}
light directional {{ direction = (0, 0, 0, -1); }}
render {{ width = 16; height = 12; tree_depth = 2; }}\n",
        sum.join(" + ")
    );
    let scene = dir.path().join("big.imp4");
    std::fs::write(&scene, text).unwrap();
    let scene = scene.to_str().unwrap();

    let gpu = imp4c(&[scene, "--backend", "gpu"], dir.path());
    assert_eq!(gpu.status.code(), Some(2));
    assert!(
        stderr(&gpu).contains("more than the GPU backend compiles"),
        "{}",
        stderr(&gpu)
    );
    let auto = imp4c(&[scene], dir.path());
    assert!(auto.status.success(), "{}", stderr(&auto));
    assert!(
        stderr(&auto).contains("rendering on the CPU"),
        "{}",
        stderr(&auto)
    );
    assert!(dir.path().join("big.png").exists());
}

#[test]
fn gpu_and_cpu_write_the_same_depth_map() {
    let dir = tempfile::tempdir().unwrap();
    let scene = example("hypersphere.imp4");
    let render = |backend: &str| {
        let depth = format!("{backend}.pfm");
        let args = [
            scene.as_str(),
            "-o",
            "out.png",
            "--depth",
            &depth,
            "--width",
            "24",
            "--height",
            "18",
            "--backend",
            backend,
        ];
        let output = imp4c(&args, dir.path());
        (output, dir.path().join(depth))
    };
    let (cpu, cpu_depth) = render("cpu");
    assert!(cpu.status.success());
    let (gpu, gpu_depth) = render("gpu");
    if !gpu.status.success() && common::gpu_or_skip().is_none() {
        return;
    }
    assert!(gpu.status.success(), "{}", stderr(&gpu));
    let read = |path: PathBuf| read_pfm(&std::fs::read(path).unwrap()).unwrap().2;
    for (g, c) in read(gpu_depth).into_iter().zip(read(cpu_depth)) {
        assert!(g == c || ((g - c) / c).abs() < 1e-3, "{g} vs {c}");
    }
}

#[test]
fn set_changes_the_picture_and_keeps_emit() {
    let dir = tempfile::tempdir().unwrap();
    let scene = example("hypersphere.imp4");
    let small = ["--width", "16", "--height", "12", "--backend", "cpu"];
    let render = |out: &str, set: &[&str]| {
        let mut args = vec![scene.as_str(), "-o", out];
        args.extend_from_slice(&small);
        args.extend_from_slice(set);
        assert!(imp4c(&args, dir.path()).status.success());
        std::fs::read(dir.path().join(out)).unwrap()
    };
    assert_ne!(
        render("a.png", &[]),
        render("b.png", &["--set", "shift=0.8"])
    );
    let emit = imp4c(&[scene.as_str(), "--emit", "ir"], dir.path());
    assert!(emit.status.success());
    assert!(!dir.path().join("hypersphere.png").exists());
}

/// A tile past its time limit (`IMP4_GPU_TIMEOUT_MS=1`, against 100000
/// samples a ray, every one evaluated with `--tree-depth 0`, on 8 x 8
/// pixels: far more than a millisecond's work on any GPU): `--backend gpu` stops with exit code 2 and says so, and
/// `auto` says so and renders on the CPU.
#[test]
fn a_tile_past_its_time_limit_stops_gpu_and_auto_renders_on_the_cpu() {
    if common::gpu_or_skip().is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let scene = format!(
        "{}/tests/hostile/gpu_samples_100000.imp4",
        env!("CARGO_MANIFEST_DIR")
    );
    let run = |backend: &str| {
        imp4c_command(
            &[
                &scene,
                "--width",
                "8",
                "--height",
                "8",
                "--tree-depth",
                "0",
                "--backend",
                backend,
            ],
            dir.path(),
        )
        .env("IMP4_GPU_TIMEOUT_MS", "1")
        .output()
        .unwrap()
    };
    let png = dir.path().join("gpu_samples_100000.png");
    let gpu = run("gpu");
    assert_eq!(gpu.status.code(), Some(2), "{}", stderr(&gpu));
    assert!(
        stderr(&gpu).contains("error: the GPU did not finish a tile within 0.001 s"),
        "{}",
        stderr(&gpu)
    );
    assert!(!png.exists());

    let auto = run("auto");
    assert!(auto.status.success(), "{}", stderr(&auto));
    let text = stderr(&auto);
    assert!(
        text.contains("note: the GPU did not finish a tile within 0.001 s")
            && text.contains("note: rendering on the CPU instead"),
        "{text}"
    );
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&png).unwrap()));
    let info = decoder.read_info().unwrap().info().clone();
    assert_eq!((info.width, info.height), (8, 8));
}

/// `--emit` prints and renders nothing: a render flag beside it is a usage
/// error that says so, before the scene is read.
#[test]
fn emit_with_a_render_flag_is_a_usage_error() {
    let dir = tempfile::tempdir().unwrap();
    let scene = example("tiger.imp4");
    for flags in [
        &["--emit", "ir", "-o", "x.png"][..],
        &["--emit", "wgsl", "--set", "r=0.5"],
        &["--emit", "rust", "--animate", "r=0.2..0.5", "--frames", "3"],
        &["--emit", "gradient", "--backend", "cpu"],
    ] {
        let mut args = vec![scene.as_str()];
        args.extend(flags);
        let output = imp4c(&args, dir.path());
        assert_eq!(output.status.code(), Some(2), "{flags:?}");
        let message = stderr(&output);
        assert!(
            message.contains("renders nothing") && message.contains(flags[2]),
            "{flags:?}: {message}"
        );
        assert!(output.stdout.is_empty(), "{flags:?}");
    }
}

/// On a terminal (script(1) gives imp4c one) the tree build and the render
/// show bars with the time left; on a pipe nothing of them.
#[test]
fn progress_shows_on_a_terminal_only() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.png");
    let args = [
        example("tiger.imp4"),
        "--backend".into(),
        "cpu".into(),
        "--width".into(),
        "32".into(),
        "--height".into(),
        "24".into(),
        "-o".into(),
        out.to_string_lossy().into_owned(),
    ];
    let piped = imp4c(
        &args.iter().map(String::as_str).collect::<Vec<_>>(),
        dir.path(),
    );
    assert!(piped.status.success());
    assert!(stderr(&piped).is_empty(), "{}", stderr(&piped));
    let command = format!("{} {}", env!("CARGO_BIN_EXE_imp4c"), args.join(" "));
    let Ok(terminal) = Command::new("script")
        .args(["-qec", &command, "/dev/null"])
        .output()
    else {
        eprintln!("SKIPPED the terminal half: no script(1)");
        return;
    };
    let shown = String::from_utf8_lossy(&terminal.stdout);
    assert!(shown.contains("16-tree tiger: level 6 of 6"), "{shown}");
    assert!(shown.contains("rendering rows"), "{shown}");
    assert!(shown.contains("left"), "{shown}");
}
