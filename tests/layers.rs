//! The crate's layering, read from its `use` lines: the top-level modules
//! import only from the layers the README's Layout section puts below them
//! (or their own), and the modules inside each top-level module import each
//! other without a cycle. A module and its own parent are not counted as
//! importing each other: the parent's file is the facade and shared
//! vocabulary of its children (`ir` defines `Scene` and re-exports
//! `ir::look`'s types), so only siblings can form a cycle.
//!
//! A module is named by its path under `src/` (`render::cpu`); an import
//! counts for the longest module prefix of its path, down to a module of a
//! top-level one (`crate::render::gpu::tiles::X` counts for `render::gpu`),
//! and `super::` and `self::` are resolved from the importing file.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// Every module under `src/`, as its path segments, with its file's text.
fn modules() -> BTreeMap<Vec<String>, String> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut modules = BTreeMap::new();
    let mut folders = vec![src.clone()];
    while let Some(folder) = folders.pop() {
        for entry in std::fs::read_dir(&folder).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                folders.push(path);
                continue;
            }
            if path.extension().is_none_or(|e| e != "rs") {
                continue;
            }
            let relative = path.strip_prefix(&src).unwrap().with_extension("");
            let mut segments: Vec<String> = relative
                .iter()
                .map(|s| s.to_string_lossy().into_owned())
                .collect();
            if segments.last().is_some_and(|s| s == "mod" || s == "lib") {
                segments.pop();
            }
            if segments.first().is_some_and(|s| s == "bin") {
                continue;
            }
            modules.insert(segments, std::fs::read_to_string(&path).unwrap());
        }
    }
    modules
}

/// The paths a file's `use` items name, outside `#[cfg(test)]` modules,
/// each as written (`crate::render::Picture`, `super::rules::X`).
fn used_paths(text: &str) -> Vec<String> {
    let code = match text.find("#[cfg(test)]\nmod tests") {
        Some(end) => &text[..end],
        None => text,
    };
    let mut paths = Vec::new();
    let mut rest = code;
    while let Some(start) = find_use(rest) {
        let item = &rest[start..];
        let end = item.find(';').unwrap_or(item.len());
        expand(item["use ".len()..end].trim(), "", &mut paths);
        rest = &item[end..];
    }
    paths
}

/// The next `use` or `pub use` (of any visibility) at the start of a line.
fn find_use(text: &str) -> Option<usize> {
    let mut offset = 0;
    for line in text.split_inclusive('\n') {
        let trimmed = line.trim_start();
        let visibility_end = if trimmed.starts_with("pub") {
            trimmed.find(' ').map_or(0, |i| i + 1)
        } else {
            0
        };
        if trimmed[visibility_end..].starts_with("use ") {
            return Some(offset + (line.len() - trimmed.len()) + visibility_end);
        }
        offset += line.len();
    }
    None
}

/// The paths of a use tree such as `a::{b, c::{d, e}}`.
fn expand(tree: &str, prefix: &str, out: &mut Vec<String>) {
    let tree = tree.trim();
    match tree.find('{') {
        None => {
            let path = tree.split(" as ").next().unwrap().trim();
            if !path.is_empty() {
                out.push(format!("{prefix}{path}"));
            }
        }
        Some(open) => {
            let head = &tree[..open];
            let inner = &tree[open + 1..tree.rfind('}').unwrap()];
            let mut depth = 0;
            let mut start = 0;
            for (i, c) in inner.char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' => depth -= 1,
                    ',' if depth == 0 => {
                        expand(&inner[start..i], &format!("{prefix}{head}"), out);
                        start = i + 1;
                    }
                    _ => {}
                }
            }
            expand(&inner[start..], &format!("{prefix}{head}"), out);
        }
    }
}

/// The module (at most two deep) that `path`, used in `module`, imports
/// from, if it is one of the crate's.
fn target(module: &[String], path: &str, known: &BTreeSet<Vec<String>>) -> Option<Vec<String>> {
    let mut segments: Vec<&str> = path.split("::").map(str::trim).collect();
    let mut absolute: Vec<String> = match segments.first()? {
        &"crate" => {
            segments.remove(0);
            Vec::new()
        }
        &"super" | &"self" => {
            let mut base = module.to_vec();
            while let Some(&first) = segments.first() {
                match first {
                    "super" => {
                        base.pop();
                    }
                    "self" => {}
                    _ => break,
                }
                segments.remove(0);
            }
            base
        }
        // `use name::...` names a child module of this one, or an extern crate.
        first => {
            let mut child = module.to_vec();
            child.push(first.to_string());
            if !known.contains(&child) {
                return None;
            }
            segments.remove(0);
            child
        }
    };
    absolute.extend(segments.iter().map(|s| s.to_string()));
    (1..=absolute.len().min(2))
        .rev()
        .map(|n| absolute[..n].to_vec())
        .find(|prefix| known.contains(prefix))
}

