//! Code generators: a checked [`Scene`](crate::ir::Scene) as source text
//! in another language (`imp4c SCENE --emit rust`, `--emit wgsl`).
//!
//! In: a scene from the checker. Out: one self-contained source text per
//! call. [`rust`] writes Rust functions for F, its interval extension and
//! its gradient; [`build`] wraps it for users' build scripts; [`wgsl`]
//! writes the GPU renderer's ray-cast shader.
//!
//! Invariants shared by the back ends:
//! - Output depends only on the scene: nothing iterates a hash map, and
//!   names are chosen in scene order by one [`Namer`].
//! - The field DAG is walked in arena (topological) order, never
//!   recursively, so any depth of expression is fine.
//! - Text is written through a [`Writer`] that owns the indentation, so
//!   every back end indents the same way (4 spaces a level).

pub mod build;
pub mod rust;
pub mod wgsl;

pub use rust::{emit_rust, emit_rust_from};
pub use wgsl::emit_wgsl;

use std::collections::BTreeSet;

use crate::ir::{Context, NodeId};

/// How many times each node up to the last root is used: once per
/// appearance in `roots`, plus once per operand slot of every used node.
/// Unused nodes count 0. One backwards pass over the arena (topological
/// order), so no recursion. A node used more than once gets a `let`.
pub fn use_counts(ctx: &Context, roots: &[NodeId]) -> Vec<u32> {
    let Some(last) = roots.iter().map(|id| id.index()).max() else {
        return Vec::new();
    };
    let mut uses = vec![0u32; last + 1];
    for root in roots {
        uses[root.index()] += 1;
    }
    for (i, node) in ctx.nodes()[..=last].iter().enumerate().rev() {
        if uses[i] > 0 {
            for operand in node.operands() {
                uses[operand.index()] += 1;
            }
        }
    }
    uses
}

/// Indented text, one line at a time.
#[derive(Default)]
pub struct Writer {
    out: String,
    level: usize,
}

impl Writer {
    pub fn new() -> Self {
        Self::default()
    }

    /// One line at the current indentation; an empty `text` is a blank line.
    pub fn line(&mut self, text: &str) {
        if !text.is_empty() {
            for _ in 0..self.level {
                self.out.push_str("    ");
            }
            self.out.push_str(text);
        }
        self.out.push('\n');
    }

    /// Writes `open`, then indents the lines that follow by one level.
    pub fn open(&mut self, open: &str) {
        self.line(open);
        self.indent();
    }

    /// Goes back one level, then writes `close`.
    pub fn close(&mut self, close: &str) {
        self.dedent();
        self.line(close);
    }

    /// Writes `text` one level out, between two indented blocks (`} else {`).
    pub fn reopen(&mut self, text: &str) {
        self.dedent();
        self.open(text);
    }

    pub fn indent(&mut self) {
        self.level += 1;
    }

    pub fn dedent(&mut self) {
        self.level = self.level.saturating_sub(1);
    }

    pub fn finish(self) -> String {
        self.out
    }
}

/// Every Rust keyword (strict, reserved and the 2018+ ones), and the weak
/// keywords that cannot be plain variable names.
const RUST_KEYWORDS: &[&str] = &[
    "Self", "abstract", "as", "async", "await", "become", "box", "break", "const", "continue",
    "crate", "do", "dyn", "else", "enum", "extern", "false", "final", "fn", "for", "gen", "if",
    "impl", "in", "let", "loop", "macro", "match", "mod", "move", "mut", "override", "priv", "pub",
    "ref", "return", "self", "static", "struct", "super", "trait", "true", "try", "type", "typeof",
    "union", "unsafe", "unsized", "use", "virtual", "where", "while", "yield",
];

/// Hands out distinct snake_case Rust identifiers, in the order asked.
#[derive(Clone, Default)]
pub struct Namer {
    taken: BTreeSet<String>,
}

impl Namer {
    pub fn new() -> Self {
        Self::default()
    }

    /// Marks `name` as used without handing it out (an identifier the
    /// generated code defines itself).
    pub fn reserve(&mut self, name: &str) {
        self.taken.insert(name.to_string());
    }

