//! The volume view (docs/language.md section 2, "The volume view") against
//! exact answers, on the CPU and the GPU backend (`NAME::cpu`,
//! `NAME::gpu`): each retina voxel's ray is the contract's, it hits a
//! hypersphere exactly when the ray meets it (away from the silhouette),
//! at the exact root; the middle layer of an odd retina is the slice view;
//! the backends agree; the NRRD files read back; the composited picture of
//! a hypersphere is a shaded ball where the orbit camera sees it.

mod common;

use std::process::Command;

use glam::{DVec2, DVec3, DVec4};
use imp4::ir::{Scene, ViewMode, VolumeLook};
use imp4::render::nrrd;
use imp4::render::volume::{composite, OrbitCamera, Retina, Showing};
use imp4::render::{Frame, Overrides, Picture, Renderer};

use common::{render_on, scene_of, Backend};

/// A hypersphere of centre `c` and radius `r` in the box `domain`, seen by
/// `camera` (the body of a camera block).
fn sphere_scene(c: DVec4, r: f64, domain: &str, camera: &str) -> Scene {
    scene_of(&format!(
        "surface s {{
    f(x, y, z, w) = (x - {})^2 + (y - {})^2 + (z - {})^2 + (w - {})^2 - {r}^2;
    domain = {domain};
}}
camera {{ {camera} }}
light point {{ position = (2, 3, 1, 5); }}
render {{ samples = 48; }}",
        c.x, c.y, c.z, c.w
    ))
}

const PERSPECTIVE: &str =
    "from = (0.3, -0.2, 0.4, 4); to = (0, 0, 0, 0); up = (0, 1, 0.2, 0); over = (0.1, 0, 1, 0.3); fov = 50deg;";
const ORTHOGRAPHIC: &str =
    "from = (0, 0, 0, 4); to = (0, 0, 0, 0); over = (0.2, 0, 1, 0); projection = orthographic; height = 3;";

/// The retina of side `n`; None when a GPU test is skipped.
fn retina(scene: &Scene, n: u32, backend: Backend) -> Option<Retina> {
    let overrides = Overrides {
        view: Some(ViewMode::Volume),
        retina: Some(n),
        ..Overrides::default()
    };
    let renderer = Renderer::new(scene, scene.default_params(), overrides).unwrap();
    Some(Retina::new(n, render_on(backend, scene, &renderer)?))
}

/// Voxel (i, j, k)'s ray by the formulas: origin and unit direction.
fn contract_ray(scene: &Scene, n: u32, (i, j, k): (u32, u32, u32)) -> (DVec4, DVec4) {
    let camera = scene.default_look().camera;
    let frame = Frame::new(&camera);
    let n = f64::from(n);
    let u = 2.0 * (f64::from(i) + 0.5) / n - 1.0;
    let v = 1.0 - 2.0 * (f64::from(j) + 0.5) / n;
    let s = 2.0 * (f64::from(k) + 0.5) / n - 1.0;
    let across = u * frame.right + v * frame.up + s * frame.over;
    match camera.projection {
        imp4::ir::Projection::Perspective { fov } => (
            camera.from,
            (-frame.back + (fov / 2.0).tan() * across).normalize(),
        ),
        imp4::ir::Projection::Orthographic { height } => {
            (camera.from + (height / 2.0) * across, -frame.back)
        }
    }
}

/// The exact first root of |o + t d - c| = r with t >= 0 inside `[lo, hi]`,
/// and how close the ray comes to grazing (the sphere or a box face) there.
fn exact_hit(o: DVec4, d: DVec4, c: DVec4, r: f64, lo: DVec4, hi: DVec4) -> (Option<f64>, f64) {
    let inv = d.recip();
    let (a, b) = ((lo - o) * inv, (hi - o) * inv);
    let enter = a.min(b).max_element().max(0.0);
    let exit = a.max(b).min_element();
    let oc = o - c;
    let half_b = oc.dot(d);
    let disc = half_b * half_b - (oc.length_squared() - r * r);
    let miss_distance = (oc - half_b * d).length();
    let graze = (miss_distance - r).abs();
    if disc < 0.0 || enter > exit {
        return (None, graze);
    }
    let root = disc.sqrt();
    let roots = [-half_b - root, -half_b + root];
    let t = roots.into_iter().find(|&t| t >= enter && t <= exit);
    // Near a box face the root may be just in or just out.
    let face = roots
        .iter()
        .map(|t| (t - enter).abs().min((t - exit).abs()))
        .fold(f64::INFINITY, f64::min);
    (t, graze.min(face))
}

