//! What the checker can find wrong. Errors carry spans and data, never
//! text; [`crate::diagnostics`] writes the messages.

use crate::ir::LookError;
pub use crate::ir::{Allowed, CameraDefect};
use crate::span::Span;

use super::value::Type;

#[derive(Clone, Debug, PartialEq)]
pub enum CheckError {
    UnknownName {
        span: Span,
        name: String,
        suggestion: Option<String>,
    },
    /// A function's name used as a value, without calling it.
    FunctionAsValue {
        span: Span,
        name: String,
    },
    UnknownFunction {
        span: Span,
        name: String,
        suggestion: Option<String>,
    },
    /// `what` names the kind of thing defined twice ("name", "key", "camera", ...).
    Duplicate {
        span: Span,
        what: &'static str,
        name: String,
        first: Span,
    },
    /// A name that the language reserves (a builtin or constant).
    Reserved {
        span: Span,
        name: String,
    },
    TypeMismatch {
        span: Span,
        expected: Type,
        found: Type,
    },
    /// An operator applied to operand types it has no meaning for.
    BadOperands {
        span: Span,
        op: &'static str,
        left: Type,
        right: Option<Type>,
    },
    Arity {
        span: Span,
        name: String,
        expected: Arity,
        found: usize,
    },
    UnknownType {
        span: Span,
        name: String,
        suggestion: Option<String>,
    },
    UnknownComponent {
        span: Span,
        name: String,
    },
    /// A tuple with other than four elements.
    BadTuple {
        span: Span,
        len: usize,
    },
    /// A setting written as a pair, `(a, b)`, given something else.
    NotAPair {
        span: Span,
        setting: &'static str,
    },
    /// A required key missing from a block (`block` names it).
    MissingKey {
        span: Span,
        block: &'static str,
        key: &'static str,
    },
    /// No `surface` or no `camera` in the scene.
    MissingItem {
        span: Span,
        what: &'static str,
    },
    UnknownKey {
        span: Span,
        block: &'static str,
        key: String,
        suggestion: Option<String>,
    },
    /// A word the setting does not know (`perspective`, `xw`, `off`, ...).
    UnknownWord {
        span: Span,
        setting: &'static str,
        word: String,
        options: &'static [&'static str],
        suggestion: Option<String>,
    },
    UnknownLightKind {
        span: Span,
        kind: String,
        suggestion: Option<String>,
    },
    /// `surface.f` written wrongly: `f = ...`, `g(x) = ...`, or with 2 or 3 arguments.
    BadFieldSignature {
        span: Span,
        found: usize,
    },
    /// A number that breaks its rule (a range, finiteness) or a
    /// degenerate camera: the same error the look reports at other param
    /// values, so that both are worded by one match.
    Rule(LookError),
    /// An integer setting given a fractional value.
    NotInteger {
        span: Span,
        what: &'static str,
        value: f64,
    },
    EmptyInterval {
        span: Span,
        what: &'static str,
        lo: f64,
        hi: f64,
    },
    NotConstant {
        span: Span,
        what: &'static str,
        /// The param that makes it vary, when one does.
        param: Option<String>,
    },
    /// `cycle` lists the functions (or consts) from the first call back to itself.
    Recursion {
        span: Span,
        cycle: Vec<String>,
    },
    ImportCycle {
        span: Span,
        cycle: Vec<String>,
    },
    ImportNotFound {
        span: Span,
        path: String,
        reason: Unreadable,
    },
    UnknownLibrary {
        span: Span,
        name: String,
        suggestion: Option<String>,
    },
    /// A scene item (`surface`, `camera`, ...) in an imported file.
    NotImportable {
        span: Span,
        kind: &'static str,
    },
    /// A field (or a function's own check) whose DAG grew beyond the node
    /// budget. `chain` names the functions being inlined, outermost first.
    TooLarge {
        span: Span,
        limit: usize,
        chain: Vec<String>,
    },
    /// The check ran out of steps (expressions, calls and nodes) while
    /// inlining; `span` is the outermost call being inlined, `chain` the
    /// functions (and consts) being evaluated then, outermost first.
    ExpansionTooLarge {
        span: Span,
        limit: usize,
        chain: Vec<String>,
    },
    /// The check inlined more distinct calls than the limit; `span` and
    /// `chain` as for [`CheckError::ExpansionTooLarge`].
    TooManyCalls {
        span: Span,
        limit: usize,
        chain: Vec<String>,
    },
    /// Calls nested deeper than the inlining limit; `span` is the call
    /// past the limit, `chain` the functions called, outermost first.
    CallsTooDeep {
        span: Span,
        limit: usize,
        chain: Vec<String>,
    },
    /// An integer power `x^n` with |n| above the limit.
    ExponentTooLarge {
        span: Span,
        limit: i32,
    },
    /// Warning: a scene without lights shows only ambient light.
    NoLights {
        span: Span,
    },
    /// Warning: a key that the chosen setting ignores.
    Ignored {
        span: Span,
        key: &'static str,
        because: &'static str,
    },
}

