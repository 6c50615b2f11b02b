//! The settings table: every setting of the `camera { }` and `render { }`
//! blocks, once, with its name, kind, limits, default, whether params may
//! drive it, the `imp4c` flag that overrides it and its one-line doc.
//!
//! In: nothing; it is data. Out: [`CAMERA`] and [`RENDER`], read by the
//! checker (keys, limits, defaults, words), `render::Overrides` (the flags,
//! the viewer, and the Python and JavaScript front ends set settings by
//! name through [`Setting::parse`]), `imp4 info`, and the tables of
//! docs/language.md sections 11 and 13, which [`markdown_table`] writes and
//! a test holds to the file.
//!
//! What holds: adding a setting is one entry here plus its use in the
//! renderer; the typed defaults of [`crate::ir::RenderSettings`] and the
//! checker's `MAX_*` limits are read from the entries at compile time, so
//! they cannot drift from what the docs and the flags say.

use std::borrow::Cow;

use super::look::Allowed;

/// The block a setting is written in.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Block {
    Camera,
    Render,
}

/// What a setting's value is, and which values it accepts.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum Kind {
    /// A whole number in `min ..= max`, a compile-time constant.
    Integer { min: u32, max: u32 },
    /// A number in `allowed` (an angle when `allowed` shows degrees).
    Number(Allowed),
    /// One of these bare words.
    Words(&'static [&'static str]),
    /// A linear RGB colour, each channel in [0, 1].
    Color,
    /// A colour, or the word `off`.
    Highlight,
    /// `(YAW, PITCH)`: any finite yaw, a pitch in (-90°, 90°).
    Orbit,
    /// A vec4.
    Vector,
}

/// A setting's default as written in a scene.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum Default {
    /// The setting must be given.
    Required,
    Integer(u32),
    Number(f64),
    /// An angle, in degrees.
    Degrees(f64),
    Word(&'static str),
    Color([f64; 3]),
    /// No colour: the word `off`.
    Off,
    /// An orbit's (yaw, pitch), in degrees.
    Orbit(f64, f64),
    Vector([f64; 4]),
}

/// One setting; see the module doc.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Setting {
    pub name: &'static str,
    pub block: Block,
    pub kind: Kind,
    pub default: Default,
    /// Whether params may drive it (section 9): it is part of the look,
    /// evaluated for every set of param values.
    pub driven: bool,
    /// The `imp4c` flag that overrides it, without its dashes.
    pub flag: Option<&'static str>,
    /// One line for the docs' table and the flag's help.
    pub doc: &'static str,
}

impl Setting {
    /// The inclusive limits of an integer setting (a compile-time error
    /// for any other kind).
    pub const fn limits(&self) -> (u32, u32) {
        match self.kind {
            Kind::Integer { min, max } => (min, max),
            _ => panic!("not an integer setting"),
        }
    }

    /// The largest value of an integer setting.
    pub const fn max(&self) -> u32 {
        self.limits().1
    }

    /// The default of an integer setting.
    pub const fn default_integer(&self) -> u32 {
        match self.default {
            Default::Integer(n) => n,
            _ => panic!("no integer default"),
        }
    }

    /// The default of a number setting (an angle's in radians).
    pub fn default_number(&self) -> f64 {
        match self.default {
            Default::Number(x) => x,
            Default::Degrees(x) => x.to_radians(),
            _ => panic!("no number default"),
        }
    }

    /// The range of a number setting.
    pub const fn allowed(&self) -> Allowed {
        match self.kind {
            Kind::Number(allowed) => allowed,
            _ => panic!("not a number setting"),
        }
    }

