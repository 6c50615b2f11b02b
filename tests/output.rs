//! What `imp4c` writes, through the real binary: each output's format by
//! its extension (OpenEXR included), and the one writer's rules: symlinks
//! followed, pipes and devices written into and never replaced, `-` for
//! standard output, errors that name the user's path, and a run's outputs
//! committed together (docs/language.md section 16, "Output files").

#![cfg(all(unix, feature = "cli"))]

use std::fs;
use std::io::Read;
use std::os::unix::fs::FileTypeExt;
use std::path::Path;
use std::process::{Output, Stdio};

use imp4::render::image::read_pfm;
use imp4::render::openexr::read_channels;

mod common;

use common::cli::{example, imp4c, imp4c_command, stderr};

/// A small, fast still of the unit hypersphere, seen from 4.5 away.
fn still(outputs: &[&str], dir: &Path) -> Output {
    let scene = example("hypersphere.imp4");
    let mut args = vec![
        scene.as_str(),
        "--width",
        "20",
        "--height",
        "10",
        "--backend",
        "cpu",
        "--retina",
        "8",
    ];
    args.extend_from_slice(outputs);
    imp4c(&args, dir)
}

/// The files in `dir`, sorted: no temporary may be left among them.
fn names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// A copy of /dev/full at `path`, made by mknod; where this machine
/// refuses device nodes (no CAP_MKNOD, a `nodev` mount), a symlink to
/// /dev/full, which the writer follows to the same device.
fn full_device(path: &Path) {
    use std::os::unix::ffi::OsStrExt;
    let name = std::ffi::CString::new(path.as_os_str().as_bytes()).unwrap();
    // SAFETY: `name` is a NUL-terminated path that outlives the call.
    let made = unsafe { libc::mknod(name.as_ptr(), libc::S_IFCHR | 0o666, libc::makedev(1, 7)) };
    let opens = made == 0 && fs::OpenOptions::new().write(true).open(path).is_ok();
    if !opens {
        eprintln!(
            "note: no device node at {}; a symlink to /dev/full instead",
            path.display()
        );
        let _ = fs::remove_file(path);
        std::os::unix::fs::symlink("/dev/full", path).unwrap();
    }
    assert!(fs::metadata(path).unwrap().file_type().is_char_device());
}

/// Asserts that the run of `flags` failed with exit code 2, saying `message`.
fn assert_exit_2(output: &Output, flags: &[&str], message: &str) {
    let said = stderr(output);
    assert_eq!(output.status.code(), Some(2), "{flags:?}: {said}");
    assert!(said.contains(message), "{flags:?}: {said}");
}

fn is_char_device(path: &Path) -> bool {
    fs::metadata(path).unwrap().file_type().is_char_device()
}

fn mkfifo(path: &Path) {
    let status = std::process::Command::new("mkfifo")
        .arg(path)
        .status()
        .expect("cannot run mkfifo");
    assert!(status.success(), "mkfifo {} failed", path.display());
}

#[test]
fn an_extension_imp4c_does_not_write_is_a_usage_error_naming_the_known_ones() {
    let dir = tempfile::tempdir().unwrap();
    let cases: &[(&[&str], &str)] = &[
        (
            &["-o", "out.jpg"],
            "-o out.jpg: unknown extension .jpg; a picture is written as .png (8-bit sRGB) or .exr",
        ),
        (&["-o", "out.gif"], "-o out.gif: unknown extension .gif"),
        (&["-o", "out.mp4"], "-o out.mp4: unknown extension .mp4"),
        (
            &["-o", "out"],
            "-o out: the name has no extension; a picture is written as .png",
        ),
        (
            &["--depth", "d.png"],
            "--depth d.png: unknown extension .png; a depth map is written as .pfm or .exr",
        ),
        (
            &["--volume", "v.raw"],
            "--volume v.raw: unknown extension .raw; a retina volume is written as .nrrd",
        ),
        (
            &["-o", "-", "--depth", "-"],
            "only one output can go to standard output (-)",
        ),
    ];
    for (flags, message) in cases {
        let output = still(flags, dir.path());
        assert_exit_2(&output, flags, message);
        assert!(output.stdout.is_empty(), "{flags:?}");
    }
    assert!(names(dir.path()).is_empty(), "{:?}", names(dir.path()));
}