/// Why a file could not be read (an import, or the root file inside an
/// [`std::io::Error`]); [`crate::diagnostics`] words it.
#[derive(Clone, Debug, PartialEq)]
pub enum Unreadable {
    /// The operating system's error, as it words it.
    Io(String),
    /// Not a regular file: only regular files are read, since reading a
    /// pipe or a device may block or never end.
    NotAFile(FileKind),
    /// Longer than the limit (in bytes).
    TooLarge { limit: u64 },
    /// Would make the scene and its imports longer than the limit (in bytes).
    OverTotal { limit: u64 },
    /// Imports nested deeper than the limit (in files).
    TooDeep { limit: usize },
    /// A file imported by a scene given as text, which may import only the
    /// standard library ([`super::check_text`]).
    FromText,
}

/// What a path names when it is not a regular file.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum FileKind {
    Directory,
    NamedPipe,
    CharDevice,
    BlockDevice,
    Socket,
    Other,
}

impl std::error::Error for Unreadable {}

#[derive(Copy, Clone, Debug, PartialEq)]
pub enum Arity {
    Exactly(usize),
    AtLeast(usize),
    /// One or four arguments (`box`).
    OneOf(usize, usize),
}

impl From<LookError> for CheckError {
    fn from(error: LookError) -> CheckError {
        CheckError::Rule(error)
    }
}

impl CheckError {
    /// Where the problem is; every variant has one span it points at.
    pub fn span(&self) -> Span {
        match self {
            CheckError::UnknownName { span, .. }
            | CheckError::FunctionAsValue { span, .. }
            | CheckError::UnknownFunction { span, .. }
            | CheckError::Duplicate { span, .. }
            | CheckError::Reserved { span, .. }
            | CheckError::TypeMismatch { span, .. }
            | CheckError::BadOperands { span, .. }
            | CheckError::Arity { span, .. }
            | CheckError::UnknownType { span, .. }
            | CheckError::UnknownComponent { span, .. }
            | CheckError::BadTuple { span, .. }
            | CheckError::NotAPair { span, .. }
            | CheckError::MissingKey { span, .. }
            | CheckError::MissingItem { span, .. }
            | CheckError::UnknownKey { span, .. }
            | CheckError::UnknownWord { span, .. }
            | CheckError::UnknownLightKind { span, .. }
            | CheckError::BadFieldSignature { span, .. }
            | CheckError::NotInteger { span, .. }
            | CheckError::EmptyInterval { span, .. }
            | CheckError::NotConstant { span, .. }
            | CheckError::Recursion { span, .. }
            | CheckError::ImportCycle { span, .. }
            | CheckError::ImportNotFound { span, .. }
            | CheckError::UnknownLibrary { span, .. }
            | CheckError::NotImportable { span, .. }
            | CheckError::TooLarge { span, .. }
            | CheckError::ExpansionTooLarge { span, .. }
            | CheckError::TooManyCalls { span, .. }
            | CheckError::CallsTooDeep { span, .. }
            | CheckError::ExponentTooLarge { span, .. }
            | CheckError::NoLights { span, .. }
            | CheckError::Ignored { span, .. } => *span,
            CheckError::Rule(error) => error.span(),
        }
    }

    pub fn is_warning(&self) -> bool {
        matches!(
            self,
            CheckError::NoLights { .. } | CheckError::Ignored { .. }
        )
    }
}
