//! The WGSL back end: one ray-cast compute shader per scene
//! (`imp4c SCENE --emit wgsl`), run by [`crate::render::gpu`].
//!
//! In: a checked [`Scene`]. Out: the shader's text, made of a generated
//! part, which holds everything that depends on the scene, followed by the
//! fixed files `math.wgsl` (the IR's operations WGSL lacks),
//! `interval.wgsl` (f32 interval arithmetic with outward widening, one
//! operation per IR operation), `raycast.wgsl` (ray setup, traversal,
//! sampling, refinement, shading: the CPU renderer's algorithm in f32),
//! `live_segments.wgsl` (the screen-space tiles' record and the search of
//! their live t-segments), `certified.wgsl` (certified roots' interval
//! test and search), `screen_tiles.wgsl` (the tile pass, which encloses
//! the fields over screen tiles) and `sample.wgsl` (the fields at given
//! points and over given boxes, for the tests). Sampled pipelines get a
//! module without the interval code ([`emit_sampled_wgsl`]:
//! `sampled.wgsl` stands in for `certified.wgsl`, and the tile pass runs
//! from the whole shader's module).
//! The generated part defines, per surface `NAME`,
//! `NAME_value(p)` (F), `NAME_gradient(p)` (its four partials from
//! [`crate::deriv::gradient`]) and `NAME_interval(lo, hi)` (an enclosure
//! of F over the box from `lo` to `hi` as a `vec2<f32>`, lower bound
//! first: `interval.rs`), the dispatchers `field_value`, `field_gradient`
//! and `field_interval`, and the constants the fixed part sizes itself by.
//!
//! Invariants:
//! - Only the fields and the number of surfaces and lights are compiled
//!   in. Params, camera, rotations, materials, lights and the trees are
//!   read from read-only storage buffers (never uniform ones: raycast.wgsl
//!   says why), so changing any of them needs no new shader; params sit
//!   four to a `vec4` slot.
//! - The bodies come from the shared emitter (`codegen::emit`): one `let`
//!   per node used more than once (the DAG, not a tree), a node used once
//!   inlined with the parentheses WGSL's precedence needs, the DAG walked
//!   in arena order, never recursively. A line that would pass
//!   [`MAX_EXPR_LEN`] gives every inlined operand a `let` at once.
//! - Constants are f32 literals; those that are infinite or NaN in f32,
//!   which WGSL cannot write, are read from the frame buffer. In
//!   `NAME_interval` a constant is the f32 interval around it.
//! - Names come from a [`Namer`] in scene order, so the text depends only
//!   on the scene.
//! - Every shader is checked by [`validate`] (naga's WGSL front end and
//!   validator) before it reaches a device.
//! - The renderer's rules that the fixed part reads (tolerances, guards,
//!   the certified search's limits) come in an [`Options`], as naga's
//!   back ends take theirs: the GPU backend fills it from the rules both
//!   backends follow (`render::rules::wgsl_options`), and this module
//!   names nothing above it.

use std::path::Path;

use crate::deriv::gradient;
use crate::ir::{Axis, BinaryOp, Field, NodeId, Scene, UnaryOp};
use crate::tree16::MAX_DEPTH as MAX_TREE_DEPTH;

use super::emit::{Body, Expr, Language, Operand, Place, Prec, Scope, Split};
use super::{header, Namer, Writer};
use interval::WgslInterval;

mod interval;

/// Ray setup, traversal, sampling, bisection and shading.
pub const RAYCAST_WGSL: &str = include_str!("raycast.wgsl");
/// The IR's operations that WGSL has no builtin for.
pub const MATH_WGSL: &str = include_str!("math.wgsl");
/// The IR's operations on f32 intervals, which `NAME_interval` calls.
pub const INTERVAL_WGSL: &str = include_str!("interval.wgsl");
/// The screen-space tiles' record, and the search of its live segments.
pub const LIVE_SEGMENTS_WGSL: &str = include_str!("live_segments.wgsl");
/// The tile pass over screen-space tiles.
pub const SCREEN_TILES_WGSL: &str = include_str!("screen_tiles.wgsl");
/// Certified roots' interval test and search.
pub const CERTIFIED_WGSL: &str = include_str!("certified.wgsl");
/// Their stand-ins in the module of sampled pipelines.
pub const SAMPLED_WGSL: &str = include_str!("sampled.wgsl");
/// The fields evaluated at given points and over given boxes, for the tests.
pub const SAMPLE_WGSL: &str = include_str!("sample.wgsl");

