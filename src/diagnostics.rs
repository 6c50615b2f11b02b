//! Diagnostics, built in one place: every phase's error enums become
//! codespan-reporting diagnostics here, and are rendered as text (for
//! people) or JSON (for editors).
//!
//! In: [`Problem`]s, which carry spans and data but no text, and the
//! [`Sources`] they point into. Out: rendered text or JSON values. The
//! wording of every message lives in this file.

mod excerpt;

use std::sync::atomic::{AtomicU8, Ordering};

use codespan_reporting::diagnostic::{Diagnostic, Label, Severity};

use codespan_reporting::term;
use codespan_reporting::term::termcolor;
use serde::Serialize;

pub use crate::check::Problem;
use crate::check::{Arity, CameraDefect, CheckError, FileKind, Unreadable};
use crate::ir::LookError;
pub use crate::source::Sources;
use crate::span::{FileId, Span};
use crate::syntax::SyntaxError;

impl Problem {
    /// The one place where problems become words.
    pub fn to_diagnostic(&self) -> Diagnostic<FileId> {
        match self {
            Problem::Syntax(e) => syntax_diagnostic(e),
            Problem::Check(e) => check_diagnostic(e),
            Problem::Look { error, at } => {
                check_diagnostic(&CheckError::from(*error)).with_notes(vec![at.clone()])
            }
        }
    }
}

fn primary(span: Span) -> Label<FileId> {
    Label::primary(span.file, span.range())
}

fn secondary(span: Span, message: &str) -> Label<FileId> {
    Label::secondary(span.file, span.range()).with_message(message)
}

fn error(message: impl std::fmt::Display, span: Span) -> Diagnostic<FileId> {
    Diagnostic::error()
        .with_message(message)
        .with_labels(vec![primary(span)])
}

/// Attaches the hint as the primary label's message.
fn hinted(mut d: Diagnostic<FileId>, hint: Option<String>) -> Diagnostic<FileId> {
    if let (Some(hint), Some(label)) = (hint, d.labels.first_mut()) {
        label.message = hint;
    }
    d
}

impl std::fmt::Display for Unreadable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Unreadable::Io(reason) => f.write_str(reason),
            Unreadable::NotAFile(kind) => {
                let kind = match kind {
                    FileKind::Directory => "a directory",
                    FileKind::NamedPipe => "a named pipe",
                    FileKind::CharDevice => "a character device",
                    FileKind::BlockDevice => "a block device",
                    FileKind::Socket => "a socket",
                    FileKind::Other => "not a regular file",
                };
                write!(f, "it is {kind}; only regular files are read")
            }
            Unreadable::TooLarge { limit } => {
                write!(f, "it is larger than {} MiB", limit >> 20)
            }
            Unreadable::OverTotal { limit } => write!(
                f,
                "with it, the scene and its imports would be larger than {} MiB together",
                limit >> 20
            ),
            Unreadable::TooDeep { limit } => write!(f, "imports nest deeper than {limit} files"),
            Unreadable::FromText => f.write_str(
                "a scene given as text imports only the standard library; \
                 load the scene from a file to import files relative to it",
            ),
        }
    }
}

/// Why inlining grows, for the errors of the expansion budgets.
const EXPANSION_NOTE: &str = "every call is inlined, and only calls with identical arguments \
     share their expansion: a function that calls the next several times with different \
     arguments multiplies the size at each level";

/// "this call expands too much when inlined", at the outermost call being
/// inlined, naming the chain and saying which budget ran out.
fn expanding(span: Span, chain: &[String], stopped: String) -> Diagnostic<FileId> {
    hinted(
        error("this call expands too much when inlined", span),
        Some(format!("inlining {}", call_chain(chain))),
    )
    .with_notes(vec![format!("{stopped}; {EXPANSION_NOTE}")])
}

/// `a → b → c`, with the middle of a long chain left out so it stays one
/// readable line: `a40 → a39 → a38 → … 33 more … → a4 → a3`.
fn call_chain(chain: &[String]) -> String {
    const HEAD: usize = 3;
    const TAIL: usize = 2;
    if chain.len() <= HEAD + TAIL + 1 {
        return chain.join(" → ");
    }
    let left_out = chain.len() - HEAD - TAIL;
    format!(
        "{} → … {left_out} more … → {}",
        chain[..HEAD].join(" → "),
        chain[chain.len() - TAIL..].join(" → ")
    )
}

