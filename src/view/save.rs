//! Saving the view: the picture on screen as `STEM-view-NNN.png`, and
//! beside it `STEM-view-NNN.imp4`, a scene that `imp4c` renders to the
//! same picture.
//!
//! In: the scene file's path and text, the [`Scene`] checked from that
//! text, the viewer's current [`SavedView`] (camera, param values, picture
//! size, any samples or tree depth changed in the panel, the view mode)
//! and the rendered
//! [`Picture`]. Out: the two files, in the scene file's folder, and their
//! paths ([`save_view`]); or the scene text alone ([`saved_scene_text`]).
//!
//! What holds:
//! - The saved text is the original byte for byte, comments included,
//!   except for spliced spans: the camera item is replaced by a freshly
//!   written block (appended when there is none), each changed param's
//!   default expression by its value (its range is kept), and the `render`
//!   block's `width` and `height` (and `samples`, `tree_depth` and
//!   `exposure` when given, and `view`, `retina`, `orbit`, `opacity` and
//!   `depth_cue` as [`SavedMode`] says) by the view's, added when missing;
//!   a `render` block is appended when there is none.
//! - Every number is written in the shortest form that the lexer reads
//!   back as the same f64, so the saved camera gives the same frame and
//!   the saved params and opacity the same values, exactly; `fov` is
//!   written in degrees when `NNdeg` reads back as the same f64, else in
//!   radians, and so are the orbit's angles.
//! - The file lies beside the original, so relative imports resolve the
//!   same. Only params may be defined in imported files (the checker
//!   allows no scene item there); an imported param whose value changed
//!   cannot be saved, since the imported file is not rewritten and a name
//!   cannot be defined twice: that is a [`SaveError`], as is any value the
//!   checker would refuse. Nothing is written then.
//! - NNN is the first number from 001 (three digits at least) for which
//!   neither file exists, nor the `.glb` of an exported mesh
//!   ([`super::export`]), which shares the numbering. The `.imp4` name is claimed with create-new
//!   semantics before anything is written, so two viewers saving at once
//!   take different numbers; the PNG is written next and the scene text
//!   last (each through a temporary file renamed into place), so a
//!   non-empty `.imp4` means its PNG is complete. A failed save removes
//!   what it wrote.

use std::fmt;
use std::fs::{self, OpenOptions};
use std::io::{self, Write};
use std::ops::Range;
use std::path::{Path, PathBuf};

use glam::DVec4;

use super::state::ViewState;
use crate::ir::settings::{self, Setting};
use crate::ir::{Camera, Param, Projection, Scene, ViewMode};
use crate::render::image::write_png;
use crate::render::output::Outputs;
use crate::render::Picture;
use crate::span::Span;
use crate::syntax::ast::{Item, Member};
use crate::syntax::parse;

/// What the viewer shows, to be written into the saved scene.
#[derive(Clone, Debug, PartialEq)]
pub struct SavedView {
    pub camera: Camera,
    /// The current param values, indexed like `Scene::params`.
    pub params: Vec<f64>,
    /// The picture's size.
    pub width: u32,
    pub height: u32,
    /// Set when the viewer renders with other `samples` than the scene's.
    pub samples: Option<u32>,
    /// Set when the viewer renders with another `tree_depth` than the scene's.
    pub tree_depth: Option<u32>,
    /// Set when the viewer shows another `exposure` than the scene's.
    pub exposure: Option<f64>,
    /// Set when the saved scene must say how the view is shown.
    pub mode: Option<SavedMode>,
}

impl SavedView {
    /// What `state` shows of a scene whose own view is `scene_view`, at
    /// `width` by `height`: the viewer's F12 and the page's download.
    pub fn of(state: &ViewState, scene_view: ViewMode, width: u32, height: u32) -> SavedView {
        let (samples, tree_depth) = state.setting_overrides();
        let mode = match state.view {
            ViewMode::Volume => Some(SavedMode::Volume {
                retina: state.retina,
                yaw: state.orbit().0,
                pitch: state.orbit().1,
                opacity: state.opacity(),
                depth_cue: state.depth_cue,
            }),
            // A scene that says `volume` must say `slice` to be seen so.
            ViewMode::Slice => (scene_view != ViewMode::Slice).then_some(SavedMode::Slice),
        };
        SavedView {
            camera: state.camera(),
            params: state.param_values(),
            width,
            height,
            samples,
            tree_depth,
            exposure: state.exposure_override(),
            mode,
        }
    }
}

