//! Loading: the root file and, depth first, every file it imports, each
//! parsed once. The standard library is embedded in the binary.
//!
//! Every file is read by [`read_source`]: only regular files of at most
//! [`MAX_FILE_BYTES`], and never blocking, so a path that names a pipe, a
//! device or a directory is a located error, not a hang. A scene and its
//! imports together are at most [`MAX_SOURCE_BYTES`], however many files
//! it imports.

use std::collections::{BTreeSet, HashMap};
use std::fs::{File, Metadata, OpenOptions};
use std::io::{self, Read};
use std::path::{Path, PathBuf};

use super::Problem;
use crate::source::Sources;
use crate::span::{FileId, Span};
use crate::stdlib;
use crate::syntax;
use crate::syntax::ast::Item;

use super::error::{FileKind, Unreadable};
use super::{CheckError, LoadedModule, MAX_IMPORT_DEPTH};

/// The largest file (scene or import) that is read: 16 MiB.
pub const MAX_FILE_BYTES: u64 = 16 << 20;
/// The most bytes a scene and all its imports are together: 64 MiB.
pub const MAX_SOURCE_BYTES: u64 = 64 << 20;

/// Reads the regular file at `path`, of at most [`MAX_FILE_BYTES`]. Checks
/// what the path names before opening it, opens it without blocking (on
/// unix), checks again what was opened (the path may have been replaced
/// in between), and reads at most one byte more than the limit. Errors
/// other than the system's carry an [`Unreadable`].
pub fn read_source(path: &Path) -> io::Result<Vec<u8>> {
    read_at_most(path, MAX_FILE_BYTES)
}

/// [`read_source`] with a limit of `limit` bytes. In the browser there
/// is no file system: an import of a path is a located error that says
/// so (the standard library is embedded).
fn read_at_most(path: &Path, limit: u64) -> io::Result<Vec<u8>> {
    if cfg!(target_arch = "wasm32") {
        return Err(unreadable(Unreadable::Io(
            "the browser has no file system: only the standard library can be imported".into(),
        )));
    }
    regular(&std::fs::metadata(path)?, limit)?;
    let mut options = OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(libc::O_NONBLOCK);
    }
    let file: File = options.open(path)?;
    regular(&file.metadata()?, limit)?;
    let mut bytes = Vec::new();
    file.take(limit + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(unreadable(Unreadable::TooLarge { limit }));
    }
    Ok(bytes)
}

fn unreadable(reason: Unreadable) -> io::Error {
    io::Error::new(io::ErrorKind::InvalidInput, reason)
}

/// `Ok` for a regular file of at most `limit` bytes.
fn regular(metadata: &Metadata, limit: u64) -> io::Result<()> {
    let kind = metadata.file_type();
    if kind.is_file() {
        return if metadata.len() > limit {
            Err(unreadable(Unreadable::TooLarge { limit }))
        } else {
            Ok(())
        };
    }
    let what = if kind.is_dir() {
        FileKind::Directory
    } else {
        special_kind(&kind)
    };
    Err(unreadable(Unreadable::NotAFile(what)))
}

#[cfg(unix)]
fn special_kind(kind: &std::fs::FileType) -> FileKind {
    use std::os::unix::fs::FileTypeExt;
    if kind.is_fifo() {
        FileKind::NamedPipe
    } else if kind.is_char_device() {
        FileKind::CharDevice
    } else if kind.is_block_device() {
        FileKind::BlockDevice
    } else if kind.is_socket() {
        FileKind::Socket
    } else {
        FileKind::Other
    }
}

#[cfg(not(unix))]
fn special_kind(_: &std::fs::FileType) -> FileKind {
    FileKind::Other
}

impl Unreadable {
    /// The reason an [`io::Error`] from [`read_source`] stands for.
    pub fn of(error: &io::Error) -> Unreadable {
        match error.get_ref().and_then(|e| e.downcast_ref::<Unreadable>()) {
            Some(reason) => reason.clone(),
            None => Unreadable::Io(error.to_string()),
        }
    }
}

