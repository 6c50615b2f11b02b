//! The viewer's state: the scene's own camera, the user's turn of it, and
//! the panel's values, as a plain struct that pure functions of [`Input`]
//! update. The window only draws it, so everything here is tested without
//! one.
//!
//! In: a checked [`Scene`] and the user's inputs. Out: the [`Camera`] and
//! param values to render with.
//!
//! What holds (docs/language.md section 17):
//! - Every turn is about the camera's `to`: the frame (right, up', over',
//!   back) is the scene camera's frame times a rotation, `from` is `to`
//!   plus the distance along back. The surfaces never move.
//! - A left drag (orbit) turns (right, back) by `dx` and (up, back) by
//!   `-dy`; a right or Shift drag (4D turn) turns (right, over) by `dx` and
//!   (up, over) by `-dy`, at [`DRAG_RADIANS_PER_POINT`], with dy positive
//!   downwards. Grabbing: dragging right shows more of the object's left.
//! - The wheel scales the distance to `to` (or an orthographic `height`)
//!   by [`ZOOM_PER_NOTCH`] per notch up; PageUp and PageDown move `to` and
//!   `from` along over' by [`HYPERPLANE_STEP`] of the camera's reach.
//! - The rotation stays in SO(4) (det +1) however many turns it takes.
//! - The view starts as the scene's `view` and V toggles it. In the
//!   volume view a plain left drag (cube orbit) turns the orbit camera
//!   instead: yaw by `-dx`, pitch by `dy`, so that the cube turns with the
//!   hand as in the slice view's orbit, the pitch kept within
//!   [`PITCH_LIMIT`]; the (right, back), (up, back) turn moves to a middle
//!   or Ctrl drag. The orbit is the look's plus the user's turn of it, as
//!   the camera is the scene's camera turned.
//! - The volume view's opacity is the look's (which params may drive)
//!   until the user sets one, which then replaces it: a factor or an
//!   offset would leave a look's opacity of 0 or 1 stuck. The depth cue
//!   is the scene's until the user turns it. Reset returns both, with the
//!   camera and the orbit, to the scene's.
//! - The exposure, in stops, is the scene's `render { exposure }` until the
//!   user sets one, kept within the settings table's range; Reset returns
//!   it to the scene's.
//! - A reload keeps the turn, the hyperplane shift, the zoom, the orbit's
//!   turn, the user's opacity, and every param whose name is still there
//!   (clamped into its new range); the view, the retina side, the depth
//!   cue and the exposure when the user changed them.

use std::f64::consts::{PI, TAU};

use glam::{DMat4, DVec4};

use super::turn::{self, Plane};
use crate::ir::settings::{self, Setting};
use crate::ir::{Camera, Look, Projection, RenderSettings, Scene, ViewMode};
use crate::render::{Frame, Overrides};

/// Radians of turn per point of mouse motion: half a turn across about
/// 300 points.
pub const DRAG_RADIANS_PER_POINT: f64 = 0.01;
/// The factor of the distance (or height) per wheel notch towards the object.
pub const ZOOM_PER_NOTCH: f64 = 0.9;
/// A PageUp or PageDown step, as a fraction of the distance from `from` to
/// `to` (or of an orthographic `height`).
pub const HYPERPLANE_STEP: f64 = 0.02;
/// The zoom stays within these factors of the scene's own.
const ZOOM_LIMITS: (f64, f64) = (1e-3, 1e3);
/// A cube orbit keeps the pitch within this of level (89 degrees): the
/// orbit camera's `up` is the cube's y, so it cannot look straight down.
pub const PITCH_LIMIT: f64 = 89.0 * PI / 180.0;

/// A param as the panel shows it.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamSlider {
    pub name: String,
    pub value: f64,
    pub default: f64,
    /// The declared range, or a span around the default when there is none.
    pub range: (f64, f64),
}

impl ParamSlider {
    fn new(param: &crate::ir::Param) -> ParamSlider {
        let range = param.range.unwrap_or_else(|| {
            let reach = param.default.abs().max(1.0);
            (param.default - reach, param.default + reach)
        });
        ParamSlider {
            name: param.name.clone(),
            value: param.default,
            default: param.default,
            range,
        }
    }
}

/// The kinds of mouse drag.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum DragKind {
    /// Left drag in the slice view, middle or Ctrl drag in both: turns
    /// (right, back) and (up, back).
    Orbit,
    /// Right drag or Shift with left drag: turns (right, over) and (up, over).
    Turn4,
    /// Left drag in the volume view: turns the orbit camera round the cube.
    Cube,
}

