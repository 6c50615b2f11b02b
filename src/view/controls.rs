//! The viewer's bindings: keys, mouse buttons and the wheel to [`Action`]s.
//!
//! In: egui's keys, modifiers, buttons and scroll deltas. Out: what they
//! mean ([`Action`], [`DragKind`], wheel notches). Pure, so the bindings
//! of docs/language.md section 17 are tested without a window.

use egui::{Key, Modifiers, MouseWheelUnit};

use super::state::{DragKind, Input};
use crate::ir::ViewMode;

/// What a key or a button asks for.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum Action {
    Input(Input),
    Save,
    /// Export the slice as a mesh (`STEM-view-NNN.glb`).
    ExportMesh,
    Quit,
}

/// What a key press means, if anything.
pub fn key_action(key: Key, modifiers: Modifiers) -> Option<Action> {
    if modifiers.ctrl || modifiers.alt || modifiers.command {
        return None;
    }
    Some(match key {
        Key::Escape | Key::Q => Action::Quit,
        Key::R | Key::Home => Action::Input(Input::Reset),
        Key::PageUp => Action::Input(Input::Hyperplane { steps: 1.0 }),
        Key::PageDown => Action::Input(Input::Hyperplane { steps: -1.0 }),
        Key::F12 => Action::Save,
        Key::M => Action::ExportMesh,
        Key::V => Action::Input(Input::ToggleView),
        _ => return None,
    })
}

/// The mouse buttons a drag holds.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq)]
pub struct Buttons {
    pub primary: bool,
    pub secondary: bool,
    pub middle: bool,
}

/// Which turn a drag makes: the secondary (right) button, or the primary
/// one with Shift, turns in 4D; the middle one, or the primary with Ctrl,
/// turns (right, back) and (up, back); the primary alone does that in the
/// slice view and orbits the cube in the volume view.
pub fn drag_kind(buttons: Buttons, modifiers: Modifiers, view: ViewMode) -> Option<DragKind> {
    let plain = match view {
        ViewMode::Slice => DragKind::Orbit,
        ViewMode::Volume => DragKind::Cube,
    };
    Some(if buttons.secondary {
        DragKind::Turn4
    } else if buttons.middle {
        DragKind::Orbit
    } else if !buttons.primary {
        return None;
    } else if modifiers.shift {
        DragKind::Turn4
    } else if modifiers.ctrl || modifiers.command {
        DragKind::Orbit
    } else {
        plain
    })
}

/// Points of a touchpad's scroll that count as one wheel notch.
const POINTS_PER_NOTCH: f64 = 50.0;
/// Notches a page of scroll counts as.
const NOTCHES_PER_PAGE: f64 = 4.0;

/// Wheel notches from one wheel event's vertical delta (positive when the
/// wheel turns away from the user, which dollies in).
pub fn wheel_notches(unit: MouseWheelUnit, delta_y: f32) -> f64 {
    let delta = f64::from(delta_y);
    match unit {
        MouseWheelUnit::Line => delta,
        MouseWheelUnit::Point => delta / POINTS_PER_NOTCH,
        MouseWheelUnit::Page => delta * NOTCHES_PER_PAGE,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_contract_s_keys() {
        let none = Modifiers::NONE;
        assert_eq!(key_action(Key::Escape, none), Some(Action::Quit));
        assert_eq!(key_action(Key::Q, none), Some(Action::Quit));
        assert_eq!(key_action(Key::F12, none), Some(Action::Save));
        assert_eq!(key_action(Key::M, none), Some(Action::ExportMesh));
        for key in [Key::R, Key::Home] {
            assert_eq!(key_action(key, none), Some(Action::Input(Input::Reset)));
        }
        assert_eq!(
            key_action(Key::PageUp, none),
            Some(Action::Input(Input::Hyperplane { steps: 1.0 }))
        );
        assert_eq!(
            key_action(Key::PageDown, none),
            Some(Action::Input(Input::Hyperplane { steps: -1.0 }))
        );
        assert_eq!(
            key_action(Key::V, none),
            Some(Action::Input(Input::ToggleView))
        );
        assert_eq!(key_action(Key::Q, Modifiers::CTRL), None);
        assert_eq!(key_action(Key::A, none), None);
    }

    const LEFT: Buttons = Buttons {
        primary: true,
        secondary: false,
        middle: false,
    };
    const RIGHT: Buttons = Buttons {
        primary: false,
        secondary: true,
        middle: false,
    };
    const MIDDLE: Buttons = Buttons {
        primary: false,
        secondary: false,
        middle: true,
    };

    #[test]
    fn right_or_shift_drags_turn_in_4d() {
        let (none, shift) = (Modifiers::NONE, Modifiers::SHIFT);
        for view in [ViewMode::Slice, ViewMode::Volume] {
            assert_eq!(drag_kind(LEFT, shift, view), Some(DragKind::Turn4));
            assert_eq!(drag_kind(RIGHT, none, view), Some(DragKind::Turn4));
            assert_eq!(drag_kind(Buttons::default(), shift, view), None);
        }
        assert_eq!(
            drag_kind(LEFT, none, ViewMode::Slice),
            Some(DragKind::Orbit)
        );
        assert_eq!(wheel_notches(MouseWheelUnit::Line, 1.0), 1.0);
        assert_eq!(wheel_notches(MouseWheelUnit::Point, -100.0), -2.0);
    }

    #[test]
    fn a_left_drag_orbits_the_cube_and_middle_or_ctrl_keeps_the_3d_turn() {
        let volume = ViewMode::Volume;
        assert_eq!(
            drag_kind(LEFT, Modifiers::NONE, volume),
            Some(DragKind::Cube)
        );
        assert_eq!(
            drag_kind(LEFT, Modifiers::CTRL, volume),
            Some(DragKind::Orbit)
        );
        for view in [ViewMode::Slice, volume] {
            assert_eq!(
                drag_kind(MIDDLE, Modifiers::NONE, view),
                Some(DragKind::Orbit)
            );
            assert_eq!(
                drag_kind(LEFT, Modifiers::CTRL, view),
                Some(DragKind::Orbit)
            );
        }
    }
}
