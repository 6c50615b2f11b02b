//! The checker: imports, names, types and inlining, from AST to typed IR.
//!
//! In: a root file's path or text. Out: a [`Checked`] holding every loaded
//! source, every problem found (all of them, not the first), and the
//! [`Scene`] when there were no errors.
//!
//! Phases: `load` parses the root file and, depth first, every file it
//! imports; then the definitions (`const`, `param`, `fn`) of all files
//! become one namespace; every function is checked once on its own; then
//! the root file's scene items are evaluated into the IR (`scene`).
//! Untrusted input is bounded: expressions by the parser's depth limit,
//! calls by [`MAX_CALL_DEPTH`], fields by [`MAX_FIELD_NODES`], the whole
//! inlining work of a check by [`MAX_EXPANSION_STEPS`] and
//! [`MAX_INLINED_CALLS`], imports by
//! [`MAX_IMPORT_DEPTH`], every file read by [`MAX_FILE_BYTES`] and all of
//! them together by [`MAX_SOURCE_BYTES`].

mod call;
mod constant;
mod error;
mod eval;
mod load;
mod problem;
mod scene;
mod scope;
mod value;

use std::cell::Cell;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

pub use error::{Allowed, Arity, CameraDefect, CheckError, FileKind, Unreadable};
pub use eval::{is_builtin, PLANE_NAMES};
pub use load::{read_source, Imports, MAX_FILE_BYTES, MAX_SOURCE_BYTES};
pub use problem::Problem;
pub use value::Type;

use crate::ir::LookError;
use crate::ir::{self, ParamId, Scene};
use crate::source::Sources;
use crate::span::Span;
use crate::syntax::ast::{Expr, FnDef, Ident, Item, Member, Module};

use constant::Constant;

/// The deepest chain of nested function calls that is inlined.
pub const MAX_CALL_DEPTH: usize = 64;
/// The most IR nodes one field (or one function's own check) may have.
/// Nodes are also steps, so this is half of the least step budget,
/// [`MAX_EXPANSION_STEPS`]: one field may not take the whole budget, and a field that is large without
/// calls that multiply is reported as large, not as expanding.
pub const MAX_FIELD_NODES: usize = 500_000;
/// The least work one check may spend evaluating: every expression
/// evaluated, every function call (memoized or not) and every IR node
/// built counts one step, summed over all fields, consts, settings and
/// functions' own checks. A check may take [`STEPS_PER_TOKEN`] steps per
/// token of its sources when that is more, so that a long scene (a
/// polynomial of 100,000 terms) checks, while the budget still bounds the
/// work to a constant times the input (tokens, not bytes: comments cannot
/// buy work). It bounds time and memory for any
/// call pattern: a chain of functions that call the next twice with
/// different arguments doubles at each level, and stops here with an
/// error that names the chain.
pub const MAX_EXPANSION_STEPS: usize = 1_000_000;
/// The steps a check may take per token of its sources, past
/// [`MAX_EXPANSION_STEPS`]: evaluating a token costs at most about two
/// (the expression and the node it builds), and a function is evaluated
/// by its own check and then at each call with new arguments, so a
/// function as long as the whole scene fits once besides its own check.
pub const STEPS_PER_TOKEN: usize = 4;
/// The most calls one check inlines (calls whose arguments no earlier call
/// had: the others are memoized). Each keeps a memo entry of up to a few
/// hundred bytes, so this bounds the check's memory whatever the step
/// budget, which grows with the sources: rotation arguments make new
/// constants without building nodes, so only this stops a chain of them.
pub const MAX_INLINED_CALLS: usize = 250_000;
/// The longest chain of imports.
pub const MAX_IMPORT_DEPTH: usize = 32;
/// The most candidate names one check compares in search of suggestions
/// ("did you mean ...?") for unknown names and functions: thousands of
/// misspelt names among thousands of definitions would otherwise take
/// quadratic time. Past it, errors come without suggestions.
pub const SUGGESTION_BUDGET: usize = 1_000_000;
/// The longest name that gets a suggestion.
pub const MAX_SUGGESTED_LEN: usize = 64;
/// The stack the checker runs on: deep enough for the parser's depth limit
/// times the call-depth limit, whatever thread calls it.
#[cfg(not(target_arch = "wasm32"))]
const CHECKER_STACK_BYTES: usize = 256 << 20;