    /// The words of a word setting.
    pub const fn words(&self) -> &'static [&'static str] {
        match self.kind {
            Kind::Words(words) => words,
            _ => panic!("not a word setting"),
        }
    }

    /// The default word of a word setting.
    pub const fn default_word(&self) -> &'static str {
        match self.default {
            Default::Word(word) => word,
            _ => panic!("no word default"),
        }
    }

    /// The default colour of a colour or highlight setting (`None`: off).
    pub fn default_color(&self) -> Option<glam::DVec3> {
        match self.default {
            Default::Color(c) => Some(glam::DVec3::from_array(c)),
            Default::Off => None,
            _ => panic!("no colour default"),
        }
    }

    /// The value `input` gives this setting, or why it gives none, in the
    /// checker's words: what the front ends that set a setting by name
    /// (Python's keyword arguments, the page's calls) report.
    pub fn parse(&self, input: &Input) -> Result<Parsed, SettingError> {
        let error = |problem| SettingError {
            setting: self.name.into(),
            problem,
        };
        match (self.kind, input) {
            (Kind::Integer { min, max }, Input::Number(x)) => {
                let allowed = Allowed::Closed(f64::from(min), f64::from(max));
                if !allowed.contains(*x) {
                    Err(error(Problem::OutOfRange { value: *x, allowed }))
                } else if x.fract() != 0.0 {
                    Err(error(Problem::NotInteger { value: *x }))
                } else {
                    Ok(Parsed::Integer(*x as u32))
                }
            }
            (Kind::Number(allowed), Input::Number(x)) => match allowed.contains(*x) {
                true => Ok(Parsed::Number(*x)),
                false => Err(error(Problem::OutOfRange { value: *x, allowed })),
            },
            (Kind::Words(words), Input::Word(word)) => match words.iter().find(|w| *w == word) {
                Some(word) => Ok(Parsed::Word(word)),
                None => Err(error(Problem::UnknownWord {
                    word: word.clone(),
                    options: words,
                })),
            },
            // Each half of the pair is named as the checker names it.
            (Kind::Orbit, Input::Pair(yaw, pitch)) => {
                let half = |setting: &'static str, value, allowed| SettingError {
                    setting: setting.into(),
                    problem: Problem::OutOfRange { value, allowed },
                };
                if !yaw.is_finite() {
                    Err(half("the orbit's yaw", *yaw, Allowed::Finite))
                } else if !ORBIT_PITCH.contains(*pitch) {
                    Err(half("the orbit's pitch", *pitch, ORBIT_PITCH))
                } else {
                    Ok(Parsed::Orbit(*yaw, *pitch))
                }
            }
            _ => Err(error(Problem::WrongKind { kind: self.kind })),
        }
    }

    /// The help of the flag that overrides it.
    pub fn flag_help(&self) -> String {
        format!(
            "{}, instead of the scene's `{}` [default: {}]",
            self.doc,
            self.name,
            self.default_text()
        )
    }

    /// The limits column of the docs' table.
    fn limits_text(&self) -> String {
        match self.kind {
            Kind::Integer { min, max } => format!("{min} ..= {max}"),
            Kind::Number(allowed) => allowed.to_string(),
            Kind::Words(words) => code_list(words),
            Kind::Color | Kind::Highlight => "colour".to_string(),
            Kind::Orbit => "yaw finite, pitch in (-90°, 90°)".to_string(),
            Kind::Vector => String::new(),
        }
    }

    /// The default column of the docs' table.
    fn default_text(&self) -> String {
        let number = |x: f64| format!("{x}");
        match self.default {
            Default::Required => "required".to_string(),
            Default::Integer(n) => n.to_string(),
            Default::Number(x) => number(x),
            Default::Degrees(x) => format!("{}deg", number(x)),
            Default::Word(word) => format!("`{word}`"),
            Default::Color(c) => format!("rgb({}, {}, {})", c[0], c[1], c[2]),
            Default::Off => "`off`".to_string(),
            Default::Orbit(yaw, pitch) => format!("({yaw}deg, {pitch}deg)"),
            Default::Vector(v) => format!("({}, {}, {}, {})", v[0], v[1], v[2], v[3]),
        }
    }
}

/// The orbit pitch's range: short of straight up or down.
pub const ORBIT_PITCH: Allowed = Allowed::Open {
    lo: -std::f64::consts::FRAC_PI_2,
    hi: std::f64::consts::FRAC_PI_2,
    degrees: true,
};

/// A value given to a setting by name, before [`Setting::parse`] checks it.
#[derive(Clone, Debug, PartialEq)]
pub enum Input {
    Number(f64),
    Word(String),
    /// An orbit's (yaw, pitch), in radians.
    Pair(f64, f64),
}

/// A value [`Setting::parse`] accepted.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum Parsed {
    Integer(u32),
    Number(f64),
    Word(&'static str),
    Orbit(f64, f64),
}

/// Why a value does not fit a setting.
#[derive(Clone, Debug, PartialEq)]
pub struct SettingError {
    /// What is set, as the checker names it: the setting, or a part of it.
    pub setting: Cow<'static, str>,
    pub problem: Problem,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Problem {
    OutOfRange {
        value: f64,
        allowed: Allowed,
    },
    NotInteger {
        value: f64,
    },
    UnknownWord {
        word: String,
        options: &'static [&'static str],
    },
    /// A number for a word setting, or the like.
    WrongKind {
        kind: Kind,
    },
    /// No setting of that name can be set so.
    Unknown {
        name: String,
        known: Vec<&'static str>,
    },
}