/// Every voxel away from the silhouette is a hit exactly when its ray meets
/// the sphere, with t within 1e-4 of the exact root.
fn assert_exact_retina(scene: &Scene, n: u32, backend: Backend, c: DVec4, r: f64) {
    let Some(retina) = retina(scene, n, backend) else {
        return;
    };
    let domain = scene.surfaces[0].domain;
    let camera = scene.default_look().camera;
    let distance = (camera.from - c).length();
    // One voxel's angle at the sphere's distance, or an orthographic voxel.
    let voxel = match camera.projection {
        imp4::ir::Projection::Perspective { fov } => 2.0 * (fov / 2.0).tan() / f64::from(n),
        imp4::ir::Projection::Orthographic { height } => height / f64::from(n) / distance,
    } * distance;
    let (mut hits, mut checked) = (0, 0);
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                let (o, d) = contract_ray(scene, n, (i, j, k));
                let (exact, graze) = exact_hit(o, d, c, r, domain.lo, domain.hi);
                if graze < 1.5 * voxel {
                    continue;
                }
                checked += 1;
                let t = retina.depths()[retina.index(i, j, k)];
                match exact {
                    Some(exact) => {
                        hits += 1;
                        assert!(
                            (f64::from(t) - exact).abs() < 1e-4,
                            "{backend:?} voxel ({i}, {j}, {k}): t {t}, exact {exact}"
                        );
                    }
                    None => assert!(
                        t.is_infinite(),
                        "{backend:?} voxel ({i}, {j}, {k}) is a hit at {t}; its ray misses"
                    ),
                }
            }
        }
    }
    let all = n * n * n;
    assert!(checked > all / 2, "only {checked} of {all} voxels checked");
    assert!(hits >= 100, "only {hits} hits of {all}");
}

fn centred_perspective(backend: Backend) {
    let scene = sphere_scene(DVec4::ZERO, 1.0, "box(-2, 2)", PERSPECTIVE);
    assert_exact_retina(&scene, 21, backend, DVec4::ZERO, 1.0);
}

fn off_centre_orthographic(backend: Backend) {
    let c = DVec4::new(0.4, -0.3, 0.5, 0.2);
    let scene = sphere_scene(c, 0.8, "box(-2, 2)", ORTHOGRAPHIC);
    assert_exact_retina(&scene, 20, backend, c, 0.8);
}

fn off_centre_perspective(backend: Backend) {
    let c = DVec4::new(-0.3, 0.2, 0.35, -0.1);
    let scene = sphere_scene(c, 0.9, "box(-2, 2)", PERSPECTIVE);
    assert_exact_retina(&scene, 19, backend, c, 0.9);
}

fn clipped_by_its_domain(backend: Backend) {
    // The box cuts the sphere at x = 0.3 and z = 0.5: rays meet the cut
    // faces' inside first and find the far root, or none.
    let scene = sphere_scene(
        DVec4::ZERO,
        1.0,
        "box([-2, 0.3], [-2, 2], [-2, 0.5], [-2, 2])",
        PERSPECTIVE,
    );
    assert_exact_retina(&scene, 21, backend, DVec4::ZERO, 1.0);
}

/// The middle layer of an odd retina is the slice view at N x N, hit for
/// hit and bit for bit in t.
fn middle_layer_is_the_slice(backend: Backend) {
    let c = DVec4::new(0.2, 0.1, 0.3, 0.0);
    let scene = sphere_scene(c, 0.9, "box(-2, 2)", PERSPECTIVE);
    let n = 17;
    let Some(retina) = retina(&scene, n, backend) else {
        return;
    };
    let overrides = Overrides {
        width: Some(n),
        height: Some(n),
        ..Overrides::default()
    };
    let renderer = Renderer::new(&scene, scene.default_params(), overrides).unwrap();
    let slice = render_on(backend, &scene, &renderer).unwrap();
    let middle = retina.layer((n - 1) / 2);
    assert!(slice.depth.iter().any(|t| t.is_finite()));
    let bits = |p: &Picture| p.depth.iter().map(|t| t.to_bits()).collect::<Vec<_>>();
    assert_eq!(
        bits(&middle),
        bits(&slice),
        "{backend:?}: the depths differ"
    );
    assert_eq!(middle.color, slice.color, "{backend:?}: the colours differ");
}

