//! One conformance suite for every evaluator: the tape evaluators (point,
//! interval and gradient, `imp4::eval`) and the generated Rust (the golden
//! modules in `tests/generated/`, kept up to date by `codegen.rs`), each
//! behind [`Evaluator`], on the same fields: one per builtin
//! (`tests/scenes/builtins.imp4`), every stdlib shape
//! (`tests/scenes/shapes.imp4`) and every example surface, under the
//! default params and random ones within their ranges.
//!
//! Against the IR's reference semantics (`Context::eval_point` of F and of
//! its symbolic partials), at fixed tricky inputs and at random points:
//! - F at a point and the gradient equal the reference bit for bit (or
//!   both NaN);
//! - intervals enclose: `[p, p]` and boxes around p contain F(p), random
//!   boxes contain F at random points inside them, and every evaluator
//!   gives the same interval, bit for bit (intervals are sets of reals, so
//!   an infinite coordinate makes no box);
//! - the gradient matches central finite differences of the evaluator's
//!   own F, wherever F is smooth at the scale of the step.

mod common;

use imp4::deriv::gradient;
use imp4::eval::{gradient_tape, IntervalEvaluator, PointEvaluator, Tape};
use imp4::interval::Interval;
use imp4::ir::{Context, Field, NodeId, Scene};

use std::f64::consts::{FRAC_PI_2, PI};

use common::rng::Rng;

#[rustfmt::skip]
#[path = "generated/builtins.rs"]
mod builtins;

#[rustfmt::skip]
#[path = "generated/shapes.rs"]
mod shapes;

#[rustfmt::skip]
#[path = "generated/examples.rs"]
mod examples;

use builtins::Registered;

/// Coordinates that trip evaluators up: zeros of both signs, multiples of
/// pi/2 (trig extrema and poles), domain edges, huge, tiny, infinite, NaN.
const TRICKY: &[f64] = &[
    0.0,
    -0.0,
    1.0,
    -1.0,
    0.5,
    -0.5,
    2.0,
    FRAC_PI_2,
    -FRAC_PI_2,
    PI,
    -PI,
    3.0 * FRAC_PI_2,
    1e300,
    -1e300,
    1e-300,
    -1e-300,
    f64::MIN_POSITIVE,
    f64::INFINITY,
    f64::NEG_INFINITY,
    f64::NAN,
];

/// Random points (and boxes around them) per field and param set.
const RANDOM_POINTS: usize = 250;

/// Random points lie in this cube, which holds every domain of the suite.
const REACH: f64 = 3.0;

/// What each evaluator computes, params as a slice.
trait Evaluator {
    fn name(&self) -> &'static str;
    fn point(&mut self, p: [f64; 4], params: &[f64]) -> f64;
    fn interval(&mut self, b: [Interval; 4], params: &[f64]) -> Interval;
    fn gradient(&mut self, p: [f64; 4], params: &[f64]) -> (f64, [f64; 4]);
}

/// The three tape evaluators of one field.
struct Tapes {
    point: PointEvaluator,
    interval: IntervalEvaluator,
    gradient: PointEvaluator,
}

impl Tapes {
    fn new(field: &Field) -> Self {
        let tape = Tape::new(&field.context, &[field.root]);
        Tapes {
            point: PointEvaluator::new(tape.clone()),
            interval: IntervalEvaluator::new(tape),
            gradient: PointEvaluator::new(gradient_tape(field)),
        }
    }
}

impl Evaluator for Tapes {
    fn name(&self) -> &'static str {
        "tape"
    }
    fn point(&mut self, p: [f64; 4], params: &[f64]) -> f64 {
        self.point.eval(p, params)[0]
    }
    fn interval(&mut self, b: [Interval; 4], params: &[f64]) -> Interval {
        self.interval.eval(b, params)[0]
    }
    fn gradient(&mut self, p: [f64; 4], params: &[f64]) -> (f64, [f64; 4]) {
        let out = self.gradient.eval(p, params);
        (out[0], [out[1], out[2], out[3], out[4]])
    }
}

