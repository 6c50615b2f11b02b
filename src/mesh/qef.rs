//! The quadratic error function of dual contouring (Ju et al. 2002):
//! the point nearest, in the least-squares sense, to the tangent planes
//! at a patch's edge crossings.
//!
//! In: the crossings' points and unit normals. Out: the minimiser of
//! sum_i (n_i . (v - p_i))^2 nearest the crossings' mean (the mass point).
//!
//! What holds: the 3x3 normal matrix is diagonalised (Jacobi), and its
//! directions with an eigenvalue under [`TRUNCATION`] of the largest are
//! dropped, so that planes that are nearly parallel (a flat patch, a
//! straight edge) fix the point only across them and leave it at the mass
//! point along them: on a flat patch the vertex is the mass point moved
//! onto the plane, on an edge it is on the edge, at a corner the corner.
//! [`minimiser_in`] keeps the point in or beside a cell: an edge or a
//! corner is kept up to [`REACH`] cell sides outside it (a feature that
//! passes beside the cell, or a corner in the next cell, stays sharp);
//! further out, a corner gives way to the nearest point in the cell of
//! its edge (the minimiser with the weakest direction dropped), and that
//! to its plane, clamped to the cell.

use glam::{DMat3, DVec3};

/// How far outside its cell, in cell sides, a vertex on an edge or a
/// corner (a minimiser of rank 2 or 3) may lie.
pub const REACH: f64 = 1.0;

/// Eigenvalues (squared singular values) below this fraction of the
/// largest are treated as 0: singular values under a tenth of the largest.
pub const TRUNCATION: f64 = 0.01;

/// The QEF's minimiser in or beside the box [lo, hi]: of the minimisers
/// of the strongest 3, 2 or 1 directions, the first that the box holds,
/// or whose line of minimisers meets it (at the point of the line nearest
/// the mass point, clamped to the box), or, for 3 or 2 directions, that
/// lies within [`REACH`] of the box's largest side from it; failing all,
/// the plane's point nearest the mass point, clamped to the box.
pub fn minimiser_in(points: &[DVec3], normals: &[DVec3], lo: DVec3, hi: DVec3) -> DVec3 {
    let qef = Qef::new(points, normals);
    let inside = |p: DVec3| p.cmpge(lo).all() && p.cmple(hi).all();
    // A feature that passes just beside the cell (the surface's ridge
    // clips a grid edge, or a corner sits in the next cell) keeps its
    // vertex on it rather than bevelling it.
    let reach = REACH * (hi - lo).max_element();
    let near = |p: DVec3| (p.clamp(lo, hi) - p).length() <= reach;
    for rank in (1..=qef.rank).rev() {
        let p = qef.solution(rank);
        if inside(p) {
            return p;
        }
        if rank == 2 {
            // Along the dropped direction the QEF is flat: slide to the box.
            let v = qef.vectors.col(qef.order[2]);
            if let Some(s) = slab(p, v, lo, hi) {
                return (p + s * v).clamp(lo, hi);
            }
        }
        if rank >= 2 && near(p) {
            return p;
        }
    }
    qef.solution(qef.rank.min(1)).clamp(lo, hi)
}

/// The parameter nearest 0 of the points p + s v in the box, if any.
fn slab(p: DVec3, v: DVec3, lo: DVec3, hi: DVec3) -> Option<f64> {
    let (mut s0, mut s1) = (f64::NEG_INFINITY, f64::INFINITY);
    for a in 0..3 {
        if v[a].abs() < 1e-12 {
            if p[a] < lo[a] || p[a] > hi[a] {
                return None;
            }
            continue;
        }
        let (t0, t1) = ((lo[a] - p[a]) / v[a], (hi[a] - p[a]) / v[a]);
        s0 = s0.max(t0.min(t1));
        s1 = s1.min(t0.max(t1));
    }
    (s0 <= s1).then(|| 0f64.clamp(s0, s1))
}

/// The normal equations about the mass point, diagonalised.
struct Qef {
    mass: DVec3,
    values: DVec3,
    vectors: DMat3,
    atb: DVec3,
    /// The directions by decreasing eigenvalue.
    order: [usize; 3],
    /// How many eigenvalues are above the truncation.
    rank: usize,
}

impl Qef {
    fn new(points: &[DVec3], normals: &[DVec3]) -> Qef {
        let mass = points.iter().sum::<DVec3>() / points.len().max(1) as f64;
        let mut ata = DMat3::ZERO;
        let mut atb = DVec3::ZERO;
        for (p, n) in points.iter().zip(normals) {
            ata += DMat3::from_cols(n.x * *n, n.y * *n, n.z * *n);
            atb += n.dot(*p - mass) * *n;
        }
        let (values, vectors) = eigen_symmetric(ata);
        let mut order = [0, 1, 2];
        order.sort_by(|&a, &b| values[b].total_cmp(&values[a]));
        let largest = values[order[0]];
        let rank = match largest.is_finite() && largest > 0.0 {
            true => order
                .iter()
                .filter(|&&k| values[k] > TRUNCATION * largest)
                .count(),
            false => 0,
        };
        Qef {
            mass,
            values,
            vectors,
            atb,
            order,
            rank,
        }
    }

