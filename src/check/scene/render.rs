//! `render { ... }`: the render settings and the look's numbers in it
//! (ambient, background, orbit, opacity).
//!
//! In: the render block (or none). Out: the [`RenderSettings`] and the
//! look's nodes. What holds: every key, limit, default and word is the
//! settings table's ([`settings::RENDER`]).

use crate::ir::settings::{self, Setting};
use crate::ir::{Color, NodeId, RenderSettings, Roots, ViewMode, VolumeNodes};
use crate::syntax::ast::{Expr, ExprKind, Member};

use super::super::error::{Allowed, CheckError};
use super::Checker;

impl Default for RenderSettings {
    /// The documented defaults of an empty `render { }`: the table's.
    fn default() -> Self {
        RenderSettings {
            width: settings::WIDTH.default_integer(),
            height: settings::HEIGHT.default_integer(),
            tree_depth: settings::TREE_DEPTH.default_integer(),
            samples: settings::SAMPLES.default_integer(),
            bisection: settings::BISECTION.default_integer(),
            roots: Roots::from_word(settings::ROOTS.default_word()).expect("a mode"),
            view: ViewMode::from_word(settings::VIEW.default_word()).expect("a view"),
            retina: settings::RETINA.default_integer(),
            depth_cue: settings::DEPTH_CUE.default_word() == "on",
            silhouette: settings::SILHOUETTE.default_color(),
            boundary: settings::BOUNDARY.default_color(),
            exposure: settings::EXPOSURE.default_number(),
        }
    }
}

/// A `render` block: the settings, and its numbers that params may drive.
pub(super) struct RenderBlock {
    pub settings: RenderSettings,
    pub ambient: [NodeId; 3],
    pub background: [NodeId; 3],
    pub volume: VolumeNodes,
}

impl<'a> Checker<'a> {
    /// The block's settings over the table's defaults (`members` empty: no
    /// block).
    pub(super) fn render(&mut self, members: &'a [Member]) -> RenderBlock {
        let mut constant_color = |setting: &Setting| {
            let color = setting.default_color().expect("a colour");
            color.to_array().map(|x| self.look.ctx.constant(x))
        };
        let (ambient, background) = (
            constant_color(&settings::AMBIENT),
            constant_color(&settings::BACKGROUND),
        );
        let ctx = &mut self.look.ctx;
        let (yaw, pitch) = match settings::ORBIT.default {
            settings::Default::Orbit(yaw, pitch) => (yaw.to_radians(), pitch.to_radians()),
            _ => unreachable!("the orbit's default is an orbit"),
        };
        let mut block = RenderBlock {
            settings: RenderSettings::default(),
            ambient,
            background,
            volume: VolumeNodes {
                yaw: ctx.constant(yaw),
                pitch: ctx.constant(pitch),
                opacity: ctx.constant(settings::OPACITY.default_number()),
            },
        };
        let keys = settings::keys(settings::Block::Render);
        for (key, value) in self.assignments(members, "render", &keys) {
            let setting = settings::RENDER
                .iter()
                .find(|s| s.name == key.node)
                .expect("assignments keeps the table's keys");
            self.render_setting(setting, value, &mut block);
        }
        block
    }

    /// Sets `setting` of `block` to `value`, if it is right for it.
    fn render_setting(
        &mut self,
        setting: &'static Setting,
        value: &'a Expr,
        block: &mut RenderBlock,
    ) {
        let r = &mut block.settings;
        let name = setting.name;
        if let Some(slot) = integer_slot(r, name) {
            let (lo, hi) = setting.limits();
            if let Some(n) = self.integer(value, name, lo, hi) {
                *slot = n;
            }
            return;
        }
        let word = |checker: &mut Self| checker.word(value, name, setting.words());
        match name {
            "ambient" => block.ambient = self.color(value).unwrap_or(block.ambient),
            "background" => block.background = self.color(value).unwrap_or(block.background),
            "roots" => r.roots = word(self).and_then(Roots::from_word).unwrap_or(r.roots),
            "view" => r.view = word(self).and_then(ViewMode::from_word).unwrap_or(r.view),
            "depth_cue" => r.depth_cue = word(self).map_or(r.depth_cue, |w| w == "on"),
            "orbit" => {
                if let Some([yaw, pitch]) = self.orbit(value) {
                    (block.volume.yaw, block.volume.pitch) = (yaw, pitch);
                }
            }
            "opacity" => {
                if let Some(opacity) = self.look_number(value, name, setting.allowed()) {
                    block.volume.opacity = opacity;
                }
            }
            "exposure" => {
                r.exposure = self
                    .number(value, name, setting.allowed())
                    .unwrap_or(r.exposure)
            }
            "silhouette" => r.silhouette = self.highlight(value, name, r.silhouette),
            "boundary" => r.boundary = self.highlight(value, name, r.boundary),
            other => unreachable!("the render setting `{other}` has no use in the checker"),
        }
    }

