//! Running the `imp4c` and `imp4` binaries in a folder of a test's own.

use std::path::Path;
use std::process::{Command, Output};

/// `imp4c ARGS`, run in `dir`, to completion.
pub fn imp4c(args: &[&str], dir: &Path) -> Output {
    imp4c_command(args, dir).output().expect("cannot run imp4c")
}

/// `imp4 ARGS`, run in `dir`, to completion.
pub fn imp4(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_imp4"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("cannot run imp4")
}

/// The `imp4c ARGS` command in `dir`, to be run as a test needs.
pub fn imp4c_command(args: &[&str], dir: &Path) -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_imp4c"));
    command.args(args).current_dir(dir);
    command
}

/// A run's standard error, as text.
pub fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

/// Fails the test, showing standard error, unless the run succeeded.
pub fn succeeded(output: &Output, what: &str) {
    assert!(output.status.success(), "{what}: {}", stderr(output));
}

/// The path of the example scene `name` (`tiger.imp4`).
pub fn example(name: &str) -> String {
    format!("{}/examples/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// Runs `imp4c SCENE FLAGS` in `dir` for each case and checks that it is
/// a usage error (exit code 2) whose message says `message`.
pub fn assert_usage_errors(scene: &str, cases: &[(&[&str], &str)], dir: &Path) {
    for (flags, message) in cases {
        let mut args = vec![scene];
        args.extend_from_slice(flags);
        let output = imp4c(&args, dir);
        assert_eq!(output.status.code(), Some(2), "{flags:?}");
        assert!(
            stderr(&output).contains(message),
            "{flags:?}: {}",
            stderr(&output)
        );
    }
}