/// One thing the user did, already in the viewer's terms.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum Input {
    /// Mouse motion in points, `dy` positive downwards.
    Drag {
        kind: DragKind,
        dx: f64,
        dy: f64,
    },
    /// Wheel notches, positive away from the user (towards the object).
    Wheel {
        notches: f64,
    },
    /// PageUp (+1) and PageDown (-1) steps along over'.
    Hyperplane {
        steps: f64,
    },
    /// Back to the scene's own camera.
    Reset,
    /// A turn in one plane of the current frame.
    TurnBy {
        plane: Plane,
        angle: f64,
    },
    /// One of the six angles of [`ViewState::angles`], the others kept.
    SetAngle {
        plane: Plane,
        angle: f64,
    },
    /// Every angle to its nearest quarter turn: an axis-aligned view.
    SnapAngles,
    SetParam {
        index: usize,
        value: f64,
    },
    SetSamples(u32),
    SetTreeDepth(u32),
    /// V: the slice view to the volume view and back.
    ToggleView,
    SetView(ViewMode),
    /// The volume view's retina side.
    SetRetina(u32),
    /// The orbit's yaw and pitch in radians, the pitch clamped as a drag's.
    SetOrbit {
        yaw: f64,
        pitch: f64,
    },
    /// The volume view's opacity per voxel side, clamped into [0, 1].
    SetOpacity(f64),
    SetDepthCue(bool),
    /// The exposure in stops, clamped into the settings table's range.
    SetExposure(f64),
}

/// The whole state the window draws and the renderer reads.
#[derive(Clone, Debug, PartialEq)]
pub struct ViewState {
    /// The scene's own camera.
    home: Camera,
    /// The current frame is the home frame times this.
    rotation: DMat4,
    /// `to` minus the home camera's `to`, in world coordinates.
    shift: DVec4,
    /// The distance to `to` (or the orthographic height) over the home one.
    zoom: f64,
    pub params: Vec<ParamSlider>,
    /// The scene's own settings, which the panel's start from.
    scene_settings: RenderSettings,
    pub samples: u32,
    pub tree_depth: u32,
    pub view: ViewMode,
    /// The volume view's retina side when the picture is full.
    pub retina: u32,
    /// The look's orbit (yaw, pitch), which the params may drive.
    home_orbit: (f64, f64),
    /// What the user's cube orbit adds to it.
    orbit_turn: (f64, f64),
    /// The look's opacity, which the params may drive.
    home_opacity: f64,
    /// The user's opacity, which replaces the look's while set.
    chosen_opacity: Option<f64>,
    pub depth_cue: bool,
    /// The picture's exposure in stops (both views).
    pub exposure: f64,
}

impl ViewState {
    pub fn new(scene: &Scene) -> ViewState {
        ViewState {
            home: scene.default_look().camera,
            rotation: DMat4::IDENTITY,
            shift: DVec4::ZERO,
            zoom: 1.0,
            params: scene.params.iter().map(ParamSlider::new).collect(),
            scene_settings: scene.render,
            samples: scene.render.samples,
            tree_depth: scene.render.tree_depth,
            view: scene.render.view,
            retina: scene.render.retina,
            home_orbit: orbit_of(&scene.default_look()),
            orbit_turn: (0.0, 0.0),
            home_opacity: scene.default_look().volume.opacity,
            chosen_opacity: None,
            depth_cue: scene.render.depth_cue,
            exposure: scene.render.exposure,
        }
    }

    /// The state for a reloaded `scene`: the same turn, shift and zoom, the
    /// orbit's turn and the user's opacity, the values of params still
    /// named the same, and the panel's samples, tree depth, view, retina
    /// side and depth cue if the user changed them.
    pub fn reloaded(&self, scene: &Scene) -> ViewState {
        let mut next = ViewState::new(scene);
        next.rotation = self.rotation;
        next.shift = self.shift;
        next.zoom = self.zoom;
        next.orbit_turn = self.orbit_turn;
        next.chosen_opacity = self.chosen_opacity;
        for slider in &mut next.params {
            if let Some(old) = self.params.iter().find(|p| p.name == slider.name) {
                slider.value = old.value.clamp(slider.range.0, slider.range.1);
            }
        }
        let chosen = self.chosen_settings();
        let settings = chosen.settings(&next.scene_settings);
        next.samples = settings.samples;
        next.tree_depth = settings.tree_depth;
        next.view = settings.view;
        next.retina = settings.retina;
        next.depth_cue = settings.depth_cue;
        next.exposure = settings.exposure;
        next
    }

    /// The panel's settings that differ from the scene's.
    fn chosen_settings(&self) -> Overrides {
        fn chosen<T: PartialEq>(value: T, own: T) -> Option<T> {
            (value != own).then_some(value)
        }
        let scene = &self.scene_settings;
        Overrides {
            samples: chosen(self.samples, scene.samples),
            tree_depth: chosen(self.tree_depth, scene.tree_depth),
            view: chosen(self.view, scene.view),
            retina: chosen(self.retina, scene.retina),
            depth_cue: chosen(self.depth_cue, scene.depth_cue),
            exposure: chosen(self.exposure, scene.exposure),
            ..Overrides::default()
        }
    }

