//! `imp4c --animate`: frames as `--set` renders them, frame ranges for
//! render farms, GIF and video output, and the errors that stop a run
//! before its first frame.

use std::path::{Path, PathBuf};
use std::process::Command;

mod common;

use common::cli::{example, imp4c, imp4c_command, stderr, succeeded};

/// The files in `dir`, sorted by name.
fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

const SMALL: [&str; 4] = ["--width", "40", "--height", "30"];

/// A scene whose param drives a field, a rotation, the camera, a light,
/// a material and the background, so that every kind of look changes.
const DRIVEN: &str = r#"
param t = 0 in [0, 1];
param r = 0.8 in [0.5, 1];
surface ball {
    f(p) = length(p - (0.3, 0, 0, 0)) - r;
    domain = box(-1.5, 1.5);
    material = phong { color = rgb(0.2 + 0.6 * t, 0.5, 0.8 - 0.5 * t); ks = 0.2 + 0.3 * t; };
    rotate = rotation(xw, t * 90deg) * rotation(xy, t * 45deg);
}
camera { from = (0, 0, t - 0.5, 4 + t); to = (0, 0, t - 0.5, 0); fov = 40deg + t * 10deg; }
light point { position = (4, 4 * t, 4, 4); color = rgb(1, 1 - t / 2, 1); }
render { background = rgb(t / 4, 0.05, 0.1); ambient = rgb(0.1, 0.1, t / 5); tree_depth = 3; samples = 32; }
"#;

fn driven_scene(dir: &Path) -> String {
    let path = dir.join("driven.imp4");
    std::fs::write(&path, DRIVEN).unwrap();
    path.to_string_lossy().into_owned()
}

/// Frame k of `--animate` is `--set NAME=value_k`, pixel for pixel, on
/// the CPU and (where an adapter is) the GPU.
#[test]
fn a_frame_is_the_picture_of_its_param_values() {
    let dir = tempfile::tempdir().unwrap();
    let scene = driven_scene(dir.path());
    let mut backends = vec!["cpu"];
    if common::gpu_or_skip().is_some() {
        backends.push("gpu");
    }
    for backend in backends {
        let frames = dir.path().join(backend);
        let pattern = frames.join("f-%03d.png");
        let mut args = vec![scene.as_str(), "--animate", "t=0..1", "--frames", "5"];
        args.extend(["-o", pattern.to_str().unwrap(), "--backend", backend]);
        args.extend(SMALL);
        succeeded(&imp4c(&args, dir.path()), backend);
        assert_eq!(
            listing(&frames),
            [
                "f-000.png",
                "f-001.png",
                "f-002.png",
                "f-003.png",
                "f-004.png"
            ]
        );
        for (k, value) in [(1, "0.25"), (3, "0.75")] {
            let still = dir.path().join(format!("{backend}-{k}.png"));
            let set = format!("t={value}");
            let mut args = vec![scene.as_str(), "--set", &set, "-o", still.to_str().unwrap()];
            args.extend(["--backend", backend]);
            args.extend(SMALL);
            succeeded(&imp4c(&args, dir.path()), "the still");
            let frame = frames.join(format!("f-{k:03}.png"));
            assert_eq!(
                std::fs::read(&frame).unwrap(),
                std::fs::read(&still).unwrap(),
                "{backend}: frame {k} differs from --set {set}"
            );
        }
        let first = std::fs::read(frames.join("f-000.png")).unwrap();
        let last = std::fs::read(frames.join("f-004.png")).unwrap();
        assert_ne!(first, last, "{backend}: the param changes nothing");
    }
}

/// Two chunks of a render farm's job give the files of one full run.
#[test]
fn frame_range_chunks_add_up_to_the_full_run() {
    let dir = tempfile::tempdir().unwrap();
    let run = |folder: &str, extra: &[&str]| {
        let pattern = dir.path().join(folder).join("tiger-%04d.png");
        let depth = dir.path().join(folder).join("depth-%04d.pfm");
        let scene = example("tiger_turn.imp4");
        let mut args = vec![
            scene.as_str(),
            "--animate",
            "turn=0..360deg",
            "--frames",
            "6",
        ];
        args.extend([
            "--cyclic",
            "--backend",
            "cpu",
            "-o",
            pattern.to_str().unwrap(),
        ]);
        args.extend(["--depth", depth.to_str().unwrap()]);
        args.extend(SMALL);
        args.extend(extra);
        succeeded(&imp4c(&args, dir.path()), folder);
    };
    run("full", &[]);
    run("chunks", &["--frame-range", "0..2"]);
    assert_eq!(
        listing(&dir.path().join("chunks")).len(),
        6,
        "3 PNGs, 3 PFMs"
    );
    run("chunks", &["--frame-range", "3..5"]);
    let names = listing(&dir.path().join("full"));
    assert_eq!(names.len(), 12);
    assert_eq!(names, listing(&dir.path().join("chunks")));
    for name in &names {
        assert_eq!(
            std::fs::read(dir.path().join("full").join(name)).unwrap(),
            std::fs::read(dir.path().join("chunks").join(name)).unwrap(),
            "{name}"
        );
    }
}

