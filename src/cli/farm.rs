//! What a render farm's task asks of imp4c (docs/farm.md): `--region
//! X,Y,W,H`, one rectangle of a still, and the task's log on stderr.
//!
//! In: the render flags and the picture's size. Out: the region, checked
//! before any work (exit code 2: outside the picture, empty, a number that
//! overflows, or a flag it cannot go with); the tag the part's PNG
//! carries, which `imp4 join` places it by; the log lines.
//!
//! What holds: a region is byte for byte that part of the whole picture
//! (the same rays, [`crate::render::View::cropped`]), on either backend.
//! A task's log has one line a frame or region, and a last line that a
//! script can parse, `done: N frames, M skipped, T s` (`region` and
//! `regions` for a still's parts); standard output stays empty.

use std::path::{Path, PathBuf};
use std::time::Duration;

use super::flags::RenderArgs;
use crate::ir::{Camera, RenderSettings};
use crate::render::parts::{region_tag, REGION_KEYWORD};
use crate::render::{Region, View};

/// A still's part (`--region`): where it is in the picture, and its log.
pub(super) struct Part {
    region: Region,
    width: u32,
    height: u32,
    log: TaskLog,
}

impl Part {
    /// The part `--region X,Y,W,H` asks for, if given: a non-empty
    /// rectangle inside the picture `settings` size, of a still's slice
    /// view (`volume` is false).
    pub(super) fn from_flags(
        args: &RenderArgs,
        settings: &RenderSettings,
        volume: bool,
    ) -> Result<Option<Part>, String> {
        let Some(text) = &args.region else {
            return Ok(None);
        };
        let (width, height) = (settings.width, settings.height);
        let region = region_flag(text, width, height)?;
        let flag = format!("--region {text}");
        let animation = &args.animation;
        let frames = !animation.animate.is_empty()
            || animation.frames.is_some()
            || animation.frame_range.is_some()
            || animation.cyclic
            || animation.fps.is_some();
        if frames {
            return Err(format!(
                "{flag} renders part of one still, not of an animation's frames"
            ));
        }
        if volume {
            return Err(format!(
                "{flag} splits a slice view: a volume view's picture is composited from one \
                 retina, which every part would cast whole; render it on one machine"
            ));
        }
        if args.volume.is_some() || args.volume_rgba.is_some() {
            return Err(format!(
                "{flag}: --volume and --volume-rgba write the whole retina; render them once, \
                 without --region"
            ));
        }
        Ok(Some(Part {
            region,
            width,
            height,
            log: TaskLog::new("region", true),
        }))
    }

    /// Whether `--skip-existing` leaves the part as it is, its files
    /// (`output`, and `--depth`'s) all there; if so, logged.
    pub(super) fn skipped(&mut self, args: &RenderArgs, output: &Path) -> bool {
        let files: Vec<PathBuf> = std::iter::once(output)
            .chain(args.depth.as_deref())
            .map(Path::to_path_buf)
            .collect();
        let skip = args.animation.skip_existing && files.iter().all(|file| file.exists());
        if skip {
            self.log.skipped(&self.tag(), &files);
            self.log.done(Duration::ZERO);
        }
        skip
    }

    /// The rays of the part: the whole picture's, cast in the region.
    pub(super) fn view(&self, camera: &Camera) -> View {
        View::new(camera, self.width, self.height)
            .cropped(self.region)
            .expect("from_flags checked that the region is inside the picture")
    }

    /// The tEXt chunk of the part's PNG: where it is in the picture.
    pub(super) fn text(&self) -> Vec<(&'static str, String)> {
        vec![(REGION_KEYWORD, self.tag())]
    }

    /// Logs the part rendered in `render`, and the task done in `total`.
    pub(super) fn done(&mut self, render: Duration, total: Duration) {
        self.log.rendered(&self.tag(), render);
        self.log.done(total);
    }

    fn tag(&self) -> String {
        region_tag(self.region, self.width, self.height)
    }
}

/// `X,Y,W,H` as a non-empty region of a `width` x `height` picture.
fn region_flag(text: &str, width: u32, height: u32) -> Result<Region, String> {
    let flag = format!("--region {text}");
    let usage = || {
        format!(
            "{flag}: expected X,Y,W,H, the column and row of the region's top-left pixel \
             and its width and height, such as 0,0,512,512"
        )
    };
    let numbers: Vec<u32> = text
        .split(',')
        .map(|n| n.trim().parse().ok())
        .collect::<Option<_>>()
        .ok_or_else(usage)?;
    let [x, y, w, h] = numbers[..] else {
        return Err(usage());
    };
    let region = Region {
        x,
        y,
        width: w,
        height: h,
    };
    if w == 0 || h == 0 {
        return Err(format!("{flag}: the width and height must be at least 1"));
    }
    if !region.fits(width, height) {
        return Err(format!(
            "{flag}: the region ends at column {} and row {}, outside the {width}x{height} \
             picture (columns 0 to {}, rows 0 to {})",
            region.right() - 1,
            region.bottom() - 1,
            width - 1,
            height - 1
        ));
    }
    Ok(region)
}

/// The log of a farm's task: one line a frame or region on stderr, then
/// [`TaskLog::done`].
pub(super) struct TaskLog {
    /// `frame` or `region`.
    unit: &'static str,
    rendered: u64,
    skipped: u64,
    /// Whether a rendered frame has its line here (`-v` prints its own).
    lines: bool,
}

impl TaskLog {
    pub(super) fn new(unit: &'static str, lines: bool) -> TaskLog {
        TaskLog {
            unit,
            rendered: 0,
            skipped: 0,
            lines,
        }
    }

    /// `frame 12: 0.412 s`: `what` rendered in `time`.
    pub(super) fn rendered(&mut self, what: &str, time: Duration) {
        self.rendered += 1;
        if self.lines {
            eprintln!("{} {what}: {:.3} s", self.unit, time.as_secs_f64());
        }
    }

    /// `frame 12: skipped, its files exist`.
    pub(super) fn skipped(&mut self, what: &str, files: &[PathBuf]) {
        self.skipped += 1;
        let files = if files.len() == 1 {
            "file exists"
        } else {
            "files exist"
        };
        eprintln!("{} {what}: skipped, its {files}", self.unit);
    }

    /// The last line: `done: 6 frames, 0 skipped, 3.2 s`.
    pub(super) fn done(&self, time: Duration) {
        let plural = if self.rendered == 1 { "" } else { "s" };
        eprintln!(
            "done: {} {}{plural}, {} skipped, {:.1} s",
            self.rendered,
            self.unit,
            self.skipped,
            time.as_secs_f64()
        );
    }
}