/// One surface's generated functions.
struct Generated(Registered);

impl Evaluator for Generated {
    fn name(&self) -> &'static str {
        "generated"
    }
    fn point(&mut self, p: [f64; 4], params: &[f64]) -> f64 {
        (self.0 .1)(p, params)
    }
    fn interval(&mut self, b: [Interval; 4], params: &[f64]) -> Interval {
        (self.0 .2)(b, params)
    }
    fn gradient(&mut self, p: [f64; 4], params: &[f64]) -> (f64, [f64; 4]) {
        (self.0 .3)(p, params)
    }
}

/// The reference semantics of one field: F and its symbolic partials
/// evaluated node by node.
struct Reference {
    context: Context,
    root: NodeId,
    partials: [NodeId; 4],
}

impl Reference {
    fn new(field: &Field) -> Self {
        let mut context = field.context.clone();
        let partials = gradient(&mut context, field.root);
        Reference {
            context,
            root: field.root,
            partials,
        }
    }

    fn value(&self, p: [f64; 4], params: &[f64]) -> f64 {
        self.context.eval_point(self.root, p, params)
    }

    fn gradient(&self, p: [f64; 4], params: &[f64]) -> [f64; 4] {
        self.partials
            .map(|partial| self.context.eval_point(partial, p, params))
    }
}

fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

fn same_interval(a: Interval, b: Interval) -> bool {
    same(a.lo, b.lo) && same(a.hi, b.hi)
}

/// One field of the suite, with its generated functions and the param
/// sets it runs under.
struct Case {
    name: String,
    field: Field,
    generated: Registered,
    param_sets: Vec<Vec<f64>>,
}

/// Every field of the suite: each scene's surfaces, paired in order with
/// its golden module's, whose params must be the scene's.
fn cases(rng: &mut Rng) -> Vec<Case> {
    let mut scenes = vec![
        (
            "tests/scenes/builtins.imp4",
            builtins::PARAMS,
            builtins::SURFACES,
        ),
        ("tests/scenes/shapes.imp4", shapes::PARAMS, shapes::SURFACES),
    ];
    scenes.extend_from_slice(examples::SCENES);
    let files: Vec<&str> = examples::SCENES.iter().map(|s| s.0).collect();
    assert_eq!(
        files,
        common::imp4_files("examples"),
        "tests/generated/examples.rs is stale: run `IMP4_UPDATE_GOLDEN=1 cargo test --test codegen`"
    );
    let mut all = Vec::new();
    for (file, params, surfaces) in scenes {
        let scene = scene(file);
        let expected: Vec<(&str, f64)> = scene
            .params
            .iter()
            .map(|p| (p.name.as_str(), p.default))
            .collect();
        assert_eq!(params, expected.as_slice(), "{file}: PARAMS");
        let names: Vec<&str> = scene.surfaces.iter().map(|s| s.name.as_str()).collect();
        let generated: Vec<&str> = surfaces.iter().map(|s| s.0).collect();
        assert_eq!(names, generated, "{file}: the generated surfaces");
        let param_sets = param_sets(&scene, rng);
        for (surface, &registered) in scene.surfaces.into_iter().zip(surfaces) {
            all.push(Case {
                name: format!("{file}: {}", surface.name),
                field: surface.field,
                generated: registered,
                param_sets: param_sets.clone(),
            });
        }
    }
    all
}

fn scene(relative: &str) -> Scene {
    let checked = common::check_relative(relative);
    let report = common::rendered(&checked);
    checked
        .scene
        .unwrap_or_else(|| panic!("{relative} does not check:\n{report}"))
}