/// An EXR holds the render's linear colours, unclamped, and its depths as
/// `Z`: the PNG of the same run is their sRGB encoding, the PFM the same
/// depths, and the middle ray meets the unit hypersphere at 4.5 - 1.
#[test]
fn an_exr_holds_the_linear_colours_and_the_depth_as_z() {
    let dir = tempfile::tempdir().unwrap();
    let output = still(&["-o", "out.exr", "--depth", "d.exr"], dir.path());
    assert!(output.status.success(), "{}", stderr(&output));
    let output = still(&["-o", "out.png", "--depth", "d.pfm"], dir.path());
    assert!(output.status.success(), "{}", stderr(&output));

    let exr = read_channels(&fs::read(dir.path().join("out.exr")).unwrap())
        .expect("the exr crate reads the file");
    let (width, height, channels) = (exr.width, exr.height, exr.channels);
    assert_eq!((width, height), (20, 10));
    let names: Vec<&str> = channels.iter().map(|(name, _)| name.as_str()).collect();
    assert_eq!(names, ["B", "G", "R", "Z"]);
    let (_, _, pfm) = read_pfm(&fs::read(dir.path().join("d.pfm")).unwrap()).unwrap();
    assert_eq!(channels[3].1, pfm, "Z is the PFM's depth");
    assert!((pfm[4 * 20 + 10] - 3.5).abs() < 0.05);
    assert_eq!(pfm[0], f32::INFINITY);

    let depth_only = read_channels(&fs::read(dir.path().join("d.exr")).unwrap())
        .unwrap()
        .channels;
    assert_eq!(depth_only.len(), 1);
    assert_eq!(depth_only[0], ("Z".to_string(), pfm));

    let png = fs::read(dir.path().join("out.png")).unwrap();
    let decoder = png::Decoder::new(std::io::Cursor::new(png));
    let mut reader = decoder.read_info().unwrap();
    let mut png = vec![0; reader.output_buffer_size().unwrap()];
    reader.next_frame(&mut png).unwrap();
    let (b, g, r) = (&channels[0].1, &channels[1].1, &channels[2].1);
    let encoded: Vec<u8> = (0..width * height)
        .flat_map(|k| imp4::render::image::srgb8_pixel(glam::Vec3::new(r[k], g[k], b[k])))
        .collect();
    assert_eq!(encoded, png, "the PNG is the EXR's colours, sRGB-encoded");
}

#[test]
fn a_symlinked_output_stays_a_link_and_its_target_is_written() {
    let dir = tempfile::tempdir().unwrap();
    fs::create_dir(dir.path().join("real")).unwrap();
    fs::write(dir.path().join("real/picture.png"), b"old").unwrap();
    std::os::unix::fs::symlink("real/picture.png", dir.path().join("link.png")).unwrap();
    std::os::unix::fs::symlink("real/depth.pfm", dir.path().join("dangling.pfm")).unwrap();
    let output = still(&["-o", "link.png", "--depth", "dangling.pfm"], dir.path());
    assert!(output.status.success(), "{}", stderr(&output));
    for link in ["link.png", "dangling.pfm"] {
        let meta = fs::symlink_metadata(dir.path().join(link)).unwrap();
        assert!(meta.file_type().is_symlink(), "{link} is a link still");
    }
    let png = fs::read(dir.path().join("real/picture.png")).unwrap();
    assert!(png.starts_with(b"\x89PNG"), "the target is the new PNG");
    assert!(read_pfm(&fs::read(dir.path().join("real/depth.pfm")).unwrap()).is_some());
    assert_eq!(
        names(&dir.path().join("real")),
        ["depth.pfm", "picture.png"]
    );
}

