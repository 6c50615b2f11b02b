//! Scene items (surfaces, camera, lights, render settings) into the IR.

use glam::{DMat4, DVec3, DVec4};

use crate::ir::{
    Axis, CameraNodes, Color, Field, LightNodes, Looks, Material, MaterialNodes, NodeId,
    ProjectionNodes, RenderSettings, Roots, Rule, RuleKind, Scene, Surface, Vec4Nodes, ViewMode,
    VolumeLook, VolumeNodes,
};
use crate::span::Span;
use crate::syntax::ast::{Expr, ExprKind, Ident, Item, Member};

use super::constant::{material_nodes, Constant};
use super::error::{Allowed, CheckError};
use super::eval::{Frame, Mode};
use super::value::{Type, Value};
use super::{suggest, Checker, LoadedModule};

const SURFACE_KEYS: &[&str] = &["f", "domain", "material", "rotate"];
const CAMERA_KEYS: &[&str] = &["from", "to", "up", "over", "fov", "projection", "height"];
const POINT_LIGHT_KEYS: &[&str] = &["position", "color"];
const DIRECTIONAL_LIGHT_KEYS: &[&str] = &["direction", "color"];
const LIGHT_KINDS: &[&str] = &["point", "directional"];
const RENDER_KEYS: &[&str] = &[
    "width",
    "height",
    "ambient",
    "background",
    "tree_depth",
    "samples",
    "bisection",
    "roots",
    "silhouette",
    "boundary",
    "view",
    "retina",
    "orbit",
    "opacity",
    "depth_cue",
];
const PROJECTIONS: &[&str] = &["perspective", "orthographic"];
const ROOT_MODES: &[&str] = &["sampled", "certified"];
const HIGHLIGHT_WORDS: &[&str] = &["off"];
const VIEW_MODES: &[&str] = &["slice", "volume"];
const SWITCH_WORDS: &[&str] = &["on", "off"];

/// The largest image side.
pub const MAX_IMAGE_SIDE: u32 = 16384;
/// The deepest 16-tree a scene may ask for: the tree's own limit.
pub const MAX_TREE_DEPTH: u32 = crate::tree16::MAX_DEPTH;
pub const MAX_SAMPLES: u32 = 100_000;
pub const MAX_BISECTION: u32 = 64;
/// The largest retina side: 512^3 voxels, 2 GiB of colours and depths.
pub const MAX_RETINA: u32 = 512;

impl Default for RenderSettings {
    /// The documented defaults of an empty `render { }`.
    fn default() -> Self {
        RenderSettings {
            width: 800,
            height: 600,
            tree_depth: 5,
            samples: 64,
            bisection: 20,
            roots: Roots::Sampled,
            view: ViewMode::Slice,
            retina: 128,
            depth_cue: false,
            silhouette: Some(DVec3::ZERO),
            boundary: Some(DVec3::new(1.0, 0.85, 0.3)),
        }
    }
}

/// The documented defaults of an empty `render { }`'s colours.
const DEFAULT_AMBIENT: Color = DVec3::splat(0.1);
const DEFAULT_BACKGROUND: Color = DVec3::ZERO;

/// A surface's look: its material and rotation.
type SurfaceLook = (MaterialNodes, [NodeId; 16]);

/// A `render` block: the settings, and its numbers that params may drive.
struct RenderBlock {
    settings: RenderSettings,
    ambient: [NodeId; 3],
    background: [NodeId; 3],
    volume: VolumeNodes,
}

