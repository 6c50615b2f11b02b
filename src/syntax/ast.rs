//! The abstract syntax tree, exactly as written: no names resolved, no
//! types known. Every node carries its span.
//!
//! Invariant: no expression is deeper than [`MAX_EXPR_DEPTH`]; the parser
//! rejects deeper ones, so every later walk over the AST may recurse and
//! dropping an AST never overflows the stack.
//!
//! Depth counts real nesting only: each node is one deeper than its
//! deepest child (an operand of unary minus or `^`, a call's argument, a
//! list or tuple entry, a block's part, a chain's term). Grouping
//! parentheses add nothing by themselves, and a run of `+ -` (or of `* /`)
//! at one precedence level is one flat [`ExprKind::Chain`], one level deep
//! however many terms it has: a polynomial of a hundred thousand terms is
//! fine, and walks over the AST loop over its terms instead of recursing
//! on them. `a + (b + (c + ...))` still nests, one level per parenthesis.

use crate::span::{Span, Spanned};

/// The deepest expression the parser accepts.
pub const MAX_EXPR_DEPTH: u32 = 256;

pub type Ident = Spanned<String>;

/// One parsed file.
#[derive(Clone, Debug, Default)]
pub struct Module {
    pub items: Vec<Spanned<Item>>,
    /// How many tokens the file has: the measure of its size that comments
    /// and whitespace do not inflate (the checker's work budget grows with it).
    pub tokens: usize,
}

#[derive(Clone, Debug)]
pub enum Item {
    /// `import "path";`
    Import {
        path: Spanned<String>,
    },
    /// `const NAME = VALUE;`
    Const {
        name: Ident,
        value: Expr,
    },
    /// `param NAME = DEFAULT in [LO, HI];`
    Param {
        name: Ident,
        default: Expr,
        range: Option<(Expr, Expr)>,
    },
    Fn(FnDef),
    /// `surface NAME { members }`
    Surface {
        name: Ident,
        members: Vec<Member>,
    },
    /// `camera { members }`
    Camera {
        members: Vec<Member>,
    },
    /// `light KIND { members }`
    Light {
        kind: Ident,
        members: Vec<Member>,
    },
    /// `render { members }`
    Render {
        members: Vec<Member>,
    },
    /// Where the parser recovered from an error (already reported).
    Error,
}

#[derive(Clone, Debug)]
pub struct FnDef {
    pub name: Ident,
    pub params: Vec<(Ident, Ident)>,
    pub ret: Option<Ident>,
    pub body: Expr,
}

/// A `key = value;` line of a block, or a surface's `f(args) = body;`.
#[derive(Clone, Debug)]
pub enum Member {
    Assign {
        key: Ident,
        value: Expr,
    },
    Function {
        name: Ident,
        args: Vec<Ident>,
        body: Expr,
    },
    /// Where the parser recovered from an error (already reported).
    Error,
}

#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum BinOp {
    Add,
    Sub,
    Mul,
    Div,
    Pow,
}

impl BinOp {
    pub fn symbol(self) -> &'static str {
        match self {
            BinOp::Add => "+",
            BinOp::Sub => "-",
            BinOp::Mul => "*",
            BinOp::Div => "/",
            BinOp::Pow => "^",
        }
    }
}

#[derive(Clone, Debug)]
pub struct Expr {
    pub kind: ExprKind,
    pub span: Span,
    /// 1 for a leaf; one more than the deepest child otherwise.
    pub depth: u32,
}

#[derive(Clone, Debug)]
pub enum ExprKind {
    /// A literal; `integer` when written without `.` or exponent.
    Number {
        value: f64,
        integer: bool,
    },
    Name(String),
    Neg(Box<Expr>),
    /// `a ^ b`; the other operators are written as a [`ExprKind::Chain`].
    Binary(BinOp, Box<Expr>, Box<Expr>),
    /// `first op1 e1 op2 e2 ...` with every op of one precedence level
    /// (`+ -` or `* /`), which groups to the left: `((first op1 e1) op2 e2) ...`.
    /// Stored flat, never as nested nodes, so that its length costs no depth.
    Chain {
        first: Box<Expr>,
        rest: Vec<Link>,
    },
    Call {
        name: Ident,
        args: Vec<Expr>,
    },
    /// `(a, b, ...)` with other than one element (one is just grouping).
    Tuple(Vec<Expr>),
    /// `[a, b, ...]`
    List(Vec<Expr>),
    /// `e.x`
    Member(Box<Expr>, Ident),
    /// `{ let a = ...; value }`
    Block {
        lets: Vec<(Ident, Expr)>,
        value: Box<Expr>,
    },
    /// `phong { key = value; ... }`
    Record {
        name: Ident,
        members: Vec<Member>,
    },
}

/// One operator of a [`ExprKind::Chain`] and its right operand.
#[derive(Clone, Debug)]
pub struct Link {
    /// `+ - * /`, never `^`.
    pub op: BinOp,
    /// From the operator to the end of the operand, its closing parentheses
    /// included. The step `(... op operand)` spans from the chain's start to
    /// here, as the binary node it stands for would.
    pub span: Span,
    pub operand: Expr,
}

/// Why an expression was refused while being built.
#[derive(Copy, Clone, Debug)]
pub struct TooDeep(pub Span);

impl Expr {
    pub fn leaf(kind: ExprKind, span: Span) -> Expr {
        Expr {
            kind,
            span,
            depth: 1,
        }
    }

    /// An inner node over children of the given depths, refused when it
    /// would be deeper than [`MAX_EXPR_DEPTH`].
    pub fn node(
        kind: ExprKind,
        span: Span,
        children: impl IntoIterator<Item = u32>,
    ) -> Result<Expr, TooDeep> {
        let depth = 1 + children.into_iter().max().unwrap_or(0);
        if depth > MAX_EXPR_DEPTH {
            return Err(TooDeep(span));
        }
        Ok(Expr { kind, span, depth })
    }

    pub fn depths<'a>(exprs: impl IntoIterator<Item = &'a Expr>) -> u32 {
        exprs.into_iter().map(|e| e.depth).max().unwrap_or(0)
    }
}

/// The deepest expression among a block's members.
pub fn members_depth(members: &[Member]) -> u32 {
    members
        .iter()
        .map(|m| match m {
            Member::Assign { value, .. } => value.depth,
            Member::Function { body, .. } => body.depth,
            Member::Error => 0,
        })
        .max()
        .unwrap_or(0)
}