fn did_you_mean(suggestion: &Option<String>) -> Option<String> {
    suggestion.as_ref().map(|s| format!("did you mean `{s}`?"))
}

fn syntax_diagnostic(e: &SyntaxError) -> Diagnostic<FileId> {
    match e {
        SyntaxError::InvalidCharacter { span } => error("unexpected character", *span),
        SyntaxError::UnterminatedComment { span } => hinted(
            error("unterminated block comment", *span),
            Some("this `/*` has no matching `*/`".into()),
        ),
        SyntaxError::UnterminatedString { span } => hinted(
            error("unterminated string", *span),
            Some("strings end with `\"` on the same line".into()),
        ),
        SyntaxError::InvalidUtf8 { span } => hinted(
            error("the file is not valid UTF-8", *span),
            Some("the first invalid byte is here".into()),
        ),
        SyntaxError::UnexpectedToken {
            span,
            found,
            expected,
        } => hinted(
            error(format!("unexpected {found}"), *span),
            expected_hint(expected),
        ),
        SyntaxError::UnexpectedEof { span, expected } => hinted(
            error("unexpected end of file", *span),
            expected_hint(expected),
        ),
        SyntaxError::TooDeep { span } => hinted(
            error("expression nested too deeply", *span),
            Some(format!(
                "imp4 accepts expressions up to {} levels deep; split it with `let` or `fn`",
                crate::syntax::ast::MAX_EXPR_DEPTH
            )),
        ),
        SyntaxError::TooManyErrors { span } => error(
            "too many errors; the rest of this file is not reported",
            *span,
        ),
    }
}

/// "expected one of ...", from the parser's terminal names.
fn expected_hint(expected: &[String]) -> Option<String> {
    const SHOWN: usize = 8;
    if expected.is_empty() {
        return None;
    }
    let names: Vec<String> = expected
        .iter()
        .map(|t| {
            let bare = t.trim_matches('"');
            match bare {
                "identifier" | "integer" | "angle" => format!("an {bare}"),
                "number" | "string" => format!("a {bare}"),
                _ => format!("`{bare}`"),
            }
        })
        .collect();
    Some(match names.as_slice() {
        [one] => format!("expected {one}"),
        _ if names.len() <= SHOWN => format!("expected one of {}", names.join(", ")),
        _ => format!("expected one of {}, ...", names[..SHOWN].join(", ")),
    })
}

/// The checker's message and hint for a camera without a frame.
pub fn camera_defect_words(defect: CameraDefect) -> (&'static str, &'static str) {
    match defect {
        CameraDefect::FromEqualsTo => (
            "the camera's `from` and `to` are the same point",
            "move `to` away from `from`",
        ),
        CameraDefect::UpParallelToView => (
            "the camera's `up` is parallel to the view direction",
            "choose an `up` that is not along `from - to`",
        ),
        CameraDefect::OverInSpanOfViewAndUp => (
            "the camera's `over` lies in the plane of the view direction and `up`",
            "choose an `over` with a component orthogonal to both",
        ),
    }
}

fn arity_text(arity: &Arity) -> String {
    let plural = |n: usize| if n == 1 { "argument" } else { "arguments" };
    match *arity {
        Arity::Exactly(n) => format!("{n} {}", plural(n)),
        Arity::AtLeast(n) => format!("at least {n} {}", plural(n)),
        Arity::OneOf(a, b) => format!("{a} or {b} arguments"),
    }
}

