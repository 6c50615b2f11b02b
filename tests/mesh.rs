//! The slice as a mesh (`imp4c --mesh`, docs/mesh.md): against analytic
//! ground truth (a ball's volume and distance, a cube's flat faces and
//! sharp edges, a capped ball, component counts), every mesh closed,
//! manifold and outward, and every format read back by a reader imp4
//! did not write (stl_io, ply-rs-bw, gltf, tobj).

use std::f64::consts::PI;

use glam::{DVec3, DVec4};
use imp4::ir::Scene;
use imp4::mesh::contour::{Geometry, CROSSING_MARGIN};
use imp4::mesh::{slice_mesh, MeshOptions, SliceMesh};
use imp4::render::image::srgb_encode;
use imp4::render::Frame;

mod common;

use common::cli::{imp4c, stderr};
use common::mesh::{closest_on_triangle, components, self_intersections, sphere_points, Component};

fn example(name: &str) -> Scene {
    common::check_relative(&format!("examples/{name}"))
        .scene
        .expect("the example checks")
}

fn params(scene: &Scene, sets: &[(&str, f64)]) -> Vec<f64> {
    let mut values = scene.default_params();
    for (name, value) in sets {
        values[scene.param_id(name).expect("a param").index()] = *value;
    }
    values
}

fn mesh(scene: &Scene, sets: &[(&str, f64)], depth: u32) -> SliceMesh {
    let params = params(scene, sets);
    let look = scene.look(&params).unwrap();
    let options = MeshOptions {
        depth,
        certified: false,
    };
    slice_mesh(scene, &params, &look, options).unwrap()
}

/// The mesh's components, after checking that it is closed, manifold,
/// outward and free of self-intersections.
fn closed_pieces(geometry: &Geometry) -> Vec<Component> {
    checked_pieces(&geometry.positions, &geometry.triangles)
}

fn checked_pieces(positions: &[DVec3], triangles: &[[u32; 3]]) -> Vec<Component> {
    let pieces = components(positions, triangles);
    let crossing = self_intersections(positions, triangles);
    assert!(
        crossing.is_empty(),
        "{} pairs of triangles intersect, the first {:?}",
        crossing.len(),
        &crossing[..crossing.len().min(5)]
    );
    pieces
}

fn field_in_local(scene: &Scene, params: &[f64], index: usize, local: DVec4) -> f64 {
    scene.surfaces[index]
        .field
        .eval_point(local.to_array(), params)
}

/// |F| / |grad F| at the slice's point `p`: how far from F = 0 it is, to
/// first order, whatever F's scale (the 4D gradient by central differences).
fn distance_estimate(scene: &Scene, params: &[f64], index: usize, p: DVec3) -> f64 {
    let look = scene.look(params).unwrap();
    let frame = Frame::new(&look.camera);
    let world = look.camera.to + p.x * frame.right + p.y * frame.up + p.z * frame.back;
    let local: DVec4 = look.rotations[index].transpose() * world;
    let step = 1e-6;
    let gradient = DVec4::from_array(std::array::from_fn(|axis| {
        let offset = DVec4::AXES[axis] * step;
        let ahead = field_in_local(scene, params, index, local + offset);
        let behind = field_in_local(scene, params, index, local - offset);
        (ahead - behind) / (2.0 * step)
    }));
    field_in_local(scene, params, index, local).abs() / gradient.length()
}

#[test]
fn the_hypersphere_s_slice_is_a_ball_of_its_volume_within_a_cell() {
    let scene = example("hypersphere.imp4");
    // shift moves the hypersphere along over: a ball of radius sqrt(1 - shift^2).
    for shift in [0.0, 0.6] {
        let mesh = mesh(&scene, &[("shift", shift)], 6);
        let surface = &mesh.surfaces[0];
        let geometry = &surface.geometry;
        let h = surface.stats.cell_size;
        let r = (1.0f64 - shift * shift).sqrt();
        let pieces = closed_pieces(geometry);
        assert_eq!(pieces.len(), 1, "{pieces:?}");
        assert_eq!(pieces[0].euler, 2, "a sphere");
        let expected = 4.0 / 3.0 * PI * r.powi(3);
        let relative = (pieces[0].volume - expected).abs() / expected;
        assert!(
            relative < 0.005,
            "volume {} for {expected}",
            pieces[0].volume
        );
        // Mesh to surface: every vertex and every triangle's centroid
        // within a cell of the sphere; the crossings on it.
        for p in &geometry.positions {
            assert!(
                (p.length() - r).abs() < h,
                "{p} is {} from r",
                p.length() - r
            );
        }
        for t in &geometry.triangles {
            let c = t
                .map(|i| geometry.positions[i as usize])
                .iter()
                .sum::<DVec3>()
                / 3.0;
            assert!((c.length() - r).abs() < h);
        }
        // Surface to mesh: points of the sphere within a cell of a triangle.
        for q in sphere_points(300) {
            let q = r * q;
            let nearest = geometry
                .triangles
                .iter()
                .map(|t| {
                    let [a, b, c] = t.map(|i| geometry.positions[i as usize]);
                    (closest_on_triangle(q, a, b, c) - q).length()
                })
                .fold(f64::INFINITY, f64::min);
            assert!(nearest < h, "{q} is {nearest} from the mesh, a cell is {h}");
        }
        // Normals: the gradient's direction, radial.
        for (p, n) in geometry.positions.iter().zip(&geometry.normals) {
            assert!((n.length() - 1.0).abs() < 1e-9);
            assert!(n.dot(p.normalize()) > 0.99, "{p} has normal {n}");
        }
    }
}

