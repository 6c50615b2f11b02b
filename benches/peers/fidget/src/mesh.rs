//! `--mesh`: imp4's mesher beside fidget's (Manifold Dual Contouring,
//! `fidget::mesh`) on the same cross-section, the tiger cut by w = 0.3,
//! at octree depths 6, 8 and 10 (README.md).
//!
//! Both cut the same cube into the same cells: imp4's grid is the slice's
//! bounds ([-2, 2]^3, the domain's box) one cell wider on every side, so
//! 2^depth cells of 4 / (2^depth - 2) a side, centred on the origin;
//! fidget's `world_to_model` scales its [-1, 1]^3 to that cube, and its
//! octree of the same depth has the same cells. imp4 meshes the 4D field
//! restricted to its camera's hyperplane (right = -e_x, so its x is
//! mirrored, which the tiger's symmetry in x leaves the same); fidget the
//! 3D function F(x, y, z, 0.3). Each round meshes every depth with imp4,
//! then fidget's JIT, then its VM, so that all see the same load; each
//! time is the median over the rounds. Each mesh up to depth 8 is also
//! checked for pairs of triangles that intersect, with imp4's test helper
//! (`tests/common/mesh.rs`).

use std::time::{Duration, Instant};

use fidget::context::Tree;
use fidget::eval::{Function, MathFunction};
use fidget::mesh::{Octree, Settings};
use fidget::render::RenderHints;
use fidget::shape::{Shape, ShapeVars};
use glam::DVec3;
use imp4::ir::Scene;
use imp4::mesh::{slice_mesh, MeshOptions};
use nalgebra::Matrix4;

#[allow(dead_code)] // the mesher's checks use self_intersections alone
#[path = "../../../../tests/common/mesh.rs"]
mod checks;

/// The depths of docs/performance.md's mesh table.
const DEPTHS: [u32; 3] = [6, 8, 10];

/// The deepest mesh checked for self-intersections (depth 10's 8 million
/// triangles would take longer than the meshing).
const CHECKED_DEPTH: u32 = 8;

/// One mesher's result at one depth.
struct Made {
    times: Vec<Duration>,
    triangles: usize,
    vertices: usize,
    crossing: Option<usize>,
}

impl Made {
    fn new() -> Made {
        Made {
            times: Vec::new(),
            triangles: 0,
            vertices: 0,
            crossing: None,
        }
    }

    /// Records one run's time and, the first time, its mesh.
    fn record(&mut self, time: Duration, depth: u32, positions: &[DVec3], triangles: &[[u32; 3]]) {
        self.times.push(time);
        if self.times.len() == 1 {
            self.triangles = triangles.len();
            self.vertices = positions.len();
            self.crossing = (depth <= CHECKED_DEPTH)
                .then(|| checks::self_intersections(positions, triangles).len());
        }
    }
}

/// fidget's mesh of `shape` over the cube [-half, half]^3 at `depth`.
fn fidget_mesh<F>(shape: &Shape<F>, half: f32, depth: u32) -> (Duration, Vec<DVec3>, Vec<[u32; 3]>)
where
    F: Function + MathFunction + RenderHints + Clone,
{
    let vars = ShapeVars::new();
    let bound = shape.bind(&vars).expect("no vars to bind");
    let settings = Settings {
        depth: u8::try_from(depth).expect("a small depth"),
        world_to_model: Matrix4::new_scaling(half),
        ..Default::default()
    };
    let start = Instant::now();
    let mesh = Octree::build(&bound, &settings)
        .expect("not cancelled")
        .walk_dual();
    let time = start.elapsed();
    let positions = mesh
        .vertices
        .iter()
        .map(|v| DVec3::new(v.x.into(), v.y.into(), v.z.into()))
        .collect();
    let triangles = mesh
        .triangles
        .iter()
        .map(|t| [t.x, t.y, t.z].map(|i| u32::try_from(i).expect("u32 indices")))
        .collect();
    (time, positions, triangles)
}

pub fn run(scene: &Scene, tree: &Tree, rounds: usize, load: fn() -> String) {
    let load_start = load();
    let params = scene.default_params();
    let look = scene.look(&params).expect("the scene's look");
    let jit = Shape::<fidget::jit::JitFunction>::from(tree.clone());
    let vm = Shape::<fidget::vm::VmFunction>::from(tree.clone());
    let mut made: Vec<[Made; 3]> = DEPTHS
        .iter()
        .map(|_| [Made::new(), Made::new(), Made::new()])
        .collect();
    let mut cell_sizes = vec![0.0; DEPTHS.len()];
    for _ in 0..rounds {
        for (i, &depth) in DEPTHS.iter().enumerate() {
            let options = MeshOptions {
                depth,
                certified: false,
            };
            let start = Instant::now();
            let mesh = slice_mesh(scene, &params, &look, options).expect("the slice meshes");
            let time = start.elapsed();
            let surface = &mesh.surfaces[0];
            cell_sizes[i] = surface.stats.cell_size;
            let geometry = &surface.geometry;
            made[i][0].record(time, depth, &geometry.positions, &geometry.triangles);
            // imp4's cube: 2^depth of its cells a side, centred on `to`.
            let half = (0.5 * surface.stats.cell_size * f64::from(1u32 << depth)) as f32;
            let (time, positions, triangles) = fidget_mesh(&jit, half, depth);
            made[i][1].record(time, depth, &positions, &triangles);
            let (time, positions, triangles) = fidget_mesh(&vm, half, depth);
            made[i][2].record(time, depth, &positions, &triangles);
        }
    }
    println!(
        "mesh of the cross-section tiger r=0.4 w=0.3, {rounds} rounds (median), threads {}, load {load_start} -> {}",
        rayon::current_num_threads(),
        load(),
    );
    println!(
        "| depth | cell | mesher | time | vs imp4 | triangles | vertices | intersecting pairs |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for ((depth, made), cell) in DEPTHS.iter().zip(made).zip(cell_sizes) {
        let median = |made: &Made| {
            let mut times = made.times.clone();
            times.sort();
            times[times.len() / 2].as_secs_f64()
        };
        let imp4_time = median(&made[0]);
        for (name, made) in ["imp4", "fidget 0.5.1 JIT", "fidget 0.5.1 VM"]
            .iter()
            .zip(&made)
        {
            let crossing = made
                .crossing
                .map_or("not checked".to_string(), |n| n.to_string());
            println!(
                "| {depth} | {cell:.5} | {name} | {:.3} s | {:.2}x | {} | {} | {crossing} |",
                median(made),
                median(made) / imp4_time,
                made.triangles,
                made.vertices,
            );
        }
    }
}
