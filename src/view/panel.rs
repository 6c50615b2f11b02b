//! What the window draws each frame: the side panel, the picture with its
//! gizmo, and the diagnostics over it; and the user's inputs on them, as
//! [`Action`]s.
//!
//! In: the [`Session`] (read only) and egui's input. Out: the frame's
//! actions and the picture area's size in pixels. Nothing here changes
//! the session: [`super::window`] applies the actions.

use egui::{
    Align2, Color32, CornerRadius, Event, FontId, PointerButton, Pos2, Rect, Sense, TextureHandle,
    Ui, Vec2,
};

use super::controls::{drag_kind, key_action, wheel_notches, Action, Buttons};
use super::gizmo;
use super::session::Session;
use super::state::Input;
use super::turn::Plane;
use crate::ir::settings;
use crate::ir::ViewMode;

/// The side panel's width, in points.
pub const PANEL_WIDTH: f32 = 300.0;

/// The opacity slider's least value: a retina of 512 voxels a side seen
/// through at this opacity per voxel still lets through about a third of
/// the light behind it (0.998^512), so no volume is too dense to see into.
const MIN_OPACITY_SLIDER: f64 = 0.002;

/// Draws one frame; returns the actions and the picture area's size in
/// physical pixels.
pub fn draw(
    ui: &mut Ui,
    session: &Session,
    texture: Option<&TextureHandle>,
) -> (Vec<Action>, [u32; 2]) {
    let mut actions = Vec::new();
    egui::Panel::right("controls")
        .resizable(false)
        .default_size(PANEL_WIDTH)
        .show(ui, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| side_panel(ui, session, &mut actions));
        });
    let area = egui::CentralPanel::no_frame()
        .show(ui, |ui| picture(ui, session, texture, &mut actions))
        .inner;
    if !ui.ctx().egui_wants_keyboard_input() {
        ui.input(|input| {
            for event in &input.events {
                if let Event::Key {
                    key,
                    pressed: true,
                    modifiers,
                    ..
                } = event
                {
                    actions.extend(key_action(*key, *modifiers));
                }
            }
        });
    }
    (actions, area)
}

