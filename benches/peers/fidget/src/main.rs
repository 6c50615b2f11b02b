//! imp4 beside fidget 0.5.1 on one 3D cross-section (README.md): the tiger
//! (R = 1, r = 0.4) cut by w = 0.3, seen orthographically down -z over
//! [-2, 2]^3 at 1024 x 1024. imp4 ray casts the 4D scene
//! `cross_section.imp4`; fidget renders the 3D function F(x, y, z, 0.3) as
//! a 1024^3 heightmap, with its JIT and with its VM. The runs are
//! interleaved, so that all three see the same machine load, and each
//! row reports the median over the rounds.
//!
//! With `--gpu`, it adds the GPU peers, in the same rounds: imp4's GPU
//! backend and fidget-wgpu's voxel renderer on the same view ([`gpu`]).
//!
//! With `--mesh`, it meshes the same cross-section with imp4's mesher and
//! fidget's instead ([`mesh`]).
//!
//! Usage: `cargo run --release -- [--rounds N] [--perspective] [--gpu] [--png DIR]`,
//! or `cargo run --release -- --mesh [--rounds N]`.

mod gpu;
mod mesh;

use std::path::PathBuf;
use std::time::{Duration, Instant};

use fidget::context::Tree;
use fidget::eval::{Function, MathFunction};
use fidget::raster::voxel::{self, EvalConfig, RenderConfig, RenderSize};
use fidget::render::{RenderHints, ThreadPool};
use fidget::shape::{Shape, ShapeVars};
use imp4::ir::{Camera, Projection};
use imp4::render::{Overrides, Picture, RenderStats, Renderer, TreeScope};
use nalgebra::{Matrix4, Vector3};

/// The scene, checked from memory so that the binary runs from any folder.
const SCENE: &str = include_str!("../cross_section.imp4");
/// The image's side in pixels, and fidget's depth in voxels.
const SIDE: u32 = 1024;
/// Half the side of the cube [-2, 2]^3 that both renders cover.
const HALF: f32 = 2.0;
/// The cutting hyperplane w = W and the tiger's radii, as in the scene.
const W: f32 = 0.3;
const MAJOR: f32 = 1.0;
const MINOR: f32 = 0.4;

struct Args {
    rounds: usize,
    perspective: bool,
    gpu: bool,
    png: Option<PathBuf>,
    mesh: bool,
}

fn args() -> Args {
    let mut args = Args {
        rounds: 5,
        perspective: false,
        gpu: false,
        png: None,
        mesh: false,
    };
    let mut rounds = None;
    let mut it = std::env::args().skip(1);
    while let Some(arg) = it.next() {
        match arg.as_str() {
            "--rounds" => {
                rounds = it
                    .next()
                    .and_then(|n| n.parse::<usize>().ok())
                    .filter(|&n| n > 0)
                    .expect("--rounds takes a positive number")
                    .into()
            }
            "--perspective" => args.perspective = true,
            "--gpu" => args.gpu = true,
            "--mesh" => args.mesh = true,
            "--png" => args.png = Some(it.next().expect("--png takes a folder").into()),
            _ => {
                eprintln!(
                    "usage: imp4-peer-fidget [--rounds N] [--perspective] [--gpu] [--png DIR] | --mesh [--rounds N]"
                );
                std::process::exit(2);
            }
        }
    }
    // A mesh round takes seconds at depth 10: three by default.
    args.rounds = rounds.unwrap_or(if args.mesh { 3 } else { 5 });
    args
}

/// The 1-minute load average.
fn load() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|s| s.split_whitespace().next().map(str::to_owned))
        .unwrap_or_else(|| "?".into())
}

fn median(mut times: Vec<Duration>) -> Duration {
    times.sort();
    times[times.len() / 2]
}

fn ms(d: Duration) -> String {
    format!("{:.1}", d.as_secs_f64() * 1e3)
}

/// F(x, y, z, W) for fidget: the stdlib's tiger(p, MAJOR, MAJOR, MINOR)
/// term for term, (a^2 + b^2 - r^2) / (2 r) with a = |(x, y)| - R and
/// b = |(z, w)| - R, w a constant (fidget's shapes are 3D).
fn fidget_tiger() -> Tree {
    let (x, y, z) = Tree::axes();
    let a = (x.square() + y.square()).sqrt() - MAJOR;
    let b = (z.square() + W * W).sqrt() - MAJOR;
    (a.square() + b.square() - MINOR * MINOR) / (2.0 * MINOR)
}

