//! What every fuzzed input must satisfy, shared by `tests/fuzz_scenes.rs`
//! and the cargo-fuzz targets in `fuzz/` (which include this file with
//! `#[path]`): it depends only on `imp4` and std. Every check panics with
//! a message that says what failed, so that a fuzzer records the input.

use imp4::check::Checked;
use imp4::diagnostics::{render, to_json};

/// Every span of every problem lies inside its file on character
/// boundaries, the report renders as text and as JSON, and no scene
/// comes with an error.
pub fn assert_diagnostics_sound(checked: &Checked) {
    for problem in &checked.problems {
        for label in &problem.to_diagnostic().labels {
            let text = checked
                .sources
                .text(label.file_id)
                .unwrap_or_else(|| panic!("{problem:?} points to no file"));
            let range = label.range.clone();
            assert!(
                range.start <= range.end && text.get(range.clone()).is_some(),
                "{problem:?}: {range:?} is not inside a file of {} bytes",
                text.len()
            );
        }
    }
    render(&checked.sources, &checked.problems);
    to_json(&checked.sources, &checked.problems);
    // A library (only consts, params and fns) checks clean without a scene.
    assert!(
        !(checked.has_errors() && checked.scene.is_some()),
        "a scene came back despite errors"
    );
}

/// Makes the current folder a fresh empty one (once per process), so that
/// `./` imports of fuzzed text find nothing.
pub fn enter_empty_folder() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let dir = std::env::temp_dir().join(format!("imp4-fuzz-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("cannot make an empty folder");
        std::env::set_current_dir(&dir).expect("cannot enter the empty folder");
    });
}

// ----- generated scenes through the whole pipeline ----------------------

use imp4::check::check_source;
use imp4::codegen::rust::emit_rust;
use imp4::codegen::wgsl::{emit_wgsl, validate};
use imp4::deriv::gradient;
use imp4::eval::{gradient_tape, IntervalEvaluator, PointEvaluator, Tape};
use imp4::interval::Interval;
use imp4::ir::{BinaryOp, Context, Field, Node, NodeId, Scene};
use imp4::render::rules::wgsl_options;
use imp4::render::{Overrides, Renderer, TreeScope};

use super::scene_gen::{Entropy, GeneratedScene, SplitMix};

/// How much each generated scene is driven through.
#[derive(Copy, Clone, Debug)]
pub struct Effort {
    /// Random boxes per surface and param set.
    pub boxes: usize,
    /// Random points inside each box.
    pub points: usize,
    /// Picture size (square) and the most tree depth and samples.
    pub side: u32,
    pub tree_depth: u32,
    pub samples: u32,
}

impl Default for Effort {
    fn default() -> Self {
        Effort {
            boxes: 12,
            points: 6,
            side: 8,
            tree_depth: 2,
            samples: 24,
        }
    }
}