#[test]
fn every_vertex_of_the_ball_lies_on_the_sphere_to_the_documented_tolerance() {
    let scene = example("hypersphere.imp4");
    let mesh = mesh(&scene, &[], 7);
    let h = mesh.surfaces[0].stats.cell_size;
    let worst = mesh.surfaces[0]
        .geometry
        .positions
        .iter()
        .map(|p| (p.length() - 1.0).abs())
        .fold(0.0, f64::max);
    // docs/mesh.md: within a thousandth of a cell on a smooth surface.
    assert!(worst < 1e-3 * h, "{worst} for a cell of {h}");
}

const CUBE: &str = r#"
param turn = 20deg in [0, 90deg];
surface cube {
    f(x, y, z, w) = max(max(abs(x), abs(y)), max(abs(z), abs(w))) - 0.8;
    domain = box(-1.5, 1.5);
    rotate = rotation(xy, turn) * rotation(yw, turn / 2);
}
camera { from = (0, 0, 0, 4); to = (0, 0, 0, 0); up = (0, 1, 0, 0); over = (0, 0, 1, 0); }
"#;

/// Where the slice's point `p` is in the tesseract's own coordinates
/// (x, y, w): the slice is its z = 0, the cube [-0.8, 0.8]^3.
fn in_cube(scene: &Scene, params: &[f64], p: DVec3) -> DVec3 {
    let look = scene.look(params).unwrap();
    let frame = Frame::new(&look.camera);
    let world = look.camera.to + p.x * frame.right + p.y * frame.up + p.z * frame.back;
    let q = look.rotations[0].transpose() * world;
    assert!(q.z.abs() < 1e-12, "{q} is off the slice");
    DVec3::new(q.x, q.y, q.w)
}

/// The faces of the cube [-0.8, 0.8]^3 that `c` lies on, within `tolerance`,
/// as bits: 2 a + (1 if c_a = 0.8).
fn faces_of(c: DVec3, tolerance: f64) -> u32 {
    let within = (0..3).all(|a| c[a].abs() <= 0.8 + tolerance);
    (0..3)
        .flat_map(|a| [(a, -1.0), (a, 1.0)])
        .enumerate()
        .filter(|&(_, (a, side))| within && (c[a] - side * 0.8).abs() <= tolerance)
        .fold(0, |bits, (k, _)| bits | 1 << k)
}

#[test]
fn the_tesseract_s_slice_is_a_cube_with_flat_faces_and_sharp_edges_and_corners() {
    let scene = common::scene_of(CUBE);
    // At 40.3 degrees, depth 6, two vertices beside their cells pass each
    // other on an edge and are merged (src/mesh/contour.rs, step 4).
    for (turn, depth) in [(20.0, 5), (20.0, 6), (37.0, 5), (40.3, 6), (61.0, 6)] {
        assert_sharp_cube(&scene, turn, depth);
    }
}

/// The sweep that found the folds of issue 24: 30 tilts from 1.3 to 88.3
/// degrees at depths 4 to 7. Each failing case is named, not only the
/// first.
#[test]
fn a_sweep_of_120_tilts_gives_sharp_cubes_without_self_intersections() {
    let scene = common::scene_of(CUBE);
    let cases: Vec<(f64, u32)> = (0..30)
        .flat_map(|k| (4..=7).map(move |depth| (1.3 + 3.0 * f64::from(k), depth)))
        .collect();
    assert_sharp_cubes(&scene, &cases);
}

/// Tilts drawn at random over the whole range, at depths 4 to 7, a
/// bounded number of them, the same on every run.
#[test]
fn random_tilts_give_sharp_cubes_without_self_intersections() {
    let scene = common::scene_of(CUBE);
    let mut rng = common::rng::Rng(24);
    let cases: Vec<(f64, u32)> = (0..24)
        .map(|_| (rng.uniform(0.0, 90.0), 4 + rng.uniform(0.0, 3.999) as u32))
        .collect();
    assert_sharp_cubes(&scene, &cases);
}

/// [`assert_sharp_cube`] for each case, listing every case that fails.
fn assert_sharp_cubes(scene: &Scene, cases: &[(f64, u32)]) {
    let failed: Vec<&(f64, u32)> = cases
        .iter()
        .filter(|(turn, depth)| {
            let case = || assert_sharp_cube(scene, *turn, *depth);
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(case)).is_err()
        })
        .collect();
    assert!(failed.is_empty(), "failed at (turn, depth) {failed:?}");
}

