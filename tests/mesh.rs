//! The slice as a mesh (`imp4c --mesh`, docs/mesh.md): against analytic
//! ground truth (a ball's volume and distance, a cube's flat faces and
//! sharp edges, a capped ball, component counts), every mesh closed,
//! manifold and outward, and every format read back by a reader imp4
//! did not write (stl_io, ply-rs-bw, gltf, tobj).

use std::collections::HashMap;
use std::f64::consts::PI;
use std::process::Output;

use glam::{DVec3, DVec4};
use imp4::ir::Scene;
use imp4::mesh::contour::CROSSING_MARGIN;
use imp4::mesh::{slice_mesh, MeshOptions, SliceMesh};
use imp4::render::image::srgb_encode;
use imp4::render::Frame;

mod common;

use common::imp4c;

fn example(name: &str) -> Scene {
    let path = common::root().join("examples").join(name);
    imp4::check::check_file(&path)
        .unwrap()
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

/// One connected piece of a closed mesh.
#[derive(Debug)]
struct Component {
    euler: i64,
    volume: f64,
}

/// Checks that the mesh is closed, manifold and consistently oriented
/// with no degenerate triangle, and returns its components.
fn components(positions: &[DVec3], triangles: &[[u32; 3]]) -> Vec<Component> {
    // Each directed edge once, and its reverse once: every edge has two
    // triangles, walked in opposite directions.
    let mut directed: HashMap<(u32, u32), usize> = HashMap::new();
    for (i, t) in triangles.iter().enumerate() {
        let [a, b, c] = t.map(|v| positions[v as usize]);
        assert!(
            (b - a).cross(c - a).length() > 0.0,
            "triangle {i} {t:?} is degenerate"
        );
        for k in 0..3 {
            let edge = (t[k], t[(k + 1) % 3]);
            assert!(edge.0 != edge.1, "triangle {i} repeats a vertex");
            let before = directed.insert(edge, i);
            assert!(
                before.is_none(),
                "edge {edge:?} is walked twice the same way"
            );
        }
    }
    for &(a, b) in directed.keys() {
        assert!(
            directed.contains_key(&(b, a)),
            "edge ({a}, {b}) borders a hole"
        );
    }
    // Each vertex's link (the far edges of its triangles) is one cycle.
    let mut link: HashMap<u32, Vec<(u32, u32)>> = HashMap::new();
    for t in triangles {
        for k in 0..3 {
            link.entry(t[k])
                .or_default()
                .push((t[(k + 1) % 3], t[(k + 2) % 3]));
        }
    }
    for (v, edges) in &link {
        let next: HashMap<u32, u32> = edges.iter().copied().collect();
        assert_eq!(next.len(), edges.len(), "vertex {v}'s link branches");
        let (start, mut at) = (edges[0].0, edges[0].1);
        let mut steps = 1;
        while at != start {
            at = next[&at];
            steps += 1;
        }
        assert_eq!(
            steps,
            edges.len(),
            "vertex {v} is pinched: its link is several cycles"
        );
    }
    // Components by union-find over triangles' vertices.
    let mut parent: Vec<u32> = (0..positions.len() as u32).collect();
    fn find(parent: &mut [u32], mut v: u32) -> u32 {
        while parent[v as usize] != v {
            parent[v as usize] = parent[parent[v as usize] as usize];
            v = parent[v as usize];
        }
        v
    }
    for t in triangles {
        for k in 1..3 {
            let (a, b) = (find(&mut parent, t[0]), find(&mut parent, t[k]));
            parent[a as usize] = b;
        }
    }
    let mut by_root: HashMap<u32, (i64, i64, f64)> = HashMap::new();
    let used: std::collections::BTreeSet<u32> = triangles.iter().flatten().copied().collect();
    for &v in &used {
        by_root.entry(find(&mut parent, v)).or_default().0 += 1;
    }
    for t in triangles {
        let entry = by_root.entry(find(&mut parent, t[0])).or_default();
        let [a, b, c] = t.map(|v| positions[v as usize]);
        entry.1 += 1;
        entry.2 += a.dot(b.cross(c)) / 6.0;
    }
    let mut out: Vec<Component> = by_root
        .into_values()
        .map(|(v, f, volume)| Component {
            // Every edge has two triangles: E = 3F / 2.
            euler: v - 3 * f / 2 + f,
            volume,
        })
        .collect();
    out.sort_by(|a, b| a.volume.total_cmp(&b.volume));
    out
}

/// The closest point of triangle abc to p (Ericson, Real-Time Collision
/// Detection 5.1.5).
fn closest_on_triangle(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> DVec3 {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + d1 / (d1 - d3) * ab;
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + d2 / (d2 - d6) * ac;
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
    }
    let denom = 1.0 / (va + vb + vc);
    a + ab * (vb * denom) + ac * (vc * denom)
}

/// Points spread over the unit sphere (a Fibonacci lattice).
fn sphere_points(n: usize) -> Vec<DVec3> {
    let golden = PI * (3.0 - 5f64.sqrt());
    (0..n)
        .map(|i| {
            let y = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
            let r = (1.0 - y * y).sqrt();
            let phi = golden * i as f64;
            DVec3::new(r * phi.cos(), y, r * phi.sin())
        })
        .collect()
}

/// F of surface `index` at the slice's point `p`, and its 4D gradient's size.
fn field_at(scene: &Scene, params: &[f64], index: usize, p: DVec3) -> f64 {
    let look = scene.look(params).unwrap();
    let frame = Frame::new(&look.camera);
    let world = look.camera.to + p.x * frame.right + p.y * frame.up + p.z * frame.back;
    let local: DVec4 = look.rotations[index].transpose() * world;
    scene.surfaces[index]
        .field
        .eval_point(local.to_array(), params)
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
        let pieces = components(&geometry.positions, &geometry.triangles);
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

#[test]
fn the_tesseract_s_slice_is_a_cube_with_flat_faces_and_sharp_edges() {
    let scene = common::scene_of(CUBE);
    let params = scene.default_params();
    let mesh = mesh(&scene, &[], 5);
    let geometry = &mesh.surfaces[0].geometry;
    let pieces = components(&geometry.positions, &geometry.triangles);
    assert_eq!(pieces.len(), 1);
    assert_eq!(pieces[0].euler, 2);
    // Every vertex on the cube: the crossings within CROSSING_MARGIN of a
    // cell (a crossing that near a grid corner is moved off it), the
    // cells' vertices within a sixteenth of a cell.
    let h = mesh.surfaces[0].stats.cell_size;
    let tolerance = 2.0 * CROSSING_MARGIN * h;
    let f = |p: DVec3| field_at(&scene, &params, 0, p);
    for p in &geometry.positions {
        assert!(f(*p).abs() < h / 16.0, "{p}: F = {}", f(*p));
    }
    let on_cube = geometry
        .positions
        .iter()
        .filter(|p| f(**p).abs() < tolerance);
    assert!(on_cube.count() + 4 >= geometry.positions.len());
    // Sharp edges: a triangle whose centroid is on the cube lies in one
    // face, while a bevelled edge's triangles have their centroids about
    // a fifth of a cell inside. Nearly all lie in a face, and the volume
    // is the cube's to within a tenth of what bevelling every edge (a
    // triangle of legs h / 2 along each of the 12 edges) would take away.
    let bevelled = geometry
        .triangles
        .iter()
        .filter(|t| {
            let c = t
                .map(|i| geometry.positions[i as usize])
                .iter()
                .sum::<DVec3>()
                / 3.0;
            f(c).abs() > tolerance
        })
        .count();
    let all = geometry.triangles.len();
    assert!(
        bevelled * 50 < all,
        "{bevelled} of {all} triangles off the faces"
    );
    let side: f64 = 1.6;
    let all_bevelled = 12.0 * side * h * h / 8.0;
    let missing = side.powi(3) - pieces[0].volume;
    assert!(
        missing.abs() < all_bevelled / 10.0,
        "{missing} of {all_bevelled}"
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
    let pieces = components(&geometry.positions, &geometry.triangles);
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
    let pieces = components(&geometry.positions, &geometry.triangles);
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
    let pieces = components(&geometry.positions, &geometry.triangles);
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
            let pieces = components(&geometry.positions, &geometry.triangles);
            assert!(!pieces.is_empty(), "{} at r = {r}", surface.name);
            assert!(pieces.iter().all(|p| p.volume > 0.0), "{pieces:?}");
            let h = surface.stats.cell_size;
            for p in &geometry.positions {
                let f = field_at(&scene, &params, index, *p);
                assert!(f.abs() < h, "{} at {p}: F = {f}", surface.name);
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

fn example_path(name: &str) -> String {
    common::root()
        .join("examples")
        .join(name)
        .to_string_lossy()
        .into_owned()
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

#[test]
fn every_format_reads_back_with_another_reader() {
    let dir = tempfile::tempdir().unwrap();
    let scene = example("tiger.imp4");
    let expected = mesh(&scene, &[], 5);
    let (vertices, triangles) = (expected.vertices(), expected.triangles());
    let scene_path = example_path("tiger.imp4");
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
    let pieces = components(&welded, &faces);
    assert!(pieces.iter().all(|p| p.volume > 0.0));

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
    let scene = example_path("hypersphere.imp4");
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
    for (flags, message) in cases {
        let mut args = vec![scene.as_str()];
        args.extend(flags);
        let output = imp4c(&args, dir.path());
        assert_eq!(output.status.code(), Some(2), "{flags:?}");
        assert!(
            stderr(&output).contains(message),
            "{flags:?}: {}",
            stderr(&output)
        );
        assert_eq!(
            std::fs::read_dir(dir.path()).unwrap().count(),
            0,
            "{flags:?}"
        );
    }
}

#[test]
fn set_and_verbose_report_the_cells_and_the_ambiguous_ones() {
    let dir = tempfile::tempdir().unwrap();
    let scene = example_path("hypersphere.imp4");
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
    let gltf = gltf::Gltf::from_slice(&std::fs::read(dir.path().join("b.glb")).unwrap()).unwrap();
    let positions = gltf
        .document
        .meshes()
        .next()
        .unwrap()
        .primitives()
        .next()
        .unwrap();
    let bounds = positions.bounding_box();
    // A ball of radius 0.8 at the origin.
    for a in 0..3 {
        assert!((bounds.max[a] - 0.8).abs() < 0.01 && (bounds.min[a] + 0.8).abs() < 0.01);
    }
}

#[test]
fn an_animation_writes_one_mesh_a_frame_of_its_range() {
    let dir = tempfile::tempdir().unwrap();
    let scene = example_path("hypersphere.imp4");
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
    let gltf = gltf::Gltf::from_slice(&std::fs::read(&first).unwrap()).unwrap();
    let primitive = gltf
        .document
        .meshes()
        .next()
        .unwrap()
        .primitives()
        .next()
        .unwrap();
    let top = primitive.bounding_box().max[1];
    assert!((top - 0.8).abs() < 0.01, "{top}");
}