fn check_diagnostic(e: &CheckError) -> Diagnostic<FileId> {
    use CheckError as E;
    match e {
        E::UnknownName {
            span,
            name,
            suggestion,
        } => hinted(
            error(format!("unknown name `{name}`"), *span),
            did_you_mean(suggestion),
        ),
        E::FunctionAsValue { span, name } => hinted(
            error(format!("`{name}` is a function, not a value"), *span),
            Some(format!("call it: `{name}(...)`")),
        ),
        E::UnknownFunction {
            span,
            name,
            suggestion,
        } => hinted(
            error(format!("unknown function `{name}`"), *span),
            did_you_mean(suggestion),
        ),
        E::Duplicate {
            span,
            what,
            name,
            first,
        } => {
            let message = match *what {
                "camera" | "render" => format!("a scene has at most one `{name}` block"),
                _ => format!("duplicate {what} `{name}`"),
            };
            error(message, *span).with_labels(vec![
                primary(*span),
                secondary(*first, "first defined here"),
            ])
        }
        E::Reserved { span, name } => hinted(
            error(
                format!("`{name}` is a builtin and cannot be redefined"),
                *span,
            ),
            Some("choose another name".into()),
        ),
        E::TypeMismatch {
            span,
            expected,
            found,
        } => hinted(
            error(format!("expected `{expected}`, found `{found}`"), *span),
            Some(format!("this is a `{found}`")),
        ),
        E::BadOperands {
            span,
            op,
            left,
            right,
        } => match right {
            Some(right) => error(
                format!("`{op}` cannot combine `{left}` and `{right}`"),
                *span,
            ),
            None => error(format!("`{op}` cannot apply to `{left}`"), *span),
        },
        E::Arity {
            span,
            name,
            expected,
            found,
        } => hinted(
            error(
                format!(
                    "`{name}` takes {}, but {found} {} given",
                    arity_text(expected),
                    if *found == 1 { "was" } else { "were" }
                ),
                *span,
            ),
            Some(format!("{found} given here")),
        ),
        E::UnknownType {
            span,
            name,
            suggestion,
        } => hinted(
            error(format!("unknown type `{name}`"), *span),
            did_you_mean(suggestion).or(Some(
                "types are float, vec4, color, rotation, box, material".into(),
            )),
        ),
        E::UnknownComponent { span, name } => hinted(
            error(format!("a vec4 has no component `{name}`"), *span),
            Some("components are .x .y .z .w".into()),
        ),
        E::NotAPair { span, setting } => hinted(
            error(format!("`{setting}` is a pair of angles"), *span),
            Some(format!("write `{setting} = (30deg, 20deg);`: yaw, then pitch")),
        ),
        E::BadTuple { span, len } => hinted(
            error(
                format!("a vector has 4 components, this one has {len}"),
                *span,
            ),
            Some("write a point of R^4 as (x, y, z, w)".into()),
        ),
        E::MissingKey { span, block, key } => {
            let hint = match (*block, *key) {
                ("surface", "f") => "add `f(x, y, z, w) = ...;`".to_string(),
                ("surface", "domain") => "add `domain = box(-2, 2);`".to_string(),
                _ => format!("add `{key} = ...;`"),
            };
            hinted(
                error(format!("`{block}` is missing `{key}`"), *span),
                Some(hint),
            )
        }
        E::MissingItem { span, what } => {
            let hint = match *what {
                "surface" => "add `surface NAME { f(x, y, z, w) = ...; domain = box(-2, 2); }`",
                _ => "add `camera { from = (0, 0, 0, 5); to = (0, 0, 0, 0); }`",
            };
            Diagnostic::error()
                .with_message(format!("the scene has no `{what}`"))
                .with_labels(vec![primary(*span)])
                .with_notes(vec![hint.to_string()])
        }
        E::UnknownKey {
            span,
            block,
            key,
            suggestion,
        } => hinted(
            error(format!("`{block}` has no setting `{key}`"), *span),
            did_you_mean(suggestion),
        ),
        E::UnknownWord {
            span,
            setting,
            word,
            options,
            suggestion,
        } => {
            let list = options
                .iter()
                .map(|o| format!("`{o}`"))
                .collect::<Vec<_>>()
                .join(", ");
            let message = if word.is_empty() {
                format!("{setting} must be one of {list}")
            } else {
                format!("unknown {setting} `{word}`")
            };
            hinted(
                error(message, *span),
                did_you_mean(suggestion).or(Some(format!("one of {list}"))),
            )
        }
        E::UnknownLightKind {
            span,
            kind,
            suggestion,
        } => hinted(
            error(format!("unknown kind of light `{kind}`"), *span),
            did_you_mean(suggestion).or(Some("lights are `point` or `directional`".into())),
        ),
        E::BadFieldSignature { span, found } => hinted(
            error(
                match found {
                    0 => "a surface's field is written as a function".to_string(),
                    n => format!("a surface's field takes 4 coordinates or 1 point, not {n}"),
                },
                *span,
            ),
            Some("write `f(x, y, z, w) = ...;` or `f(p) = ...;`".into()),
        ),
        E::Rule(LookError::OutOfRange {
            span,
            what,
            value,
            allowed,
        }) => hinted(
            error(format!("{what} must be {}", allowed), *span),
            Some(format!("this is {}", allowed.show(*value))),
        ),
        E::NotInteger { span, what, value } => hinted(
            error(format!("{what} must be a whole number"), *span),
            Some(format!("this is {value}")),
        ),
        E::EmptyInterval { span, what, lo, hi } => hinted(
            error(
                format!("{what} must have its low end below its high end"),
                *span,
            ),
            Some(format!("[{lo}, {hi}] is empty")),
        ),
        E::NotConstant {
            span,
            what,
            param: Some(name),
        } => hinted(
            error(
                format!("`{name}` is a param: {what} must be a compile-time constant"),
                *span,
            ),
            Some(
                "params may drive fields, rotations, materials, the camera, lights, ambient and \
                 background, but not domains, consts or whole-number settings"
                    .into(),
            ),
        ),
        E::NotConstant {
            span,
            what,
            param: None,
        } => hinted(
            error(format!("{what} must be a compile-time constant"), *span),
            Some(
                "coordinates may be used only in a surface's `f`, and params not in domains, \
                 consts or whole-number settings"
                    .into(),
            ),
        ),
        E::Rule(LookError::NotFinite { span, what }) => {
            error(format!("{what} must be finite"), *span)
        }
        E::Rule(LookError::DegenerateCamera { span, defect }) => {
            let (message, hint) = camera_defect_words(*defect);
            hinted(error(message, *span), Some(hint.to_string()))
        }
        E::Recursion { span, cycle } => hinted(
            error(
                format!("recursive definition: {}", cycle.join(" -> ")),
                *span,
            ),
            Some("imp4 inlines every function and const, so none may depend on itself".into()),
        ),
        E::ImportCycle { span, cycle } => hinted(
            error(format!("import cycle: {}", cycle.join(" -> ")), *span),
            Some("this import closes the cycle".into()),
        ),
        E::ImportNotFound { span, path, reason } => hinted(
            error(format!("cannot import `{path}`"), *span),
            Some(reason.to_string()),
        ),
        E::UnknownLibrary {
            span,
            name,
            suggestion,
        } => {
            let libraries: Vec<&str> = crate::stdlib::LIBRARIES.iter().map(|(n, _)| *n).collect();
            hinted(
                error(format!("no standard library named `{name}`"), *span),
                did_you_mean(suggestion).or(Some(format!(
                    "libraries: {}; a file path starts with `./` or `../`",
                    libraries.join(", ")
                ))),
            )
        }
        E::NotImportable { span, kind } => hinted(
            error(
                format!("an imported file may not contain a `{kind}`"),
                *span,
            ),
            Some("imported files hold only import, const, param and fn".into()),
        ),
        E::TooLarge { span, limit, chain } => {
            let d = error(
                format!("this field has more than {limit} distinct nodes"),
                *span,
            );
            if chain.is_empty() {
                hinted(d, Some("simplify the expression".into()))
            } else {
                hinted(d, Some(format!("while inlining {}", call_chain(chain))))
                    .with_notes(vec![EXPANSION_NOTE.into()])
            }
        }
        E::ExpansionTooLarge { span, limit, chain } if chain.is_empty() => hinted(
            error("this scene is too large to check", *span),
            Some(format!("checking it takes more than {limit} steps")),
        ),
        E::ExpansionTooLarge { span, limit, chain } => expanding(
            *span,
            chain,
            format!("the check stopped after {limit} steps (expressions evaluated, calls made, nodes built)"),
        ),
        E::TooManyCalls { span, limit, chain } => expanding(
            *span,
            chain,
            format!("the check stopped after inlining {limit} calls with distinct arguments"),
        ),
        E::CallsTooDeep { span, limit, chain } => hinted(
            error(
                format!("function calls nested more than {limit} deep"),
                *span,
            ),
            Some(format!("calling {}", call_chain(chain))),
        ),
        E::ExponentTooLarge { span, limit } => hinted(
            error("this integer exponent is too large", *span),
            Some(format!(
                "an integer power `x^n` needs -{limit} <= n <= {limit}; \
                 a real power such as `x^100000.0` has no limit"
            )),
        ),
        E::NoLights { span } => Diagnostic::warning()
            .with_message("the scene has no lights: only ambient light will show")
            .with_labels(vec![primary(*span)])
            .with_notes(vec![
                "add `light directional { direction = (-1, -1, -1, -1); }`".into(),
            ]),
        E::Ignored { span, key, because } => Diagnostic::warning()
            .with_message(format!("`{key}` is ignored by a {because} camera"))
            .with_labels(vec![primary(*span)]),
    }
}