/// The longest expression kept on one line before an operand gets a `let`.
pub const MAX_EXPR_LEN: usize = 80;

/// The ray cast's compute entry point.
pub const ENTRY_POINT: &str = "main";
/// raycast.wgsl's pipeline constant: 1 for certified roots, 0 for sampled.
pub const CERTIFIED_OVERRIDE: &str = "CERTIFIED";
/// The tile pass's compute entry point (screen_tiles.wgsl).
pub const TILE_PASS_ENTRY_POINT: &str = "screen_tiles";
/// A screen tile's side in pixels, and its t-segments per surface
/// (live_segments.wgsl's SCREEN_TILE and SEGMENTS).
pub const SCREEN_TILE: u32 = 16;
pub const SEGMENTS: u32 = 64;
/// The sampler's compute entry point (sample.wgsl).
pub const SAMPLE_ENTRY_POINT: &str = "sample";
/// The entry point that encloses fields over boxes (sample.wgsl).
pub const ENCLOSE_ENTRY_POINT: &str = "enclose";
/// Pixels per workgroup side: raycast.wgsl's `@workgroup_size(64)` casts an
/// 8 x 8 block of pixels (its `main` numbers them by `8u`).
pub const WORKGROUP_SIDE: u32 = 8;

/// The renderer's rules that the shader reads: see the module doc.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Options {
    /// The certified search's most halvings of a part, and the most parts
    /// it holds at once.
    pub max_splits: u32,
    pub max_parts: u32,
    /// The silhouette band, as a bound on |n . dir|.
    pub silhouette_cos: f64,
    /// The boundary band, in pixels.
    pub boundary_pixels: f64,
    /// How far a leaf's t-range is widened, in sample intervals.
    pub interval_guard: f64,
    /// A bracket's length below which refinement stops: in pixels at its
    /// distance, and relative to that distance.
    pub root_tolerance: f64,
    pub root_tolerance_relative: f64,
}

/// The shader for `scene`, which every pipeline and the tests' samplers
/// can use: its generated part, then the fixed files; `source`, if given,
/// is named in the header.
pub fn emit_wgsl(scene: &Scene, source: Option<&Path>, options: &Options) -> String {
    let fixed = [
        MATH_WGSL,
        INTERVAL_WGSL,
        RAYCAST_WGSL,
        LIVE_SEGMENTS_WGSL,
        CERTIFIED_WGSL,
        SCREEN_TILES_WGSL,
        SAMPLE_WGSL,
    ];
    with_fixed(emit_scene_part(scene, source, options), &fixed)
}

/// The shader of `scene`'s sampled pipelines: [`emit_wgsl`]'s without the
/// interval code, which such a pipeline never runs and lavapipe would
/// compile all the same, and without the tests' samplers.
pub fn emit_sampled_wgsl(scene: &Scene, options: &Options) -> String {
    let fixed = [MATH_WGSL, RAYCAST_WGSL, LIVE_SEGMENTS_WGSL, SAMPLED_WGSL];
    with_fixed(scene_part(scene, None, options, Intervals::Without), &fixed)
}

fn with_fixed(mut out: String, fixed: &[&str]) -> String {
    for file in fixed {
        out.push('\n');
        out.push_str(file);
    }
    out
}

/// Whether the scene's part has the fields' interval functions.
#[derive(Copy, Clone, PartialEq, Eq)]
enum Intervals {
    With,
    Without,
}

/// The part of the shader that depends on the scene (what the snapshot
/// tests review): constants, dispatchers and each surface's functions.
pub fn emit_scene_part(scene: &Scene, source: Option<&Path>, options: &Options) -> String {
    scene_part(scene, source, options, Intervals::With)
}

