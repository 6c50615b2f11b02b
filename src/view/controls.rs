//! The viewer's bindings: keys, mouse buttons and the wheel to [`Action`]s.
//!
//! In: egui's keys, modifiers, buttons and scroll deltas. Out: what they
//! mean ([`Action`], [`DragKind`], wheel notches). Pure, so the bindings
//! of docs/language.md section 17 are tested without a window.

use egui::{Key, Modifiers, MouseWheelUnit};

use super::state::{DragKind, Input};

/// What a key or a button asks for.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum Action {
    Input(Input),
    Save,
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
        _ => return None,
    })
}

/// Which turn a drag makes: the secondary (right) button, or the primary
/// one with Shift, turns in 4D; the primary alone orbits.
pub fn drag_kind(primary: bool, secondary: bool, shift: bool) -> Option<DragKind> {
    match (primary, secondary) {
        (_, true) => Some(DragKind::Turn4),
        (true, false) if shift => Some(DragKind::Turn4),
        (true, false) => Some(DragKind::Orbit),
        (false, false) => None,
    }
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
        assert_eq!(key_action(Key::Q, Modifiers::CTRL), None);
        assert_eq!(key_action(Key::A, none), None);
    }

    #[test]
    fn right_or_shift_drags_turn_in_4d() {
        assert_eq!(drag_kind(true, false, false), Some(DragKind::Orbit));
        assert_eq!(drag_kind(true, false, true), Some(DragKind::Turn4));
        assert_eq!(drag_kind(false, true, false), Some(DragKind::Turn4));
        assert_eq!(drag_kind(false, false, true), None);
        assert_eq!(wheel_notches(MouseWheelUnit::Line, 1.0), 1.0);
        assert_eq!(wheel_notches(MouseWheelUnit::Point, -100.0), -2.0);
    }
}