pub struct Loaded {
    /// In load order: every file after the files it imports, the root last.
    pub modules: Vec<LoadedModule>,
    pub problems: Vec<Problem>,
    /// [`super::Checked::files`].
    pub files: Vec<PathBuf>,
}

/// Where a file came from: identifies it, so each is loaded once.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
enum Origin {
    Library(&'static str),
    Path(PathBuf),
    /// The root file given as text, without a path.
    Text,
}

/// Which files a scene may import.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Imports {
    /// The standard library, and files by their paths.
    Any,
    /// Only the standard library: for a scene given as text by a program
    /// (the Python module), whose folder means nothing.
    Stdlib,
}

struct Loader<'s> {
    sources: &'s mut Sources,
    imports: Imports,
    modules: Vec<LoadedModule>,
    problems: Vec<Problem>,
    done: HashMap<Origin, FileId>,
    /// The files whose imports are being loaded, outermost first.
    open: Vec<(Origin, String)>,
    /// The paths read or tried, each once (a missing file may be imported
    /// many times, and is tried each time).
    files: BTreeSet<PathBuf>,
}

pub fn load(
    sources: &mut Sources,
    name: &str,
    path: Option<&Path>,
    bytes: &[u8],
    imports: Imports,
) -> Loaded {
    let mut loader = Loader {
        sources,
        imports,
        modules: Vec::new(),
        problems: Vec::new(),
        done: HashMap::new(),
        open: Vec::new(),
        files: BTreeSet::new(),
    };
    let origin = match path {
        Some(path) => {
            let path = canonical(path);
            loader.files.insert(path.clone());
            Origin::Path(path)
        }
        None => Origin::Text,
    };
    loader.file(
        origin,
        name.to_string(),
        path.map(Path::to_path_buf),
        bytes,
        false,
    );
    Loaded {
        modules: loader.modules,
        problems: loader.problems,
        files: loader.files.into_iter().collect(),
    }
}

/// The path that identifies a file: canonical; for a missing file, its
/// folder's canonical path and its name, or failing that its absolute
/// path, so that [`Loaded::files`] names it whatever the current folder.
fn canonical(path: &Path) -> PathBuf {
    if let Ok(path) = path.canonicalize() {
        return path;
    }
    let in_folder = path
        .parent()
        .zip(path.file_name())
        .and_then(|(folder, name)| Some(folder.canonicalize().ok()?.join(name)));
    in_folder
        .or_else(|| std::path::absolute(path).ok())
        .unwrap_or_else(|| path.to_path_buf())
}

