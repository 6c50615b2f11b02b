//! A surface's solid on the slice, as one field of three variables.
//!
//! In: a surface's field F and domain, its rotation, and the camera's
//! frame and `to`. Out: a [`SliceField`]: tapes of
//! G(x, y, z) = max(F(q), box(q)), q = R^T (to + x right + y up' + z back),
//! where box(q) = max_a max(lo_a - q_a, q_a - hi_a) is negative exactly
//! inside the domain; and [`slice_bounds`], the box of (x, y, z) where
//! the hyperplane meets the domain.
//!
//! What holds:
//! - {G <= 0} is the surface's solid {F <= 0} clipped by its domain, in
//!   the slice's coordinates, so the domain's walls cap it: where the
//!   solid meets a wall, the mesh closes over the cap.
//! - The composition is built in the field's own DAG (hash-consed, folded),
//!   so intervals over a cell are F's intervals over the cell's image,
//!   with no box around a box, and the gradient of G is F's 4D gradient
//!   projected on right, up' and back (the chain rule), or a wall's normal.
//! - Outside the slice's bounds G > 0 (the box term is positive there),
//!   so a grid a little larger than the bounds has no surface on its border.

use glam::{DMat4, DVec3, DVec4};

use crate::eval::Tape;
use crate::ir::{Axis, BinaryOp, Context, Domain, Field, Node, NodeId};
use crate::render::Frame;

/// G and its gradient as tapes of (x, y, z); w is unused.
pub struct SliceField {
    /// Output G.
    pub value: Tape,
    /// Outputs G, dG/dx, dG/dy, dG/dz.
    pub gradient: Tape,
}

/// The affine map from the slice's (x, y, z) to a surface's own
/// coordinates: `origin + x axes[0] + y axes[1] + z axes[2]`.
#[derive(Copy, Clone, Debug)]
pub struct Embedding {
    origin: DVec4,
    axes: [DVec4; 3],
    /// The hyperplane's normal in the surface's coordinates.
    normal: DVec4,
}

impl Embedding {
    pub fn new(rotation: &DMat4, frame: &Frame, to: DVec4) -> Embedding {
        let inverse = rotation.transpose();
        Embedding {
            origin: inverse * to,
            axes: [frame.right, frame.up, frame.back].map(|axis| inverse * axis),
            normal: inverse * frame.over,
        }
    }

    /// The slice's coordinates of a point of the hyperplane.
    fn coordinates(&self, q: DVec4) -> DVec3 {
        let d = q - self.origin;
        DVec3::new(
            self.axes[0].dot(d),
            self.axes[1].dot(d),
            self.axes[2].dot(d),
        )
    }
}

impl SliceField {
    pub fn new(field: &Field, domain: &Domain, embedding: &Embedding) -> SliceField {
        let mut context = Context::new();
        let vars = [Axis::X, Axis::Y, Axis::Z].map(|axis| context.var(axis));
        let q: [NodeId; 4] = std::array::from_fn(|a| {
            let mut sum = context.constant(embedding.origin[a]);
            for (var, axis) in vars.iter().zip(&embedding.axes) {
                let k = context.constant(axis[a]);
                let term = context.mul(k, *var);
                sum = context.add(sum, term);
            }
            sum
        });
        let f = compose(field, &mut context, &q);
        let mut outside = None;
        for (a, &qa) in q.iter().enumerate() {
            let (lo, hi) = (
                context.constant(domain.lo[a]),
                context.constant(domain.hi[a]),
            );
            let below = context.sub(lo, qa);
            let above = context.sub(qa, hi);
            let wall = context.binary(BinaryOp::Max, below, above);
            outside = Some(match outside {
                None => wall,
                Some(o) => context.binary(BinaryOp::Max, o, wall),
            });
        }
        let g = context.binary(BinaryOp::Max, f, outside.expect("four axes"));
        let [dx, dy, dz, _] = crate::deriv::gradient(&mut context, g);
        SliceField {
            value: Tape::new(&context, &[g]),
            gradient: Tape::new(&context, &[g, dx, dy, dz]),
        }
    }
}

/// F with each variable replaced by `q`'s node, rebuilt in `context`.
fn compose(field: &Field, context: &mut Context, q: &[NodeId; 4]) -> NodeId {
    let nodes = &field.context.nodes()[..=field.root.index()];
    let mut moved: Vec<NodeId> = Vec::with_capacity(nodes.len());
    for node in nodes {
        let m = |id: NodeId| moved[id.index()];
        let id = match *node {
            Node::Const(bits) => context.constant(f64::from_bits(bits)),
            Node::Var(axis) => q[axis.index()],
            Node::Param(p) => context.param(p),
            Node::Unary(op, a) => context.unary(op, m(a)),
            Node::Binary(op, a, b) => context.binary(op, m(a), m(b)),
            Node::PowI(a, n) => context.powi(m(a), n),
        };
        moved.push(id);
    }
    moved[field.root.index()]
}

/// The box of the slice's coordinates where the hyperplane meets the
/// domain, or `None` where it misses it: the hull of the points where the
/// hyperplane crosses the domain's 32 edges (the vertices of the slice of
/// the box, a convex polytope).
pub fn slice_bounds(domain: &Domain, embedding: &Embedding) -> Option<(DVec3, DVec3)> {
    let n = embedding.normal;
    let offset = n.dot(embedding.origin);
    let mut bounds: Option<(DVec3, DVec3)> = None;
    let mut add = |q: DVec4| {
        let p = embedding.coordinates(q);
        bounds = Some(match bounds {
            None => (p, p),
            Some((lo, hi)) => (lo.min(p), hi.max(p)),
        });
    };
    for axis in 0..4 {
        for corner in 0..16usize {
            if corner & 1 << axis != 0 {
                continue;
            }
            let mut q = domain.lo;
            for a in 0..4 {
                if corner & 1 << a != 0 {
                    q[a] = domain.hi[a];
                }
            }
            // n . q is linear along the edge q + s e_axis.
            let rest = n.dot(q) - n[axis] * q[axis];
            if n[axis] != 0.0 {
                let s = (offset - rest) / n[axis];
                if (domain.lo[axis]..=domain.hi[axis]).contains(&s) {
                    q[axis] = s;
                    add(q);
                }
            } else if rest == offset {
                add(q);
                q[axis] = domain.hi[axis];
                add(q);
            }
        }
    }
    bounds
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_slice_of_a_box_along_an_axis_is_its_face() {
        let domain = Domain {
            lo: DVec4::new(-1.0, -2.0, -3.0, -4.0),
            hi: DVec4::new(1.0, 2.0, 3.0, 4.0),
        };
        let frame = Frame {
            right: DVec4::X,
            up: DVec4::Y,
            over: DVec4::Z,
            back: DVec4::W,
        };
        let embedding = Embedding::new(&DMat4::IDENTITY, &frame, DVec4::new(0.0, 0.0, 0.5, 0.0));
        let (lo, hi) = slice_bounds(&domain, &embedding).expect("it meets the box");
        assert!((lo - DVec3::new(-1.0, -2.0, -4.0)).length() < 1e-12);
        assert!((hi - DVec3::new(1.0, 2.0, 4.0)).length() < 1e-12);
        let beyond = Embedding::new(&DMat4::IDENTITY, &frame, DVec4::new(0.0, 0.0, 3.5, 0.0));
        assert_eq!(slice_bounds(&domain, &beyond), None);
    }
}