/// Screen (voxels) to model: fidget's screen-to-world maps the 1024^3
/// voxels to [-1, 1]^3 and samples at voxel corners; this scales that to
/// [-2, 2]^3, shifts by half a voxel so that column (i, j) samples the
/// centre of pixel (i, j) as imp4's rays do, and mirrors x, because the
/// imp4 camera's right is -e_x (cross_section.imp4). Then pixel (i, j)
/// is the same ray in both images, so their hits compare pixel by pixel.
fn world_to_model() -> Matrix4<f32> {
    let half_voxel = HALF / SIDE as f32;
    Matrix4::new_nonuniform_scaling(&Vector3::new(-HALF, HALF, HALF))
        .append_translation(&Vector3::new(-half_voxel, half_voxel, half_voxel))
}

/// fidget's view, on the CPU and on the GPU: 1024^3 voxels over [-2, 2]^3.
fn render_config() -> RenderConfig {
    RenderConfig {
        image_size: RenderSize::new(SIDE, SIDE, SIDE),
        world_to_model: world_to_model(),
    }
}

/// One fidget backend: the shape built once, untimed; `render` times the
/// whole heightmap, which includes fidget's tape simplification and (JIT)
/// the compilation of the tapes of each tile, since that is per render.
struct Fidget<F: Function + RenderHints> {
    shape: Shape<F>,
    vars: ShapeVars<f32>,
    config: RenderConfig,
}

impl<F: Function + MathFunction + RenderHints> Fidget<F> {
    fn new(tree: &Tree) -> Self {
        Fidget {
            shape: Shape::<F>::from(tree.clone()),
            vars: ShapeVars::new(),
            config: render_config(),
        }
    }

    fn render(&self) -> (Duration, voxel::Image) {
        // All cores: the global rayon pool, the one imp4 renders on.
        let eval = EvalConfig {
            threads: Some(&ThreadPool::Global),
            ..EvalConfig::default()
        };
        let shape = self.shape.bind(&self.vars).expect("no vars to bind");
        let start = Instant::now();
        let image = voxel::render(shape, &self.config, &eval).expect("not cancelled");
        (start.elapsed(), image)
    }
}

/// Pixels with a surface: a heightmap column reaches F < 0 at depth > 0.
fn fidget_hits(image: &voxel::Image) -> usize {
    fidget_hit(image).filter(|&h| h).count()
}

/// fidget's hit mask, row-major.
fn fidget_hit(image: &voxel::Image) -> impl Iterator<Item = bool> + '_ {
    image.iter().map(|p| p.depth > 0)
}

/// imp4's hit mask, row-major: the pixels with a finite depth (what
/// `RenderStats::hits` counts).
fn imp4_hit(picture: &Picture) -> impl Iterator<Item = bool> + '_ {
    picture.depth.iter().map(|d| d.is_finite())
}

/// Pixels where two heightmaps differ in depth.
fn depths_differ(a: &voxel::Image, b: &voxel::Image) -> usize {
    a.iter()
        .zip(b.iter())
        .filter(|(a, b)| a.depth != b.depth)
        .count()
}

/// The least and the greatest of `a`'s depth less `b`'s, in voxels, over
/// the pixels both hit (None where they share none).
fn depth_offsets(a: &voxel::Image, b: &voxel::Image) -> Option<(i64, i64)> {
    a.iter()
        .zip(b.iter())
        .filter(|(a, b)| a.depth > 0 && b.depth > 0)
        .map(|(a, b)| i64::from(a.depth) - i64::from(b.depth))
        .fold(None, |range, d| match range {
            None => Some((d, d)),
            Some((lo, hi)) => Some((lo.min(d), hi.max(d))),
        })
}

/// Pixels hit in `a` but not in `b` (both row-major, the same rays).
fn only_in(a: impl Iterator<Item = bool>, b: impl Iterator<Item = bool>) -> usize {
    a.zip(b).filter(|&(a, b)| a && !b).count()
}

/// One line of the table, in aligned columns.
fn row(name: &str, build: Option<Duration>, render: Duration, hits: usize, extra: &str) {
    let build = build.map_or(String::new(), |b| format!("build {:>7} ms", ms(b)));
    println!(
        "{name:<20} {build:<16}  render {:>7} ms  hits {hits:>7}{extra}",
        ms(render)
    );
}

/// fidget's normals as colours (`GeometryPixel::to_color`), black where
/// the column is empty.
fn write_fidget_png(path: PathBuf, image: &voxel::Image) {
    let rgb: Vec<u8> = image.iter().flat_map(|p| p.to_color()).collect();
    let file = std::io::BufWriter::new(std::fs::File::create(&path).expect("create the PNG"));
    let mut encoder = png::Encoder::new(file, SIDE, SIDE);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header().expect("write the PNG");
    writer.write_image_data(&rgb).expect("write the PNG");
    eprintln!("wrote {}", path.display());
}