/// Checks that the tesseract's slice at `turn` degrees, meshed at
/// `depth`, is the cube exactly: closed, manifold, free of
/// self-intersections, every vertex on a face, every triangle in one
/// face, every edge covered by mesh edges and every corner a vertex.
fn assert_sharp_cube(scene: &Scene, turn: f64, depth: u32) {
    let sets = [("turn", turn * PI / 180.0)];
    let params = params(scene, &sets);
    let mesh = mesh(scene, &sets, depth);
    let geometry = &mesh.surfaces[0].geometry;
    let at = format!("turn {turn}deg, depth {depth}");
    let pieces = closed_pieces(geometry);
    assert_eq!(pieces.len(), 1, "{at}");
    assert_eq!(pieces[0].euler, 2, "{at}");
    // A crossing is within CROSSING_MARGIN of its edge of the surface
    // (moved off a grid corner it nearly meets); a cell's vertex on it.
    let h = mesh.surfaces[0].stats.cell_size;
    let tolerance = 2.0 * CROSSING_MARGIN * h;
    let cube: Vec<DVec3> = geometry
        .positions
        .iter()
        .map(|p| in_cube(scene, &params, *p))
        .collect();
    let faces: Vec<u32> = cube.iter().map(|c| faces_of(*c, tolerance)).collect();
    for (c, f) in cube.iter().zip(&faces) {
        assert!(*f != 0, "{at}: vertex {c} is off the cube");
    }
    // Flat faces and sharp edges: every triangle lies in one face, so
    // none cuts across an edge or a corner.
    for t in &geometry.triangles {
        let common = t.iter().fold(!0, |bits, &v| bits & faces[v as usize]);
        assert!(
            common != 0,
            "{at}: triangle {:?} is in no face of the cube",
            t.map(|v| cube[v as usize])
        );
    }
    // Each of the 12 edges is covered by mesh edges on it, end to end
    // (gaps under the tolerance closed: a crossing may be that near),
    // and each corner is a vertex.
    let mut on_edge: Vec<Vec<(f64, f64)>> = vec![Vec::new(); 12];
    for t in &geometry.triangles {
        for k in 0..3 {
            let (a, b) = (t[k] as usize, t[(k + 1) % 3] as usize);
            let both = faces[a] & faces[b];
            for (e, spans) in on_edge.iter_mut().enumerate() {
                // Edge e runs along axis e / 4, its other two axes at
                // the signs of bits 0 and 1 of e % 4.
                let axis = e / 4;
                let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
                let bit = |a: usize, side: usize| 1u32 << (2 * a + side);
                let wanted = bit(u, e & 1) | bit(v, e >> 1 & 1);
                if both & wanted == wanted {
                    let (s, t) = (cube[a][axis], cube[b][axis]);
                    spans.push((s.min(t), s.max(t)));
                }
            }
        }
    }
    for (e, spans) in on_edge.iter_mut().enumerate() {
        spans.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut covered = (f64::NAN, f64::NAN);
        for &(from, to) in spans.iter() {
            if covered.0.is_nan() {
                covered = (from, to);
            } else if from <= covered.1 + tolerance {
                covered.1 = covered.1.max(to);
            } else {
                break;
            }
        }
        assert!(
            covered.0 <= -0.8 + tolerance && covered.1 >= 0.8 - tolerance,
            "{at}: cube edge {e} is covered by mesh edges only over {covered:?}"
        );
    }
    for corner in 0..8 {
        let exact = DVec3::new(
            if corner & 1 == 0 { -0.8 } else { 0.8 },
            if corner & 2 == 0 { -0.8 } else { 0.8 },
            if corner & 4 == 0 { -0.8 } else { 0.8 },
        );
        let nearest = cube
            .iter()
            .map(|c| (*c - exact).length())
            .fold(f64::INFINITY, f64::min);
        assert!(
            nearest < tolerance,
            "{at}: corner {exact} is {nearest} from a vertex"
        );
    }
    // With every vertex within `tolerance` of its faces, the volume is
    // within the area times it.
    let missing = 1.6f64.powi(3) - pieces[0].volume;
    let bound = 6.0 * 1.6 * 1.6 * tolerance;
    assert!(
        missing.abs() < bound,
        "{at}: the volume is off by {missing}"
    );
}

#[test]
fn a_ball_cut_by_its_domain_is_capped_with_a_sharp_rim() {
    let scene = common::scene_of(
        r#"
surface ball {
    f(p) = length(p) - 1;
    domain = box([-0.5, 2], [-2, 2], [-2, 2], [-2, 2]);
}
camera { from = (0, 0, 0, 4); to = (0, 0, 0, 0); up = (0, 1, 0, 0); over = (0, 0, 1, 0); }
"#,
    );
    let mesh = mesh(&scene, &[], 6);
    let geometry = &mesh.surfaces[0].geometry;
    let h = mesh.surfaces[0].stats.cell_size;
    let pieces = closed_pieces(geometry);
    assert_eq!(pieces.len(), 1);
    assert_eq!(pieces[0].euler, 2);
    // The ball less the cap x < -0.5 (height 0.5).
    let expected = 4.0 / 3.0 * PI - PI * 0.25 * (3.0 - 0.5) / 3.0;
    let relative = (pieces[0].volume - expected).abs() / expected;
    assert!(relative < 0.005, "{} for {expected}", pieces[0].volume);
    // The cap is flat, on the wall x = -0.5; every vertex is on the wall or
    // the sphere, a vertex on the rim (a curved edge) within about
    // h^2 / (2 r) of it.
    let mut on_wall = 0;
    for p in &geometry.positions {
        let g = (p.length() - 1.0).max(-0.5 - p.x);
        assert!(g.abs() < h / 16.0, "{p}: {g}, a cell is {h}");
        on_wall += usize::from((p.x + 0.5).abs() < 1e-9);
    }
    assert!(on_wall > 20);
}

