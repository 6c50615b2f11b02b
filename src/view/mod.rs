//! `imp4 view`: the interactive viewer, a winit window with a wgpu surface
//! and egui panels over the shared [`crate::render`] engine.
//!
//! In: a scene file. Out: a window that shows the slice or the volume
//! view, turns the camera in the six planes of R^4 (and the volume view's
//! orbit camera round its cube), drags params, reloads the scene when it
//! is saved, saves the view as a PNG and a scene that reproduces it, and
//! exports the slice as a glTF mesh.
//!
//! What holds: the state ([`state`]) is a plain struct updated by pure
//! functions of the user's inputs and tested without a window; the window
//! code only draws it. The state, the turns, the previews' sizes and the
//! saved view's splice need no window, so they are built with `render`
//! alone, for the browser playground (web/), which drives the same state
//! and saves the same scene; the rest needs `cli`.

#[cfg(feature = "cli")]
pub mod controls;
#[cfg(feature = "cli")]
pub mod export;
#[cfg(feature = "cli")]
pub mod gizmo;
#[cfg(feature = "cli")]
pub mod panel;
pub mod preview;
pub mod save;
#[cfg(feature = "cli")]
pub mod session;
pub mod state;
pub mod turn;
#[cfg(feature = "cli")]
pub mod watch;
#[cfg(feature = "cli")]
pub mod window;
#[cfg(feature = "cli")]
pub mod worker;
