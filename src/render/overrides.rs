//! What the front ends change of a scene's render settings: imp4c's
//! flags, the viewer's panel, and the page's and Python's calls, which
//! name settings as the scene does ([`Overrides::set`], checked against
//! the settings table).
//!
//! In: the table's names and values. Out: [`Overrides`], applied by the
//! renderer to the scene's settings and to every look. What holds: an
//! override the table's limits refuse never reaches a renderer
//! ([`Overrides::check`], which the engine calls).

use crate::ir::settings::{self, Input, Parsed, SettingError};
use crate::ir::{Look, RenderSettings, Roots, ViewMode};

/// Replacements for the scene's render settings, and for the volume
/// view's orbit (yaw, pitch, in radians) and opacity at every frame: what
/// imp4c's flags, the viewer's panel and the other front ends change. A
/// field is `Some` where the setting of the same name in
/// [`settings::RENDER`] is replaced; [`Overrides::set`] sets one by name.
#[derive(Copy, Clone, Debug, Default, PartialEq)]
pub struct Overrides {
    pub width: Option<u32>,
    pub height: Option<u32>,
    pub tree_depth: Option<u32>,
    pub samples: Option<u32>,
    pub roots: Option<Roots>,
    pub trees: TreeScope,
    pub view: Option<ViewMode>,
    pub retina: Option<u32>,
    pub depth_cue: Option<bool>,
    pub orbit: Option<(f64, f64)>,
    pub opacity: Option<f64>,
    pub exposure: Option<f64>,
}

impl Overrides {
    /// The scene's settings with these replacements.
    pub fn settings(&self, scene: &RenderSettings) -> RenderSettings {
        RenderSettings {
            width: self.width.unwrap_or(scene.width),
            height: self.height.unwrap_or(scene.height),
            tree_depth: self.tree_depth.unwrap_or(scene.tree_depth),
            samples: self.samples.unwrap_or(scene.samples),
            roots: self.roots.unwrap_or(scene.roots),
            view: self.view.unwrap_or(scene.view),
            retina: self.retina.unwrap_or(scene.retina),
            depth_cue: self.depth_cue.unwrap_or(scene.depth_cue),
            exposure: self.exposure.unwrap_or(scene.exposure),
            ..*scene
        }
    }

    /// Replaces the setting `name` (one with a flag in [`settings::RENDER`])
    /// by `input`, checked against the table as the checker checks a
    /// scene: what a front end that sets settings by name calls.
    pub fn set(&mut self, name: &str, input: &Input) -> Result<(), SettingError> {
        let setting = settings::overridable(name)?;
        match (setting.name, setting.parse(input)?) {
            ("width", Parsed::Integer(n)) => self.width = Some(n),
            ("height", Parsed::Integer(n)) => self.height = Some(n),
            ("tree_depth", Parsed::Integer(n)) => self.tree_depth = Some(n),
            ("samples", Parsed::Integer(n)) => self.samples = Some(n),
            ("retina", Parsed::Integer(n)) => self.retina = Some(n),
            ("roots", Parsed::Word(word)) => self.roots = Roots::from_word(word),
            ("view", Parsed::Word(word)) => self.view = ViewMode::from_word(word),
            ("depth_cue", Parsed::Word(word)) => self.depth_cue = Some(word == "on"),
            ("orbit", Parsed::Orbit(yaw, pitch)) => self.orbit = Some((yaw, pitch)),
            ("opacity", Parsed::Number(x)) => self.opacity = Some(x),
            ("exposure", Parsed::Number(x)) => self.exposure = Some(x),
            (name, parsed) => unreachable!("the setting `{name}` parsed as {parsed:?}"),
        }
        Ok(())
    }

