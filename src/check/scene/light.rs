//! `light point { position; color; }` and `light directional { direction; color; }`.
//!
//! In: a light item. Out: its [`LightNodes`]. What holds: a directional
//! light's direction is not zero, at every frame when params drive it.

use glam::DVec3;

use crate::ir::LookError;
use crate::ir::{LightNodes, Rule, RuleKind, Vec4Nodes};
use crate::syntax::ast::{Ident, Member};

use super::super::error::{Allowed, CheckError};
use super::super::{suggest, Checker};

const POINT_LIGHT_KEYS: &[&str] = &["position", "color"];
const DIRECTIONAL_LIGHT_KEYS: &[&str] = &["direction", "color"];
const LIGHT_KINDS: &[&str] = &["point", "directional"];

impl<'a> Checker<'a> {
    pub(super) fn light(&mut self, kind: &'a Ident, members: &'a [Member]) -> Option<LightNodes> {
        let (keys, position_key) = match kind.node.as_str() {
            "point" => (POINT_LIGHT_KEYS, "position"),
            "directional" => (DIRECTIONAL_LIGHT_KEYS, "direction"),
            other => {
                self.errors.push(CheckError::UnknownLightKind {
                    span: kind.span,
                    kind: other.to_string(),
                    suggestion: suggest(other, LIGHT_KINDS.iter().copied()),
                });
                return None;
            }
        };
        let assigned = self.assignments(members, "light", keys);
        let mut vector = None;
        let mut color = Some(DVec3::ONE.to_array().map(|x| self.look.ctx.constant(x)));
        let mut present = false;
        for (key, value) in assigned {
            if key.node == "color" {
                color = self.color(value);
            } else {
                present = true;
                vector = self.vector(value, position_key);
                if position_key == "direction" {
                    vector = vector.filter(|v| self.nonzero(v, "a light's direction"));
                }
            }
        }
        if !present {
            self.missing_key(members, kind.span, "light", position_key);
        }
        let (vector, color) = (vector?, color?);
        Some(match position_key {
            "position" => LightNodes::Point {
                position: vector,
                color,
            },
            _ => LightNodes::Directional {
                direction: vector,
                color,
            },
        })
    }

    /// Whether `v` is not zero: a constant is checked now, a param-driven
    /// vector gets a rule on its squared length.
    fn nonzero(&mut self, v: &Vec4Nodes, what: &'static str) -> bool {
        let ctx = &mut self.look.ctx;
        let squares = v.nodes.map(|x| ctx.mul(x, x));
        let length_squared = squares
            .into_iter()
            .reduce(|a, b| ctx.add(a, b))
            .expect("four");
        let allowed = Allowed::Above(0.0);
        match ctx.const_value(length_squared) {
            Some(0.0) => {
                self.errors.push(CheckError::Rule(LookError::OutOfRange {
                    span: v.span,
                    what,
                    value: 0.0,
                    allowed,
                }));
                false
            }
            Some(_) => true,
            None => {
                self.look.rules.push(Rule {
                    node: length_squared,
                    span: v.span,
                    what,
                    kind: RuleKind::Range(allowed),
                });
                true
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::check::{check_source, CheckError};
    use crate::ir::LookError;

    fn errors(light: &str) -> Vec<CheckError> {
        let text = format!(
            "surface s {{ f(p) = length(p) - 1; domain = box(-2, 2); }}\n\
             camera {{ from = (0, 0, 0, 5); to = (0, 0, 0, 0); }}\n{light}\n"
        );
        super::super::checked(&text).1
    }

    #[test]
    fn a_zero_direction_and_an_unknown_kind_are_errors() {
        assert!(matches!(
            errors("light directional { direction = (0, 0, 0, 0); }")[..],
            [CheckError::Rule(LookError::OutOfRange {
                what: "a light's direction",
                ..
            })]
        ));
        assert!(matches!(
            &errors("light pointt { position = (0, 0, 0, 1); }")[..],
            [CheckError::UnknownLightKind { suggestion: Some(s), .. }] if s == "point"
        ));
        assert!(matches!(
            errors("light point { color = rgb(1, 1, 1); }")[..],
            [CheckError::MissingKey {
                key: "position",
                ..
            }]
        ));
    }

    #[test]
    fn a_param_driven_direction_gets_a_rule_for_every_frame() {
        let text = "param a = 1 in [0, 1];\n\
                    surface s { f(p) = length(p) - 1; domain = box(-2, 2); }\n\
                    camera { from = (0, 0, 0, 5); to = (0, 0, 0, 0); }\n\
                    light directional { direction = (a, 0, 0, 0); }\n";
        let scene = check_source("scene.imp4", text)
            .scene
            .expect("checks at a = 1");
        assert!(scene.look(&[1.0]).is_ok());
        assert!(scene.look(&[0.0]).is_err(), "a zero direction at a = 0");
    }
}