/// Renders problems for a terminal: `file:line:column`, the source line,
/// carets under the span, and the hint; without colour (snapshots, the
/// viewer's panel, files).
pub fn render(sources: &Sources, problems: &[Problem]) -> String {
    render_colored(sources, problems, false)
}

/// [`render`], with ANSI colours when `color` (see [`colors`]).
pub fn render_colored(sources: &Sources, problems: &[Problem], color: bool) -> String {
    let config = term::Config::default();
    let styles = term::Styles::default();
    let mut out = termcolor::Ansi::new(Vec::new());
    let mut plain = termcolor::NoColor::new(Vec::new());
    for problem in problems {
        let diagnostic = problem.to_diagnostic();
        let (excerpts, diagnostic) = if excerpt::needs_excerpts(sources, &diagnostic) {
            let (excerpts, diagnostic) = excerpt::excerpt(sources, diagnostic);
            (Some(excerpts), diagnostic)
        } else {
            (None, diagnostic)
        };
        let emit = |writer: &mut dyn termcolor::WriteColor| {
            let mut styled = term::StylesWriter::new(writer, &styles);
            // Rendering only fails on spans outside their file, which the
            // phases never make.
            let _ = match &excerpts {
                Some(excerpts) => {
                    term::emit_to_write_style(&mut styled, &config, excerpts, &diagnostic)
                }
                None => {
                    term::emit_to_write_style(&mut styled, &config, &sources.files, &diagnostic)
                }
            };
        };
        if color {
            emit(&mut out);
        } else {
            emit(&mut plain);
        }
    }
    let bytes = if color {
        out.into_inner()
    } else {
        plain.into_inner()
    };
    String::from_utf8(bytes).expect("diagnostics are UTF-8")
}

