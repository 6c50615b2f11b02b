//! The one writer: every file imp4 writes (stills, depth maps, volumes,
//! frames, GIFs, videos, the viewer's saves) goes through this module, so
//! that a write never destroys what it should not.
//!
//! In: the user's path of each output, and what to write into it. Out: the
//! files, or an error that names the user's path (never a temporary's).
//!
//! What holds:
//! - Every output is first written whole into a temporary file ([`Staged`]),
//!   then committed. What the path names decides where the temporary lives
//!   and what committing does ([`Destination`]):
//!   - a regular file, or nothing: the temporary is beside it, synced, and
//!     renamed over it, so a failed or interrupted write leaves the old file
//!     as it was (an existing file's permissions are kept);
//!   - a symlink is followed, and its target (which may not exist yet) is
//!     replaced so: the link stays a link;
//!   - a FIFO, a character or block device, or any other file that is not
//!     regular is never replaced: the temporary is in the system's temporary
//!     folder, and committing copies it into the path (a FIFO waits for its
//!     reader) and reports the write's errors (ENOSPC on `/dev/full`);
//!   - `-` is standard output, which committing copies the bytes to.
//! - A folder is never written: it is an error.
//! - [`Outputs`] commits a run's outputs together: nothing is committed
//!   until every output was written whole, then the copies into pipes,
//!   devices and standard output go first (they can fail: a full device),
//!   and the renames last. So a failure in any output replaces no file. What
//!   cannot be undone: a pipe or device committed before a later one fails
//!   keeps the bytes it got, and a rename that fails after others (its
//!   folder changed under the run) leaves the earlier ones renamed.
//! - A killed run may leave a hidden `.imp4-*` temporary file, which nothing
//!   reads.
//!
//! (`codegen::build` writes a build script's generated module on its own,
//! the same way, beside it and renamed: it is built without the `render`
//! feature, and its path is always a file in cargo's `OUT_DIR`.)

use std::fmt;
use std::fs::{self, File, OpenOptions};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// The buffer of a closure's writer: a few rows of any picture.
const BUFFER: usize = 1 << 16;

/// The most symlinks followed to a target that does not exist yet, as
/// Linux's own limit (ELOOP).
const MAX_LINKS: usize = 40;

/// Writes `path` ([`Outputs`] with one output): `write` fills a buffered
/// temporary file, which then becomes `path` as the module doc says. On
/// any error `path` is left as it was. The error says why, not where:
/// callers name `path`.
pub fn write_atomic(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<&File>) -> io::Result<()>,
) -> io::Result<()> {
    let mut staged = Staged::new(path, "")?;
    staged.fill(write)?;
    staged.commit()
}

/// Checks, before any work, that `path` could be written: it is not a
/// folder, and a file that would be replaced has a folder that accepts a
/// new one. A pipe or device is not opened (a FIFO would wait for its
/// reader): its errors come when it is written.
pub fn check_writable(path: &Path) -> io::Result<()> {
    match Destination::of(path)? {
        Destination::Replace(target) => Temporary::beside(&target, "").map(drop),
        Destination::Into(_) | Destination::Stdout => Ok(()),
    }
}

/// Whether `path` names standard output.
pub fn is_stdout(path: &Path) -> bool {
    path.as_os_str() == "-"
}

/// Whether `path` is written into, not replaced: standard output, or an
/// existing FIFO, device or other file that is not regular or a folder.
pub fn is_stream(path: &Path) -> bool {
    matches!(
        Destination::of(path),
        Ok(Destination::Into(_) | Destination::Stdout)
    )
}

/// Where an output's bytes go once written.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Destination {
    /// A regular file, or none yet: replaced by a rename. The path is the
    /// real one, every symlink followed.
    Replace(PathBuf),
    /// A FIFO, a device or another file that is not regular: written into.
    Into(PathBuf),
    /// `-`.
    Stdout,
}

