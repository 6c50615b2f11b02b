//! The 4D axes gizmo: where e_x, e_y, e_z and e_w point on the picture,
//! and how much of each lies along the direction the picture does not
//! show: over' in the slice view (the slice cuts it away), back in the
//! volume view (each voxel looks along it).
//!
//! In: the camera [`Frame`], and in the volume view the orbit's yaw and
//! pitch. Out: one [`AxisMark`] per world axis, in the picture's screen
//! coordinates (x to the right, y down), and the egui shapes that draw
//! them.
//!
//! What holds: in the slice view an axis's screen vector is its
//! components along right and up' (y flipped), so an axis lying in the
//! picture plane has length 1 and one along back or over' has length 0.
//! In the volume view it is the axis's part in the cube's space (right,
//! up', over' as x, y, z) seen from the orbit camera (docs/language.md
//! section 2), without perspective.

use egui::{Align2, Color32, FontId, Painter, Pos2, Stroke, Vec2};
use glam::DVec3;

use crate::render::Frame;

/// One world axis as the gizmo draws it.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct AxisMark {
    /// 0 to 3 for x, y, z, w.
    pub axis: usize,
    /// Right and down on the screen, at most 1 long.
    pub screen: [f64; 2],
    /// The component along the direction the picture does not show, in
    /// [-1, 1].
    pub hidden: f64,
    /// The component towards the eye, in [-1, 1].
    pub toward: f64,
}

/// The four world axes seen through `frame` in the slice view.
pub fn axis_marks(frame: &Frame) -> [AxisMark; 4] {
    std::array::from_fn(|axis| {
        // e_a . v is v's component a.
        AxisMark {
            axis,
            screen: [frame.right[axis], -frame.up[axis]],
            hidden: frame.over[axis],
            toward: frame.back[axis],
        }
    })
}

/// The four world axes in the volume view: seen through `frame` into the
/// cube, and the cube from the orbit at `yaw`, `pitch` (radians).
pub fn volume_axis_marks(frame: &Frame, yaw: f64, pitch: f64) -> [AxisMark; 4] {
    let toward_eye = DVec3::new(
        pitch.cos() * yaw.sin(),
        pitch.sin(),
        pitch.cos() * yaw.cos(),
    );
    // The orbit camera's own right and up, as crate::render::volume builds them.
    let right = (-toward_eye).cross(DVec3::Y).normalize();
    let up = right.cross(-toward_eye);
    std::array::from_fn(|axis| {
        let cube = DVec3::new(frame.right[axis], frame.up[axis], frame.over[axis]);
        AxisMark {
            axis,
            screen: [cube.dot(right), -cube.dot(up)],
            hidden: frame.back[axis],
            toward: cube.dot(toward_eye),
        }
    })
}

const LABELS: [&str; 4] = ["x", "y", "z", "w"];

/// The axes' colours: x red, y green, z blue, w amber, as most 4D tools
/// draw them.
const COLORS: [Color32; 4] = [
    Color32::from_rgb(230, 80, 70),
    Color32::from_rgb(90, 200, 90),
    Color32::from_rgb(90, 140, 240),
    Color32::from_rgb(240, 190, 60),
];

/// Draws the gizmo of `marks` centred at `centre`, `radius` points for a
/// unit axis. Each axis is a line with its label; a ring around its tip
/// grows with its hidden part (filled when it points along the hidden
/// direction's + side).
pub fn paint(painter: &Painter, centre: Pos2, radius: f32, mut marks: [AxisMark; 4]) {
    painter.circle_filled(centre, radius * 1.25, Color32::from_black_alpha(110));
    // Axes pointing away from the eye first, so nearer ones draw on top.
    marks.sort_by(|a, b| a.toward.total_cmp(&b.toward));
    for mark in marks {
        let color = COLORS[mark.axis];
        let tip = centre + radius * Vec2::new(mark.screen[0] as f32, mark.screen[1] as f32);
        painter.line_segment([centre, tip], Stroke::new(2.0, color));
        let ring = 2.0 + 6.0 * mark.hidden.abs() as f32;
        if mark.hidden > 0.05 {
            painter.circle_filled(tip, ring, color);
        } else {
            painter.circle_stroke(tip, ring, Stroke::new(1.5, color));
        }
        let away = Vec2::new(mark.screen[0] as f32, mark.screen[1] as f32);
        let label_at = tip + 10.0 * away.normalized();
        painter.text(
            if away.length() < 0.2 {
                tip + Vec2::new(9.0, -9.0)
            } else {
                label_at
            },
            Align2::CENTER_CENTER,
            LABELS[mark.axis],
            FontId::proportional(13.0),
            color,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ir::{Camera, Projection};
    use glam::DVec4;

    fn default_frame() -> Frame {
        Frame::new(&Camera {
            from: 5.0 * DVec4::W,
            to: DVec4::ZERO,
            up: DVec4::Y,
            over: DVec4::Z,
            projection: Projection::Perspective { fov: 0.7 },
        })
    }

    #[test]
    fn the_default_camera_shows_x_right_y_up_and_z_out_of_the_slice() {
        let [x, y, z, w] = axis_marks(&default_frame());
        assert_eq!((x.screen, x.hidden), ([1.0, 0.0], 0.0));
        assert_eq!((y.screen, y.hidden), ([0.0, -1.0], 0.0));
        assert_eq!((z.screen, z.hidden, z.toward), ([0.0, 0.0], 1.0, 0.0));
        assert_eq!((w.screen, w.toward), ([0.0, 0.0], 1.0));
    }

    #[test]
    fn the_volume_view_shows_the_cube_s_axes_from_the_orbit_and_hides_back() {
        let close = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).hypot(a[1] - b[1]) < 1e-12;
        // Yaw 0, pitch 0: the cube's z (over' = e_z) points at the eye.
        let [x, y, z, w] = volume_axis_marks(&default_frame(), 0.0, 0.0);
        assert!(close(x.screen, [1.0, 0.0]) && close(y.screen, [0.0, -1.0]));
        assert!(close(z.screen, [0.0, 0.0]) && (z.toward - 1.0).abs() < 1e-12);
        assert_eq!((w.screen, w.hidden), ([0.0, 0.0], 1.0));
        // A quarter yaw: the eye on the cube's +x, so +z points left.
        let quarter = std::f64::consts::FRAC_PI_2;
        let [x, _, z, _] = volume_axis_marks(&default_frame(), quarter, 0.0);
        assert!(close(z.screen, [-1.0, 0.0]), "{:?}", z.screen);
        assert!((x.toward - 1.0).abs() < 1e-12);
    }
}