/// How the view is shown, for the saved `render` block.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum SavedMode {
    /// `view = slice;` (for a scene whose own view is the volume).
    Slice,
    /// `view = volume; retina = N; orbit = (YAW, PITCH); opacity = A;
    /// depth_cue = on | off;`, the angles in radians here. Written
    /// whether or not they differ from the scene's, as the orbit always
    /// is, so that the saved `render` block says the whole volume view.
    Volume {
        retina: u32,
        yaw: f64,
        pitch: f64,
        opacity: f64,
        depth_cue: bool,
    },
}

/// Why a view cannot be saved as a scene.
#[derive(Clone, Debug, PartialEq)]
pub enum SaveError {
    /// The text does not parse, so it is not the text the scene was checked from.
    Syntax,
    /// The text has a param the scene lacks: it changed since it was checked.
    UnknownParam { name: String },
    /// `SavedView::params` does not have one value per param of the scene.
    ParamCount { expected: usize, found: usize },
    /// A param defined in an imported file was changed.
    ImportedParam { name: String },
    /// Two camera or two render blocks: the text does not check.
    Duplicate { item: &'static str },
    /// NaN or an infinity where a number is written.
    NotFinite { what: String },
    /// A value the checker would refuse; `allowed` as the language writes it.
    OutOfRange {
        what: String,
        value: f64,
        allowed: String,
    },
}

impl fmt::Display for SaveError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "cannot save the view: ")?;
        match self {
            SaveError::Syntax => write!(f, "the scene text does not parse"),
            SaveError::UnknownParam { name } => write!(
                f,
                "the scene file defines param `{name}`, which the checked scene lacks \
                 (it changed since it was loaded)"
            ),
            SaveError::ParamCount { expected, found } => {
                write!(f, "{found} param values for a scene of {expected} params")
            }
            SaveError::ImportedParam { name } => write!(
                f,
                "param `{name}` is defined in an imported file, which is not rewritten; \
                 reset it to its default to save"
            ),
            SaveError::Duplicate { item } => write!(f, "the scene has two {item} blocks"),
            SaveError::NotFinite { what } => write!(f, "{what} is not a finite number"),
            SaveError::OutOfRange {
                what,
                value,
                allowed,
            } => write!(f, "{what} = {value} is outside {allowed}"),
        }
    }
}

impl std::error::Error for SaveError {}

/// Saves `picture` and the scene that reproduces it beside `scene_path`,
/// under the first free number ([`next_free_paths`]); returns the paths
/// of the PNG and of the `.imp4`. `source` is the text `scene` was
/// checked from. A [`SaveError`] comes back as an `InvalidInput` error
/// carrying it, and then nothing is written.
pub fn save_view(
    scene_path: &Path,
    source: &str,
    scene: &Scene,
    view: &SavedView,
    picture: &Picture,
) -> io::Result<(PathBuf, PathBuf)> {
    if (picture.width, picture.height) != (view.width, view.height) {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!(
                "cannot save the view: the picture is {}x{} but the view {}x{}",
                picture.width, picture.height, view.width, view.height
            ),
        ));
    }
    let text = saved_scene_text(source, scene, view)
        .map_err(|error| io::Error::new(io::ErrorKind::InvalidInput, error))?;
    let (png, imp4) = claim(scene_path)?;
    let mut outputs = Outputs::new();
    let written = outputs
        .write(&png, |out| write_png(out, picture))
        .and_then(|()| outputs.write(&imp4, |out| out.write_all(text.as_bytes())))
        .and_then(|()| outputs.commit());
    if let Err(error) = written {
        // The write's error is the one to report; a failed clean-up leaves
        // at worst a file that the next save skips. No PNG had this
        // number before the claim, so one there is this save's.
        let _ = fs::remove_file(&png);
        let _ = fs::remove_file(&imp4);
        return Err(io::Error::new(error.error.kind(), error.to_string()));
    }
    Ok((png, imp4))
}

/// Claims the first free pair by creating its `.imp4`, empty: creation
/// fails if the file exists, so of two savers racing for one number one
/// wins and the other looks again.
fn claim(scene_path: &Path) -> io::Result<(PathBuf, PathBuf)> {
    loop {
        let (png, imp4) = next_free_paths(scene_path)?;
        if claim_new(&imp4)? {
            return Ok((png, imp4));
        }
    }
}

