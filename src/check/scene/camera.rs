//! `camera { from; to; up; over; fov | height; projection; }`.
//!
//! In: the camera block. Out: its [`CameraNodes`]. What holds: the keys,
//! defaults and limits are the settings table's ([`settings::CAMERA`]); a
//! `fov` of an orthographic camera (or a `height` of a perspective one) is
//! a warning; the camera is not degenerate at the params' defaults.

use glam::DVec4;

use crate::ir::settings::{self, Setting};
use crate::ir::LookError;
use crate::ir::{CameraNodes, ProjectionNodes, Vec4Nodes};
use crate::span::Span;
use crate::syntax::ast::Member;

use super::super::error::CheckError;
use super::Checker;

impl<'a> Checker<'a> {
    pub(super) fn camera(&mut self, members: &'a [Member], span: Span) -> Option<CameraNodes> {
        let keyword = Span::new(
            span.file,
            span.start as usize,
            span.start as usize + "camera".len(),
        );
        let keys = settings::keys(settings::Block::Camera);
        let assigned = self.assignments(members, "camera", &keys);
        let find = |key: &str| {
            assigned
                .iter()
                .find(|(k, _)| k.node == key)
                .map(|(k, v)| (*k, *v))
        };
        let point = |this: &mut Self, setting: &Setting| match (find(setting.name), setting.default)
        {
            (Some((_, value)), _) => this.vector(value, setting.name),
            (None, settings::Default::Vector(default)) => Some(Vec4Nodes {
                nodes: DVec4::from_array(default)
                    .to_array()
                    .map(|x| this.look.ctx.constant(x)),
                span: keyword,
            }),
            (None, _) => {
                this.missing_key(members, keyword, "camera", setting.name);
                None
            }
        };
        let from = point(self, &settings::FROM);
        let to = point(self, &settings::TO);
        let up = point(self, &settings::UP);
        let over = point(self, &settings::OVER);
        let projection = &settings::PROJECTION;
        let projection_word = match find(projection.name) {
            Some((_, value)) => self.word(value, projection.name, projection.words()),
            None => Some(projection.default_word()),
        };
        let number = |this: &mut Self, setting: &Setting| {
            find(setting.name).map(|(_, v)| this.look_number(v, setting.name, setting.allowed()))
        };
        let fov = number(self, &settings::FOV);
        let height = number(self, &settings::CAMERA_HEIGHT);
        let (Some(from), Some(to), Some(up), Some(over)) = (from, to, up, over) else {
            return None;
        };
        let projection = match projection_word {
            None => None,
            Some("orthographic") => {
                if let Some((key, _)) = find("fov") {
                    self.errors.push(CheckError::Ignored {
                        span: key.span,
                        key: "fov",
                        because: "orthographic",
                    });
                }
                height
                    .unwrap_or_else(|| {
                        let default = settings::CAMERA_HEIGHT.default_number();
                        Some(self.look.ctx.constant(default))
                    })
                    .map(|height| ProjectionNodes::Orthographic { height })
            }
            Some(_) => {
                if let Some((key, _)) = find("height") {
                    self.errors.push(CheckError::Ignored {
                        span: key.span,
                        key: "height",
                        because: "perspective",
                    });
                }
                fov.unwrap_or_else(|| Some(self.look.ctx.constant(settings::FOV.default_number())))
                    .map(|fov| ProjectionNodes::Perspective { fov })
            }
        };
        let camera = CameraNodes {
            from,
            to,
            up,
            over,
            projection: projection?,
        };
        // At the defaults; other param values are checked at each frame.
        let defaults: Vec<f64> = self.params.iter().map(|p| p.default).collect();
        let values = self.look.ctx.eval_all(&defaults);
        if let Some(defect) = camera.at(&values).defect() {
            self.errors
                .push(CheckError::Rule(LookError::DegenerateCamera {
                    span: camera.span_of(defect),
                    defect,
                }));
            return None;
        }
        Some(camera)
    }
}

#[cfg(test)]
mod tests {
    use glam::DVec4;

    use crate::check::CheckError;
    use crate::ir::LookError;
    use crate::ir::Projection;

    fn check(camera: &str) -> (Option<crate::ir::Scene>, Vec<CheckError>) {
        let text = format!(
            "surface s {{ f(p) = length(p) - 1; domain = box(-2, 2); }}\n{camera}\n\
             light directional {{ direction = (0, 0, 0, -1); }}\n"
        );
        super::super::checked(&text)
    }

    #[test]
    fn up_over_and_fov_default_to_the_table_s() {
        let (scene, errors) = check("camera { from = (0, 0, 0, 5); to = (0, 0, 0, 0); }");
        assert_eq!(errors, []);
        let camera = scene.unwrap().default_look().camera;
        assert_eq!((camera.up, camera.over), (DVec4::Y, DVec4::Z));
        assert_eq!(
            camera.projection,
            Projection::Perspective {
                fov: 45f64.to_radians()
            }
        );
        let (scene, _) =
            check("camera { from = (0, 0, 0, 5); to = (0, 0, 0, 0); projection = orthographic; }");
        let projection = scene.unwrap().default_look().camera.projection;
        assert_eq!(projection, Projection::Orthographic { height: 4.0 });
    }

    #[test]
    fn a_missing_eye_and_a_fov_out_of_range_are_errors() {
        let (scene, errors) = check("camera { to = (0, 0, 0, 0); fov = 180deg; }");
        assert!(scene.is_none());
        assert!(
            matches!(
                errors[..],
                [
                    CheckError::MissingKey { key: "from", .. },
                    CheckError::Rule(LookError::OutOfRange { what: "fov", .. })
                ]
            ),
            "{errors:?}"
        );
    }

    #[test]
    fn a_height_on_a_perspective_camera_is_a_warning() {
        let (scene, errors) =
            check("camera { from = (0, 0, 0, 5); to = (0, 0, 0, 0); height = 3; }");
        assert!(scene.is_some());
        assert!(matches!(
            errors[..],
            [CheckError::Ignored {
                key: "height",
                because: "perspective",
                ..
            }]
        ));
    }
}