fn write_imp4_png(path: PathBuf, picture: &Picture) {
    let file = std::io::BufWriter::new(std::fs::File::create(&path).expect("create the PNG"));
    imp4::render::image::write_png(file, picture).expect("write the PNG");
    eprintln!("wrote {}", path.display());
}

fn main() {
    let args = args();
    let load_start = load();

    // imp4, untimed: check the scene, compile F and build the 16-tree
    // (Renderer::new builds it eagerly; its time is reported apart), over
    // the cells the view's hyperplane w = 0.3 meets, as imp4c does for a
    // still; the perspective variant has the same hyperplane.
    let checked = imp4::check::check_source("cross_section.imp4", SCENE);
    let Some(scene) = checked.scene else {
        panic!(
            "{}",
            imp4::diagnostics::render(&checked.sources, &checked.problems)
        );
    };
    if args.mesh {
        mesh::run(&scene, &fidget_tiger(), args.rounds, load);
        return;
    }
    let build_start = Instant::now();
    let overrides = Overrides {
        trees: TreeScope::View,
        ..Overrides::default()
    };
    let mut renderer =
        Renderer::new(&scene, scene.default_params(), overrides).expect("the scene renders");
    let build = build_start.elapsed();
    let leaves: usize = renderer
        .surfaces()
        .iter()
        .map(|s| s.tree.leaves().len())
        .sum();
    assert_eq!(renderer.size(), (SIDE, SIDE), "the scene's size is SIDE");

    // The perspective variant: the same camera with a fov instead of a
    // height, 2 atan(2 / 5), so that the plane z = 0 at the camera's
    // distance 5 fills the frame as the orthographic [-2, 2]^2 does. It
    // needs no new tree, only a new view.
    let orthographic = scene.default_look().camera;
    let perspective = Camera {
        projection: Projection::Perspective {
            fov: 2.0 * (f64::from(HALF) / 5.0).atan(),
        },
        ..orthographic
    };

    let tree = fidget_tiger();
    let jit = Fidget::<fidget::jit::JitFunction>::new(&tree);
    let vm = Fidget::<fidget::vm::VmFunction>::new(&tree);

    // The GPU peers, opened and warmed up on the orthographic view.
    let mut gpu_peers = args.gpu.then(|| {
        gpu::GpuPeers::new(&scene, &renderer, &tree, render_config()).unwrap_or_else(|e| {
            eprintln!("--gpu: {e}");
            std::process::exit(1);
        })
    });

    let mut times: [Vec<Duration>; 6] = Default::default();
    let mut last = None;
    let mut last_gpu = None;
    for _ in 0..args.rounds {
        renderer.set_view(&orthographic, SIDE, SIDE);
        let start = Instant::now();
        let (ortho_picture, ortho_stats) = renderer.render_cpu(&|| ());
        times[0].push(start.elapsed());

        let persp = args.perspective.then(|| {
            renderer.set_view(&perspective, SIDE, SIDE);
            let start = Instant::now();
            let rendered = renderer.render_cpu(&|| ());
            times[1].push(start.elapsed());
            rendered
        });

        let (t, jit_image) = jit.render();
        times[2].push(t);
        let (t, vm_image) = vm.render();
        times[3].push(t);
        if let Some(peers) = &mut gpu_peers {
            renderer.set_view(&orthographic, SIDE, SIDE);
            let (t, imp4_picture) = peers.render_imp4(&renderer);
            times[4].push(t);
            let (t, fidget_image) = peers.render_fidget();
            times[5].push(t);
            last_gpu = Some((imp4_picture, fidget_image));
        }
        last = Some((ortho_picture, ortho_stats, persp, jit_image, vm_image));
    }
    let load_end = load();
    let (picture, stats, persp, jit_image, vm_image) = last.expect("at least one round");
    let [imp4_t, persp_t, jit_t, vm_t, imp4_gpu_t, fidget_gpu_t] =
        times.map(|t| (!t.is_empty()).then(|| median(t)));
    let (imp4_t, jit_t, vm_t) = (imp4_t.unwrap(), jit_t.unwrap(), vm_t.unwrap());

    assert_eq!(
        stats.hits as usize,
        imp4_hit(&picture).filter(|&h| h).count()
    );
    let pixels = f64::from(SIDE * SIDE);
    let per_pixel = |s: &RenderStats| s.evaluations as f64 / pixels;

    println!(
        "cross-section tiger r={MINOR} w={W}, {SIDE}x{SIDE}, {} rounds (median), threads imp4 {} fidget {}, load {load_start} -> {load_end}",
        args.rounds,
        rayon::current_num_threads(),
        ThreadPool::Global.thread_count(),
    );
    row(
        "imp4 (CPU backend)",
        Some(build),
        imp4_t,
        stats.hits as usize,
        &format!(
            "  ({leaves} leaves, {:.1} F evals/pixel)",
            per_pixel(&stats)
        ),
    );
    if let (Some(t), Some((_, s))) = (persp_t, &persp) {
        let extra = format!("  ({:.1} F evals/pixel)", per_pixel(s));
        row("imp4 perspective", None, t, s.hits as usize, &extra);
    }
    row("fidget 0.5.1 JIT", None, jit_t, fidget_hits(&jit_image), "");
    row("fidget 0.5.1 VM", None, vm_t, fidget_hits(&vm_image), "");
    let ratio = |a: Duration, b: Duration| a.as_secs_f64() / b.as_secs_f64();
    print!(
        "imp4 / JIT = {:.2}x, imp4 / VM = {:.2}x",
        ratio(imp4_t, jit_t),
        ratio(imp4_t, vm_t),
    );
    match persp_t {
        Some(t) => println!(
            ", imp4 perspective / orthographic = {:.2}x",
            ratio(t, imp4_t)
        ),
        None => println!(),
    }
    println!(
        "pixels hit by imp4 only {}, by fidget JIT only {}; JIT and VM heightmaps {}",
        only_in(imp4_hit(&picture), fidget_hit(&jit_image)),
        only_in(fidget_hit(&jit_image), imp4_hit(&picture)),
        match depths_differ(&jit_image, &vm_image) {
            0 => "have the same depths".to_owned(),
            n => format!("differ in depth in {n} pixels"),
        },
    );
    if let (Some(peers), Some((imp4_gpu, fidget_gpu)), Some(imp4_gpu_t), Some(fidget_gpu_t)) =
        (&gpu_peers, &last_gpu, imp4_gpu_t, fidget_gpu_t)
    {
        let warmup = &peers.warmup;
        println!(
            "GPU peers on {}; before the rounds: imp4 pipeline {} ms, first frame {} ms; fidget-wgpu context {} ms, first frame {} ms",
            peers.adapters(),
            ms(warmup.imp4_pipeline),
            ms(warmup.imp4_first),
            ms(warmup.fidget_context),
            ms(warmup.fidget_first),
        );
        let imp4_gpu_hits = imp4_hit(imp4_gpu).filter(|&h| h).count();
        row("imp4 (GPU backend)", None, imp4_gpu_t, imp4_gpu_hits, "");
        row(
            "fidget-wgpu 0.5.1",
            None,
            fidget_gpu_t,
            fidget_hits(fidget_gpu),
            "",
        );
        println!(
            "imp4 GPU / fidget-wgpu = {:.2}x, imp4 GPU / imp4 CPU = {:.2}x, fidget-wgpu / fidget JIT = {:.2}x",
            ratio(imp4_gpu_t, fidget_gpu_t),
            ratio(imp4_gpu_t, imp4_t),
            ratio(fidget_gpu_t, jit_t),
        );
        println!(
            "pixels hit by imp4 GPU only {}, by fidget-wgpu only {}; by imp4 GPU and not CPU {}, CPU and not GPU {}; fidget-wgpu's and the JIT's heightmaps differ in depth in {} pixels, by {}",
            only_in(imp4_hit(imp4_gpu), fidget_hit(fidget_gpu)),
            only_in(fidget_hit(fidget_gpu), imp4_hit(imp4_gpu)),
            only_in(imp4_hit(imp4_gpu), imp4_hit(&picture)),
            only_in(imp4_hit(&picture), imp4_hit(imp4_gpu)),
            depths_differ(fidget_gpu, &jit_image),
            match depth_offsets(fidget_gpu, &jit_image) {
                Some((lo, hi)) if lo == hi => format!("{lo} voxels"),
                Some((lo, hi)) => format!("{lo} to {hi} voxels"),
                None => "nothing (no common hits)".to_owned(),
            },
        );
    }

    if let Some(dir) = args.png {
        std::fs::create_dir_all(&dir).expect("create the PNG folder");
        write_imp4_png(dir.join("imp4.png"), &picture);
        if let Some((p, _)) = &persp {
            write_imp4_png(dir.join("imp4_perspective.png"), p);
        }
        write_fidget_png(dir.join("fidget_jit.png"), &jit_image);
        if let Some((imp4_gpu, fidget_gpu)) = &last_gpu {
            write_imp4_png(dir.join("imp4_gpu.png"), imp4_gpu);
            write_fidget_png(dir.join("fidget_wgpu.png"), fidget_gpu);
        }
    }
}
