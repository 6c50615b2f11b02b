//! Certified roots against exact answers, on the CPU and the GPU backend
//! (`NAME::cpu`, `NAME::gpu`): thin shells, a tangency and a thin handle,
//! where sampling misses pixels, must show every pixel whose ray the
//! exact answer says meets the surface, and no pixel far from it.

mod common;

use glam::DVec4;
use imp4::ir::{Roots, Scene};
use imp4::render::{Overrides, Picture, Ray, Renderer};

use common::{render_on, scene_of, Backend};

/// `f` seen from (0, 0, 0, 5) at 96 x 72 with the default settings.
fn seen(f: &str) -> Scene {
    scene_of(&format!(
        "surface s {{ f(x, y, z, w) = {f}; domain = box(-2, 2); }}
camera {{ from = (0, 0, 0, 5); to = (0, 0, 0, 0); }}
light point {{ position = (0, 0, 0, 5); color = rgb(1, 1, 1); }}
render {{ width = 96; height = 72; }}"
    ))
}

/// The picture and the rays of its pixels; None when a GPU test is skipped.
fn render(scene: &Scene, roots: Roots, backend: Backend) -> Option<(Picture, Vec<Ray>)> {
    let overrides = Overrides {
        roots: Some(roots),
        ..Overrides::default()
    };
    let renderer = Renderer::new(scene, scene.default_params(), overrides).unwrap();
    let picture = render_on(backend, scene, &renderer)?;
    let view = renderer.prepared().view;
    let rays = (0..picture.height)
        .flat_map(|j| (0..picture.width).map(move |i| view.ray(i, j)))
        .collect();
    Some((picture, rays))
}

/// The distance from the line of `ray` to the point `c`.
fn miss_distance(ray: &Ray, c: DVec4) -> f64 {
    let oc = ray.origin - c;
    (oc - oc.dot(ray.dir) * ray.dir).length()
}

/// Every pixel whose ray the exact answer says `must` meet the surface is
/// a hit, and none that it says stays `clear` of it; returns the hits.
fn assert_hits(
    picture: &Picture,
    rays: &[Ray],
    must: impl Fn(&Ray) -> bool,
    clear: impl Fn(&Ray) -> bool,
) -> usize {
    let mut missed = vec![];
    for (index, ray) in rays.iter().enumerate() {
        let hit = picture.depth[index].is_finite();
        let at = (index as u32 % picture.width, index as u32 / picture.width);
        if must(ray) && !hit {
            missed.push(at);
        }
        assert!(!(clear(ray) && hit), "pixel {at:?} is a false hit");
    }
    assert!(
        missed.is_empty(),
        "missed {} pixels: {missed:?}",
        missed.len()
    );
    picture.depth.iter().filter(|d| d.is_finite()).count()
}

/// A shell between radius 1 and sqrt(outer) (the camera's hyperplane
/// z = 0 cuts it in a 2-dimensional shell): every pixel of the outer
/// sphere, at the outer sphere's depth.
fn shell(outer: f64, backend: Backend) {
    let scene = seen(&format!(
        "(x^2 + y^2 + z^2 + w^2 - 1) * (x^2 + y^2 + z^2 + w^2 - {outer})"
    ));
    let Some((picture, rays)) = render(&scene, Roots::Certified, backend) else {
        return;
    };
    let radius = outer.sqrt();
    let centre = DVec4::ZERO;
    // Within a hundredth of a pixel of the rim either answer is right.
    let hits = assert_hits(
        &picture,
        &rays,
        |ray| miss_distance(ray, centre) < radius - 1e-3,
        |ray| miss_distance(ray, centre) > radius + 1e-3,
    );
    assert!(hits > 900, "{hits} hits");
    // Where the ray crosses the shell well inside the rim, the hit is on
    // the outer sphere, as accurately as any root.
    let tolerance = if backend == Backend::Cpu { 1e-4 } else { 1e-3 };
    for (index, ray) in rays.iter().enumerate() {
        let distance = miss_distance(ray, centre);
        if distance < 0.9 {
            let along = ray.origin.dot(ray.dir);
            let exact = -along - (along * along - ray.origin.length_squared() + outer).sqrt();
            let depth = f64::from(picture.depth[index]);
            assert!(
                ((depth - exact) / exact).abs() < tolerance,
                "{depth} vs {exact}"
            );
        }
    }
    // Sampling misses most of it: what this mode is for.
    let (sampled, _) = render(&scene, Roots::Sampled, backend).unwrap();
    let sampled_hits = sampled.depth.iter().filter(|d| d.is_finite()).count();
    assert!(sampled_hits < hits / 2, "sampling found {sampled_hits}");
}

fn thin_shell(backend: Backend) {
    shell(1.004, backend);
}

fn thinner_shell(backend: Backend) {
    shell(1.00002, backend);
}

/// F >= 0 everywhere, 0 only on the unit 2-sphere of the hyperplane
/// w = 0, which the camera looks into: every ray that meets that sphere
/// touches 0 there and never crosses it.
fn tangent_everywhere(backend: Backend) {
    let scene = scene_of(
        "surface s { f(x, y, z, w) = (x^2 + y^2 + z^2 - 1)^2 + w^2; domain = box(-2, 2); }
camera { from = (0, 0, 5, 0); to = (0, 0, 0, 0); over = (0, 0, 0, 1); }
light point { position = (0, 0, 5, 0); color = rgb(1, 1, 1); }
render { width = 96; height = 72; }",
    );
    let Some((picture, rays)) = render(&scene, Roots::Certified, backend) else {
        return;
    };
    let hits = assert_hits(
        &picture,
        &rays,
        |ray| miss_distance(ray, DVec4::ZERO) < 1.0 - 1e-3,
        |ray| miss_distance(ray, DVec4::ZERO) > 1.0 + 0.05,
    );
    assert!(hits > 900, "{hits} hits");
}