    /// `orbit = (YAW, PITCH)`: any yaw, a pitch short of straight up or down.
    fn orbit(&mut self, expr: &'a Expr) -> Option<[NodeId; 2]> {
        let ExprKind::Tuple(items) = &expr.kind else {
            self.errors.push(CheckError::NotAPair {
                span: expr.span,
                setting: "orbit",
            });
            return None;
        };
        let [yaw, pitch] = items.as_slice() else {
            self.errors.push(CheckError::NotAPair {
                span: expr.span,
                setting: "orbit",
            });
            return None;
        };
        let yaw = self.look_number(yaw, "the orbit's yaw", Allowed::Finite);
        let pitch = self.look_number(pitch, "the orbit's pitch", settings::ORBIT_PITCH);
        Some([yaw?, pitch?])
    }

    /// A highlight colour, or `off`.
    fn highlight(
        &mut self,
        expr: &'a Expr,
        what: &'static str,
        default: Option<Color>,
    ) -> Option<Color> {
        if let ExprKind::Name(name) = &expr.kind {
            if name == "off" || !self.is_defined(name) {
                return self.word(expr, what, &["off"]).map_or(default, |_| None);
            }
        }
        self.constant_color(expr, what).or(default)
    }

    fn is_defined(&self, name: &str) -> bool {
        self.globals.contains_key(name)
    }
}

/// The field an integer render setting sets.
fn integer_slot<'r>(r: &'r mut RenderSettings, name: &str) -> Option<&'r mut u32> {
    Some(match name {
        "width" => &mut r.width,
        "height" => &mut r.height,
        "tree_depth" => &mut r.tree_depth,
        "samples" => &mut r.samples,
        "bisection" => &mut r.bisection,
        "retina" => &mut r.retina,
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use crate::check::CheckError;
    use crate::ir::settings::{Default as Given, RENDER};
    use crate::ir::LookError;
    use crate::ir::{RenderSettings, Scene};

    const SCENE: &str = "surface s { f(p) = length(p) - 1; domain = box(-2, 2); }\n\
                         camera { from = (0, 0, 0, 5); to = (0, 0, 0, 0); }\n\
                         light directional { direction = (0, 0, 0, -1); }\n";

    fn check(render: &str) -> (Option<Scene>, Vec<CheckError>) {
        super::super::checked(&format!("{SCENE}{render}"))
    }

    /// How a scene writes `default`.
    fn written(default: Given) -> String {
        match default {
            Given::Integer(n) => n.to_string(),
            Given::Number(x) => format!("{x:?}"),
            Given::Degrees(x) => format!("{x:?}deg"),
            Given::Word(word) => word.to_string(),
            Given::Color([r, g, b]) => format!("rgb({r:?}, {g:?}, {b:?})"),
            Given::Off => "off".to_string(),
            Given::Orbit(yaw, pitch) => format!("({yaw:?}deg, {pitch:?}deg)"),
            Given::Vector([x, y, z, w]) => format!("({x:?}, {y:?}, {z:?}, {w:?})"),
            Given::Required => unreachable!("every render setting has a default"),
        }
    }

    #[test]
    fn no_render_block_is_the_table_s_defaults() {
        let (scene, errors) = check("");
        assert_eq!(errors, []);
        let scene = scene.unwrap();
        assert_eq!(scene.render, RenderSettings::default());
        assert_eq!(scene.render.width, 800);
        assert_eq!(scene.default_look().volume.opacity, 0.1);
    }

    #[test]
    fn every_setting_written_at_its_default_checks_and_changes_nothing() {
        let members: Vec<String> = RENDER
            .iter()
            .map(|s| format!("{} = {};", s.name, written(s.default)))
            .collect();
        let (scene, errors) = check(&format!("render {{ {} }}", members.join(" ")));
        assert_eq!(errors, []);
        let (defaults, _) = check("");
        let (scene, defaults) = (scene.unwrap(), defaults.unwrap());
        assert_eq!(scene.render, defaults.render);
        assert_eq!(scene.default_look(), defaults.default_look());
    }

    #[test]
    fn an_integer_outside_the_table_s_limits_is_refused() {
        let (scene, errors) = check("render { retina = 513; samples = 0; }");
        assert!(scene.is_none());
        let limits: Vec<_> = errors
            .iter()
            .map(|e| match e {
                CheckError::Rule(LookError::OutOfRange { what, allowed, .. }) => {
                    (*what, allowed.to_string())
                }
                other => panic!("{other:?}"),
            })
            .collect();
        assert_eq!(
            limits,
            [
                ("retina", "in [1, 512]".to_string()),
                ("samples", "in [1, 100000]".to_string())
            ]
        );
    }
}