/// The PNG and `.imp4` paths of the first number for which neither
/// exists, nor its mesh's `.glb` (as any kind of entry, a dangling link
/// included). Nothing is claimed: [`save_view`] does that.
pub fn next_free_paths(scene_path: &Path) -> io::Result<(PathBuf, PathBuf)> {
    let number = next_free_number(scene_path)?;
    view_paths(scene_path, number)
}

/// The first number for which none of the view's PNG, `.imp4` and `.glb`
/// exists.
pub fn next_free_number(scene_path: &Path) -> io::Result<u32> {
    for number in 1..=u32::MAX {
        let (png, imp4) = view_paths(scene_path, number)?;
        let glb = view_file(scene_path, number, "glb")?;
        if !taken(&png)? && !taken(&imp4)? && !taken(&glb)? {
            return Ok(number);
        }
    }
    Err(io::Error::other("every view number is taken"))
}

/// `STEM-view-NNN.png` and `STEM-view-NNN.imp4` in the folder of
/// `scene_path`, STEM its file name without the extension, NNN `number`
/// with at least three digits.
pub fn view_paths(scene_path: &Path, number: u32) -> io::Result<(PathBuf, PathBuf)> {
    Ok((
        view_file(scene_path, number, "png")?,
        view_file(scene_path, number, "imp4")?,
    ))
}

/// `STEM-view-NNN.EXTENSION` in the folder of `scene_path`.
pub fn view_file(scene_path: &Path, number: u32, extension: &str) -> io::Result<PathBuf> {
    let stem = scene_path.file_stem().ok_or_else(|| {
        io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("`{}` names no file", scene_path.display()),
        )
    })?;
    let folder = scene_path.parent().unwrap_or(Path::new(""));
    let mut name = stem.to_os_string();
    name.push(format!("-view-{number:03}.{extension}"));
    Ok(folder.join(name))
}

/// Claims `path` by creating it empty: `false` if it exists already.
pub fn claim_new(path: &Path) -> io::Result<bool> {
    match OpenOptions::new().write(true).create_new(true).open(path) {
        Ok(_) => Ok(true),
        Err(error) if error.kind() == io::ErrorKind::AlreadyExists => Ok(false),
        Err(error) => Err(error),
    }
}

fn taken(path: &Path) -> io::Result<bool> {
    match fs::symlink_metadata(path) {
        Ok(_) => Ok(true),
        Err(error) if error.kind() == io::ErrorKind::NotFound => Ok(false),
        Err(error) => Err(error),
    }
}

/// The scene text that renders `view`: `source` (the text `scene` was
/// checked from) with the camera, the changed params and the render size
/// (and samples and tree depth when given) spliced in, as the module
/// documentation says.
pub fn saved_scene_text(
    source: &str,
    scene: &Scene,
    view: &SavedView,
) -> Result<String, SaveError> {
    let (module, errors) = parse(0, source);
    if !errors.is_empty() {
        return Err(SaveError::Syntax);
    }
    if view.params.len() != scene.params.len() {
        return Err(SaveError::ParamCount {
            expected: scene.params.len(),
            found: view.params.len(),
        });
    }
    let mut edits: Vec<(Range<usize>, String)> = Vec::new();
    let mut in_this_file = vec![false; scene.params.len()];
    let mut camera = None;
    let mut render = None;
    for item in &module.items {
        match &item.node {
            Item::Param { name, default, .. } => {
                let id = scene
                    .param_id(&name.node)
                    .ok_or_else(|| SaveError::UnknownParam {
                        name: name.node.clone(),
                    })?;
                let (param, value) = (&scene.params[id.index()], view.params[id.index()]);
                in_this_file[id.index()] = true;
                // An unchanged default keeps its text (`60deg` stays `60deg`).
                if value != param.default {
                    check_param(param, value)?;
                    edits.push((default.span.range(), number(value)));
                }
            }
            Item::Camera { .. } => once(&mut camera, item.span, "camera")?,
            Item::Render { members } => once(&mut render, (item.span, members), "render")?,
            _ => {}
        }
    }
    if let Some(param) = (scene.params.iter().zip(&view.params))
        .zip(&in_this_file)
        .find_map(|((p, &value), &here)| (!here && value != p.default).then_some(p))
    {
        return Err(SaveError::ImportedParam {
            name: param.name.clone(),
        });
    }

    let mut appended = Vec::new();
    let camera_text = camera_block(&view.camera)?;
    match camera {
        Some(span) => edits.push((span.range(), camera_text)),
        None => appended.push(camera_text),
    }
    let settings = render_settings(view)?;
    match render {
        Some((span, members)) => {
            let mut missing = settings;
            for member in members.iter() {
                if let Member::Assign { key, value } = member {
                    if let Some(i) = missing.iter().position(|(k, _)| *k == key.node) {
                        edits.push((value.span.range(), missing.remove(i).1));
                    }
                }
            }
            if !missing.is_empty() {
                edits.push(insert_entries(source, span, members, &missing));
            }
        }
        None => {
            let entries: String = settings
                .iter()
                .map(|(key, value)| format!("    {key} = {value};\n"))
                .collect();
            appended.push(format!("render {{\n{entries}}}"));
        }
    }

    // The spans are disjoint (distinct items, or distinct members of the
    // render block and its closing brace): splicing from the end keeps
    // every offset still to be used valid.
    edits.sort_by_key(|(range, _)| std::cmp::Reverse(range.start));
    let mut text = source.to_string();
    for (range, replacement) in edits {
        text.replace_range(range, &replacement);
    }
    for block in appended {
        // A last line without its newline may be a `//` comment.
        if !text.is_empty() && !text.ends_with('\n') {
            text.push('\n');
        }
        text.push('\n');
        text.push_str(&block);
        text.push('\n');
    }
    Ok(text)
}

