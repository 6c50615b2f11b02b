//! Front end: `.imp4` text to an AST with spans.
//!
//! In: a file's text. Out: a [`Module`] (possibly partial) and every
//! lexical and syntax error found. Errors carry spans and data, never
//! text: [`crate::diagnostics`] turns them into messages.

pub mod ast;
pub mod lexer;

#[allow(clippy::all, unused_parens, unused_qualifications)]
mod grammar {
    lalrpop_util::lalrpop_mod!(pub imp4, "/imp4.rs");
}

use lalrpop_util::ParseError;

pub use ast::Module;
use ast::{BinOp, Expr, ExprKind, Item, Link, TooDeep};
use lexer::Token;

use crate::span::{FileId, Span, Spanned};

/// The most errors one file reports; past that the file is not worth reading on.
pub const MAX_ERRORS_PER_FILE: usize = 50;

#[derive(Clone, Debug, PartialEq)]
pub enum SyntaxError {
    InvalidCharacter {
        span: Span,
    },
    UnterminatedComment {
        span: Span,
    },
    UnterminatedString {
        span: Span,
    },
    InvalidUtf8 {
        span: Span,
    },
    /// `found` is the token's description, `expected` the parser's terminal names.
    UnexpectedToken {
        span: Span,
        found: String,
        expected: Vec<String>,
    },
    UnexpectedEof {
        span: Span,
        expected: Vec<String>,
    },
    TooDeep {
        span: Span,
    },
    TooManyErrors {
        span: Span,
    },
}

impl From<TooDeep> for SyntaxError {
    fn from(TooDeep(span): TooDeep) -> Self {
        SyntaxError::TooDeep { span }
    }
}

/// Parses one file. Always returns a module; it is complete only when the
/// error list is empty.
pub fn parse(file: FileId, source: &str) -> (Module, Vec<SyntaxError>) {
    let (tokens, mut errors) = lexer::lex(file, source);
    let token_count = tokens.len();
    let mut recovered = Vec::new();
    let result = grammar::imp4::ModuleParser::new().parse(file, &mut recovered, tokens);
    errors.extend(
        recovered
            .into_iter()
            .map(|r| convert(file, source, r.error)),
    );
    let mut module = match result {
        Ok(module) => module,
        Err(error) => {
            errors.push(convert(file, source, error));
            lost(Span::new(file, 0, source.len()))
        }
    };
    module.tokens = token_count;
    errors.sort_by_key(|e| e.span());
    if errors.len() > MAX_ERRORS_PER_FILE {
        let span = errors[MAX_ERRORS_PER_FILE].span();
        errors.truncate(MAX_ERRORS_PER_FILE);
        errors.push(SyntaxError::TooManyErrors { span });
        // The rest of the file is not reported, so it is not checked either.
        module.items.retain(|item| item.span.end <= span.start);
        module.items.push(Spanned::new(Item::Error, span));
    }
    (module, errors)
}

/// The module of a file whose items were all lost to an error: one error
/// item, so that the checker knows not to report them as missing.
fn lost(span: Span) -> Module {
    Module {
        items: vec![Spanned::new(Item::Error, span)],
        tokens: 0,
    }
}

/// Parses a file given as bytes, reporting invalid UTF-8 where it starts.
/// The span points into the text as [`String::from_utf8_lossy`] shows it
/// (the text diagnostics render), where the first bad sequence became one
/// replacement character.
pub fn parse_bytes(file: FileId, bytes: &[u8]) -> (Module, Vec<SyntaxError>) {
    match std::str::from_utf8(bytes) {
        Ok(source) => parse(file, source),
        Err(error) => {
            let start = error.valid_up_to();
            let end = start + char::REPLACEMENT_CHARACTER.len_utf8();
            let span = Span::new(file, start, end);
            (lost(span), vec![SyntaxError::InvalidUtf8 { span }])
        }
    }
}

impl SyntaxError {
    pub fn span(&self) -> Span {
        match self {
            SyntaxError::InvalidCharacter { span }
            | SyntaxError::UnterminatedComment { span }
            | SyntaxError::UnterminatedString { span }
            | SyntaxError::InvalidUtf8 { span }
            | SyntaxError::UnexpectedToken { span, .. }
            | SyntaxError::UnexpectedEof { span, .. }
            | SyntaxError::TooDeep { span }
            | SyntaxError::TooManyErrors { span } => *span,
        }
    }
}

