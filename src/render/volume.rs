//! The volume view's second half: a retina, the N x N x N cube of first
//! hits that a 4D eye sees ([`Retina`], cast through
//! [`super::View::retina`]),
//! shown as a translucent volume from a 3D orbit camera ([`composite`]).
//!
//! In: a retina (colours and ray depths, a [`Picture`] N wide and N^2
//! tall), the look's [`VolumeLook`], the background and an image size.
//! Out: a [`Picture`] of that size: the colours composited front to back,
//! and as depth the 4D ray depth t of the first hit voxel each pixel's ray
//! meets (+inf where it meets none).
//!
//! What holds (docs/language.md section 2, "The volume view"):
//! - The retina is the cube [-1, 1]^3 with x along right (u, voxel index
//!   i), y along up' (v; j = 0 is the top, y = 1) and z along over' (s,
//!   index k): voxel (i, j, k) is the cube of side 2/N around its (u, v, s).
//! - The orbit camera looks at the centre from the unit direction
//!   (cos pitch sin yaw, sin pitch, cos pitch cos yaw), with y up, so yaw 0
//!   and pitch 0 look along -z with right to the right and up' up. It is a
//!   perspective camera of vertical angle [`ORBIT_FOV`], at the distance
//!   where the cube's circumscribed sphere just fits the image's shorter
//!   side: the whole cube is framed from every angle.
//! - A pixel's ray crosses voxels in order (a 3D DDA). A hit voxel crossed
//!   over a length l, in voxel sides, has opacity 1 - (1 - opacity)^l: a
//!   ray straight through it takes exactly `opacity`, and the picture does
//!   not depend on how many voxels a slanted ray happens to clip. Misses
//!   are empty. The rest of the light is the background's.
//! - With `depth_cue = on` each voxel's colour is tinted by its place along
//!   over', from [`COOL`] at s = -1 to [`WARM`] at s = 1, as Wire4 tints
//!   lines by w: which way a part of M lies off the middle hyperplane shows
//!   from every orbit.
//! - The cube's 12 edges are drawn over it, [`OUTLINE_PIXELS`] wide, in a
//!   grey that stands out from the background.

use glam::{DVec2, DVec3, Vec3};
use rayon::prelude::*;

use super::rules::Picture;
use crate::ir::{Color, VolumeLook};

/// The orbit camera's full vertical angle.
pub const ORBIT_FOV: f64 = std::f64::consts::PI / 6.0;

/// The depth cue's tint at s = -1 and at s = 1 (linear RGB, multiplied
/// into a voxel's colour): blue-grey to amber, of about equal brightness.
pub const COOL: DVec3 = DVec3::new(0.35, 0.7, 1.6);
pub const WARM: DVec3 = DVec3::new(1.5, 0.85, 0.3);

/// The outline's width in pixels.
pub const OUTLINE_PIXELS: f64 = 1.25;

/// How much of the outline's grey covers what is under it.
const OUTLINE_OPACITY: f64 = 0.6;

/// Below this transmittance nothing further along a ray shows in 8 bits.
const OPAQUE: f64 = 1.0 / 1024.0;

/// The first hits of an N x N x N retina's rays: voxel (i, j, k) is pixel
/// (i, k N + j) of the picture, so its index is i + N (j + N k), i running
/// fastest (the NRRD order).
#[derive(Clone, Debug, PartialEq)]
pub struct Retina {
    side: u32,
    voxels: Picture,
    /// The corners of the box of voxels around every hit, in the grid
    /// coordinates of [`march`] (None without hits): rays walk only it.
    occupied: Option<(DVec3, DVec3)>,
}

impl Retina {
    /// The retina of the picture that [`super::View::retina`]'s rays cast: `side`
    /// wide and `side`^2 tall. Panics on any other shape.
    pub fn new(side: u32, voxels: Picture) -> Retina {
        assert!(
            voxels.width == side && voxels.height == side * side,
            "a retina of side {side} is {side} x {} pixels, not {} x {}",
            side * side,
            voxels.width,
            voxels.height
        );
        let n = side as usize;
        let occupied = (voxels.depth.iter().enumerate())
            .filter(|(_, t)| t.is_finite())
            .map(|(index, _)| {
                let voxel = [index % n, index / n % n, index / (n * n)];
                DVec3::from_array(voxel.map(|c| c as f64))
            })
            .fold(None, |bounds: Option<(DVec3, DVec3)>, voxel| match bounds {
                Some((lo, hi)) => Some((lo.min(voxel), hi.max(voxel + 1.0))),
                None => Some((voxel, voxel + 1.0)),
            });
        Retina {
            side,
            voxels,
            occupied,
        }
    }