/// Records the one item of a kind the checker allows once.
fn once<T>(slot: &mut Option<T>, value: T, item: &'static str) -> Result<(), SaveError> {
    match slot.replace(value) {
        Some(_) => Err(SaveError::Duplicate { item }),
        None => Ok(()),
    }
}

fn check_param(param: &Param, value: f64) -> Result<(), SaveError> {
    let what = || format!("param `{}`", param.name);
    if !value.is_finite() {
        return Err(SaveError::NotFinite { what: what() });
    }
    match param.range {
        Some((lo, hi)) if !(lo..=hi).contains(&value) => Err(SaveError::OutOfRange {
            what: what(),
            value,
            allowed: format!("its range [{}, {}]", number(lo), number(hi)),
        }),
        _ => Ok(()),
    }
}

/// The render settings the view fixes, as text, checked against the
/// settings table's limits.
fn render_settings(view: &SavedView) -> Result<Vec<(&'static str, String)>, SaveError> {
    let count = |setting: &Setting, value: u32| {
        let (key, (lo, hi)) = (setting.name, setting.limits());
        if (lo..=hi).contains(&value) {
            Ok((key, value.to_string()))
        } else {
            Err(SaveError::OutOfRange {
                what: format!("render {key}"),
                value: f64::from(value),
                allowed: format!("{lo} ..= {hi}"),
            })
        }
    };
    let mut settings = vec![
        count(&settings::WIDTH, view.width)?,
        count(&settings::HEIGHT, view.height)?,
    ];
    if let Some(samples) = view.samples {
        settings.push(count(&settings::SAMPLES, samples)?);
    }
    if let Some(depth) = view.tree_depth {
        settings.push(count(&settings::TREE_DEPTH, depth)?);
    }
    if let Some(stops) = view.exposure {
        let allowed = settings::EXPOSURE.allowed();
        if !allowed.contains(stops) {
            let (lo, hi) = allowed.ends().expect("a closed range");
            return Err(SaveError::OutOfRange {
                what: "render exposure".into(),
                value: stops,
                allowed: format!("{lo} ..= {hi}"),
            });
        }
        settings.push(("exposure", number(stops)));
    }
    match view.mode {
        None => {}
        Some(SavedMode::Slice) => settings.push(("view", "slice".into())),
        Some(SavedMode::Volume {
            retina,
            yaw,
            pitch,
            opacity,
            depth_cue,
        }) => {
            if !yaw.is_finite() {
                return Err(SaveError::NotFinite {
                    what: "the orbit's yaw".into(),
                });
            }
            if !settings::ORBIT_PITCH.contains(pitch) {
                let (lo, hi) = settings::ORBIT_PITCH.ends().expect("an open range");
                return Err(SaveError::OutOfRange {
                    what: "the orbit's pitch".into(),
                    value: pitch,
                    allowed: format!("({}deg, {}deg)", lo.to_degrees(), hi.to_degrees()),
                });
            }
            settings.push(("view", "volume".into()));
            settings.push(count(&settings::RETINA, retina)?);
            let orbit = format!("({}, {})", signed_angle(yaw), signed_angle(pitch));
            settings.push(("orbit", orbit));
            if !settings::OPACITY.allowed().contains(opacity) {
                let (lo, hi) = settings::OPACITY.allowed().ends().expect("a closed range");
                return Err(SaveError::OutOfRange {
                    what: "the volume view's opacity".into(),
                    value: opacity,
                    allowed: format!("{lo} ..= {hi}"),
                });
            }
            settings.push(("opacity", number(opacity)));
            let cue = if depth_cue { "on" } else { "off" };
            settings.push(("depth_cue", cue.into()));
        }
    }
    Ok(settings)
}

