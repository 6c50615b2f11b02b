//! `surface NAME { f(...) = ...; domain = ...; material = ...; rotate = ...; }`.
//!
//! In: a surface item. Out: the [`Surface`] (its field DAG and domain) and
//! its look (material and rotation nodes). What holds: exactly one `f`, of
//! one or four arguments; a constant box domain; a rotation built from
//! plane rotations only.

use glam::DMat4;

use crate::ir::{Axis, Field, Material, Surface};
use crate::span::Span;
use crate::syntax::ast::{Expr, Ident, Member};

use super::super::constant::{material_nodes, Constant};
use super::super::error::CheckError;
use super::super::eval::{Frame, Mode};
use super::super::value::{Type, Value};
use super::super::Checker;
use super::SurfaceLook;

const SURFACE_KEYS: &[&str] = &["f", "domain", "material", "rotate"];

impl<'a> Checker<'a> {
    pub(super) fn surface(
        &mut self,
        name: &'a Ident,
        members: &'a [Member],
        span: Span,
    ) -> Option<(Surface, SurfaceLook)> {
        let mut field_def = None;
        // The first `f` member, of either form: every later one is a duplicate.
        let mut first_f: Option<&Ident> = None;
        for member in members {
            let key = match member {
                Member::Function { name, .. } => name,
                Member::Assign { key, .. } => key,
                Member::Error => continue,
            };
            if key.node != "f" {
                continue;
            }
            if let Some(first) = first_f {
                self.errors.push(CheckError::Duplicate {
                    span: key.span,
                    what: "key",
                    name: key.node.clone(),
                    first: first.span,
                });
                continue;
            }
            first_f = Some(key);
            match member {
                Member::Function {
                    name: f,
                    args,
                    body,
                } => {
                    if args.len() == 1 || args.len() == 4 {
                        field_def = Some((f, args, body));
                    } else {
                        self.errors.push(CheckError::BadFieldSignature {
                            span: f.span,
                            found: args.len(),
                        });
                    }
                }
                _ => {
                    self.errors.push(CheckError::BadFieldSignature {
                        span: key.span,
                        found: 0,
                    });
                }
            }
        }
        let settings = members.iter().filter(|m| match m {
            Member::Function { name, .. } => name.node != "f",
            Member::Assign { key, .. } => key.node != "f",
            Member::Error => false,
        });
        let ctx = &mut self.look.ctx;
        let mut material = material_nodes(ctx, &Material::default());
        let mut rotate = DMat4::IDENTITY.to_cols_array().map(|x| ctx.constant(x));
        let mut domain = None;
        for (key, value) in self.assignments(settings, "surface", SURFACE_KEYS) {
            match key.node.as_str() {
                "domain" => domain = self.setting(value, "a domain", Type::Box),
                "material" => {
                    if let Some(Value::Material(m)) = self.look_value(value, Type::Material) {
                        material = m;
                    }
                }
                _ => {
                    if let Some(Value::Rotation(m)) = self.look_value(value, Type::Rotation) {
                        rotate = m;
                    }
                }
            }
        }
        let field = match field_def {
            Some((_, args, body)) => self.field(args, body),
            // A field of the wrong form is reported as such, not as missing.
            None if first_f.is_some() => None,
            None => {
                self.missing_key(members, name.span, "surface", "f");
                None
            }
        };
        let domain = match domain {
            Some(Constant::Box(d)) => Some(d),
            Some(_) => None,
            None => {
                if members
                    .iter()
                    .all(|m| !matches!(m, Member::Assign { key, .. } if key.node == "domain"))
                {
                    self.missing_key(members, name.span, "surface", "domain");
                }
                None
            }
        };
        let surface = Surface {
            name: name.node.clone(),
            field: field?,
            domain: domain?,
            span,
        };
        Some((surface, (material, rotate)))
    }

    /// `f(x, y, z, w) = body` or `f(p) = body`.
    fn field(&mut self, args: &'a [Ident], body: &'a Expr) -> Option<Field> {
        let mut frame = Frame::new(Mode::Field);
        let axes = Axis::ALL.map(|axis| frame.ctx.var(axis));
        if let [p] = args {
            frame.bind(&p.node, Value::Vec4(axes));
        } else {
            for (i, arg) in args.iter().enumerate() {
                if let Some(first) = args[..i].iter().find(|a| a.node == arg.node) {
                    self.errors.push(CheckError::Duplicate {
                        span: arg.span,
                        what: "argument",
                        name: arg.node.clone(),
                        first: first.span,
                    });
                }
                frame.bind(&arg.node, Value::Float(axes[i]));
            }
        }
        let root = self.float(&mut frame, body)?;
        // The nodes the last expression built are counted here.
        if self.step(&mut frame, body.span) {
            return None;
        }
        frame.ctx.set_span(root, body.span);
        Some(Field {
            context: frame.ctx,
            root,
        })
    }
}

#[cfg(test)]
mod tests {
    use crate::check::{check_source, CheckError};

    fn errors(surface: &str) -> Vec<CheckError> {
        let text = format!(
            "{surface}\ncamera {{ from = (0, 0, 0, 5); to = (0, 0, 0, 0); }}\n\
             light directional {{ direction = (0, 0, 0, -1); }}\n"
        );
        super::super::checked(&text).1
    }

    #[test]
    fn a_field_needs_one_or_four_arguments_and_one_definition() {
        let two = errors("surface s { f(x, y) = x; domain = box(-1, 1); }");
        assert!(
            matches!(two[..], [CheckError::BadFieldSignature { found: 2, .. }]),
            "{two:?}"
        );
        assert!(matches!(
            errors("surface s { f(p) = p.x; f(p) = p.y; domain = box(-1, 1); }")[..],
            [CheckError::Duplicate { what: "key", .. }]
        ));
        assert!(matches!(
            errors("surface s { domain = box(-1, 1); }")[..],
            [CheckError::MissingKey { key: "f", .. }]
        ));
        assert!(matches!(
            errors("surface s { f(p) = p.x; }")[..],
            [CheckError::MissingKey { key: "domain", .. }]
        ));
    }

    #[test]
    fn a_rotation_and_a_material_reach_the_look() {
        let text = "surface s { f(p) = length(p) - 1; domain = box(-2, 2);\n\
                    rotate = rotation(xw, 90deg); material = phong { ka = 0.5; }; }\n\
                    camera { from = (0, 0, 0, 5); to = (0, 0, 0, 0); }\n\
                    light directional { direction = (0, 0, 0, -1); }\n";
        let scene = check_source("scene.imp4", text).scene.expect("a scene");
        let look = scene.default_look();
        assert_eq!(look.materials[0].ka, 0.5);
        let turned = look.rotations[0] * glam::DVec4::X;
        assert!(
            (turned - glam::DVec4::W).length() < 1e-12
                || (turned + glam::DVec4::W).length() < 1e-12
        );
    }
}
