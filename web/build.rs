//! Embeds every example scene (`examples/*.imp4`, `examples/volume/*.imp4`)
//! in the wasm: the page's examples menu and `?example=NAME` read them
//! from there, since the browser has no file system. Out:
//! `$OUT_DIR/examples.rs`, a sorted table of (NAME, text), NAME the path
//! under examples/ without `.imp4` (`tiger`, `volume/tiger_orbit`).

use std::path::{Path, PathBuf};

fn main() {
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples");
    let mut entries: Vec<(String, PathBuf)> = Vec::new();
    for (folder, prefix) in [(examples.clone(), ""), (examples.join("volume"), "volume/")] {
        println!("cargo:rerun-if-changed={}", folder.display());
        for entry in std::fs::read_dir(&folder).expect("examples/ is readable") {
            let path = entry.expect("examples/ is readable").path();
            if path.extension().is_some_and(|e| e == "imp4") {
                let stem = path.file_stem().unwrap().to_string_lossy();
                entries.push((format!("{prefix}{stem}"), path.canonicalize().unwrap()));
            }
        }
    }
    entries.sort();
    let mut table = String::from("/// Every example scene, as (name, text), sorted by name.\n");
    table.push_str("pub const EXAMPLES: &[(&str, &str)] = &[\n");
    for (name, path) in &entries {
        println!("cargo:rerun-if-changed={}", path.display());
        table.push_str(&format!(
            "    ({name:?}, include_str!({:?})),\n",
            path.display().to_string()
        ));
    }
    table.push_str("];\n");
    let out = Path::new(&std::env::var("OUT_DIR").unwrap()).join("examples.rs");
    std::fs::write(out, table).expect("OUT_DIR is writable");
}
