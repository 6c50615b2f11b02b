//! Scene items (surfaces, camera, lights, render settings) into the IR,
//! one block a file: [`surface`], [`camera`], [`light`], [`render`].
//!
//! In: the root module's items, after names and imports are resolved.
//! Out: the [`Scene`], or `None` with every error found pushed.
//!
//! What holds: each block's keys, limits, defaults and words come from the
//! settings table ([`crate::ir::settings`]); a constant number is checked
//! as it is evaluated, and a param-driven one gets a [`Rule`], checked
//! here at the params' defaults and by the look at any other values.

mod camera;
mod light;
mod render;
mod surface;

use crate::ir::LookError;
use crate::ir::{
    CameraNodes, Color, Looks, MaterialNodes, NodeId, Rule, RuleKind, Scene, Surface, Vec4Nodes,
};
use crate::span::Span;
use crate::syntax::ast::{Expr, ExprKind, Ident, Item, Member};

use super::constant::Constant;
use super::error::{Allowed, CheckError};
use super::eval::{Frame, Mode};
use super::value::{Type, Value};
use super::{suggest, Checker, LoadedModule};
use render::RenderBlock;

/// A surface's look: its material and rotation.
type SurfaceLook = (MaterialNodes, [NodeId; 16]);

impl<'a> Checker<'a> {
    /// Evaluates the root file's scene items; `None` when something essential
    /// is missing, or when the file is a library: definitions and no scene item.
    pub(super) fn scene(&mut self, modules: &'a [LoadedModule]) -> Option<Scene> {
        let root = modules.last()?;
        let file_start = Span::new(root.file, 0, 0);
        let mut surfaces = Vec::new();
        let mut camera: Option<(Span, Option<CameraNodes>)> = None;
        let mut render: Option<(Span, RenderBlock)> = None;
        let mut lights = Vec::new();
        let mut surface_names: Vec<&'a Ident> = Vec::new();
        for item in &root.module.items {
            let span = item.span;
            match &item.node {
                Item::Surface { name, members } => {
                    if let Some(first) = surface_names.iter().find(|n| n.node == name.node) {
                        self.errors.push(CheckError::Duplicate {
                            span: name.span,
                            what: "surface",
                            name: name.node.clone(),
                            first: first.span,
                        });
                    }
                    surface_names.push(name);
                    surfaces.push(self.surface(name, members, span));
                }
                Item::Camera { members } => {
                    let built = self.camera(members, span);
                    self.single(&mut camera, "camera", span, built);
                }
                Item::Render { members } => {
                    let built = self.render(members);
                    self.single(&mut render, "render", span, built);
                }
                Item::Light { kind, members } => lights.push(self.light(kind, members)),
                _ => {}
            }
        }
        let is_library = surfaces.is_empty()
            && camera.is_none()
            && render.is_none()
            && lights.is_empty()
            && root
                .module
                .items
                .iter()
                .any(|i| !matches!(i.node, Item::Error));
        if is_library {
            return None;
        }
        // An item lost to a syntax error may be the missing one: that error
        // is reported already, and "no surface" would only mislead.
        let lost_items = root
            .module
            .items
            .iter()
            .any(|i| matches!(i.node, Item::Error));
        if surfaces.is_empty() && !lost_items {
            self.errors.push(CheckError::MissingItem {
                span: file_start,
                what: "surface",
            });
        }
        if camera.is_none() && !lost_items {
            self.errors.push(CheckError::MissingItem {
                span: file_start,
                what: "camera",
            });
        }
        if lights.is_empty() && !lost_items {
            self.errors.push(CheckError::NoLights { span: file_start });
        }
        // The param-driven numbers' rules, at the defaults; the constant
        // ones were checked as they were evaluated.
        let defaults: Vec<f64> = self.params.iter().map(|p| p.default).collect();
        let values = self.look.ctx.eval_all(&defaults);
        let broken: Vec<CheckError> = self
            .look
            .rules
            .iter()
            .filter_map(|rule| rule.check(values[rule.node.index()]).err())
            .map(CheckError::from)
            .collect();
        if !broken.is_empty() {
            self.errors.extend(broken);
            return None;
        }
        let render = match render {
            Some((_, block)) => block,
            None => self.render(&[]),
        };
        let (surfaces, surface_looks): (Vec<Surface>, Vec<SurfaceLook>) = surfaces
            .into_iter()
            .collect::<Option<Vec<_>>>()?
            .into_iter()
            .unzip();
        let (materials, rotations) = surface_looks.into_iter().unzip();
        let camera = camera?.1?;
        let lights = lights.into_iter().collect::<Option<Vec<_>>>()?;
        let frame = std::mem::replace(&mut self.look, Frame::new(Mode::Look));
        let looks = Looks {
            context: frame.ctx,
            camera,
            lights,
            materials,
            rotations,
            ambient: render.ambient,
            background: render.background,
            volume: render.volume,
            rules: frame.rules,
        };
        Some(Scene {
            params: std::mem::take(&mut self.params),
            surfaces,
            looks,
            render: render.settings,
        })
    }

    /// Evaluates a number of the scene's look (see [`Mode::Look`]): a
    /// value of type `ty` whose numbers params may drive.
    fn look_value(&mut self, expr: &'a Expr, ty: Type) -> Option<Value> {
        let mut frame = std::mem::replace(&mut self.look, Frame::new(Mode::Look));
        let value = self.eval(&mut frame, expr);
        // The nodes the last expression built are counted here.
        let stop = self.step(&mut frame, expr.span);
        self.look = frame;
        if stop {
            return None;
        }
        match value {
            Value::Poison => None,
            value if value.ty() == Some(ty) => Some(value),
            other => {
                self.mismatch(expr.span, ty, &other);
                None
            }
        }
    }

