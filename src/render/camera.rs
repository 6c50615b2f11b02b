//! The 4D camera: from the scene's `from`, `to`, `up`, `over` to an
//! orthonormal frame and one ray per pixel.
//!
//! In: a checked [`Camera`] (not degenerate) and an image size.
//! Out: [`Frame`] and [`Ray`]s, the contract shared by every backend
//! (docs/language.md section 2):
//! - `back = normalize(from - to)`, `up` and `over` Gram–Schmidt'ed against
//!   it, and `right` completing a positively oriented frame:
//!   det[right, up, over, back] = +1.
//! - Pixel (i, j), i the column from the left, j the row from the top:
//!   `s = (2(i + 0.5)/W - 1) a W/H`, `t = (1 - 2(j + 0.5)/H) a`, with
//!   `a = tan(fov/2)` (perspective: origin `from`, direction
//!   `normalize(-back + s right + t up)`) or `a = height/2` (orthographic:
//!   origin `from + s right + t up`, direction `-back`).
//! - The volume view's retina (section 2, "The volume view") is an N x N x N
//!   cube of voxels (i, j, k), cast as one image N wide and N^2 tall: row
//!   k N + j is voxel row j of layer k, and layer k adds
//!   `a (2(k + 0.5)/N - 1) over'` to the direction (perspective) or to the
//!   origin (orthographic) of what would be pixel (i, j) of an N x N slice.
//!   The term is left out where it is 0, so the middle layer of an odd
//!   retina is that slice, bit for bit.
//! - Every direction has unit length, so a ray parameter is a distance.
//! - A view may cast only a [`Region`] of its image (`imp4c --region`):
//!   pixel (i, j) of the region is pixel (x + i, y + j) of the image, with
//!   the very same ray, so a region is byte for byte that part of the
//!   whole picture.

use glam::{DMat4, DVec4};

use super::rules::{ROOT_TOLERANCE, ROOT_TOLERANCE_RELATIVE};
use crate::ir::{Camera, Projection};

/// A ray `origin + t dir`, `t >= 0`, with `|dir| = 1`.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Ray {
    pub origin: DVec4,
    pub dir: DVec4,
}

impl Ray {
    pub fn at(&self, t: f64) -> DVec4 {
        self.origin + t * self.dir
    }

    /// The same ray in a surface's own coordinates, for a surface drawn
    /// rotated by the orthonormal `rotate`: its inverse is its transpose,
    /// and lengths (so ray parameters) are preserved.
    pub fn to_local(&self, rotate: &DMat4) -> Ray {
        let inverse = rotate.transpose();
        Ray {
            origin: inverse * self.origin,
            dir: inverse * self.dir,
        }
    }
}

/// The camera's orthonormal, positively oriented frame.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Frame {
    pub right: DVec4,
    pub up: DVec4,
    pub over: DVec4,
    pub back: DVec4,
}

impl Frame {
    pub fn new(camera: &Camera) -> Frame {
        let back = (camera.from - camera.to).normalize();
        let up = (camera.up - camera.up.dot(back) * back).normalize();
        let over =
            (camera.over - camera.over.dot(back) * back - camera.over.dot(up) * up).normalize();
        // right . v = det[v, up, over, back]: the cofactors of the first column.
        let cofactor = |axis: usize| {
            let mut e = DVec4::ZERO;
            e[axis] = 1.0;
            DMat4::from_cols(e, up, over, back).determinant()
        };
        let right = DVec4::new(cofactor(0), cofactor(1), cofactor(2), cofactor(3)).normalize();
        Frame {
            right,
            up,
            over,
            back,
        }
    }

    /// The frame's vectors as the columns of a matrix.
    pub fn matrix(&self) -> DMat4 {
        DMat4::from_cols(self.right, self.up, self.over, self.back)
    }
}

/// A rectangle of an image's pixels: `width` x `height` from column `x`
/// and row `y` (the top-left pixel).
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub struct Region {
    pub x: u32,
    pub y: u32,
    pub width: u32,
    pub height: u32,
}