fn unit(rng: &mut SplitMix) -> f64 {
    (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}

fn uniform(rng: &mut SplitMix, lo: f64, hi: f64) -> f64 {
    (lo + (hi - lo) * unit(rng)).clamp(lo, hi)
}

fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

/// Checks a generated scene, which must check clean, and drives it
/// through every later phase; panics, saying what and where, on the first
/// disagreement. `seed` draws the params, boxes and points.
/// Returns how many pixels of the picture hit a surface.
pub fn drive(generated: &GeneratedScene, seed: u64, effort: Effort) -> usize {
    let text = &generated.text;
    let checked = check_source("generated.imp4", text);
    assert_diagnostics_sound(&checked);
    let report = render(&checked.sources, &checked.problems);
    let scene = checked
        .scene
        .unwrap_or_else(|| panic!("a generated scene does not check:\n{report}\n{text}"));
    assert_eq!(scene.surfaces.len(), generated.surfaces, "{text}");
    assert_eq!(scene.params.len(), generated.params.len(), "{text}");
    let mut rng = SplitMix(seed);
    let mut param_sets = vec![scene.default_params()];
    param_sets.push(
        scene
            .params
            .iter()
            .map(|p| {
                p.range
                    .map_or(p.default, |(lo, hi)| uniform(&mut rng, lo, hi))
            })
            .collect(),
    );
    for surface in &scene.surfaces {
        for params in &param_sets {
            if let Err(message) =
                fields_agree(&surface.field, &surface.domain, params, &mut rng, effort)
            {
                panic!(
                    "surface {}, params {params:?}: {message}\n{text}",
                    surface.name
                );
            }
        }
    }
    generated_code(&scene, text);
    picture(&scene, &param_sets[1], effort, text)
}

/// The point, interval and gradient tapes of `field` against the IR's
/// reference semantics (`Context::eval_point` of F and its symbolic
/// partials), on random boxes in and around `domain`: point values equal
/// the reference bit for bit (or both NaN), and each box's interval holds
/// F at every finite point drawn inside it (tests/conformance.rs's rules).
fn fields_agree(
    field: &Field,
    domain: &imp4::ir::Domain,
    params: &[f64],
    rng: &mut SplitMix,
    effort: Effort,
) -> Result<(), String> {
    let mut context = field.context.clone();
    let partials = gradient(&mut context, field.root);
    let tape = Tape::new(&field.context, &[field.root]);
    let mut point = PointEvaluator::new(tape.clone());
    let mut interval = IntervalEvaluator::new(tape);
    let mut with_gradient = PointEvaluator::new(gradient_tape(field));
    let reachable = field.context.reachable(field.root);
    let (lo, hi) = (domain.lo.to_array(), domain.hi.to_array());
    for b in 0..effort.boxes {
        // The whole domain, a point box, or a random sub-box (a little
        // beyond the domain at times).
        let boxed: [Interval; 4] = std::array::from_fn(|i| {
            let (l, h) = (lo[i], hi[i]);
            match b {
                0 => Interval::new(l, h),
                1 => Interval::point(uniform(rng, l, h)),
                _ => {
                    let margin = 0.25 * (h - l);
                    let a = uniform(rng, l - margin, h + margin);
                    let c = uniform(rng, l - margin, h + margin);
                    Interval::new(a.min(c), a.max(c))
                }
            }
        });
        let enclosure = interval.eval(boxed, params)[0];
        for k in 0..effort.points {
            let p: [f64; 4] = std::array::from_fn(|i| {
                let (l, h) = (boxed[i].lo, boxed[i].hi);
                match k {
                    0 => l,
                    1 => h,
                    _ => uniform(rng, l, h),
                }
            });
            let value = context.eval_point(field.root, p, params);
            let f = point.eval(p, params)[0];
            if !same(f, value) {
                return Err(format!("point tape {f} != reference {value} at {p:?}"));
            }
            let g = with_gradient.eval(p, params);
            let reference = partials.map(|d| context.eval_point(d, p, params));
            if !same(g[0], value) || (0..4).any(|i| !same(g[i + 1], reference[i])) {
                return Err(format!(
                    "gradient tape {g:?} != reference ({value}, {reference:?}) at {p:?}"
                ));
            }
            let Some(magnitude) = real_at(&field.context, &reachable, p, params) else {
                continue;
            };
            if !(enclosure.is_nai() || enclosure.contains(value)) {
                return Err(format!(
                    "interval tape over {boxed:?} gives {enclosure:?}, which misses F{p:?} = {value}"
                ));
            }
            // Not at corners: they tie coordinates (a cube's corner has
            // x = y = z = w), and a kink exactly at p fools central
            // differences. Not where a node is huge: rounding there is
            // amplified beyond what any step can tell from a kink
            // (2e12 + (a - 2e12) makes a staircase of steps 2e-4 in a,
            // then raised as an exponent).
            let degenerate = interval.eval(p.map(Interval::point), params)[0];
            if k >= 2 && magnitude <= 1e6 {
                let g: [f64; 4] = std::array::from_fn(|i| g[i + 1]);
                // The enclosure of F at p itself bounds its rounding error,
                // with every amplification along the way (atanh near 1).
                let rounding = (f64::EPSILON * magnitude).max(degenerate.width());
                finite_differences(&mut point, p, rounding, g, params)?;
            }
            if !(degenerate.is_nai() || degenerate.contains(value)) {
                return Err(format!(
                    "interval tape over [p, p] gives {degenerate:?}, which misses F{p:?} = {value}"
                ));
            }
        }
    }
    Ok(())
}

/// The gradient `g` of F at `p` against central differences of the
/// point tape, by tests/conformance.rs's rule: step 1e-6 scaled to the
/// coordinate, and a partial is judged only where F is smooth at that
/// scale (the differences with steps h and 2h agree) and rounding is
/// small. Unlike the conformance suite's fixed fields, random ones
/// cancel and amplify: `rounding` bounds F's rounding error at `p`, the
/// larger of an ulp of the largest |value| of any node of F (`sin(1e7 +
/// y)` moves in steps of 1e-9) and the width of F's interval enclosure
/// at `p`, which carries every amplification along the way
/// (`atanh(tanh(u))` near u = -9: tanh's value is quantized in ulps of
/// 1 - t ~ 3e-8, and atanh scales that by 1 / (1 - t^2), so differences
/// are far off while the symbolic gradient is exact). They must match
/// within 1e-4 relative, not 1e-6, since a cancellation's rounding error
/// can be raised to a power afterwards (`sqrt((3e4 + y) - 3e4)^12`); a
/// wrong derivative formula is off by far more.
fn finite_differences(
    point: &mut PointEvaluator,
    p: [f64; 4],
    rounding: f64,
    g: [f64; 4],
    params: &[f64],
) -> Result<(), String> {
    for i in 0..4 {
        let mut difference = |h: f64| {
            let (mut hi, mut lo) = (p, p);
            hi[i] += h;
            lo[i] -= h;
            let up = point.eval(hi, params)[0];
            (up - point.eval(lo, params)[0]) / (hi[i] - lo[i])
        };
        let h = 1e-6 * p[i].abs().max(1.0);
        let (fd, fd2) = (difference(h), difference(2.0 * h));
        // One-sided differences too, which a kink at p sets apart.
        let mut one_sided = |h: f64| {
            let mut q = p;
            q[i] += h;
            let there = point.eval(q, params)[0];
            (there - point.eval(p, params)[0]) / (q[i] - p[i])
        };
        let (forward, backward) = (one_sided(h), one_sided(-h));
        let scale = fd.abs().max(1.0);
        let smooth = fd.is_finite()
            && fd2.is_finite()
            && (forward - backward).abs() <= 1e-4 * scale
            && g[i].is_finite()
            && rounding / h <= 1e-8 * scale
            && (fd - fd2).abs() <= 1e-7 * scale;
        if smooth && (g[i] - fd).abs() > 1e-4 * g[i].abs().max(1.0) {
            return Err(format!(
                "d/d{} at {p:?}: {}, finite difference {fd}",
                ["x", "y", "z", "w"][i],
                g[i]
            ));
        }
    }
    Ok(())
}

/// Whether F at `p` is a real number computed from real numbers: every
/// node on the way finite, and no atan2 of a zero of negative sign. Only
/// there must an interval hold the point value (src/interval/mod.rs): at
/// a pole (`0^-1.5`, `1/0`, `ln 0`) the point result is infinite, no real
/// value exists, and an interval may leave it out, though later
/// operations turn the infinity back into a finite number (`atan2(1,
/// inf)`, `inf^-1`); outside a domain (NaN) the same; and intervals keep
/// no sign of zero, which atan2 reads. Some(the largest |value| of a
/// node) if so.
fn real_at(ctx: &Context, reachable: &[NodeId], p: [f64; 4], params: &[f64]) -> Option<f64> {
    let mut values = vec![0.0; reachable.last().map_or(0, |n| n.index() + 1)];
    let mut magnitude: f64 = 0.0;
    for &id in reachable {
        let value = match ctx.node(id) {
            Node::Const(bits) => f64::from_bits(bits),
            Node::Var(axis) => p[axis.index()],
            Node::Param(q) => params[q.index()],
            Node::Unary(op, a) => op.apply(values[a.index()]),
            Node::Binary(op, a, b) => {
                let (a, b) = (values[a.index()], values[b.index()]);
                let negative_zero = |x: f64| x == 0.0 && x.is_sign_negative();
                if op == BinaryOp::Atan2 && (negative_zero(a) || negative_zero(b)) {
                    return None;
                }
                op.apply(a, b)
            }
            Node::PowI(a, n) => f64::powi(values[a.index()], n),
        };
        if !value.is_finite() {
            return None;
        }
        magnitude = magnitude.max(value.abs());
        values[id.index()] = value;
    }
    Some(magnitude)
}

/// The generated Rust and WGSL: produced deterministically (twice from
/// one scene, and again from a second check of the same text), with
/// every surface's functions; the WGSL validates with naga.
fn generated_code(scene: &Scene, text: &str) {
    let rust = emit_rust(scene);
    assert_eq!(
        rust,
        emit_rust(scene),
        "emit_rust differs between two runs\n{text}"
    );
    let again = check_source("generated.imp4", text)
        .scene
        .expect("the scene checked a moment ago");
    assert_eq!(
        rust,
        emit_rust(&again),
        "emit_rust differs between two checks\n{text}"
    );
    for surface in &scene.surfaces {
        for suffix in ["point", "interval", "gradient"] {
            let name = format!("pub fn {}_{suffix}(", surface.name);
            assert!(
                rust.contains(&name),
                "no `{name}` in the generated Rust\n{text}"
            );
        }
    }
    let wgsl = emit_wgsl(scene, None, &wgsl_options());
    assert_eq!(
        wgsl,
        emit_wgsl(&again, None, &wgsl_options()),
        "emit_wgsl differs between two checks\n{text}"
    );
    if let Err(invalid) = validate(&wgsl) {
        panic!("the generated WGSL does not validate: {invalid}\n{text}");
    }
    imp4::ir::print_scene(scene);
}

/// A tiny CPU picture, which must come out whole; how many pixels hit.
fn picture(scene: &Scene, params: &[f64], effort: Effort, text: &str) -> usize {
    let overrides = Overrides {
        width: Some(effort.side),
        height: Some(effort.side),
        tree_depth: Some(scene.render.tree_depth.min(effort.tree_depth)),
        samples: Some(scene.render.samples.min(effort.samples)),
        // As imp4c draws a still.
        trees: TreeScope::View,
        ..Overrides::default()
    };
    let renderer = Renderer::new(scene, params.to_vec(), overrides)
        .unwrap_or_else(|e| panic!("no renderer (a look rule or the 16-tree): {e}\n{text}"));
    let (picture, _) = renderer.render_cpu(&|| ());
    assert_eq!(
        (picture.width, picture.height),
        (effort.side, effort.side),
        "{text}"
    );
    let pixels = (effort.side * effort.side) as usize;
    assert_eq!(
        (picture.color.len(), picture.depth.len()),
        (pixels, pixels),
        "{text}"
    );
    assert!(
        picture.color.iter().all(|c| c.is_finite()),
        "a pixel's colour is not finite\n{text}"
    );
    picture.depth.iter().filter(|d| d.is_finite()).count()
}

/// A deliberately mutated scene: checking it never panics and its
/// diagnostics are sound; when it still checks clean, its fields' tapes
/// are built and run once.
pub fn check_wrong(text: &str) {
    let checked = check_source("mutated.imp4", text);
    assert_diagnostics_sound(&checked);
    if let Some(scene) = &checked.scene {
        for surface in &scene.surfaces {
            let params = scene.default_params();
            let tape = Tape::new(&surface.field.context, &[surface.field.root]);
            PointEvaluator::new(tape.clone()).eval([0.5; 4], &params);
            IntervalEvaluator::new(tape).eval([Interval::new(-1.0, 1.0); 4], &params);
            PointEvaluator::new(gradient_tape(&surface.field)).eval([0.5; 4], &params);
        }
    }
}
