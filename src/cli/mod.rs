//! The command-line tools: `imp4` (day-to-day: `check`, `eval`, `info`,
//! `view`) and `imp4c` (compile and render). Each command returns its exit
//! code; the binaries in `src/bin/` only parse arguments and exit.
//!
//! Exit codes: 0 success, 1 the scene has errors, 2 usage or I/O errors,
//! 3 an internal compiler error (a bug in imp4, reported as such). A panic
//! anywhere is one of those: [`guarded`] turns it into the one line of
//! [`internal_error`] and code 3.

pub mod animate;
mod check;
mod compile;
mod completions;
mod eval;
mod farm;
mod flags;
mod info;
mod join;
mod mesh;
mod params;
mod render;
mod view;

pub use crate::render::Backend;
pub use check::{check_command, CheckArgs, Format};
pub use compile::{compile_command, CompileArgs, Emit};
pub use completions::{completions_command, CompletionsArgs, Imp4c, Tool};
pub use eval::{enclose, eval_command, EvalArgs};
pub use flags::RenderArgs;
pub use info::{info_command, info_json, InfoArgs};
pub use join::{join_command, JoinArgs};
pub use params::param_values;
pub use render::MAX_SIZE;
pub use view::{view_command, ViewArgs};

use std::io::IsTerminal;
use std::panic::{self, PanicHookInfo, UnwindSafe};
use std::path::Path;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

use crate::check::check_file;
use crate::codegen::wgsl::InvalidShader;
use crate::diagnostics::{colors, render_colored, Sources};
use crate::ir::Scene;

/// The scene has errors.
pub const EXIT_ERRORS: u8 = 1;
/// A usage or I/O error.
pub const EXIT_USAGE: u8 = 2;
/// A bug in imp4 itself (a generated shader that does not validate).
pub const EXIT_INTERNAL: u8 = 3;

/// The line an internal error (a bug in imp4, exit code
/// [`EXIT_INTERNAL`]) is reported with.
pub fn internal_error(message: &str) -> String {
    format!("internal error: {message} (this is a bug in imp4; please report it)")
}

/// The report of a generated shader that naga rejects: the internal-error
/// line, then naga's diagnostic.
pub fn invalid_shader(invalid: &InvalidShader) -> String {
    format!(
        "{}\n{}",
        internal_error("the generated WGSL does not validate"),
        invalid.diagnostic
    )
}

/// Checks the scene at `path`, printing its diagnostics on stderr; the
/// scene with its sources (for diagnostics of its looks at other param
/// values), or the exit code to stop with when there is no scene to work on.
fn load_scene(path: &Path) -> Result<(Scene, Sources), u8> {
    let checked = match check_file(path) {
        Ok(checked) => checked,
        Err(error) => {
            eprintln!("error: cannot read {}: {error}", path.display());
            return Err(EXIT_USAGE);
        }
    };
    let color = colors(std::io::stderr().is_terminal());
    eprint!(
        "{}",
        render_colored(&checked.sources, &checked.problems, color)
    );
    match checked.scene {
        Some(scene) => Ok((scene, checked.sources)),
        None => {
            if !checked.has_errors() {
                eprintln!(
                    "error: {} is a library (definitions only): it has no surface or camera",
                    path.display()
                );
            }
            Err(EXIT_ERRORS)
        }
    }
}

/// Mesa's Vulkan drivers probe for Wayland when wgpu looks for an adapter,
/// and on a machine without a desktop session print "XDG_RUNTIME_DIR is
/// invalid or not set" on stderr. `imp4c` never opens a window (only
/// `imp4 view` does, and `imp4` does not call this), so when the variable
/// is unset it is pointed at the temporary folder. Call it first in
/// `main`, while the process has one thread.
pub fn quiet_headless_gpu_probe() {
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        std::env::set_var("XDG_RUNTIME_DIR", std::env::temp_dir());
    }
}

/// Lets a closed standard output end the process quietly, as it ends
/// `cat`: Rust ignores SIGPIPE, so `imp4c --emit ir scene.imp4 | head`
/// would otherwise panic in `print!` once `head` has read enough. Call it
/// first in `main`.
pub fn restore_sigpipe() {
    #[cfg(unix)]
    // SAFETY: called while the process has one thread; SIG_DFL is a valid
    // disposition for SIGPIPE.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

/// Makes a write to a closed pipe an error instead of the end of the
/// process: for the pipe to ffmpeg, whose failure imp4c must report.
pub fn ignore_sigpipe() {
    #[cfg(unix)]
    // SAFETY: SIG_IGN is a valid disposition for SIGPIPE, and signal() is
    // safe to call from any thread.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_IGN);
    }
}

/// Exits with `code`, for the binaries' `main`.
pub fn exit(code: u8) -> ExitCode {
    ExitCode::from(code)
}

/// Runs a command, turning a panic on any of its threads into
/// [`internal_error`] on stderr and [`EXIT_INTERNAL`]. The panic
/// unwinds to here rather than exiting where it happened, so that the
/// temporary files of unfinished outputs are removed on the way. Call it
/// once, from `main`: it replaces the process's panic hook.
pub fn guarded(command: impl FnOnce() -> u8 + UnwindSafe) -> u8 {
    panic::set_hook(Box::new(report_panic));
    panic::catch_unwind(command).unwrap_or(EXIT_INTERNAL)
}

/// The panic hook: one line for the first panic of the process (a panic
/// on a worker thread may be followed by others as the work unwinds), and
/// the backtrace when `RUST_BACKTRACE` asks for it.
fn report_panic(info: &PanicHookInfo<'_>) {
    static REPORTED: AtomicBool = AtomicBool::new(false);
    if REPORTED.swap(true, Ordering::SeqCst) {
        return;
    }
    let payload = info.payload();
    let message = payload
        .downcast_ref::<&str>()
        .copied()
        .or_else(|| payload.downcast_ref::<String>().map(String::as_str))
        .unwrap_or("a panic with no message");
    let message = match info.location() {
        Some(at) => format!("{message} at {}:{}", at.file(), at.line()),
        None => message.to_string(),
    };
    eprintln!("{}", internal_error(&message));
    if std::env::var_os("RUST_BACKTRACE").is_some_and(|v| v != "0") {
        eprintln!("{}", std::backtrace::Backtrace::force_capture());
    }
}
