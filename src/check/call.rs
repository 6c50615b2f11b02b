//! Calls: the builtins that are more than one IR node (vectors, colours,
//! boxes, rotations, materials) and the inlining of user functions.

use glam::DVec4;

use crate::ir::LookError;
use crate::ir::{BinaryOp, Domain, Material, NodeId, ParamId, Rule, RuleKind, UnaryOp};
use crate::span::Span;
use crate::syntax::ast::{Expr, ExprKind, FnDef, Ident, Member};

use super::constant::material_nodes;
use super::error::{Allowed, Arity, CheckError};
use super::eval::{builtin_function_names, Frame, Mode, PLANES, PLANE_NAMES};
use super::value::{Type, Value};
use super::{suggest, Checker, Entered, FnState, GlobalKind, MAX_CALL_DEPTH, MAX_INLINED_CALLS};

/// The first placeholder param id of generic checks; such params never reach the IR.
const PLACEHOLDER_BASE: u32 = u32::MAX / 2;

/// The phong keys, in the order the reference lists them.
pub const PHONG_KEYS: &[&str] = &[
    "color",
    "ambient",
    "diffuse",
    "specular",
    "ka",
    "kd",
    "ks",
    "shininess",
];

impl<'a> Checker<'a> {
    pub(super) fn eval_call_other(
        &mut self,
        frame: &mut Frame<'a>,
        name: &'a Ident,
        args: &'a [Expr],
        span: Span,
    ) -> Value {
        match name.node.as_str() {
            "atan2" => {
                if !self.arity(name, args, Arity::Exactly(2), span) {
                    return Value::Poison;
                }
                self.fold_floats(frame, args, |ctx, y, x| ctx.binary(BinaryOp::Atan2, y, x))
            }
            "dot" | "length" => {
                let n = if name.node == "dot" { 2 } else { 1 };
                if !self.arity(name, args, Arity::Exactly(n), span) {
                    return Value::Poison;
                }
                let vectors: Vec<Option<[NodeId; 4]>> =
                    args.iter().map(|a| self.vec4(frame, a)).collect();
                let (u, v) = match vectors.as_slice() {
                    [Some(u)] => (*u, *u),
                    [Some(u), Some(v)] => (*u, *v),
                    _ => return Value::Poison,
                };
                let ctx = &mut frame.ctx;
                let mut sum = ctx.constant(0.0);
                for i in 0..4 {
                    let term = ctx.mul(u[i], v[i]);
                    sum = ctx.add(sum, term);
                }
                Value::Float(if n == 1 {
                    ctx.unary(UnaryOp::Sqrt, sum)
                } else {
                    sum
                })
            }
            "rgb" => self.rgb(frame, name, args, span),
            "box" => self.domain(frame, name, args, span),
            "rotation" => self.rotation(frame, name, args, span),
            _ => match self.globals.get(name.node.as_str()).map(|g| g.kind) {
                Some(GlobalKind::Fn(def)) => self.call_user(frame, def, args, span),
                _ => {
                    let functions = self
                        .globals
                        .iter()
                        .filter(|(_, g)| matches!(g.kind, GlobalKind::Fn(_)))
                        .map(|(n, _)| *n);
                    let count = self.globals.len() + builtin_function_names().count();
                    let suggestion = self.suggest_among(
                        &name.node,
                        count,
                        functions.chain(builtin_function_names().map(|n| -> &'a str { n })),
                    );
                    self.error(CheckError::UnknownFunction {
                        span: name.span,
                        name: name.node.clone(),
                        suggestion,
                    })
                }
            },
        }
    }

    fn vec4(&mut self, frame: &mut Frame<'a>, expr: &'a Expr) -> Option<[NodeId; 4]> {
        match self.eval(frame, expr) {
            Value::Vec4(v) => Some(v),
            other => {
                self.mismatch(expr.span, Type::Vec4, &other);
                None
            }
        }
    }

    /// A constant float that must lie in `allowed`.
    /// Evaluates a float that must lie in `allowed`: a constant is checked
    /// now, and a number that params drive gets a [`Rule`], checked at
    /// every frame ([`crate::ir::Looks::at`]).
    pub(super) fn bounded(
        &mut self,
        frame: &mut Frame<'a>,
        expr: &'a Expr,
        what: &'static str,
        allowed: Allowed,
    ) -> Option<NodeId> {
        let id = self.driven_float(frame, expr, what)?;
        match frame.ctx.const_value(id) {
            Some(x) => {
                self.check_range(x, expr.span, what, allowed)?;
            }
            None => frame.rules.push(Rule {
                node: id,
                span: expr.span,
                what,
                kind: RuleKind::Range(allowed),
            }),
        }
        Some(id)
    }

    /// `Some(x)` when `x` lies in `allowed`; otherwise reports it.
    pub fn check_range(
        &mut self,
        x: f64,
        span: Span,
        what: &'static str,
        allowed: Allowed,
    ) -> Option<f64> {
        if allowed.contains(x) {
            Some(x)
        } else {
            self.errors.push(CheckError::Rule(LookError::OutOfRange {
                span,
                what,
                value: x,
                allowed,
            }));
            None
        }
    }

    fn rgb(&mut self, frame: &mut Frame<'a>, name: &Ident, args: &'a [Expr], span: Span) -> Value {
        if !self.arity(name, args, Arity::Exactly(3), span) {
            return Value::Poison;
        }
        let channels: Vec<Option<NodeId>> = args
            .iter()
            .map(|a| self.bounded(frame, a, "a colour channel", Allowed::Closed(0.0, 1.0)))
            .collect();
        match channels.as_slice() {
            [Some(r), Some(g), Some(b)] => Value::Color([*r, *g, *b]),
            _ => Value::Poison,
        }
    }

    /// `box(lo, hi)` or `box([x0, x1], [y0, y1], [z0, z1], [w0, w1])`.
    fn domain(
        &mut self,
        frame: &mut Frame<'a>,
        name: &Ident,
        args: &'a [Expr],
        span: Span,
    ) -> Value {
        if !self.arity(name, args, Arity::OneOf(2, 4), span) {
            return Value::Poison;
        }
        let sides: Vec<Option<(f64, f64)>> = if args.len() == 2 {
            let lo = self.constant_float(frame, &args[0], "a box side");
            let hi = self.constant_float(frame, &args[1], "a box side");
            match (lo, hi) {
                (Some(lo), Some(hi)) => {
                    vec![self.interval(lo, hi, args[0].span.to(args[1].span)); 4]
                }
                _ => return Value::Poison,
            }
        } else {
            args.iter().map(|a| self.side(frame, a)).collect()
        };
        let sides: Option<Vec<(f64, f64)>> = sides.into_iter().collect();
        let Some(sides) = sides else {
            return Value::Poison;
        };
        Value::Box(Domain {
            lo: DVec4::from_array([sides[0].0, sides[1].0, sides[2].0, sides[3].0]),
            hi: DVec4::from_array([sides[0].1, sides[1].1, sides[2].1, sides[3].1]),
        })
    }

    /// One `[lo, hi]` side of a box.
    fn side(&mut self, frame: &mut Frame<'a>, expr: &'a Expr) -> Option<(f64, f64)> {
        match &expr.kind {
            ExprKind::List(items) if items.len() == 2 => {
                let lo = self.constant_float(frame, &items[0], "a box side");
                let hi = self.constant_float(frame, &items[1], "a box side");
                self.interval(lo?, hi?, expr.span)
            }
            _ => {
                let value = self.eval(frame, expr);
                self.mismatch(expr.span, Type::List(2), &value);
                None
            }
        }
    }

    /// Requires finite `lo < hi`.
    fn interval(&mut self, lo: f64, hi: f64, span: Span) -> Option<(f64, f64)> {
        if !(lo.is_finite() && hi.is_finite()) {
            self.errors.push(CheckError::Rule(LookError::NotFinite {
                span,
                what: "a box side",
            }));
            return None;
        }
        if lo >= hi {
            self.errors.push(CheckError::EmptyInterval {
                span,
                what: "a box side",
                lo,
                hi,
            });
            return None;
        }
        Some((lo, hi))
    }

    fn rotation(
        &mut self,
        frame: &mut Frame<'a>,
        name: &Ident,
        args: &'a [Expr],
        span: Span,
    ) -> Value {
        if !self.arity(name, args, Arity::Exactly(2), span) {
            return Value::Poison;
        }
        let plane = match &args[0].kind {
            ExprKind::Name(word) => PLANES
                .iter()
                .find(|(n, _)| n == word)
                .map(|&(_, axes)| axes),
            _ => None,
        };
        let angle = self.driven_float(frame, &args[1], "a rotation angle");
        let Some((a, b)) = plane else {
            let word = match &args[0].kind {
                ExprKind::Name(word) => word.clone(),
                _ => String::new(),
            };
            let suggestion = suggest(&word, PLANE_NAMES.iter().copied());
            return self.error(CheckError::UnknownWord {
                span: args[0].span,
                setting: "rotation plane",
                word,
                options: PLANE_NAMES,
                suggestion,
            });
        };
        let Some(theta) = angle else {
            return Value::Poison;
        };
        let ctx = &mut frame.ctx;
        let (sin, cos) = (
            ctx.unary(UnaryOp::Sin, theta),
            ctx.unary(UnaryOp::Cos, theta),
        );
        let minus_sin = ctx.neg(sin);
        let (zero, one) = (ctx.constant(0.0), ctx.constant(1.0));
        let mut m = [zero; 16];
        for axis in 0..4 {
            m[5 * axis] = one;
        }
        // Column a is cos e_a + sin e_b, column b is -sin e_a + cos e_b.
        m[4 * a + a] = cos;
        m[4 * a + b] = sin;
        m[4 * b + a] = minus_sin;
        m[4 * b + b] = cos;
        Value::Rotation(m)
    }

    /// `phong { key = value; ... }`
    pub(super) fn material(&mut self, frame: &mut Frame<'a>, members: &'a [Member]) -> Value {
        let mut material = material_nodes(&mut frame.ctx, &Material::default());
        let mut color = None;
        let (mut ambient, mut diffuse) = (None, None);
        for (key, value) in self.assignments(members, "phong", PHONG_KEYS) {
            let unit = Allowed::Closed(0.0, 1.0);
            let (slot, allowed, what) = match key.node.as_str() {
                "color" | "ambient" | "diffuse" | "specular" => {
                    let c = match self.eval(frame, value) {
                        Value::Color(c) => c,
                        other => {
                            self.mismatch(value.span, Type::Color, &other);
                            continue;
                        }
                    };
                    match key.node.as_str() {
                        "color" => color = Some(c),
                        "ambient" => ambient = Some(c),
                        "diffuse" => diffuse = Some(c),
                        _ => material.specular = c,
                    }
                    continue;
                }
                "ka" => (&mut material.ka, unit, "ka"),
                "kd" => (&mut material.kd, unit, "kd"),
                "ks" => (&mut material.ks, unit, "ks"),
                _ => (&mut material.shininess, Allowed::AtLeast(0.0), "shininess"),
            };
            if let Some(id) = self.bounded(frame, value, what, allowed) {
                *slot = id;
            }
        }
        let base = color.unwrap_or(material.diffuse);
        material.ambient = ambient.unwrap_or(base);
        material.diffuse = diffuse.unwrap_or(base);
        Value::Material(material)
    }

    /// Inlines a call of a user function.
    fn call_user(
        &mut self,
        frame: &mut Frame<'a>,
        def: &'a FnDef,
        args: &'a [Expr],
        span: Span,
    ) -> Value {
        if !self.arity(&def.name, args, Arity::Exactly(def.params.len()), span) {
            return Value::Poison;
        }
        let values: Vec<Value> = args.iter().map(|a| self.eval(frame, a)).collect();
        if values.contains(&Value::Poison) {
            return Value::Poison;
        }
        let mut ok = true;
        for ((value, arg), (_, ty)) in values.iter().zip(args).zip(&def.params) {
            let Some(expected) = Type::from_name(&ty.node) else {
                ok = false; // reported by the generic check
                continue;
            };
            if value.ty() != Some(expected) {
                self.mismatch(arg.span, expected, value);
                ok = false;
            }
        }
        if !ok || !self.generic_check(def, span) {
            return Value::Poison;
        }
        self.inline(frame, def, values, span, true)
    }

    /// Evaluates `def`'s body on `values`, once per distinct argument list
    /// in this frame: the memo key is the arguments' identities (node ids
    /// for numbers, bit patterns for the rest), whatever their types. A
    /// call is a step whether or not it is memoized. `call` tells a call
    /// written in the source from a function's own check.
    fn inline(
        &mut self,
        frame: &mut Frame<'a>,
        def: &'a FnDef,
        values: Vec<Value>,
        span: Span,
        call: bool,
    ) -> Value {
        if self.step(frame, span) {
            return Value::Poison;
        }
        let name = def.name.node.as_str();
        let mut key = Vec::new();
        for value in &values {
            value.push_key(&mut key);
        }
        let key = (name, key);
        if let Some(value) = frame.memo.get(&key) {
            return value.clone();
        }
        if let Some(cycle) = self.cycle_through(name) {
            return self.error(CheckError::Recursion { span, cycle });
        }
        if self.in_progress.len() >= MAX_CALL_DEPTH {
            // Reported once: a chain deeper than the limit is usually
            // entered again from each of its functions' own checks.
            if !self.too_deep {
                self.too_deep = true;
                let chain = self.in_progress.iter().map(|e| e.name.to_string());
                let chain = chain.chain([name.to_string()]).collect();
                self.errors.push(CheckError::CallsTooDeep {
                    span,
                    limit: MAX_CALL_DEPTH,
                    chain,
                });
            }
            return Value::Poison;
        }
        self.inlined += 1;
        if self.inlined > MAX_INLINED_CALLS {
            self.exhausted = true;
            let (span, chain) = self.expansion_site(span);
            return self.error(CheckError::TooManyCalls {
                span,
                limit: MAX_INLINED_CALLS,
                chain,
            });
        }
        let saved = frame.take_locals();
        for ((param, _), value) in def.params.iter().zip(values) {
            frame.bind(&param.node, value);
        }
        self.in_progress.push(Entered { name, span, call });
        let result = self.eval(frame, &def.body);
        self.in_progress.pop();
        frame.restore_locals(saved);
        let result = self.check_return(def, result);
        frame.memo.insert(key, result.clone());
        result
    }

    fn check_return(&mut self, def: &'a FnDef, result: Value) -> Value {
        let Some(ret) = &def.ret else { return result };
        match Type::from_name(&ret.node) {
            Some(expected) if result.ty().is_some_and(|t| t != expected) => {
                self.mismatch(value_span(&def.body), expected, &result)
            }
            _ => result,
        }
    }

    /// The call chain from an earlier call of `name` back to it, if any.
    fn cycle_through(&self, name: &str) -> Option<Vec<String>> {
        let start = self.in_progress.iter().position(|e| e.name == name)?;
        let mut cycle: Vec<String> = self.in_progress[start..]
            .iter()
            .map(|e| e.name.to_string())
            .collect();
        cycle.push(name.to_string());
        Some(cycle)
    }

    /// Checks `def` once on placeholder arguments; `true` when it is clean.
    pub(super) fn generic_check(&mut self, def: &'a FnDef, call_span: Span) -> bool {
        let name = def.name.node.as_str();
        match self.fn_states.get(name) {
            Some(FnState::Clean) => return true,
            Some(FnState::Failed) => return false,
            Some(FnState::Checking) => {
                // Re-entered from its own generic check: let `inline` name the cycle.
                return true;
            }
            None => {}
        }
        self.fn_states.insert(name, FnState::Checking);
        let errors_before = self.errors.len();
        let mut frame = Frame::new(Mode::Generic);
        let mut values = Vec::new();
        let mut placeholder = PLACEHOLDER_BASE;
        let mut next = |frame: &mut Frame<'a>| {
            placeholder += 1;
            frame.ctx.param(ParamId(placeholder))
        };
        for (_, ty) in &def.params {
            let value = match Type::from_name(&ty.node) {
                Some(Type::Float) => Value::Float(next(&mut frame)),
                Some(Type::Vec4) => Value::Vec4([(); 4].map(|_| next(&mut frame))),
                Some(Type::Color) => Value::Color([(); 3].map(|_| next(&mut frame))),
                Some(Type::Rotation) => Value::Rotation([(); 16].map(|_| next(&mut frame))),
                Some(Type::Box) => Value::Box(Domain {
                    lo: DVec4::splat(-1.0),
                    hi: DVec4::ONE,
                }),
                Some(Type::Material) => {
                    Value::Material(material_nodes(&mut frame.ctx, &Material::default()))
                }
                _ => {
                    let suggestion = suggest(&ty.node, Type::DECLARABLE.iter().map(|(n, _)| *n));
                    self.errors.push(CheckError::UnknownType {
                        span: ty.span,
                        name: ty.node.clone(),
                        suggestion,
                    });
                    Value::Poison
                }
            };
            values.push(value);
        }
        if let Some(ret) = &def.ret {
            if Type::from_name(&ret.node).is_none() {
                let suggestion = suggest(&ret.node, Type::DECLARABLE.iter().map(|(n, _)| *n));
                self.errors.push(CheckError::UnknownType {
                    span: ret.span,
                    name: ret.node.clone(),
                    suggestion,
                });
            }
        }
        self.inline(&mut frame, def, values, call_span, false);
        let clean = self.errors.len() == errors_before;
        self.fn_states.insert(
            name,
            if clean {
                FnState::Clean
            } else {
                FnState::Failed
            },
        );
        clean
    }
}

/// Where a function body's value is written: a block's last expression.
fn value_span(body: &Expr) -> Span {
    match &body.kind {
        ExprKind::Block { value, .. } => value_span(value),
        _ => body.span,
    }
}
