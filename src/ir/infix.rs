//! An expression as infix text, for people to read (`imp4c --emit gradient`).
//!
//! In: a [`Context`], a root node and the params' names.
//! Out: text such as `2 * x * (1 - r / sqrt(x^2 + y^2))`.
//!
//! Precedence, loosest first: `+ -`, then `* /`, then unary `-`, then `^`.
//! Binary operators group to the left except `^`, which groups to the
//! right; parentheses appear only where the tree differs from that reading,
//! so the text parses back to the same tree (`a - (b - c)` keeps its
//! parentheses, though a reader might drop them). Other operations are calls:
//! `sin(x)`, `min(a, b)`, `atan2(y, x)`.
//!
//! A DAG printed as a tree can be exponentially long. So the expression is
//! first printed inline, with shared nodes repeated, and if that passes
//! [`INLINE_LIMIT`] characters it is printed again in let form: one line
//! `tK = ...;` per non-leaf node used more than once (in arena order, so
//! each line uses only earlier names), then the root's line. Every node is
//! then written once, so the text is linear in the number of nodes.
//!
//! Nothing recurses: printing walks an explicit stack.
//!
//! Why this is not [`crate::codegen`]'s expression emitter: it prints the
//! scene language itself, for `imp4c --emit ir` and `--emit gradient`,
//! from the IR's own layer, below codegen; its `^` is right-associative
//! and binds tighter than unary minus, which the emitter's `Prec`
//! ladder has no place for; and it repeats a shared node inline up to
//! [`INLINE_LIMIT`] before naming it, where the emitter names every
//! shared node, so the two texts differ for the same DAG (the snapshots
//! of both forms hold them). Serving both from one printer means moving
//! the emitter down into `ir` with a third language, the scene's own.

use std::fmt::Write;

use super::{BinaryOp, Context, Node, NodeId, UnaryOp};

/// The most characters the inline form may have before let form is used.
pub const INLINE_LIMIT: usize = 4096;

/// `root` as infix text; param `k` prints as `param_names[k]` (or `$k` if
/// the slice is too short).
pub fn infix(ctx: &Context, root: NodeId, param_names: &[String]) -> String {
    let printer = Printer { ctx, param_names };
    let mut out = String::new();
    if printer.expression(&mut out, root, &Names::none(), INLINE_LIMIT) {
        return out;
    }
    out.clear();
    let names = Names::shared(ctx, root);
    for (k, &id) in names.order.iter().enumerate() {
        let _ = write!(out, "t{k} = ");
        printer.expression(&mut out, id, &names, usize::MAX);
        out.push_str(";\n");
    }
    printer.expression(&mut out, root, &names, usize::MAX);
    out
}

/// How tightly an expression binds; an operand looser than its place
/// requires gets parentheses.
#[derive(Copy, Clone, PartialEq, Eq, PartialOrd, Ord)]
enum Level {
    Sum,
    Product,
    Negation,
    Power,
    Atom,
}

fn level(node: Node) -> Level {
    match node {
        Node::Const(bits) if f64::from_bits(bits) < 0.0 => Level::Negation,
        Node::Const(_) | Node::Var(_) | Node::Param(_) => Level::Atom,
        Node::Unary(UnaryOp::Neg, _) => Level::Negation,
        Node::Unary(..) => Level::Atom,
        Node::Binary(BinaryOp::Add | BinaryOp::Sub, ..) => Level::Sum,
        Node::Binary(BinaryOp::Mul | BinaryOp::Div, ..) => Level::Product,
        Node::Binary(BinaryOp::Pow, ..) | Node::PowI(..) => Level::Power,
        Node::Binary(BinaryOp::Min | BinaryOp::Max | BinaryOp::Atan2, ..) => Level::Atom,
    }
}

/// The let-form names: `name[i]` is K for the node printed as `tK`.
struct Names {
    name: Vec<Option<usize>>,
    /// The named nodes, in arena order.
    order: Vec<NodeId>,
}

impl Names {
    fn none() -> Self {
        Names {
            name: Vec::new(),
            order: Vec::new(),
        }
    }