on_both_backends! {
    a_centred_hypersphere_in_perspective => centred_perspective;
    an_off_centre_hypersphere_orthographic => off_centre_orthographic;
    an_off_centre_hypersphere_in_perspective => off_centre_perspective;
    a_hypersphere_clipped_by_its_domain => clipped_by_its_domain;
    the_middle_layer_of_an_odd_retina_is_the_slice_view => middle_layer_is_the_slice;
}

#[test]
fn cpu_and_gpu_retinas_agree_on_99_percent_of_voxels() {
    assert_retinas_agree("examples/tiger.imp4");
}

/// The volume-view examples (examples/volume/) check, and their retinas,
/// at a smaller side, agree on both backends.
#[test]
fn the_volume_examples_check_and_agree_on_both_backends() {
    let examples = common::imp4_files("examples/volume");
    assert!(!examples.is_empty());
    for example in examples {
        let checked = common::check_relative(&example);
        assert!(!checked.has_errors(), "{}", common::rendered(&checked));
        let scene = checked.scene.unwrap();
        assert_eq!(scene.render.view, ViewMode::Volume, "{example}");
        assert_retinas_agree(&example);
    }
}

/// The CPU and GPU retinas of `relative`'s scene at side 24 agree on 99%
/// of the voxels: hit or miss alike, depths within 1e-3 relative.
fn assert_retinas_agree(relative: &str) {
    let tiger = common::check_relative(relative).scene.unwrap();
    let n = 24;
    let (Some(gpu), Some(cpu)) = (
        retina(&tiger, n, Backend::Gpu),
        retina(&tiger, n, Backend::Cpu),
    ) else {
        return;
    };
    let agree = (gpu.depths().iter().zip(cpu.depths()))
        .filter(|(g, c)| match (g.is_finite(), c.is_finite()) {
            (true, true) => (*g - *c).abs() <= 1e-3 * c.abs().max(1.0),
            (false, false) => true,
            _ => false,
        })
        .count();
    let all = cpu.depths().len();
    assert!(
        cpu.depths().iter().filter(|t| t.is_finite()).count() > all / 10,
        "{relative}: the object fills too little of the retina"
    );
    assert!(
        agree * 100 >= all * 99,
        "{relative}: only {agree} of {all} voxels agree"
    );
}

/// `imp4c` with `args` on a hypersphere scene; the temporary folder holds
/// its outputs.
fn imp4c(args: &[&str]) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("glome.imp4");
    std::fs::write(
        &scene,
        "surface s { f(x, y, z, w) = x^2 + y^2 + z^2 + w^2 - 1; domain = box(-2, 2); }
camera { from = (0, 0, 0, 4); to = (0, 0, 0, 0); }
light point { position = (2, 3, 1, 5); }
render { width = 64; height = 48; view = volume; retina = 9; }",
    )
    .unwrap();
    let output = Command::new(env!("CARGO_BIN_EXE_imp4c"))
        .arg(&scene)
        .args(["--backend", "cpu"])
        .args(args)
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "imp4c {args:?}: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    dir
}

#[test]
fn the_nrrd_volumes_read_back() {
    let dir = imp4c(&[
        "-o",
        "out.png",
        "--volume",
        "t.nrrd",
        "--volume-rgba",
        "rgba.nrrd",
    ]);
    let depths = nrrd::read(&std::fs::read(dir.path().join("t.nrrd")).unwrap()).unwrap();
    for (key, value) in [
        ("type", "float"),
        ("dimension", "3"),
        ("sizes", "9 9 9"),
        ("encoding", "raw"),
        ("endian", "little"),
    ] {
        assert_eq!(depths.field(key), Some(value), "{key}");
    }
    let t = depths.floats();
    assert_eq!(t.len(), 729);
    // The centre voxel looks straight at the sphere: t = 4 - 1.
    let centre = 4 + 9 * (4 + 9 * 4);
    assert!((t[centre] - 3.0).abs() < 1e-4, "{}", t[centre]);
    // The corners look past it.
    assert_eq!(t[0], f32::INFINITY);
    assert_eq!(t[728], f32::INFINITY);
    // Voxels keep i fastest: (5, 4, 4) is one past the centre along right.
    assert!(t[centre + 1].is_finite() && t[centre + 1] > t[centre]);

    let rgba = nrrd::read(&std::fs::read(dir.path().join("rgba.nrrd")).unwrap()).unwrap();
    assert_eq!(rgba.field("type"), Some("uchar"));
    assert_eq!(rgba.field("sizes"), Some("4 9 9 9"));
    assert_eq!(rgba.data.len(), 4 * 729);
    for (voxel, t) in t.iter().enumerate() {
        let alpha = rgba.data[4 * voxel + 3];
        assert_eq!(alpha == 255, t.is_finite(), "voxel {voxel}");
    }
    assert!(dir.path().join("out.png").exists());
}