impl std::fmt::Display for SettingError {
    /// The checker's message, with its hint after a semicolon.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let name = &self.setting;
        match &self.problem {
            Problem::OutOfRange { value, allowed } => write!(
                f,
                "{name} must be {allowed}; this is {}",
                allowed.show(*value)
            ),
            Problem::NotInteger { value } => {
                write!(f, "{name} must be a whole number; this is {value}")
            }
            Problem::UnknownWord { word, options } => {
                write!(f, "unknown {name} `{word}`; one of {}", code_list(options))
            }
            Problem::WrongKind { kind } => write!(f, "{name} must be {}", kind_text(*kind)),
            Problem::Unknown { name, known } => {
                write!(f, "unknown setting `{name}`; one of {}", code_list(known))
            }
        }
    }
}

impl std::error::Error for SettingError {}

fn kind_text(kind: Kind) -> &'static str {
    match kind {
        Kind::Integer { .. } => "a whole number",
        Kind::Number(_) => "a number",
        Kind::Words(_) => "a word",
        Kind::Color => "a colour",
        Kind::Highlight => "a colour or `off`",
        Kind::Orbit => "a pair (yaw, pitch)",
        Kind::Vector => "a vec4",
    }
}

fn code_list(words: &[&str]) -> String {
    let quoted: Vec<String> = words.iter().map(|w| format!("`{w}`")).collect();
    quoted.join(", ")
}

pub const FROM: Setting = Setting {
    name: "from",
    block: Block::Camera,
    kind: Kind::Vector,
    default: Default::Required,
    driven: true,
    flag: None,
    doc: "the eye, a vec4",
};
pub const TO: Setting = Setting {
    name: "to",
    block: Block::Camera,
    kind: Kind::Vector,
    default: Default::Required,
    driven: true,
    flag: None,
    doc: "the point looked at, a vec4; not `from`",
};
pub const UP: Setting = Setting {
    name: "up",
    block: Block::Camera,
    kind: Kind::Vector,
    default: Default::Vector([0.0, 1.0, 0.0, 0.0]),
    driven: true,
    flag: None,
    doc: "towards the image's top; not parallel to to - from",
};
pub const OVER: Setting = Setting {
    name: "over",
    block: Block::Camera,
    kind: Kind::Vector,
    default: Default::Vector([0.0, 0.0, 1.0, 0.0]),
    driven: true,
    flag: None,
    doc: "the direction cut away (normal of the picture's hyperplane); not in the span of to - from and up",
};
pub const FOV: Setting = Setting {
    name: "fov",
    block: Block::Camera,
    kind: Kind::Number(Allowed::Open {
        lo: 0.0,
        hi: std::f64::consts::PI,
        degrees: true,
    }),
    default: Default::Degrees(45.0),
    driven: true,
    flag: None,
    doc: "full vertical angle (perspective)",
};
pub const PROJECTION: Setting = Setting {
    name: "projection",
    block: Block::Camera,
    kind: Kind::Words(&["perspective", "orthographic"]),
    default: Default::Word("perspective"),
    driven: false,
    flag: None,
    doc: "`perspective` or `orthographic`",
};
pub const CAMERA_HEIGHT: Setting = Setting {
    name: "height",
    block: Block::Camera,
    kind: Kind::Number(Allowed::Above(0.0)),
    default: Default::Number(4.0),
    driven: true,
    flag: None,
    doc: "the image's vertical extent in world units (orthographic only)",
};