    /// The minimiser nearest the mass point of the `rank` strongest
    /// directions.
    fn solution(&self, rank: usize) -> DVec3 {
        let mut step = DVec3::ZERO;
        for &k in &self.order[..rank] {
            let v = self.vectors.col(k);
            step += v.dot(self.atb) / self.values[k] * v;
        }
        self.mass + step
    }
}

/// The eigenvalues and eigenvectors (columns) of a symmetric matrix, by
/// cyclic Jacobi rotations.
fn eigen_symmetric(m: DMat3) -> (DVec3, DMat3) {
    let mut a = m.to_cols_array_2d();
    let mut v = DMat3::IDENTITY.to_cols_array_2d();
    for _sweep in 0..32 {
        let off = a[0][1].powi(2) + a[0][2].powi(2) + a[1][2].powi(2);
        let scale = a[0][0].powi(2) + a[1][1].powi(2) + a[2][2].powi(2);
        if off <= 1e-30 * scale.max(f64::MIN_POSITIVE) {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if a[p][q] == 0.0 {
                continue;
            }
            // The rotation in the (p, q) plane that zeroes a[p][q].
            let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            for row in &mut a {
                let (akp, akq) = (row[p], row[q]);
                row[p] = c * akp - s * akq;
                row[q] = s * akp + c * akq;
            }
            let (row_p, row_q) = (a[p], a[q]);
            a[p] = std::array::from_fn(|k| c * row_p[k] - s * row_q[k]);
            a[q] = std::array::from_fn(|k| s * row_p[k] + c * row_q[k]);
            for row in &mut v {
                let (vp, vq) = (row[p], row[q]);
                row[p] = c * vp - s * vq;
                row[q] = s * vp + c * vq;
            }
        }
    }
    // `v` holds the eigenvectors as rows of its array, so columns of the matrix
    // read back transposed.
    let vectors = DMat3::from_cols_array_2d(&v).transpose();
    (DVec3::new(a[0][0], a[1][1], a[2][2]), vectors)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn three_planes_meet_at_the_corner_and_two_at_the_edge() {
        let corner = DVec3::new(0.3, -0.2, 0.7);
        let normals = [DVec3::X, DVec3::Y, DVec3::Z, DVec3::X];
        let points = [
            corner + DVec3::new(0.0, 0.1, 0.05),
            corner + DVec3::new(0.08, 0.0, -0.1),
            corner + DVec3::new(-0.1, 0.02, 0.0),
            corner + DVec3::new(0.0, -0.1, 0.1),
        ];
        let (lo, hi) = (DVec3::splat(-1.0), DVec3::splat(1.0));
        assert!((minimiser_in(&points, &normals, lo, hi) - corner).length() < 1e-12);
        // Two planes: on their line x = 0.3, y = -0.2, at the mass point's z.
        let edge = minimiser_in(&points[..2], &normals[..2], lo, hi);
        assert!((edge.x - corner.x).abs() < 1e-12 && (edge.y - corner.y).abs() < 1e-12);
        assert!((edge.z - (corner.z - 0.025)).abs() < 1e-12);
    }

    #[test]
    fn a_corner_beside_the_cell_is_kept_and_one_further_gives_way_to_its_edge() {
        // Three planes meet at (0.5, 0.5, top), above the cell's top z = 0.4.
        let corner = |top: f64| {
            let normals = [DVec3::X, DVec3::X, DVec3::Y, DVec3::Y, DVec3::Z];
            let points = [
                DVec3::new(0.5, 0.1, 0.1),
                DVec3::new(0.5, 0.2, 0.3),
                DVec3::new(0.1, 0.5, 0.1),
                DVec3::new(0.2, 0.5, 0.3),
                DVec3::new(0.1, 0.1, top),
            ];
            let (lo, hi) = (DVec3::ZERO, DVec3::new(1.0, 1.0, 0.4));
            minimiser_in(&points, &normals, lo, hi)
        };
        // 0.1 above, within REACH of a side (1): the corner itself.
        let p = corner(0.5);
        assert!((p - DVec3::new(0.5, 0.5, 0.5)).length() < 1e-12, "{p}");
        // 1.1 above: z, with the fewest crossings, gives way: the edge
        // x = y = 0.5 at the mass point's z (0.46), clamped to the cell.
        let p = corner(1.5);
        assert!((p - DVec3::new(0.5, 0.5, 0.4)).length() < 1e-12, "{p}");
    }

    #[test]
    fn jacobi_diagonalises_a_skew_symmetric_matrix() {
        let m = DMat3::from_cols(
            DVec3::new(4.0, 1.0, -2.0),
            DVec3::new(1.0, 3.0, 0.5),
            DVec3::new(-2.0, 0.5, 1.0),
        );
        let (values, vectors) = eigen_symmetric(m);
        for k in 0..3 {
            let v = vectors.col(k);
            assert!((m * v - values[k] * v).length() < 1e-10, "{k}");
            assert!((v.length() - 1.0).abs() < 1e-12);
        }
    }
}
