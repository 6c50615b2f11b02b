//! The viewer's previews: how far a picture or a retina is reduced while
//! the user drags, so that a frame costs about [`PREVIEW_BUDGET`], in the
//! viewer ([`super::session`]) and on the page (web/).
//!
//! In: the picture area and the measured cost of a pixel or a voxel. Out:
//! the preview's size. What holds: a preview is never larger than the full
//! picture or retina, and never reduced past [`MAX_PREVIEW_DIVISOR`] or
//! [`MIN_PREVIEW_RETINA`].

use std::time::Duration;

/// What a preview frame may cost.
pub const PREVIEW_BUDGET: Duration = Duration::from_millis(40);
/// How long input must be quiet before the full picture is made.
pub const SETTLE: Duration = Duration::from_millis(150);
/// The most a preview may be reduced, per side.
pub const MAX_PREVIEW_DIVISOR: u32 = 8;

/// The preview size for a picture area of `area` pixels at a measured
/// `seconds_per_pixel`: the area divided by the smallest whole number (at
/// most [`MAX_PREVIEW_DIVISOR`]) that brings a frame within
/// [`PREVIEW_BUDGET`]; the area itself when it is within already.
pub fn preview_size(area: [u32; 2], seconds_per_pixel: f64) -> [u32; 2] {
    let cost = seconds_per_pixel * f64::from(area[0]) * f64::from(area[1]);
    let divisor = (cost / PREVIEW_BUDGET.as_secs_f64()).sqrt().ceil();
    let divisor = if divisor.is_finite() {
        divisor.clamp(1.0, f64::from(MAX_PREVIEW_DIVISOR)) as u32
    } else {
        1
    };
    area.map(|side| side.div_ceil(divisor))
}

/// The smallest preview retina side (or the full side, when smaller).
pub const MIN_PREVIEW_RETINA: u32 = 16;

/// The preview retina side for a full side `full` at a measured
/// `seconds_per_voxel`: the side whose cube of voxels is cast within
/// [`PREVIEW_BUDGET`], within [`MIN_PREVIEW_RETINA`] and `full`; `full`
/// before anything is measured.
pub fn preview_retina(full: u32, seconds_per_voxel: f64) -> u32 {
    let side = (PREVIEW_BUDGET.as_secs_f64() / seconds_per_voxel).cbrt();
    if side.is_finite() {
        (side as u32).clamp(MIN_PREVIEW_RETINA.min(full), full)
    } else {
        full
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_preview_retina_is_cast_within_the_budget_between_its_limits() {
        let budget = PREVIEW_BUDGET.as_secs_f64();
        // 40^3 voxels fit the budget.
        assert_eq!(preview_retina(128, budget / 64_000.0 * 1.000_001), 39);
        assert_eq!(preview_retina(128, budget / 65_000.0), 40);
        assert_eq!(preview_retina(128, 1.0), MIN_PREVIEW_RETINA);
        assert_eq!(preview_retina(128, 1e-12), 128);
        assert_eq!(preview_retina(8, 1.0), 8, "never above the full side");
        assert_eq!(preview_retina(128, 0.0), 128, "nothing measured yet");
    }
}