impl<'a> Checker<'a> {
    /// Evaluates the root file's scene items; `None` when something essential
    /// is missing, or when the file is a library: definitions and no scene item.
    pub(super) fn scene(&mut self, modules: &'a [LoadedModule]) -> Option<Scene> {
        let root = modules.last()?;
        let file_start = Span::new(root.file, 0, 0);
        let mut surfaces = Vec::new();
        let mut camera: Option<(Span, Option<CameraNodes>)> = None;
        let mut render: Option<(Span, RenderBlock)> = None;
        let mut lights = Vec::new();
        let mut surface_names: Vec<&'a Ident> = Vec::new();
        for item in &root.module.items {
            let span = item.span;
            match &item.node {
                Item::Surface { name, members } => {
                    if let Some(first) = surface_names.iter().find(|n| n.node == name.node) {
                        self.errors.push(CheckError::Duplicate {
                            span: name.span,
                            what: "surface",
                            name: name.node.clone(),
                            first: first.span,
                        });
                    }
                    surface_names.push(name);
                    surfaces.push(self.surface(name, members, span));
                }
                Item::Camera { members } => {
                    let built = self.camera(members, span);
                    self.single(&mut camera, "camera", span, built);
                }
                Item::Render { members } => {
                    let built = self.render(members);
                    self.single(&mut render, "render", span, built);
                }
                Item::Light { kind, members } => lights.push(self.light(kind, members)),
                _ => {}
            }
        }
        let is_library = surfaces.is_empty()
            && camera.is_none()
            && render.is_none()
            && lights.is_empty()
            && root
                .module
                .items
                .iter()
                .any(|i| !matches!(i.node, Item::Error));
        if is_library {
            return None;
        }
        // An item lost to a syntax error may be the missing one: that error
        // is reported already, and "no surface" would only mislead.
        let lost_items = root
            .module
            .items
            .iter()
            .any(|i| matches!(i.node, Item::Error));
        if surfaces.is_empty() && !lost_items {
            self.errors.push(CheckError::MissingItem {
                span: file_start,
                what: "surface",
            });
        }
        if camera.is_none() && !lost_items {
            self.errors.push(CheckError::MissingItem {
                span: file_start,
                what: "camera",
            });
        }
        if lights.is_empty() && !lost_items {
            self.errors.push(CheckError::NoLights { span: file_start });
        }
        // The param-driven numbers' rules, at the defaults; the constant
        // ones were checked as they were evaluated.
        let defaults: Vec<f64> = self.params.iter().map(|p| p.default).collect();
        let values = self.look.ctx.eval_all(&defaults);
        let broken: Vec<CheckError> = self
            .look
            .rules
            .iter()
            .filter_map(|rule| rule.check(values[rule.node.index()]).err())
            .map(CheckError::from)
            .collect();
        if !broken.is_empty() {
            self.errors.extend(broken);
            return None;
        }
        let render = match render {
            Some((_, block)) => block,
            None => self.render(&[]),
        };
        let (surfaces, surface_looks): (Vec<Surface>, Vec<SurfaceLook>) = surfaces
            .into_iter()
            .collect::<Option<Vec<_>>>()?
            .into_iter()
            .unzip();
        let (materials, rotations) = surface_looks.into_iter().unzip();
        let camera = camera?.1?;
        let lights = lights.into_iter().collect::<Option<Vec<_>>>()?;
        let frame = std::mem::replace(&mut self.look, Frame::new(Mode::Look));
        let looks = Looks {
            context: frame.ctx,
            camera,
            lights,
            materials,
            rotations,
            ambient: render.ambient,
            background: render.background,
            volume: render.volume,
            rules: frame.rules,
        };
        Some(Scene {
            params: std::mem::take(&mut self.params),
            surfaces,
            looks,
            render: render.settings,
        })
    }

    /// Evaluates a number of the scene's look (see [`Mode::Look`]): a
    /// value of type `ty` whose numbers params may drive.
    fn look_value(&mut self, expr: &'a Expr, ty: Type) -> Option<Value> {
        let mut frame = std::mem::replace(&mut self.look, Frame::new(Mode::Look));
        let value = self.eval(&mut frame, expr);
        // The nodes the last expression built are counted here.
        let stop = self.step(&mut frame, expr.span);
        self.look = frame;
        if stop {
            return None;
        }
        match value {
            Value::Poison => None,
            value if value.ty() == Some(ty) => Some(value),
            other => {
                self.mismatch(expr.span, ty, &other);
                None
            }
        }
    }

    /// A look number that must lie in `allowed`.
    fn look_number(
        &mut self,
        expr: &'a Expr,
        what: &'static str,
        allowed: Allowed,
    ) -> Option<NodeId> {
        let mut frame = std::mem::replace(&mut self.look, Frame::new(Mode::Look));
        let number = self.bounded(&mut frame, expr, what, allowed);
        let stop = self.step(&mut frame, expr.span);
        self.look = frame;
        number.filter(|_| !stop)
    }

    /// Reports a required key as missing, unless a member of the block
    /// failed to parse: that member may be the key, and the syntax error
    /// is already reported.
    fn missing_key(
        &mut self,
        members: &[Member],
        span: Span,
        block: &'static str,
        key: &'static str,
    ) {
        if !members.iter().any(|m| matches!(m, Member::Error)) {
            self.errors
                .push(CheckError::MissingKey { span, block, key });
        }
    }

