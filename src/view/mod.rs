//! The interactive viewer, `imp4 view SCENE`: the scene drawn in a window,
//! re-checked and redrawn whenever the scene file or one of its imports is
//! saved ([`watch`]).

pub mod watch;
