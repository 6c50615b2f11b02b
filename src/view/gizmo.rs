//! The 4D axes gizmo: where e_x, e_y, e_z and e_w point on the picture,
//! and how much of each lies along over', out of the slice.
//!
//! In: the camera [`Frame`]. Out: one [`AxisMark`] per world axis, in the
//! picture's screen coordinates (x to the right, y down), and the egui
//! shapes that draw them.
//!
//! What holds: an axis's screen vector is its components along right and
//! up' (y flipped), so an axis lying in the picture plane has length 1 and
//! one along back or over' has length 0; its `over` is the component
//! along over', the part the slice cuts away.

use egui::{Align2, Color32, FontId, Painter, Pos2, Stroke, Vec2};

use crate::render::Frame;

/// One world axis as the gizmo draws it.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct AxisMark {
    /// 0 to 3 for x, y, z, w.
    pub axis: usize,
    /// Right and down on the screen, at most 1 long.
    pub screen: [f64; 2],
    /// The component along over', in [-1, 1].
    pub over: f64,
    /// The component along back (towards the eye), in [-1, 1].
    pub back: f64,
}

/// The four world axes seen through `frame`.
pub fn axis_marks(frame: &Frame) -> [AxisMark; 4] {
    std::array::from_fn(|axis| {
        // e_a . v is v's component a.
        AxisMark {
            axis,
            screen: [frame.right[axis], -frame.up[axis]],
            over: frame.over[axis],
            back: frame.back[axis],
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

/// Draws the gizmo centred at `centre`, `radius` points for a unit axis.
/// Each axis is a line with its label; a ring around its tip grows with
/// its part along over' (filled when it points along +over').
pub fn paint(painter: &Painter, centre: Pos2, radius: f32, frame: &Frame) {
    painter.circle_filled(centre, radius * 1.25, Color32::from_black_alpha(110));
    let mut marks = axis_marks(frame);
    // Axes pointing away from the eye first, so nearer ones draw on top.
    marks.sort_by(|a, b| a.back.total_cmp(&b.back));
    for mark in marks {
        let color = COLORS[mark.axis];
        let tip = centre + radius * Vec2::new(mark.screen[0] as f32, mark.screen[1] as f32);
        painter.line_segment([centre, tip], Stroke::new(2.0, color));
        let ring = 2.0 + 6.0 * mark.over.abs() as f32;
        if mark.over > 0.05 {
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

    #[test]
    fn the_default_camera_shows_x_right_y_up_and_z_out_of_the_slice() {
        let frame = Frame::new(&Camera {
            from: 5.0 * DVec4::W,
            to: DVec4::ZERO,
            up: DVec4::Y,
            over: DVec4::Z,
            projection: Projection::Perspective { fov: 0.7 },
        });
        let [x, y, z, w] = axis_marks(&frame);
        assert_eq!((x.screen, x.over), ([1.0, 0.0], 0.0));
        assert_eq!((y.screen, y.over), ([0.0, -1.0], 0.0));
        assert_eq!((z.screen, z.over, z.back), ([0.0, 0.0], 1.0, 0.0));
        assert_eq!((w.screen, w.back), ([0.0, 0.0], 1.0));
    }
}