    /// Keeps the first of an item that may appear once, reporting the others.
    fn single<T>(
        &mut self,
        slot: &mut Option<(Span, T)>,
        what: &'static str,
        span: Span,
        value: T,
    ) {
        match slot {
            Some((first, _)) => self.errors.push(CheckError::Duplicate {
                span,
                what,
                name: what.to_string(),
                first: *first,
            }),
            None => *slot = Some((span, value)),
        }
    }

    fn surface(
        &mut self,
        name: &'a Ident,
        members: &'a [Member],
        span: Span,
    ) -> Option<(Surface, SurfaceLook)> {
        let mut field_def = None;
        // The first `f` member, of either form: every later one is a duplicate.
        let mut first_f: Option<&Ident> = None;
        for member in members {
            let key = match member {
                Member::Function { name, .. } => name,
                Member::Assign { key, .. } => key,
                Member::Error => continue,
            };
            if key.node != "f" {
                continue;
            }
            if let Some(first) = first_f {
                self.errors.push(CheckError::Duplicate {
                    span: key.span,
                    what: "key",
                    name: key.node.clone(),
                    first: first.span,
                });
                continue;
            }
            first_f = Some(key);
            match member {
                Member::Function {
                    name: f,
                    args,
                    body,
                } => {
                    if args.len() == 1 || args.len() == 4 {
                        field_def = Some((f, args, body));
                    } else {
                        self.errors.push(CheckError::BadFieldSignature {
                            span: f.span,
                            found: args.len(),
                        });
                    }
                }
                _ => {
                    self.errors.push(CheckError::BadFieldSignature {
                        span: key.span,
                        found: 0,
                    });
                }
            }
        }
        let settings = members.iter().filter(|m| match m {
            Member::Function { name, .. } => name.node != "f",
            Member::Assign { key, .. } => key.node != "f",
            Member::Error => false,
        });
        let ctx = &mut self.look.ctx;
        let mut material = material_nodes(ctx, &Material::default());
        let mut rotate = DMat4::IDENTITY.to_cols_array().map(|x| ctx.constant(x));
        let mut domain = None;
        for (key, value) in self.assignments(settings, "surface", SURFACE_KEYS) {
            match key.node.as_str() {
                "domain" => domain = self.setting(value, "a domain", Type::Box),
                "material" => {
                    if let Some(Value::Material(m)) = self.look_value(value, Type::Material) {
                        material = m;
                    }
                }
                _ => {
                    if let Some(Value::Rotation(m)) = self.look_value(value, Type::Rotation) {
                        rotate = m;
                    }
                }
            }
        }
        let field = match field_def {
            Some((_, args, body)) => self.field(args, body),
            None => {
                self.missing_key(members, name.span, "surface", "f");
                None
            }
        };
        let domain = match domain {
            Some(Constant::Box(d)) => Some(d),
            Some(_) => None,
            None => {
                if members
                    .iter()
                    .all(|m| !matches!(m, Member::Assign { key, .. } if key.node == "domain"))
                {
                    self.missing_key(members, name.span, "surface", "domain");
                }
                None
            }
        };
        let surface = Surface {
            name: name.node.clone(),
            field: field?,
            domain: domain?,
            span,
        };
        Some((surface, (material, rotate)))
    }

    /// `f(x, y, z, w) = body` or `f(p) = body`.
    fn field(&mut self, args: &'a [Ident], body: &'a Expr) -> Option<Field> {
        let mut frame = Frame::new(Mode::Field);
        let axes = Axis::ALL.map(|axis| frame.ctx.var(axis));
        if let [p] = args {
            frame.bind(&p.node, Value::Vec4(axes));
        } else {
            for (i, arg) in args.iter().enumerate() {
                if let Some(first) = args[..i].iter().find(|a| a.node == arg.node) {
                    self.errors.push(CheckError::Duplicate {
                        span: arg.span,
                        what: "argument",
                        name: arg.node.clone(),
                        first: first.span,
                    });
                }
                frame.bind(&arg.node, Value::Float(axes[i]));
            }
        }
        let root = self.float(&mut frame, body)?;
        // The nodes the last expression built are counted here.
        if self.step(&mut frame, body.span) {
            return None;
        }
        frame.ctx.set_span(root, body.span);
        Some(Field {
            context: frame.ctx,
            root,
        })
    }

    /// A scene setting: a compile-time value of type `ty`.
    fn setting(&mut self, expr: &'a Expr, what: &'static str, ty: Type) -> Option<Constant> {
        let constant = self.eval_constant(expr, what)?;
        let found = constant_type(&constant);
        if found == ty {
            Some(constant)
        } else {
            self.errors.push(CheckError::TypeMismatch {
                span: expr.span,
                expected: ty,
                found,
            });
            None
        }
    }