impl Destination {
    /// Where writing `path` puts its bytes; an error for a folder.
    pub fn of(path: &Path) -> io::Result<Destination> {
        if is_stdout(path) {
            return Ok(Destination::Stdout);
        }
        match fs::metadata(path) {
            Ok(meta) if meta.is_dir() => Err(io::Error::other("it is a folder")),
            Ok(meta) if meta.is_file() => Ok(Destination::Replace(fs::canonicalize(path)?)),
            // Opening the path itself lets the kernel follow its links,
            // /dev/stdout's /proc magic included.
            Ok(_) => Ok(Destination::Into(path.to_path_buf())),
            Err(error) if error.kind() == io::ErrorKind::NotFound => {
                Ok(Destination::Replace(link_target(path)?))
            }
            Err(error) => Err(error),
        }
    }
}

/// The file a chain of symlinks at `path` ends in, which does not exist:
/// `path` itself when it is no link.
fn link_target(path: &Path) -> io::Result<PathBuf> {
    let mut path = path.to_path_buf();
    for _ in 0..MAX_LINKS {
        match fs::symlink_metadata(&path) {
            Ok(meta) if meta.file_type().is_symlink() => {
                let link = fs::read_link(&path)?;
                path = folder_of(&path).join(link);
            }
            _ => return Ok(path),
        }
    }
    Err(io::Error::other(format!(
        "more than {MAX_LINKS} symlinks in a chain"
    )))
}

fn folder_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// A temporary file, removed when dropped unless it was renamed.
#[derive(Debug)]
struct Temporary {
    path: PathBuf,
    file: File,
    renamed: bool,
}

impl Temporary {
    /// A new, empty `.imp4-*` file in `target`'s folder whose name ends in
    /// `suffix`, with `target`'s permissions if it exists (0644 less the
    /// umask otherwise).
    fn beside(target: &Path, suffix: &str) -> io::Result<Temporary> {
        let temporary = Temporary::in_folder(&folder_of(target), suffix)?;
        if let Ok(meta) = fs::metadata(target) {
            temporary.file.set_permissions(meta.permissions())?;
        }
        Ok(temporary)
    }

    /// A new, empty `.imp4-*` file in `folder`, its name ending in `suffix`
    /// (a tool that writes it, ffmpeg, picks its format by the name).
    fn in_folder(folder: &Path, suffix: &str) -> io::Result<Temporary> {
        static COUNT: AtomicU64 = AtomicU64::new(0);
        loop {
            // Unique within the process; another process's name is skipped.
            let count = COUNT.fetch_add(1, Ordering::Relaxed);
            let name = format!(".imp4-{}-{count}{suffix}", std::process::id());
            let path = folder.join(name);
            let mut options = OpenOptions::new();
            options.read(true).write(true).create_new(true);
            #[cfg(unix)]
            std::os::unix::fs::OpenOptionsExt::mode(&mut options, 0o644);
            match options.open(&path) {
                Ok(file) => {
                    return Ok(Temporary {
                        path,
                        file,
                        renamed: false,
                    })
                }
                Err(error) if error.kind() == io::ErrorKind::AlreadyExists => continue,
                Err(error) => return Err(error),
            }
        }
    }
}

impl Drop for Temporary {
    fn drop(&mut self) {
        if !self.renamed {
            // A temporary that cannot be removed is hidden and read by nothing.
            let _ = fs::remove_file(&self.path);
        }
    }
}

/// One output being written into its temporary file, to be committed.
#[derive(Debug)]
pub struct Staged {
    destination: Destination,
    temporary: Temporary,
}

impl Staged {
    /// Starts writing `path`: its temporary file, named to end in `suffix`.
    pub fn new(path: &Path, suffix: &str) -> io::Result<Staged> {
        let destination = Destination::of(path)?;
        let temporary = match &destination {
            Destination::Replace(target) => Temporary::beside(target, suffix)?,
            Destination::Into(_) | Destination::Stdout => {
                Temporary::in_folder(&std::env::temp_dir(), suffix)?
            }
        };
        Ok(Staged {
            destination,
            temporary,
        })
    }

    /// The temporary file, to write into (at its start, it seeks).
    pub fn file(&self) -> &File {
        &self.temporary.file
    }

    /// The temporary file's path, for a program that writes it by name.
    pub fn temporary_path(&self) -> &Path {
        &self.temporary.path
    }

    /// Where the bytes go on [`Staged::commit`].
    pub fn destination(&self) -> &Destination {
        &self.destination
    }