pub const WIDTH: Setting = Setting {
    name: "width",
    block: Block::Render,
    kind: Kind::Integer { min: 1, max: 16384 },
    default: Default::Integer(800),
    driven: false,
    flag: Some("width"),
    doc: "image width in pixels",
};
pub const HEIGHT: Setting = Setting {
    name: "height",
    block: Block::Render,
    kind: Kind::Integer { min: 1, max: 16384 },
    default: Default::Integer(600),
    driven: false,
    flag: Some("height"),
    doc: "image height in pixels",
};
pub const AMBIENT: Setting = Setting {
    name: "ambient",
    block: Block::Render,
    kind: Kind::Color,
    default: Default::Color([0.1, 0.1, 0.1]),
    driven: true,
    flag: None,
    doc: "Ia, the global ambient light",
};
pub const BACKGROUND: Setting = Setting {
    name: "background",
    block: Block::Render,
    kind: Kind::Color,
    default: Default::Color([0.0, 0.0, 0.0]),
    driven: true,
    flag: None,
    doc: "colour of rays that hit nothing",
};
pub const TREE_DEPTH: Setting = Setting {
    name: "tree_depth",
    block: Block::Render,
    kind: Kind::Integer { min: 0, max: 10 },
    default: Default::Integer(5),
    driven: false,
    flag: Some("tree-depth"),
    doc: "depth of the 16-tree; 0 means one leaf, i.e. plain sampling of the whole domain",
};
pub const SAMPLES: Setting = Setting {
    name: "samples",
    block: Block::Render,
    kind: Kind::Integer {
        min: 1,
        max: 100_000,
    },
    default: Default::Integer(64),
    driven: false,
    flag: Some("samples"),
    doc: "point samples per ray for the sign-change search",
};
pub const BISECTION: Setting = Setting {
    name: "bisection",
    block: Block::Render,
    kind: Kind::Integer { min: 0, max: 64 },
    default: Default::Integer(20),
    driven: false,
    flag: None,
    doc: "the most refinement steps of a root, each one evaluation of F (false position with the Anderson-Björck rule, halving where that is slower, docs/method.md section 4.3)",
};
pub const ROOTS: Setting = Setting {
    name: "roots",
    block: Block::Render,
    kind: Kind::Words(&["sampled", "certified"]),
    default: Default::Word("sampled"),
    driven: false,
    flag: Some("roots"),
    doc: "how a ray finds roots: `sampled`, a sign change between two neighbouring samples, or `certified`, interval arithmetic over each sample interval, which misses no part however thin and draws a tangency or an unresolvable part as a hit (it may be a false hit, never a miss)",
};
pub const SILHOUETTE: Setting = Setting {
    name: "silhouette",
    block: Block::Render,
    kind: Kind::Highlight,
    default: Default::Color([0.0, 0.0, 0.0]),
    driven: false,
    flag: None,
    doc: "highlight colour of the silhouette, or `off`",
};
pub const BOUNDARY: Setting = Setting {
    name: "boundary",
    block: Block::Render,
    kind: Kind::Highlight,
    default: Default::Color([1.0, 0.85, 0.3]),
    driven: false,
    flag: None,
    doc: "highlight colour where the domain clips M, or `off`",
};
pub const EXPOSURE: Setting = Setting {
    name: "exposure",
    block: Block::Render,
    kind: Kind::Number(Allowed::Closed(-16.0, 16.0)),
    default: Default::Number(0.0),
    driven: false,
    flag: Some("exposure"),
    doc: "the picture's exposure in stops: each linear colour is scaled by 2^exposure before it is written (1 doubles the light, -1 halves it)",
};
pub const VIEW: Setting = Setting {
    name: "view",
    block: Block::Render,
    kind: Kind::Words(&["slice", "volume"]),
    default: Default::Word("slice"),
    driven: false,
    flag: Some("view"),
    doc: "what the picture shows: `slice`, the cross-section M ∩ H, or `volume`, all of M through a 3D retina (section 2, \"The volume view\")",
};
pub const RETINA: Setting = Setting {
    name: "retina",
    block: Block::Render,
    kind: Kind::Integer { min: 1, max: 512 },
    default: Default::Integer(128),
    driven: false,
    flag: Some("retina"),
    doc: "the volume view's retina side N: N^3 voxels",
};
pub const ORBIT: Setting = Setting {
    name: "orbit",
    block: Block::Render,
    kind: Kind::Orbit,
    default: Default::Orbit(30.0, 20.0),
    driven: true,
    flag: Some("orbit"),
    doc: "the volume view's orbit camera, `(YAW, PITCH)`",
};
pub const OPACITY: Setting = Setting {
    name: "opacity",
    block: Block::Render,
    kind: Kind::Number(Allowed::Closed(0.0, 1.0)),
    default: Default::Number(0.1),
    driven: true,
    flag: Some("opacity"),
    doc: "each hit voxel's opacity in the volume view, per voxel side crossed",
};
pub const DEPTH_CUE: Setting = Setting {
    name: "depth_cue",
    block: Block::Render,
    kind: Kind::Words(&["on", "off"]),
    default: Default::Word("off"),
    driven: false,
    flag: Some("depth-cue"),
    doc: "`on` tints each voxel of the volume view by its place along over', blue-grey at s = -1 to amber at s = 1",
};

/// The `camera { }` settings, in the docs' order.
pub const CAMERA: &[Setting] = &[FROM, TO, UP, OVER, FOV, PROJECTION, CAMERA_HEIGHT];

/// The `render { }` settings, in the order the docs and `imp4 info` show
/// them.
pub const RENDER: &[Setting] = &[
    WIDTH, HEIGHT, TREE_DEPTH, SAMPLES, BISECTION, ROOTS, SILHOUETTE, BOUNDARY, AMBIENT,
    BACKGROUND, EXPOSURE, VIEW, RETINA, DEPTH_CUE, ORBIT, OPACITY,
];

