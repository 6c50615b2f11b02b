//! One picture in parts: the tag a part's PNG carries (`imp4c --region`),
//! the check that parts tile the picture, and the streamed join of the
//! parts into one PNG (`imp4 join`).
//!
//! In: the parts' PNG files, each tagged with its [`Region`] and the whole
//! picture's size ([`REGION_KEYWORD`]). Out: the whole picture's PNG,
//! encoded by [`write_png_rows`] like every PNG imp4 writes, so that the
//! joined file is byte for byte the one a single render writes.
//!
//! What holds:
//! - The parts tile the picture exactly, or the join stops before it
//!   writes anything, saying which parts overlap, or which rows and
//!   columns no part covers ([`check_tiling`]).
//! - The join holds one row of the picture and, of each part that row
//!   crosses, a decoder and one row: never a whole picture or part. At
//!   most [`MAX_PARTS_ACROSS`] parts may cross one row (each is an open
//!   file while it does).

use std::fs::File;
use std::io::{self, BufReader, Write};
use std::path::{Path, PathBuf};

use super::camera::Region;
use super::image::write_png_rows;

/// The tEXt keyword of a part's region: `X,Y,W,H in FWxFH`.
pub const REGION_KEYWORD: &str = "imp4 region";

/// The most parts one row of the joined picture may cross: each is an open
/// file and a decoder while the join writes their rows.
pub const MAX_PARTS_ACROSS: usize = 256;

/// The text of a part's tag: `region` of a `width` x `height` picture.
pub fn region_tag(region: Region, width: u32, height: u32) -> String {
    let Region {
        x,
        y,
        width: w,
        height: h,
    } = region;
    format!("{x},{y},{w},{h} in {width}x{height}")
}

/// The region and the picture's size that a tag's text says, if it is one.
fn parse_tag(text: &str) -> Option<(Region, u32, u32)> {
    let (region, size) = text.split_once(" in ")?;
    let numbers: Vec<u32> = region
        .split(',')
        .map(|n| n.parse().ok())
        .collect::<Option<_>>()?;
    let [x, y, w, h] = numbers[..] else {
        return None;
    };
    let (width, height) = size.split_once('x')?;
    let region = Region {
        x,
        y,
        width: w,
        height: h,
    };
    Some((region, width.parse().ok()?, height.parse().ok()?))
}

/// A part's decoder, a row at a time.
type PartReader = png::Reader<BufReader<File>>;

/// One part: its file and where it goes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Part {
    pub path: PathBuf,
    pub region: Region,
}

/// Parts that tile a `width` x `height` picture, checked.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Layout {
    pub width: u32,
    pub height: u32,
    pub parts: Vec<Part>,
}

impl Layout {
    /// Reads each part's header and tag, and checks that the parts agree
    /// on the picture and tile it ([`check_tiling`]). The error says
    /// which file, or which parts and pixels.
    pub fn read(paths: &[PathBuf]) -> Result<Layout, String> {
        let mut size = None;
        let mut parts = Vec::with_capacity(paths.len());
        for (k, path) in paths.iter().enumerate() {
            if paths[..k].contains(path) {
                return Err(format!("{} is given twice", path.display()));
            }
            let (reader, (region, width, height)) = open_part(path)?;
            drop(reader);
            match size {
                None => size = Some((path, width, height)),
                Some((first, w, h)) if (w, h) != (width, height) => {
                    return Err(format!(
                        "{} is part of a {width}x{height} picture, but {} of a {w}x{h} one",
                        path.display(),
                        first.display()
                    ))
                }
                Some(_) => {}
            }
            parts.push(Part {
                path: path.clone(),
                region,
            });
        }
        let Some((_, width, height)) = size else {
            return Err("no parts to join".to_string());
        };
        check_tiling(width, height, &parts)?;
        Ok(Layout {
            width,
            height,
            parts,
        })
    }