/// Where and what to insert into the block at `span` (which ends with its
/// `}`) so that it also sets `entries`: one a line, indented like the
/// block's first member, when the `}` is on a line of its own; else on
/// the brace's line.
fn insert_entries(
    source: &str,
    span: Span,
    members: &[Member],
    entries: &[(&str, String)],
) -> (Range<usize>, String) {
    let close = span.end as usize - 1;
    let line_start = source[..close].rfind('\n').map_or(0, |i| i + 1);
    if source[line_start..close].trim().is_empty() {
        let indent = members
            .iter()
            .find_map(|m| match m {
                Member::Assign { key, .. } => Some(key.span.start as usize),
                _ => None,
            })
            .map(|start| {
                let line = source[..start].rfind('\n').map_or(0, |i| i + 1);
                &source[line..start]
            })
            .filter(|indent| indent.trim().is_empty())
            .unwrap_or("    ");
        let lines = entries
            .iter()
            .map(|(key, value)| format!("{indent}{key} = {value};\n"))
            .collect();
        return (line_start..line_start, lines);
    }
    let spaced = source[..close]
        .chars()
        .next_back()
        .is_some_and(char::is_whitespace);
    let inline: String = entries
        .iter()
        .map(|(key, value)| format!("{key} = {value}; "))
        .collect();
    let text = if spaced { inline } else { format!(" {inline}") };
    (close..close, text)
}

/// A `camera` block for `camera`, every key written out.
fn camera_block(camera: &Camera) -> Result<String, SaveError> {
    let projection = match camera.projection {
        Projection::Perspective { fov } => {
            if !(fov > 0.0 && fov < std::f64::consts::PI) {
                return Err(SaveError::OutOfRange {
                    what: "the camera's fov".into(),
                    value: fov,
                    allowed: "(0, 180deg)".into(),
                });
            }
            format!(
                "    fov  = {};\n    projection = perspective;\n",
                angle(fov)
            )
        }
        Projection::Orthographic { height } => {
            if !(height > 0.0 && height.is_finite()) {
                return Err(SaveError::OutOfRange {
                    what: "the camera's height".into(),
                    value: height,
                    allowed: "(0, inf)".into(),
                });
            }
            format!(
                "    projection = orthographic;\n    height = {};\n",
                number(height)
            )
        }
    };
    Ok(format!(
        "camera {{\n    from = {};\n    to   = {};\n    up   = {};\n    over = {};\n{projection}}}",
        vector(camera.from, "from")?,
        vector(camera.to, "to")?,
        vector(camera.up, "up")?,
        vector(camera.over, "over")?,
    ))
}

fn vector(v: DVec4, key: &str) -> Result<String, SaveError> {
    if !v.is_finite() {
        return Err(SaveError::NotFinite {
            what: format!("the camera's {key}"),
        });
    }
    let [x, y, z, w] = v.to_array().map(number);
    Ok(format!("({x}, {y}, {z}, {w})"))
}

/// `x` (finite) as `.imp4` text that reads back as exactly `x`: Rust's
/// shortest round-trip form, which is the lexer's syntax (digits, an
/// optional fraction, an optional exponent), without a `.0` tail, and a
/// negative number as unary minus. Zero is `0` whatever its sign: the
/// checker folds -0 to 0 anyway.
fn number(x: f64) -> String {
    if x == 0.0 {
        return "0".to_string();
    }
    let digits = format!("{:?}", x.abs());
    let digits = digits.strip_suffix(".0").unwrap_or(&digits);
    if x < 0.0 {
        format!("-{digits}")
    } else {
        digits.to_string()
    }
}

