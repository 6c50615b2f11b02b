//! Writing a retina as NRRD volumes, the format ParaView and 3D Slicer
//! open as they are (docs/language.md section 16 says how), and reading
//! them back.
//!
//! In: a [`Retina`]. Out: two kinds of file, both `NRRD0004` with a raw,
//! little-endian body after the header's blank line, index i running
//! fastest, then j, then k (voxel (i, j, k) of the retina):
//! - depths ([`write_depths`]): `type: float`, `dimension: 3`,
//!   `sizes: N N N`; each voxel's first-hit ray depth t in R^4, +inf for a
//!   miss;
//! - colours ([`write_colors`]): `type: uchar`, `dimension: 4`,
//!   `sizes: 4 N N N`, `kinds: RGBA-color domain domain domain`; 8-bit
//!   sRGB like the PNG, alpha 255 for a hit and 0 for a miss.
//!
//! Both have `spacings` of 2/N, the voxel's side in the retina's
//! coordinates (u, v, s in [-1, 1]), and are written a layer at a time.
//! No crate on crates.io writes NRRD and is kept up; the format is a
//! dozen lines of header, and [`read`] is its test.

use std::io::{self, Write};

use super::image::srgb8_pixel;
use super::volume::Retina;

/// Writes the retina's depths; see the module doc.
pub fn write_depths(mut out: impl Write, retina: &Retina) -> io::Result<()> {
    let n = retina.side();
    header(
        &mut out,
        "the first hit's ray depth t in R^4 of each retina voxel; +inf is a miss",
        "float",
        &[n, n, n],
        "domain domain domain",
    )?;
    let layer = n as usize * n as usize;
    let mut bytes = Vec::with_capacity(4 * layer);
    for depths in retina.depths().chunks(layer.max(1)) {
        bytes.clear();
        bytes.extend(depths.iter().flat_map(|t| t.to_le_bytes()));
        out.write_all(&bytes)?;
    }
    out.flush()
}

/// A voxel's colour as the RGBA volume stores it: 8-bit sRGB, alpha 255
/// for a hit (a finite `depth`) and 0 for a miss.
pub fn rgba8_voxel(color: glam::Vec3, depth: f32) -> [u8; 4] {
    let [r, g, b] = srgb8_pixel(color);
    [r, g, b, if depth.is_finite() { 255 } else { 0 }]
}

/// Writes the retina's colours as RGBA; see the module doc.
pub fn write_colors(mut out: impl Write, retina: &Retina) -> io::Result<()> {
    let n = retina.side();
    header(
        &mut out,
        "the colour of each retina voxel, 8-bit sRGB; alpha 0 is a miss",
        "uchar",
        &[4, n, n, n],
        "RGBA-color domain domain domain",
    )?;
    let layer = n as usize * n as usize;
    let mut bytes = Vec::with_capacity(4 * layer);
    for (colors, depths) in
        (retina.colors().chunks(layer.max(1))).zip(retina.depths().chunks(layer.max(1)))
    {
        bytes.clear();
        for (&color, &depth) in colors.iter().zip(depths) {
            bytes.extend(rgba8_voxel(color, depth));
        }
        out.write_all(&bytes)?;
    }
    out.flush()
}

fn header(
    out: &mut impl Write,
    content: &str,
    kind: &str,
    sizes: &[u32],
    kinds: &str,
) -> io::Result<()> {
    let n = sizes[sizes.len() - 1];
    let voxel = 2.0 / f64::from(n);
    // A colour volume's first axis holds components: no spacing, in NRRD's "nan".
    let spacings: Vec<String> = (0..sizes.len())
        .map(|axis| match axis {
            0 if sizes.len() == 4 => "nan".to_string(),
            _ => voxel.to_string(),
        })
        .collect();
    let sizes: Vec<String> = sizes.iter().map(u32::to_string).collect();
    write!(
        out,
        "NRRD0004\n\
         content: imp4 volume view, {content}\n\
         type: {kind}\n\
         dimension: {}\n\
         sizes: {}\n\
         spacings: {}\n\
         kinds: {kinds}\n\
         endian: little\n\
         encoding: raw\n\
         \n",
        sizes.len(),
        sizes.join(" "),
        spacings.join(" "),
    )
}