    /// Writes the joined picture's PNG into `out`, a row at a time, each
    /// part decoded a row at a time as the rows reach it.
    pub fn join(&self, out: impl Write) -> io::Result<()> {
        let mut order: Vec<&Part> = self.parts.iter().collect();
        order.sort_by_key(|part| (part.region.y, part.region.x));
        let mut waiting = order.into_iter().peekable();
        let mut open: Vec<(&Part, PartReader)> = Vec::new();
        let mut row = vec![0u8; 3 * self.width as usize];
        write_png_rows(out, self.width, self.height, &[], |stream| {
            for y in 0..self.height {
                while let Some(part) = waiting.next_if(|part| part.region.y == y) {
                    let (reader, _) = open_part(&part.path).map_err(io::Error::other)?;
                    open.push((part, reader));
                }
                for (part, reader) in &mut open {
                    let failed =
                        |what: String| io::Error::other(format!("{}: {what}", part.path.display()));
                    let data = reader
                        .next_row()
                        .map_err(|e| failed(e.to_string()))?
                        .ok_or_else(|| failed("it ends before its last row".to_string()))?
                        .data();
                    let start = 3 * part.region.x as usize;
                    row.get_mut(start..start + data.len())
                        .ok_or_else(|| failed("a row longer than its region".to_string()))?
                        .copy_from_slice(data);
                }
                stream.write_all(&row)?;
                // A part whose last row this was is read to its end, so
                // that a truncated or corrupt file is an error.
                let mut k = 0;
                while k < open.len() {
                    if open[k].0.region.bottom() > u64::from(y) + 1 {
                        k += 1;
                        continue;
                    }
                    let (part, mut reader) = open.swap_remove(k);
                    reader
                        .finish()
                        .map_err(|e| io::Error::other(format!("{}: {e}", part.path.display())))?;
                }
            }
            Ok(())
        })
    }
}

/// Opens a part's PNG: its reader past the header, and the region and
/// picture size of its tag, which must match its own size and format.
fn open_part(path: &Path) -> Result<(PartReader, (Region, u32, u32)), String> {
    let bad = |why: &dyn std::fmt::Display| format!("{}: {why}", path.display());
    let file = File::open(path).map_err(|e| bad(&format!("cannot read it: {e}")))?;
    let reader = png::Decoder::new(BufReader::new(file))
        .read_info()
        .map_err(|e| bad(&format!("not a PNG imp4 can read: {e}")))?;
    let info = reader.info();
    let tag = info
        .uncompressed_latin1_text
        .iter()
        .find(|chunk| chunk.keyword == REGION_KEYWORD)
        .ok_or_else(|| bad(&"not a part: it has no region (render parts with imp4c --region)"))?;
    let (region, width, height) = parse_tag(&tag.text)
        .ok_or_else(|| bad(&format!("its region `{}` is not X,Y,W,H in WxH", tag.text)))?;
    if info.color_type != png::ColorType::Rgb
        || info.bit_depth != png::BitDepth::Eight
        || info.interlaced
    {
        return Err(bad(
            &"not a part: not an 8-bit RGB PNG as imp4c writes them",
        ));
    }
    if (info.width, info.height) != (region.width, region.height) {
        return Err(bad(&format!(
            "it is {}x{}, but its region {} is {}x{}",
            info.width, info.height, tag.text, region.width, region.height
        )));
    }
    if region.width == 0 || region.height == 0 || !region.fits(width, height) {
        return Err(bad(&format!(
            "its region {} is not inside the picture",
            tag.text
        )));
    }
    Ok((reader, (region, width, height)))
}