fn scene_part(
    scene: &Scene,
    source: Option<&Path>,
    options: &Options,
    intervals: Intervals,
) -> String {
    let mut w = Writer::new();
    header(&mut w, "wgsl", source);
    w.line("// The scene's part of the ray-cast shader; the fixed part follows it.");
    w.line("");
    let counts = [
        ("SURFACE_COUNT", scene.surfaces.len()),
        ("LIGHT_SLOTS", light_slots(scene.looks.lights.len())),
        ("PARAM_SLOTS", param_slots(scene.params.len())),
        ("MAX_TREE_DEPTH", MAX_TREE_DEPTH as usize),
        ("MAX_SPLITS", options.max_splits as usize),
        ("MAX_PARTS", options.max_parts as usize),
    ];
    for (name, value) in counts {
        w.line(&format!("const {name}: u32 = {value}u;"));
    }
    // The renderer's rules, shared with the CPU backend (src/render/rules.rs).
    let rules = [
        ("SILHOUETTE_COS", options.silhouette_cos),
        ("BOUNDARY_PIXELS", options.boundary_pixels),
        ("INTERVAL_GUARD", options.interval_guard),
        ("ROOT_TOLERANCE", options.root_tolerance),
        ("ROOT_TOLERANCE_RELATIVE", options.root_tolerance_relative),
    ];
    for (name, value) in rules {
        w.line(&format!("const {name}: f32 = {:?};", value as f32));
    }

    // The names a function body's `let`s must avoid: its arguments, the
    // coordinates and the params.
    let mut local_names = Namer::new();
    for argument in ["p", "lo", "hi"] {
        local_names.reserve(argument);
    }
    for axis in Axis::ALL {
        local_names.reserve(axis.name());
    }
    let params: Vec<String> = scene
        .params
        .iter()
        .map(|p| local_names.name(&format!("param_{}", p.name)))
        .collect();
    let mut surface_stems = Namer::new();
    surface_stems.reserve("field");
    let stems: Vec<String> = scene
        .surfaces
        .iter()
        .map(|s| surface_stems.stem(s.name.trim_start_matches('_')))
        .collect();

    // Each dispatcher: the functions' suffix, their arguments, how the
    // dispatcher passes them on, and their result.
    let point = ("p: vec4<f32>", "p");
    let boxed = ("lo: vec4<f32>, hi: vec4<f32>", "lo, hi");
    let dispatchers = [
        ("value", point, "f32"),
        ("gradient", point, "vec4<f32>"),
        ("interval", boxed, "vec2<f32>"),
    ];
    let wanted = if intervals == Intervals::With { 3 } else { 2 };
    for &(suffix, (arguments, names), result) in &dispatchers[..wanted] {
        w.line("");
        w.open(&format!(
            "fn field_{suffix}(surface: u32, {arguments}) -> {result} {{"
        ));
        w.open("switch surface {");
        for (index, stem) in stems.iter().enumerate() {
            let label = if index + 1 == stems.len() {
                "default".to_string()
            } else {
                format!("case {index}u")
            };
            w.line(&format!("{label}: {{ return {stem}_{suffix}({names}); }}"));
        }
        w.close("}");
        w.close("}");
    }

    let names = (&local_names, params.as_slice());
    for (surface, stem) in scene.surfaces.iter().zip(&stems) {
        let field = &surface.field;
        w.line("");
        w.line(&format!(
            "// Surface `{}`: F(x, y, z, w); F < 0 inside, F = 0 on the surface.",
            surface.name
        ));
        let signature = format!("fn {stem}_value(p: vec4<f32>) -> f32 {{");
        write_f(&mut w, &signature, Wgsl, field, names, Reads::Point);

        w.line("");
        w.line(&format!(
            "// Surface `{}`: dF/dx, dF/dy, dF/dz, dF/dw.",
            surface.name
        ));
        w.open(&format!("fn {stem}_gradient(p: vec4<f32>) -> vec4<f32> {{"));
        let mut context = field.context.clone();
        let partials = gradient(&mut context, field.root);
        let mut body = Body::new(&context, Wgsl, &local_names, &params);
        body.walk(&partials.map(|id| (id, None)));
        let parts: Vec<String> = partials.iter().map(|&id| body.output(id)).collect();
        write_body(&mut w, &body, &params, Reads::Point);
        w.list("return vec4<f32>(", &parts, ");", MAX_EXPR_LEN + 20);
        w.close("}");

        if intervals == Intervals::Without {
            continue;
        }
        w.line("");
        w.line(&format!(
            "// Surface `{}`: an enclosure of F over the box from lo to hi (interval.wgsl).",
            surface.name
        ));
        let signature = format!("fn {stem}_interval(lo: vec4<f32>, hi: vec4<f32>) -> vec2<f32> {{");
        write_f(&mut w, &signature, WgslInterval, field, names, Reads::Box);
    }
    w.line("");
    w.finish()
}