    /// Names every node below `root` that is not a leaf and has more than
    /// one use.
    fn shared(ctx: &Context, root: NodeId) -> Self {
        let live = ctx.reachable(root);
        let mut uses = vec![0u32; root.index() + 1];
        for &id in &live {
            for operand in ctx.node(id).operands() {
                uses[operand.index()] = uses[operand.index()].saturating_add(1);
            }
        }
        let mut names = Names {
            name: vec![None; root.index() + 1],
            order: Vec::new(),
        };
        for id in live {
            let leaf = ctx.node(id).operands().next().is_none();
            if !leaf && uses[id.index()] > 1 {
                names.name[id.index()] = Some(names.order.len());
                names.order.push(id);
            }
        }
        names
    }

    fn get(&self, id: NodeId) -> Option<usize> {
        self.name.get(id.index()).copied().flatten()
    }
}

struct Printer<'a> {
    ctx: &'a Context,
    param_names: &'a [String],
}

/// Work left on the printing stack.
enum Item {
    /// A node, in a place that requires at least this level.
    Expr(NodeId, Level),
    Text(&'static str),
    Exponent(i32),
}

impl Printer<'_> {
    /// Appends `top` to `out`, writing named nodes below it by name. Stops
    /// and returns false once `out` is longer than `limit`.
    fn expression(&self, out: &mut String, top: NodeId, names: &Names, limit: usize) -> bool {
        let mut stack = vec![Item::Expr(top, Level::Sum)];
        while let Some(item) = stack.pop() {
            if out.len() > limit {
                return false;
            }
            let (id, required) = match item {
                Item::Text(text) => {
                    out.push_str(text);
                    continue;
                }
                Item::Exponent(n) if n < 0 => {
                    let _ = write!(out, "({n})");
                    continue;
                }
                Item::Exponent(n) => {
                    let _ = write!(out, "{n}");
                    continue;
                }
                Item::Expr(id, required) => (id, required),
            };
            if let Some(k) = names.get(id).filter(|_| id != top) {
                let _ = write!(out, "t{k}");
                continue;
            }
            let node = self.ctx.node(id);
            if level(node) < required {
                out.push('(');
                stack.push(Item::Text(")"));
            }
            // Operands go on the stack last first, so they pop in order.
            match node {
                Node::Const(bits) => out.push_str(&number(f64::from_bits(bits))),
                Node::Var(axis) => out.push_str(axis.name()),
                Node::Param(p) => match self.param_names.get(p.index()) {
                    Some(name) => out.push_str(name),
                    None => {
                        let _ = write!(out, "${}", p.index());
                    }
                },
                Node::Unary(UnaryOp::Neg, a) => {
                    out.push('-');
                    stack.push(Item::Expr(a, Level::Negation));
                }
                Node::Unary(op, a) => {
                    out.push_str(op.name());
                    out.push('(');
                    stack.push(Item::Text(")"));
                    stack.push(Item::Expr(a, Level::Sum));
                }
                Node::PowI(a, n) => {
                    stack.push(Item::Exponent(n));
                    stack.push(Item::Text("^"));
                    stack.push(Item::Expr(a, Level::Atom));
                }
                Node::Binary(op, a, b) => {
                    let (left, symbol, right) = match op {
                        BinaryOp::Add => (Level::Sum, " + ", Level::Product),
                        BinaryOp::Sub => (Level::Sum, " - ", Level::Product),
                        BinaryOp::Mul => (Level::Product, " * ", Level::Negation),
                        BinaryOp::Div => (Level::Product, " / ", Level::Negation),
                        BinaryOp::Pow => (Level::Atom, "^", Level::Power),
                        BinaryOp::Min | BinaryOp::Max | BinaryOp::Atan2 => {
                            out.push_str(op.name());
                            out.push('(');
                            stack.push(Item::Text(")"));
                            (Level::Sum, ", ", Level::Sum)
                        }
                    };
                    stack.push(Item::Expr(b, right));
                    stack.push(Item::Text(symbol));
                    stack.push(Item::Expr(a, left));
                }
            }
        }
        out.len() <= limit
    }
}

/// Plain decimals for everyday magnitudes, exponent form for the rest
/// (Display alone would write 1e300 as 301 digits).
fn number(v: f64) -> String {
    let magnitude = v.abs();
    if magnitude == 0.0 || !magnitude.is_finite() || (1e-4..1e15).contains(&magnitude) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}
