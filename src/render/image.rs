//! Encoding pictures: 8-bit sRGB PNG colour images and single-channel PFM
//! depth maps (the files are written by [`super::output`], whose
//! [`write_atomic`] is re-exported here for its callers).
//!
//! In: a [`Picture`] (linear colours, depths, row 0 at the top).
//! Out: the bytes, into any writer. Invariants:
//! - PNG: each linear channel clamped to [0, 1], then encoded with the
//!   standard sRGB transfer function, rounded to 8 bits.
//! - PFM: `Pf`, little-endian (scale -1.0), rows bottom to top, the depth
//!   along the unit ray direction, `+inf` for a miss.
//! - Both formats are encoded a row at a time as they are written: beside
//!   the picture, writing holds one row and the encoder's buffers, never
//!   a copy of the whole image (8-bit, compressed or PFM).

use std::io::{self, Write};

use super::rules::Picture;

pub use super::output::{check_writable, write_atomic};

/// The PNG encoder's buffer before it compresses: a few rows, not the image.
const PNG_CHUNK: usize = 1 << 16;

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

/// A linear colour as 8-bit sRGB.
pub fn srgb8_pixel(color: glam::Vec3) -> [u8; 3] {
    color
        .to_array()
        .map(|channel| (srgb_encode(f64::from(channel)) * 255.0).round() as u8)
}

/// The picture's colours as 8-bit sRGB, row 0 at the top; for tests (the
/// writers encode a row at a time).
pub fn srgb8(picture: &Picture) -> Vec<u8> {
    picture.color.iter().flat_map(|&c| srgb8_pixel(c)).collect()
}

/// How many pixels of two same-sized pictures are within `tolerance` of
/// each other on every channel of their 8-bit sRGB encoding: how the
/// backends are compared.
pub fn pixels_within(a: &Picture, b: &Picture, tolerance: u8) -> usize {
    a.color
        .iter()
        .zip(&b.color)
        .filter(|(&p, &q)| {
            let (p, q) = (srgb8_pixel(p), srgb8_pixel(q));
            p.iter().zip(q).all(|(x, y)| x.abs_diff(y) <= tolerance)
        })
        .count()
}

/// Encodes `picture` as an 8-bit sRGB PNG into `out`, a row at a time.
pub fn write_png(out: impl Write, picture: &Picture) -> io::Result<()> {
    write_png_tagged(out, picture, &[])
}

/// [`write_png`] with `text` as tEXt chunks (keyword, text) before the
/// pixels.
pub fn write_png_tagged(
    out: impl Write,
    picture: &Picture,
    text: &[(&str, String)],
) -> io::Result<()> {
    write_png_rows(out, picture.width, picture.height, text, |stream| {
        let mut row = Vec::with_capacity(3 * picture.width as usize);
        for (colors, _) in picture.rows() {
            row.clear();
            row.extend(colors.iter().flat_map(|&c| srgb8_pixel(c)));
            stream.write_all(&row)?;
        }
        Ok(())
    })
}

/// Encodes a `width` x `height` 8-bit sRGB PNG, with `text` as tEXt
/// chunks, into `out`: `rows` writes the rows (3 bytes a pixel, top
/// first) as they come. Every PNG imp4 writes is encoded here, so the
/// same rows make the same bytes, whoever writes them.
pub fn write_png_rows<W: Write>(
    out: W,
    width: u32,
    height: u32,
    text: &[(&str, String)],
    rows: impl FnOnce(&mut png::StreamWriter<'_, W>) -> io::Result<()>,
) -> io::Result<()> {
    let mut encoder = png::Encoder::new(out, width, height);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
    // zlib level 3: the default, 6, took a sixth of a still's wall time
    // (one core, after the render) for files 7% smaller; the fast levels'
    // files are 40% larger.
    encoder.set_deflate_compression(png::DeflateCompression::Level(3));
    for (keyword, text) in text {
        encoder
            .add_text_chunk(keyword.to_string(), text.clone())
            .map_err(io::Error::other)?;
    }
    let mut writer = encoder.write_header().map_err(io::Error::other)?;
    {
        let mut stream = writer
            .stream_writer_with_size(PNG_CHUNK)
            .map_err(io::Error::other)?;
        rows(&mut stream)?;
        stream.finish().map_err(io::Error::other)?;
    }
    writer.finish().map_err(io::Error::other)
}

/// Writes `picture`'s depths as a PFM into `out`, a row at a time, bottom
/// row first.
pub fn write_pfm(mut out: impl Write, picture: &Picture) -> io::Result<()> {
    write!(out, "Pf\n{} {}\n-1.0\n", picture.width, picture.height)?;
    let mut row = Vec::with_capacity(4 * picture.width as usize);
    for (_, depths) in picture.rows().rev() {
        row.clear();
        row.extend(depths.iter().flat_map(|depth| depth.to_le_bytes()));
        out.write_all(&row)?;
    }
    out.flush()
}

/// The PNG's bytes in memory; for tests.
pub fn png_bytes(picture: &Picture) -> io::Result<Vec<u8>> {
    let mut bytes = Vec::new();
    write_png(&mut bytes, picture)?;
    Ok(bytes)
}

/// The PFM's bytes in memory; for tests.
pub fn pfm_bytes(picture: &Picture) -> Vec<u8> {
    let mut bytes = Vec::new();
    write_pfm(&mut bytes, picture).expect("writing to memory cannot fail");
    bytes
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
    use glam::Vec3;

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
            color: vec![Vec3::ZERO; 4],
            depth: vec![1.0, 2.0, 3.0, f32::INFINITY],
        };
        let bytes = pfm_bytes(&picture);
        assert!(bytes.starts_with(b"Pf\n2 2\n-1.0\n"));
        assert_eq!(&bytes[12..16], &3.0f32.to_le_bytes());
        let (_, _, back) = read_pfm(&bytes).unwrap();
        assert_eq!(back, vec![1.0, 2.0, 3.0, f32::INFINITY]);
    }

    #[test]
    fn png_rows_decode_to_the_srgb_colours() {
        let picture = Picture {
            width: 3,
            height: 2,
            color: (0..6).map(|k| Vec3::splat(k as f32 / 5.0)).collect(),
            depth: vec![f32::INFINITY; 6],
        };
        let bytes = png_bytes(&picture).unwrap();
        let mut reader = png::Decoder::new(std::io::Cursor::new(bytes))
            .read_info()
            .unwrap();
        let mut decoded = vec![0; reader.output_buffer_size().unwrap()];
        reader.next_frame(&mut decoded).unwrap();
        assert_eq!(decoded, srgb8(&picture));
    }
}