fn side_panel(ui: &mut Ui, session: &Session, actions: &mut Vec<Action>) {
    let state = &session.state;
    let name = session
        .path()
        .file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
    ui.heading(name);
    ui.add_space(4.0);
    ui.horizontal(|ui| {
        ui.label("View (V)");
        for (mode, label) in [(ViewMode::Slice, "Slice"), (ViewMode::Volume, "Volume")] {
            if ui.selectable_label(state.view == mode, label).clicked() && state.view != mode {
                actions.push(Action::Input(Input::SetView(mode)));
            }
        }
    });
    ui.separator();

    if !state.params.is_empty() {
        ui.strong("Params");
        for (index, slider) in state.params.iter().enumerate() {
            let mut value = slider.value;
            let response = ui.add(
                egui::Slider::new(&mut value, slider.range.0..=slider.range.1).text(&slider.name),
            );
            if response.changed() {
                actions.push(Action::Input(Input::SetParam { index, value }));
            }
        }
        ui.separator();
    }

    ui.strong("Turn from the scene's camera");
    let angles = state.angles();
    egui::Grid::new("angles").num_columns(3).show(ui, |ui| {
        for (plane, angle) in Plane::ALL.into_iter().zip(angles) {
            ui.label(plane.label());
            let mut degrees = angle.to_degrees();
            let response = ui.add(
                egui::DragValue::new(&mut degrees)
                    .range(-180.0..=180.0)
                    .speed(0.5)
                    .fixed_decimals(1)
                    .suffix("°"),
            );
            if response.changed() {
                actions.push(Action::Input(Input::SetAngle {
                    plane,
                    angle: degrees.to_radians(),
                }));
            }
            ui.horizontal(|ui| {
                for (label, sign) in [("−90°", -1.0), ("+90°", 1.0)] {
                    if ui.small_button(label).clicked() {
                        actions.push(Action::Input(Input::TurnBy {
                            plane,
                            angle: sign * std::f64::consts::FRAC_PI_2,
                        }));
                    }
                }
            });
            ui.end_row();
        }
    });
    ui.horizontal(|ui| {
        if ui.button("Snap to axes").clicked() {
            actions.push(Action::Input(Input::SnapAngles));
        }
        if ui.button("Reset (R)").clicked() {
            actions.push(Action::Input(Input::Reset));
        }
    });
    ui.horizontal(|ui| {
        ui.label(format!(
            "Hyperplane offset {:+.3}",
            state.hyperplane_offset()
        ));
        if ui.small_button("PgDn").clicked() {
            actions.push(Action::Input(Input::Hyperplane { steps: -1.0 }));
        }
        if ui.small_button("PgUp").clicked() {
            actions.push(Action::Input(Input::Hyperplane { steps: 1.0 }));
        }
    });
    ui.separator();

    if state.view == ViewMode::Volume {
        volume_panel(ui, session, actions);
        ui.separator();
    }

    ui.strong("Render");
    let mut samples = state.samples;
    if ui
        .add(egui::Slider::new(&mut samples, 1..=settings::SAMPLES.max().min(1024)).text("samples"))
        .changed()
    {
        actions.push(Action::Input(Input::SetSamples(samples)));
    }
    let mut depth = state.tree_depth;
    if ui
        .add(egui::Slider::new(&mut depth, 0..=settings::TREE_DEPTH.max()).text("tree depth"))
        .changed()
    {
        actions.push(Action::Input(Input::SetTreeDepth(depth)));
    }
    let mut exposure = state.exposure;
    let (lo, hi) = settings::EXPOSURE.allowed().ends().expect("a closed range");
    if ui
        .add(egui::Slider::new(&mut exposure, lo..=hi).text("exposure (stops)"))
        .changed()
    {
        actions.push(Action::Input(Input::SetExposure(exposure)));
    }
    let status = &session.status;
    ui.label(format!("Backend: {}", status.backend));
    let millis = |d: Option<std::time::Duration>| {
        d.map_or_else(
            || "…".to_string(),
            |d| format!("{:.1} ms", d.as_secs_f64() * 1e3),
        )
    };
    ui.label(format!("Frame: {}", millis(status.frame_time)));
    if state.view == ViewMode::Volume {
        let cast = status.cast.map_or_else(
            || "…".to_string(),
            |(side, time)| format!("{side}³ in {}", millis(Some(time))),
        );
        ui.label(format!("Last retina cast: {cast}"));
    }
    ui.label(format!("16-tree build: {}", millis(status.tree_time)));
    ui.separator();
    if ui.button("Save view (F12)").clicked() {
        actions.push(Action::Save);
    }
    let exporting = session.exporting();
    let label = if exporting {
        "Exporting mesh…"
    } else {
        "Export mesh (M)"
    };
    if ui
        .add_enabled(!exporting, egui::Button::new(label))
        .clicked()
    {
        actions.push(Action::ExportMesh);
    }
    for message in status.messages.iter().rev().take(4) {
        ui.small(message);
    }
}

/// The volume view's settings: the retina side, the orbit, the opacity
/// and the depth cue.
fn volume_panel(ui: &mut Ui, session: &Session, actions: &mut Vec<Action>) {
    let state = &session.state;
    ui.strong("Volume");
    let mut side = state.retina;
    if ui
        .add(
            egui::Slider::new(&mut side, 1..=settings::RETINA.max())
                .logarithmic(true)
                .text("retina side"),
        )
        .changed()
    {
        actions.push(Action::Input(Input::SetRetina(side)));
    }
    // Always a line, so that the panel does not jump when a preview shows.
    let shown = session
        .shown
        .as_ref()
        .filter(|(job, _)| job.view == ViewMode::Volume)
        .map(|(job, _)| job.retina);
    ui.small(match shown {
        Some(side) if side != state.retina => format!("shown at {side}³ voxels (preview)"),
        Some(side) => format!("shown at {side}³ voxels"),
        None => "…".to_string(),
    });
    let (yaw, pitch) = state.orbit();
    egui::Grid::new("orbit").num_columns(2).show(ui, |ui| {
        // The state clamps the pitch; a range here would clamp a scene's
        // own steeper pitch as soon as it is shown.
        let ranges = [-180.0..=180.0, -90.0..=90.0];
        for (index, (label, range)) in ["yaw", "pitch"].into_iter().zip(ranges).enumerate() {
            let mut degrees = [yaw, pitch].map(f64::to_degrees);
            ui.label(label);
            let drag = egui::DragValue::new(&mut degrees[index])
                .range(range)
                .speed(0.5)
                .fixed_decimals(1)
                .suffix("°");
            if ui.add(drag).changed() {
                actions.push(Action::Input(Input::SetOrbit {
                    yaw: degrees[0].to_radians(),
                    pitch: degrees[1].to_radians(),
                }));
            }
            ui.end_row();
        }
    });
    let mut opacity = state.opacity();
    // Edits only: a scene's own opacity below the slider's least (0, say)
    // stays as it is until the user moves the slider.
    let slider = egui::Slider::new(&mut opacity, MIN_OPACITY_SLIDER..=1.0)
        .logarithmic(true)
        .clamping(egui::SliderClamping::Edits)
        .text("opacity");
    if ui.add(slider).changed() {
        actions.push(Action::Input(Input::SetOpacity(opacity)));
    }
    let mut depth_cue = state.depth_cue;
    if ui.checkbox(&mut depth_cue, "depth cue").changed() {
        actions.push(Action::Input(Input::SetDepthCue(depth_cue)));
    }
}