impl Region {
    /// All of a `width` x `height` image.
    pub fn whole(width: u32, height: u32) -> Region {
        Region {
            x: 0,
            y: 0,
            width,
            height,
        }
    }

    /// The column after the last one, in u64 so that it cannot overflow.
    pub fn right(&self) -> u64 {
        u64::from(self.x) + u64::from(self.width)
    }

    /// The row after the last one, in u64 so that it cannot overflow.
    pub fn bottom(&self) -> u64 {
        u64::from(self.y) + u64::from(self.height)
    }

    /// Whether the region is inside a `width` x `height` image.
    pub fn fits(&self, width: u32, height: u32) -> bool {
        self.right() <= u64::from(width) && self.bottom() <= u64::from(height)
    }
}

/// Rays of a `width` x `height` image seen by one camera: a slice view,
/// or a retina's `layers` layers stacked top to bottom; of it, the
/// [`Region`] that a render casts (all of it, but for `imp4c --region`).
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct View {
    pub from: DVec4,
    pub frame: Frame,
    projection: Projection,
    pub width: u32,
    pub height: u32,
    /// 1 for a slice view; N for a retina of side N (`height` = N^2).
    pub layers: u32,
    /// [`View::half_height`], computed once: every ray and every pixel
    /// footprint needs it, and a tangent per pixel showed in profiles.
    half_height: f64,
    /// The pixels a render casts, inside the image.
    region: Region,
}

impl View {
    pub fn new(camera: &Camera, width: u32, height: u32) -> View {
        View {
            from: camera.from,
            frame: Frame::new(camera),
            projection: camera.projection,
            width,
            height,
            layers: 1,
            half_height: match camera.projection {
                Projection::Perspective { fov } => (fov / 2.0).tan(),
                Projection::Orthographic { height } => height / 2.0,
            },
            region: Region::whole(width, height),
        }
    }

    /// The same rays, of which a render casts only `region`'s, or `None`
    /// when `region` is empty or leaves the image.
    pub fn cropped(self, region: Region) -> Option<View> {
        let inside = region.width > 0 && region.height > 0 && region.fits(self.width, self.height);
        inside.then_some(View { region, ..self })
    }

    /// The pixels a render casts: its picture is this region.
    pub fn region(&self) -> Region {
        self.region
    }

    /// The retina of side `side`: `side` layers of `side` x `side` voxels.
    pub fn retina(camera: &Camera, side: u32) -> View {
        View {
            height: side * side,
            layers: side,
            region: Region::whole(side, side * side),
            ..View::new(camera, side, side)
        }
    }

    pub fn is_retina(&self) -> bool {
        self.layers > 1
    }

    /// The rows of one layer: the image's height in a slice view.
    pub fn layer_height(&self) -> u32 {
        self.height / self.layers
    }

    /// The half-extent `a` of the image plane at distance 1 (perspective)
    /// or in world units (orthographic).
    pub fn half_height(&self) -> f64 {
        self.half_height
    }

    pub fn is_orthographic(&self) -> bool {
        matches!(self.projection, Projection::Orthographic { .. })
    }

    /// The coordinates (s, t, o) of pixel (i, j)'s centre along right, up'
    /// and over', in units of distance 1 (perspective) or world units
    /// (orthographic); o is 0 but in a retina's layers.
    pub fn plane_coordinates(&self, i: u32, j: u32) -> (f64, f64, f64) {
        let layer_height = self.layer_height();
        let (w, h) = (f64::from(self.width), f64::from(layer_height));
        let (layer, row) = (j / layer_height, j % layer_height);
        let a = self.half_height();
        let s = (2.0 * (f64::from(i) + 0.5) / w - 1.0) * a * (w / h);
        let t = (1.0 - 2.0 * (f64::from(row) + 0.5) / h) * a;
        let o = if self.is_retina() {
            (2.0 * (f64::from(layer) + 0.5) / f64::from(self.layers) - 1.0) * a
        } else {
            0.0
        };
        (s, t, o)
    }