/// A restarted task renders only the frames whose files are missing.
#[test]
fn skip_existing_carries_on_where_a_run_stopped() {
    let dir = tempfile::tempdir().unwrap();
    let scene = driven_scene(dir.path());
    let pattern = dir.path().join("out").join("%d.png");
    let run = |extra: &[&str]| {
        let mut args = vec![scene.as_str(), "--animate", "t=0..1", "--frames", "4"];
        args.extend(["--backend", "cpu", "-o", pattern.to_str().unwrap()]);
        args.extend(SMALL);
        args.extend(extra);
        imp4c(&args, dir.path())
    };
    succeeded(&run(&[]), "the first run");
    let frame = |k: u32| dir.path().join("out").join(format!("{k}.png"));
    let original = std::fs::read(frame(2)).unwrap();
    std::fs::remove_file(frame(2)).unwrap();
    std::fs::write(frame(1), b"a frame the first run left").unwrap();
    succeeded(&run(&["--skip-existing"]), "the restart");
    assert_eq!(std::fs::read(frame(2)).unwrap(), original);
    assert_eq!(
        std::fs::read(frame(1)).unwrap(),
        b"a frame the first run left"
    );
    let output = run(&["--skip-existing"]);
    succeeded(&output, "a run with nothing left");
    assert!(
        stderr(&output).contains("exist already"),
        "{}",
        stderr(&output)
    );
}

/// A GIF decodes to N frames of the picture's size, looping, with delays
/// that keep the frame rate and that browsers do not clamp.
#[test]
fn a_gif_has_every_frame_at_the_frame_rate() {
    let dir = tempfile::tempdir().unwrap();
    let scene = driven_scene(dir.path());
    let gif = dir.path().join("turn.gif");
    let mut args = vec![scene.as_str(), "--animate", "t=0..1", "--frames", "7"];
    args.extend([
        "--fps",
        "30",
        "--backend",
        "cpu",
        "-o",
        gif.to_str().unwrap(),
    ]);
    args.extend(SMALL);
    succeeded(&imp4c(&args, dir.path()), "the GIF");
    assert_eq!(listing(dir.path()), ["driven.imp4", "turn.gif"]);
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut decoder = options
        .read_info(std::fs::File::open(&gif).unwrap())
        .unwrap();
    assert_eq!((decoder.width(), decoder.height()), (40, 30));
    let mut delays = Vec::new();
    let mut pictures = Vec::new();
    while let Some(frame) = decoder.read_next_frame().unwrap() {
        assert_eq!((frame.width, frame.height), (40, 30));
        delays.push(frame.delay);
        pictures.push(frame.buffer.to_vec());
    }
    assert_eq!(
        delays,
        [3, 4, 3, 3, 4, 3, 3],
        "hundredths of a second at 30 fps"
    );
    assert_ne!(pictures[0], pictures[6]);

    let too_fast = dir.path().join("fast.gif");
    let mut args = vec![scene.as_str(), "--animate", "t=0..1", "--frames", "3"];
    args.extend(["--fps", "60", "-o", too_fast.to_str().unwrap()]);
    let output = imp4c(&args, dir.path());
    assert_eq!(output.status.code(), Some(2));
    assert!(stderr(&output).contains("browsers"), "{}", stderr(&output));
    assert!(!too_fast.exists());
}

/// With ffmpeg on PATH, an .mp4 is a video of N frames with even sides;
/// without it, exit code 2 names ffmpeg and suggests PNG frames.
#[test]
fn a_video_needs_ffmpeg_and_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let scene = driven_scene(dir.path());
    let video = dir.path().join("turn.mp4");
    let args = |out: &PathBuf| {
        let mut args = vec![scene.clone(), "--animate".into(), "t=0..1".into()];
        args.extend(["--frames", "5", "--backend", "cpu", "-o"].map(String::from));
        args.push(out.to_string_lossy().into_owned());
        args.extend(["--width", "41", "--height", "31"].map(String::from));
        args
    };
    let empty = tempfile::tempdir().unwrap();
    let without = imp4c_command(&[], Path::new("."))
        .args(args(&video))
        .env("PATH", empty.path())
        .output()
        .unwrap();
    assert_eq!(without.status.code(), Some(2), "{}", stderr(&without));
    let message = stderr(&without);
    assert!(
        message.contains("ffmpeg") && message.contains("%04d.png"),
        "{message}"
    );
    assert!(!video.exists());

    let has_ffmpeg = Command::new("ffmpeg").arg("-version").output().is_ok();
    if !has_ffmpeg {
        if std::env::var_os("IMP4_REQUIRE_FFMPEG").is_some_and(|v| v == "1") {
            panic!("IMP4_REQUIRE_FFMPEG=1, but ffmpeg is not on PATH");
        }
        eprintln!("SKIPPED a_video_needs_ffmpeg_and_says_so: ffmpeg is not on PATH");
        return;
    }
    let output = imp4c_command(&[], Path::new("."))
        .args(args(&video))
        .output()
        .unwrap();
    succeeded(&output, "the video");
    let probe = Command::new("ffprobe")
        .args(["-v", "error", "-count_frames", "-select_streams", "v:0"])
        .args([
            "-show_entries",
            "stream=width,height,nb_read_frames,pix_fmt",
        ])
        .args(["-of", "csv=p=0"])
        .arg(&video)
        .output()
        .unwrap();
    let fields = String::from_utf8_lossy(&probe.stdout).trim().to_string();
    assert_eq!(fields, "42,32,yuv420p,5", "width, height, pixels, frames");
}

