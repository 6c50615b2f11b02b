//! Writing pictures as OpenEXR, the format compositing tools (Nuke,
//! Blender, Natron, OpenImageIO) read a render's colour and depth from.
//!
//! In: a [`Picture`]. Out: a single-part scanline EXR, ZIP-compressed in
//! blocks of 16 rows (lossless), rows in increasing order, row 0 at the top
//! (EXR's y runs down), with 32-bit float channels:
//! - a colour picture ([`write_color`]): `R`, `G`, `B`, the linear colours
//!   as rendered, not clamped and not sRGB-encoded (the PNG's are), and
//!   `Z`, the depth;
//! - a depth map ([`write_depth`]): `Z` alone.
//!
//! `Z` is the depth along the unit ray direction, as in the PFM: `+inf`
//! for a miss. f32, not half: a half's 11 bits of mantissa would round a
//! depth of 100 to steps of 0.06, and the colours keep what the renderer
//! computed. No alpha: a miss shows the background colour, not nothing.
//! The encoder asks each pixel of the picture as it fills a block of rows,
//! so writing holds the blocks its threads are compressing, never a copy
//! of the image; with rows in increasing order the blocks are written in
//! order, so the bytes are the same on every run.

use std::io::{self, Seek, Write};

use exr::prelude::{
    Encoding, Image, ReadChannels, ReadLayers, SpecificChannels, Vec2, WritableImage,
};

use super::rules::Picture;

/// Writes `picture`'s colours and depths as an EXR into `out`, which
/// must seek (to the offset table, once the blocks are written) and
/// start at 0.
pub fn write_color(out: impl Write + Seek, picture: &Picture) -> io::Result<()> {
    let pixel = |position: Vec2<usize>| {
        let k = index(picture, position);
        let color = picture.color[k];
        (color.x, color.y, color.z, picture.depth[k])
    };
    let channels = SpecificChannels::build()
        .with_channel("R")
        .with_channel("G")
        .with_channel("B")
        .with_channel("Z")
        .with_pixel_fn(pixel);
    let image = Image::from_encoded_channels(size(picture), Encoding::SMALL_LOSSLESS, channels);
    image.write().to_buffered(out).map_err(io_error)
}

/// Writes `picture`'s depths as an EXR with one `Z` channel into `out`
/// (which seeks, as for [`write_color`]).
pub fn write_depth(out: impl Write + Seek, picture: &Picture) -> io::Result<()> {
    let pixel = |position: Vec2<usize>| (picture.depth[index(picture, position)],);
    let channels = SpecificChannels::build()
        .with_channel("Z")
        .with_pixel_fn(pixel);
    let image = Image::from_encoded_channels(size(picture), Encoding::SMALL_LOSSLESS, channels);
    image.write().to_buffered(out).map_err(io_error)
}

fn index(picture: &Picture, position: Vec2<usize>) -> usize {
    position.y() * picture.width as usize + position.x()
}

/// The picture's size, as EXR's encoder takes it.
fn size(picture: &Picture) -> (usize, usize) {
    (picture.width as usize, picture.height as usize)
}

fn io_error(error: exr::error::Error) -> io::Error {
    match error {
        exr::error::Error::Io(error) => error,
        other => io::Error::other(other.to_string()),
    }
}

/// An EXR read back ([`read_channels`]); for tests.
#[derive(Debug)]
pub struct ExrChannels {
    pub width: usize,
    pub height: usize,
    /// Each channel's name and values, a row-major f32 plane with row 0 at
    /// the top, in the file's (alphabetical) order.
    pub channels: Vec<(String, Vec<f32>)>,
}

/// An EXR's size and channels; for tests.
pub fn read_channels(bytes: &[u8]) -> Option<ExrChannels> {
    let image = exr::prelude::read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .first_valid_layer()
        .all_attributes()
        .from_buffered(io::Cursor::new(bytes))
        .ok()?;
    let layer = image.layer_data;
    let channels = layer
        .channel_data
        .list
        .iter()
        .map(|channel| {
            let values = channel.sample_data.values_as_f32().collect();
            (channel.name.to_string(), values)
        })
        .collect();
    Some(ExrChannels {
        width: layer.size.width(),
        height: layer.size.height(),
        channels,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    fn picture() -> Picture {
        Picture {
            width: 3,
            height: 2,
            color: (0..6).map(|k| Vec3::new(k as f32, 0.25, 2.5)).collect(),
            depth: vec![1.0, 2.0, f32::INFINITY, 4.0, 5.5, 6.0],
        }
    }

    #[test]
    fn a_colour_exr_holds_linear_rgb_and_the_depth_as_z() {
        let mut bytes = io::Cursor::new(Vec::new());
        write_color(&mut bytes, &picture()).unwrap();
        let exr = read_channels(bytes.get_ref()).unwrap();
        assert_eq!((exr.width, exr.height), (3, 2));
        let channels = exr.channels;
        let names: Vec<&str> = channels.iter().map(|(name, _)| name.as_str()).collect();
        assert_eq!(names, ["B", "G", "R", "Z"], "EXR sorts its channels");
        assert_eq!(
            channels[2].1,
            [0.0, 1.0, 2.0, 3.0, 4.0, 5.0],
            "R, unclamped"
        );
        assert_eq!(channels[1].1, [0.25; 6]);
        assert_eq!(channels[0].1, [2.5; 6]);
        assert_eq!(channels[3].1, picture().depth);
    }

    #[test]
    fn a_depth_exr_holds_z_alone_and_is_the_same_every_time() {
        let encode = || {
            let mut bytes = io::Cursor::new(Vec::new());
            write_depth(&mut bytes, &picture()).unwrap();
            bytes.into_inner()
        };
        let bytes = encode();
        assert_eq!(bytes, encode());
        let channels = read_channels(&bytes).unwrap().channels;
        assert_eq!(channels.len(), 1);
        assert_eq!(channels[0].0, "Z");
        assert_eq!(channels[0].1, picture().depth);
    }
}