    /// Fills the temporary file through a buffer.
    pub fn fill(
        &mut self,
        write: impl FnOnce(&mut BufWriter<&File>) -> io::Result<()>,
    ) -> io::Result<()> {
        let mut out = BufWriter::with_capacity(BUFFER, &self.temporary.file);
        write(&mut out)?;
        out.flush()
    }

    /// Gives the written bytes to the destination (module doc).
    pub fn commit(mut self) -> io::Result<()> {
        match &self.destination {
            Destination::Replace(target) => {
                self.temporary.file.sync_all()?;
                fs::rename(&self.temporary.path, target)?;
                self.temporary.renamed = true;
                Ok(())
            }
            Destination::Into(path) => {
                let mut into = OpenOptions::new().write(true).open(path)?;
                self.copy_into(&mut into)
            }
            Destination::Stdout => self.copy_into(&mut io::stdout().lock()),
        }
    }

    /// Copies the temporary file's bytes, as written by anyone (ffmpeg
    /// writes it by name), into `out`.
    fn copy_into(&self, out: &mut impl Write) -> io::Result<()> {
        let mut bytes = File::open(&self.temporary.path)?;
        io::copy(&mut bytes, out)?;
        out.flush()
    }
}

/// A failed output: the user's path and why.
#[derive(Debug)]
pub struct OutputError {
    pub path: PathBuf,
    pub error: io::Error,
}

impl fmt::Display for OutputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "cannot write {}: {}", self.path.display(), self.error)
    }
}

impl std::error::Error for OutputError {}

/// A run's outputs, committed together (module doc).
#[derive(Debug, Default)]
pub struct Outputs {
    staged: Vec<(PathBuf, Staged)>,
}

impl Outputs {
    pub fn new() -> Outputs {
        Outputs::default()
    }

    /// Writes `path`'s bytes into its temporary file; nothing reaches
    /// `path` before [`Outputs::commit`]. Two outputs may not share
    /// standard output.
    pub fn write(
        &mut self,
        path: &Path,
        write: impl FnOnce(&mut BufWriter<&File>) -> io::Result<()>,
    ) -> Result<(), OutputError> {
        let failed = |error| OutputError {
            path: path.to_path_buf(),
            error,
        };
        let mut staged = Staged::new(path, "").map_err(failed)?;
        if staged.destination == Destination::Stdout
            && self
                .staged
                .iter()
                .any(|(_, s)| s.destination == Destination::Stdout)
        {
            return Err(failed(io::Error::other(
                "another output goes to standard output already",
            )));
        }
        staged.fill(write).map_err(failed)?;
        self.staged.push((path.to_path_buf(), staged));
        Ok(())
    }

    /// Commits every output: the copies into pipes, devices and standard
    /// output first, in the order written, then the renames.
    pub fn commit(self) -> Result<(), OutputError> {
        let (replaced, copied): (Vec<_>, Vec<_>) = self
            .staged
            .into_iter()
            .partition(|(_, staged)| matches!(staged.destination, Destination::Replace(_)));
        for (path, staged) in copied.into_iter().chain(replaced) {
            staged
                .commit()
                .map_err(|error| OutputError { path, error })?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }

    #[test]
    fn a_failed_write_leaves_the_old_file_and_no_other() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("out.png");
        fs::write(&path, b"old").unwrap();
        let failed = write_atomic(&path, |out| {
            out.write_all(b"half a picture")?;
            Err(io::Error::other("the encoder failed"))
        });
        assert_eq!(failed.unwrap_err().to_string(), "the encoder failed");
        assert_eq!(fs::read(&path).unwrap(), b"old");
        assert_eq!(names(dir.path()), ["out.png"]);
        write_atomic(&path, |out| out.write_all(b"new")).unwrap();
        assert_eq!(fs::read(&path).unwrap(), b"new");
        assert_eq!(names(dir.path()), ["out.png"]);
    }