    /// Why these overrides break the table's limits, if they do: fields
    /// set directly skip [`Overrides::set`]'s checks.
    pub fn check(&self) -> Result<(), SettingError> {
        let integers = [
            (&settings::WIDTH, self.width),
            (&settings::HEIGHT, self.height),
            (&settings::TREE_DEPTH, self.tree_depth),
            (&settings::SAMPLES, self.samples),
            (&settings::RETINA, self.retina),
        ];
        for (setting, value) in integers {
            if let Some(n) = value {
                setting.parse(&Input::Number(f64::from(n)))?;
            }
        }
        if let Some((yaw, pitch)) = self.orbit {
            settings::ORBIT.parse(&Input::Pair(yaw, pitch))?;
        }
        let numbers = [
            (&settings::OPACITY, self.opacity),
            (&settings::EXPOSURE, self.exposure),
        ];
        for (setting, value) in numbers {
            if let Some(x) = value {
                setting.parse(&Input::Number(x))?;
            }
        }
        Ok(())
    }

    /// `look` with the orbit and opacity replaced.
    pub fn look(&self, mut look: Look) -> Look {
        if let Some((yaw, pitch)) = self.orbit {
            (look.volume.yaw, look.volume.pitch) = (yaw, pitch);
        }
        if let Some(opacity) = self.opacity {
            look.volume.opacity = opacity;
        }
        look
    }
}

/// What a surface's 16-tree covers. Either way the pictures are the same,
/// byte for byte: a tree only saves a ray the cells it cannot meet.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "cli", derive(clap::ValueEnum))]
pub enum TreeScope {
    /// All of the domain, so that any camera and rotation can use it: what
    /// the viewer and animations need, since their camera and rotations
    /// are uniforms that rebuild nothing.
    #[default]
    #[cfg_attr(
        feature = "cli",
        value(help = "all of the domain: one tree serves every camera")
    )]
    Domain,
    /// Only the cells that the view's hyperplane meets ([`Slice`]), since
    /// a camera's rays never leave it: a still picture builds a fraction
    /// of the tree. A new camera or rotation that moves a surface's
    /// hyperplane rebuilds its tree ([`Renderer::set_view`]).
    #[cfg_attr(
        feature = "cli",
        value(help = "the cells the camera's hyperplane meets")
    )]
    View,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ir::settings::{Default as Given, Kind};

    /// A value `setting` accepts: its default, as a front end would give it.
    fn default_input(setting: &settings::Setting) -> Input {
        match (setting.kind, setting.default) {
            (_, Given::Integer(n)) => Input::Number(f64::from(n)),
            (_, Given::Number(x)) => Input::Number(x),
            (_, Given::Word(word)) => Input::Word(word.to_string()),
            (Kind::Orbit, Given::Orbit(yaw, pitch)) => {
                Input::Pair(yaw.to_radians(), pitch.to_radians())
            }
            other => panic!("{}: no input for {other:?}", setting.name),
        }
    }

    #[test]
    fn every_setting_with_a_flag_can_be_set_by_name_and_changes_the_settings() {
        let scene = RenderSettings::default();
        for setting in settings::RENDER.iter().filter(|s| s.flag.is_some()) {
            let mut overrides = Overrides::default();
            overrides
                .set(setting.name, &default_input(setting))
                .unwrap_or_else(|e| panic!("{e}"));
            assert_ne!(overrides, Overrides::default(), "{}", setting.name);
            assert_eq!(overrides.check(), Ok(()));
            // The defaults given as overrides leave the defaults.
            assert_eq!(overrides.settings(&scene), scene, "{}", setting.name);
        }
    }

    #[test]
    fn a_bad_name_or_value_is_refused_in_the_checker_s_words() {
        let mut overrides = Overrides::default();
        let error = overrides.set("retna", &Input::Number(3.0)).unwrap_err();
        assert!(error
            .to_string()
            .starts_with("unknown setting `retna`; one of `width`"));
        let error = overrides.set("view", &Input::Number(3.0)).unwrap_err();
        assert_eq!(error.to_string(), "view must be a word");
        let error = overrides.set("width", &Input::Number(0.0)).unwrap_err();
        assert_eq!(error.to_string(), "width must be in [1, 16384]; this is 0");
        assert_eq!(
            overrides,
            Overrides::default(),
            "a refused value changes nothing"
        );
        let direct = Overrides {
            retina: Some(513),
            ..Overrides::default()
        };
        assert_eq!(
            direct.check().unwrap_err().to_string(),
            "retina must be in [1, 512]; this is 513"
        );
    }
}
