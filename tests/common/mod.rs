//! Helpers shared by the integration tests.

#![allow(dead_code)] // each test crate uses its own part of this module

pub mod rng;

use std::path::{Path, PathBuf};

use imp4::check::Checked;
use imp4::diagnostics::render;

/// The repository root; tests run from here so that rendered paths are relative.
pub fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Checks `relative` (a path from the repository root), with the current
/// folder set to the root so that the file names in messages are relative.
pub fn check_relative(relative: &str) -> Checked {
    std::env::set_current_dir(root()).expect("cannot enter the repository root");
    imp4::check::check_file(Path::new(relative))
        .unwrap_or_else(|e| panic!("cannot read {relative}: {e}"))
}

/// Every rendered problem of a check, for failure messages and snapshots.
pub fn rendered(checked: &Checked) -> String {
    render(&checked.sources, &checked.problems)
}

/// The `.imp4` files in `folder` (relative to the root), sorted, as relative paths.
pub fn imp4_files(folder: &str) -> Vec<String> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(root().join(folder))
        .unwrap_or_else(|e| panic!("cannot list {folder}: {e}"))
        .map(|entry| entry.expect("cannot read a folder entry").path())
        .filter(|path| path.extension().is_some_and(|e| e == "imp4"))
        .collect();
    files.sort();
    files
        .iter()
        .map(|path| format!("{folder}/{}", path.file_name().unwrap().to_string_lossy()))
        .collect()
}