#[test]
fn the_duocylinder_s_slice_has_the_volume_of_its_two_cylinders() {
    let scene = example("duocylinder.imp4");
    let s = 0.8f64;
    let mesh = mesh(&scene, &[("second", s)], 7);
    let geometry = &mesh.surfaces[0].geometry;
    let pieces = closed_pieces(geometry);
    assert_eq!(pieces.len(), 1);
    assert_eq!(pieces[0].euler, 2);
    // The slice z = 0 of the duocylinder turned 45deg in xz: with X along
    // the slice's x, |Y| <= sqrt(1 - X^2/2) and |W| <= sqrt(s^2 - X^2/2).
    let end = 2f64.sqrt() * s;
    let n = 20000;
    let expected: f64 = (0..n)
        .map(|i| {
            let x = -end + (i as f64 + 0.5) * 2.0 * end / n as f64;
            let area = 4.0
                * ((1.0 - x * x / 2.0) * (s * s - x * x / 2.0))
                    .max(0.0)
                    .sqrt();
            area * 2.0 * end / n as f64
        })
        .sum();
    let relative = (pieces[0].volume - expected).abs() / expected;
    assert!(relative < 0.005, "{} for {expected}", pieces[0].volume);
}

#[test]
fn the_ditorus_at_tilt_0_slices_into_two_tori() {
    let scene = example("ditorus.imp4");
    let mesh = mesh(&scene, &[("tilt", 0.0)], 7);
    let geometry = &mesh.surfaces[0].geometry;
    let pieces = closed_pieces(geometry);
    assert_eq!(pieces.len(), 2, "{pieces:?}");
    for piece in &pieces {
        assert_eq!(piece.euler, 0, "a torus: {pieces:?}");
        assert!(piece.volume > 0.0);
    }
}

#[test]
fn the_tiger_s_slices_are_closed_and_manifold_on_the_surface() {
    let scene = example("tiger.imp4");
    for r in [0.25, 0.4, 0.7] {
        let mesh = mesh(&scene, &[("r", r)], 6);
        let params = params(&scene, &[("r", r)]);
        assert_eq!(mesh.surfaces.len(), 2);
        for (index, surface) in mesh.surfaces.iter().enumerate() {
            let geometry = &surface.geometry;
            let pieces = closed_pieces(geometry);
            assert!(!pieces.is_empty(), "{} at r = {r}", surface.name);
            assert!(pieces.iter().all(|p| p.volume > 0.0), "{pieces:?}");
            // The tiger's slices are smooth and inside the domain: every
            // vertex is on F = 0 within a thousandth of a cell (docs/mesh.md).
            let h = surface.stats.cell_size;
            for p in &geometry.positions {
                let distance = distance_estimate(&scene, &params, index, *p);
                assert!(
                    distance < 1e-3 * h,
                    "{} at {p}: |F| / |grad F| = {distance} for a cell of {h}",
                    surface.name
                );
            }
        }
    }
}

#[test]
fn the_slice_s_coordinates_are_right_up_and_back_from_to() {
    // Camera on w: right = x, up' = y, back = w; a ball centred off `to`.
    let scene = common::scene_of(
        r#"
surface ball {
    f(p) = length(p - (0.3, 0.2, 0, -0.4)) - 0.5;
    domain = box(-2, 2);
}
camera { from = (0, 0, 0, 4); to = (0, 0, 0, 0); up = (0, 1, 0, 0); over = (0, 0, 1, 0); }
"#,
    );
    let mesh = mesh(&scene, &[], 5);
    let geometry = &mesh.surfaces[0].geometry;
    let centre = geometry.positions.iter().sum::<DVec3>() / geometry.positions.len() as f64;
    assert!(
        (centre - DVec3::new(0.3, 0.2, -0.4)).length() < 0.01,
        "{centre}"
    );
}

#[test]
fn a_mesh_is_the_same_on_every_run() {
    let scene = example("tiger.imp4");
    let geometry =
        |m: SliceMesh| -> Vec<_> { m.surfaces.into_iter().map(|s| s.geometry).collect() };
    let (a, b) = (
        geometry(mesh(&scene, &[], 5)),
        geometry(mesh(&scene, &[], 5)),
    );
    assert!(a == b, "two runs made different meshes");
}

// The files, read back.