    /// Takes the scene's camera, orbit and opacity at new param values
    /// (params may drive them); the turn, shift, zoom and orbit turn stay,
    /// relative to them, and the user's opacity, if any, stays.
    pub fn set_home(&mut self, look: &Look) {
        self.home = look.camera;
        self.home_orbit = orbit_of(look);
        self.home_opacity = look.volume.opacity;
    }

    /// The volume view's orbit (yaw, pitch) in radians: the yaw in (-pi,
    /// pi], the pitch within [`PITCH_LIMIT`] (or the look's own pitch, if
    /// that is steeper), strictly inside (-pi/2, pi/2) as the checker
    /// wants it. An unturned orbit is the look's, exactly.
    pub fn orbit(&self) -> (f64, f64) {
        let (yaw, pitch) = self.home_orbit;
        (
            wrap_angle(yaw + self.orbit_turn.0),
            clamp_pitch(pitch + self.orbit_turn.1, pitch),
        )
    }

    /// The volume view's opacity per voxel side: the user's, else the
    /// look's, exactly.
    pub fn opacity(&self) -> f64 {
        self.chosen_opacity.unwrap_or(self.home_opacity)
    }

    /// The current frame as a matrix, columns (right, up', over', back).
    pub fn frame_matrix(&self) -> DMat4 {
        Frame::new(&self.home).matrix() * self.rotation
    }

    pub fn frame(&self) -> Frame {
        let m = self.frame_matrix();
        Frame {
            right: m.x_axis,
            up: m.y_axis,
            over: m.z_axis,
            back: m.w_axis,
        }
    }

    /// The camera to render with. Its `up` and `over` are the frame's own
    /// up' and over', so [`Frame::new`] gives back this frame.
    pub fn camera(&self) -> Camera {
        let frame = self.frame();
        let to = self.home.to + self.shift;
        let home_distance = (self.home.from - self.home.to).length();
        let (distance, projection) = match self.home.projection {
            Projection::Perspective { fov } => {
                (home_distance * self.zoom, Projection::Perspective { fov })
            }
            Projection::Orthographic { height } => (
                home_distance,
                Projection::Orthographic {
                    height: height * self.zoom,
                },
            ),
        };
        Camera {
            from: to + distance * frame.back,
            to,
            up: frame.up,
            over: frame.over,
            projection,
        }
    }

    /// The six plane angles of the turn from the scene's camera, in the
    /// home frame's planes, in radians in (-pi, pi] ([`turn::angles`]).
    pub fn angles(&self) -> [f64; 6] {
        turn::angles(self.rotation)
    }

    /// How far the hyperplane has moved along the current over'.
    pub fn hyperplane_offset(&self) -> f64 {
        self.shift.dot(self.frame().over)
    }

    pub fn param_values(&self) -> Vec<f64> {
        self.params.iter().map(|p| p.value).collect()
    }

    /// Samples and tree depth when the panel changed them from the scene's.
    pub fn setting_overrides(&self) -> (Option<u32>, Option<u32>) {
        let chosen = self.chosen_settings();
        (chosen.samples, chosen.tree_depth)
    }

    /// The exposure when the panel changed it from the scene's.
    pub fn exposure_override(&self) -> Option<f64> {
        self.chosen_settings().exposure
    }