/// Checks that `parts` cover every pixel of a `width` x `height` picture
/// once, sweeping the bands of rows between the parts' top and bottom
/// edges; the error names two parts that overlap and where, or the first
/// pixels no part covers. At most [`MAX_PARTS_ACROSS`] parts may cross
/// one row.
pub fn check_tiling(width: u32, height: u32, parts: &[Part]) -> Result<(), String> {
    let mut edges: Vec<u64> = parts
        .iter()
        .flat_map(|part| [u64::from(part.region.y), part.region.bottom()])
        .chain([0, u64::from(height)])
        .collect();
    edges.sort_unstable();
    edges.dedup();
    let mut order: Vec<&Part> = parts.iter().collect();
    order.sort_by_key(|part| part.region.y);
    let mut waiting = order.into_iter().peekable();
    let mut across: Vec<&Part> = Vec::new();
    for band in edges.windows(2) {
        let (top, bottom) = (band[0], band[1]);
        across.retain(|part| part.region.bottom() > top);
        while let Some(part) = waiting.next_if(|part| u64::from(part.region.y) == top) {
            across.push(part);
        }
        if across.len() > MAX_PARTS_ACROSS {
            return Err(format!(
                "{} parts cross row {top}; a join takes at most {MAX_PARTS_ACROSS} side by side",
                across.len()
            ));
        }
        across.sort_by_key(|part| part.region.x);
        let rows = format!("rows {top} to {}", bottom - 1);
        let mut covered = 0u64;
        let mut previous: Option<&Part> = None;
        for part in &across {
            let x = u64::from(part.region.x);
            if x < covered {
                let other = previous.expect("a part covers the columns before x");
                return Err(overlap(other, part));
            }
            if x > covered {
                return Err(format!(
                    "no part covers columns {covered} to {} of {rows}",
                    x - 1
                ));
            }
            covered = part.region.right();
            previous = Some(part);
        }
        if covered < u64::from(width) {
            return Err(format!(
                "no part covers columns {covered} to {} of {rows}",
                width - 1
            ));
        }
    }
    Ok(())
}

/// The report of two parts that share pixels: which, and the rectangle.
fn overlap(a: &Part, b: &Part) -> String {
    let (p, q) = (a.region, b.region);
    let (left, right) = (p.x.max(q.x), p.right().min(q.right()));
    let (top, bottom) = (p.y.max(q.y), p.bottom().min(q.bottom()));
    format!(
        "{} and {} overlap: columns {left} to {} of rows {top} to {} are in both",
        a.path.display(),
        b.path.display(),
        right - 1,
        bottom - 1
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn part(name: &str, x: u32, y: u32, width: u32, height: u32) -> Part {
        Part {
            path: PathBuf::from(name),
            region: Region {
                x,
                y,
                width,
                height,
            },
        }
    }

    #[test]
    fn tags_round_trip_and_reject_what_is_not_one() {
        let region = part("a", 3, 4, 5, 6).region;
        let tag = region_tag(region, 20, 10);
        assert_eq!(tag, "3,4,5,6 in 20x10");
        assert_eq!(parse_tag(&tag), Some((region, 20, 10)));
        for text in [
            "3,4,5 in 20x10",
            "3,4,5,6,7 in 20x10",
            "3,4,5,6",
            "a,4,5,6 in 2x1",
        ] {
            assert_eq!(parse_tag(text), None, "{text}");
        }
    }

    #[test]
    fn a_grid_of_uneven_parts_tiles_the_picture() {
        let parts = [
            part("a", 0, 0, 4, 3),
            part("b", 4, 0, 6, 3),
            part("c", 0, 3, 7, 2),
            part("d", 7, 3, 3, 2),
        ];
        assert_eq!(check_tiling(10, 5, &parts), Ok(()));
    }

    #[test]
    fn overlaps_and_gaps_are_reported_with_where() {
        let gapped = [
            part("a", 0, 0, 5, 3),
            part("b", 4, 1, 6, 4),
            part("c", 0, 3, 4, 2),
        ];
        assert_eq!(
            check_tiling(10, 5, &gapped),
            Err("no part covers columns 5 to 9 of rows 0 to 0".to_string())
        );
        let overlapping = [part("a", 0, 0, 6, 5), part("b", 4, 0, 6, 5)];
        assert_eq!(
            check_tiling(10, 5, &overlapping),
            Err("a and b overlap: columns 4 to 5 of rows 0 to 4 are in both".to_string())
        );
        let short = [part("a", 0, 0, 10, 4)];
        assert_eq!(
            check_tiling(10, 5, &short),
            Err("no part covers columns 0 to 9 of rows 4 to 4".to_string())
        );
        let twice = [part("a", 0, 0, 10, 5), part("a", 0, 0, 10, 5)];
        assert!(check_tiling(10, 5, &twice).unwrap_err().contains("overlap"));
    }

    #[test]
    fn too_many_parts_side_by_side_are_refused() {
        let columns = MAX_PARTS_ACROSS as u32 + 1;
        let parts: Vec<Part> = (0..columns).map(|x| part("p", x, 0, 1, 1)).collect();
        let error = check_tiling(columns, 1, &parts).unwrap_err();
        assert!(error.contains("at most 256 side by side"), "{error}");
    }
}