    /// N: the retina has N^3 voxels.
    pub fn side(&self) -> u32 {
        self.side
    }

    /// The index of voxel (i, j, k) in [`Retina::depths`] and [`Retina::colors`].
    pub fn index(&self, i: u32, j: u32, k: u32) -> usize {
        let n = self.side as usize;
        i as usize + n * (j as usize + n * k as usize)
    }

    /// Each voxel's ray depth t, +inf for a miss, in index order.
    pub fn depths(&self) -> &[f32] {
        &self.voxels.depth
    }

    /// Each voxel's linear colour (the background for a miss), in index order.
    pub fn colors(&self) -> &[Vec3] {
        &self.voxels.color
    }

    /// Layer k, the voxels with s = 2(k + 1/2)/N - 1, as an N x N picture.
    pub fn layer(&self, k: u32) -> Picture {
        let n = self.side as usize;
        let range = n * n * k as usize..n * n * (k as usize + 1);
        Picture {
            width: self.side,
            height: self.side,
            color: self.voxels.color[range.clone()].to_vec(),
            depth: self.voxels.depth[range].to_vec(),
        }
    }
}

/// How [`composite`] shows a retina: the orbit and opacity, the
/// background, and whether to cue depth along over'.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Showing {
    pub volume: VolumeLook,
    pub background: Color,
    pub depth_cue: bool,
}

/// The orbit camera of [`composite`] for a `width` x `height` image.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct OrbitCamera {
    pub eye: DVec3,
    forward: DVec3,
    right: DVec3,
    up: DVec3,
    /// tan(ORBIT_FOV / 2).
    half_height: f64,
    width: u32,
    height: u32,
}

impl OrbitCamera {
    pub fn new(look: &VolumeLook, width: u32, height: u32) -> OrbitCamera {
        let (yaw, pitch) = (look.yaw, look.pitch);
        let toward_eye = DVec3::new(
            pitch.cos() * yaw.sin(),
            pitch.sin(),
            pitch.cos() * yaw.cos(),
        );
        let half_height = (ORBIT_FOV / 2.0).tan();
        let aspect = f64::from(width) / f64::from(height);
        let half_angle = (half_height * aspect.min(1.0)).atan();
        let distance = 3f64.sqrt() / half_angle.sin();
        let forward = -toward_eye;
        // The checker keeps the pitch short of +-90 degrees, so forward is
        // never along y.
        let right = forward.cross(DVec3::Y).normalize();
        OrbitCamera {
            eye: distance * toward_eye,
            forward,
            right,
            up: right.cross(forward),
            half_height,
            width,
            height,
        }
    }

    /// The unit direction of pixel (x, y)'s ray, y from the top.
    pub fn ray(&self, x: u32, y: u32) -> DVec3 {
        let (w, h) = (f64::from(self.width), f64::from(self.height));
        let s = (2.0 * (f64::from(x) + 0.5) / w - 1.0) * self.half_height * (w / h);
        let t = (1.0 - 2.0 * (f64::from(y) + 0.5) / h) * self.half_height;
        (self.forward + s * self.right + t * self.up).normalize()
    }

    /// Where the point `p` of the cube's space lands, in pixels (x from the
    /// left, y from the top), for a point in front of the camera.
    pub fn project(&self, p: DVec3) -> DVec2 {
        let q = p - self.eye;
        let depth = q.dot(self.forward);
        let (w, h) = (f64::from(self.width), f64::from(self.height));
        let s = q.dot(self.right) / depth / (self.half_height * (w / h));
        let t = q.dot(self.up) / depth / self.half_height;
        DVec2::new((s + 1.0) * w / 2.0, (1.0 - t) * h / 2.0)
    }
}

