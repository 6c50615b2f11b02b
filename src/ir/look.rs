//! The scene's numbers outside its fields: the camera, the lights, each
//! surface's material and rotation, the ambient and background colours,
//! and how the volume view shows its retina (orbit and opacity). Params
//! may drive any of them (an animation turns a surface in the xw-plane by
//! driving its `rotate`), so they are kept as nodes of one small context
//! of constants and params ([`Looks`]) and evaluated for each set of param
//! values into plain numbers ([`Look`]).
//!
//! In: built by the checker, which has checked every constant number and
//! every number at the params' defaults. Out: [`Looks::at`], the look for
//! any param values, or the [`LookError`] that says which rule those
//! values break and where the number was written.
//!
//! What holds: a look never changes a field, so it never rebuilds a
//! 16-tree or the generated shader; backends take it as uniforms. The rules
//! a look must keep are the checker's, written once here: [`Allowed`]
//! ranges, finite vectors, and a camera that is not degenerate
//! ([`Camera::defect`]).

use glam::{DMat4, DVec3, DVec4};

use super::{Camera, Color, Context, Light, Material, NodeId, Projection};
use crate::span::Span;

/// The values a number accepts, for range errors.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum Allowed {
    /// `[lo, hi]`
    Closed(f64, f64),
    /// `(lo, hi)`, shown in degrees when `degrees`.
    Open {
        lo: f64,
        hi: f64,
        degrees: bool,
    },
    AtLeast(f64),
    Above(f64),
    /// Any finite number (an angle that may wind around).
    Finite,
}

impl Allowed {
    /// The two ends of a closed or open range, for messages that spell
    /// them out.
    pub fn ends(self) -> Option<(f64, f64)> {
        match self {
            Allowed::Closed(lo, hi) | Allowed::Open { lo, hi, .. } => Some((lo, hi)),
            _ => None,
        }
    }

    pub fn contains(self, x: f64) -> bool {
        match self {
            Allowed::Closed(lo, hi) => (lo..=hi).contains(&x),
            Allowed::Open { lo, hi, .. } => lo < x && x < hi,
            Allowed::AtLeast(lo) => x >= lo && x.is_finite(),
            Allowed::Above(lo) => x > lo && x.is_finite(),
            Allowed::Finite => x.is_finite(),
        }
    }

    /// `value` as messages show it: in degrees where the range is.
    pub fn show(self, value: f64) -> String {
        match self {
            Allowed::Open { degrees: true, .. } => format!("{} degrees", value.to_degrees()),
            _ => format!("{value}"),
        }
    }
}

impl std::fmt::Display for Allowed {
    /// The range as messages say it: "in [0, 1]", "greater than 0".
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            Allowed::Closed(lo, hi) => write!(f, "in [{lo}, {hi}]"),
            Allowed::Open {
                lo,
                hi,
                degrees: true,
            } => write!(f, "in ({}, {}) degrees", lo.to_degrees(), hi.to_degrees()),
            Allowed::Open { lo, hi, .. } => write!(f, "in ({lo}, {hi})"),
            Allowed::AtLeast(lo) => write!(f, "at least {lo}"),
            Allowed::Above(lo) => write!(f, "greater than {lo}"),
            Allowed::Finite => f.write_str("finite"),
        }
    }
}

/// Why a camera has no frame (docs/language.md section 2).
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum CameraDefect {
    FromEqualsTo,
    UpParallelToView,
    OverInSpanOfViewAndUp,
}

/// A vector's length below which it counts as zero, relative to its scale.
const DEGENERATE: f64 = 1e-9;

impl Camera {
    /// Why `from`, `to`, `up` and `over` do not give a frame, if they do not.
    pub fn defect(&self) -> Option<CameraDefect> {
        let back = self.from - self.to;
        if back.length() <= DEGENERATE * self.from.length().max(self.to.length()).max(1.0) {
            return Some(CameraDefect::FromEqualsTo);
        }
        let b = back.normalize();
        let u = self.up - self.up.dot(b) * b;
        if u.length() <= 1e-6 * self.up.length().max(f64::MIN_POSITIVE) {
            return Some(CameraDefect::UpParallelToView);
        }
        let u = u.normalize();
        let o = self.over - self.over.dot(b) * b - self.over.dot(u) * u;
        if o.length() <= 1e-6 * self.over.length().max(f64::MIN_POSITIVE) {
            return Some(CameraDefect::OverInSpanOfViewAndUp);
        }
        None
    }
}