    /// A look number that must lie in `allowed`.
    fn look_number(
        &mut self,
        expr: &'a Expr,
        what: &'static str,
        allowed: Allowed,
    ) -> Option<NodeId> {
        let mut frame = std::mem::replace(&mut self.look, Frame::new(Mode::Look));
        let number = self.bounded(&mut frame, expr, what, allowed);
        let stop = self.step(&mut frame, expr.span);
        self.look = frame;
        number.filter(|_| !stop)
    }

    /// Reports a required key as missing, unless a member of the block
    /// failed to parse: that member may be the key, and the syntax error
    /// is already reported.
    fn missing_key(
        &mut self,
        members: &[Member],
        span: Span,
        block: &'static str,
        key: &'static str,
    ) {
        if !members.iter().any(|m| matches!(m, Member::Error)) {
            self.errors
                .push(CheckError::MissingKey { span, block, key });
        }
    }

    /// Keeps the first of an item that may appear once, reporting the others.
    fn single<T>(
        &mut self,
        slot: &mut Option<(Span, T)>,
        what: &'static str,
        span: Span,
        value: T,
    ) {
        match slot {
            Some((first, _)) => self.errors.push(CheckError::Duplicate {
                span,
                what,
                name: what.to_string(),
                first: *first,
            }),
            None => *slot = Some((span, value)),
        }
    }

    /// A scene setting: a compile-time value of type `ty`.
    fn setting(&mut self, expr: &'a Expr, what: &'static str, ty: Type) -> Option<Constant> {
        let constant = self.eval_constant(expr, what)?;
        let found = constant_type(&constant);
        if found == ty {
            Some(constant)
        } else {
            self.errors.push(CheckError::TypeMismatch {
                span: expr.span,
                expected: ty,
                found,
            });
            None
        }
    }

    /// A finite look vector: a constant is checked now, a param-driven
    /// component at every frame.
    fn vector(&mut self, expr: &'a Expr, what: &'static str) -> Option<Vec4Nodes> {
        let Value::Vec4(nodes) = self.look_value(expr, Type::Vec4)? else {
            return None;
        };
        let ctx = &self.look.ctx;
        if nodes
            .iter()
            .any(|&id| ctx.const_value(id).is_some_and(|x| !x.is_finite()))
        {
            self.errors.push(CheckError::Rule(LookError::NotFinite {
                span: expr.span,
                what,
            }));
            return None;
        }
        for &node in &nodes {
            if ctx.const_value(node).is_none() {
                self.look.rules.push(Rule {
                    node,
                    span: expr.span,
                    what,
                    kind: RuleKind::Finite,
                });
            }
        }
        Some(Vec4Nodes {
            nodes,
            span: expr.span,
        })
    }

    /// A look colour.
    fn color(&mut self, expr: &'a Expr) -> Option<[NodeId; 3]> {
        match self.look_value(expr, Type::Color)? {
            Value::Color(c) => Some(c),
            _ => None,
        }
    }

    /// A compile-time colour (the highlights).
    fn constant_color(&mut self, expr: &'a Expr, what: &'static str) -> Option<Color> {
        match self.setting(expr, what, Type::Color)? {
            Constant::Color(c) => Some(c),
            _ => None,
        }
    }

    fn number(&mut self, expr: &'a Expr, what: &'static str, allowed: Allowed) -> Option<f64> {
        match self.setting(expr, what, Type::Float)? {
            Constant::Float(x) => self.check_range(x, expr.span, what, allowed),
            _ => None,
        }
    }

    fn integer(&mut self, expr: &'a Expr, what: &'static str, lo: u32, hi: u32) -> Option<u32> {
        let x = self.number(expr, what, Allowed::Closed(f64::from(lo), f64::from(hi)))?;
        if x.fract() != 0.0 {
            self.errors.push(CheckError::NotInteger {
                span: expr.span,
                what,
                value: x,
            });
            return None;
        }
        Some(x as u32)
    }

    /// A bare word among `options` (`perspective`, `off`, ...).
    fn word(
        &mut self,
        expr: &'a Expr,
        setting: &'static str,
        options: &'static [&'static str],
    ) -> Option<&'static str> {
        let ExprKind::Name(word) = &expr.kind else {
            self.errors.push(CheckError::UnknownWord {
                span: expr.span,
                setting,
                word: String::new(),
                options,
                suggestion: None,
            });
            return None;
        };
        if let Some(option) = options.iter().find(|o| **o == word) {
            return Some(option);
        }
        self.errors.push(CheckError::UnknownWord {
            span: expr.span,
            setting,
            word: word.clone(),
            options,
            suggestion: suggest(word, options.iter().copied()),
        });
        None
    }
}

fn constant_type(c: &Constant) -> Type {
    match c {
        Constant::Float(_) => Type::Float,
        Constant::Vec4(_) => Type::Vec4,
        Constant::Color(_) => Type::Color,
        Constant::Rotation(_) => Type::Rotation,
        Constant::Box(_) => Type::Box,
        Constant::Material(_) => Type::Material,
        Constant::List(items) => Type::List(items.len()),
    }
}

/// The scene of `text` and the checker's errors, for the blocks' tests.
#[cfg(test)]
fn checked(text: &str) -> (Option<Scene>, Vec<CheckError>) {
    let checked = super::check_source("scene.imp4", text);
    let errors = checked
        .problems
        .into_iter()
        .filter_map(|p| match p {
            super::Problem::Check(error) => Some(error),
            _ => None,
        })
        .collect();
    (checked.scene, errors)
}