    pub fn is_taken(&self, name: &str) -> bool {
        self.taken.contains(name)
    }

    /// A fresh identifier for `base`: snake_case, never a keyword, never
    /// one handed out or reserved before (`base`, `base_2`, `base_3`, ...).
    pub fn name(&mut self, base: &str) -> String {
        self.distinct(sanitize(base))
    }

    /// A fresh stem for identifiers `STEM_suffix`: like [`Namer::name`],
    /// but a keyword stays as it is (`type` gives `type_point`).
    pub fn stem(&mut self, base: &str) -> String {
        self.distinct(snake_case(base))
    }

    fn distinct(&mut self, stem: String) -> String {
        let mut candidate = stem.clone();
        let mut n = 1;
        while self.taken.contains(&candidate) {
            n += 1;
            candidate = format!("{stem}_{n}");
        }
        self.taken.insert(candidate.clone());
        candidate
    }
}

/// `base` as a snake_case identifier: `CamelCase` becomes `camel_case`,
/// characters other than ASCII letters, digits and `_` become `_`, a
/// leading digit gets a `_` in front and a keyword gets one behind.
pub fn sanitize(base: &str) -> String {
    let mut out = snake_case(base);
    if out == "_" || RUST_KEYWORDS.contains(&out.as_str()) {
        out.push('_');
    }
    out
}

/// `base` in snake_case, with only ASCII letters, digits and `_`, and not
/// starting with a digit; possibly a keyword or `_`.
fn snake_case(base: &str) -> String {
    let mut out = String::with_capacity(base.len() + 2);
    let mut previous_lower = false;
    for c in base.chars() {
        if c.is_ascii_uppercase() {
            if previous_lower {
                out.push('_');
            }
            out.push(c.to_ascii_lowercase());
            previous_lower = false;
        } else if c.is_ascii_alphanumeric() || c == '_' {
            out.push(c);
            previous_lower = c.is_ascii_lowercase() || c.is_ascii_digit();
        } else {
            out.push('_');
            previous_lower = false;
        }
    }
    if out.is_empty() || out.starts_with(|c: char| c.is_ascii_digit()) {
        out.insert(0, '_');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sanitize_makes_snake_case_identifiers() {
        assert_eq!(sanitize("tiger"), "tiger");
        assert_eq!(sanitize("DiTorus3D"), "di_torus3_d");
        assert_eq!(sanitize("ditorus_3"), "ditorus_3");
        assert_eq!(sanitize("3d"), "_3d");
        assert_eq!(sanitize("a-b.c"), "a_b_c");
        assert_eq!(sanitize(""), "__");
        assert_eq!(sanitize("_"), "__");
    }

    #[test]
    fn keywords_are_renamed() {
        assert_eq!(sanitize("fn"), "fn_");
        assert_eq!(sanitize("type"), "type_");
        assert_eq!(sanitize("Self"), "self_");
        assert_eq!(sanitize("self"), "self_");
        assert_eq!(sanitize("match"), "match_");
    }

    #[test]
    fn namer_avoids_collisions_and_reserved_names() {
        let mut namer = Namer::new();
        namer.reserve("x");
        assert_eq!(namer.name("x"), "x_2");
        assert_eq!(namer.name("Tiger"), "tiger");
        assert_eq!(namer.name("tiger"), "tiger_2");
        assert_eq!(namer.name("type"), "type_");
        assert_eq!(namer.name("type"), "type__2");
        assert!(namer.is_taken("tiger_2"));
        assert_eq!(namer.stem("fn"), "fn");
        assert_eq!(namer.stem("Fn"), "fn_2");
    }

    #[test]
    fn writer_indents_by_four_spaces() {
        let mut w = Writer::new();
        w.open("fn f() {");
        w.line("let a = 1;");
        w.line("");
        w.open("if a {");
        w.line("b");
        w.reopen("} else {");
        w.line("c");
        w.close("}");
        w.close("}");
        assert_eq!(
            w.finish(),
            "fn f() {\n    let a = 1;\n\n    if a {\n        b\n    } else {\n        c\n    }\n}\n"
        );
    }
}