/// The most DAG nodes (each surface's F and gradient together) the GPU
/// backend compiles. Drivers compile a shader's functions as one piece of
/// straight-line code, in time that grows faster than its length: lavapipe
/// took 32 s for 12,440 nodes (the examples have at most 116). A scene
/// beyond this renders on the CPU.
pub const MAX_SHADER_NODES: usize = 4096;

/// The DAG nodes the shader of `scene` computes: for each surface, the
/// nodes of F and its gradient.
pub fn shader_nodes(scene: &Scene) -> usize {
    scene
        .surfaces
        .iter()
        .map(|surface| {
            let mut context = surface.field.context.clone();
            let mut roots = gradient(&mut context, surface.field.root).to_vec();
            roots.push(surface.field.root);
            context.reachable_from(&roots).len()
        })
        .sum()
}

/// The `vec4<f32>` slots that hold `count` params: at least one, since a
/// WGSL array cannot be empty.
pub fn param_slots(count: usize) -> usize {
    count.div_ceil(4).max(1)
}

/// The `Light` slots of the lights buffer: at least one, since a WGSL
/// array cannot be empty (`frame.light_count` says how many are lights).
pub fn light_slots(count: usize) -> usize {
    count.max(1)
}

/// A generated shader that naga rejects: a bug in imp4, never the user's.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct InvalidShader {
    /// naga's diagnostic, with the offending lines of the shader.
    pub diagnostic: String,
}

impl std::fmt::Display for InvalidShader {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "the generated WGSL does not validate (a bug in imp4):\n{}",
            self.diagnostic
        )
    }
}

impl std::error::Error for InvalidShader {}

/// Parses and validates `source` as naga does inside wgpu, returning the
/// module and the validator's layout information.
pub fn validate(source: &str) -> Result<(naga::Module, naga::valid::ModuleInfo), InvalidShader> {
    let module = naga::front::wgsl::parse_str(source).map_err(|e| InvalidShader {
        diagnostic: e.emit_to_string(source),
    })?;
    let info = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::empty(),
    )
    .validate(&module)
    .map_err(|e| InvalidShader {
        diagnostic: e.emit_to_string(source),
    })?;
    Ok((module, info))
}

/// WGSL's f32 expressions.
struct Wgsl;

/// Where only a name, a literal or a call goes without parentheses.
const ATOM: Place = Place::Operand(Prec::Postfix);

impl Language for Wgsl {
    const MAX_EXPR_LEN: usize = MAX_EXPR_LEN;
    /// The shader is read by drivers, not people: one more pass with every
    /// inlined operand named is enough, and the snapshots (and what each
    /// driver compiles) stay as they were reviewed.
    const SPLIT: Split = Split::AllAtOnce;

    /// A literal looks the same wherever it goes: it is parenthesized
    /// when negative.
    fn constant(&self, c: f64, _: Place) -> String {
        literal(c).text
    }

    fn unary(&mut self, op: UnaryOp, a: Operand<'_>) -> Expr {
        match op {
            // A negation binds as a product here, so that on the right of
            // `*` and `/` it stands in parentheses (`a * (-b)`), as the
            // shaders always wrote it.
            UnaryOp::Neg => Expr {
                text: format!("-{}", self.place(a, ATOM)),
                prec: Prec::Product,
            },
            _ => call(self, unary_function(op), &[a]),
        }
    }