fn convert(
    file: FileId,
    source: &str,
    error: ParseError<usize, Token<'_>, SyntaxError>,
) -> SyntaxError {
    match error {
        ParseError::InvalidToken { location } => SyntaxError::InvalidCharacter {
            span: Span::new(file, location, location + 1),
        },
        ParseError::UnrecognizedEof { location, expected } => SyntaxError::UnexpectedEof {
            span: Span::new(file, location.min(source.len()), source.len()),
            expected,
        },
        ParseError::UnrecognizedToken {
            token: (start, token, end),
            expected,
        } => SyntaxError::UnexpectedToken {
            span: Span::new(file, start, end),
            found: token.to_string(),
            expected,
        },
        ParseError::ExtraToken {
            token: (start, token, end),
        } => SyntaxError::UnexpectedToken {
            span: Span::new(file, start, end),
            found: token.to_string(),
            expected: Vec::new(),
        },
        ParseError::User { error } => error,
    }
}

type ActionResult<'src> = Result<Expr, ParseError<usize, Token<'src>, SyntaxError>>;

/// Builds an inner expression node for a grammar action, refusing one too deep.
pub(crate) fn node<'src>(
    kind: ExprKind,
    span: Span,
    children: impl IntoIterator<Item = u32>,
) -> ActionResult<'src> {
    Expr::node(kind, span, children).map_err(|e| ParseError::User { error: e.into() })
}

pub(crate) fn binary<'src>(op: BinOp, a: Expr, b: Expr, span: Span) -> ActionResult<'src> {
    let depths = [a.depth, b.depth];
    node(ExprKind::Binary(op, Box::new(a), Box::new(b)), span, depths)
}

/// Builds the flat node of `first` followed by one or more `rest` links at
/// one precedence level. Its depth is one more than its deepest term's,
/// whatever its length.
pub(crate) fn chain<'src>(first: Expr, rest: Vec<Link>, span: Span) -> ActionResult<'src> {
    let depth = first
        .depth
        .max(Expr::depths(rest.iter().map(|link| &link.operand)));
    let first = Box::new(first);
    node(ExprKind::Chain { first, rest }, span, [depth])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The value of `const c = TEXT;`.
    fn expr(text: &str) -> Expr {
        let source = format!("const c = {text};");
        let (module, errors) = parse(0, &source);
        assert!(errors.is_empty(), "{text}: {errors:?}");
        match module.items.into_iter().next().map(|item| item.node) {
            Some(Item::Const { value, .. }) => value,
            other => panic!("{text}: {other:?}"),
        }
    }

    #[test]
    fn depth_counts_nesting_not_length() {
        for (text, depth) in [
            ("x", 1),
            ("((x))", 1),
            ("-(-(-x))", 4),
            ("x + (y + (z + w))", 4),
            ("sin(a + b * c)", 4),
            ("a + b + c", 2),
            ("a * b * c - d / e", 3),
        ] {
            assert_eq!(expr(text).depth, depth, "{text}");
        }
        let long = vec!["x"; 10_000].join(" - ");
        assert_eq!(expr(&long).depth, 2);
    }

    #[test]
    fn a_chain_is_flat_and_its_links_span_operator_to_operand() {
        // "const c = " is 10 bytes.
        let e = expr("a - (b) * 2 + c");
        let ExprKind::Chain { first, rest } = &e.kind else {
            panic!("{e:?}");
        };
        assert!(matches!(&first.kind, ExprKind::Name(n) if n == "a"));
        let ops: Vec<BinOp> = rest.iter().map(|link| link.op).collect();
        assert_eq!(ops, [BinOp::Sub, BinOp::Add]);
        // `- (b) * 2`: the product is one link, its parentheses included.
        assert_eq!((rest[0].span.start, rest[0].span.end), (12, 21));
        assert!(matches!(&rest[0].operand.kind, ExprKind::Chain { rest, .. } if rest.len() == 1));
        assert_eq!((rest[1].span.start, rest[1].span.end), (22, 25));
        assert_eq!((e.span.start, e.span.end), (10, 25));
    }
}