#[test]
fn every_format_reads_back_with_another_reader() {
    let dir = tempfile::tempdir().unwrap();
    let scene = example("tiger.imp4");
    let expected = mesh(&scene, &[], 5);
    let (vertices, triangles) = (expected.vertices(), expected.triangles());
    let scene_path = common::cli::example("tiger.imp4");
    for name in ["t.stl", "t.obj", "t.ply", "t.glb"] {
        let output = imp4c(
            &[&scene_path, "--mesh", name, "--mesh-depth", "5"],
            dir.path(),
        );
        assert!(output.status.success(), "{name}: {}", stderr(&output));
    }
    // STL: stl_io, which welds the vertices back by their f32 bits: still
    // closed, manifold and outward. (Its validate() calls a triangle under
    // 1.2e-7 square units degenerate, whatever the mesh's scale.)
    let mut file = std::fs::File::open(dir.path().join("t.stl")).unwrap();
    let stl = stl_io::read_stl(&mut file).unwrap();
    assert_eq!(stl.faces.len(), triangles);
    let welded: Vec<DVec3> = stl
        .vertices
        .iter()
        .map(|v| DVec3::from(v.0.map(f64::from)))
        .collect();
    let faces: Vec<[u32; 3]> = stl
        .faces
        .iter()
        .map(|f| f.vertices.map(|v| v as u32))
        .collect();
    // Each surface closed, manifold and free of self-intersections once
    // welded in f32 (the two surfaces overlap in space, as their solids do).
    let mut first = 0;
    for surface in &expected.surfaces {
        let count = surface.geometry.triangles.len();
        let pieces = checked_pieces(&welded, &faces[first..first + count]);
        assert!(pieces.iter().all(|p| p.volume > 0.0));
        first += count;
    }

    // PLY: ply-rs-bw's parser, with the colours in 8-bit sRGB.
    let mut file = std::io::BufReader::new(std::fs::File::open(dir.path().join("t.ply")).unwrap());
    let parser = ply_rs_bw::parser::Parser::<ply_rs_bw::ply::DefaultElement>::new();
    let ply = parser.read_ply(&mut file).unwrap();
    assert_eq!(
        ply.header.encoding,
        ply_rs_bw::ply::Encoding::BinaryLittleEndian
    );
    assert_eq!(ply.payload["vertex"].len(), vertices);
    assert_eq!(ply.payload["face"].len(), triangles);
    let first = &ply.payload["vertex"][0];
    // The tiger's diffuse colour, rgb(0.95, 0.55, 0.15), in sRGB.
    let srgb = [0.95, 0.55, 0.15].map(|c| (srgb_encode(c) * 255.0).round() as u8);
    assert_eq!(
        ["red", "green", "blue"].map(|c| first[c].clone()),
        srgb.map(ply_rs_bw::ply::Property::UChar)
    );

    // GLB: the gltf crate; one mesh a surface, u32 indices, the positions.
    let bytes = std::fs::read(dir.path().join("t.glb")).unwrap();
    let gltf = gltf::Gltf::from_slice(&bytes).unwrap();
    let blob = gltf.blob.as_deref().expect("a BIN chunk");
    let meshes: Vec<_> = gltf.document.meshes().collect();
    assert_eq!(meshes.len(), 2);
    for (m, surface) in meshes.iter().zip(&expected.surfaces) {
        assert_eq!(m.name(), Some(surface.name.as_str()));
        let primitive = m.primitives().next().unwrap();
        let indices = primitive.indices().unwrap();
        assert_eq!(indices.data_type(), gltf::accessor::DataType::U32);
        let reader = primitive.reader(|_| Some(blob));
        let positions: Vec<[f32; 3]> = reader.read_positions().unwrap().collect();
        assert_eq!(positions.len(), surface.geometry.positions.len());
        assert_eq!(
            positions[0],
            surface.geometry.positions[0].as_vec3().to_array()
        );
        let read: Vec<u32> = reader.read_indices().unwrap().into_u32().collect();
        assert_eq!(read.len(), 3 * surface.geometry.triangles.len());
        let color = primitive
            .material()
            .pbr_metallic_roughness()
            .base_color_factor();
        let diffuse = surface.material.diffuse.as_vec3();
        assert_eq!(color, [diffuse.x, diffuse.y, diffuse.z, 1.0]);
    }

    // OBJ: tobj, with the .mtl beside it.
    let (models, materials) = tobj::load_obj(
        dir.path().join("t.obj"),
        &tobj::LoadOptions {
            triangulate: true,
            ..Default::default()
        },
    )
    .unwrap();
    let materials = materials.unwrap();
    assert_eq!(models.len(), 2);
    assert_eq!(models[0].name, "tiger");
    assert_eq!(materials[0].diffuse, Some([0.95, 0.55, 0.15]));
    let read: usize = models.iter().map(|m| m.mesh.indices.len() / 3).sum();
    assert_eq!(read, triangles);
}