    pub fn ray(&self, i: u32, j: u32) -> Ray {
        let (s, t, o) = self.plane_coordinates(i, j);
        let Frame {
            right,
            up,
            over,
            back,
        } = self.frame;
        // Never `+ 0 over`: it could turn a -0 component into +0.
        let across = |v: DVec4| if o != 0.0 { v + o * over } else { v };
        match self.projection {
            Projection::Perspective { .. } => Ray {
                origin: self.from,
                dir: across(-back + s * right + t * up).normalize(),
            },
            Projection::Orthographic { .. } => Ray {
                origin: across(self.from + s * right + t * up),
                dir: -back,
            },
        }
    }

    /// The bracket length below which a root at distance about `t` is
    /// refined no further (`crate::render`'s rules).
    pub fn root_tolerance(&self, t: f64) -> f64 {
        (ROOT_TOLERANCE * self.pixel_footprint(t)).min(ROOT_TOLERANCE_RELATIVE * t.max(1.0))
    }

    /// The width in world units that one pixel (or voxel) covers at
    /// distance `depth` along a ray: what keeps highlight bands a fixed
    /// number of pixels wide.
    pub fn pixel_footprint(&self, depth: f64) -> f64 {
        let per_unit = 2.0 * self.half_height() / f64::from(self.layer_height());
        match self.projection {
            Projection::Perspective { .. } => per_unit * depth,
            Projection::Orthographic { .. } => per_unit,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn camera(from: DVec4, up: DVec4, over: DVec4) -> Camera {
        Camera {
            from,
            to: DVec4::ZERO,
            up,
            over,
            projection: Projection::Perspective { fov: 1.0 },
        }
    }

    #[test]
    fn default_camera_on_w_has_x_to_the_right() {
        let frame = Frame::new(&camera(4.0 * DVec4::W, DVec4::Y, DVec4::Z));
        assert!((frame.right - DVec4::X).length() < 1e-12);
        assert!((frame.back - DVec4::W).length() < 1e-12);
    }

    #[test]
    fn frame_is_orthonormal_and_positive_for_skew_inputs() {
        let c = camera(
            DVec4::new(1.0, 2.0, -3.0, 4.0),
            DVec4::new(0.3, 1.0, 0.2, 0.1),
            DVec4::new(0.5, -0.2, 1.0, 0.7),
        );
        let m = Frame::new(&c).matrix();
        assert!((m.transpose() * m - DMat4::IDENTITY).abs_diff_eq(DMat4::ZERO, 1e-12));
        assert!((m.determinant() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_region_casts_the_rays_of_its_place_in_the_image() {
        let view = View::new(&camera(4.0 * DVec4::W, DVec4::Y, DVec4::Z), 7, 5);
        let region = Region {
            x: 2,
            y: 1,
            width: 5,
            height: 4,
        };
        let part = view.cropped(region).expect("inside");
        assert_eq!(part.region(), region);
        assert_eq!(part.ray(4, 3), view.ray(4, 3));
        assert_eq!(view.region(), Region::whole(7, 5));
        for outside in [
            Region { x: 3, ..region },
            Region { y: 2, ..region },
            Region { width: 0, ..region },
            Region {
                x: u32::MAX,
                ..region
            },
        ] {
            assert_eq!(view.cropped(outside), None, "{outside:?}");
        }
    }

    #[test]
    fn centre_pixel_of_odd_image_looks_at_target() {
        let view = View::new(&camera(4.0 * DVec4::W, DVec4::Y, DVec4::Z), 5, 3);
        let ray = view.ray(2, 1);
        assert!((ray.dir + DVec4::W).length() < 1e-12);
        let top_left = view.ray(0, 0);
        assert!(top_left.dir.x < 0.0 && top_left.dir.y > 0.0);
    }
}