/// When diagnostics on a terminal are coloured (`--color`, as cargo's).
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
pub enum ColorChoice {
    /// Colour a terminal, unless NO_COLOR is set to anything but "".
    #[default]
    Auto,
    Always,
    Never,
}

/// The choice the command line made, for every printer of the process.
static COLOR_CHOICE: AtomicU8 = AtomicU8::new(0);

/// Sets the process's [`ColorChoice`]; the binaries call it once.
pub fn set_color_choice(choice: ColorChoice) {
    COLOR_CHOICE.store(choice as u8, Ordering::Relaxed);
}

/// Whether text for a stream is coloured: always, never, or (auto) when
/// the stream is a terminal and NO_COLOR is unset or empty.
pub fn colors(stream_is_terminal: bool) -> bool {
    match COLOR_CHOICE.load(Ordering::Relaxed) {
        1 => true,
        2 => false,
        _ => stream_is_terminal && std::env::var_os("NO_COLOR").is_none_or(|v| v.is_empty()),
    }
}

/// One diagnostic as editors read it (`--format json`).
#[derive(Debug, Serialize)]
pub struct JsonDiagnostic {
    pub file: String,
    pub line: usize,
    pub column: usize,
    pub end: JsonPosition,
    pub severity: &'static str,
    pub message: String,
    /// The primary label's hint, when there is one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hint: Option<String>,
}

#[derive(Debug, Serialize)]
pub struct JsonPosition {
    pub line: usize,
    pub column: usize,
}

pub fn to_json(sources: &Sources, problems: &[Problem]) -> Vec<JsonDiagnostic> {
    problems
        .iter()
        .map(|problem| {
            let diagnostic = problem.to_diagnostic();
            let span = problem.span();
            let (line, column) = sources.line_column(span.file, span.start);
            let (end_line, end_column) = sources.line_column(span.file, span.end);
            let hint = diagnostic
                .labels
                .first()
                .map(|l| l.message.clone())
                .filter(|m| !m.is_empty());
            JsonDiagnostic {
                file: sources.name(span.file).to_string(),
                line,
                column,
                end: JsonPosition {
                    line: end_line,
                    column: end_column,
                },
                severity: match diagnostic.severity {
                    Severity::Bug | Severity::Error => "error",
                    Severity::Warning => "warning",
                    Severity::Note | Severity::Help => "note",
                },
                message: diagnostic.message,
                hint,
            }
        })
        .collect()
}
