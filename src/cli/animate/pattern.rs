//! Output names of `imp4c --animate`: what `-o` and `--depth` ask for.
//!
//! In: the flag's text. Out: an [`Output`], or a message saying why the
//! text names no output imp4c can write. A printf-style `%d` or `%0Nd`
//! (`%%` is a percent sign) makes an image sequence numbered by the global
//! frame number, in the format its extension names, as a still's
//! ([`crate::render::formats`]); a name ending in `.gif`, `.mp4` or `.webm`
//! is one animated file.

use std::path::{Path, PathBuf};

use crate::render::formats::{DepthFormat, ImageFormat};

/// A file name with one frame-number placeholder: `out/tiger-%04d.png`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Pattern {
    before: String,
    /// The placeholder's zero-padded width (`%04d` is 4; `%d` is 0).
    width: usize,
    after: String,
}

/// The widest `%0Nd` accepted: more digits than any frame count has.
const MAX_WIDTH: usize = 12;

impl Pattern {
    /// The pattern in `text`, `None` when it has no placeholder, or why
    /// it is not a pattern (two placeholders, a `%` that starts none).
    pub fn parse(text: &str) -> Result<Option<Pattern>, String> {
        let mut literal = String::new();
        let mut found: Option<(String, usize)> = None;
        let mut chars = text.chars().peekable();
        while let Some(c) = chars.next() {
            if c != '%' {
                literal.push(c);
                continue;
            }
            if chars.peek() == Some(&'%') {
                chars.next();
                literal.push('%');
                continue;
            }
            let mut digits = String::new();
            while let Some(d) = chars.peek().filter(|d| d.is_ascii_digit()) {
                digits.push(*d);
                chars.next();
            }
            let width_ok = digits.is_empty()
                || (digits.starts_with('0') && digits.len() >= 2 && digits.len() <= 3);
            let width: usize = if digits.is_empty() {
                0
            } else {
                digits[1..].parse().unwrap_or(0)
            };
            if chars.next() != Some('d') || !width_ok || width > MAX_WIDTH {
                return Err(format!(
                    "`{text}`: a frame number is written %d or %0Nd (for example %04d); \
                     write %% for a percent sign"
                ));
            }
            if found.is_some() {
                return Err(format!("`{text}`: has more than one frame number"));
            }
            found = Some((std::mem::take(&mut literal), width));
        }
        Ok(found.map(|(before, width)| Pattern {
            before,
            width,
            after: literal,
        }))
    }

    /// The name of frame `k`.
    pub fn path(&self, k: u64) -> PathBuf {
        PathBuf::from(format!(
            "{}{k:0width$}{}",
            self.before,
            self.after,
            width = self.width
        ))
    }
}

/// What `-o` asks an animation to write.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Output {
    /// One picture file a frame.
    Sequence(Pattern, ImageFormat),
    /// One animated GIF.
    Gif(PathBuf),
    /// One video, made by ffmpeg.
    Video { path: PathBuf, codec: Codec },
}

/// The video formats ffmpeg is asked for.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Codec {
    /// H.264 in MP4.
    H264,
    /// VP9 in WebM.
    Vp9,
}

impl Output {
    /// The output `-o TEXT` names, or why it names none (a usage error).
    pub fn parse(text: &str) -> Result<Output, String> {
        if let Some(pattern) = Pattern::parse(text)? {
            let format = ImageFormat::of("-o", Path::new(text)).map_err(|_| {
                format!(
                    "-o {text}: an image sequence is written as PNG or EXR files: end the \
                     pattern in .png or .exr, for example out/frame-%04d.png"
                )
            })?;
            return Ok(Output::Sequence(pattern, format));
        }
        let path = PathBuf::from(text);
        if has_extension(&path, "gif") {
            Ok(Output::Gif(path))
        } else if has_extension(&path, "mp4") {
            Ok(Output::Video {
                path,
                codec: Codec::H264,
            })
        } else if has_extension(&path, "webm") {
            Ok(Output::Video {
                path,
                codec: Codec::Vp9,
            })
        } else {
            Err(format!(
                "-o {text}: an animation is written as an image sequence (a name with %d \
                 or %04d, ending in .png or .exr), a .gif, an .mp4 or a .webm"
            ))
        }
    }
}

/// The `--depth PATTERN` of an animation: a PFM or an EXR a frame.
pub fn depth_pattern(text: &str) -> Result<(Pattern, DepthFormat), String> {
    let format = DepthFormat::of("--depth", Path::new(text)).ok();
    match (Pattern::parse(text)?, format) {
        (Some(pattern), Some(format)) => Ok((pattern, format)),
        _ => Err(format!(
            "--depth {text}: an animation's depths are one PFM or EXR a frame: give a \
             pattern with %d or %04d ending in .pfm or .exr, for example out/depth-%04d.pfm"
        )),
    }
}

fn has_extension(path: &Path, extension: &str) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case(extension))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn placeholders_number_frames_with_their_padding() {
        let pattern = Pattern::parse("out/tiger-%04d.png").unwrap().unwrap();
        assert_eq!(pattern.path(7), PathBuf::from("out/tiger-0007.png"));
        assert_eq!(pattern.path(12345), PathBuf::from("out/tiger-12345.png"));
        let plain = Pattern::parse("f%d.png").unwrap().unwrap();
        assert_eq!(plain.path(0), PathBuf::from("f0.png"));
        let percent = Pattern::parse("100%%-%03d.png").unwrap().unwrap();
        assert_eq!(percent.path(5), PathBuf::from("100%-005.png"));
        assert_eq!(Pattern::parse("still.png").unwrap(), None);
        assert_eq!(Pattern::parse("100%%.png").unwrap(), None);
    }

    #[test]
    fn malformed_placeholders_are_refused() {
        for text in [
            "a-%s.png",
            "a-%4d.png",
            "a-%.png",
            "a-%d-%d.png",
            "a-%0d.png",
        ] {
            assert!(Pattern::parse(text).is_err(), "{text}");
        }
    }

    #[test]
    fn the_output_kind_follows_the_name() {
        assert!(matches!(
            Output::parse("a/%04d.png"),
            Ok(Output::Sequence(_, ImageFormat::Png))
        ));
        assert!(matches!(
            Output::parse("a/%04d.EXR"),
            Ok(Output::Sequence(_, ImageFormat::Exr))
        ));
        assert_eq!(
            Output::parse("turn.GIF"),
            Ok(Output::Gif(PathBuf::from("turn.GIF")))
        );
        assert!(matches!(
            Output::parse("turn.mp4"),
            Ok(Output::Video {
                codec: Codec::H264,
                ..
            })
        ));
        assert!(matches!(
            Output::parse("turn.webm"),
            Ok(Output::Video {
                codec: Codec::Vp9,
                ..
            })
        ));
        for text in [
            "turn.png",
            "turn",
            "turn-%04d.jpg",
            "turn-%d.gif",
            "-",
            "%d",
        ] {
            assert!(Output::parse(text).is_err(), "{text}");
        }
        assert_eq!(depth_pattern("d-%04d.pfm").unwrap().1, DepthFormat::Pfm);
        assert_eq!(depth_pattern("d-%04d.exr").unwrap().1, DepthFormat::Exr);
        for text in ["d.pfm", "d-%d.png", "-"] {
            assert!(depth_pattern(text).is_err(), "{text}");
        }
    }
}
