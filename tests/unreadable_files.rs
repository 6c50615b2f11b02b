//! Files that are not regular, or too large, as imports and as the root
//! file: each is a located error (or an I/O error for the root), at once,
//! and nothing blocks, however long a pipe waits for a writer.
//!
//! These cases cannot live in tests/hostile/, as files in the repository.

#![cfg(unix)]

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::mpsc;
use std::time::Duration;

use imp4::check::{
    check_file, CheckError, Checked, FileKind, Unreadable, MAX_FILE_BYTES, MAX_SOURCE_BYTES,
};
use imp4::diagnostics::Problem;

/// A scene that imports `target` and is otherwise clean.
fn scene_importing(dir: &Path, target: &str) -> PathBuf {
    let scene = dir.join("scene.imp4");
    std::fs::write(
        &scene,
        format!(
            "import \"{target}\";\n\
             surface s {{ f(p) = length(p) - 1; domain = box(-2, 2); }}\n\
             camera {{ from = (0, 0, 0, 5); to = (0, 0, 0, 0); }}\n\
             light point {{ position = (4, 4, 4, 4); }}\n"
        ),
    )
    .unwrap();
    scene
}

fn mkfifo(path: &Path) {
    let status = Command::new("mkfifo")
        .arg(path)
        .status()
        .expect("cannot run mkfifo");
    assert!(status.success(), "mkfifo {} failed", path.display());
}

/// Runs `check_file` on another thread, failing (instead of hanging) when
/// it takes more than a few seconds.
fn check_quickly(path: &Path) -> std::io::Result<Checked> {
    let (send, receive) = mpsc::channel();
    let path = path.to_path_buf();
    std::thread::spawn(move || {
        // The receiver is gone only when the test has failed already.
        let _ = send.send(check_file(&path));
    });
    receive
        .recv_timeout(Duration::from_secs(20))
        .expect("check_file blocked")
}

/// The reason of the one import error of a check.
fn import_reason(checked: &Checked) -> Unreadable {
    let reasons: Vec<&Unreadable> = checked
        .problems
        .iter()
        .filter_map(|p| match p {
            Problem::Check(CheckError::ImportNotFound { reason, .. }) => Some(reason),
            _ => None,
        })
        .collect();
    assert_eq!(reasons.len(), 1, "{:?}", checked.problems);
    assert!(checked.scene.is_none());
    reasons[0].clone()
}

fn root_reason(path: &Path) -> Unreadable {
    match check_quickly(path) {
        Ok(_) => panic!("{} was read", path.display()),
        Err(error) => Unreadable::of(&error),
    }
}

#[test]
fn a_named_pipe_is_refused_without_blocking() {
    let dir = tempfile::tempdir().unwrap();
    let pipe = dir.path().join("pipe.imp4");
    mkfifo(&pipe);
    let scene = scene_importing(dir.path(), "./pipe.imp4");
    let checked = check_quickly(&scene).unwrap();
    assert_eq!(
        import_reason(&checked),
        Unreadable::NotAFile(FileKind::NamedPipe)
    );
    assert_eq!(
        root_reason(&pipe),
        Unreadable::NotAFile(FileKind::NamedPipe)
    );
}

#[test]
fn a_directory_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("lib.imp4")).unwrap();
    let scene = scene_importing(dir.path(), "./lib.imp4");
    let checked = check_quickly(&scene).unwrap();
    assert_eq!(
        import_reason(&checked),
        Unreadable::NotAFile(FileKind::Directory)
    );
    assert_eq!(
        root_reason(dir.path()),
        Unreadable::NotAFile(FileKind::Directory)
    );
}

#[test]
fn a_device_is_refused() {
    // An import without an extension gets `.imp4`, so /dev/zero is reached
    // through a link (and, as the root file, directly).
    let dir = tempfile::tempdir().unwrap();
    let link = dir.path().join("zero.imp4");
    std::os::unix::fs::symlink("/dev/zero", &link).unwrap();
    let scene = scene_importing(dir.path(), &link.display().to_string());
    let checked = check_quickly(&scene).unwrap();
    assert_eq!(
        import_reason(&checked),
        Unreadable::NotAFile(FileKind::CharDevice)
    );
    assert_eq!(
        root_reason(Path::new("/dev/zero")),
        Unreadable::NotAFile(FileKind::CharDevice)
    );
}

#[test]
fn a_file_over_the_limit_is_refused_and_one_at_it_is_read() {
    let dir = tempfile::tempdir().unwrap();
    let big = dir.path().join("big.imp4");
    // Sparse: no disk is used for the zeros.
    std::fs::File::create(&big)
        .unwrap()
        .set_len(MAX_FILE_BYTES + 1)
        .unwrap();
    let scene = scene_importing(dir.path(), "./big.imp4");
    let checked = check_quickly(&scene).unwrap();
    let limit = MAX_FILE_BYTES;
    assert_eq!(import_reason(&checked), Unreadable::TooLarge { limit });
    assert_eq!(root_reason(&big), Unreadable::TooLarge { limit });

    // At the limit it is read (and is a syntax error: NUL characters).
    std::fs::File::create(&big)
        .unwrap()
        .set_len(MAX_FILE_BYTES)
        .unwrap();
    let checked = check_quickly(&scene).unwrap();
    assert!(checked.has_errors());
    assert!(!checked
        .problems
        .iter()
        .any(|p| matches!(p, Problem::Check(CheckError::ImportNotFound { .. }))));
}

/// Each import within the per-file limit, but five of them together past
/// the limit for a whole scene: the fifth is refused, so that importing
/// many large files cannot exhaust memory.
#[test]
fn imports_together_are_bounded() {
    let dir = tempfile::tempdir().unwrap();
    let part = MAX_SOURCE_BYTES / 4 - 1024;
    assert!(part <= MAX_FILE_BYTES);
    let mut imports = String::new();
    for k in 0..5 {
        // Sparse files of zeros: each is read, and is a syntax error.
        let path = dir.path().join(format!("part{k}.imp4"));
        std::fs::File::create(&path).unwrap().set_len(part).unwrap();
        imports += &format!("import \"./part{k}.imp4\";\n");
    }
    let scene = dir.path().join("many.imp4");
    std::fs::write(&scene, imports).unwrap();
    let checked = check_quickly(&scene).unwrap();
    let refused: Vec<_> = checked
        .problems
        .iter()
        .filter_map(|p| match p {
            Problem::Check(CheckError::ImportNotFound { reason, .. }) => Some(reason.clone()),
            _ => None,
        })
        .collect();
    let limit = MAX_SOURCE_BYTES;
    assert_eq!(
        refused,
        [Unreadable::OverTotal { limit }],
        "{:?}",
        checked.problems
    );
}

#[test]
fn the_command_line_says_it_cannot_read_a_pipe_and_exits_two() {
    let dir = tempfile::tempdir().unwrap();
    let pipe = dir.path().join("pipe.imp4");
    mkfifo(&pipe);
    let output = Command::new(env!("CARGO_BIN_EXE_imp4"))
        .args(["check".as_ref(), pipe.as_os_str()])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("cannot read") && stderr.contains("a named pipe"),
        "{stderr}"
    );

    let scene = scene_importing(dir.path(), "./pipe.imp4");
    let output = Command::new(env!("CARGO_BIN_EXE_imp4"))
        .args(["check".as_ref(), scene.as_os_str()])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert_eq!(output.status.code(), Some(1), "{stdout}");
    assert!(
        stdout.contains("cannot import `") && stdout.contains("it is a named pipe"),
        "{stdout}"
    );
}