/// An NRRD file as [`read`] finds it: its header fields, in order, and
/// its raw body.
#[derive(Clone, Debug, PartialEq)]
pub struct Nrrd {
    pub fields: Vec<(String, String)>,
    pub data: Vec<u8>,
}

impl Nrrd {
    /// The value of header field `name`.
    pub fn field(&self, name: &str) -> Option<&str> {
        (self.fields.iter())
            .find(|(key, _)| key == name)
            .map(|(_, value)| value.as_str())
    }

    /// The body as little-endian f32s (a depth volume's).
    pub fn floats(&self) -> Vec<f32> {
        (self.data.chunks_exact(4))
            .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            .collect()
    }
}

/// Reads an NRRD file with a raw body: the magic line, `key: value`
/// fields and `#` comments up to the blank line, then the body. `None`
/// for anything else.
pub fn read(bytes: &[u8]) -> Option<Nrrd> {
    let end = bytes.windows(2).position(|w| w == b"\n\n")?;
    let header = std::str::from_utf8(&bytes[..end]).ok()?;
    let mut lines = header.lines();
    if !lines.next()?.starts_with("NRRD000") {
        return None;
    }
    let fields = lines
        .filter(|line| !line.starts_with('#'))
        .map(|line| {
            let (key, value) = line.split_once(": ")?;
            Some((key.to_string(), value.to_string()))
        })
        .collect::<Option<Vec<_>>>()?;
    Some(Nrrd {
        fields,
        data: bytes[end + 2..].to_vec(),
    })
}

#[cfg(test)]
mod tests {
    use glam::Vec3;

    use super::*;
    use crate::render::Picture;

    fn retina() -> Retina {
        let side = 3;
        let mut voxels = Picture::new(side, side * side, glam::DVec3::ZERO);
        for (index, (color, depth)) in voxels.color.iter_mut().zip(&mut voxels.depth).enumerate() {
            if index % 4 != 0 {
                *depth = index as f32 * 0.5;
                *color = Vec3::new(1.0, 0.5, 0.0);
            }
        }
        Retina::new(side, voxels)
    }

    #[test]
    fn depths_read_back_in_voxel_order() {
        let retina = retina();
        let mut bytes = Vec::new();
        write_depths(&mut bytes, &retina).unwrap();
        let nrrd = read(&bytes).unwrap();
        assert_eq!(nrrd.field("type"), Some("float"));
        assert_eq!(nrrd.field("dimension"), Some("3"));
        assert_eq!(nrrd.field("sizes"), Some("3 3 3"));
        assert_eq!(nrrd.field("encoding"), Some("raw"));
        assert_eq!(nrrd.field("endian"), Some("little"));
        let depths = nrrd.floats();
        assert_eq!(depths.len(), 27);
        assert_eq!(depths[retina.index(1, 2, 0)], 3.5);
        assert_eq!(depths[0], f32::INFINITY);
        assert_eq!(&depths, retina.depths());
    }

    #[test]
    fn colours_are_rgba_with_clear_misses() {
        let retina = retina();
        let mut bytes = Vec::new();
        write_colors(&mut bytes, &retina).unwrap();
        let nrrd = read(&bytes).unwrap();
        assert_eq!(nrrd.field("sizes"), Some("4 3 3 3"));
        assert_eq!(nrrd.field("kinds"), Some("RGBA-color domain domain domain"));
        assert_eq!(nrrd.data.len(), 4 * 27);
        assert_eq!(nrrd.data[3], 0);
        assert_eq!(&nrrd.data[4..8], &[255, 188, 0, 255]);
    }
}
