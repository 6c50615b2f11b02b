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
//! code only draws it.

pub mod controls;
pub mod export;
pub mod gizmo;
pub mod panel;
pub mod save;
pub mod session;
pub mod state;
pub mod turn;
pub mod watch;
pub mod window;
pub mod worker;
