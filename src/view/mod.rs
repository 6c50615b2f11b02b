//! `imp4 view SCENE`: the interactive viewer. A window shows the scene as
//! the camera is turned and the params are moved, re-renders when the
//! scene file or its imports change on disk, and saves the current view
//! (F12 or the Save button) as a PNG beside the scene together with a
//! `.imp4` scene that reproduces it ([`save`]).

pub mod save;