/// The retina seen from the orbit camera; see the module doc.
pub fn composite(retina: &Retina, showing: &Showing, width: u32, height: u32) -> Picture {
    let (look, background) = (&showing.volume, showing.background);
    let camera = OrbitCamera::new(look, width, height);
    let mut picture = Picture::new(width, height, background);
    let edges = outline(&camera);
    let outline_color = background.lerp(DVec3::ONE - background, 0.6);
    // ln(1 - opacity): a voxel crossed over l sides lets exp(l ln(1 - a)) through.
    let log_clear = (1.0 - look.opacity).ln();
    // The tint of each layer k.
    let n = retina.side;
    let tints: Vec<DVec3> = (0..n)
        .map(|k| match showing.depth_cue {
            true => COOL.lerp(WARM, (f64::from(k) + 0.5) / f64::from(n)),
            false => DVec3::ONE,
        })
        .collect();
    let row_length = (width as usize).max(1);
    picture
        .color
        .par_chunks_mut(row_length)
        .zip(picture.depth.par_chunks_mut(row_length))
        .enumerate()
        .for_each(|(y, (colors, depths))| {
            for (x, (color, depth)) in colors.iter_mut().zip(depths.iter_mut()).enumerate() {
                let (x, y) = (x as u32, y as u32);
                let ray = (camera.eye, camera.ray(x, y));
                let (c, t) = march(retina, ray, log_clear, &tints, background);
                let centre = DVec2::new(f64::from(x) + 0.5, f64::from(y) + 0.5);
                let cover = edges
                    .iter()
                    .map(|&(a, b)| line_cover(centre, a, b))
                    .fold(0.0, f64::max);
                *color = c.lerp(outline_color, OUTLINE_OPACITY * cover).as_vec3();
                *depth = t;
            }
        });
    picture
}

/// The cube's 12 edges on the image.
fn outline(camera: &OrbitCamera) -> Vec<(DVec2, DVec2)> {
    let corner = |c: usize| {
        let bit = |b: usize| if c & b != 0 { 1.0 } else { -1.0 };
        camera.project(DVec3::new(bit(1), bit(2), bit(4)))
    };
    (0..8)
        .flat_map(|c| [1, 2, 4].map(|b| (c, c | b)))
        .filter(|(a, b)| a != b)
        .map(|(a, b)| (corner(a), corner(b)))
        .collect()
}

/// How much of the pixel centred at `p` a line from `a` to `b`,
/// [`OUTLINE_PIXELS`] wide, covers: 1 on it, fading over a pixel.
fn line_cover(p: DVec2, a: DVec2, b: DVec2) -> f64 {
    let ab = b - a;
    let along = ((p - a).dot(ab) / ab.length_squared().max(f64::MIN_POSITIVE)).clamp(0.0, 1.0);
    let distance = (p - (a + along * ab)).length();
    (OUTLINE_PIXELS / 2.0 + 0.5 - distance).clamp(0.0, 1.0)
}