/// The default params, then random ones within range (when any has one).
fn param_sets(scene: &Scene, rng: &mut Rng) -> Vec<Vec<f64>> {
    let mut sets = vec![scene.default_params()];
    if scene.params.iter().any(|p| p.range.is_some()) {
        for _ in 0..2 {
            sets.push(
                scene
                    .params
                    .iter()
                    .map(|p| p.range.map_or(p.default, |(lo, hi)| rng.uniform(lo, hi)))
                    .collect(),
            );
        }
    }
    sets
}

/// Every evaluator of one case, the tapes first.
fn evaluators(case: &Case) -> Vec<Box<dyn Evaluator>> {
    vec![
        Box::new(Tapes::new(&case.field)),
        Box::new(Generated(case.generated)),
    ]
}

/// Checks every evaluator at `p` and over `boxed` (which holds `p` and the
/// `inside` points) against the reference; `Err` says which disagreed and
/// how.
fn check(
    evaluators: &mut [Box<dyn Evaluator>],
    reference: &Reference,
    p: [f64; 4],
    boxed: [Interval; 4],
    inside: &[[f64; 4]],
    params: &[f64],
) -> Result<(), String> {
    let value = reference.value(p, params);
    let partials = reference.gradient(p, params);
    let mut first_box: Option<Interval> = None;
    for e in evaluators.iter_mut() {
        let name = e.name();
        let point = e.point(p, params);
        if !same(point, value) {
            return Err(format!(
                "{name} point {point} != reference {value} at {p:?}"
            ));
        }
        let (f, g) = e.gradient(p, params);
        if !same(f, value) || (0..4).any(|i| !same(g[i], partials[i])) {
            return Err(format!(
                "{name} gradient ({f}, {g:?}) != reference ({value}, {partials:?}) at {p:?}"
            ));
        }

        // Intervals are sets of reals: an infinite coordinate is no box.
        if value.is_nan() || p.iter().any(|x| x.is_infinite()) {
            continue;
        }
        let degenerate = e.interval(p.map(Interval::point), params);
        // At a pole (1/0, ln 0, atanh 1) the point value is no real number,
        // and the empty set is the exact image.
        let pole = value.is_infinite() && degenerate.is_empty();
        if !(pole || degenerate.is_nai() || degenerate.contains(value)) {
            return Err(format!(
                "{name} [p, p] gives {degenerate:?}, which misses {value} at {p:?}"
            ));
        }
        let enclosure = e.interval(boxed, params);
        for &q in std::iter::once(&p).chain(inside) {
            let v = reference.value(q, params);
            if !(v.is_nan() || enclosure.is_nai() || enclosure.contains(v)) {
                return Err(format!(
                    "{name} over {boxed:?} gives {enclosure:?}, which misses F{q:?} = {v}"
                ));
            }
        }
        match first_box {
            Some(first) if !same_interval(first, enclosure) => {
                return Err(format!(
                    "{name} over {boxed:?} gives {enclosure:?}, the tape {first:?}"
                ))
            }
            _ => first_box = Some(enclosure),
        }
    }
    Ok(())
}