/// The result of checking one scene file.
pub struct Checked {
    pub sources: Sources,
    pub problems: Vec<Problem>,
    /// Present when no problem is an error, unless the file is a library
    /// (definitions and no scene items), which checks clean but draws nothing.
    pub scene: Option<Scene>,
    /// Every file the check read or tried to read, sorted, each once: the
    /// root file (unless checked as text) and each import of a path,
    /// including those that failed to load (a missing file, say), so that
    /// a viewer that watches them sees the fix. Canonical paths (for a
    /// missing file, its folder's), absolute where even the folder is
    /// missing. The embedded standard library has no paths; imports past
    /// [`MAX_IMPORT_DEPTH`] are not tried, so not named.
    pub files: Vec<PathBuf>,
}

impl Checked {
    pub fn has_errors(&self) -> bool {
        self.problems.iter().any(|p| !p.is_warning())
    }
}

/// Checks the scene in the file at `path`; `Err` only when it cannot be
/// read, as [`read_source`] reads it: a regular file of at most
/// [`MAX_FILE_BYTES`], or an error (carrying an [`Unreadable`]) at once.
pub fn check_file(path: &Path) -> std::io::Result<Checked> {
    let bytes = read_source(path)?;
    Ok(check_bytes(
        &path.display().to_string(),
        Some(path),
        &bytes,
        Imports::Any,
    ))
}

/// Checks a scene given as text; relative imports resolve against the current folder.
pub fn check_source(name: &str, text: &str) -> Checked {
    check_bytes(name, None, text.as_bytes(), Imports::Any)
}

/// Checks a scene given as text by a program, which may import only the
/// standard library: an import of a path is an error, since the text has
/// no folder of its own.
pub fn check_text(name: &str, text: &str) -> Checked {
    check_bytes(name, None, text.as_bytes(), Imports::Stdlib)
}

/// The checker's deep recursions get a thread with a stack of their own.
#[cfg(not(target_arch = "wasm32"))]
fn check_bytes(name: &str, path: Option<&Path>, bytes: &[u8], imports: Imports) -> Checked {
    std::thread::scope(|scope| {
        std::thread::Builder::new()
            .name("imp4-check".into())
            .stack_size(CHECKER_STACK_BYTES)
            .spawn_scoped(scope, || check_on_this_thread(name, path, bytes, imports))
            .expect("cannot start the checker thread")
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
    })
}

/// The browser has no threads: the checker runs on the page's worker,
/// whose wasm is linked with a large stack (`cargo xtask web`); a
/// recursion past the browser's own call stack traps, and the page
/// restarts the worker with the error (docs/web.md).
#[cfg(target_arch = "wasm32")]
fn check_bytes(name: &str, path: Option<&Path>, bytes: &[u8], imports: Imports) -> Checked {
    check_on_this_thread(name, path, bytes, imports)
}

fn check_on_this_thread(
    name: &str,
    path: Option<&Path>,
    bytes: &[u8],
    imports: Imports,
) -> Checked {
    let mut sources = Sources::new();
    let loaded = load::load(&mut sources, name, path, bytes, imports);
    let mut problems = loaded.problems;
    let mut checker = Checker::new(&loaded.modules);
    let scene = checker.scene(&loaded.modules);
    problems.extend(checker.errors.into_iter().map(Problem::Check));
    problems.sort_by_key(|p| (p.span().file, p.span().start));
    let scene = scene.filter(|_| problems.iter().all(Problem::is_warning));
    Checked {
        sources,
        problems,
        scene,
        files: loaded.files,
    }
}

/// One loaded file's AST.
pub struct LoadedModule {
    pub file: crate::span::FileId,
    pub module: Module,
    /// Imported files may hold only definitions.
    pub imported: bool,
}

#[derive(Copy, Clone)]
enum GlobalKind<'a> {
    Const(&'a Expr),
    Param(ParamId),
    Fn(&'a FnDef),
}

#[derive(Copy, Clone)]
struct Global<'a> {
    kind: GlobalKind<'a>,
    span: Span,
}

/// A function or const being evaluated, and where that began.
#[derive(Copy, Clone, Debug)]
struct Entered<'a> {
    name: &'a str,
    span: Span,
    /// Entered from a call in the source (not a function's own check).
    call: bool,
}

#[derive(Copy, Clone, Debug, PartialEq, Eq)]
enum FnState {
    Checking,
    Clean,
    Failed,
}