/// Composites the hit voxels along the ray from `eye` in direction `dir`
/// (the cube's space), front to back, each tinted by its layer's `tints`:
/// the colour, and the ray depth t of the first hit voxel.
fn march(
    retina: &Retina,
    (eye, dir): (DVec3, DVec3),
    log_clear: f64,
    tints: &[DVec3],
    background: Color,
) -> (Color, f32) {
    let Some((lo, hi)) = retina.occupied else {
        return (background, f32::INFINITY);
    };
    // Grid coordinates: voxel (i, j, k) is the unit cube at (i, j, k).
    let half = f64::from(retina.side) / 2.0;
    let origin = DVec3::new(
        (eye.x + 1.0) * half,
        (1.0 - eye.y) * half,
        (eye.z + 1.0) * half,
    );
    let step = DVec3::new(dir.x * half, -dir.y * half, dir.z * half);
    let inverse = step.recip();
    let (a, b) = ((lo - origin) * inverse, (hi - origin) * inverse);
    let (enter, exit) = (a.min(b).max_element().max(0.0), a.max(b).min_element());
    // False for a NaN too.
    let crosses = enter < exit;
    if !crosses {
        return (background, f32::INFINITY);
    }
    let start = origin + step * enter;
    let mut voxel = start.floor().clamp(lo, hi - 1.0);
    let sign = step.signum();
    let next_plane = voxel + (sign.max(DVec3::ZERO));
    // The ray parameter where each axis's next voxel boundary is crossed.
    let mut t_next = DVec3::select(
        step.cmpeq(DVec3::ZERO),
        DVec3::INFINITY,
        (next_plane - origin) * inverse,
    );
    let t_delta = inverse.abs();
    let mut t = enter;
    let mut color = DVec3::ZERO;
    let mut clear = 1.0;
    let mut first_depth = f32::INFINITY;
    loop {
        let leave = t_next.min_element().min(exit);
        let index = retina.index(voxel.x as u32, voxel.y as u32, voxel.z as u32);
        let depth = retina.voxels.depth[index];
        if depth.is_finite() && leave > t {
            if first_depth.is_infinite() {
                first_depth = depth;
            }
            // The length crossed, in voxel sides: |step| is n/2 per unit of t.
            let length = (leave - t) * half;
            let opacity = 1.0 - (length * log_clear).exp();
            let tint = tints[voxel.z as usize];
            color += clear * opacity * tint * retina.voxels.color[index].as_dvec3();
            clear *= 1.0 - opacity;
            if clear < OPAQUE {
                break;
            }
        }
        if leave >= exit {
            break;
        }
        t = leave;
        let axis = if t_next.x <= t_next.y && t_next.x <= t_next.z {
            0
        } else if t_next.y <= t_next.z {
            1
        } else {
            2
        };
        voxel[axis] += sign[axis];
        if voxel[axis] < lo[axis] || voxel[axis] >= hi[axis] {
            break;
        }
        t_next[axis] += t_delta[axis];
    }
    (color + clear * background, first_depth)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn yaw_and_pitch_zero_look_down_the_z_axis_with_x_to_the_right() {
        let camera = OrbitCamera::new(
            &VolumeLook {
                yaw: 0.0,
                pitch: 0.0,
                opacity: 0.1,
            },
            101,
            101,
        );
        assert!((camera.ray(50, 50) + DVec3::Z).length() < 1e-12);
        assert!(camera.ray(100, 50).x > 0.0 && camera.ray(50, 0).y > 0.0);
        let centre = camera.project(DVec3::ZERO);
        assert!((centre - DVec2::splat(50.5)).length() < 1e-9);
    }

    #[test]
    fn the_depth_cue_tints_the_layer_nearest_the_eye() {
        // Two layers of white hits: seen from +z the front one is k = 1,
        // s = 1/2; from -z it is k = 0, s = -1/2.
        let mut voxels = Picture::new(2, 4, DVec3::ZERO);
        voxels.color.fill(Vec3::ONE);
        voxels.depth.fill(1.0);
        let retina = Retina::new(2, voxels);
        let centre = |yaw: f64, depth_cue| {
            let showing = Showing {
                volume: VolumeLook {
                    yaw,
                    pitch: 0.0,
                    opacity: 1.0,
                },
                background: DVec3::ZERO,
                depth_cue,
            };
            let picture = composite(&retina, &showing, 21, 21);
            picture.color[picture.index(10, 10)]
        };
        let front = centre(0.0, true);
        let back = centre(std::f64::consts::PI, true);
        assert!(front.x > front.z && back.z > back.x, "{front} {back}");
        let plain = centre(0.0, false);
        assert!((plain - Vec3::ONE).length() < 1e-6, "{plain}");
    }

    #[test]
    fn the_cube_is_framed_from_every_angle() {
        for (yaw, pitch) in [(0.0, 0.0), (0.5, 0.3), (2.0, -1.2), (-3.0, 1.5)] {
            let look = VolumeLook {
                yaw,
                pitch,
                opacity: 0.1,
            };
            for (width, height) in [(200, 100), (100, 200)] {
                let camera = OrbitCamera::new(&look, width, height);
                for (a, b) in outline(&camera) {
                    for p in [a, b] {
                        assert!(p.x >= 0.0 && p.x <= f64::from(width), "{p} of {width}");
                        assert!(p.y >= 0.0 && p.y <= f64::from(height), "{p} of {height}");
                    }
                }
            }
        }
    }
}
