//! Checks of a triangle mesh that a user of an exported slice relies on:
//! closed, manifold and consistently oriented ([`components`]), free of
//! self-intersections ([`self_intersections`]), and near its surface
//! ([`closest_on_triangle`], [`sphere_points`] to sample a sphere).

use std::collections::HashMap;
use std::f64::consts::PI;

use glam::DVec3;

/// One connected piece of a closed mesh.
#[derive(Debug)]
pub struct Component {
    pub euler: i64,
    pub volume: f64,
}

/// Checks that the mesh is closed, manifold and consistently oriented
/// with no degenerate triangle, and returns its components by volume.
pub fn components(positions: &[DVec3], triangles: &[[u32; 3]]) -> Vec<Component> {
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

/// The pairs of triangles (by index, the lower first, sorted) that meet
/// anywhere but in the vertices and the edge they share: two triangles
/// with no common vertex that touch or cross, two with one common vertex
/// that overlap beyond it, two across an edge folded onto each other,
/// or a triangle repeated.
///
/// Candidates come from a uniform grid of cells about twice a
/// triangle's mean size: each pair whose boxes overlap is tested once,
/// in the cell that holds the lowest corner of their boxes' overlap.
pub fn self_intersections(positions: &[DVec3], triangles: &[[u32; 3]]) -> Vec<(usize, usize)> {
    if triangles.is_empty() {
        return Vec::new();
    }
    let boxes: Vec<(DVec3, DVec3)> = triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| positions[v as usize]);
            (a.min(b).min(c), a.max(b).max(c))
        })
        .collect();
    let lo = boxes.iter().fold(DVec3::INFINITY, |m, b| m.min(b.0));
    let hi = boxes.iter().fold(DVec3::NEG_INFINITY, |m, b| m.max(b.1));
    let mean = boxes
        .iter()
        .map(|(l, h)| (*h - *l).max_element())
        .sum::<f64>()
        / boxes.len() as f64;
    // At most 256 cells a side, so a mesh of a few huge triangles stays cheap.
    let size = (2.0 * mean)
        .max((hi - lo).max_element() / 256.0)
        .max(1e-300);
    let cell_of = |p: DVec3| ((p - lo) / size).floor().as_ivec3();
    let mut grid: HashMap<glam::IVec3, Vec<usize>> = HashMap::new();
    for (i, (l, h)) in boxes.iter().enumerate() {
        let (from, to) = (cell_of(*l), cell_of(*h));
        for x in from.x..=to.x {
            for y in from.y..=to.y {
                for z in from.z..=to.z {
                    grid.entry(glam::IVec3::new(x, y, z)).or_default().push(i);
                }
            }
        }
    }
    let mut found = Vec::new();
    for (cell, members) in &grid {
        for (k, &i) in members.iter().enumerate() {
            for &j in &members[k + 1..] {
                let (l, h) = (boxes[i].0.max(boxes[j].0), boxes[i].1.min(boxes[j].1));
                if l.cmpgt(h).any() || cell_of(l) != *cell {
                    continue;
                }
                if meet(positions, triangles[i], triangles[j]) {
                    found.push((i.min(j), i.max(j)));
                }
            }
        }
    }
    found.sort_unstable();
    found
}

/// Whether triangles `s` and `t` meet beyond what they share (see
/// [`self_intersections`]).
fn meet(positions: &[DVec3], s: [u32; 3], t: [u32; 3]) -> bool {
    let shared: Vec<(usize, usize)> = (0..3)
        .flat_map(|i| (0..3).map(move |j| (i, j)))
        .filter(|&(i, j)| s[i] == t[j])
        .collect();
    let p = |tri: [u32; 3], k: usize| positions[tri[k] as usize];
    match shared[..] {
        [] => !separated(
            s.map(|v| positions[v as usize]),
            t.map(|v| positions[v as usize]),
        ),
        [(i, j)] => {
            let v = p(s, i);
            let (a, b) = (p(s, (i + 1) % 3) - v, p(s, (i + 2) % 3) - v);
            let (c, d) = (p(t, (j + 1) % 3) - v, p(t, (j + 2) % 3) - v);
            cones_overlap([a, b], [c, d])
        }
        [(i0, _), (i1, _)] => {
            // The two vertices not shared, on the same side of the shared
            // edge within one plane: folded onto each other.
            let other_s = 3 - i0 - i1;
            let other_t = (0..3).find(|&k| !s.contains(&t[k])).expect("one vertex");
            let (a, b) = (p(s, i0), p(s, i1));
            let (c, d) = (p(s, other_s) - a, p(t, other_t) - a);
            let e = b - a;
            let (nc, nd) = (e.cross(c), e.cross(d));
            let coplanar = nc.cross(nd).length() <= 1e-9 * nc.length() * nd.length();
            coplanar && nc.dot(nd) > 0.0
        }
        _ => true,
    }
}