/// Four numbers and where they were written.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Vec4Nodes {
    pub nodes: [NodeId; 4],
    pub span: Span,
}

#[derive(Copy, Clone, Debug, PartialEq)]
pub enum ProjectionNodes {
    Perspective { fov: NodeId },
    Orthographic { height: NodeId },
}

#[derive(Copy, Clone, Debug, PartialEq)]
pub struct CameraNodes {
    pub from: Vec4Nodes,
    pub to: Vec4Nodes,
    pub up: Vec4Nodes,
    pub over: Vec4Nodes,
    pub projection: ProjectionNodes,
}

impl CameraNodes {
    /// The camera at `values`, every node's value ([`Context::eval_all`]).
    pub fn at(&self, values: &[f64]) -> Camera {
        let vector = |v: &Vec4Nodes| DVec4::from_array(v.nodes.map(|id| values[id.index()]));
        Camera {
            from: vector(&self.from),
            to: vector(&self.to),
            up: vector(&self.up),
            over: vector(&self.over),
            projection: match self.projection {
                ProjectionNodes::Perspective { fov } => Projection::Perspective {
                    fov: values[fov.index()],
                },
                ProjectionNodes::Orthographic { height } => Projection::Orthographic {
                    height: values[height.index()],
                },
            },
        }
    }

    /// Where the vector that `defect` blames was written.
    pub fn span_of(&self, defect: CameraDefect) -> Span {
        match defect {
            CameraDefect::FromEqualsTo => self.to.span,
            CameraDefect::UpParallelToView => self.up.span,
            CameraDefect::OverInSpanOfViewAndUp => self.over.span,
        }
    }
}

#[derive(Copy, Clone, Debug, PartialEq)]
pub enum LightNodes {
    Point {
        position: Vec4Nodes,
        color: [NodeId; 3],
    },
    Directional {
        direction: Vec4Nodes,
        color: [NodeId; 3],
    },
}

/// A Phong material's numbers ([`Material`]).
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub struct MaterialNodes {
    pub ambient: [NodeId; 3],
    pub diffuse: [NodeId; 3],
    pub specular: [NodeId; 3],
    pub ka: NodeId,
    pub kd: NodeId,
    pub ks: NodeId,
    pub shininess: NodeId,
}

/// A rule a param-driven number must keep at every frame.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Rule {
    pub node: NodeId,
    pub span: Span,
    /// The number's name, as range errors say it ("a colour channel").
    pub what: &'static str,
    pub kind: RuleKind,
}

#[derive(Copy, Clone, Debug, PartialEq)]
pub enum RuleKind {
    Range(Allowed),
    Finite,
}

impl Rule {
    /// Whether the number's `value` keeps the rule.
    pub fn check(&self, value: f64) -> Result<(), LookError> {
        match self.kind {
            RuleKind::Range(allowed) if !allowed.contains(value) => Err(LookError::OutOfRange {
                span: self.span,
                what: self.what,
                value,
                allowed,
            }),
            RuleKind::Finite if !value.is_finite() => Err(LookError::NotFinite {
                span: self.span,
                what: self.what,
            }),
            _ => Ok(()),
        }
    }
}

/// Everything outside the fields, as nodes of `context`; see the module doc.
#[derive(Clone, Debug)]
pub struct Looks {
    pub context: Context,
    pub camera: CameraNodes,
    pub lights: Vec<LightNodes>,
    /// One per surface, in scene order.
    pub materials: Vec<MaterialNodes>,
    /// One per surface, column-major: entry `4 c + r` is row r of column c.
    pub rotations: Vec<[NodeId; 16]>,
    pub ambient: [NodeId; 3],
    pub background: [NodeId; 3],
    pub volume: VolumeNodes,
    /// The rules of the numbers that depend on params; constant numbers
    /// were checked once, by the checker.
    pub rules: Vec<Rule>,
}

