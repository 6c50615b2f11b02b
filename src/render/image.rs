//! Writing pictures: 8-bit sRGB PNG colour images and single-channel PFM
//! depth maps, each written atomically.
//!
//! In: a [`Picture`] (linear colours, depths, row 0 at the top).
//! Out: files. Invariants:
//! - PNG: each linear channel clamped to [0, 1], then encoded with the
//!   standard sRGB transfer function, rounded to 8 bits.
//! - PFM: `Pf`, little-endian (scale -1.0), rows bottom to top, the depth
//!   along the unit ray direction, `+inf` for a miss.
//! - A file is written to a temporary file in the destination's folder and
//!   renamed over it: a failed or interrupted write leaves any earlier
//!   file untouched.

use std::io::{self, Write};
use std::path::{Path, PathBuf};

use super::Picture;

/// The sRGB transfer function of a linear channel in [0, 1].
pub fn srgb_encode(linear: f64) -> f64 {
    let c = linear.clamp(0.0, 1.0);
    if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// The inverse of [`srgb_encode`].
pub fn srgb_decode(encoded: f64) -> f64 {
    if encoded <= 0.040_45 {
        encoded / 12.92
    } else {
        ((encoded + 0.055) / 1.055).powf(2.4)
    }
}

/// The picture's colours as 8-bit sRGB, row 0 at the top.
pub fn srgb8(picture: &Picture) -> Vec<u8> {
    picture
        .color
        .iter()
        .flat_map(|c| c.to_array())
        .map(|channel| (srgb_encode(channel) * 255.0).round() as u8)
        .collect()
}

/// How many pixels of two same-sized pictures are within `tolerance` of
/// each other on every channel of their 8-bit sRGB encoding: how the
/// backends are compared.
pub fn pixels_within(a: &Picture, b: &Picture, tolerance: u8) -> usize {
    srgb8(a)
        .chunks_exact(3)
        .zip(srgb8(b).chunks_exact(3))
        .filter(|(p, q)| p.iter().zip(*q).all(|(x, y)| x.abs_diff(*y) <= tolerance))
        .count()
}

pub fn png_bytes(picture: &Picture) -> io::Result<Vec<u8>> {
    let mut bytes = Vec::new();
    let mut encoder = png::Encoder::new(&mut bytes, picture.width, picture.height);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
    let mut writer = encoder.write_header().map_err(io::Error::other)?;
    writer
        .write_image_data(&srgb8(picture))
        .map_err(io::Error::other)?;
    writer.finish().map_err(io::Error::other)?;
    Ok(bytes)
}

pub fn pfm_bytes(picture: &Picture) -> Vec<u8> {
    let mut bytes = format!("Pf\n{} {}\n-1.0\n", picture.width, picture.height).into_bytes();
    let width = picture.width as usize;
    for row in picture.depth.chunks(width.max(1)).rev() {
        for &depth in row {
            bytes.extend_from_slice(&(depth as f32).to_le_bytes());
        }
    }
    bytes
}

/// Writes `bytes` to `path` through a temporary file in the same folder.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let mut builder = tempfile::Builder::new();
    // A temporary file is private (0600); the picture it becomes is not.
    #[cfg(unix)]
    builder.permissions(std::os::unix::fs::PermissionsExt::from_mode(0o644));
    let mut file = builder.tempfile_in(folder_of(path))?;
    file.write_all(bytes)?;
    file.as_file().sync_all()?;
    file.persist(path).map_err(|error| error.error)?;
    Ok(())
}

/// Checks, before any work, that `path` could be written: its folder
/// exists and accepts a new file, and `path` is not a folder.
pub fn check_writable(path: &Path) -> io::Result<()> {
    if path.is_dir() {
        return Err(io::Error::other("it is a folder"));
    }
    tempfile::NamedTempFile::new_in(folder_of(path)).map(drop)
}

fn folder_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Reads a PFM written by [`pfm_bytes`] back, rows top to bottom; for tests.
pub fn read_pfm(bytes: &[u8]) -> Option<(u32, u32, Vec<f32>)> {
    let mut lines = bytes.splitn(4, |&b| b == b'\n');
    if lines.next()? != b"Pf" {
        return None;
    }
    let size = std::str::from_utf8(lines.next()?).ok()?;
    let (w, h) = size.split_once(' ')?;
    let (w, h): (u32, u32) = (w.parse().ok()?, h.parse().ok()?);
    let scale: f64 = std::str::from_utf8(lines.next()?)
        .ok()?
        .trim()
        .parse()
        .ok()?;
    if scale >= 0.0 {
        return None;
    }
    let data = lines.next()?;
    let values: Vec<f32> = data
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    if values.len() != (w * h) as usize {
        return None;
    }
    let rows: Vec<f32> = values.chunks(w as usize).rev().flatten().copied().collect();
    Some((w, h, rows))
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    #[test]
    fn srgb_round_trips_and_clamps() {
        for x in [0.0, 0.001, 0.2, 0.5, 1.0] {
            assert!((srgb_decode(srgb_encode(x)) - x).abs() < 1e-12);
        }
        assert!((srgb_encode(2.0) - 1.0).abs() < 1e-12);
        assert_eq!(srgb_encode(-1.0), 0.0);
    }

    #[test]
    fn pfm_rows_go_bottom_to_top() {
        let picture = Picture {
            width: 2,
            height: 2,
            color: vec![DVec3::ZERO; 4],
            depth: vec![1.0, 2.0, 3.0, f64::INFINITY],
        };
        let bytes = pfm_bytes(&picture);
        assert!(bytes.starts_with(b"Pf\n2 2\n-1.0\n"));
        assert_eq!(&bytes[12..16], &3.0f32.to_le_bytes());
        let (_, _, back) = read_pfm(&bytes).unwrap();
        assert_eq!(back, vec![1.0, 2.0, 3.0, f32::INFINITY]);
    }
}