    /// A finite look vector: a constant is checked now, a param-driven
    /// component at every frame.
    fn vector(&mut self, expr: &'a Expr, what: &'static str) -> Option<Vec4Nodes> {
        let Value::Vec4(nodes) = self.look_value(expr, Type::Vec4)? else {
            return None;
        };
        let ctx = &self.look.ctx;
        if nodes
            .iter()
            .any(|&id| ctx.const_value(id).is_some_and(|x| !x.is_finite()))
        {
            self.errors.push(CheckError::NotFinite {
                span: expr.span,
                what,
            });
            return None;
        }
        for &node in &nodes {
            if ctx.const_value(node).is_none() {
                self.look.rules.push(Rule {
                    node,
                    span: expr.span,
                    what,
                    kind: RuleKind::Finite,
                });
            }
        }
        Some(Vec4Nodes {
            nodes,
            span: expr.span,
        })
    }

    /// A look colour.
    fn color(&mut self, expr: &'a Expr) -> Option<[NodeId; 3]> {
        match self.look_value(expr, Type::Color)? {
            Value::Color(c) => Some(c),
            _ => None,
        }
    }

    /// A compile-time colour (the highlights).
    fn constant_color(&mut self, expr: &'a Expr, what: &'static str) -> Option<Color> {
        match self.setting(expr, what, Type::Color)? {
            Constant::Color(c) => Some(c),
            _ => None,
        }
    }

    fn number(&mut self, expr: &'a Expr, what: &'static str, allowed: Allowed) -> Option<f64> {
        match self.setting(expr, what, Type::Float)? {
            Constant::Float(x) => self.check_range(x, expr.span, what, allowed),
            _ => None,
        }
    }

    fn integer(&mut self, expr: &'a Expr, what: &'static str, lo: u32, hi: u32) -> Option<u32> {
        let x = self.number(expr, what, Allowed::Closed(f64::from(lo), f64::from(hi)))?;
        if x.fract() != 0.0 {
            self.errors.push(CheckError::NotInteger {
                span: expr.span,
                what,
                value: x,
            });
            return None;
        }
        Some(x as u32)
    }