    fn binary(&mut self, op: BinaryOp, a: Operand<'_>, b: Operand<'_>) -> Expr {
        match op {
            BinaryOp::Add | BinaryOp::Sub => self.infix(op, Prec::Sum, a, b),
            BinaryOp::Mul | BinaryOp::Div => self.infix(op, Prec::Product, a, b),
            BinaryOp::Pow => call(self, "pow_real", &[a, b]),
            BinaryOp::Min => call(self, "min_nan", &[a, b]),
            BinaryOp::Max => call(self, "max_nan", &[a, b]),
            BinaryOp::Atan2 => call(self, "atan2", &[a, b]),
        }
    }

    /// `base ^ n` as products of repeated squares, each square a `let`
    /// (square-and-multiply, as `f64::powi` computes it; a loop would not
    /// unroll on every driver).
    fn power(&mut self, base: NodeId, n: i32, scope: &mut Scope) -> Expr {
        let magnitude = n.unsigned_abs();
        let mut factors = Vec::new();
        let mut square = self.place(scope.share(base), ATOM);
        for bit in 0..u32::BITS - magnitude.leading_zeros() {
            if bit > 0 {
                square = if magnitude < 4 {
                    format!("{square} * {square}")
                } else {
                    scope.bind(Expr {
                        text: format!("{square} * {square}"),
                        prec: Prec::Product,
                    })
                };
            }
            if magnitude & (1 << bit) != 0 {
                factors.push(square.clone());
            }
        }
        let product = Expr {
            text: factors.join(" * "),
            prec: Prec::Product,
        };
        if n < 0 {
            Expr {
                text: format!("1.0 / {}", product.at(ATOM)),
                prec: Prec::Product,
            }
        } else {
            product
        }
    }
}

/// `function(args...)` in `language`, each argument at [`Place::Argument`]:
/// the WGSL languages write their IR operations as calls.
fn call<L: Language>(language: &L, function: &str, args: &[Operand<'_>]) -> Expr {
    let args: Vec<String> = args
        .iter()
        .map(|&a| language.place(a, Place::Argument))
        .collect();
    Expr::postfix(format!("{function}({})", args.join(", ")))
}

/// The function `signature` returning F of `field` in `language`, its
/// `let`s avoiding `local_names`, reading the coordinates as `reads` says.
fn write_f<L: Language>(
    w: &mut Writer,
    signature: &str,
    language: L,
    field: &Field,
    (local_names, params): (&Namer, &[String]),
    reads: Reads,
) {
    w.open(signature);
    let mut body = Body::new(&field.context, language, local_names, params);
    body.walk(&[(field.root, None)]);
    let result = body.output(field.root);
    write_body(w, &body, params, reads);
    w.line(&format!("return {result};"));
    w.close("}");
}

/// What a function body reads its coordinates and params as.
#[derive(Copy, Clone, PartialEq, Eq)]
enum Reads {
    /// f32s: the point `p`'s coordinates.
    Point,
    /// Intervals (interval.wgsl): the box's from `lo` to `hi`, and each
    /// param as a point interval.
    Box,
}

/// Writes the coordinates and params `body` reads, then its `let`s.
fn write_body<L: Language>(w: &mut Writer, body: &Body<L>, params: &[String], reads: Reads) {
    for axis in Axis::ALL {
        if body.uses_var(axis) {
            let name = axis.name();
            w.line(&match reads {
                Reads::Point => format!("let {name} = p.{name};"),
                Reads::Box => format!("let {name} = iv_box(lo.{name}, hi.{name});"),
            });
        }
    }
    for (index, name) in params.iter().enumerate() {
        if body.uses_param(index) {
            let slot = format!("params[{}].{}", index / 4, ["x", "y", "z", "w"][index % 4]);
            w.line(&match reads {
                Reads::Point => format!("let {name} = {slot};"),
                Reads::Box => format!("let {name} = iv_point({slot});"),
            });
        }
    }
    for line in body.lines() {
        w.line(line);
    }
}

/// The WGSL function computing a unary op: the IR's name but for `ln`
/// (WGSL's `log`), and `sign`, `asin` and `acos`, whose WGSL builtins
/// leave NaN undefined or are loose (math.wgsl). `Neg` is written as a
/// prefix.
fn unary_function(op: UnaryOp) -> &'static str {
    match op {
        UnaryOp::Neg => unreachable!("negation is a prefix operator"),
        UnaryOp::Ln => "log",
        UnaryOp::Sign => "sign_of",
        UnaryOp::Asin => "asin_of",
        UnaryOp::Acos => "acos_of",
        _ => op.name(),
    }
}

