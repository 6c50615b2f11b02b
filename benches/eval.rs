//! Evaluation speed of every stdlib shape: the tape interpreter
//! (`imp4::eval`) against the generated Rust (`tests/generated/shapes.rs`,
//! from `tests/scenes/shapes.imp4`), at points and over boxes.
//!
//! Each measured iteration evaluates a batch of [`BATCH`] different inputs
//! near the surface (points, or boxes of half-width 0.1 around them), so
//! nothing can be hoisted out of the loop; throughput is per evaluation.
//! Run with `cargo bench --bench eval`; docs/performance.md has results.

use std::hint::black_box;
use std::path::Path;

use criterion::measurement::WallTime;
use criterion::{criterion_group, criterion_main, BenchmarkGroup, Criterion, Throughput};
use imp4::eval::{IntervalEvaluator, PointEvaluator, Tape};
use imp4::interval::Interval;
use imp4::ir::{Scene, Surface};

#[allow(dead_code)] // the gradients and the conformance registry are not used here
#[rustfmt::skip]
#[path = "../tests/generated/shapes.rs"]
mod shapes;

#[path = "../tests/common/rng.rs"]
mod rng;

use rng::Rng;

const BATCH: usize = 1000;
const HALF_WIDTH: f64 = 0.1;

fn scene() -> Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/scenes/shapes.imp4");
    let checked = imp4::check::check_file(&path).expect("cannot read the shapes scene");
    checked.scene.expect("the shapes scene checks")
}

/// [`BATCH`] points of the domain whose box of half-width [`HALF_WIDTH`]
/// may meet the surface (its interval image contains 0): the cells the
/// 16-tree keeps subdividing, where evaluation time goes.
fn inputs_near(surface: &Surface, params: &[f64]) -> Vec<[f64; 4]> {
    let field = &surface.field;
    let mut interval = IntervalEvaluator::new(Tape::new(&field.context, &[field.root]));
    let (lo, hi) = (surface.domain.lo.to_array(), surface.domain.hi.to_array());
    let mut rng = Rng(7);
    let mut points = Vec::with_capacity(BATCH);
    while points.len() < BATCH {
        let p: [f64; 4] = std::array::from_fn(|i| rng.uniform(lo[i], hi[i]));
        if interval.eval(boxed(p), params)[0].may_contain_zero() {
            points.push(p);
        }
    }
    points
}

fn boxed(p: [f64; 4]) -> [Interval; 4] {
    p.map(|c| Interval::new(c - HALF_WIDTH, c + HALF_WIDTH))
}

/// The four measurements of one surface; `$point` and `$interval` are
/// the generated functions, called directly so they can be inlined.
macro_rules! measure {
    ($group:expr, $scene:expr, $name:literal, $point:path, $interval:path) => {{
        let scene: &Scene = $scene;
        let group: &mut BenchmarkGroup<WallTime> = $group;
        let surface = scene.surface($name).expect("the surface is in the scene");
        let params = scene.default_params();
        let morph = params[0];
        let points = inputs_near(surface, &params);
        let boxes: Vec<[Interval; 4]> = points.iter().map(|&p| boxed(p)).collect();
        let field = &surface.field;
        let mut point_tape = PointEvaluator::new(Tape::new(&field.context, &[field.root]));
        let mut interval_tape = IntervalEvaluator::new(Tape::new(&field.context, &[field.root]));

        group.bench_function(concat!($name, "/tape_point"), |b| {
            b.iter(|| {
                let mut sum = 0.0;
                for &p in &points {
                    sum += point_tape.eval(black_box(p), &params)[0];
                }
                sum
            })
        });
        group.bench_function(concat!($name, "/tape_interval"), |b| {
            b.iter(|| {
                let mut sum = 0.0;
                for &v in &boxes {
                    sum += interval_tape.eval(black_box(v), &params)[0].hi;
                }
                sum
            })
        });
        group.bench_function(concat!($name, "/generated_point"), |b| {
            b.iter(|| {
                let mut sum = 0.0;
                for &[x, y, z, w] in &points {
                    sum += $point(black_box(x), y, z, w, morph);
                }
                sum
            })
        });
        group.bench_function(concat!($name, "/generated_interval"), |b| {
            b.iter(|| {
                let mut sum = 0.0;
                for &[x, y, z, w] in &boxes {
                    sum += $interval(black_box(x), y, z, w, morph).hi;
                }
                sum
            })
        });
    }};
}

fn shapes(c: &mut Criterion) {
    let scene = scene();
    let mut group = c.benchmark_group("eval");
    group.throughput(Throughput::Elements(BATCH as u64));
    let g = &mut group;
    let s = &scene;
    measure!(
        g,
        s,
        "hypersphere",
        shapes::hypersphere_point,
        shapes::hypersphere_interval
    );
    measure!(
        g,
        s,
        "hypersphere_sdf",
        shapes::hypersphere_sdf_point,
        shapes::hypersphere_sdf_interval
    );
    measure!(
        g,
        s,
        "hyperellipsoid",
        shapes::hyperellipsoid_point,
        shapes::hyperellipsoid_interval
    );
    measure!(
        g,
        s,
        "tesseract",
        shapes::tesseract_point,
        shapes::tesseract_interval
    );
    measure!(
        g,
        s,
        "superellipsoid",
        shapes::superellipsoid_point,
        shapes::superellipsoid_interval
    );
    measure!(
        g,
        s,
        "hypercube",
        shapes::hypercube_point,
        shapes::hypercube_interval
    );
    measure!(
        g,
        s,
        "duocylinder",
        shapes::duocylinder_point,
        shapes::duocylinder_interval
    );
    measure!(
        g,
        s,
        "spherinder",
        shapes::spherinder_point,
        shapes::spherinder_interval
    );
    measure!(
        g,
        s,
        "cubinder",
        shapes::cubinder_point,
        shapes::cubinder_interval
    );
    measure!(
        g,
        s,
        "torinder",
        shapes::torinder_point,
        shapes::torinder_interval
    );
    measure!(
        g,
        s,
        "spheritorus",
        shapes::spheritorus_point,
        shapes::spheritorus_interval
    );
    measure!(
        g,
        s,
        "torisphere",
        shapes::torisphere_point,
        shapes::torisphere_interval
    );
    measure!(g, s, "tiger", shapes::tiger_point, shapes::tiger_interval);
    measure!(
        g,
        s,
        "ditorus",
        shapes::ditorus_point,
        shapes::ditorus_interval
    );
    measure!(g, s, "csg", shapes::csg_point, shapes::csg_interval);
    measure!(
        g,
        s,
        "morphing",
        shapes::morphing_point,
        shapes::morphing_interval
    );
    group.finish();
}

criterion_group!(benches, shapes);
criterion_main!(benches);