    /// A bare word among `options` (`perspective`, `off`, ...).
    fn word(
        &mut self,
        expr: &'a Expr,
        setting: &'static str,
        options: &'static [&'static str],
    ) -> Option<&'static str> {
        let ExprKind::Name(word) = &expr.kind else {
            self.errors.push(CheckError::UnknownWord {
                span: expr.span,
                setting,
                word: String::new(),
                options,
                suggestion: None,
            });
            return None;
        };
        if let Some(option) = options.iter().find(|o| **o == word) {
            return Some(option);
        }
        self.errors.push(CheckError::UnknownWord {
            span: expr.span,
            setting,
            word: word.clone(),
            options,
            suggestion: suggest(word, options.iter().copied()),
        });
        None
    }

    fn camera(&mut self, members: &'a [Member], span: Span) -> Option<CameraNodes> {
        let keyword = Span::new(
            span.file,
            span.start as usize,
            span.start as usize + "camera".len(),
        );
        let assigned = self.assignments(members, "camera", CAMERA_KEYS);
        let find = |key: &str| {
            assigned
                .iter()
                .find(|(k, _)| k.node == key)
                .map(|(k, v)| (*k, *v))
        };
        let point =
            |this: &mut Self, key: &'static str, default: Option<DVec4>| match (find(key), default)
            {
                (Some((_, value)), _) => this.vector(value, key),
                (None, Some(default)) => Some(Vec4Nodes {
                    nodes: default.to_array().map(|x| this.look.ctx.constant(x)),
                    span: keyword,
                }),
                (None, None) => {
                    this.missing_key(members, keyword, "camera", key);
                    None
                }
            };
        let from = point(self, "from", None);
        let to = point(self, "to", None);
        let up = point(self, "up", Some(DVec4::Y));
        let over = point(self, "over", Some(DVec4::Z));
        let projection_word = match find("projection") {
            Some((_, value)) => self.word(value, "projection", PROJECTIONS),
            None => Some("perspective"),
        };
        let fov_allowed = Allowed::Open {
            lo: 0.0,
            hi: std::f64::consts::PI,
            degrees: true,
        };
        let fov = find("fov").map(|(_, v)| self.look_number(v, "fov", fov_allowed));
        let height =
            find("height").map(|(_, v)| self.look_number(v, "height", Allowed::Above(0.0)));
        let (Some(from), Some(to), Some(up), Some(over)) = (from, to, up, over) else {
            return None;
        };
        let projection = match projection_word {
            None => None,
            Some("orthographic") => {
                if let Some((key, _)) = find("fov") {
                    self.errors.push(CheckError::Ignored {
                        span: key.span,
                        key: "fov",
                        because: "orthographic",
                    });
                }
                height
                    .unwrap_or_else(|| Some(self.look.ctx.constant(4.0)))
                    .map(|height| ProjectionNodes::Orthographic { height })
            }
            Some(_) => {
                if let Some((key, _)) = find("height") {
                    self.errors.push(CheckError::Ignored {
                        span: key.span,
                        key: "height",
                        because: "perspective",
                    });
                }
                fov.unwrap_or_else(|| Some(self.look.ctx.constant(45f64.to_radians())))
                    .map(|fov| ProjectionNodes::Perspective { fov })
            }
        };
        let camera = CameraNodes {
            from,
            to,
            up,
            over,
            projection: projection?,
        };
        // At the defaults; other param values are checked at each frame.
        let defaults: Vec<f64> = self.params.iter().map(|p| p.default).collect();
        let values = self.look.ctx.eval_all(&defaults);
        if let Some(defect) = camera.at(&values).defect() {
            self.errors.push(CheckError::DegenerateCamera {
                span: camera.span_of(defect),
                defect,
            });
            return None;
        }
        Some(camera)
    }

    fn light(&mut self, kind: &'a Ident, members: &'a [Member]) -> Option<LightNodes> {
        let (keys, position_key) = match kind.node.as_str() {
            "point" => (POINT_LIGHT_KEYS, "position"),
            "directional" => (DIRECTIONAL_LIGHT_KEYS, "direction"),
            other => {
                self.errors.push(CheckError::UnknownLightKind {
                    span: kind.span,
                    kind: other.to_string(),
                    suggestion: suggest(other, LIGHT_KINDS.iter().copied()),
                });
                return None;
            }
        };
        let assigned = self.assignments(members, "light", keys);
        let mut vector = None;
        let mut color = Some(DVec3::ONE.to_array().map(|x| self.look.ctx.constant(x)));
        let mut present = false;
        for (key, value) in assigned {
            if key.node == "color" {
                color = self.color(value);
            } else {
                present = true;
                vector = self.vector(value, position_key);
                if position_key == "direction" {
                    vector = vector.filter(|v| self.nonzero(v, "a light's direction"));
                }
            }
        }
        if !present {
            self.missing_key(members, kind.span, "light", position_key);
        }
        let (vector, color) = (vector?, color?);
        Some(match position_key {
            "position" => LightNodes::Point {
                position: vector,
                color,
            },
            _ => LightNodes::Directional {
                direction: vector,
                color,
            },
        })
    }

    /// Whether `v` is not zero: a constant is checked now, a param-driven
    /// vector gets a rule on its squared length.
    fn nonzero(&mut self, v: &Vec4Nodes, what: &'static str) -> bool {
        let ctx = &mut self.look.ctx;
        let squares = v.nodes.map(|x| ctx.mul(x, x));
        let length_squared = squares
            .into_iter()
            .reduce(|a, b| ctx.add(a, b))
            .expect("four");
        let allowed = Allowed::Above(0.0);
        match ctx.const_value(length_squared) {
            Some(0.0) => {
                self.errors.push(CheckError::OutOfRange {
                    span: v.span,
                    what,
                    value: 0.0,
                    allowed,
                });
                false
            }
            Some(_) => true,
            None => {
                self.look.rules.push(Rule {
                    node: length_squared,
                    span: v.span,
                    what,
                    kind: RuleKind::Range(allowed),
                });
                true
            }
        }
    }

    fn render(&mut self, members: &'a [Member]) -> RenderBlock {
        let mut r = RenderSettings::default();
        let constant = |checker: &mut Self, x: f64| checker.look.ctx.constant(x);
        let [mut ambient, mut background] =
            [DEFAULT_AMBIENT, DEFAULT_BACKGROUND].map(|c| c.to_array().map(|x| constant(self, x)));
        let defaults = VolumeLook::default();
        let mut volume = VolumeNodes {
            yaw: constant(self, defaults.yaw),
            pitch: constant(self, defaults.pitch),
            opacity: constant(self, defaults.opacity),
        };
        for (key, value) in self.assignments(members, "render", RENDER_KEYS) {
            if let Some((what, slot, lo, hi)) = integer_setting(&mut r, &key.node) {
                if let Some(n) = self.integer(value, what, lo, hi) {
                    *slot = n;
                }
                continue;
            }
            match key.node.as_str() {
                "ambient" => ambient = self.color(value).unwrap_or(ambient),
                "background" => background = self.color(value).unwrap_or(background),
                "roots" => {
                    r.roots = match self.word(value, "roots", ROOT_MODES) {
                        Some("certified") => Roots::Certified,
                        Some(_) => Roots::Sampled,
                        None => r.roots,
                    }
                }
                "view" => {
                    r.view = match self.word(value, "view", VIEW_MODES) {
                        Some("volume") => ViewMode::Volume,
                        Some(_) => ViewMode::Slice,
                        None => r.view,
                    }
                }
                "depth_cue" => {
                    if let Some(word) = self.word(value, "depth_cue", SWITCH_WORDS) {
                        r.depth_cue = word == "on";
                    }
                }
                "orbit" => {
                    if let Some([yaw, pitch]) = self.orbit(value) {
                        (volume.yaw, volume.pitch) = (yaw, pitch);
                    }
                }
                "opacity" => {
                    let allowed = Allowed::Closed(0.0, 1.0);
                    if let Some(opacity) = self.look_number(value, "opacity", allowed) {
                        volume.opacity = opacity;
                    }
                }
                "silhouette" => r.silhouette = self.highlight(value, "silhouette", r.silhouette),
                _ => r.boundary = self.highlight(value, "boundary", r.boundary),
            }
        }
        RenderBlock {
            settings: r,
            ambient,
            background,
            volume,
        }
    }

    /// `orbit = (YAW, PITCH)`: any yaw, a pitch short of straight up or down.
    fn orbit(&mut self, expr: &'a Expr) -> Option<[NodeId; 2]> {
        let ExprKind::Tuple(items) = &expr.kind else {
            self.errors.push(CheckError::NotAPair {
                span: expr.span,
                setting: "orbit",
            });
            return None;
        };
        let [yaw, pitch] = items.as_slice() else {
            self.errors.push(CheckError::NotAPair {
                span: expr.span,
                setting: "orbit",
            });
            return None;
        };
        let quarter = std::f64::consts::FRAC_PI_2;
        let pitch_allowed = Allowed::Open {
            lo: -quarter,
            hi: quarter,
            degrees: true,
        };
        let yaw = self.look_number(yaw, "the orbit's yaw", Allowed::Finite);
        let pitch = self.look_number(pitch, "the orbit's pitch", pitch_allowed);
        Some([yaw?, pitch?])
    }

    /// A highlight colour, or `off`.
    fn highlight(
        &mut self,
        expr: &'a Expr,
        what: &'static str,
        default: Option<Color>,
    ) -> Option<Color> {
        if let ExprKind::Name(name) = &expr.kind {
            if name == "off" || !self.is_defined(name) {
                return self
                    .word(expr, what, HIGHLIGHT_WORDS)
                    .map_or(default, |_| None);
            }
        }
        self.constant_color(expr, what).or(default)
    }

    fn is_defined(&self, name: &str) -> bool {
        self.globals.contains_key(name)
    }
}

/// The render setting an integer key sets, with its name and inclusive limits.
fn integer_setting<'r>(
    r: &'r mut RenderSettings,
    key: &str,
) -> Option<(&'static str, &'r mut u32, u32, u32)> {
    Some(match key {
        "width" => ("width", &mut r.width, 1, MAX_IMAGE_SIDE),
        "height" => ("height", &mut r.height, 1, MAX_IMAGE_SIDE),
        "tree_depth" => ("tree_depth", &mut r.tree_depth, 0, MAX_TREE_DEPTH),
        "samples" => ("samples", &mut r.samples, 1, MAX_SAMPLES),
        "bisection" => ("bisection", &mut r.bisection, 0, MAX_BISECTION),
        "retina" => ("retina", &mut r.retina, 1, MAX_RETINA),
        _ => return None,
    })
}

fn constant_type(c: &Constant) -> Type {
    match c {
        Constant::Float(_) => Type::Float,
        Constant::Vec4(_) => Type::Vec4,
        Constant::Color(_) => Type::Color,
        Constant::Rotation(_) => Type::Rotation,
        Constant::Box(_) => Type::Box,
        Constant::Material(_) => Type::Material,
        Constant::List(items) => Type::List(items.len()),
    }
}