/// The PNG a still writes to a regular file, to compare other outputs with.
fn reference_png(dir: &Path) -> Vec<u8> {
    let output = still(&["-o", "reference.png"], dir);
    assert!(output.status.success(), "{}", stderr(&output));
    let bytes = fs::read(dir.join("reference.png")).unwrap();
    fs::remove_file(dir.join("reference.png")).unwrap();
    bytes
}

#[test]
fn a_fifo_is_written_into_and_stays_a_fifo() {
    let dir = tempfile::tempdir().unwrap();
    let expected = reference_png(dir.path());
    let fifo = dir.path().join("pipe.png");
    mkfifo(&fifo);
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || {
            let mut bytes = Vec::new();
            fs::File::open(fifo)
                .unwrap()
                .read_to_end(&mut bytes)
                .unwrap();
            bytes
        })
    };
    let output = still(&["-o", "pipe.png"], dir.path());
    if !output.status.success() {
        // Opening the FIFO for writing lets the blocked reader go.
        drop(fs::OpenOptions::new().write(true).open(&fifo));
        panic!("{}", stderr(&output));
    }
    assert_eq!(reader.join().unwrap(), expected);
    assert!(fs::metadata(&fifo).unwrap().file_type().is_fifo());
    assert_eq!(names(dir.path()), ["pipe.png"]);
}

#[test]
fn dash_writes_the_png_to_standard_output() {
    let dir = tempfile::tempdir().unwrap();
    let expected = reference_png(dir.path());
    let output = still(&["-o", "-"], dir.path());
    assert!(output.status.success(), "{}", stderr(&output));
    assert_eq!(output.stdout, expected);
    let output = still(&["-o", "/dev/null"], dir.path());
    assert!(output.status.success(), "{}", stderr(&output));
    assert!(is_char_device(Path::new("/dev/null")));
    assert!(names(dir.path()).is_empty(), "{:?}", names(dir.path()));
}

#[test]
fn a_full_device_stays_a_device_and_its_error_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    let full = dir.path().join("full");
    full_device(&full);
    for flags in [
        &["-o", "full"][..],
        &["-o", "x.png", "--volume", "full"],
        &["-o", "x.png", "--depth", "full"],
    ] {
        let output = still(flags, dir.path());
        let message = "error: cannot write full: No space left on device (os error 28)";
        assert_exit_2(&output, flags, message);
        assert_eq!(stderr(&output).trim_end(), message, "{flags:?}");
        assert!(is_char_device(&full), "{flags:?}");
    }
    assert_eq!(names(dir.path()), ["full"], "no x.png, no temporary");
}

/// A failure writing any output of a run replaces none of its files.
#[test]
fn a_run_s_outputs_are_committed_together() {
    let dir = tempfile::tempdir().unwrap();
    full_device(&dir.path().join("full.pfm"));
    full_device(&dir.path().join("full.png"));
    full_device(&dir.path().join("full.nrrd"));
    for name in ["x.png", "x.pfm", "x.nrrd"] {
        fs::write(dir.path().join(name), b"old").unwrap();
    }
    for flags in [
        &["-o", "x.png", "--depth", "full.pfm"][..],
        &["-o", "full.png", "--depth", "x.pfm", "--volume", "x.nrrd"],
        &[
            "-o",
            "x.png",
            "--depth",
            "x.pfm",
            "--volume-rgba",
            "full.nrrd",
        ],
    ] {
        let output = still(flags, dir.path());
        assert_exit_2(&output, flags, "No space left on device");
        for name in ["x.png", "x.pfm", "x.nrrd"] {
            let bytes = fs::read(dir.path().join(name)).unwrap();
            assert_eq!(bytes, b"old", "{flags:?} replaced {name}");
        }
    }
    assert_eq!(
        names(dir.path()),
        [
            "full.nrrd",
            "full.pfm",
            "full.png",
            "x.nrrd",
            "x.pfm",
            "x.png"
        ]
    );
}