/// The gradient `g` of `f = F(p)` against central differences of the
/// evaluator's F. The step is 1e-6 scaled to the coordinate, so the
/// difference is off by about h^2 |F'''| (truncation) plus
/// 1e-16 |F| / h (rounding). A partial is not checked where either could
/// reach the tolerance: where the rounding term is large (F huge next to
/// h), or where the differences with steps h and 2h disagree, so that F
/// is not smooth at this scale (a kink, pole or domain edge within 2h,
/// or a huge F'''). Elsewhere they must match g within 1e-6 relative.
/// Returns how many partials were checked.
fn finite_differences(
    e: &mut dyn Evaluator,
    p: [f64; 4],
    (f, g): (f64, [f64; 4]),
    params: &[f64],
) -> Result<usize, String> {
    let mut checked = 0;
    for i in 0..4 {
        let mut difference = |h: f64| {
            let (mut hi, mut lo) = (p, p);
            hi[i] += h;
            lo[i] -= h;
            (e.point(hi, params) - e.point(lo, params)) / (hi[i] - lo[i])
        };
        let h = 1e-6 * p[i].abs().max(1.0);
        let (fd, fd2) = (difference(h), difference(2.0 * h));
        let scale = fd.abs().max(1.0);
        let smooth = fd.is_finite()
            && fd2.is_finite()
            && g[i].is_finite()
            && f64::EPSILON * f.abs() / h <= 1e-8 * scale
            && (fd - fd2).abs() <= 1e-7 * scale;
        if !smooth {
            continue;
        }
        if (g[i] - fd).abs() > 1e-6 * g[i].abs().max(1.0) {
            return Err(format!(
                "{} d/d{} at {p:?}: {}, finite difference {fd}",
                e.name(),
                ["x", "y", "z", "w"][i],
                g[i]
            ));
        }
        checked += 1;
    }
    Ok(checked)
}

fn assert_none(failures: &[String]) {
    assert!(
        failures.is_empty(),
        "{} disagreements, the first ones:\n{}",
        failures.len(),
        failures[..failures.len().min(20)].join("\n")
    );
}

#[test]
fn every_evaluator_agrees_at_tricky_inputs() {
    let mut failures = Vec::new();
    for case in cases(&mut Rng(1)) {
        let reference = Reference::new(&case.field);
        let mut evaluators = evaluators(&case);
        for params in &case.param_sets {
            for &a in TRICKY {
                for &b in TRICKY {
                    let p = [a, b, -b, a];
                    for half_width in [1e-9, 0.25] {
                        let boxed = p.map(|x| Interval::new(x - half_width, x + half_width));
                        if let Err(message) =
                            check(&mut evaluators, &reference, p, boxed, &[], params)
                        {
                            failures.push(format!("{}: {message}", case.name));
                        }
                    }
                }
            }
        }
    }
    assert_none(&failures);
}

/// Random points of the cube of half-side [`REACH`], random boxes around
/// them with points inside, and the gradient against finite differences
/// there (the tricky inputs sit on singularities by design); every field
/// must get a fair share of those, or the smoothness filter hides too much.
#[test]
fn every_evaluator_agrees_at_random_points() {
    let mut rng = Rng(2);
    let mut failures = Vec::new();
    for case in cases(&mut rng) {
        let reference = Reference::new(&case.field);
        let mut evaluators = evaluators(&case);
        let (mut smooth, mut partials) = (0, 0);
        for params in &case.param_sets {
            for _ in 0..RANDOM_POINTS {
                let p: [f64; 4] = std::array::from_fn(|_| rng.uniform(-REACH, REACH));
                let half: [f64; 4] = std::array::from_fn(|_| rng.uniform(0.0, 0.3));
                let boxed: [Interval; 4] =
                    std::array::from_fn(|i| Interval::new(p[i] - half[i], p[i] + half[i]));
                let inside: Vec<[f64; 4]> = (0..4)
                    .map(|_| std::array::from_fn(|i| rng.uniform(boxed[i].lo, boxed[i].hi)))
                    .collect();
                let checked = check(&mut evaluators, &reference, p, boxed, &inside, params)
                    .and_then(|()| {
                        evaluators.iter_mut().try_fold(0, |n, e| {
                            let f_and_g = e.gradient(p, params);
                            Ok(n + finite_differences(e.as_mut(), p, f_and_g, params)?)
                        })
                    });
                partials += 4 * evaluators.len();
                match checked {
                    Ok(n) => smooth += n,
                    Err(message) => failures.push(format!("{}: {message}", case.name)),
                }
            }
        }
        if smooth * 5 < partials {
            failures.push(format!(
                "{}: only {smooth} of {partials} partials were smooth enough to check",
                case.name
            ));
        }
    }
    assert_none(&failures);
}
