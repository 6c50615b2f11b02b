//! Where an animation's frames go: PNG files, one animated GIF, or a video
//! that ffmpeg encodes from frames piped to it.
//!
//! In: an [`Output`], the frame size and rate, then the frames in order.
//! Out: the files, each through the one writer ([`crate::render::output`]):
//! a frame's files (its picture and depth map) are committed together,
//! a GIF or video is written into its temporary file, which takes its name
//! only once the last frame is in. An interrupted run leaves no
//! half-written file under an output's name.

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::Path;
use std::process::{Child, ChildStdin, Command, Stdio};

use super::pattern::{Codec, Output, Pattern};
use crate::render::formats::ImageFormat;
use crate::render::image::srgb8;
use crate::render::output::{OutputError, Outputs, Staged};
use crate::render::Picture;

/// The largest frame rate a GIF can keep: its delays are whole hundredths
/// of a second, and browsers stretch delays under 2/100 s to 1/10 s.
pub const MAX_GIF_FPS: f64 = 50.0;

/// How a GIF's frames are quantized to 256 colours: NeuQuant's speed, 10
/// being its authors' balance of quality and time.
const GIF_QUANTIZER_SPEED: i32 = 10;

/// The delay of GIF frame `k` at `fps`, in hundredths of a second: the
/// rounded frame times' differences, so that the delays add up to the
/// frame rate over the whole GIF (30 fps gives 3, 4, 3, 3, 4, 3, ...).
pub fn gif_delay(k: u64, fps: f64) -> u16 {
    let at = |k: u64| (100.0 * k as f64 / fps).round();
    (at(k + 1) - at(k)) as u16
}

/// Whether ffmpeg can be started.
pub fn ffmpeg_available() -> bool {
    Command::new("ffmpeg")
        .arg("-version")
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|status| status.success())
}

/// An output being written.
pub enum Writer {
    Sequence(Pattern, ImageFormat),
    Gif {
        encoder: gif::Encoder<BufWriter<File>>,
        file: Staged,
        fps: f64,
        written: u64,
    },
    Video {
        ffmpeg: Child,
        frames: BufWriter<ChildStdin>,
        file: Staged,
    },
}

impl Writer {
    /// Starts writing `output` with frames of `width` x `height` at `fps`.
    pub fn start(output: &Output, width: u32, height: u32, fps: f64) -> io::Result<Writer> {
        Ok(match output {
            Output::Sequence(pattern, format) => Writer::Sequence(pattern.clone(), *format),
            Output::Gif(path) => {
                let file = Staged::new(path, ".gif")?;
                let side = |s: u32| u16::try_from(s).map_err(io::Error::other);
                let frames = BufWriter::new(file.file().try_clone()?);
                let mut encoder = gif::Encoder::new(frames, side(width)?, side(height)?, &[])
                    .map_err(io::Error::other)?;
                encoder
                    .set_repeat(gif::Repeat::Infinite)
                    .map_err(io::Error::other)?;
                Writer::Gif {
                    encoder,
                    file,
                    fps,
                    written: 0,
                }
            }
            Output::Video { path, codec } => {
                let extension = match codec {
                    Codec::H264 => ".mp4",
                    Codec::Vp9 => ".webm",
                };
                let file = Staged::new(path, extension)?;
                let mut ffmpeg = ffmpeg_command(file.temporary_path(), *codec, width, height, fps)
                    .spawn()
                    .map_err(|e| io::Error::other(format!("cannot start ffmpeg: {e}")))?;
                let stdin = ffmpeg.stdin.take().expect("stdin is piped");
                Writer::Video {
                    ffmpeg,
                    frames: BufWriter::with_capacity(1 << 20, stdin),
                    file,
                }
            }
        })
    }

    /// Writes frame `k` (the frames come in order): a sequence's file
    /// into `files`, to be committed with the frame's other files.
    pub fn frame(
        &mut self,
        k: u64,
        picture: &Picture,
        files: &mut Outputs,
    ) -> Result<(), FrameError> {
        let written = match self {
            Writer::Sequence(pattern, format) => {
                return files
                    .write(&pattern.path(k), |out| format.write(out, picture, &[]))
                    .map_err(FrameError::File)
            }
            Writer::Gif {
                encoder,
                fps,
                written,
                ..
            } => {
                let (width, height) = (picture.width as u16, picture.height as u16);
                let mut frame =
                    gif::Frame::from_rgb_speed(width, height, &srgb8(picture), GIF_QUANTIZER_SPEED);
                frame.delay = gif_delay(*written, *fps);
                *written += 1;
                encoder.write_frame(&frame).map_err(io::Error::other)
            }
            Writer::Video { frames, .. } => frames
                .write_all(&srgb8(picture))
                .map_err(|e| io::Error::other(format!("ffmpeg stopped taking frames: {e}"))),
        };
        written.map_err(FrameError::Stream)
    }

    /// Finishes the file and gives it its name.
    pub fn finish(self) -> io::Result<()> {
        match self {
            Writer::Sequence(..) => Ok(()),
            Writer::Gif { encoder, file, .. } => {
                encoder
                    .into_inner()
                    .map_err(io::Error::other)?
                    .into_inner()
                    .map_err(|e| e.into_error())?;
                file.commit()
            }
            Writer::Video {
                mut ffmpeg,
                frames,
                file,
            } => {
                // Closing ffmpeg's input ends the video.
                let flushed = frames.into_inner().map(drop).map_err(|e| e.into_error());
                let status = ffmpeg.wait()?;
                flushed?;
                if !status.success() {
                    return Err(io::Error::other(format!("ffmpeg failed ({status})")));
                }
                file.commit()
            }
        }
    }
}

/// Why a frame was not written.
#[derive(Debug)]
pub enum FrameError {
    /// A file of an image sequence, which the error names.
    File(OutputError),
    /// The GIF's encoder or ffmpeg's input.
    Stream(io::Error),
}

/// ffmpeg reading raw sRGB frames on stdin and writing `out`: yuv420p,
/// which every player decodes, padded to even sides, which yuv420p needs.
fn ffmpeg_command(out: &Path, codec: Codec, width: u32, height: u32, fps: f64) -> Command {
    let mut command = Command::new("ffmpeg");
    command
        .args(["-hide_banner", "-loglevel", "error", "-y"])
        .args(["-f", "rawvideo", "-pix_fmt", "rgb24"])
        .args(["-video_size", &format!("{width}x{height}")])
        .args(["-framerate", &fps.to_string(), "-i", "-"])
        .args(["-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2"])
        .args(["-pix_fmt", "yuv420p"]);
    match codec {
        Codec::H264 => command.args(["-c:v", "libx264", "-crf", "18", "-movflags", "+faststart"]),
        Codec::Vp9 => command.args(["-c:v", "libvpx-vp9", "-crf", "30", "-b:v", "0"]),
    };
    command.arg(out).stdin(Stdio::piped()).stdout(Stdio::null());
    command
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gif_delays_keep_the_frame_rate_and_stay_out_of_the_clamped_values() {
        let delays: Vec<u16> = (0..6).map(|k| gif_delay(k, 30.0)).collect();
        assert_eq!(delays, [3, 4, 3, 3, 4, 3]);
        let total: u64 = (0..300).map(|k| u64::from(gif_delay(k, 30.0))).sum();
        assert_eq!(total, 1000, "300 frames at 30 fps last 10 s");
        for fps in [50.0, 45.0, 24.0, 12.5, 1.0] {
            assert!((0..1000).all(|k| gif_delay(k, fps) >= 2), "{fps}");
        }
    }
}