/// A hypersphere touching the camera's hyperplane z = 0 at one point: the
/// ray through it (the middle pixel of an odd-sized image) touches 0.
fn touching_the_hyperplane(backend: Backend) {
    let scene = scene_of(
        "surface s { f(x, y, z, w) = x^2 + y^2 + (z - 1)^2 + w^2 - 1; domain = box(-2, 2); }
camera { from = (0, 0, 0, 5); to = (0, 0, 0, 0); }
light point { position = (0, 0, 0, 5); color = rgb(1, 1, 1); }
render { width = 33; height = 33; }",
    );
    let Some((picture, rays)) = render(&scene, Roots::Certified, backend) else {
        return;
    };
    let middle = picture.index(16, 16);
    assert!(rays[middle].dir.truncate().length() < 1e-12);
    let depth = f64::from(picture.depth[middle]);
    assert!(
        (depth - 5.0).abs() < 1e-3 * 5.0,
        "the touching point: {depth}"
    );
    // Rays a pixel or more away pass at a positive distance.
    let far = picture.depth.iter().filter(|d| d.is_finite()).count();
    assert!(far <= 9, "{far} hits around the touching point");
}

/// A ball of radius 0.8 with a handle: two bars of radius 0.02 (half a
/// pixel; a third of the samples' spacing) from inside it out to an apex
/// and back, at w = 0.03, between two planes of samples (w = 0 and 0.0625
/// for the rays along -w), so sampling misses them.
fn thin_handle(backend: Backend) {
    let bars = [
        (
            DVec4::new(0.3, 0.3, 0.0, 0.03),
            DVec4::new(1.4, 0.9, 0.0, 0.03),
        ),
        (
            DVec4::new(1.4, 0.9, 0.0, 0.03),
            DVec4::new(0.5, -0.2, 0.0, 0.03),
        ),
    ];
    let bar = |(a, b): (DVec4, DVec4)| {
        let (d, l2) = (b - a, (b - a).length_squared());
        format!(
            "bar(x - {}, y - {}, z, w, {}, {}, {l2})",
            a.x, a.y, d.x, d.y
        )
    };
    let scene = scene_of(&format!(
        "// The squared distance to the bar from (0, 0, 0, 0.03) to (dx, dy, 0, 0.03)
// (l2 its length squared), less its radius squared.
fn bar(x: float, y: float, z: float, w: float, dx: float, dy: float, l2: float) -> float {{
    let h = clamp((x * dx + y * dy) / l2, 0, 1);
    (x - dx * h)^2 + (y - dy * h)^2 + z^2 + (w - 0.03)^2 - 0.02^2
}}
surface s {{
    f(x, y, z, w) = min(x^2 + y^2 + z^2 + w^2 - 0.64, min({}, {}));
    domain = box(-2, 2);
}}
camera {{ from = (0, 0, 0, 5); to = (0, 0, 0, 0); }}
light point {{ position = (0, 0, 0, 5); color = rgb(1, 1, 1); }}
render {{ width = 96; height = 72; }}",
        bar(bars[0]),
        bar(bars[1])
    ));
    let Some((picture, rays)) = render(&scene, Roots::Certified, backend) else {
        return;
    };
    // The rays lie in the hyperplane z = 0, with the bars.
    let on_bar = |ray: &Ray, margin: f64| {
        let ball = miss_distance(ray, DVec4::ZERO) < 0.8 - margin;
        ball || bars
            .iter()
            .any(|&(a, b)| segment_distance(ray, a, b) < 0.02 - margin)
    };
    let hits = assert_hits(
        &picture,
        &rays,
        |ray| on_bar(ray, 1e-4),
        |ray| !on_bar(ray, -0.05),
    );
    let off_the_ball = rays
        .iter()
        .filter(|ray| on_bar(ray, 1e-4) && miss_distance(ray, DVec4::ZERO) > 0.85)
        .count();
    assert!(
        off_the_ball >= 15,
        "{off_the_ball} pixels show the handle alone"
    );
    let (sampled, _) = render(&scene, Roots::Sampled, backend).unwrap();
    let sampled_hits = sampled.depth.iter().filter(|d| d.is_finite()).count();
    assert!(
        sampled_hits < hits,
        "sampling found {sampled_hits} of {hits}"
    );
}

/// The least distance between the line of `ray` and the segment [a, b].
fn segment_distance(ray: &Ray, a: DVec4, b: DVec4) -> f64 {
    // The distance from the line to a + s e is convex in s: a ternary
    // search over [0, 1] finds its least value.
    let e = b - a;
    let at = |s: f64| miss_distance(ray, a + s * e);
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    for _ in 0..100 {
        let (m1, m2) = (lo + (hi - lo) / 3.0, hi - (hi - lo) / 3.0);
        if at(m1) < at(m2) {
            hi = m2;
        } else {
            lo = m1;
        }
    }
    at(0.5 * (lo + hi))
}

on_both_backends! {
    a_thin_shell_shows_every_pixel_of_its_outer_sphere => thin_shell;
    a_thinner_shell_shows_every_pixel_of_its_outer_sphere => thinner_shell;
    a_surface_tangent_to_every_ray_shows_its_sphere => tangent_everywhere;
    a_hypersphere_touching_the_hyperplane_shows_the_touching_point => touching_the_hyperplane;
    a_thin_handle_is_never_missed => thin_handle;
}