    pub fn apply(&mut self, input: Input) {
        match input {
            Input::Drag {
                kind: DragKind::Cube,
                dx,
                dy,
            } => {
                let (yaw, pitch) = self.orbit();
                self.set_orbit(
                    yaw - dx * DRAG_RADIANS_PER_POINT,
                    pitch + dy * DRAG_RADIANS_PER_POINT,
                );
            }
            Input::Drag { kind, dx, dy } => {
                let (horizontal, vertical) = match kind {
                    DragKind::Turn4 => (Plane::RightOver, Plane::UpOver),
                    _ => (Plane::RightBack, Plane::UpBack),
                };
                self.turn(horizontal, dx * DRAG_RADIANS_PER_POINT);
                self.turn(vertical, -dy * DRAG_RADIANS_PER_POINT);
            }
            Input::Wheel { notches } => {
                let zoom = self.zoom * ZOOM_PER_NOTCH.powf(notches);
                if zoom.is_finite() {
                    self.zoom = zoom.clamp(ZOOM_LIMITS.0, ZOOM_LIMITS.1);
                }
            }
            Input::Hyperplane { steps } => {
                let camera = self.camera();
                let reach = match camera.projection {
                    Projection::Perspective { .. } => (camera.from - camera.to).length(),
                    Projection::Orthographic { height } => height,
                };
                self.shift += steps * HYPERPLANE_STEP * reach * self.frame().over;
            }
            Input::Reset => {
                self.rotation = DMat4::IDENTITY;
                self.shift = DVec4::ZERO;
                self.zoom = 1.0;
                self.orbit_turn = (0.0, 0.0);
                self.chosen_opacity = None;
                self.depth_cue = self.scene_settings.depth_cue;
                self.exposure = self.scene_settings.exposure;
            }
            Input::TurnBy { plane, angle } => self.turn(plane, angle),
            Input::SetAngle { plane, angle } => {
                let mut angles = self.angles();
                angles[Plane::ALL.iter().position(|&p| p == plane).unwrap_or(0)] = angle;
                self.rotation = turn::orthonormalize(turn::compose(angles));
            }
            Input::SnapAngles => {
                self.rotation =
                    turn::orthonormalize(turn::compose(self.angles().map(turn::snap_quarter)));
            }
            Input::SetParam { index, value } => {
                if let Some(slider) = self.params.get_mut(index) {
                    if value.is_finite() {
                        slider.value = value.clamp(slider.range.0, slider.range.1);
                    }
                }
            }
            Input::SetSamples(samples) => self.samples = within(&settings::SAMPLES, samples),
            Input::SetTreeDepth(depth) => self.tree_depth = within(&settings::TREE_DEPTH, depth),
            Input::ToggleView => {
                self.view = match self.view {
                    ViewMode::Slice => ViewMode::Volume,
                    ViewMode::Volume => ViewMode::Slice,
                }
            }
            Input::SetView(view) => self.view = view,
            Input::SetRetina(side) => self.retina = within(&settings::RETINA, side),
            Input::SetOrbit { yaw, pitch } => self.set_orbit(yaw, pitch),
            Input::SetOpacity(opacity) => {
                if !opacity.is_nan() {
                    self.chosen_opacity = Some(opacity.clamp(0.0, 1.0));
                }
            }
            Input::SetDepthCue(on) => self.depth_cue = on,
            Input::SetExposure(stops) => {
                let (lo, hi) = settings::EXPOSURE.allowed().ends().expect("a closed range");
                if !stops.is_nan() {
                    self.exposure = stops.clamp(lo, hi);
                }
            }
        }
    }

    /// Turns the orbit to (yaw, pitch), the pitch clamped as [`ViewState::orbit`]
    /// says; non-finite angles change nothing.
    fn set_orbit(&mut self, yaw: f64, pitch: f64) {
        if yaw.is_finite() && pitch.is_finite() {
            let home = self.home_orbit;
            self.orbit_turn = (yaw - home.0, clamp_pitch(pitch, home.1) - home.1);
        }
    }

    /// Turns the current frame by `angle` in one of its own planes.
    fn turn(&mut self, plane: Plane, angle: f64) {
        if angle.is_finite() && angle != 0.0 {
            self.rotation = turn::orthonormalize(self.rotation * turn::givens(plane, angle));
        }
    }
}

fn orbit_of(look: &Look) -> (f64, f64) {
    (look.volume.yaw, look.volume.pitch)
}

/// `angle` in (-pi, pi], unchanged when it is already.
fn wrap_angle(angle: f64) -> f64 {
    if angle > -PI && angle <= PI {
        return angle;
    }
    let wrapped = (angle + PI).rem_euclid(TAU) - PI;
    if wrapped == -PI {
        PI
    } else {
        wrapped
    }
}

/// `pitch` within [`PITCH_LIMIT`], or within the look's own pitch `home`
/// where that is steeper (the checker allows up to 90 degrees, open).
fn clamp_pitch(pitch: f64, home: f64) -> f64 {
    pitch.clamp(home.min(-PITCH_LIMIT), home.max(PITCH_LIMIT))
}