/// The import graph between modules at most two deep.
fn graph() -> BTreeMap<Vec<String>, BTreeSet<Vec<String>>> {
    let modules = modules();
    let known: BTreeSet<Vec<String>> = modules.keys().cloned().collect();
    let mut edges: BTreeMap<Vec<String>, BTreeSet<Vec<String>>> = BTreeMap::new();
    for (module, text) in &modules {
        let from: Vec<String> = module.iter().take(2).cloned().collect();
        if from.is_empty() {
            continue; // lib.rs: the crate's re-exports
        }
        for path in used_paths(text) {
            if let Some(to) = target(module, &path, &known) {
                let related = to.starts_with(&from) || from.starts_with(&to);
                if !related {
                    edges.entry(from.clone()).or_default().insert(to);
                }
            }
        }
    }
    edges
}

/// The layers of the README's Layout section, lowest first: each line
/// `N. `a`, `b`: ...` names the top-level modules of layer N.
fn layers() -> BTreeMap<String, usize> {
    let readme =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md")).unwrap();
    let layout = &readme[readme.find("## Layout").expect("a Layout section")..];
    let mut layers = BTreeMap::new();
    for line in layout.lines().skip(1) {
        if line.starts_with("## ") {
            break;
        }
        let Some((number, rest)) = line.split_once(". ") else {
            continue;
        };
        let Ok(level) = number.trim().parse::<usize>() else {
            continue;
        };
        let names = rest.split(':').next().unwrap();
        for name in names.split(',') {
            let name = name.trim().trim_matches('`');
            layers.insert(name.to_string(), level);
        }
    }
    layers
}

#[test]
fn top_level_modules_import_only_from_layers_below_or_their_own() {
    let layers = layers();
    let mut wrong = Vec::new();
    for (from, targets) in graph() {
        let from_top = &from[0];
        let Some(&level) = layers.get(from_top) else {
            wrong.push(format!("`{from_top}` is in no layer of the README"));
            continue;
        };
        for to in targets {
            let to_top = &to[0];
            match layers.get(to_top) {
                Some(&other) if other > level => wrong.push(format!(
                    "{} (layer {level}) imports {} (layer {other})",
                    from.join("::"),
                    to.join("::")
                )),
                Some(&other) if other == level && to_top != from_top => wrong.push(format!(
                    "{} imports {}, of the same layer {level}",
                    from.join("::"),
                    to.join("::")
                )),
                None => wrong.push(format!("`{to_top}` is in no layer of the README")),
                _ => {}
            }
        }
    }
    wrong.sort();
    wrong.dedup();
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

#[test]
fn no_modules_import_each_other_in_a_cycle() {
    let graph = graph();
    // Depth-first search for a back edge, from every module in turn.
    fn visit(
        node: &Vec<String>,
        graph: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>,
        path: &mut Vec<Vec<String>>,
        done: &mut BTreeSet<Vec<String>>,
        cycles: &mut Vec<String>,
    ) {
        if let Some(at) = path.iter().position(|n| n == node) {
            let names: Vec<String> = path[at..].iter().map(|n| n.join("::")).collect();
            cycles.push(format!("{} -> {}", names.join(" -> "), node.join("::")));
            return;
        }
        if !done.insert(node.clone()) {
            return;
        }
        path.push(node.clone());
        for next in graph.get(node).into_iter().flatten() {
            visit(next, graph, path, done, cycles);
        }
        path.pop();
    }
    let mut cycles = Vec::new();
    let mut done = BTreeSet::new();
    for node in graph.keys() {
        visit(node, &graph, &mut Vec::new(), &mut done, &mut cycles);
    }
    assert!(cycles.is_empty(), "import cycles:\n{}", cycles.join("\n"));
}

#[test]
fn the_use_parser_reads_nested_trees() {
    let mut out = Vec::new();
    expand("crate::a::{b, c::{d, e as f}}", "", &mut out);
    assert_eq!(out, ["crate::a::b", "crate::a::c::d", "crate::a::c::e"]);
    let text = "use std::fs;\npub(super) use crate::x::{\n    y,\n    z,\n};\n";
    assert_eq!(used_paths(text), ["std::fs", "crate::x::y", "crate::x::z"]);
}