#[test]
fn an_empty_slice_writes_a_valid_empty_file_and_a_note() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("far.imp4");
    std::fs::write(
        &scene,
        r#"
surface ball {
    f(p) = length(p - (0, 0, 3, 0)) - 1;
    domain = box(-5, 5);
}
camera { from = (0, 0, 0, 4); to = (0, 0, 0, 0); up = (0, 1, 0, 0); over = (0, 0, 1, 0); }
"#,
    )
    .unwrap();
    let scene = scene.to_string_lossy().into_owned();
    for name in ["e.stl", "e.obj", "e.ply", "e.glb"] {
        let output = imp4c(&[&scene, "--mesh", name, "--mesh-depth", "4"], dir.path());
        assert!(output.status.success(), "{}", stderr(&output));
        assert!(
            stderr(&output).contains("note: the slice is empty"),
            "{}",
            stderr(&output)
        );
    }
    let mut file = std::fs::File::open(dir.path().join("e.stl")).unwrap();
    assert!(stl_io::read_stl(&mut file).unwrap().faces.is_empty());
    let gltf = gltf::Gltf::from_slice(&std::fs::read(dir.path().join("e.glb")).unwrap()).unwrap();
    assert_eq!(gltf.document.meshes().count(), 0);
    let mut file = std::io::BufReader::new(std::fs::File::open(dir.path().join("e.ply")).unwrap());
    let parser = ply_rs_bw::parser::Parser::<ply_rs_bw::ply::DefaultElement>::new();
    assert!(parser.read_ply(&mut file).unwrap().payload["face"].is_empty());
    let (models, _) =
        tobj::load_obj(dir.path().join("e.obj"), &tobj::LoadOptions::default()).unwrap();
    assert!(models.iter().all(|m| m.mesh.indices.is_empty()));
}

#[test]
fn bad_mesh_flags_are_usage_errors_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let scene = common::cli::example("hypersphere.imp4");
    let cases: [(&[&str], &str); 4] = [
        (&["--mesh", "out.dae"], "stl, obj, ply or glb"),
        (
            &["--mesh", "out.stl", "--mesh-depth", "11"],
            "between 1 and 10",
        ),
        (
            &["--mesh", "out.stl", "--mesh-depth", "0"],
            "between 1 and 10",
        ),
        (&["--mesh-depth", "5"], "--mesh-depth needs --mesh"),
    ];
    common::cli::assert_usage_errors(&scene, &cases, dir.path());
    // Nothing written, not even a temporary file.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

/// The bounds of the first mesh in a GLB file, as the gltf crate reads them.
fn first_bounds(path: &std::path::Path) -> gltf::mesh::Bounds<[f32; 3]> {
    let gltf = gltf::Gltf::from_slice(&std::fs::read(path).unwrap()).unwrap();
    let mesh = gltf.document.meshes().next().expect("a mesh");
    let primitive = mesh.primitives().next().expect("a primitive");
    primitive.bounding_box()
}

#[test]
fn set_and_verbose_report_the_cells_and_the_ambiguous_ones() {
    let dir = tempfile::tempdir().unwrap();
    let scene = common::cli::example("hypersphere.imp4");
    let output = imp4c(
        &[
            &scene,
            "--mesh",
            "b.glb",
            "--mesh-depth",
            "5",
            "--set",
            "shift=0.6",
            "--roots",
            "certified",
            "-v",
        ],
        dir.path(),
    );
    assert!(output.status.success(), "{}", stderr(&output));
    let text = stderr(&output);
    assert!(text.contains("mesh glome: depth 5"), "{text}");
    assert!(text.contains("ambiguous (certified roots)"), "{text}");
    // No -o: the mesh alone.
    assert!(!dir.path().join("hypersphere.png").exists());
    let bounds = first_bounds(&dir.path().join("b.glb"));
    // A ball of radius 0.8 at the origin.
    for a in 0..3 {
        assert!((bounds.max[a] - 0.8).abs() < 0.01 && (bounds.min[a] + 0.8).abs() < 0.01);
    }
}