#[test]
fn errors_name_the_user_s_path_never_a_temporary() {
    let dir = tempfile::tempdir().unwrap();
    fs::create_dir(dir.path().join("folder.pfm")).unwrap();
    // /proc takes no new file, even from root.
    for (flags, path) in [
        (&["-o", "/proc/imp4-out.png"][..], "/proc/imp4-out.png"),
        (&["-o", "missing/x.png"], "missing/x.png"),
        (&["--depth", "folder.pfm"], "folder.pfm"),
    ] {
        let output = still(flags, dir.path());
        assert_exit_2(&output, flags, &format!("error: cannot write {path}: "));
        let message = stderr(&output);
        assert!(
            !message.contains(".imp4-") && !message.contains(".tmp"),
            "{message}"
        );
    }
}

/// An animation whose frame 2 cannot be written says so with frame 2's
/// file, and a frame's picture and depth map are committed together.
#[test]
fn a_frame_error_names_the_failing_frame_s_file() {
    let dir = tempfile::tempdir().unwrap();
    fs::create_dir(dir.path().join("out")).unwrap();
    full_device(&dir.path().join("out/f-02.png"));
    full_device(&dir.path().join("out/d-01.pfm"));
    let animate = |outputs: &[&str]| {
        let scene = example("hypersphere.imp4");
        let mut args = vec![scene.as_str(), "--width", "8", "--height", "6"];
        args.extend([
            "--backend",
            "cpu",
            "--animate",
            "shift=0..0.5",
            "--frames",
            "3",
        ]);
        args.extend_from_slice(outputs);
        imp4c(&args, dir.path())
    };
    let output = animate(&["-o", "out/f-%02d.png"]);
    assert_eq!(output.status.code(), Some(2), "{}", stderr(&output));
    assert_eq!(
        stderr(&output).trim_end(),
        "error: frame 2: cannot write out/f-02.png: No space left on device (os error 28)"
    );
    assert_eq!(
        names(&dir.path().join("out")),
        ["d-01.pfm", "f-00.png", "f-01.png", "f-02.png"]
    );

    fs::remove_file(dir.path().join("out/f-01.png")).unwrap();
    let output = animate(&["-o", "out/f-%02d.exr", "--depth", "out/d-%02d.pfm"]);
    assert_eq!(output.status.code(), Some(2), "{}", stderr(&output));
    assert!(
        stderr(&output).contains("frame 1: cannot write out/d-01.pfm: No space left"),
        "{}",
        stderr(&output)
    );
    let out = names(&dir.path().join("out"));
    assert!(out.contains(&"f-00.exr".to_string()) && out.contains(&"d-00.pfm".to_string()));
    assert!(
        !out.contains(&"f-01.exr".to_string()),
        "frame 1's picture waits for its depth"
    );
    let frame = read_channels(&fs::read(dir.path().join("out/f-00.exr")).unwrap()).unwrap();
    assert_eq!(frame.channels.len(), 4);
}

#[test]
fn a_gif_through_a_symlink_keeps_the_link() {
    let dir = tempfile::tempdir().unwrap();
    std::os::unix::fs::symlink("real.gif", dir.path().join("link.gif")).unwrap();
    let scene = example("hypersphere.imp4");
    let output = imp4c_command(
        &[&scene, "--width", "8", "--height", "6", "--backend", "cpu"],
        dir.path(),
    )
    .args([
        "--animate",
        "shift=0..0.5",
        "--frames",
        "2",
        "-o",
        "link.gif",
    ])
    .stdin(Stdio::null())
    .output()
    .unwrap();
    assert!(output.status.success(), "{}", stderr(&output));
    let link = dir.path().join("link.gif");
    assert!(fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    assert!(fs::read(dir.path().join("real.gif"))
        .unwrap()
        .starts_with(b"GIF89a"));
    assert_eq!(names(dir.path()), ["link.gif", "real.gif"]);
}