/// The state of one check. Maps are only looked up, never iterated for output.
pub struct Checker<'a> {
    globals: HashMap<&'a str, Global<'a>>,
    consts: HashMap<&'a str, Option<Constant>>,
    fn_states: HashMap<&'a str, FnState>,
    /// The functions and consts being evaluated, outermost first.
    in_progress: Vec<Entered<'a>>,
    /// Steps taken so far, against `step_budget`.
    steps: usize,
    /// [`MAX_EXPANSION_STEPS`] or [`STEPS_PER_TOKEN`] per token of the sources.
    step_budget: usize,
    /// Calls inlined so far, against [`MAX_INLINED_CALLS`].
    inlined: usize,
    /// Set once the step budget or [`MAX_INLINED_CALLS`] ran out (and was
    /// reported): from then on every evaluation yields `Poison` at once.
    exhausted: bool,
    /// Set once calls nested deeper than [`MAX_CALL_DEPTH`] (and that was reported).
    too_deep: bool,
    params: Vec<ir::Param>,
    /// How many params [`Checker::define`] has entered: the next one's id.
    defined_params: u32,
    errors: Vec<CheckError>,
    /// The scene's look numbers (camera, lights, materials, rotations,
    /// colours), all in one context ([`crate::ir::Looks`]).
    look: eval::Frame<'a>,
    /// What is left of [`SUGGESTION_BUDGET`].
    suggestions_left: Cell<usize>,
}

impl<'a> Checker<'a> {
    fn new(modules: &'a [LoadedModule]) -> Self {
        let tokens: usize = modules.iter().map(|m| m.module.tokens).sum();
        let mut checker = Checker {
            globals: HashMap::new(),
            consts: HashMap::new(),
            fn_states: HashMap::new(),
            in_progress: Vec::new(),
            steps: 0,
            step_budget: MAX_EXPANSION_STEPS.max(STEPS_PER_TOKEN * tokens),
            inlined: 0,
            exhausted: false,
            too_deep: false,
            params: Vec::new(),
            defined_params: 0,
            errors: Vec::new(),
            look: eval::Frame::new(eval::Mode::Look),
            suggestions_left: Cell::new(SUGGESTION_BUDGET),
        };
        for loaded in modules {
            for item in &loaded.module.items {
                checker.define(&item.node);
            }
        }
        for loaded in modules {
            for item in &loaded.module.items {
                match &item.node {
                    Item::Param {
                        name,
                        default,
                        range,
                    } => checker.param(name, default, range.as_ref()),
                    Item::Fn(def) => {
                        checker.generic_check(def, def.name.span);
                    }
                    Item::Const { name, value } => checker.check_const(name, value),
                    _ => {}
                }
            }
        }
        checker
    }

    /// Enters a definition into the one namespace of all loaded files.
    fn define(&mut self, item: &'a Item) {
        let (name, kind) = match item {
            Item::Const { name, value } => (name, GlobalKind::Const(value)),
            Item::Param { name, .. } => (name, GlobalKind::Param(ParamId(self.defined_params))),
            Item::Fn(def) => (&def.name, GlobalKind::Fn(def)),
            _ => return,
        };
        if is_builtin(&name.node) {
            self.errors.push(CheckError::Reserved {
                span: name.span,
                name: name.node.clone(),
            });
            return;
        }
        if let Some(first) = self.globals.get(name.node.as_str()) {
            self.errors.push(CheckError::Duplicate {
                span: name.span,
                what: "name",
                name: name.node.clone(),
                first: first.span,
            });
            return;
        }
        if matches!(kind, GlobalKind::Param(_)) {
            self.defined_params += 1;
        }
        self.globals.insert(
            &name.node,
            Global {
                kind,
                span: name.span,
            },
        );
    }