impl Loader<'_> {
    fn file(
        &mut self,
        origin: Origin,
        name: String,
        path: Option<PathBuf>,
        bytes: &[u8],
        imported: bool,
    ) -> FileId {
        let text = String::from_utf8_lossy(bytes).into_owned();
        let file = self.sources.add(name.clone(), text);
        self.done.insert(origin.clone(), file);
        let (module, errors) = syntax::parse_bytes(file, bytes);
        self.problems
            .extend(errors.into_iter().map(Problem::Syntax));
        self.open.push((origin, name));
        for item in &module.items {
            match &item.node {
                Item::Import { path: import } => {
                    self.import(&import.node, import.span, path.as_deref());
                }
                Item::Surface { .. }
                | Item::Camera { .. }
                | Item::Light { .. }
                | Item::Render { .. }
                    if imported =>
                {
                    self.problems
                        .push(Problem::Check(CheckError::NotImportable {
                            span: item.span,
                            kind: item_kind(&item.node),
                        }));
                }
                _ => {}
            }
        }
        self.open.pop();
        self.modules.push(LoadedModule {
            file,
            module,
            imported,
        });
        file
    }

    fn import(&mut self, target: &str, span: Span, importer: Option<&Path>) {
        let relative =
            target.starts_with("./") || target.starts_with("../") || target.starts_with('/');
        let with_extension = |mut path: PathBuf| {
            if path.extension().is_none() {
                path.set_extension("imp4");
            }
            path
        };
        // The name messages show: the importer's name, not the canonical
        // path, so that names stay as relative as the user wrote them.
        let display = {
            let importer_name = self.open.last().map_or("", |(_, name)| name.as_str());
            let folder = Path::new(importer_name).parent().unwrap_or(Path::new(""));
            normalize(&with_extension(folder.join(target)))
        };
        if relative && self.imports == Imports::Stdlib {
            self.check_error(CheckError::ImportNotFound {
                span,
                path: target.to_string(),
                reason: Unreadable::FromText,
            });
            return;
        }
        let origin = if relative {
            let base = importer.and_then(Path::parent).unwrap_or(Path::new("."));
            Origin::Path(canonical(&with_extension(base.join(target))))
        } else {
            let library = target.strip_suffix(".imp4").unwrap_or(target);
            match stdlib::LIBRARIES.iter().find(|(name, _)| *name == library) {
                Some((name, _)) => Origin::Library(name),
                None => {
                    let suggestion =
                        super::suggest(library, stdlib::LIBRARIES.iter().map(|(n, _)| *n));
                    self.check_error(CheckError::UnknownLibrary {
                        span,
                        name: target.to_string(),
                        suggestion,
                    });
                    return;
                }
            }
        };
        if let Some(start) = self.open.iter().position(|(o, _)| *o == origin) {
            let mut cycle: Vec<String> =
                self.open[start..].iter().map(|(_, n)| n.clone()).collect();
            cycle.push(self.open[start].1.clone());
            self.check_error(CheckError::ImportCycle { span, cycle });
            return;
        }
        if self.done.contains_key(&origin) {
            return;
        }
        if self.open.len() >= MAX_IMPORT_DEPTH {
            self.check_error(CheckError::ImportNotFound {
                span,
                path: target.to_string(),
                reason: Unreadable::TooDeep {
                    limit: MAX_IMPORT_DEPTH,
                },
            });
            return;
        }
        match &origin {
            Origin::Library(name) => {
                let text = stdlib::source(name).unwrap_or_default();
                self.file(
                    origin.clone(),
                    format!("<stdlib>/{name}.imp4"),
                    None,
                    text.as_bytes(),
                    true,
                );
            }
            Origin::Path(path) => {
                self.files.insert(path.clone());
                let left = MAX_SOURCE_BYTES.saturating_sub(self.sources.bytes() as u64);
                match read_at_most(path, left.min(MAX_FILE_BYTES)) {
                    Ok(bytes) => {
                        self.file(origin.clone(), display, Some(path.clone()), &bytes, true);
                    }
                    Err(error) => {
                        let reason = match Unreadable::of(&error) {
                            Unreadable::TooLarge { limit } if limit < MAX_FILE_BYTES => {
                                Unreadable::OverTotal {
                                    limit: MAX_SOURCE_BYTES,
                                }
                            }
                            reason => reason,
                        };
                        self.check_error(CheckError::ImportNotFound {
                            span,
                            path: display,
                            reason,
                        })
                    }
                }
            }
            Origin::Text => {}
        }
    }

    fn check_error(&mut self, error: CheckError) {
        self.problems.push(Problem::Check(error));
    }
}

/// `path` with `.` and `dir/..` removed, without touching the file system.
fn normalize(path: &Path) -> String {
    use std::path::Component;
    let mut parts: Vec<Component> = Vec::new();
    for component in path.components() {
        match component {
            Component::CurDir => {}
            Component::ParentDir if matches!(parts.last(), Some(Component::Normal(_))) => {
                parts.pop();
            }
            other => parts.push(other),
        }
    }
    parts.iter().collect::<PathBuf>().display().to_string()
}

fn item_kind(item: &Item) -> &'static str {
    match item {
        Item::Surface { .. } => "surface",
        Item::Camera { .. } => "camera",
        Item::Light { .. } => "light",
        Item::Render { .. } => "render",
        _ => "item",
    }
}
