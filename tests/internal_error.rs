//! A panic anywhere in a command is reported as a bug in one line and
//! exit code 3, not Rust's default message and code 101.
//!
//! The hook is process-wide, so the test runs the panicking command in a
//! child process: this test binary again, told by an environment variable
//! to be the child.

use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};

const CHILD: &str = "IMP4_TEST_PANIC_CHILD";

#[test]
fn a_panic_on_any_thread_is_one_internal_error_line_and_exit_3() {
    if std::env::var_os(CHILD).is_some() {
        let code = imp4::cli::guarded(|| {
            // Two worker threads panic, as rayon's would; one line is printed.
            std::thread::scope(|scope| {
                let workers: Vec<_> = (0..2)
                    .map(|_| scope.spawn(|| panic!("the fixture panics")))
                    .collect();
                for worker in workers {
                    let _ = worker.join();
                }
            });
            unreachable!("a scope with a panicked thread panics")
        });
        std::process::exit(i32::from(code));
    }
    let output = Command::new(std::env::current_exe().unwrap())
        .args([
            "a_panic_on_any_thread_is_one_internal_error_line_and_exit_3",
            "--exact",
            "--nocapture",
        ])
        .env(CHILD, "1")
        .env_remove("RUST_BACKTRACE")
        .output()
        .expect("cannot run the child");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(3), "{stderr}");
    let lines: Vec<&str> = stderr
        .lines()
        .filter(|l| l.starts_with("internal error: "))
        .collect();
    assert_eq!(lines.len(), 1, "{stderr}");
    assert!(
        lines[0].starts_with("internal error: the fixture panics at tests/internal_error.rs:")
            && lines[0].ends_with(" (this is a bug in imp4; please report it)"),
        "{stderr}"
    );
    assert!(!stderr.contains("panicked at"), "{stderr}");
}

/// `imp4c --emit ir big.imp4 | head -1`: the reader closes the pipe early,
/// and imp4c ends as `cat` would, not with a panic in `print!`.
#[test]
#[cfg(unix)]
fn a_closed_standard_output_ends_the_process_quietly() {
    use std::os::unix::process::ExitStatusExt;
    let folder = tempfile::tempdir().unwrap();
    let scene = folder.path().join("big.imp4");
    let terms: String = (0..20_000).map(|i| format!(" + {i} * x * y")).collect();
    std::fs::write(
        &scene,
        format!(
            "surface s {{ f(x, y, z, w) = x * x + y * y + z * z + w * w - 1{terms}; domain = box(-2, 2); }}\n\
             camera {{ from = (0, 0, 0, 4); to = (0, 0, 0, 0); }}\n\
             light point {{ position = (4, 4, 4, 4); }}\n"
        ),
    )
    .unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_imp4c"))
        .arg(&scene)
        .args(["--emit", "ir"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut first)
        .unwrap();
    // The pipe is closed here, with most of the output unread.
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!first.is_empty());
    assert!(!stderr.contains("internal error"), "{stderr}");
    assert_eq!(output.status.signal(), Some(libc::SIGPIPE), "{stderr}");
}