/// A positive angle as `NNdeg` with the fewest decimals that the lexer
/// converts back to exactly `radians`, else in radians.
fn angle(radians: f64) -> String {
    let degrees = radians.to_degrees();
    (0..=15)
        .map(|decimals| format!("{degrees:.decimals$}"))
        .chain([format!("{degrees:?}")])
        // What the lexer does with `NNdeg`.
        .find(|text| text.parse::<f64>().is_ok_and(|d| d.to_radians() == radians))
        .map_or_else(|| number(radians), |text| format!("{text}deg"))
}

/// A finite angle as [`angle`] writes it, negative ones with unary minus.
fn signed_angle(radians: f64) -> String {
    if radians == 0.0 {
        "0".to_string()
    } else if radians < 0.0 {
        format!("-{}", angle(-radians))
    } else {
        angle(radians)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::syntax::lexer::{lex, Token};

    /// The value of `text` as the lexer reads one (unsigned) number.
    fn lexed(text: &str) -> f64 {
        let (tokens, errors) = lex(0, text);
        assert!(errors.is_empty(), "{text}: {errors:?}");
        match tokens.as_slice() {
            [(_, Token::Int(x) | Token::Float(x) | Token::Degrees(x), _)] => *x,
            other => panic!("{text} is not one number: {other:?}"),
        }
    }

    fn reads_back(x: f64) {
        let text = number(x);
        let magnitude = lexed(text.strip_prefix('-').unwrap_or(&text));
        let value = if text.starts_with('-') {
            -magnitude
        } else {
            magnitude
        };
        assert_eq!(value.to_bits(), x.to_bits(), "{x:?} written as {text}");
    }

    #[test]
    fn numbers_read_back_exactly() {
        for x in [
            1.0,
            -1.0,
            0.1,
            -2.5,
            1e-7,
            1.5e-300,
            f64::MIN_POSITIVE,
            5e-324,
            1e16,
            123456789012345680000.0,
            f64::MAX,
            -f64::MAX,
            std::f64::consts::PI,
            1.0 / 3.0,
        ] {
            reads_back(x);
        }
        // Arbitrary finite bit patterns, from a fixed linear congruential sequence.
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        for _ in 0..20_000 {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            let x = f64::from_bits(state);
            if x.is_finite() && x != 0.0 {
                reads_back(x);
            }
        }
        assert_eq!(number(0.0), "0");
        assert_eq!(number(-0.0), "0");
        assert_eq!(number(5.0), "5");
        assert_eq!(number(-0.25), "-0.25");
    }

    #[test]
    fn angles_prefer_degrees_that_read_back() {
        assert_eq!(angle(40f64.to_radians()), "40deg");
        assert_eq!(angle(45f64.to_radians()), "45deg");
        assert_eq!(angle(35.26439f64.to_radians()), "35.26439deg");
        for radians in [0.7, 1e-9, 3.1, 0.123456789] {
            let text = angle(radians);
            assert_eq!(lexed(&text), radians, "{radians} written as {text}");
        }
    }

    #[test]
    fn entries_go_inside_any_layout_of_block() {
        let insert = |source: &str| {
            let (module, errors) = parse(0, source);
            assert!(errors.is_empty());
            let item = &module.items[0];
            let Item::Render { members } = &item.node else {
                panic!("not a render block")
            };
            let entries = [("width", "8".into()), ("height", "6".into())];
            let (range, text) = insert_entries(source, item.span, members, &entries);
            let mut result = source.to_string();
            result.replace_range(range, &text);
            result
        };
        assert_eq!(insert("render {}"), "render { width = 8; height = 6; }");
        assert_eq!(
            insert("render { samples = 3; }"),
            "render { samples = 3; width = 8; height = 6; }"
        );
        assert_eq!(
            insert("render {\n  samples = 3;\n}\n"),
            "render {\n  samples = 3;\n  width = 8;\n  height = 6;\n}\n"
        );
        assert_eq!(
            insert("render {\n}"),
            "render {\n    width = 8;\n    height = 6;\n}"
        );
        assert_eq!(
            insert("render { samples = 3;\n}"),
            "render { samples = 3;\n    width = 8;\n    height = 6;\n}"
        );
    }
}