/// Whether an axis separates the two triangles: their normals, the cross
/// products of their edges, and each edge's normal within each plane
/// (which separate coplanar triangles). Touching is not separated.
fn separated(s: [DVec3; 3], t: [DVec3; 3]) -> bool {
    let edges = |tri: [DVec3; 3]| [tri[1] - tri[0], tri[2] - tri[1], tri[0] - tri[2]];
    let (es, et) = (edges(s), edges(t));
    let (ns, nt) = (es[0].cross(es[1]), et[0].cross(et[1]));
    let mut axes = vec![ns, nt];
    for a in es {
        axes.extend(et.iter().map(|b| a.cross(*b)));
        axes.push(ns.cross(a));
    }
    axes.extend(et.iter().map(|b| nt.cross(*b)));
    axes.into_iter()
        .filter(|axis| axis.length_squared() > 0.0)
        .any(|axis| {
            let span = |tri: [DVec3; 3]| {
                let d = tri.map(|p| p.dot(axis));
                (d[0].min(d[1]).min(d[2]), d[0].max(d[1]).max(d[2]))
            };
            let ((s0, s1), (t0, t1)) = (span(s), span(t));
            s1 < t0 || t1 < s0
        })
}

/// Whether two triangles with one common vertex, at the origin, spanned
/// by `[a, b]` and `[c, d]`, share a point other than it: in one plane,
/// whether their angles overlap; otherwise whether both reach along the
/// line where their planes meet, the same way.
fn cones_overlap([a, b]: [DVec3; 2], [c, d]: [DVec3; 2]) -> bool {
    let (n1, n2) = (a.cross(b), c.cross(d));
    let line = n1.cross(n2);
    // Strictly inside the cone of e0, e1 (w in their plane): both
    // coefficients positive, beyond rounding.
    let within = |w: DVec3, [e0, e1]: [DVec3; 2]| {
        let n = e0.cross(e1);
        let scale = n.length_squared();
        let (alpha, beta) = (w.cross(e1).dot(n) / scale, e0.cross(w).dot(n) / scale);
        let eps = 1e-9 * w.length() / e0.length().max(e1.length());
        alpha > eps && beta > eps
    };
    if line.length() <= 1e-9 * n1.length() * n2.length() {
        if n1.dot(c).abs() > 1e-9 * n1.length() * c.length()
            || n1.dot(d).abs() > 1e-9 * n1.length() * d.length()
        {
            // Parallel planes apart: only the vertex in common.
            return false;
        }
        let parallel = |u: DVec3, w: DVec3| {
            u.cross(w).length() <= 1e-9 * u.length() * w.length() && u.dot(w) > 0.0
        };
        let same = (parallel(a, c) && parallel(b, d)) || (parallel(a, d) && parallel(b, c));
        return same
            || within(c, [a, b])
            || within(d, [a, b])
            || within(a, [c, d])
            || within(b, [c, d]);
    }
    [line, -line]
        .iter()
        .any(|&u| within(u, [a, b]) && within(u, [c, d]))
}

/// The closest point of triangle abc to p (Ericson, Real-Time Collision
/// Detection 5.1.5).
pub fn closest_on_triangle(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> DVec3 {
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
pub fn sphere_points(n: usize) -> Vec<DVec3> {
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