/// `value` clamped into an integer setting's limits.
fn within(setting: &Setting, value: u32) -> u32 {
    let (lo, hi) = setting.limits();
    value.clamp(lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::check::check_source;

    fn scene(source: &str) -> Scene {
        let checked = check_source("test.imp4", source);
        checked.scene.expect("the test scene checks")
    }

    const BALL: &str = "param r = 0.5 in [0.1, 0.9]; param k = 2;
        surface s { f(x, y, z, w) = x^2 + y^2 + z^2 + w^2 - r^2 + 0 * k; domain = box(-1, 1); }
        camera { from = (0, 0, 0, 5); to = (0, 0, 0, 0); up = (0, 1, 0, 0); over = (0, 0, 1, 0); }
        render { samples = 40; tree_depth = 3; }";

    fn state() -> ViewState {
        ViewState::new(&scene(BALL))
    }

    fn assert_close(a: DVec4, b: DVec4) {
        assert!((a - b).length() < 1e-12, "{a} != {b}");
    }

    #[test]
    fn the_untouched_camera_gives_the_scene_s_frame() {
        let s = scene(BALL);
        let view = ViewState::new(&s);
        assert_eq!(view.frame(), Frame::new(&s.default_look().camera));
        let camera = view.camera();
        assert_close(camera.from, s.default_look().camera.from);
        assert_eq!(Frame::new(&camera), Frame::new(&s.default_look().camera));
    }

    #[test]
    fn orbit_drag_right_turns_right_towards_back_about_to() {
        let mut view = state();
        let before = view.frame();
        view.apply(Input::Drag {
            kind: DragKind::Orbit,
            dx: 10.0,
            dy: 0.0,
        });
        let after = view.frame();
        let angle = 10.0 * DRAG_RADIANS_PER_POINT;
        assert_close(
            after.right,
            angle.cos() * before.right + angle.sin() * before.back,
        );
        assert_close(
            after.back,
            -angle.sin() * before.right + angle.cos() * before.back,
        );
        assert_close(after.up, before.up);
        assert_close(after.over, before.over);
        let camera = view.camera();
        assert_close(camera.to, DVec4::ZERO);
        assert!(((camera.from - camera.to).length() - 5.0).abs() < 1e-12);
        assert!(camera.from.dot(before.right) < 0.0, "the eye moves left");
    }

    #[test]
    fn orbit_drag_down_turns_up_away_from_back() {
        let mut view = state();
        let before = view.frame();
        view.apply(Input::Drag {
            kind: DragKind::Orbit,
            dx: 0.0,
            dy: 10.0,
        });
        let after = view.frame();
        let angle = -10.0 * DRAG_RADIANS_PER_POINT;
        assert_close(
            after.up,
            angle.cos() * before.up + angle.sin() * before.back,
        );
        assert_close(
            after.back,
            -angle.sin() * before.up + angle.cos() * before.back,
        );
        assert_close(after.right, before.right);
        assert!(view.camera().from.dot(before.up) > 0.0, "the eye moves up");
    }

    #[test]
    fn four_d_drags_turn_the_planes_with_over() {
        let mut view = state();
        let before = view.frame();
        view.apply(Input::Drag {
            kind: DragKind::Turn4,
            dx: 20.0,
            dy: 0.0,
        });
        let a = 20.0 * DRAG_RADIANS_PER_POINT;
        let mid = view.frame();
        assert_close(mid.right, a.cos() * before.right + a.sin() * before.over);
        assert_close(mid.over, -a.sin() * before.right + a.cos() * before.over);
        assert_close(mid.back, before.back);
        assert_close(view.camera().from, before.back * 5.0);
        view.apply(Input::Drag {
            kind: DragKind::Turn4,
            dx: 0.0,
            dy: -20.0,
        });
        let after = view.frame();
        assert_close(after.up, a.cos() * mid.up + a.sin() * mid.over);
        assert_close(after.over, -a.sin() * mid.up + a.cos() * mid.over);
        assert!((view.frame_matrix().determinant() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn long_drags_stay_in_so4() {
        let mut view = state();
        for i in 0..20_000 {
            let kind = if i % 3 == 0 {
                DragKind::Turn4
            } else {
                DragKind::Orbit
            };
            view.apply(Input::Drag {
                kind,
                dx: 1.7,
                dy: -0.9,
            });
        }
        let m = view.frame_matrix();
        assert!((m.transpose() * m - DMat4::IDENTITY).abs_diff_eq(DMat4::ZERO, 1e-13));
        assert!((m.determinant() - 1.0).abs() < 1e-13);
        let rebuilt = Frame::new(&view.camera()).matrix();
        assert!((rebuilt - m).abs_diff_eq(DMat4::ZERO, 1e-12));
    }

    #[test]
    fn wheel_dollies_and_orthographic_wheel_scales_height() {
        let mut view = state();
        view.apply(Input::Wheel { notches: 2.0 });
        let camera = view.camera();
        assert!(((camera.from - camera.to).length() - 5.0 * 0.81).abs() < 1e-12);
        let mut ortho = ViewState::new(&scene(&BALL.replace(
            "over = (0, 0, 1, 0);",
            "over = (0, 0, 1, 0); projection = orthographic; height = 3;",
        )));
        ortho.apply(Input::Wheel { notches: -1.0 });
        let camera = ortho.camera();
        let Projection::Orthographic { height } = camera.projection else {
            panic!("the projection stays orthographic");
        };
        assert!((height - 3.0 / 0.9).abs() < 1e-12);
        assert!(((camera.from - camera.to).length() - 5.0).abs() < 1e-12);
        ortho.apply(Input::Wheel { notches: 1e9 });
        assert!(ortho.zoom >= ZOOM_LIMITS.0);
    }

    #[test]
    fn page_keys_move_the_hyperplane_along_over() {
        let mut view = state();
        view.apply(Input::Hyperplane { steps: 1.0 });
        let camera = view.camera();
        let step = HYPERPLANE_STEP * 5.0;
        assert_close(camera.to, step * DVec4::Z);
        assert_close(camera.from, step * DVec4::Z + 5.0 * DVec4::W);
        assert!((view.hyperplane_offset() - step).abs() < 1e-12);
        view.apply(Input::Hyperplane { steps: -2.0 });
        assert!((view.hyperplane_offset() + step).abs() < 1e-12);
    }

    #[test]
    fn reset_returns_to_the_scene_s_camera() {
        let mut view = state();
        let home = view.clone();
        view.apply(Input::Drag {
            kind: DragKind::Turn4,
            dx: 33.0,
            dy: 12.0,
        });
        view.apply(Input::Wheel { notches: 3.0 });
        view.apply(Input::Hyperplane { steps: 4.0 });
        view.apply(Input::Reset);
        assert_eq!(view, home);
    }

    #[test]
    fn quarter_turn_buttons_and_snapping_give_axis_aligned_views() {
        let mut view = state();
        view.apply(Input::TurnBy {
            plane: Plane::RightOver,
            angle: std::f64::consts::FRAC_PI_2,
        });
        // right = e_x turns into over = e_z: the picture now shows z to the right.
        assert_close(view.frame().right, DVec4::Z);
        assert_close(view.frame().over, -DVec4::X);
        view.apply(Input::Drag {
            kind: DragKind::Orbit,
            dx: 7.0,
            dy: -4.0,
        });
        view.apply(Input::SnapAngles);
        assert_close(view.frame().right, DVec4::Z);
        assert_close(view.frame().back, DVec4::W);
        let angles = view.angles();
        assert!((angles[1] - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        view.apply(Input::SetAngle {
            plane: Plane::RightOver,
            angle: 0.0,
        });
        assert_close(view.frame().right, DVec4::X);
    }

    #[test]
    fn params_clamp_into_their_range_and_unranged_ones_get_a_span() {
        let mut view = state();
        assert_eq!(view.params[0].range, (0.1, 0.9));
        assert_eq!(view.params[1].range, (0.0, 4.0));
        view.apply(Input::SetParam {
            index: 0,
            value: 7.0,
        });
        assert_eq!(view.param_values(), vec![0.9, 2.0]);
        view.apply(Input::SetParam {
            index: 9,
            value: 1.0,
        });
        view.apply(Input::SetParam {
            index: 1,
            value: f64::NAN,
        });
        assert_eq!(view.param_values(), vec![0.9, 2.0]);
    }

    #[test]
    fn a_reload_keeps_the_turn_and_the_params_still_named() {
        let mut view = state();
        view.apply(Input::Drag {
            kind: DragKind::Turn4,
            dx: 25.0,
            dy: 5.0,
        });
        view.apply(Input::SetParam {
            index: 0,
            value: 0.8,
        });
        view.apply(Input::SetParam {
            index: 1,
            value: 3.0,
        });
        view.apply(Input::SetSamples(77));
        let edited = BALL
            .replace("param k = 2;", "param j = 2;")
            .replace("0 * k", "0 * j")
            .replace("[0.1, 0.9]", "[0.1, 0.7]")
            .replace("tree_depth = 3", "tree_depth = 4");
        let reloaded = view.reloaded(&scene(&edited));
        assert_eq!(reloaded.frame(), view.frame());
        assert_eq!(reloaded.camera(), view.camera());
        assert_eq!(reloaded.params[0].value, 0.7, "clamped into the new range");
        assert_eq!(reloaded.params[1].name, "j");
        assert_eq!(
            reloaded.params[1].value, 2.0,
            "a new param starts at its default"
        );
        assert_eq!(reloaded.samples, 77, "the user's samples survive");
        assert_eq!(
            reloaded.tree_depth, 4,
            "the scene's new tree depth is taken"
        );
        assert_eq!(reloaded.setting_overrides(), (Some(77), None));
    }

    fn cube_drag(view: &mut ViewState, dx: f64, dy: f64) {
        view.apply(Input::Drag {
            kind: DragKind::Cube,
            dx,
            dy,
        });
    }

    const VOLUME: &str = "render { samples = 40; tree_depth = 3; view = volume; retina = 24; \
        orbit = (30deg, 20deg); }";

    #[test]
    fn v_toggles_the_view_which_starts_as_the_scene_s() {
        let mut view = state();
        assert_eq!(view.view, ViewMode::Slice);
        view.apply(Input::ToggleView);
        assert_eq!(view.view, ViewMode::Volume);
        view.apply(Input::ToggleView);
        assert_eq!(view.view, ViewMode::Slice);
        let volume = ViewState::new(&scene(
            &BALL.replace("render { samples = 40; tree_depth = 3; }", VOLUME),
        ));
        assert_eq!((volume.view, volume.retina), (ViewMode::Volume, 24));
        assert_eq!(volume.orbit(), (30f64.to_radians(), 20f64.to_radians()));
    }

    #[test]
    fn a_cube_drag_turns_the_orbit_with_the_hand_and_not_the_4d_camera() {
        let mut view = state();
        let (yaw, pitch) = view.orbit();
        let camera = view.camera();
        cube_drag(&mut view, 10.0, 0.0);
        let step = 10.0 * DRAG_RADIANS_PER_POINT;
        // Dragging right brings the eye round to the left: the yaw falls.
        assert!((view.orbit().0 - (yaw - step)).abs() < 1e-12);
        assert_eq!(view.orbit().1, pitch);
        // Dragging down raises the eye, so the cube's top turns towards it.
        cube_drag(&mut view, 0.0, 10.0);
        assert!((view.orbit().1 - (pitch + step)).abs() < 1e-12);
        assert_eq!(view.camera(), camera, "the 4D camera stays");
        view.apply(Input::Reset);
        assert_eq!(view.orbit(), (yaw, pitch));
    }

    #[test]
    fn the_pitch_stays_inside_a_quarter_turn_and_the_yaw_wraps() {
        let mut view = state();
        cube_drag(&mut view, 0.0, 1e4);
        assert_eq!(view.orbit().1, PITCH_LIMIT);
        cube_drag(&mut view, 0.0, -1.0);
        assert!(view.orbit().1 < PITCH_LIMIT, "no wind-up past the limit");
        cube_drag(&mut view, 0.0, -1e5);
        assert_eq!(view.orbit().1, -PITCH_LIMIT);
        cube_drag(&mut view, 1e4, 0.0);
        let yaw = view.orbit().0;
        assert!(yaw > -PI && yaw <= PI, "{yaw}");
        view.apply(Input::SetOrbit {
            yaw: 3.0 * PI,
            pitch: 2.0,
        });
        assert_eq!(view.orbit().1, PITCH_LIMIT);
        assert!((view.orbit().0 - PI).abs() < 1e-12);
        view.apply(Input::SetOrbit {
            yaw: f64::NAN,
            pitch: 0.0,
        });
        assert_eq!(view.orbit().1, PITCH_LIMIT, "NaN changes nothing");
        // A scene's own steeper pitch is kept, and only dragged back.
        let mut steep = ViewState::new(&scene(&BALL.replace(
            "render { samples = 40; tree_depth = 3; }",
            "render { orbit = (0, 89.5deg); }",
        )));
        assert_eq!(steep.orbit().1, 89.5f64.to_radians());
        cube_drag(&mut steep, 0.0, 50.0);
        assert_eq!(steep.orbit().1, 89.5f64.to_radians());
    }

    #[test]
    fn middle_and_ctrl_drags_keep_the_right_back_turn_in_the_volume_view() {
        let mut slice = state();
        let mut volume = state();
        volume.apply(Input::ToggleView);
        for view in [&mut slice, &mut volume] {
            view.apply(Input::Drag {
                kind: DragKind::Orbit,
                dx: 12.0,
                dy: -3.0,
            });
        }
        assert_eq!(volume.camera(), slice.camera());
        assert_eq!(volume.orbit(), slice.orbit());
    }

    #[test]
    fn the_orbit_follows_the_look_and_a_reload_keeps_the_user_s_view() {
        let source = BALL.replace(
            "render { samples = 40; tree_depth = 3; }",
            "render { orbit = (r, 0); retina = 24; }",
        );
        let s = scene(&source);
        let mut view = ViewState::new(&s);
        assert_eq!(view.orbit(), (0.5, 0.0));
        cube_drag(&mut view, -10.0, 0.0);
        view.set_home(&s.look(&[0.8, 2.0]).unwrap());
        assert!(
            (view.orbit().0 - 0.9).abs() < 1e-12,
            "the turn stays relative"
        );
        view.apply(Input::ToggleView);
        view.apply(Input::SetRetina(40));
        let reloaded = view.reloaded(&scene(&source.replace("retina = 24", "retina = 20")));
        assert_eq!(reloaded.view, ViewMode::Volume);
        assert_eq!(reloaded.retina, 40);
        assert!((reloaded.orbit().0 - 0.6).abs() < 1e-12);
        let untouched = ViewState::new(&s).reloaded(&scene(&source.replace("24", "20")));
        assert_eq!((untouched.view, untouched.retina), (ViewMode::Slice, 20));
    }

    #[test]
    fn the_opacity_follows_the_look_until_the_user_sets_one_and_reset_gives_it_back() {
        let source = BALL.replace(
            "render { samples = 40; tree_depth = 3; }",
            "render { opacity = r / 2; }",
        );
        let s = scene(&source);
        let mut view = ViewState::new(&s);
        assert_eq!(view.opacity(), 0.25);
        view.set_home(&s.look(&[0.8, 2.0]).unwrap());
        assert_eq!(view.opacity(), 0.4, "a param drives it");
        view.apply(Input::SetOpacity(0.003));
        assert_eq!(view.opacity(), 0.003);
        view.set_home(&s.look(&[0.3, 2.0]).unwrap());
        assert_eq!(view.opacity(), 0.003, "the user's replaces the look's");
        view.apply(Input::SetOpacity(1.5));
        assert_eq!(view.opacity(), 1.0);
        view.apply(Input::SetOpacity(-1.0));
        assert_eq!(view.opacity(), 0.0);
        view.apply(Input::SetOpacity(f64::NAN));
        assert_eq!(view.opacity(), 0.0, "NaN changes nothing");
        let camera = view.camera();
        let orbit = view.orbit();
        view.apply(Input::SetOpacity(0.5));
        assert_eq!((view.camera(), view.orbit()), (camera, orbit));
        view.apply(Input::Reset);
        assert_eq!(view.opacity(), 0.15, "the look's at the current params");
    }

    #[test]
    fn the_depth_cue_starts_as_the_scene_s_and_reset_gives_it_back() {
        let mut view = state();
        assert!(!view.depth_cue);
        view.apply(Input::SetDepthCue(true));
        assert!(view.depth_cue);
        view.apply(Input::Reset);
        assert!(!view.depth_cue);
        let mut cued = ViewState::new(&scene(&BALL.replace(
            "render { samples = 40; tree_depth = 3; }",
            "render { depth_cue = on; }",
        )));
        assert!(cued.depth_cue);
        cued.apply(Input::SetDepthCue(false));
        cued.apply(Input::Reset);
        assert!(cued.depth_cue);
    }

    #[test]
    fn a_reload_keeps_the_user_s_opacity_and_depth_cue() {
        let source = BALL.replace(
            "render { samples = 40; tree_depth = 3; }",
            "render { opacity = 0.2; }",
        );
        let edited = source.replace("opacity = 0.2;", "opacity = 0.3; depth_cue = on;");
        let untouched = ViewState::new(&scene(&source)).reloaded(&scene(&edited));
        assert_eq!((untouched.opacity(), untouched.depth_cue), (0.3, true));
        let mut view = ViewState::new(&scene(&source));
        view.apply(Input::SetOpacity(0.01));
        view.apply(Input::SetDepthCue(true));
        let reloaded = view.reloaded(&scene(&edited.replace("depth_cue = on;", "")));
        assert_eq!((reloaded.opacity(), reloaded.depth_cue), (0.01, true));
        let mut reset = reloaded;
        reset.apply(Input::Reset);
        assert_eq!((reset.opacity(), reset.depth_cue), (0.3, false));
    }

    #[test]
    fn the_exposure_is_the_scene_s_until_set_within_the_table_s_range() {
        let source = BALL.replace(
            "render { samples = 40; tree_depth = 3; }",
            "render { exposure = 1; }",
        );
        let mut view = ViewState::new(&scene(&source));
        assert_eq!(view.exposure, 1.0);
        assert_eq!(view.exposure_override(), None);
        let untouched = view.reloaded(&scene(&source.replace("exposure = 1;", "exposure = -2;")));
        assert_eq!(
            untouched.exposure, -2.0,
            "an untouched exposure follows the scene"
        );
        view.apply(Input::SetExposure(40.0));
        assert_eq!(view.exposure, 16.0, "clamped into render's exposure range");
        view.apply(Input::SetExposure(f64::NAN));
        assert_eq!(view.exposure, 16.0, "NaN changes nothing");
        view.apply(Input::SetExposure(-0.5));
        assert_eq!(view.exposure_override(), Some(-0.5));
        let reloaded = view.reloaded(&scene(&source.replace("exposure = 1;", "")));
        assert_eq!(
            reloaded.exposure, -0.5,
            "a reload keeps the user's exposure"
        );
        let mut reset = reloaded;
        reset.apply(Input::Reset);
        assert_eq!(reset.exposure, 0.0, "reset gives the scene's back");
    }
}