/// The composited picture of a hypersphere centred on the camera's axis:
/// the retina ball (radius tan(asin(r / D)) / tan(fov / 2) in the cube)
/// seen by the orbit camera is a disk of angular radius asin(R / distance)
/// about its axis. Pixels well inside it are shaded, and vary; pixels well
/// outside it and off the cube's outline are the background.
#[test]
fn the_composite_of_a_hypersphere_is_a_shaded_ball_where_the_orbit_camera_sees_it() {
    let (r, d, fov) = (1.0f64, 4.0f64, 40f64.to_radians());
    let scene = sphere_scene(
        DVec4::ZERO,
        r,
        "box(-2, 2)",
        "from = (0, 0, 0, 4); to = (0, 0, 0, 0); fov = 40deg;",
    );
    let n = 48;
    let retina = retina(&scene, n, Backend::Cpu).unwrap();
    let look = VolumeLook {
        yaw: 35f64.to_radians(),
        pitch: -25f64.to_radians(),
        opacity: 0.1,
    };
    let background = DVec3::new(0.05, 0.05, 0.1);
    let (width, height) = (160, 120);
    let showing = Showing {
        volume: look,
        background,
        depth_cue: false,
    };
    let picture = composite(&retina, &showing, width, height);
    let camera = OrbitCamera::new(&look, width, height);
    let ball = (r / d).asin().tan() / (fov / 2.0).tan();
    let disk = (ball / camera.eye.length()).asin();
    let voxel_angle = (2.0 / f64::from(n)) / camera.eye.length();
    let corners: Vec<DVec2> = (0..8)
        .map(|c| {
            let bit = |b: usize| if c & b != 0 { 1.0 } else { -1.0 };
            camera.project(DVec3::new(bit(1), bit(2), bit(4)))
        })
        .collect();
    let near_outline = |p: DVec2| {
        (0..8).any(|a: usize| {
            [1, 2, 4].iter().any(|b| {
                let (a, b) = (corners[a], corners[a | b]);
                let ab = b - a;
                let along = ((p - a).dot(ab) / ab.length_squared().max(1e-12)).clamp(0.0, 1.0);
                (p - (a + along * ab)).length() < 2.5
            })
        })
    };
    let background8 = imp4::render::image::srgb8_pixel(background.as_vec3());
    let (mut inside, mut outside) = (Vec::new(), 0);
    for y in 0..height {
        for x in 0..width {
            let angle = camera.ray(x, y).angle_between(-camera.eye);
            let index = picture.index(x, y);
            let color = imp4::render::image::srgb8_pixel(picture.color[index]);
            let centre = DVec2::new(f64::from(x) + 0.5, f64::from(y) + 0.5);
            if angle < disk - 2.0 * voxel_angle {
                assert_ne!(color, background8, "pixel ({x}, {y}) inside the ball");
                assert!(picture.depth[index].is_finite());
                inside.push(color);
            } else if angle > disk + 2.0 * voxel_angle && !near_outline(centre) {
                assert_eq!(color, background8, "pixel ({x}, {y}) outside the ball");
                assert!(picture.depth[index].is_infinite());
                outside += 1;
            }
        }
    }
    assert!(
        inside.len() > 500 && outside > 5000,
        "{} {outside}",
        inside.len()
    );
    let brightness = |c: &[u8; 3]| u32::from(c[0]) + u32::from(c[1]) + u32::from(c[2]);
    let (dark, bright) = (
        inside.iter().map(brightness).min().unwrap(),
        inside.iter().map(brightness).max().unwrap(),
    );
    assert!(
        bright > dark + 60,
        "a flat disk, not a shaded ball: {dark}..{bright}"
    );
}