/// An f32 literal for `c`. A negative one is parenthesized, so that no
/// `-` ever follows another (`--` is WGSL's decrement).
fn literal(c: f64) -> Expr {
    let f = c as f32;
    let text = if f.is_nan() {
        "frame.not_a_number".to_string()
    } else if f.is_infinite() {
        let sign = if f < 0.0 { "-" } else { "" };
        format!("{sign}frame.infinity")
    } else {
        finite_f32(f)
    };
    if text.starts_with('-') {
        Expr::postfix(format!("({text})"))
    } else {
        Expr::postfix(text)
    }
}

/// The digits of f32::MAX, exactly.
const F32_MAX_DIGITS: &str = "340282346638528859811704183484516925440.0";

/// A finite f32 as WGSL digits that every WGSL compiler reads back to
/// `f`: the shortest decimal that does, but for the largest magnitude,
/// whose shortest decimal (3.4028235e38) lies above f32's range, which
/// Tint rejects ("cannot be represented as 'f32'"); that one is written
/// exactly.
fn finite_f32(f: f32) -> String {
    if f.abs() == f32::MAX {
        let sign = if f < 0.0 { "-" } else { "" };
        format!("{sign}{F32_MAX_DIGITS}")
    } else {
        format!("{f:?}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_largest_f32_is_written_exactly() {
        assert_eq!(literal(f64::from(f32::MAX)).text, F32_MAX_DIGITS);
        assert_eq!(F32_MAX_DIGITS.parse::<f32>(), Ok(f32::MAX));
        assert_eq!(F32_MAX_DIGITS.parse::<f64>(), Ok(f64::from(f32::MAX)));
        assert_eq!(
            literal(-f64::from(f32::MAX)).text,
            format!("(-{F32_MAX_DIGITS})")
        );
        assert_eq!(finite_f32(f32::MAX.next_down()), "3.4028233e38");
    }

    #[test]
    fn literals_are_f32_and_never_start_with_a_minus() {
        assert_eq!(literal(0.1).text, "0.1");
        assert_eq!(literal(-2.0).text, "(-2.0)");
        assert_eq!(literal(1e300).text, "frame.infinity");
        assert_eq!(literal(f64::NEG_INFINITY).text, "(-frame.infinity)");
        assert_eq!(literal(f64::NAN).text, "frame.not_a_number");
    }

    /// The Rust side's screen tiles are the shader's: the record sizes and
    /// the tile pass's dispatch depend on them, and the tile pass has one
    /// lane per segment.
    #[test]
    fn the_screen_tiles_are_the_shader_s() {
        let side = format!("const SCREEN_TILE: u32 = {SCREEN_TILE}u;");
        let segments = format!("const SEGMENTS: u32 = {SEGMENTS}u;");
        assert!(LIVE_SEGMENTS_WGSL.contains(&side));
        assert!(LIVE_SEGMENTS_WGSL.contains(&segments));
        let workgroup = format!("@workgroup_size({SEGMENTS})\nfn {TILE_PASS_ENTRY_POINT}(");
        assert!(SCREEN_TILES_WGSL.contains(&workgroup));
    }

    #[test]
    fn params_fill_vec4_slots() {
        assert_eq!(param_slots(0), 1);
        assert_eq!(param_slots(4), 1);
        assert_eq!(param_slots(5), 2);
    }
}