#[test]
fn an_animation_writes_one_mesh_a_frame_of_its_range() {
    let dir = tempfile::tempdir().unwrap();
    let scene = common::cli::example("hypersphere.imp4");
    let output = imp4c(
        &[
            &scene,
            "--animate",
            "shift=0..0.8",
            "--frames",
            "5",
            "--frame-range",
            "1..3",
            "--mesh",
            "m/s-%04d.stl",
            "--mesh-depth",
            "4",
        ],
        dir.path(),
    );
    assert!(output.status.success(), "{}", stderr(&output));
    let mut names: Vec<String> = std::fs::read_dir(dir.path().join("m"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["s-0001.stl", "s-0002.stl", "s-0003.stl"]);
    // Frame 3 is shift = 0.6: a ball of radius 0.8.
    let mut file = std::fs::File::open(dir.path().join("m/s-0003.stl")).unwrap();
    let stl = stl_io::read_stl(&mut file).unwrap();
    let top = stl.vertices.iter().map(|v| v.0[1]).fold(f32::MIN, f32::max);
    assert!((top - 0.8).abs() < 0.02, "{top}");
}

#[test]
fn the_viewer_s_export_numbers_its_meshes_with_the_saved_views() {
    use imp4::view::export::MeshExport;
    use std::sync::Arc;
    let dir = tempfile::tempdir().unwrap();
    let scene_path = dir.path().join("ball.imp4");
    std::fs::copy(
        common::root().join("examples/hypersphere.imp4"),
        &scene_path,
    )
    .unwrap();
    let scene = Arc::new(example("hypersphere.imp4"));
    // A saved view took 001 already.
    std::fs::write(dir.path().join("ball-view-001.png"), b"").unwrap();
    let mut camera = scene.default_look().camera;
    // The viewer's camera, not the scene's: moved along over' by 0.6, the
    // slice is a ball of radius 0.8.
    camera.from.z += 0.6;
    camera.to.z += 0.6;
    let params = scene.default_params();
    let export = MeshExport::new(&scene_path, Arc::clone(&scene), params.clone(), camera).unwrap();
    assert_eq!(export.look.camera, camera);
    let first = export.write().unwrap();
    assert_eq!(first, dir.path().join("ball-view-002.glb"));
    let second = export.write().unwrap();
    assert_eq!(second, dir.path().join("ball-view-003.glb"));
    let top = first_bounds(&first).max[1];
    assert!((top - 0.8).abs() < 0.01, "{top}");
}

/// The Python that has trimesh: `IMP4_TRIMESH_PYTHON` (a venv's, as CI
/// sets it) or `python3`; `None`, said loudly, where it lacks trimesh,
/// unless `IMP4_REQUIRE_TRIMESH=1` (CI) makes that a failure.
fn python_with_trimesh() -> Option<String> {
    let python = std::env::var("IMP4_TRIMESH_PYTHON").unwrap_or_else(|_| "python3".into());
    let found = std::process::Command::new(&python)
        .args(["-c", "import trimesh"])
        .output();
    let why = match &found {
        Ok(output) if output.status.success() => return Some(python),
        Ok(output) => stderr(output),
        Err(error) => error.to_string(),
    };
    let why = format!("{python} cannot import trimesh: {}", why.trim());
    if std::env::var_os("IMP4_REQUIRE_TRIMESH").is_some_and(|v| v == "1") {
        panic!("IMP4_REQUIRE_TRIMESH=1, but {why}");
    }
    eprintln!(
        "SKIPPED: trimesh's reading of the mesh files: {why}; set IMP4_TRIMESH_PYTHON to a \
         Python with trimesh (.ci/run makes one)"
    );
    None
}

#[test]
fn trimesh_reads_every_format_closed_with_its_volume_and_colours() {
    let Some(python) = python_with_trimesh() else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    // A ball of radius 0.8 (one surface), and the tiger's two surfaces.
    let cases = [("hypersphere.imp4", "shift=0.6"), ("tiger.imp4", "r=0.4")];
    for (name, set) in cases {
        let (param, value) = set.split_once('=').unwrap();
        let scene = example(name);
        let expected = mesh(&scene, &[(param, value.parse().unwrap())], 6);
        let volumes: Vec<f64> = expected
            .surfaces
            .iter()
            .map(|s| closed_pieces(&s.geometry).iter().map(|p| p.volume).sum())
            .collect();
        let stem = name.trim_end_matches(".imp4");
        let files = ["stl", "obj", "ply", "glb"].map(|ext| format!("{stem}.{ext}"));
        for file in &files {
            let output = imp4c(
                &[
                    &common::cli::example(name),
                    "--mesh",
                    file,
                    "--mesh-depth",
                    "6",
                    "--set",
                    set,
                ],
                dir.path(),
            );
            assert!(output.status.success(), "{file}: {}", stderr(&output));
        }
        let script = common::root().join("tests/read_with_trimesh.py");
        let output = std::process::Command::new(&python)
            .arg(script)
            .args(&files)
            .current_dir(dir.path())
            .output()
            .unwrap();
        assert!(output.status.success(), "trimesh: {}", stderr(&output));
        let text = String::from_utf8(output.stdout).unwrap();
        let rows: Vec<Vec<&str>> = text.lines().map(|l| l.split('\t').collect()).collect();
        for file in &files {
            let read: Vec<&Vec<&str>> = rows.iter().filter(|r| r[0] == file).collect();
            // STL has one solid for all surfaces; the others one mesh each.
            let one_solid = file.ends_with(".stl") || file.ends_with(".ply");
            let meshes = if one_solid {
                1
            } else {
                expected.surfaces.len()
            };
            assert_eq!(read.len(), meshes, "{file}: {read:?}");
            let total: f64 = read.iter().map(|r| r[4].parse::<f64>().unwrap()).sum();
            let want: f64 = volumes.iter().sum();
            assert!(
                (total - want).abs() < 1e-4 * want,
                "{file}: trimesh's volume {total}, imp4's {want}"
            );
            for row in &read {
                assert_eq!(row[2..4], ["True", "True"], "{file}: {row:?} is not closed");
                if one_solid && file.ends_with(".stl") {
                    continue;
                }
                // The surface's colour, as the format stores it: sRGB
                // vertex colours in PLY, linear in the OBJ's and GLB's
                // materials (trimesh reads both as 0-255).
                let surface = match one_solid {
                    true => &expected.surfaces[0],
                    false => {
                        let name = row[1];
                        expected
                            .surfaces
                            .iter()
                            .find(|s| name.starts_with(&s.name))
                            .unwrap_or_else(|| panic!("{file}: a mesh {name}"))
                    }
                };
                let diffuse = surface.material.diffuse.as_vec3().to_array().map(f64::from);
                let stored = match file.ends_with(".ply") {
                    true => diffuse.map(srgb_encode),
                    false => diffuse,
                };
                let read: Vec<f64> = row[6].split(' ').map(|c| c.parse().unwrap()).collect();
                for (got, want) in read.iter().zip(stored) {
                    assert!(
                        (got - 255.0 * want).abs() <= 1.0,
                        "{file}: {} read colour {read:?} for {stored:?}",
                        surface.name
                    );
                }
            }
        }
    }
}

#[test]
fn the_intersection_check_finds_crossing_overlapping_and_folded_triangles() {
    let p = |x: f64, y: f64, z: f64| DVec3::new(x, y, z);
    // An octahedron: closed, nothing meets.
    let octahedron = [
        p(1.0, 0.0, 0.0),
        p(-1.0, 0.0, 0.0),
        p(0.0, 1.0, 0.0),
        p(0.0, -1.0, 0.0),
        p(0.0, 0.0, 1.0),
        p(0.0, 0.0, -1.0),
    ];
    let faces = [
        [0, 2, 4],
        [2, 1, 4],
        [1, 3, 4],
        [3, 0, 4],
        [2, 0, 5],
        [1, 2, 5],
        [3, 1, 5],
        [0, 3, 5],
    ];
    assert!(self_intersections(&octahedron, &faces).is_empty());
    assert_eq!(components(&octahedron, &faces).len(), 1);
    // Two triangles with no vertex in common, one through the other.
    let crossing = [
        p(0.0, 0.0, 0.0),
        p(1.0, 0.0, 0.0),
        p(0.0, 1.0, 0.0),
        p(0.2, 0.2, -0.5),
        p(0.2, 0.2, 0.5),
        p(0.9, 0.9, 0.0),
    ];
    assert_eq!(
        self_intersections(&crossing, &[[0, 1, 2], [3, 4, 5]]),
        [(0, 1)]
    );
    // One vertex in common: in one plane, overlapping; across planes,
    // the second through the first; and apart.
    let fan = [
        p(0.0, 0.0, 0.0),
        p(1.0, 0.0, 0.0),
        p(0.0, 1.0, 0.0),
        p(1.0, 1.0, 0.0),
        p(1.0, 0.2, 0.5),
        p(0.2, 1.0, -0.5),
        p(-1.0, 0.0, 0.0),
        p(0.0, -1.0, 0.0),
    ];
    assert_eq!(self_intersections(&fan, &[[0, 1, 2], [0, 3, 2]]), [(0, 1)]);
    assert_eq!(self_intersections(&fan, &[[0, 1, 2], [0, 4, 5]]), [(0, 1)]);
    assert!(self_intersections(&fan, &[[0, 1, 2], [0, 6, 7]]).is_empty());
    // Across an edge: folded onto each other, and opened flat.
    let hinge = [
        p(0.0, 0.0, 0.0),
        p(1.0, 0.0, 0.0),
        p(0.3, 1.0, 0.0),
        p(0.6, 0.8, 0.0),
        p(0.6, -0.8, 0.0),
    ];
    assert_eq!(
        self_intersections(&hinge, &[[0, 1, 2], [1, 0, 3]]),
        [(0, 1)]
    );
    assert!(self_intersections(&hinge, &[[0, 1, 2], [1, 0, 4]]).is_empty());
}

#[test]
fn a_frame_s_mesh_is_committed_with_its_picture_or_neither_is() {
    let dir = tempfile::tempdir().unwrap();
    let scene = common::cli::example("hypersphere.imp4");
    // Frame 1's mesh cannot be written (its path is a folder): the run
    // stops there, and frame 1's picture is not written either, while
    // frame 0 has both.
    std::fs::create_dir_all(dir.path().join("m/s-0001.stl")).unwrap();
    let output = imp4c(
        &[
            &scene,
            "--animate",
            "shift=0..0.8",
            "--frames",
            "3",
            "-o",
            "f/f-%04d.png",
            "--width",
            "32",
            "--height",
            "24",
            "--mesh",
            "m/s-%04d.stl",
            "--mesh-depth",
            "3",
        ],
        dir.path(),
    );
    assert!(!output.status.success());
    assert!(
        stderr(&output).contains("s-0001.stl"),
        "{}",
        stderr(&output)
    );
    assert!(dir.path().join("f/f-0000.png").is_file());
    assert!(dir.path().join("m/s-0000.stl").is_file());
    assert!(!dir.path().join("f/f-0001.png").exists());
    assert!(!dir.path().join("f/f-0002.png").exists());
}