    #[cfg(unix)]
    #[test]
    fn a_symlink_stays_a_link_and_its_target_is_replaced() {
        let dir = tempfile::tempdir().unwrap();
        let folder = dir.path().join("real");
        fs::create_dir(&folder).unwrap();
        let target = folder.join("target.png");
        fs::write(&target, b"old").unwrap();
        let link = dir.path().join("link.png");
        std::os::unix::fs::symlink("real/target.png", &link).unwrap();
        write_atomic(&link, |out| out.write_all(b"new")).unwrap();
        assert!(fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink());
        assert_eq!(fs::read(&target).unwrap(), b"new");
        assert_eq!(names(&folder), ["target.png"]);
        // A dangling link (through another) makes its target.
        let dangling = dir.path().join("dangling.png");
        std::os::unix::fs::symlink("link2.png", &dangling).unwrap();
        std::os::unix::fs::symlink("real/new.png", dir.path().join("link2.png")).unwrap();
        write_atomic(&dangling, |out| out.write_all(b"made")).unwrap();
        assert_eq!(fs::read(folder.join("new.png")).unwrap(), b"made");
        assert!(fs::symlink_metadata(&dangling)
            .unwrap()
            .file_type()
            .is_symlink());
    }

    #[cfg(unix)]
    #[test]
    fn a_replaced_file_keeps_its_permissions() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("private.png");
        fs::write(&path, b"old").unwrap();
        fs::set_permissions(&path, fs::Permissions::from_mode(0o600)).unwrap();
        write_atomic(&path, |out| out.write_all(b"new")).unwrap();
        let mode = fs::metadata(&path).unwrap().permissions().mode();
        assert_eq!(mode & 0o777, 0o600);
    }

    #[test]
    fn a_folder_is_not_written_and_a_missing_folder_is_said() {
        let dir = tempfile::tempdir().unwrap();
        let error = write_atomic(dir.path(), |out| out.write_all(b"x")).unwrap_err();
        assert_eq!(error.to_string(), "it is a folder");
        assert!(check_writable(dir.path()).is_err());
        let missing = dir.path().join("no/such/out.png");
        let error = check_writable(&missing).unwrap_err();
        assert_eq!(error.kind(), io::ErrorKind::NotFound);
        assert!(!error.to_string().contains(".imp4-"), "{error}");
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn a_full_device_stays_a_device_and_its_error_is_reported() {
        let error =
            write_atomic(Path::new("/dev/full"), |out| out.write_all(&[7; 100_000])).unwrap_err();
        assert_eq!(error.raw_os_error(), Some(libc::ENOSPC));
        use std::os::unix::fs::FileTypeExt;
        assert!(fs::metadata("/dev/full")
            .unwrap()
            .file_type()
            .is_char_device());
        assert!(check_writable(Path::new("/dev/full")).is_ok());
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn outputs_commit_together_and_a_failure_replaces_no_file() {
        let dir = tempfile::tempdir().unwrap();
        let (first, second) = (dir.path().join("x.png"), dir.path().join("x.pfm"));
        fs::write(&first, b"old png").unwrap();
        fs::write(&second, b"old pfm").unwrap();
        let both = || {
            let mut outputs = Outputs::new();
            outputs
                .write(&first, |out| out.write_all(b"new png"))
                .unwrap();
            outputs
                .write(&second, |out| out.write_all(b"new pfm"))
                .unwrap();
            outputs
        };
        let mut outputs = both();
        assert_eq!(fs::read(&first).unwrap(), b"old png", "before the commit");
        outputs
            .write(Path::new("/dev/full"), |out| out.write_all(b"depth"))
            .unwrap();
        let error = outputs.commit().unwrap_err();
        assert_eq!(error.path, Path::new("/dev/full"));
        assert_eq!(error.error.raw_os_error(), Some(libc::ENOSPC));
        assert_eq!(fs::read(&first).unwrap(), b"old png");
        assert_eq!(fs::read(&second).unwrap(), b"old pfm");
        assert_eq!(names(dir.path()), ["x.pfm", "x.png"]);

        both().commit().unwrap();
        assert_eq!(fs::read(&first).unwrap(), b"new png");
        assert_eq!(fs::read(&second).unwrap(), b"new pfm");
    }

    #[test]
    fn two_outputs_cannot_share_standard_output() {
        let mut outputs = Outputs::new();
        outputs
            .write(Path::new("-"), |out| out.write_all(b"a"))
            .unwrap();
        let error = outputs
            .write(Path::new("-"), |out| out.write_all(b"b"))
            .unwrap_err();
        assert_eq!(
            error.to_string(),
            "cannot write -: another output goes to standard output already"
        );
    }
}
