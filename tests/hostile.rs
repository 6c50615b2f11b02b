//! The corpus of hostile scenes in tests/hostile/: inputs that once hung,
//! exhausted memory, panicked or were silently misread. Each file's first
//! line says how a run must end:
//!
//! - `// expect: error`: `imp4 check` exits 1 with located diagnostics,
//!   whose text is snapshot-tested;
//! - `// expect: picture`: `imp4 check` exits 0, and `imp4c` renders it on
//!   the CPU at 32 x 32 (exit 0, a 32 x 32 PNG). A second line
//!   `// args: ...` replaces those render flags.
//!
//! The binaries are run as a user runs them, so a panic (exit 3 with the
//! internal-error line) or a stack overflow (a signal) fails the test. A
//! run that has not ended after [`NO_END`] is killed and fails the test:
//! that bound is a guard against hangs, far above any expected time, and
//! no timing is asserted.

mod common;

use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use common::{imp4_files, root};

const NO_END: Duration = Duration::from_secs(300);

enum Expect {
    Error,
    Picture { args: Vec<String> },
}

fn expectation(file: &str) -> Expect {
    let text = std::fs::read_to_string(root().join(file))
        .unwrap_or_else(|e| panic!("cannot read {file}: {e}"));
    let mut lines = text.lines();
    let args = |line: Option<&str>| match line.and_then(|l| l.strip_prefix("// args:")) {
        Some(args) => args.split_whitespace().map(String::from).collect(),
        None => ["--backend", "cpu", "--width", "32", "--height", "32"]
            .map(String::from)
            .to_vec(),
    };
    match lines.next() {
        Some("// expect: error") => Expect::Error,
        Some("// expect: picture") => Expect::Picture {
            args: args(lines.next()),
        },
        other => panic!("{file}: the first line must be `// expect: error` or `// expect: picture`, not {other:?}"),
    }
}

/// Runs `command` in the repository root, killing it after [`NO_END`].
fn run(mut command: Command, what: &str) -> Output {
    command
        .current_dir(root())
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    let mut child = command
        .spawn()
        .unwrap_or_else(|e| panic!("cannot start {what}: {e}"));
    let start = Instant::now();
    while child.try_wait().expect("cannot wait").is_none() {
        if start.elapsed() > NO_END {
            child.kill().ok();
            panic!("{what} had not ended after {NO_END:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().expect("cannot read its output")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn check(file: &str) -> Output {
    let mut command = Command::new(env!("CARGO_BIN_EXE_imp4"));
    command.args(["check", file]);
    run(command, &format!("imp4 check {file}"))
}

#[test]
fn every_hostile_scene_ends_as_its_first_line_says() {
    let files = imp4_files("tests/hostile");
    assert!(!files.is_empty(), "the corpus is missing");
    let out = tempfile::tempdir().expect("cannot make a temporary folder");
    for file in files {
        let checked = check(&file);
        let (stdout, stderr) = (text(&checked.stdout), text(&checked.stderr));
        let report = format!(
            "{file}: imp4 check exited {:?}\n{stdout}{stderr}",
            checked.status.code()
        );
        assert!(!stderr.contains("internal error"), "{report}");
        match expectation(&file) {
            Expect::Error => {
                assert_eq!(checked.status.code(), Some(1), "{report}");
                assert!(stdout.contains("error"), "{report}");
                assert!(stdout.contains("┌─ "), "no diagnostic is located: {report}");
                let name = file
                    .trim_start_matches("tests/hostile/")
                    .trim_end_matches(".imp4");
                insta::assert_snapshot!(name, stdout);
            }
            Expect::Picture { args } => {
                assert_eq!(checked.status.code(), Some(0), "{report}");
                let png = out.path().join("out.png");
                let _ = std::fs::remove_file(&png);
                let mut command = Command::new(env!("CARGO_BIN_EXE_imp4c"));
                command.arg(&file).arg("-o").arg(&png).args(&args);
                let rendered = run(command, &format!("imp4c {file}"));
                let report = format!(
                    "{file}: imp4c exited {:?}\n{}",
                    rendered.status.code(),
                    text(&rendered.stderr)
                );
                assert_eq!(rendered.status.code(), Some(0), "{report}");
                let (width, height) = png_size(&png);
                let wanted = |flag: &str| {
                    args.iter()
                        .position(|a| a == flag)
                        .map(|i| args[i + 1].parse::<u32>().expect("a size"))
                };
                if let (Some(w), Some(h)) = (wanted("--width"), wanted("--height")) {
                    assert_eq!((width, height), (w, h), "{report}");
                }
            }
        }
    }
}

fn png_size(path: &Path) -> (u32, u32) {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("no PNG at {path:?}: {e}"));
    let reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .expect("a valid PNG");
    let info = reader.info();
    (info.width, info.height)
}
