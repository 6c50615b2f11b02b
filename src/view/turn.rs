//! Turns of the camera frame in the six coordinate planes of R^4.
//!
//! In: angles in the planes of the frame (right, up', over', back), the
//! columns 0..4 of a frame matrix. Out: rotations in SO(4), and back: the
//! six [`Plane`] angles of any rotation ([`angles`]), so that the panel can
//! show a turn as six numbers and snap them to quarter turns.
//!
//! What holds: a turn by `angle` in the plane (a, b) maps a to
//! `cos a + sin b` and b to `-sin a + cos b` ([`givens`]); every rotation
//! Q is exactly `givens(RU, t0) givens(RO, t1) givens(RB, t2) givens(UO, t3)
//! givens(UB, t4) givens(OB, t5)` for the angles `angles(Q)` in (-pi, pi]
//! ([`compose`]); [`orthonormalize`] keeps det +1.

use glam::{DMat4, DVec4};

/// A coordinate plane of the camera frame (right, up', over', back).
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Plane {
    RightUp,
    RightOver,
    RightBack,
    UpOver,
    UpBack,
    OverBack,
}

impl Plane {
    /// The six planes, in the order [`compose`] multiplies them.
    pub const ALL: [Plane; 6] = [
        Plane::RightUp,
        Plane::RightOver,
        Plane::RightBack,
        Plane::UpOver,
        Plane::UpBack,
        Plane::OverBack,
    ];

    /// The frame columns (a, b) spanning the plane.
    pub fn axes(self) -> (usize, usize) {
        match self {
            Plane::RightUp => (0, 1),
            Plane::RightOver => (0, 2),
            Plane::RightBack => (0, 3),
            Plane::UpOver => (1, 2),
            Plane::UpBack => (1, 3),
            Plane::OverBack => (2, 3),
        }
    }

    /// How the panel names it.
    pub fn label(self) -> &'static str {
        match self {
            Plane::RightUp => "right–up",
            Plane::RightOver => "right–over",
            Plane::RightBack => "right–back",
            Plane::UpOver => "up–over",
            Plane::UpBack => "up–back",
            Plane::OverBack => "over–back",
        }
    }
}

/// The rotation by `angle` in `plane`: column a becomes `cos e_a + sin e_b`,
/// column b becomes `-sin e_a + cos e_b`. Multiplied on the right of a
/// frame matrix, it turns the frame's own vectors a and b.
pub fn givens(plane: Plane, angle: f64) -> DMat4 {
    let (a, b) = plane.axes();
    let (sin, cos) = angle.sin_cos();
    let mut m = DMat4::IDENTITY;
    m.col_mut(a)[a] = cos;
    m.col_mut(a)[b] = sin;
    m.col_mut(b)[a] = -sin;
    m.col_mut(b)[b] = cos;
    m
}

/// The product of the six plane turns, in the order of [`Plane::ALL`].
pub fn compose(angles: [f64; 6]) -> DMat4 {
    Plane::ALL
        .iter()
        .zip(angles)
        .fold(DMat4::IDENTITY, |m, (&plane, angle)| {
            m * givens(plane, angle)
        })
}

/// The six angles, in (-pi, pi], with `compose(angles(q)) == q` for a
/// rotation `q` (up to rounding).
///
/// Left-multiplying by `givens(plane, t)^T` rotates rows a and b; choosing
/// `t = atan2(m[b][a], m[a][a])` zeroes the entry in row b of column a and
/// leaves a non-negative one in row a. The planes with a = 0 clear column
/// 0 to e_0, those with a = 1 column 1, the last column 2; column 3 is then
/// e_3 because det q = +1. So the transposes' product undoes q.
pub fn angles(q: DMat4) -> [f64; 6] {
    let mut m = q;
    Plane::ALL.map(|plane| {
        let (a, b) = plane.axes();
        let angle = m.col(a)[b].atan2(m.col(a)[a]);
        m = givens(plane, angle).transpose() * m;
        angle
    })
}

/// The nearest orthonormal matrix by Gram–Schmidt on the columns, so that
/// thousands of small turns do not drift off SO(4) (near a rotation, the
/// result is a rotation: det stays +1).
pub fn orthonormalize(m: DMat4) -> DMat4 {
    let mut columns: [DVec4; 4] = [m.x_axis, m.y_axis, m.z_axis, m.w_axis];
    for i in 0..4 {
        let mut v = columns[i];
        for done in &columns[..i] {
            v -= v.dot(*done) * *done;
        }
        columns[i] = v.normalize();
    }
    DMat4::from_cols(columns[0], columns[1], columns[2], columns[3])
}

/// The angle nearest to `angle` that is a whole number of quarter turns.
pub fn snap_quarter(angle: f64) -> f64 {
    (angle / std::f64::consts::FRAC_PI_2).round() * std::f64::consts::FRAC_PI_2
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    fn close(a: DMat4, b: DMat4, tolerance: f64) -> bool {
        (a - b).abs_diff_eq(DMat4::ZERO, tolerance)
    }

    #[test]
    fn a_quarter_turn_takes_a_to_b_and_b_to_minus_a() {
        for plane in Plane::ALL {
            let (a, b) = plane.axes();
            let m = givens(plane, FRAC_PI_2);
            let mut e_b = DVec4::ZERO;
            e_b[b] = 1.0;
            assert!((m.col(a) - e_b).length() < 1e-15, "{plane:?}");
            let mut minus_e_a = DVec4::ZERO;
            minus_e_a[a] = -1.0;
            assert!((m.col(b) - minus_e_a).length() < 1e-15, "{plane:?}");
            assert!((m.determinant() - 1.0).abs() < 1e-15);
        }
    }

    #[test]
    fn angles_recompose_every_rotation() {
        let samples = [
            [0.3, -1.2, 2.9, 0.01, -3.1, 1.7],
            [0.0; 6],
            [FRAC_PI_2, 0.0, -FRAC_PI_2, FRAC_PI_2, 0.0, 3.0],
            [3.1, 1.55, -0.5, 2.5, -2.5, 0.7],
        ];
        for sample in samples {
            let q = compose(sample);
            let recomposed = compose(angles(q));
            assert!(close(q, recomposed, 1e-12), "{sample:?}");
        }
    }

    #[test]
    fn snapped_angles_give_a_signed_permutation() {
        let q = compose([0.2, 1.4, -1.7, 3.0, -0.1, 0.8]);
        let snapped = compose(angles(q).map(snap_quarter));
        for column in 0..4 {
            let c = snapped.col(column);
            let ones = (0..4).filter(|&i| (c[i].abs() - 1.0).abs() < 1e-12).count();
            let zeros = (0..4).filter(|&i| c[i].abs() < 1e-12).count();
            assert_eq!((ones, zeros), (1, 3), "column {column}: {c:?}");
        }
        assert!((snapped.determinant() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn orthonormalize_repairs_drift_and_keeps_orientation() {
        let mut q = DMat4::IDENTITY;
        for _ in 0..100_000 {
            q *= givens(Plane::RightOver, 0.013) * givens(Plane::UpBack, -0.007);
        }
        let repaired = orthonormalize(q);
        assert!(close(
            repaired.transpose() * repaired,
            DMat4::IDENTITY,
            1e-14
        ));
        assert!((repaired.determinant() - 1.0).abs() < 1e-14);
        assert!(close(repaired, q, 1e-9));
    }
}