/// The settings of `block`.
pub fn of(block: Block) -> &'static [Setting] {
    match block {
        Block::Camera => CAMERA,
        Block::Render => RENDER,
    }
}

/// The keys of `block`, for the checker's unknown-key errors.
pub fn keys(block: Block) -> Vec<&'static str> {
    of(block).iter().map(|s| s.name).collect()
}

/// The render setting that the flag `--flag` overrides.
pub fn by_flag(flag: &str) -> Option<&'static Setting> {
    RENDER.iter().find(|s| s.flag == Some(flag))
}

/// The render setting `name` that a front end may set (one with a flag),
/// or the error that lists those.
pub fn overridable(name: &str) -> Result<&'static Setting, SettingError> {
    let settable = || RENDER.iter().filter(|s| s.flag.is_some());
    settable()
        .find(|s| s.name == name)
        .ok_or_else(|| SettingError {
            setting: "setting".into(),
            problem: Problem::Unknown {
                name: name.to_string(),
                known: settable().map(|s| s.name).collect(),
            },
        })
}

/// The table of `block` as docs/language.md shows it.
pub fn markdown_table(block: Block) -> String {
    let mut out = String::from(
        "| Key | Meaning | Default | Limits | Params | Flag |\n|---|---|---|---|---|---|\n",
    );
    for s in of(block) {
        let flag = s.flag.map_or(String::new(), |f| format!("`--{f}`"));
        let driven = if s.driven { "yes" } else { "no" };
        out += &format!(
            "| `{}` | {} | {} | {} | {driven} | {flag} |\n",
            s.name,
            s.doc,
            s.default_text(),
            s.limits_text()
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_within_a_block_and_flags_overall() {
        for block in [Block::Camera, Block::Render] {
            let mut names = keys(block);
            names.sort_unstable();
            names.dedup();
            assert_eq!(names.len(), of(block).len(), "{block:?}");
        }
        let mut flags: Vec<_> = RENDER.iter().filter_map(|s| s.flag).collect();
        let count = flags.len();
        flags.sort_unstable();
        flags.dedup();
        assert_eq!(flags.len(), count);
    }

    #[test]
    fn every_default_is_a_value_the_setting_accepts() {
        for s in CAMERA.iter().chain(RENDER) {
            let accepted = match (s.kind, s.default) {
                (_, Default::Required) => true,
                (Kind::Integer { min, max }, Default::Integer(n)) => (min..=max).contains(&n),
                (Kind::Number(allowed), Default::Number(x)) => allowed.contains(x),
                (Kind::Number(allowed), Default::Degrees(x)) => allowed.contains(x.to_radians()),
                (Kind::Words(words), Default::Word(w)) => words.contains(&w),
                (Kind::Color | Kind::Highlight, Default::Color(c)) => {
                    c.iter().all(|x| (0.0..=1.0).contains(x))
                }
                (Kind::Highlight, Default::Off) => true,
                (Kind::Orbit, Default::Orbit(yaw, pitch)) => s
                    .parse(&Input::Pair(yaw.to_radians(), pitch.to_radians()))
                    .is_ok(),
                (Kind::Vector, Default::Vector(_)) => true,
                _ => false,
            };
            assert!(accepted, "{}'s default {:?}", s.name, s.default);
        }
    }

    #[test]
    fn parse_says_what_the_checker_says() {
        let error = RETINA.parse(&Input::Number(0.0)).unwrap_err();
        assert_eq!(error.to_string(), "retina must be in [1, 512]; this is 0");
        let error = SAMPLES.parse(&Input::Number(2.5)).unwrap_err();
        assert_eq!(
            error.to_string(),
            "samples must be a whole number; this is 2.5"
        );
        let error = ROOTS.parse(&Input::Word("sure".into())).unwrap_err();
        assert_eq!(
            error.to_string(),
            "unknown roots `sure`; one of `sampled`, `certified`"
        );
        let error = ORBIT.parse(&Input::Pair(0.0, 2.0)).unwrap_err();
        assert_eq!(
            error.to_string(),
            "the orbit's pitch must be in (-90, 90) degrees; this is 114.59155902616465 degrees"
        );
        assert_eq!(OPACITY.parse(&Input::Number(0.5)), Ok(Parsed::Number(0.5)));
        assert_eq!(
            overridable("bisection").unwrap_err().to_string(),
            "unknown setting `bisection`; one of `width`, `height`, `tree_depth`, `samples`, \
             `roots`, `exposure`, `view`, `retina`, `depth_cue`, `orbit`, `opacity`"
        );
    }
}
