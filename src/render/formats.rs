//! Which format an output file is written in: its name's extension (any
//! case) says, and an extension it does not know is refused, naming
//! the ones it knows.
//!
//! In: an output flag and its path. Out: a format, whose `write` encodes a
//! [`Picture`], or the usage error's message. A name without an extension
//! that is written into, not replaced (`-`, a FIFO, `/dev/null`: see
//! [`super::output`]), takes the flag's first format.
//!
//! | Output | Extensions |
//! |---|---|
//! | a picture (`-o`, a frame sequence) | `.png`: 8-bit sRGB; `.exr`: linear RGB and the depth as `Z` ([`super::openexr`]); `-`: the PNG on standard output |
//! | a depth map (`--depth`) | `.pfm`; `.exr`: `Z` alone; `-`: the PFM on standard output |
//! | a retina volume (`--volume`, `--volume-rgba`) | `.nrrd` ([`super::nrrd`]); `-`: on standard output |

use std::io::{self, Seek, Write};
use std::path::Path;

use super::image::{write_pfm, write_png_tagged};
use super::openexr;
use super::output::is_stream;
use super::rules::Picture;

/// How a picture is written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ImageFormat {
    Png,
    Exr,
}

/// How a depth map is written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DepthFormat {
    Pfm,
    Exr,
}

impl ImageFormat {
    /// What a picture may be written as, for messages.
    pub const KNOWN: &'static str = ".png (8-bit sRGB) or .exr (linear RGB, with the depth as Z); \
         - (standard output), a pipe or a device without an extension takes a PNG";

    /// The format of `flag PATH`: by its extension, PNG for a stream.
    pub fn of(flag: &str, path: &Path) -> Result<ImageFormat, String> {
        match extension(path).as_deref() {
            None if is_stream(path) => Ok(ImageFormat::Png),
            Some("png") => Ok(ImageFormat::Png),
            Some("exr") => Ok(ImageFormat::Exr),
            _ => Err(unknown(flag, path, "a picture", Self::KNOWN)),
        }
    }

    /// Encodes `picture` into `out`, a file at its start; a PNG carries
    /// `text` as tEXt chunks (a farm part's place), an EXR none.
    pub fn write(
        self,
        out: impl Write + Seek,
        picture: &Picture,
        text: &[(&str, String)],
    ) -> io::Result<()> {
        match self {
            ImageFormat::Png => write_png_tagged(out, picture, text),
            ImageFormat::Exr => openexr::write_color(out, picture),
        }
    }
}

impl DepthFormat {
    /// What a depth map may be written as, for messages.
    pub const KNOWN: &'static str = ".pfm or .exr (a Z channel); - (standard output), a pipe \
         or a device without an extension takes a PFM";

    /// The format of `flag PATH`: by its extension, PFM for a stream.
    pub fn of(flag: &str, path: &Path) -> Result<DepthFormat, String> {
        match extension(path).as_deref() {
            None if is_stream(path) => Ok(DepthFormat::Pfm),
            Some("pfm") => Ok(DepthFormat::Pfm),
            Some("exr") => Ok(DepthFormat::Exr),
            _ => Err(unknown(flag, path, "a depth map", Self::KNOWN)),
        }
    }

    /// Encodes `picture`'s depths into `out`, a file at its start.
    pub fn write(self, out: impl Write + Seek, picture: &Picture) -> io::Result<()> {
        match self {
            DepthFormat::Pfm => write_pfm(out, picture),
            DepthFormat::Exr => openexr::write_depth(out, picture),
        }
    }
}

/// Checks that `flag PATH` names an NRRD volume (or `-`).
pub fn check_volume(flag: &str, path: &Path) -> Result<(), String> {
    match extension(path).as_deref() {
        None if is_stream(path) => Ok(()),
        Some("nrrd") => Ok(()),
        _ => Err(unknown(
            flag,
            path,
            "a retina volume",
            ".nrrd; - (standard output), a pipe or a device without an extension takes one",
        )),
    }
}

fn extension(path: &Path) -> Option<String> {
    path.extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
}

fn unknown(flag: &str, path: &Path, what: &str, known: &str) -> String {
    let why = match path.extension() {
        Some(extension) => format!("unknown extension .{}", extension.to_string_lossy()),
        None => "the name has no extension".to_string(),
    };
    format!(
        "{flag} {}: {why}; {what} is written as {known}",
        path.display()
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_extension_picks_the_format_in_any_case() {
        let of = |name: &str| ImageFormat::of("-o", Path::new(name));
        assert_eq!(of("a/out.png"), Ok(ImageFormat::Png));
        assert_eq!(of("OUT.PNG"), Ok(ImageFormat::Png));
        assert_eq!(of("out.exr"), Ok(ImageFormat::Exr));
        assert_eq!(of("-"), Ok(ImageFormat::Png));
        let depth = |name: &str| DepthFormat::of("--depth", Path::new(name));
        assert_eq!(depth("d.pfm"), Ok(DepthFormat::Pfm));
        assert_eq!(depth("d.Exr"), Ok(DepthFormat::Exr));
        assert_eq!(depth("-"), Ok(DepthFormat::Pfm));
        assert!(check_volume("--volume", Path::new("v.NRRD")).is_ok());
        #[cfg(unix)]
        {
            assert_eq!(of("/dev/null"), Ok(ImageFormat::Png));
            assert_eq!(depth("/dev/null"), Ok(DepthFormat::Pfm));
            assert!(of("/dev/null.jpg").is_err());
        }
    }

    #[test]
    fn an_unknown_extension_is_refused_naming_the_known_ones() {
        assert_eq!(
            ImageFormat::of("-o", Path::new("out.jpg")),
            Err(
                "-o out.jpg: unknown extension .jpg; a picture is written as .png \
                 (8-bit sRGB) or .exr (linear RGB, with the depth as Z); - (standard \
                 output), a pipe or a device without an extension takes a PNG"
                    .to_string()
            )
        );
        assert_eq!(
            ImageFormat::of("-o", Path::new("out")),
            Err(format!(
                "-o out: the name has no extension; a picture is written as {}",
                ImageFormat::KNOWN
            ))
        );
        for name in ["out.gif", "out.mp4", "out.pfm"] {
            assert!(ImageFormat::of("-o", Path::new(name)).is_err(), "{name}");
        }
        assert_eq!(
            DepthFormat::of("--depth", Path::new("d.png")),
            Err(format!(
                "--depth d.png: unknown extension .png; a depth map is written as {}",
                DepthFormat::KNOWN
            ))
        );
        assert!(check_volume("--volume-rgba", Path::new("v.raw")).is_err());
    }
}
