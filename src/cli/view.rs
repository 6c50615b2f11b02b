//! `imp4 view SCENE [--width W] [--height H] [--backend gpu|cpu|auto]`:
//! checks the scene, then opens the viewer's window on it.
//!
//! In: the flags. Out: an exit code: 0 when the user quits, 2 for a bad
//! flag, an unreadable file or no window, 1 when the scene has errors
//! (printed as `imp4 check` prints them). Errors found after the window is
//! open never close it (the session shows them).

use std::path::PathBuf;

use clap::Args;
use winit::event_loop::EventLoop;

use super::render::check_flag;
use super::{EXIT_ERRORS, EXIT_USAGE};
use crate::ir::settings;
use crate::render::Backend;
use crate::view::session::{load, Session};
use crate::view::window::{self, Wake};
use crate::view::worker::{Worker, STOP_WAIT};

#[derive(Args, Debug)]
pub struct ViewArgs {
    /// The scene file to view.
    pub scene: PathBuf,
    /// Picture width in pixels, instead of the scene's.
    #[arg(long, value_name = "W")]
    pub width: Option<u32>,
    /// Picture height in pixels, instead of the scene's.
    #[arg(long, value_name = "H")]
    pub height: Option<u32>,
    /// Which renderer draws the picture.
    #[arg(long, value_enum, default_value = "auto")]
    pub backend: Backend,
}

pub fn view_command(args: &ViewArgs) -> u8 {
    let sizes = check_flag(&settings::WIDTH, args.width)
        .and_then(|w| Ok((w, check_flag(&settings::HEIGHT, args.height)?)));
    let (width, height) = match sizes {
        Ok(sizes) => sizes,
        Err(message) => {
            eprintln!("error: {message}");
            return EXIT_USAGE;
        }
    };
    let loaded = match load(&args.scene) {
        Ok(loaded) => loaded,
        Err(not_loaded) => {
            eprint!("{}", not_loaded.for_stderr);
            let unreadable = not_loaded.report.starts_with("error: cannot read");
            return if unreadable { EXIT_USAGE } else { EXIT_ERRORS };
        }
    };
    let event_loop = match EventLoop::<Wake>::with_user_event().build() {
        Ok(event_loop) => event_loop,
        Err(error) => {
            eprintln!("error: cannot open a window: {error}\nnote: imp4 view needs a display (X11 or Wayland)");
            return EXIT_USAGE;
        }
    };
    let proxy = event_loop.create_proxy();
    let worker = Worker::start(args.backend, move || {
        let _ = proxy.send_event(Wake::Render);
    });
    let size = [
        width.unwrap_or(loaded.scene.render.width),
        height.unwrap_or(loaded.scene.render.height),
    ];
    let mut session = Session::new(args.scene.clone(), loaded, worker);
    let code = match window::run(event_loop, &mut session, size) {
        Ok(()) => 0,
        Err(message) => {
            eprintln!("error: {message}");
            EXIT_USAGE
        }
    };
    if !session.stop_rendering(STOP_WAIT) {
        exit_beside_a_busy_thread(code);
    }
    code
}

/// Ends the process at once, skipping exit handlers: the render thread is
/// still drawing, and a driver's handlers run beside it may tear the
/// driver down under it (a crash where the user asked to quit).
fn exit_beside_a_busy_thread(code: u8) -> ! {
    use std::io::Write;
    let _ = std::io::stdout().flush();
    let _ = std::io::stderr().flush();
    #[cfg(unix)]
    // SAFETY: `_exit` ends the process without touching its memory; the
    // output streams were flushed above.
    unsafe {
        libc::_exit(code.into())
    }
    #[cfg(not(unix))]
    std::process::exit(code.into())
}