/// The picture area: the picture, the gizmo, the overlays, and the mouse
/// on them. Returns the area's size in physical pixels.
fn picture(
    ui: &mut Ui,
    session: &Session,
    texture: Option<&TextureHandle>,
    actions: &mut Vec<Action>,
) -> [u32; 2] {
    let rect = ui.max_rect();
    let response = ui.allocate_rect(rect, Sense::click_and_drag());
    let painter = ui.painter_at(rect);
    let background = session.look().background.as_vec3();
    let [r, g, b] = crate::render::image::srgb8_pixel(background);
    painter.rect_filled(rect, CornerRadius::ZERO, Color32::from_rgb(r, g, b));
    if let Some(texture) = texture {
        let uv = Rect::from_min_max(Pos2::ZERO, Pos2::new(1.0, 1.0));
        painter.image(texture.id(), rect, uv, Color32::WHITE);
    }
    let state = &session.state;
    let marks = match state.view {
        ViewMode::Slice => gizmo::axis_marks(&state.frame()),
        ViewMode::Volume => {
            let (yaw, pitch) = state.orbit();
            gizmo::volume_axis_marks(&state.frame(), yaw, pitch)
        }
    };
    gizmo::paint(
        &painter,
        rect.left_top() + Vec2::new(56.0, 56.0),
        40.0,
        marks,
    );
    let overlay = session
        .diagnostics
        .as_deref()
        .or(session.status.failure.as_deref());
    if let Some(text) = overlay {
        // At the bottom, so that the last good picture stays in view above;
        // unwrapped, so that the carets stay under what they point at.
        let galley = painter.layout_no_wrap(
            text.to_string(),
            FontId::monospace(12.0),
            Color32::from_rgb(255, 220, 200),
        );
        let size = galley.size() + Vec2::splat(8.0);
        let frame = Rect::from_min_size(rect.left_bottom() + Vec2::new(8.0, -8.0 - size.y), size);
        painter.rect_filled(frame, CornerRadius::same(4), Color32::from_black_alpha(190));
        painter.galley(frame.min + Vec2::splat(4.0), galley, Color32::WHITE);
    } else if texture.is_none() {
        painter.text(
            rect.center(),
            Align2::CENTER_CENTER,
            "rendering…",
            FontId::proportional(16.0),
            Color32::GRAY,
        );
    }

    let buttons = Buttons {
        primary: response.dragged_by(PointerButton::Primary),
        secondary: response.dragged_by(PointerButton::Secondary),
        middle: response.dragged_by(PointerButton::Middle),
    };
    let kind = drag_kind(buttons, ui.input(|i| i.modifiers), state.view);
    let delta = response.drag_delta();
    if let Some(kind) = kind.filter(|_| delta != Vec2::ZERO) {
        actions.push(Action::Input(Input::Drag {
            kind,
            dx: f64::from(delta.x),
            dy: f64::from(delta.y),
        }));
    }
    if response.hovered() {
        ui.input(|i| {
            for event in &i.events {
                if let Event::MouseWheel { unit, delta, .. } = event {
                    actions.push(Action::Input(Input::Wheel {
                        notches: wheel_notches(*unit, delta.y),
                    }));
                }
            }
        });
    }
    let pixels = rect.size() * ui.ctx().pixels_per_point();
    [pixels.x.round() as u32, pixels.y.round() as u32]
}