/// One set of param values' camera, lights, materials and rotations.
#[derive(Clone, Debug, PartialEq)]
pub struct Look {
    pub camera: Camera,
    pub lights: Vec<Light>,
    pub materials: Vec<Material>,
    pub rotations: Vec<DMat4>,
    pub ambient: Color,
    pub background: Color,
    pub volume: VolumeLook,
}

/// How the volume view shows its retina (`render { orbit = (YAW, PITCH);
/// opacity = ...; }`): the orbit camera's angles, in radians, and each hit
/// voxel's opacity.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct VolumeLook {
    pub yaw: f64,
    pub pitch: f64,
    pub opacity: f64,
}

impl Default for VolumeLook {
    /// The documented defaults: (30deg, 20deg) and 0.1.
    fn default() -> Self {
        VolumeLook {
            yaw: 30f64.to_radians(),
            pitch: 20f64.to_radians(),
            opacity: 0.1,
        }
    }
}

/// [`VolumeLook`] as nodes.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct VolumeNodes {
    pub yaw: NodeId,
    pub pitch: NodeId,
    pub opacity: NodeId,
}

/// Why a look cannot be made for some param values; the span is where the
/// offending number was written.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum LookError {
    OutOfRange {
        span: Span,
        what: &'static str,
        value: f64,
        allowed: Allowed,
    },
    NotFinite {
        span: Span,
        what: &'static str,
    },
    DegenerateCamera {
        span: Span,
        defect: CameraDefect,
    },
}

impl LookError {
    /// Where the offending number was written.
    pub fn span(&self) -> Span {
        match *self {
            LookError::OutOfRange { span, .. }
            | LookError::NotFinite { span, .. }
            | LookError::DegenerateCamera { span, .. } => span,
        }
    }
}

impl std::fmt::Display for LookError {
    /// The one-line form; diagnostics render it with its source line.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            LookError::OutOfRange { what, value, .. } => {
                write!(f, "{what} is out of range ({value})")
            }
            LookError::NotFinite { what, .. } => write!(f, "{what} is not finite"),
            LookError::DegenerateCamera { .. } => f.write_str("the camera is degenerate"),
        }
    }
}

impl Looks {
    /// The look at `params` (indexed by [`super::ParamId`]).
    pub fn at(&self, params: &[f64]) -> Result<Look, LookError> {
        let values = self.context.eval_all(params);
        let number = |id: NodeId| values[id.index()];
        for rule in &self.rules {
            rule.check(number(rule.node))?;
        }
        let vec4 = |v: &Vec4Nodes| DVec4::from_array(v.nodes.map(number));
        let color = |c: &[NodeId; 3]| DVec3::from_array(c.map(number));
        let camera = self.camera.at(&values);
        if let Some(defect) = camera.defect() {
            let span = self.camera.span_of(defect);
            return Err(LookError::DegenerateCamera { span, defect });
        }
        Ok(Look {
            camera,
            lights: self
                .lights
                .iter()
                .map(|light| match light {
                    LightNodes::Point { position, color: c } => Light::Point {
                        position: vec4(position),
                        color: color(c),
                    },
                    LightNodes::Directional {
                        direction,
                        color: c,
                    } => Light::Directional {
                        direction: vec4(direction),
                        color: color(c),
                    },
                })
                .collect(),
            materials: self
                .materials
                .iter()
                .map(|m| Material {
                    ambient: color(&m.ambient),
                    diffuse: color(&m.diffuse),
                    specular: color(&m.specular),
                    ka: number(m.ka),
                    kd: number(m.kd),
                    ks: number(m.ks),
                    shininess: number(m.shininess),
                })
                .collect(),
            rotations: self
                .rotations
                .iter()
                .map(|m| DMat4::from_cols_array(&m.map(number)))
                .collect(),
            ambient: color(&self.ambient),
            background: color(&self.background),
            volume: VolumeLook {
                yaw: number(self.volume.yaw),
                pitch: number(self.volume.pitch),
                opacity: number(self.volume.opacity),
            },
        })
    }
}
