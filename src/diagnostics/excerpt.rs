//! Excerpts of long lines, so that a diagnostic stays a few lines long
//! whatever the source looks like.
//!
//! In: a diagnostic whose labels point into [`Sources`]. Out: when a line
//! that a label starts or ends on (the lines codespan draws) is longer
//! than [`MAX_SHOWN_LINE`] bytes, the same diagnostic over [`Excerpts`]:
//! one short line per label, cut out of the line the label starts on, with
//! `…` where text was left out. The excerpts report the real line and
//! column numbers, so the header still reads `file:line:column`.
//!
//! Why: programs write scenes (a polynomial of 100,000 terms on one line),
//! and a diagnostic that quoted such a line in full, once per error, would
//! print gigabytes.

use std::ops::Range;

use codespan_reporting::diagnostic::Diagnostic;
use codespan_reporting::files::{Error, Files};

use super::Sources;
use crate::span::FileId;

/// The most bytes of one source line a diagnostic quotes.
pub const MAX_SHOWN_LINE: usize = 160;
/// How much of a clipped line is shown before its label starts.
const LEAD: usize = 40;
const ELLIPSIS: &str = "…";

/// One quoted line: a window `real` of a source line, as `text`.
struct Segment {
    file: FileId,
    /// The source line's index.
    line: usize,
    /// The window's byte range in the source file.
    real: Range<usize>,
    /// Where the segment's text starts in its file's excerpt.
    at: usize,
    /// Where the window's text starts in the excerpt (after any `…`).
    shown_at: usize,
    /// The segment's length in the excerpt, its newline included.
    len: usize,
}

/// The excerpts of every file one diagnostic quotes.
pub struct Excerpts<'s> {
    sources: &'s Sources,
    /// Per file: its excerpt's text and segments (in text order).
    files: Vec<(FileId, String, Vec<Segment>)>,
}

/// Whether `diagnostic` quotes a line too long to show whole.
pub fn needs_excerpts(sources: &Sources, diagnostic: &Diagnostic<FileId>) -> bool {
    diagnostic.labels.iter().any(|label| {
        [label.range.start, label.range.end]
            .into_iter()
            .any(|offset| {
                sources
                    .files
                    .line_index(label.file_id, offset)
                    .and_then(|line| sources.files.line_range(label.file_id, line))
                    .is_ok_and(|range| range.len() > MAX_SHOWN_LINE)
            })
    })
}

/// `diagnostic` with its labels moved onto excerpts of their lines.
pub fn excerpt(
    sources: &Sources,
    mut diagnostic: Diagnostic<FileId>,
) -> (Excerpts<'_>, Diagnostic<FileId>) {
    let mut excerpts = Excerpts {
        sources,
        files: Vec::new(),
    };
    // Segments are laid out in source order, so that lines come out in order.
    let mut order: Vec<usize> = (0..diagnostic.labels.len()).collect();
    order.sort_by_key(|&i| {
        let label = &diagnostic.labels[i];
        (label.file_id, label.range.start)
    });
    for i in order {
        let label = &mut diagnostic.labels[i];
        label.range = excerpts.quote(label.file_id, label.range.clone());
    }
    (excerpts, diagnostic)
}

impl Excerpts<'_> {
    /// Quotes the first line of `range`, returning where `range` lies in the excerpt.
    fn quote(&mut self, file: FileId, range: Range<usize>) -> Range<usize> {
        let text = self.sources.text(file).unwrap_or_default();
        let line = self
            .sources
            .files
            .line_index(file, range.start)
            .unwrap_or(0);
        let line_range = self
            .sources
            .files
            .line_range(file, line)
            .unwrap_or(0..text.len());
        let line_end = content_end(text, line_range.clone());
        let start = range.start.clamp(line_range.start, line_end);
        let end = range.end.clamp(start, line_end);
        if self.files.iter().all(|(f, _, _)| *f != file) {
            self.files.push((file, String::new(), Vec::new()));
        }
        let (_, excerpt, segments) = self
            .files
            .iter_mut()
            .find(|(f, _, _)| *f == file)
            .expect("just added");
        // A label within the window of the last segment shares its line.
        if let Some(last) = segments.last() {
            if last.line == line && last.real.start <= start && end <= last.real.end {
                return last.shown_at + (start - last.real.start)
                    ..last.shown_at + (end - last.real.start);
            }
        }
        let window_start = floor_char(text, start.saturating_sub(LEAD).max(line_range.start));
        let window_end = floor_char(text, (window_start + MAX_SHOWN_LINE).min(line_end)).max(start);
        let end = end.min(window_end);
        let at = excerpt.len();
        if window_start > line_range.start {
            excerpt.push_str(ELLIPSIS);
        }
        let shown_at = excerpt.len();
        excerpt.push_str(&text[window_start..window_end]);
        if window_end < line_end {
            excerpt.push_str(ELLIPSIS);
        }
        excerpt.push('\n');
        segments.push(Segment {
            file,
            line,
            real: window_start..window_end,
            at,
            shown_at,
            len: excerpt.len() - at,
        });
        shown_at + (start - window_start)..shown_at + (end - window_start)
    }

    fn excerpt(&self, file: FileId) -> Result<(&str, &[Segment]), Error> {
        self.files
            .iter()
            .find(|(f, _, _)| *f == file)
            .map(|(_, text, segments)| (text.as_str(), segments.as_slice()))
            .ok_or(Error::FileMissing)
    }

    fn segment(&self, file: FileId, index: usize) -> Result<&Segment, Error> {
        let (_, segments) = self.excerpt(file)?;
        segments.get(index).ok_or(Error::LineTooLarge {
            given: index,
            max: segments.len().saturating_sub(1),
        })
    }
}

impl<'a> Files<'a> for Excerpts<'_> {
    type FileId = FileId;
    type Name = &'a str;
    type Source = &'a str;

    fn name(&'a self, id: FileId) -> Result<&'a str, Error> {
        Ok(self.sources.name(id))
    }

    fn source(&'a self, id: FileId) -> Result<&'a str, Error> {
        Ok(self.excerpt(id)?.0)
    }

    fn line_index(&'a self, id: FileId, byte_index: usize) -> Result<usize, Error> {
        let (_, segments) = self.excerpt(id)?;
        Ok(segments
            .partition_point(|s| s.at <= byte_index)
            .saturating_sub(1))
    }

    fn line_range(&'a self, id: FileId, line_index: usize) -> Result<Range<usize>, Error> {
        let segment = self.segment(id, line_index)?;
        Ok(segment.at..segment.at + segment.len)
    }

    fn line_number(&'a self, id: FileId, line_index: usize) -> Result<usize, Error> {
        Ok(self.segment(id, line_index)?.line + 1)
    }

    fn column_number(
        &'a self,
        id: FileId,
        line_index: usize,
        byte_index: usize,
    ) -> Result<usize, Error> {
        let segment = self.segment(id, line_index)?;
        let offset = byte_index.saturating_sub(segment.shown_at);
        let real = (segment.real.start + offset).min(segment.real.end);
        Ok(self.sources.line_column(segment.file, real as u32).1)
    }
}

/// Where the line `range` ends, before its newline.
fn content_end(text: &str, range: Range<usize>) -> usize {
    let line = &text[range.clone()];
    range.start + line.trim_end_matches(['\n', '\r']).len()
}

/// The nearest char boundary at or before `index`.
fn floor_char(text: &str, mut index: usize) -> usize {
    index = index.min(text.len());
    while !text.is_char_boundary(index) {
        index -= 1;
    }
    index
}