/// A camera that degenerates at one frame stops the run before any frame,
/// naming the frame and the param values there.
#[test]
fn a_camera_degenerate_at_one_frame_is_an_error_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("spin.imp4");
    std::fs::write(
        &scene,
        "param a = 0 in [0, 180deg];\n\
         surface s { f(p) = length(p) - 1; domain = box(-2, 2); }\n\
         camera { from = (0, 0, 0, 5); to = (0, 0, 0, 0); up = (0, cos(a), 0, sin(a)); }\n\
         light point { position = (4, 4, 4, 4); }\n",
    )
    .unwrap();
    let pattern = dir.path().join("frames").join("%02d.png");
    let output = imp4c(
        &[
            scene.to_str().unwrap(),
            "--animate",
            "a=0..180deg",
            "--frames",
            "5",
            "-o",
            pattern.to_str().unwrap(),
        ],
        dir.path(),
    );
    assert_eq!(output.status.code(), Some(2));
    let message = stderr(&output);
    assert!(
        message.contains("the camera's `up` is parallel to the view direction"),
        "{message}"
    );
    assert!(message.contains("at frame 2 of --frames 5"), "{message}");
    assert!(message.contains("a = 1.5707963267948966"), "{message}");
    assert!(message.contains("spin.imp4:3:"), "{message}");
    assert!(!dir.path().join("frames").exists(), "nothing is written");

    // A still at that value: the same error, before any work.
    let still = dir.path().join("still.png");
    let output = imp4c(
        &[
            scene.to_str().unwrap(),
            "--set",
            "a=90deg",
            "-o",
            still.to_str().unwrap(),
        ],
        dir.path(),
    );
    assert_eq!(output.status.code(), Some(2));
    let message = stderr(&output);
    assert!(
        message.contains("with --set a = 1.5707963267948966"),
        "{message}"
    );
    assert!(!still.exists());
}

/// Flags an animation cannot use are usage errors before any work.
#[test]
fn bad_animation_flags_are_usage_errors() {
    let dir = tempfile::tempdir().unwrap();
    let scene = driven_scene(dir.path());
    let cases: &[(&[&str], &str)] = &[
        (&["--animate", "t=0..1", "-o", "a-%d.png"], "--frames"),
        (&["--frames", "4", "-o", "a-%d.png"], "need --animate"),
        (
            &["--animate", "t=0..2", "--frames", "4", "-o", "a-%d.png"],
            "outside the range",
        ),
        (
            &["--animate", "u=0..1", "--frames", "4", "-o", "a-%d.png"],
            "known params: t, r",
        ),
        (
            &["--animate", "t=0..1", "--frames", "4", "-o", "a.png"],
            "image sequence",
        ),
        (
            &[
                "--animate",
                "t=0..1",
                "--frames",
                "4",
                "-o",
                "a.gif",
                "--frame-range",
                "0..1",
            ],
            "--frame-range",
        ),
        (
            &[
                "--animate",
                "t=0..1",
                "--frames",
                "4",
                "-o",
                "a-%d.png",
                "--frame-range",
                "2..4",
            ],
            "0 to 3",
        ),
        (
            &["--animate", "t=0..1", "--frames", "0", "-o", "a-%d.png"],
            "between 1 and",
        ),
        (
            &[
                "--animate",
                "t=0..1",
                "--animate",
                "t=1..0",
                "--frames",
                "4",
                "-o",
                "a-%d.png",
            ],
            "twice",
        ),
        (
            &[
                "--animate",
                "t=0..1",
                "--set",
                "t=0.5",
                "--frames",
                "4",
                "-o",
                "a-%d.png",
            ],
            "--set",
        ),
        (
            &[
                "--animate",
                "t=0..1",
                "--frames",
                "4",
                "-o",
                "a-%d.png",
                "--fps",
                "24",
            ],
            "frame rate",
        ),
        (
            &[
                "--animate",
                "t=0..1",
                "--frames",
                "4",
                "-o",
                "a-%d.png",
                "--depth",
                "d.pfm",
            ],
            "--depth",
        ),
    ];
    for (flags, expected) in cases {
        let mut args = vec![scene.as_str()];
        args.extend(*flags);
        let output = imp4c(&args, dir.path());
        assert_eq!(
            output.status.code(),
            Some(2),
            "{flags:?}: {}",
            stderr(&output)
        );
        assert!(
            stderr(&output).contains(expected),
            "{flags:?}: expected {expected:?} in {}",
            stderr(&output)
        );
        assert_eq!(
            listing(dir.path()),
            ["driven.imp4"],
            "{flags:?} wrote something"
        );
    }
}