    /// Evaluates a param's default and range, in the order params were defined.
    fn param(&mut self, name: &'a Ident, default: &'a Expr, range: Option<&'a (Expr, Expr)>) {
        let Some(Global {
            kind: GlobalKind::Param(id),
            span,
        }) = self.globals.get(name.node.as_str()).copied()
        else {
            return; // a duplicate, already reported
        };
        if span != name.span {
            return;
        }
        let mut frame = eval::Frame::new(eval::Mode::Constant);
        let value = self.constant_float(&mut frame, default, "a param's default");
        let bounds = range.and_then(|(lo, hi)| {
            let lo_value = self.constant_float(&mut frame, lo, "a param's range");
            let hi_value = self.constant_float(&mut frame, hi, "a param's range");
            let (lo_value, hi_value) = (lo_value?, hi_value?);
            if lo_value > hi_value {
                self.errors.push(CheckError::EmptyInterval {
                    span: lo.span.to(hi.span),
                    what: "a param's range",
                    lo: lo_value,
                    hi: hi_value,
                });
                return None;
            }
            Some((lo_value, hi_value))
        });
        let default_value = match (value, bounds) {
            (Some(x), Some((lo, hi))) => self
                .check_range(
                    x,
                    default.span,
                    "a param's default",
                    Allowed::Closed(lo, hi),
                )
                .unwrap_or(lo),
            (Some(x), None) if !x.is_finite() => {
                self.errors.push(CheckError::Rule(LookError::NotFinite {
                    span: default.span,
                    what: "a param's default",
                }));
                0.0
            }
            (Some(x), None) => x,
            (None, _) => 0.0,
        };
        debug_assert_eq!(id.index(), self.params.len());
        self.params.push(ir::Param {
            name: name.node.clone(),
            default: default_value,
            range: bounds,
            span: name.span,
        });
    }

    /// Evaluates a const once, so that its errors are reported even when
    /// nothing uses it (as a function's are by its generic check).
    fn check_const(&mut self, name: &'a Ident, value: &'a Expr) {
        let defined_here = self
            .globals
            .get(name.node.as_str())
            .is_some_and(|g| g.span == name.span);
        if defined_here {
            self.constant(&name.node, value, name.span);
        }
    }

    /// The `key = value` members of a block, with unknown and repeated keys
    /// reported (and left out).
    fn assignments(
        &mut self,
        members: impl IntoIterator<Item = &'a Member>,
        block: &'static str,
        keys: &[&'static str],
    ) -> Vec<(&'a Ident, &'a Expr)> {
        let mut seen: Vec<&'a Ident> = Vec::new();
        let mut result = Vec::new();
        for member in members {
            let (key, value) = match member {
                Member::Assign { key, value } => (key, value),
                Member::Function { name, .. } => {
                    self.unknown_key(name, block, keys);
                    continue;
                }
                Member::Error => continue,
            };
            if !keys.contains(&key.node.as_str()) {
                self.unknown_key(key, block, keys);
            } else if let Some(first) = seen.iter().find(|k| k.node == key.node) {
                self.errors.push(CheckError::Duplicate {
                    span: key.span,
                    what: "key",
                    name: key.node.clone(),
                    first: first.span,
                });
            } else {
                seen.push(key);
                result.push((key, value));
            }
        }
        result
    }

    /// [`suggest`] among the names of the scene, which may be many, while
    /// the check's [`SUGGESTION_BUDGET`] lasts. `count` bounds how many
    /// `candidates` there are, and is charged before any is listed (listing
    /// them all for every error would itself be quadratic), so whether the
    /// budget covers them never depends on their order.
    fn suggest_among<'c>(
        &self,
        name: &str,
        count: usize,
        candidates: impl IntoIterator<Item = &'c str>,
    ) -> Option<String> {
        let left = self.suggestions_left.get();
        if count > left {
            self.suggestions_left.set(0);
            return None;
        }
        self.suggestions_left.set(left - count);
        suggest(name, candidates)
    }

    fn unknown_key(&mut self, key: &Ident, block: &'static str, keys: &[&'static str]) {
        self.errors.push(CheckError::UnknownKey {
            span: key.span,
            block,
            key: key.node.clone(),
            suggestion: suggest(&key.node, keys.iter().copied()),
        });
    }
}

/// The candidate nearest to `name`, if any is near enough to be a typo.
/// Ties go to the alphabetically first, so suggestions are deterministic.
/// Names longer than [`MAX_SUGGESTED_LEN`] get none: the edit distance
/// costs the product of the lengths.
pub fn suggest<'c>(name: &str, candidates: impl IntoIterator<Item = &'c str>) -> Option<String> {
    let length = name.chars().count();
    if length > MAX_SUGGESTED_LEN {
        return None;
    }
    let limit = (length / 3).max(1);
    candidates
        .into_iter()
        // The distance is at least the difference in length.
        .filter(|c| *c != name && c.len() <= 4 * MAX_SUGGESTED_LEN)
        .filter(|c| c.chars().count().abs_diff(length) <= limit)
        .map(|c| (strsim::damerau_levenshtein(name, c), c))
        .filter(|(distance, _)| *distance <= limit)
        .min()
        .map(|(_, c)| c.to_string())
}
